"""Item accelerations from the pallet's heave, pitch and roll (docs/cargo_metrics.md)."""

import numpy as np
import pytest

from cargoride.cargo.kinematics import AXES, axis_rows, in_g, item_positions, point_acceleration
from cargoride.errors import InputError
from cargoride.presets.paper import paper_configuration
from cargoride.vehicle.assembly import build_model

GRAVITY = 9.80665  # standard gravity [m/s^2] (3rd CGPM, 1901), not the code's constant
LON, LAT, VER = (AXES.index(a) for a in ("longitudinal", "lateral", "vertical"))


def test_pure_pitch_gives_h_theta_ddot_forward() -> None:
    """Small-angle rigid-body kinematics (docs/cargo_metrics.md): a_x = h theta'', a_z = -x
    theta'' = 0 at x = 0."""
    t = np.linspace(0.0, 1.0, 101)
    theta_dd = np.sin(2 * np.pi * 3 * t)
    h = np.array([0.2, 0.5, -0.1])
    positions = np.column_stack([np.zeros(3), np.zeros(3), h])
    a = point_acceleration(positions, np.zeros_like(t), theta_dd, np.zeros_like(t))
    np.testing.assert_allclose(a[:, LON], h[:, None] * theta_dd[None, :], rtol=0, atol=1e-15)
    assert np.all(a[:, LAT] == 0.0)
    assert np.all(a[:, VER] == 0.0)  # on the pitch axis (x = 0) there is no vertical motion


def test_items_symmetric_about_the_centre_see_mirrored_accelerations() -> None:
    rng = np.random.default_rng(3)
    z_dd, theta_dd, phi_dd = rng.standard_normal((3, 500))
    x, y, h = 1.1, 0.4, 0.3
    a = point_acceleration(np.array([[x, y, h], [-x, -y, h]]), z_dd, theta_dd, phi_dd)
    # Point symmetry about the centre of mass: the rotational parts of the vertical
    # acceleration change sign, heave stays; the horizontal channels depend on h only.
    np.testing.assert_allclose(a[0, VER] + a[1, VER], 2 * z_dd, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(a[0, VER] - a[1, VER], 2 * (-x * theta_dd + y * phi_dd), atol=1e-12)
    np.testing.assert_array_equal(a[0, :2], a[1, :2])
    # Mirrored in y alone (left/right): pure roll gives opposite vertical accelerations.
    b = point_acceleration(np.array([[x, y, h], [x, -y, h]]), 0 * z_dd, 0 * z_dd, phi_dd)
    np.testing.assert_allclose(b[0, VER], -b[1, VER], atol=1e-15)


def test_roll_left_side_up_moves_a_high_point_right() -> None:
    # ISO 8855 (docs/model.md): phi about +x, left side up; a point above the axis moves to -y.
    a = point_acceleration(np.array([[0.0, 0.0, 0.5]]), [0.0], [0.0], [2.0])
    assert a[0, LAT, 0] == pytest.approx(-1.0)  # a_y = -h phi'' = -0.5 m * 2 rad/s^2


def test_tilt_adds_the_gravity_component_along_the_deck() -> None:
    # Closed forms of the tilt term (docs/cargo_metrics.md). A static nose-down pitch theta:
    # an accelerometer on the item reads -g theta forward
    # (the deck holds the item back), and +g phi to the left for a left-up roll.
    a = point_acceleration(
        np.array([[0.0, 0.0, 0.4]]),
        [0.0],
        [0.0],
        [0.0],
        pitch=[0.01],
        roll=[0.02],
        include_tilt=True,
    )
    assert a[0, LON, 0] == pytest.approx(-GRAVITY * 0.01)
    assert a[0, LAT, 0] == pytest.approx(GRAVITY * 0.02)
    # In a harmonic pitch theta = -theta''/w^2 the tilt lengthens the lever to h + g / w^2.
    w = 2 * np.pi * 1.0
    theta_dd = np.array([1.0])
    b = point_acceleration(
        np.array([[0.0, 0.0, 0.4]]),
        [0.0],
        theta_dd,
        [0.0],
        pitch=-theta_dd / w**2,
        roll=[0.0],
        include_tilt=True,
    )
    assert b[0, LON, 0] == pytest.approx(0.4 + GRAVITY / w**2)


def test_tilt_needs_the_angles() -> None:
    with pytest.raises(InputError, match="pitch"):
        point_acceleration(np.zeros((1, 3)), [0.0], [0.0], [0.0], include_tilt=True)


def test_item_positions_follow_the_layout() -> None:
    model = build_model(paper_configuration("A", geometry="layout"))
    p = item_positions(model)
    items = list(model.items)
    assert p.shape == (3, 3)
    for i, name in enumerate(items):
        assert tuple(p[i, :2]) == model.items[name]
    # Heights: box centres (1.0/2, 0.8/2, 0.8/2 m above the deck) less the CM height, which
    # is the mass-weighted mean of the box centres with the 321 kg frame at the deck.
    cm_z = (1200 * 0.5 + 400 * 0.4 + 700 * 0.4) / (321 + 2300)
    np.testing.assert_allclose(p[:, 2], np.array([0.5, 0.4, 0.4]) - cm_z, rtol=1e-12)


def test_in_g_uses_standard_gravity() -> None:
    assert in_g(np.array([9.80665]))[0] == 1.0  # standard gravity, 9.80665 m/s^2 (CGPM 1901)


def test_tilt_over_several_samples_follows_each_sample() -> None:
    """The tilt term sample by sample (docs/cargo_metrics.md): a_x = h theta'' - g theta and
    a_y = -h phi'' + g phi at each of three samples, with angles that differ per sample."""
    theta_dd, phi_dd = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.0, -1.0])
    pitch, roll = np.array([0.01, -0.02, 0.005]), np.array([-0.01, 0.03, 0.0])
    h = 0.4
    a = point_acceleration(np.array([[0.2, -0.1, h]]), np.zeros(3), theta_dd, phi_dd,
                           pitch=pitch, roll=roll, include_tilt=True)  # fmt: skip
    np.testing.assert_allclose(a[0, LON], h * theta_dd - GRAVITY * pitch, rtol=1e-14)
    np.testing.assert_allclose(a[0, LAT], -h * phi_dd + GRAVITY * roll, rtol=1e-14)
    np.testing.assert_allclose(a[0, 2], -0.2 * theta_dd - 0.1 * phi_dd, rtol=1e-14)


def test_axis_rows_are_the_item_kinematics_by_hand() -> None:
    """The rows the compiled metrics pass uses (q'' = [wheels 0-3, chassis 4-6, pallet heave 7,
    pitch 8, roll 9]): along x only ``h theta_p''``, along y only ``-h phi_p''`` (ISO 8855,
    docs/cargo_metrics.md), with h each box centre's height above the loaded pallet's centre
    of mass, by hand as in the test above; along z the model's own item rows."""
    model = build_model(paper_configuration("A", geometry="layout"))
    rows = axis_rows(model)
    cm_z = (1200 * 0.5 + 400 * 0.4 + 700 * 0.4) / (321 + 2300)
    heights = np.array([0.5, 0.4, 0.4]) - cm_z
    expected = np.zeros((3, 3, 10))
    expected[:, 0, 8] = heights
    expected[:, 1, 9] = -heights
    expected[:, 2] = model.item_rows()
    np.testing.assert_allclose(rows, expected, rtol=1e-12, atol=0.0)
