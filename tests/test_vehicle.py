"""Model assembly from geometry (docs/model.md): matrices, masses, static sag, modes."""

from __future__ import annotations

import numpy as np
import pytest

from cargoride.errors import InputError, UnknownNameError
from cargoride.presets.paper import paper_configuration
from cargoride.vehicle import CargoItem, Pallet, Truck, build_model, mass_properties
from tests.conftest import dashpot

GRAVITY = 9.80665  # standard acceleration of gravity [m/s^2], 3rd CGPM (1901)


@pytest.mark.parametrize("geometry", ["layout", "paper-table3"])
@pytest.mark.parametrize("layout", ["A", "B", "C"])
def test_matrices_symmetric_positive(layout, geometry):
    """``K = sum k J^T J`` and ``C = sum c J^T J`` (docs/model.md) and M, the kinetic energy's
    Hessian, are symmetric and positive semi-definite; M and K (tyres ground every mode)
    positive definite."""
    model = build_model(paper_configuration(layout, geometry))
    for matrix in (model.M, model.K, model.C):
        np.testing.assert_allclose(matrix, matrix.T, atol=1e-9)
        assert np.linalg.eigvalsh(matrix).min() >= -1e-9 * np.abs(matrix).max()
    assert np.linalg.eigvalsh(model.M).min() > 0
    assert np.linalg.eigvalsh(model.K).min() > 0  # tyres ground every mode


def test_total_mass_configuration_a(paper_a):
    """Paper §4.2: 2300 kg cargo + 321 kg frame = 2621 kg on the springs; 5321 kg in all."""
    model = build_model(paper_a)
    assert model.pallet_mass.mass == pytest.approx(2621.0)
    total = -model.gravity_load().sum() / GRAVITY
    # the paper's wheel (225 kg each) and chassis (1800 kg) masses plus the 2621 kg above
    assert total == pytest.approx(4 * 225 + 1800 + 2621)


def test_static_sag_hand_values(paper_a):
    """Mean sag = weight carried / (4 k): docs/guide/errata.md, "Static sag" (0.26, 0.43 m)."""
    sag = build_model(paper_a).static_sag()
    g = GRAVITY
    secondary = np.mean([sag[f"secondary_{c}"] for c in ("fl", "fr", "rl", "rr")])
    primary = np.mean([sag[f"primary_{c}"] for c in ("fl", "fr", "rl", "rr")])
    tyre = np.mean([sag[f"tyre_{c}"] for c in ("fl", "fr", "rl", "rr")])
    assert secondary == pytest.approx(2621 * g / 100_000, rel=1e-12)  # 0.2571 m
    assert primary == pytest.approx((1800 + 2621) * g / 100_000, rel=1e-12)  # 0.4338 m
    assert tyre == pytest.approx((1800 + 2621 + 900) * g / 300_000, rel=1e-12)


def test_static_sag_symmetric_layout_equal_corners():
    """Layout C is centred: each corner's 25 kN/m spring carries a quarter of the 1521 kg
    pallet, sag ``m g / (4 k)``."""
    model = build_model(paper_configuration("C", "layout"))
    sag = model.static_sag()
    for corner in ("fl", "fr", "rl", "rr"):
        assert sag[f"secondary_{corner}"] == pytest.approx(1521 * GRAVITY / 100_000, rel=1e-12)


def test_layout_centre_of_mass_and_inertia_by_hand():
    """Two point-like boxes: centre of mass and parallel-axis inertia by hand."""
    pallet = Pallet(mass=100.0, length=2.0, width=1.0)
    items = [CargoItem("a", 100.0, x=0.5, y=0.25, length=0.1, width=0.1, height=0.1)]
    p = mass_properties(pallet, items)
    assert p.centre[0] == pytest.approx(0.25)
    assert p.centre[1] == pytest.approx(0.125)
    # pitch: plate 100 * 2^2 / 12 + box 100 (0.01 + 0.01) / 12 + sum m (dx^2 + dz^2)
    dz = 0.05 / 2  # box centre 0.05 m above the deck, plate at 0: CM at 0.025
    expected = 100 * 4 / 12 + 100 * 0.02 / 12 + 2 * 100 * (0.25**2 + dz**2)
    assert p.pitch_inertia == pytest.approx(expected)
    assert p.product_xy == pytest.approx(2 * 100 * 0.25 * 0.125)


def test_paper_table3_mode_fixes_centre_of_mass():
    for layout in "ABC":
        model = build_model(paper_configuration(layout, "paper-table3"))
        # paper Table 3: corners a6 = 2.28 m ahead of and a5 = 0.76 m behind the centre of
        # mass, b6 = 0.30 m left and b5 = 0.91 m right of it, about a corner rectangle centred
        # on the chassis: x = -(2.28 - 0.76) / 2, y = (0.91 - 0.30) / 2
        assert model.pallet_centre_of_mass == (-0.76, 0.305)
    assert build_model(paper_configuration("C", "layout")).pallet_centre_of_mass == (0.0, 0.0)


def test_modes_locked_dampers_have_seven():
    model = build_model(paper_configuration("A", "layout"))
    removed = model.modes("removed")
    locked = model.modes("locked")
    assert removed.frequencies.size == 10
    assert locked.frequencies.size == 7
    assert np.all(np.diff(removed.frequencies) >= 0)
    # Locked: the lowest mode is close to the bounce of the 4421 kg sprung mass on four
    # primary springs in series with the tyres (the wheels' 900 kg shift it a little).
    k = 4 / (1 / 25_000 + 1 / 75_000)
    bounce = np.sqrt(k / 4421) / (2 * np.pi)
    assert locked.frequencies[0] == pytest.approx(bounce, rel=0.05)
    with pytest.raises(UnknownNameError):
        model.modes("loose")  # type: ignore[arg-type]


def test_one_dof_reduction_matches_closed_form():
    """One DOF under harmonic base motion (closed form):
    T = sqrt((1 + (2 zeta r)^2) / ((1 - r^2)^2 + (2 zeta r)^2)).

    Tyres and primary springs made rigid, layout C centred: the pallet heave is a one-DOF
    base-excited oscillator of mass 1521 kg on 4 springs and 4 dashpots.
    """
    m, k = 1521.0, 4 * 25_000.0
    zeta = 0.1
    c = 2 * zeta * np.sqrt(k * m) / 4
    base = paper_configuration("C", "layout", damper=dashpot(c))
    rigid = base.with_(
        truck=Truck(tyre_stiffness=1e12, primary_stiffness=1e12, primary_damping=0.0)
    )
    model = build_model(rigid)
    wn = np.sqrt(k / m) / (2 * np.pi)
    r = np.array([0.3, 0.99, 1.0, np.sqrt(2.0), 3.0])
    response = model.frequency_response(r * wn, damper_damping=c)
    closed = np.sqrt((1 + (2 * zeta * r) ** 2) / ((1 - r**2) ** 2 + (2 * zeta * r) ** 2))
    np.testing.assert_allclose(np.abs(response[:, 7]), closed, rtol=1e-6)
    assert closed[2] == pytest.approx(5.099, abs=1e-3)  # closed form: T(1) = 5.099, zeta 0.1
    assert np.abs(response[3, 7]) == pytest.approx(1.0, rel=1e-6)  # T = 1 at r = sqrt 2


def test_bad_input_named():
    with pytest.raises(InputError, match="truck.wheel_mass"):
        Truck(wheel_mass=-1.0)
    with pytest.raises(InputError, match="secondary.spring_stiffness"):
        base = paper_configuration("A")
        base.secondary.with_(spring_stiffness=(1.0, 0.0, 1.0, 1.0))
    with pytest.raises(InputError, match="inside the"):
        base = paper_configuration("A")
        base.with_(cargo=(CargoItem("big", 10.0, x=1.4, length=0.5),))
    with pytest.raises(InputError, match="mass"):
        CargoItem("neg", -5.0)
    with pytest.raises(UnknownNameError, match="did you mean 'wheel_mass'"):
        Truck().with_(wheel_mas=3.0)
    with pytest.raises(UnknownNameError):
        paper_configuration("D")


def test_limit_errors_show_the_value_given():
    """The damping limit used to be checked on ``value + 1``, so ``2e8`` printed ``200000001.0``;
    the error shows the value given and the range allowed, 0 and the limit both accepted."""
    with pytest.raises(InputError) as error:
        Truck(tyre_damping=2e8)
    message = str(error.value)
    assert "200000000.0" in message and "200000001" not in message
    assert "from 0 to 1e+08 N s/m" in message
    assert Truck(tyre_damping=0.0).tyre_damping == 0.0
    assert Truck(primary_damping=1e8).primary_damping == 1e8
    with pytest.raises(InputError, match="-60"):
        paper_configuration("A").with_(fixed_centre_of_mass=(-60.0, 0.0))
