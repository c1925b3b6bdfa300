"""The compiled right-hand side against values written out here (docs/model.md).

The asymmetric truck of ``test_assembly_independent`` (tyre damping above zero) with hand
rows for every damper; Spencer's equations (Spencer et al. 1997, eqs. 1-3, with their Table 1
parameters); and the independent numpy right-hand side (``solver/reference.py``) for every road
kind with tyre damping, so that the road-rate term counts.
"""

from __future__ import annotations

import numpy as np
import pytest

from cargoride.control import ControlLaw, Sensor
from cargoride.damper.spencer import CurrentLaw
from cargoride.presets.spencer1997 import spencer1997
from cargoride.road import BumpRoad, FourPostRig, HarmonicRoad, ISO8608Road, MeasuredRoad
from cargoride.solver.kernel import (
    IDEAL,
    LAW_OUTPUT,
    N_DAMPER,
    N_STATE,
    accumulate_metrics,
    coil_rate,
    new_work,
    outputs,
    rhs,
)
from cargoride.solver.metrics_layout import new_metrics
from cargoride.solver.reference import numpy_rhs
from cargoride.solver.system import pack_system, road_heights, unpack_system
from cargoride.vehicle import build_model
from tests.conftest import dashpot
from tests.test_assembly_independent import (
    CORNERS,
    CT,
    KT,
    MW,
    PP,
    TP,
    X_CM,
    Y_CM,
    ZP,
    configuration,
)

C_DAMPER = 1000.0  # the dashpots of configuration() [N s/m]
PC, TC, ZC = 6, 5, 4

MEASURED = MeasuredRoad(
    tuple(np.arange(0.0, 80.0, 0.1)),
    tuple(0.02 * np.sin(np.arange(0.0, 80.0, 0.1) / 1.7)),
    tuple(0.015 * np.cos(np.arange(0.0, 80.0, 0.1) / 2.3)),
    speed=7.0,
)
ROADS = {
    "harmonic": HarmonicRoad(),
    "bump": BumpRoad(distance=0.5),
    "iso": ISO8608Road(seed=5),
    "measured": MEASURED,
    "rig": FourPostRig(0.01, 2.0),
}


def _hand_row(corner: str) -> np.ndarray:
    x, y = CORNERS[corner]
    row = np.zeros(10)
    row[ZP], row[TP], row[PP] = 1.0, -(x - X_CM), y - Y_CM
    row[ZC], row[TC], row[PC] = -1.0, x, -y
    return row


def _rhs(system, t, x):
    dx, work = np.empty(N_STATE), new_work(system)
    rhs(t, x, dx, system, work)
    return dx, work


@pytest.mark.parametrize("name", list(ROADS))
def test_compiled_rhs_equals_numpy_rhs_with_tyre_damping(name):
    """Spencer dampers (Table 1 of Spencer et al. 1997) at 1.2 V, tyre damping 300 N s/m, random
    states and times: the compiled kernel equals the numpy version of the model to 1e-10."""
    model = build_model(configuration(spencer1997()))
    assert model.config.truck.tyre_damping == CT > 0
    road = ROADS[name].compile(model.wheelbase, 8.0)
    system = pack_system(model, road, np.full(4, 1.2))
    unpacked = unpack_system(system)
    rng = np.random.default_rng(7)
    for _ in range(10):
        x = rng.normal(scale=0.02, size=N_STATE)
        x[28:32] = rng.uniform(0.0, 2.25, 4)
        t = rng.uniform(0.1, 8.0)
        dx, _ = _rhs(system, t, x)
        np.testing.assert_allclose(dx, numpy_rhs(t, x, unpacked), rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("name", list(ROADS))
def test_road_enters_through_the_tyres_only(name):
    """At rest (q = v = 0, dashpots unloaded) the only forces are the tyres' ``k_t h + c_t h'``
    on their own wheels: ``a_w = (k_t h_w + c_t h'_w) / m_w``, every body at rest."""
    model = build_model(configuration())
    road = ROADS[name].compile(model.wheelbase, 8.0)
    system = pack_system(model, road, np.zeros(4))
    rates = []
    for t in (0.37, 1.3, 2.9, 5.55):
        h, hd = road_heights(road, np.array([t]))
        rates.append(hd)
        dx, work = _rhs(system, t, np.zeros(N_STATE))
        np.testing.assert_allclose(dx[10:14], (KT * h[0] + CT * hd[0]) / MW, rtol=1e-12)
        np.testing.assert_array_equal(dx[14:20], 0.0)
        np.testing.assert_array_equal(work[0:4], h[0])
        np.testing.assert_array_equal(work[4:8], hd[0])
    assert np.any(np.array(rates) != 0.0)


def test_each_damper_force_acts_at_its_corner():
    """Pallet pitch and roll rates stroke each dashpot at its corner, ``J_k v`` with the hand
    rows; its force ``c J_k v`` adds ``-J_k^T F_k`` to the generalised forces: the
    accelerations are ``-M^-1 sum_k J_k^T F_k`` (no spring is deflected, C holds no pallet
    term)."""
    model = build_model(configuration())
    system = pack_system(model, BumpRoad(distance=100.0).compile(model.wheelbase, 1.0), np.zeros(4))
    x = np.zeros(N_STATE)
    x[10 + TP], x[10 + PP], x[10 + ZC] = 0.05, -0.08, 0.03
    dx, work = _rhs(system, 0.2, x)
    rows = np.array([_hand_row(c) for c in CORNERS])
    rates = rows @ x[10:20]
    np.testing.assert_allclose(dx[20:24], rates, rtol=1e-12)  # a dashpot's y follows x
    np.testing.assert_array_equal(dx[24:32], 0.0)  # no Bouc-Wen z; eta = 0: currents held
    np.testing.assert_allclose(-work[8:12], C_DAMPER * rates, rtol=1e-12)
    generalised = -rows.T @ (C_DAMPER * rates) - model.C @ x[10:20]
    np.testing.assert_allclose(dx[10:20], np.linalg.solve(model.M, generalised), rtol=1e-10)
    # each corner's own stroke rate: the left corners rise with the roll rate; fl - fr is
    # phi_dot times the corners' lateral spacing 0.5 + 0.7 m (rigid-body kinematics)
    assert rates[0] - rates[1] == pytest.approx(-0.08 * (0.5 + 0.7), rel=1e-12)


@pytest.mark.parametrize("eta", [0.5, 190.0])
def test_coil_rate_is_the_first_order_command_filter(eta):
    """Spencer et al. (1997), the command filter u_dot = -eta (u - v), for a slow coil (0.5 1/s) and
    Table 1's 190 1/s; with eta = 0 (no lag) no rate, the current is set to its command."""
    for u, command in ((2.0, 0.5), (0.25, 1.75), (1.0, 1.0)):
        assert coil_rate(eta, u, command) == pytest.approx(-eta * (u - command), rel=1e-15)
        assert coil_rate(0.0, u, command) == 0.0


@pytest.mark.parametrize("beta", [3.63e6, 1.0e6])
def test_spencer_equations_in_the_kernel(beta):
    """Spencer et al. (1997), eqs. 1-3 with their Table 1 parameters (and once with beta apart
    from gamma, so that the two shape parameters cannot stand for each other) at voltage u
    (linear laws p = p_a + p_b u): F = c1 y_dot + k1 (x - x0);
    y_dot = (alpha z + c0 x_dot + k0 (x - y)) / (c0 + c1);
    z_dot = -gamma |x_dot - y_dot| z |z| - beta (x_dot - y_dot) z^2 + A (x_dot - y_dot);
    the command filter u_dot = -eta (u - v) with eta = 190 1/s, and the voltage held to
    0 .. 2.25 V in the laws."""
    model = build_model(configuration(spencer1997().with_(beta=CurrentLaw.constant(beta))))
    command = np.array([0.5, 1.0, 2.25, 0.0])
    system = pack_system(model, BumpRoad(distance=100.0).compile(model.wheelbase, 1.0), command)
    rng = np.random.default_rng(3)
    x = np.zeros(N_STATE)
    x[:20] = rng.normal(scale=0.01, size=20)
    x[20:24] = (0.001, -0.002, 0.0005, 0.003)
    x[24:28] = (0.004, -0.006, 0.001, 0.0)
    x[28:32] = (0.3, 1.4, 3.0, -0.2)  # above and below the voltage range
    dx, work = _rhs(system, 0.1, x)
    rows = np.array([_hand_row(c) for c in CORNERS])
    stroke, rate = rows @ x[:10], rows @ x[10:20]
    for k in range(4):
        u = min(max(x[28 + k], 0.0), 2.25)
        alpha, c0, c1 = 14000.0 + 69500.0 * u, 2100.0 + 350.0 * u, 28300.0 + 295.0 * u
        k0, gamma, a, k1, x0 = 4690.0, 3.63e6, 301.0, 500.0, 0.143
        y, z = x[20 + k], x[24 + k]
        y_dot = (alpha * z + c0 * rate[k] + k0 * (stroke[k] - y)) / (c0 + c1)
        r = rate[k] - y_dot
        z_dot = -gamma * abs(r) * z * abs(z) - beta * r * z**2 + a * r
        force = c1 * y_dot + k1 * (stroke[k] - x0)
        assert dx[20 + k] == pytest.approx(y_dot, rel=1e-12)
        assert dx[24 + k] == pytest.approx(z_dot, rel=1e-10, abs=1e-14)
        assert -work[8 + k] == pytest.approx(force, rel=1e-12)
        assert dx[28 + k] == pytest.approx(-190.0 * (x[28 + k] - command[k]), rel=1e-12)


def test_outputs_per_corner_and_lift_off():
    """outputs() gives each damper's stroke J_k q, rate J_k v and tension at its own corner and
    the road under each wheel; accumulate_metrics flags the first sample at which a tyre's
    force ``static load - k_t (z_w - h)`` turns tensile and keeps each tyre's largest
    extension ``z_w - h``."""
    model = build_model(configuration())
    road = HarmonicRoad(0.02, 4.0, 3.0).compile(model.wheelbase, 1.0)
    system = pack_system(model, road, np.zeros(4))
    loads = model.static_tyre_load()
    t = np.array([0.1, 0.2, 0.3, 0.4])
    x = np.zeros((4, N_STATE))
    rng = np.random.default_rng(1)
    x[:, :20] = rng.normal(scale=0.01, size=(4, 20))
    h_road, _ = road_heights(road, t)
    lift = loads[2] / KT + 1e-3  # wheel rl lifts off at sample 2 and after
    x[2:, 2] = h_road[2:, 2] + lift
    x[:, :2] = h_road[:, :2] - 0.01
    x[:, 3] = h_road[:, 3] - 0.01
    n = t.size
    acc, force = np.empty((n, 10)), np.empty((n, 4))
    stroke, velocity, h, hd = (np.empty((n, 4)) for _ in range(4))
    outputs(t, x, system, acc, force, stroke, velocity, h, hd)
    rows = np.array([_hand_row(c) for c in CORNERS])
    np.testing.assert_allclose(stroke, x[:, :10] @ rows.T, rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(velocity, x[:, 10:20] @ rows.T, rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(force, C_DAMPER * velocity, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(h, h_road)
    np.testing.assert_array_equal(hd, road_heights(road, t)[1])
    metrics = new_metrics(1, 0)[0]
    accumulate_metrics(t, x, n, 10, system, np.zeros((0, 10)), 0, metrics)
    np.testing.assert_array_equal(metrics[16:20], [np.inf, np.inf, 12, np.inf])
    np.testing.assert_allclose(metrics[12:16], np.max(x[:, :4] - h_road, axis=0), rtol=1e-15)
    assert metrics[14] == pytest.approx(lift, rel=1e-12)


def test_a_tyre_at_exactly_zero_load_has_not_lifted_off():
    """Lift-off is a tensile tyre force, ``static load - k_t (z_w - h) < 0``: at a tyre force of
    exactly 0 N (k_t = 2^16 N/m, so that ``k_t (load / k_t)`` is exact) the tyre still touches."""
    config = configuration()
    model = build_model(config.with_(truck=config.truck.with_(tyre_stiffness=65536.0)))
    system = pack_system(model, BumpRoad(distance=100.0).compile(model.wheelbase, 1.0), np.zeros(4))
    loads = model.static_tyre_load()
    x = np.zeros((2, N_STATE))
    x[0, :4] = loads / 65536.0  # zero force on every tyre
    x[1, :4] = loads / 65536.0 + np.array([0.0, 1e-6, 0.0, 0.0])  # fr just off the road
    assert np.all(loads - 65536.0 * x[0, :4] == 0.0)
    metrics = new_metrics(1, 0)[0]
    accumulate_metrics(np.array([0.0, 0.1]), x, 2, 0, system, np.zeros((0, 10)), 0, metrics)
    np.testing.assert_array_equal(metrics[16:20], [np.inf, 1, np.inf, np.inf])


def test_each_corner_uses_its_own_damper():
    """Four different dashpots (1000, 1500, 2000, 2500 N s/m, corner order): each damper's
    tension is its own ``c_k J_k v``."""
    config = configuration()
    rates = (1000.0, 1500.0, 2000.0, 2500.0)
    dampers = tuple(dashpot(c) for c in rates)
    model = build_model(config.with_(secondary=config.secondary.with_(dampers=dampers)))
    system = pack_system(model, BumpRoad(distance=100.0).compile(model.wheelbase, 1.0), np.zeros(4))
    x = np.zeros(N_STATE)
    x[10 + PP], x[10 + ZP] = 0.04, 0.02
    _, work = _rhs(system, 0.2, x)
    stroke_rates = np.array([_hand_row(c) for c in CORNERS]) @ x[10:20]
    np.testing.assert_allclose(-work[8:12], np.array(rates) * stroke_rates, rtol=1e-12)


def test_metrics_of_hand_states_reduce_the_outputs():
    """Consistency check: accumulate_metrics on given states: the peak force over the dampers
    (the fl dashpot, ten times the others, carries it), a tyre lifting off at the very first
    sample, and the peak and sum of squares of each of three item rows, all equal to numpy's
    reduction of outputs() on the same states (outputs() is checked by hand above)."""
    config = configuration()
    dampers = tuple(dashpot(c) for c in (10 * C_DAMPER, C_DAMPER, C_DAMPER, C_DAMPER))
    model = build_model(config.with_(secondary=config.secondary.with_(dampers=dampers)))
    road = BumpRoad(distance=100.0).compile(model.wheelbase, 1.0)  # flat under the wheels
    system = pack_system(model, road, np.zeros(4))
    rng = np.random.default_rng(8)
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.4])
    x = np.zeros((t.size, N_STATE))
    x[:, :20] = rng.normal(scale=0.01, size=(t.size, 20))
    x[:, ZC] = 0.5  # chassis heave far above every other coordinate
    x[:, 28:32] = rng.uniform(0.0, 2.0, size=(t.size, 4))  # the coil currents [A]
    x[0, 0] = model.static_tyre_load()[0] / KT + 1e-3  # fl lifts off at sample 0
    n = t.size
    acc, force = np.empty((n, 10)), np.empty((n, 4))
    stroke, velocity, h, hd = (np.empty((n, 4)) for _ in range(4))
    outputs(t, x, system, acc, force, stroke, velocity, h, hd)
    assert np.argmax(np.max(np.abs(force), axis=0)) == 0
    rows = rng.normal(size=(3, 10))
    metrics = new_metrics(1, 1)[0]
    accumulate_metrics(t, x, n, 0, system, rows, 3, metrics)
    assert metrics[7] == np.max(np.abs(force))
    np.testing.assert_array_equal(metrics[16:20], [0, np.inf, np.inf, np.inf])
    np.testing.assert_array_equal(metrics[12:16], np.max(x[:, :4] - h, axis=0))
    np.testing.assert_allclose(metrics[20:24], np.sum(x[:, 28:32] ** 2, axis=0), rtol=1e-12)
    item = acc @ rows.T
    np.testing.assert_allclose(metrics[24::2], np.max(np.abs(item), axis=0), rtol=1e-12)
    np.testing.assert_allclose(metrics[25::2], np.sum(item**2, axis=0), rtol=1e-12)


@pytest.mark.parametrize(
    ("sensors", "ideal"),
    [
        ({}, True),
        ({"v_s": Sensor(noise=0.01)}, False),  # the first sensor, noise below 1
        ({"force": Sensor(cutoff=50.0)}, False),  # the last sensor, a low-pass
        ({"a_s": Sensor(delay=0.001)}, False),  # a delay of one sample at 1 kHz
        ({"stroke": Sensor(delay=0.002)}, False),
        ({"v_rel": Sensor(noise=0.5)}, False),
    ],
)
def test_new_work_holds_each_command_and_flags_the_dampers_with_ideal_sensors(
    paper_a, sensors, ideal
):
    """``new_work`` (solver/kernel.py): until the first controller sample each damper's
    recorded command is its own initial command (0.1, 0.2, 0.3, 0.4 A here); a damper whose
    sensors have no noise, no low-pass and no delay is flagged ideal (its samples skip
    ``sense``), one with any of them is not."""
    model = build_model(paper_a)
    road = BumpRoad().compile(model.wheelbase, 1.0)
    commands = np.array([0.1, 0.2, 0.3, 0.4])
    law = ControlLaw("skyhook", sensors=sensors)
    work = new_work(pack_system(model, road, commands, control=law))
    np.testing.assert_array_equal(work[LAW_OUTPUT : LAW_OUTPUT + N_DAMPER], commands)
    flags = work[IDEAL : IDEAL + N_DAMPER]
    assert (flags != 0.0).all() if ideal else (flags == 0.0).all()
