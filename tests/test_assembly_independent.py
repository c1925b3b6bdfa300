"""Model assembly against matrices derived by hand from first principles (docs/model.md).

An asymmetric layout (axles, corners, spring rates and cargo all off-centre) so that every
coupling term is non-zero. The expected entries are written out from the deflection of each
element, ``d = w_B - w_A`` with ``w = z - x theta + y phi`` for a point (x, y) of a rigid body
(ISO 8855 axes: pitch positive nose down, roll positive left side up), the potential energy
``1/2 sum k d^2`` (so ``K = d^2 V / dq^2``) and the kinetic energy ``1/2 int w_dot^2 dm``, without
the package's element rows or mass properties.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg

from cargoride.vehicle import CargoItem, Pallet, Truck, build_model
from cargoride.vehicle.parameters import SecondarySuspension, TruckConfiguration
from tests.conftest import dashpot

G0 = 9.80665  # standard acceleration of gravity [m/s^2], 3rd CGPM (1901)

# Coordinates (docs/model.md): wheels fl, fr, rl, rr, then z, theta, phi of chassis and pallet.
ZC, TC, PC, ZP, TP, PP = 4, 5, 6, 7, 8, 9

MW, KT, CT, KP, CP = 200.0, 80_000.0, 300.0, 30_000.0, 1_500.0
MC, IYC, IXC = 2000.0, 3000.0, 900.0
A2, A1, B1 = 1.4, 2.1, 0.8  # front axle ahead, rear axle behind, half track [m]
WHEELS = {"fl": (A2, B1), "fr": (A2, -B1), "rl": (-A1, B1), "rr": (-A1, -B1)}
CORNERS = {"fl": (1.1, 0.5), "fr": (1.1, -0.7), "rl": (-1.5, 0.5), "rr": (-1.5, -0.7)}
KS = {"fl": 20_000.0, "fr": 21_000.0, "rl": 22_000.0, "rr": 23_000.0}
FRAME = (300.0, 2.6, 1.2)  # pallet frame mass [kg], length, width [m]
BOX = 0.2  # every item a cube of 0.2 m
ITEMS = {"a": (400.0, 0.6, -0.3), "b": (600.0, -0.7, 0.35)}  # mass, x, y on the pallet


def configuration(damper=None) -> TruckConfiguration:
    truck = Truck(
        wheel_mass=MW,
        tyre_stiffness=KT,
        tyre_damping=CT,
        primary_stiffness=KP,
        primary_damping=CP,
        chassis_mass=MC,
        front_axle=A2,
        rear_axle=A1,
        half_track=B1,
        chassis_pitch_inertia=IYC,
        chassis_roll_inertia=IXC,
    )
    secondary = SecondarySuspension(
        dampers=(damper or dashpot(1000.0),) * 4,
        corner_front=1.1,
        corner_rear=1.5,
        corner_left=0.5,
        corner_right=0.7,
        spring_stiffness=tuple(KS.values()),
    )
    cargo = tuple(
        CargoItem(name, m, x=x, y=y, length=BOX, width=BOX, height=BOX)
        for name, (m, x, y) in ITEMS.items()
    )
    pallet = Pallet(mass=FRAME[0], length=FRAME[1], width=FRAME[2])
    return TruckConfiguration(truck=truck, pallet=pallet, secondary=secondary, cargo=cargo)


# Pallet centre (middle of the corner rectangle), chassis frame: ((1.1 - 1.5)/2, (0.5 - 0.7)/2).
CENTRE = (-0.2, -0.1)
MP = FRAME[0] + sum(m for m, _, _ in ITEMS.values())  # 1300 kg
# Centre of mass of frame (at the deck centre, z = 0) and cubes (centres at z = BOX/2).
XG = sum(m * x for m, x, _ in ITEMS.values()) / MP  # -180 / 1300 m
YG = sum(m * y for m, _, y in ITEMS.values()) / MP  # 90 / 1300 m
ZG = sum(m * BOX / 2 for m, _, _ in ITEMS.values()) / MP
X_CM, Y_CM = CENTRE[0] + XG, CENTRE[1] + YG  # in the chassis frame
# Inertias about the common centre of mass: own (uniform plate, uniform cube) + parallel axis.
IYY = FRAME[0] * FRAME[1] ** 2 / 12 + FRAME[0] * (XG**2 + ZG**2)
IXX = FRAME[0] * FRAME[2] ** 2 / 12 + FRAME[0] * (YG**2 + ZG**2)
IXY = FRAME[0] * (0 - XG) * (0 - YG)
for _m, _x, _y in ITEMS.values():
    IYY += _m * 2 * BOX**2 / 12 + _m * ((_x - XG) ** 2 + (BOX / 2 - ZG) ** 2)
    IXX += _m * 2 * BOX**2 / 12 + _m * ((_y - YG) ** 2 + (BOX / 2 - ZG) ** 2)
    IXY += _m * (_x - XG) * (_y - YG)


@pytest.fixture(scope="module")
def model():
    return build_model(configuration())


def test_hand_values_of_the_layout():
    """The layout really is asymmetric, and the sums above by hand: 1300 kg at
    (-0.2 - 180/1300, -0.1 + 90/1300) m; I_xy = sum m (x - x_G)(y - y_G) < 0 (the heavy item
    rear-left, the light one front-right)."""
    assert MP == 1300.0
    assert (XG, YG) == pytest.approx((-180 / 1300, 90 / 1300), rel=1e-15)
    assert IXY == pytest.approx(
        400 * 0.6 * -0.3 + 600 * -0.7 * 0.35 - MP * XG * YG, rel=1e-12
    )  # the same sum, expanded: sum m x y - M x_G y_G
    assert IXY < 0


def test_mass_matrix_by_hand(model):
    """Kinetic energy 1/2 int (z_dot - x theta_dot + y phi_dot)^2 dm about the centre of mass:
    diagonal m, I_yy, I_xx and the pitch-roll term ``-I_xy`` (its sign from the product
    ``(-x theta_dot)(y phi_dot)``)."""
    expected = np.zeros((10, 10))
    expected[:4, :4] = MW * np.eye(4)
    expected[ZC, ZC], expected[TC, TC], expected[PC, PC] = MC, IYC, IXC
    expected[ZP, ZP], expected[TP, TP], expected[PP, PP] = MP, IYY, IXX
    expected[TP, PP] = expected[PP, TP] = -IXY
    np.testing.assert_allclose(model.M, expected, rtol=1e-12, atol=1e-12)
    assert model.M[TP, PP] > 0  # -I_xy with I_xy < 0
    assert model.pallet_centre_of_mass == pytest.approx((X_CM, Y_CM), rel=1e-12)


@pytest.mark.parametrize(("pitch", "roll"), [(900.0, None), (None, 350.0), (900.0, 350.0)])
def test_given_pallet_inertias_replace_the_layouts(pitch, roll):
    """``pallet_pitch_inertia`` and ``pallet_roll_inertia`` given (a measured pallet) take the
    place of I_yy and I_xx from the layout above, each on its own; the product of inertia
    and the mass stay the layout's."""
    given = dataclasses.replace(configuration(), pallet_pitch_inertia=pitch,
                                pallet_roll_inertia=roll)  # fmt: skip
    m = build_model(given).M
    assert m[TP, TP] == pytest.approx(IYY if pitch is None else pitch, rel=1e-12)
    assert m[PP, PP] == pytest.approx(IXX if roll is None else roll, rel=1e-12)
    assert m[TP, PP] == pytest.approx(-IXY, rel=1e-12) and m[ZP, ZP] == MP


def _stiffness_by_hand() -> np.ndarray:
    """d^2/dq^2 of 1/2 sum k d^2, entry by entry (upper triangle, then mirrored)."""
    k = np.zeros((10, 10))
    for w, (x, y) in enumerate(WHEELS.values()):
        # tyre: d = z_w - h; primary: d = (z_c - x theta_c + y phi_c) - z_w
        k[w, w] = KT + KP
        k[w, ZC], k[w, TC], k[w, PC] = -KP, KP * x, -KP * y
        k[ZC, ZC] += KP
        k[TC, TC] += KP * x * x
        k[PC, PC] += KP * y * y
        k[ZC, TC] += -KP * x
        k[ZC, PC] += KP * y
        k[TC, PC] += -KP * x * y
    for corner, (x, y) in CORNERS.items():
        # secondary: d = (z_p - xi theta_p + eta phi_p) - (z_c - x theta_c + y phi_c)
        ks, xi, eta = KS[corner], x - X_CM, y - Y_CM
        k[ZC, ZC] += ks
        k[TC, TC] += ks * x * x
        k[PC, PC] += ks * y * y
        k[ZC, TC] += -ks * x
        k[ZC, PC] += ks * y
        k[TC, PC] += -ks * x * y
        k[ZP, ZP] += ks
        k[TP, TP] += ks * xi * xi
        k[PP, PP] += ks * eta * eta
        k[ZP, TP] += -ks * xi
        k[ZP, PP] += ks * eta
        k[TP, PP] += -ks * xi * eta
        k[ZC, ZP] += -ks
        k[ZC, TP] += ks * xi
        k[ZC, PP] += -ks * eta
        k[TC, ZP] += ks * x
        k[TC, TP] += -ks * x * xi
        k[TC, PP] += ks * x * eta
        k[PC, ZP] += -ks * y
        k[PC, TP] += ks * y * xi
        k[PC, PP] += -ks * y * eta
    return np.triu(k) + np.triu(k, 1).T


def test_stiffness_matrix_by_hand(model):
    """Every entry of K, including the pitch-roll products and the chassis-pallet coupling."""
    expected = _stiffness_by_hand()
    scale = np.abs(expected).max()
    np.testing.assert_allclose(model.K, expected, rtol=0, atol=1e-12 * scale)
    # spot values by hand: the pallet heave-roll term sum k eta and the chassis pitch-roll term
    eta = {c: y - Y_CM for c, (_, y) in CORNERS.items()}
    assert model.K[ZP, PP] == pytest.approx(sum(KS[c] * eta[c] for c in KS), rel=1e-12)
    assert model.K[TC, PC] == pytest.approx(
        -KP * sum(x * y for x, y in WHEELS.values())
        - sum(KS[c] * x * y for c, (x, y) in CORNERS.items()),
        rel=1e-12,
    )


def test_damping_and_road_input_matrices_by_hand(model):
    """C from the tyre and primary dampers (the MR dampers are not in C); the tyre (deflection
    ``z_w - h``) puts ``k_t h + c_t h'`` on its own wheel only."""
    expected = np.zeros((10, 10))
    for w, (x, y) in enumerate(WHEELS.values()):
        row = np.zeros(10)
        row[w], row[ZC], row[TC], row[PC] = -1.0, 1.0, -x, y
        expected += CP * np.outer(row, row)
        expected[w, w] += CT
    np.testing.assert_allclose(model.C, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    np.testing.assert_array_equal(model.B_k, np.vstack([KT * np.eye(4), np.zeros((6, 4))]))
    np.testing.assert_array_equal(model.B_c, np.vstack([CT * np.eye(4), np.zeros((6, 4))]))


@pytest.mark.parametrize("index, corner", list(enumerate(CORNERS)))
def test_each_damper_sits_at_its_corner(model, index, corner):
    """Damper k (corner order fl, fr, rl, rr) spans the pallet corner of that name: its
    extension is (pallet point - chassis point) at the corner's plan position."""
    x, y = CORNERS[corner]
    row = np.zeros(10)
    row[ZP], row[TP], row[PP] = 1.0, -(x - X_CM), y - Y_CM
    row[ZC], row[TC], row[PC] = -1.0, x, -y
    np.testing.assert_allclose(model.damper_rows[index], row, rtol=1e-12, atol=1e-15)
    spring = next(e for e in model.elements if e.name == f"secondary_{corner}")
    assert spring.stiffness == KS[corner]
    np.testing.assert_allclose(spring.row, row, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("index, corner", list(enumerate(WHEELS)))
def test_each_wheel_sits_at_its_corner(model, index, corner):
    """Wheel k carries the primary spring at its own plan position (left wheels at y > 0)."""
    x, y = WHEELS[corner]
    primary = next(e for e in model.elements if e.name == f"primary_{corner}")
    row = np.zeros(10)
    row[index], row[ZC], row[TC], row[PC] = -1.0, 1.0, -x, y
    np.testing.assert_allclose(primary.row, row, rtol=1e-12, atol=1e-15)
    tyre = next(e for e in model.elements if e.name == f"tyre_{corner}")
    np.testing.assert_array_equal(tyre.row, np.eye(10)[index])


def test_cargo_item_rows_by_hand(model):
    """An item's vertical displacement ``z_p - x theta_p + y phi_p`` at its position relative to
    the pallet's centre of mass."""
    for row, (name, (_, x, y)) in zip(model.item_rows(), ITEMS.items(), strict=True):
        xi, eta = CENTRE[0] + x - X_CM, CENTRE[1] + y - Y_CM
        assert model.items[name] == pytest.approx((xi, eta), rel=1e-12)
        expected = np.zeros(10)
        expected[ZP], expected[TP], expected[PP] = 1.0, -xi, eta
        np.testing.assert_allclose(row, expected, rtol=1e-12, atol=1e-15)


def test_static_tyre_loads_balance_weight_and_moments(model):
    """Statics of the whole truck: the four tyre loads carry the total weight (g = 9.80665 m/s^2,
    CGPM 1901) and balance its pitch and roll moments about the chassis centre of mass."""
    loads = model.static_tyre_load()
    weights = {"wheels": 4 * MW * G0, "chassis": MC * G0, "pallet": MP * G0}
    assert loads.sum() == pytest.approx(sum(weights.values()), rel=1e-12)
    x = np.array([p[0] for p in WHEELS.values()])
    y = np.array([p[1] for p in WHEELS.values()])
    # the wheels' own weights act at the wheels (their sum of x, y is not zero: A1 != A2)
    assert loads @ x == pytest.approx(MW * G0 * x.sum() + weights["pallet"] * X_CM, rel=1e-9)
    assert loads @ y == pytest.approx(weights["pallet"] * Y_CM, abs=1e-9 * loads.sum())
    np.testing.assert_allclose(
        -model.gravity_load(), G0 * np.array([MW] * 4 + [MC, 0, 0, MP, 0, 0]), rtol=1e-15
    )


def test_static_sag_of_each_secondary_spring(model):
    """Each secondary spring's sag is its share of the pallet's weight over its rate: the four
    spring forces ``k_i s_i`` sum to the pallet's weight and balance its moments about the
    pallet's centre of mass (the dampers carry no static load)."""
    sag = model.static_sag()
    forces = {c: KS[c] * sag[f"secondary_{c}"] for c in CORNERS}
    assert sum(forces.values()) == pytest.approx(MP * G0, rel=1e-12)
    assert sum(f * (CORNERS[c][0] - X_CM) for c, f in forces.items()) == pytest.approx(
        0.0, abs=1e-9 * MP * G0
    )
    assert sum(f * (CORNERS[c][1] - Y_CM) for c, f in forces.items()) == pytest.approx(
        0.0, abs=1e-9 * MP * G0
    )


def test_locked_modes_are_the_rigid_truck(model):
    """With the dampers locked the pallet moves with the chassis: the heave of the locked
    model's mass is the chassis' plus the pallet's (a rigid body of 3300 kg at the chassis'
    coordinates), so the locked transform keeps the kinetic energy of a pure chassis heave."""
    t = model._locked_transform()
    heave = np.zeros(7)
    heave[ZC] = 1.0
    assert heave @ (t.T @ model.M @ t) @ heave == pytest.approx(MC + MP, rel=1e-12)
    pitch = np.zeros(7)
    pitch[TC] = 1.0
    # a chassis pitch moves the pallet's centre of mass by -x_cm theta and pitches it too
    assert pitch @ (t.T @ model.M @ t) @ pitch == pytest.approx(IYC + MP * X_CM**2 + IYY, rel=1e-12)


def test_frequency_response_by_hand(model):
    """``(K - w^2 M + i w C)^-1 (B_k + i w B_c) 1`` (the steady state of a linear
    model under a unit four-post input) from the hand matrices, dampers as dashpots of
    1500 N s/m, tyre damping 300 N s/m: complex values, so that a sign of the damping or of
    the tyre's rate term shows in the phase."""
    m = np.zeros((10, 10))
    m[:4, :4] = MW * np.eye(4)
    m[ZC, ZC], m[TC, TC], m[PC, PC] = MC, IYC, IXC
    m[ZP, ZP], m[TP, TP], m[PP, PP] = MP, IYY, IXX
    m[TP, PP] = m[PP, TP] = -IXY
    c = np.zeros((10, 10))
    for w, (x, y) in enumerate(WHEELS.values()):
        row = np.zeros(10)
        row[w], row[ZC], row[TC], row[PC] = -1.0, 1.0, -x, y
        c += CP * np.outer(row, row)
        c[w, w] += CT
    for x, y in CORNERS.values():
        row = np.zeros(10)
        row[ZP], row[TP], row[PP] = 1.0, -(x - X_CM), y - Y_CM
        row[ZC], row[TC], row[PC] = -1.0, x, -y
        c += 1500.0 * np.outer(row, row)
    k = _stiffness_by_hand()
    frequencies = np.array([0.5, 1.3, 4.0, 11.0])
    response = model.frequency_response(frequencies, damper_damping=1500.0)
    for f, got in zip(frequencies, response, strict=True):
        omega = 2 * np.pi * f
        b = np.zeros(10, dtype=complex)
        b[:4] = KT + 1j * omega * CT
        expected = np.linalg.solve(k - omega**2 * m + 1j * omega * c, b)
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-12)


def test_locked_modes_are_those_of_the_rigid_pallet(model):
    """Locked dampers: the pallet moves as a rigid part of the chassis,
    ``z_p = z_c - x_cm theta_c + y_cm phi_c``, ``theta_p = theta_c``, ``phi_p = phi_c``; the
    seven frequencies are those of M and K reduced by that map, written here by hand."""
    t = np.zeros((10, 7))
    t[:7, :7] = np.eye(7)
    t[ZP, ZC], t[ZP, TC], t[ZP, PC] = 1.0, -X_CM, Y_CM
    t[TP, TC] = t[PP, PC] = 1.0
    eigenvalues = scipy.linalg.eigh(t.T @ _stiffness_by_hand() @ t, t.T @ model.M @ t)[0]
    locked = model.modes("locked")
    np.testing.assert_allclose(locked.frequencies, np.sqrt(eigenvalues) / (2 * np.pi), rtol=1e-9)
    shapes = locked.shapes
    np.testing.assert_allclose(
        shapes[ZP], shapes[ZC] - X_CM * shapes[TC] + Y_CM * shapes[PC], atol=1e-12
    )
    np.testing.assert_allclose(shapes[TP], shapes[TC], atol=1e-12)
    np.testing.assert_allclose(shapes[PP], shapes[PC], atol=1e-12)


def test_accumulator_preload_and_stiffness_in_the_static_sag():
    """Dampers with an accumulator (Spencer et al. 1997: k1 = 500 N/m, x0 = 0.143 m) carry
    ``k1 (d - x0)`` at rest, d the extension: the pallet's vertical balance reads
    ``sum_i (k_i + k1) s_i = m_p g - 4 k1 x0`` with s_i = -d_i the sag of corner i."""
    from cargoride.presets.spencer1997 import spencer1997

    model = build_model(configuration(spencer1997()))
    sag = model.static_sag()
    k1, x0 = 500.0, 0.143
    total = sum((KS[c] + k1) * sag[f"secondary_{c}"] for c in CORNERS)
    assert total == pytest.approx(MP * G0 - 4 * k1 * x0, rel=1e-12)


def test_sag_of_a_very_soft_spring_is_reported():
    """Every spring's sag is listed, however soft (here 0.5 N/m at one corner)."""
    config = configuration()
    soft = config.with_(secondary=config.secondary.with_(spring_stiffness=(0.5, 2e4, 2e4, 2e4)))
    sag = build_model(soft).static_sag()
    assert sorted(sag) == sorted(
        f"{kind}_{c}" for kind in ("tyre", "primary", "secondary") for c in CORNERS
    )


def test_modes_of_a_very_soft_pallet():
    """Undamped modes solve ``det(K - w^2 M) = 0``: with 50 N/m secondary springs the pallet's
    modes fall below 0.1 Hz (w^2 < 1) and are still ``sqrt(w^2) / 2 pi`` of the generalised
    eigenproblem, the dampers left out; the heave is about sqrt(4 k / m) / 2 pi."""
    config = configuration()
    soft = build_model(config.with_(secondary=config.secondary.with_(spring_stiffness=(50.0,) * 4)))
    omega2 = scipy.linalg.eigh(soft.K, soft.M)[0]
    modes = soft.modes("removed")
    # scipy.linalg.eigh on the package's K and M: checks the modal solver (K, M by hand above)
    np.testing.assert_allclose(modes.frequencies, np.sqrt(omega2) / (2 * np.pi), rtol=1e-9)
    assert omega2[0] < 1.0
    # arithmetic of the closed form only (no model value): the 0.1 Hz bound below has margin
    assert np.sqrt(4 * 50.0 / MP) / (2 * np.pi) == pytest.approx(0.0624, abs=1e-4)
    assert modes.frequencies[:2].max() < 0.1  # the pallet's heave and pitch


def test_table3_geometry_is_noted_and_layout_geometry_is_not():
    """The "paper-table3" geometry moves the centre of mass away from the layout's, and says so
    in the model's notes; the layout geometry adds no such note. Consistency check: the model's
    centre of mass against the configuration's own ``fixed_centre_of_mass``."""
    config = configuration()
    assert not any("paper-table3" in n for n in build_model(config).notes)
    fixed = build_model(config.with_(geometry="paper-table3"))
    assert fixed.pallet_centre_of_mass == pytest.approx(config.fixed_centre_of_mass)
    assert any("paper-table3" in n for n in fixed.notes)
