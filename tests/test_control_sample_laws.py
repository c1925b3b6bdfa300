"""One controller sample (``kernel.sample_laws``) against each law's definition by hand.

The truck of ``tests/test_control_integrator.py`` (its dampers linear dashpots whose damping
rate is linear in the current) at random states: what each damper's law commands from the
pallet's and the chassis' velocities at its mount, the pallet's acceleration there, the
extension rate and the measured force, each computed here from the damper rows, with the
rules as published: on-off skyhook ``I_max`` if ``v_s v_rel >= 0`` (Karnopp, Crosby & Harwood
1974) and its continuous form ``clip(c_sky |v_s| / F_ref I_max, 0, I_max)``; groundhook
``I_max`` if ``-v_u v_rel >= 0`` (Valasek et al. 1997); hybrid on ``sigma = alpha v_s -
(1 - alpha) v_u`` (Goncalves & Ahmadian 2003); ADD ``I_max`` if ``a_s v_rel > 0`` (Savaresi et
al. 2005) and the mixed SH-ADD rule (Savaresi & Spelta 2007); clipped-optimal ``I_max`` if
``(f_c - f) f > 0`` with ``f_c = -K [q, v]`` (Dyke, Spencer, Sain & Carlson 1996); force
tracking: the current at which the dashpot ``F = c(I) v_rel`` gives ``f_c``, solved in closed
form, ``I = (f_c / v_rel - c_off) I_max / (c_on - c_off)`` clipped to ``[0, I_max]``. Quick
without the compiler (mutation testing, docs/reliability.md §9).
"""

from __future__ import annotations

import numpy as np
import pytest

from cargoride.control import FEEDBACK_LAWS, SENSORS, ControlLaw, Sensor
from cargoride.damper.spencer import spencer_rates
from cargoride.presets.paper import paper_configuration
from cargoride.road import BumpRoad
from cargoride.solver import kernel
from cargoride.solver.system import lqr_gains, pack_system
from cargoride.vehicle.assembly import build_model
from tests.test_control_integrator import C_OFF, C_ON, I_MAX, PALLET, RATE, system_of, truck

N = kernel.N_DOF


def by_hand(law: str, control: ControlLaw, model, x, dx, force) -> np.ndarray:
    """The unlimited command of each damper at state ``x`` with rates ``dx`` and damper
    forces ``force`` [N] (tension positive)."""
    rows = model.damper_rows
    v, a = x[N : 2 * N], dx[N : 2 * N]
    v_rel = rows @ v  # pallet side minus chassis side
    v_s = rows[:, PALLET:] @ v[PALLET:]
    v_u = v_s - v_rel
    a_s = rows[:, PALLET:] @ a[PALLET:]
    on = np.full(4, I_MAX)
    if law == "skyhook":
        return np.where(v_s * v_rel >= 0.0, on, 0.0)
    if law == "skyhook_continuous":
        level = np.clip(control.c_sky * np.abs(v_s) / control.f_ref * I_MAX, 0.0, I_MAX)
        return np.where(v_s * v_rel >= 0.0, level, 0.0)
    if law == "groundhook":
        return np.where(-v_u * v_rel >= 0.0, on, 0.0)
    if law == "hybrid":
        sigma = control.alpha * v_s - (1.0 - control.alpha) * v_u
        return np.where(sigma * v_rel >= 0.0, on, 0.0)
    add = np.where(a_s * v_rel > 0.0, on, 0.0)
    if law == "add":
        return add
    if law == "sh_add":
        sky = np.where(v_s * v_rel >= 0.0, on, 0.0)
        return np.where(a_s**2 <= control.crossover**2 * v_s**2, sky, add)
    desired = -lqr_gains(model, control) @ x[: 2 * N]
    if law == "clipped_optimal":
        return np.where((desired - force) * force > 0.0, on, 0.0)
    assert law == "force_tracking"
    current = (desired / v_rel - C_OFF) * I_MAX / (C_ON - C_OFF)
    return np.clip(current, 0.0, I_MAX)


def random_state(rng, model):
    x = np.zeros(kernel.N_STATE)
    x[: 2 * N] = rng.normal(0.0, 0.01, 2 * N)
    x[N : 2 * N] *= 30.0  # velocities of about 0.3 m/s
    x[kernel.Y0 : kernel.Y0 + 4] = model.damper_rows @ x[:N]  # a dashpot's y is its stroke
    dx = rng.normal(0.0, 5.0, kernel.N_STATE)
    force = rng.normal(0.0, 2000.0, 4)
    return x, dx, force


@pytest.mark.parametrize("law", FEEDBACK_LAWS)
def test_one_sample_gives_each_laws_definition(law):
    """Eight random states: the laws' outputs (``commands[4:8]``) are the definitions by hand,
    the held commands (``commands[:4]``) the same with no slew limit, the sample counter
    advanced, the return value whether a command differs from the one held (0 A), and both
    0 A and a current seen."""
    model, _ = truck()
    control = ControlLaw(law, rate=RATE, c_sky=3000.0, alpha=0.3, crossover=15.0)
    system = system_of(control)
    rng = np.random.default_rng(list(FEEDBACK_LAWS).index(law))
    on = 0
    for n in range(8):
        x, dx, force = random_state(rng, model)
        work = kernel.new_work(system)
        work[kernel.SAMPLE] = n
        work[8:12] = -force  # the right-hand side leaves minus the damper forces there
        commands = np.full(8, np.nan)
        changed = kernel.sample_laws(x, dx, system, work, commands)
        expected = by_hand(law, control, model, x, dx, force)
        # the published rules of the module docstring, by hand; the tolerance is rounding
        np.testing.assert_allclose(commands[4:], expected, rtol=1e-9, atol=1e-8 * I_MAX)
        np.testing.assert_array_equal(commands[:4], commands[4:])
        assert work[kernel.SAMPLE] == n + 1
        assert changed == bool(np.any(commands[:4] != 0.0))
        on += np.count_nonzero(commands[4:])
    assert 0 < on < 32  # both outcomes were seen (coverage, not physics)


def test_the_slew_limit_clips_each_change_to_its_step():
    """A slew rate of 500 A/s at 1 kHz: the held command moves at most 0.5 A from the one
    held (1 A) towards the law's (0 or 2 A); the law's own output is kept unlimited."""
    model, _ = truck()
    control = ControlLaw("skyhook", rate=RATE, slew_rate=500.0)
    system = system_of(control)
    rng = np.random.default_rng(11)
    x, dx, force = random_state(rng, model)
    work = kernel.new_work(system)
    work[kernel.COMMAND : kernel.COMMAND + 4] = 1.0
    commands = np.empty(8)
    assert kernel.sample_laws(x, dx, system, work, commands)
    expected = by_hand("skyhook", control, model, x, dx, force)
    np.testing.assert_array_equal(commands[4:], expected)
    np.testing.assert_array_equal(commands[:4], np.where(expected > 0.0, 1.5, 0.5))
    kernel.hold_commands(x, system, work, commands)  # no coil lag: the current jumps
    np.testing.assert_array_equal(work[kernel.COMMAND : kernel.COMMAND + 4], commands[:4])
    np.testing.assert_array_equal(x[kernel.U0 : kernel.U0 + 4], commands[:4])
    row = np.zeros(kernel.N_RECORD)
    kernel.record_command(row, work)
    np.testing.assert_array_equal(row[kernel.N_STATE :], expected)


@pytest.mark.parametrize("law", [*FEEDBACK_LAWS, "constant", "schedule"])
def test_the_rates_are_read_only_by_the_laws_that_need_them(law):
    """ADD and SH-ADD read the pallet's acceleration, clipped-optimal the damper force: only
    they need a right-hand side at a sample, whichever damper has the law."""
    needs = law in ("add", "sh_add", "clipped_optimal")
    kwargs = {"schedule": ((0.0, 1.0),)} if law == "schedule" else {}
    system = system_of(ControlLaw(law, rate=RATE, **kwargs))
    assert kernel.laws_need_rates(system) == needs
    control = int(system[kernel.S_CONTROL])
    for k in range(3):  # the law on the last damper only
        system[control + k * kernel.N_CONTROL] = kernel.LAW_CONSTANT
    assert kernel.laws_need_rates(system) == needs


@pytest.mark.parametrize("delay", [1, 2])
def test_a_delayed_sensor_of_the_last_damper_uses_its_own_buffer(delay):
    """A delay of 1 or 2 samples on the force sensor of damper 3 (the last buffer): its output
    is the input that many samples before (the first sample's before that), and no slot before
    the delay buffers changes."""
    sensor = Sensor(delay=delay / RATE)
    control = ControlLaw("skyhook", rate=RATE, sensors={"force": sensor})
    system = system_of(control)
    work = kernel.new_work(system)
    before = work[: kernel.RING].copy()
    c = int(system[kernel.S_CONTROL]) + 3 * kernel.N_CONTROL
    signal = np.arange(1.0, 11.0)
    index = SENSORS.index("force")
    out = [kernel.sense(system, c, work, 3, index, v, n) for n, v in enumerate(signal)]
    np.testing.assert_array_equal(out, np.r_[np.full(delay, signal[0]), signal[:-delay]])
    np.testing.assert_array_equal(work[: kernel.RING], before)


def plain_bisection(p, desired, x, x_dot, y, z, i_max=I_MAX):
    """The inverse of the damper's force in the current, written out: halve ``[0, I_max]``
    until it is at most 1e-9 I_max wide, keeping the half whose ends' forces bracket the
    desired one; its midpoint."""
    low, high = 0.0, i_max
    f_low = spencer_rates(p, x, x_dot, y, z, low)[0] - desired
    while high - low > 1e-9 * i_max:
        mid = 0.5 * (low + high)
        f_mid = spencer_rates(p, x, x_dot, y, z, mid)[0] - desired
        if (f_mid < 0.0) == (f_low < 0.0):
            low, f_low = mid, f_mid
        else:
            high = mid
    return 0.5 * (low + high)


def test_the_inverse_model_stops_halving_at_its_tolerance():
    """``track_force`` on the switched dashpot, desired forces inside its range: the
    bisection's own midpoint, bit for bit, and within 1e-9 I_max of the closed-form current."""
    model, _ = truck()
    p = model.dampers[0].pack()
    rng = np.random.default_rng(3)
    for _ in range(20):
        x_dot = rng.uniform(0.05, 0.5) * rng.choice([-1.0, 1.0])
        share = rng.uniform(0.05, 0.95)
        desired = (C_OFF + share * (C_ON - C_OFF)) * x_dot
        got = kernel.track_force(p, desired, I_MAX, 0.0, x_dot, 0.0, 0.0)
        assert got == plain_bisection(p, desired, 0.0, x_dot, 0.0, 0.0)
        assert got == pytest.approx(share * I_MAX, abs=1e-9 * I_MAX)
    # no extension rate: the dashpot's force is 0 at every current, no current is nearer
    # the desired force than another, and the inverse takes the least, 0 A
    assert kernel.track_force(p, 500.0, I_MAX, 0.0, 0.0, 0.0, 0.0) == 0.0
    for x_dot in (0.2, -0.2):  # the desired force exactly at I_max: still the bisection's
        desired = spencer_rates(p, 0.0, x_dot, 0.0, 0.0, I_MAX)[0]
        got = kernel.track_force(p, desired, I_MAX, 0.0, x_dot, 0.0, 0.0)
        assert got == plain_bisection(p, desired, 0.0, x_dot, 0.0, 0.0)


def test_the_inverse_model_at_its_bracket_ends():
    """``track_force`` where the bisection has nothing to halve: a desired force equal to the
    force at 0 A (0 A exactly), equal to the force at the first midpoint I_max / 2 (that
    midpoint exactly), and desired forces outside the dashpot's range by less than 1 N, where
    the product of the two ends' misses is below 1 N^2 (the nearer bound, exactly)."""
    model, _ = truck()
    p = model.dampers[0].pack()
    for x_dot in (0.2, -0.2):
        at_zero = spencer_rates(p, 0.0, x_dot, 0.0, 0.0, 0.0)[0]
        assert kernel.track_force(p, at_zero, I_MAX, 0.0, x_dot, 0.0, 0.0) == 0.0
        at_half = spencer_rates(p, 0.0, x_dot, 0.0, 0.0, 0.5 * I_MAX)[0]
        assert kernel.track_force(p, at_half, I_MAX, 0.0, x_dot, 0.0, 0.0) == 0.5 * I_MAX
    # 1e-4 m/s: the dashpot gives C_OFF 1e-4 = 0.03 N at 0 A and C_ON 1e-4 = 0.6 N at I_max
    x_dot = 1e-4
    assert kernel.track_force(p, 0.0, I_MAX, 0.0, x_dot, 0.0, 0.0) == 0.0  # misses 0.03, 0.6
    assert kernel.track_force(p, 1.0, I_MAX, 0.0, x_dot, 0.0, 0.0) == I_MAX  # -0.97, -0.4


def test_force_tracking_inverts_each_dampers_own_spencer_model():
    """Force tracking on the paper's Spencer dampers (whose force depends on their internal
    states y and z, Spencer et al. 1997 eqs. 1-3): each damper's current is the written-out
    bisection of its own model at its own extension, rate, y and z, towards its own desired
    force ``f_c = -K [q, v]`` (Dyke et al. 1996)."""
    model = build_model(paper_configuration("A", "layout"))
    control = ControlLaw("force_tracking", rate=RATE)
    system = pack_system(model, BumpRoad(distance=1000.0).compile(model.wheelbase, 2.0),
                         np.zeros(4), control=control)  # fmt: skip
    i_max = system[int(system[kernel.S_CONTROL]) + 1]
    rng = np.random.default_rng(5)
    x = np.zeros(kernel.N_STATE)
    x[: 2 * N] = rng.normal(0.0, 0.01, 2 * N)
    x[kernel.Z0 : kernel.Z0 + 4] = rng.normal(0.0, 0.005, 4)  # a different z each
    desired = -lqr_gains(model, control) @ x[: 2 * N]
    stroke, rate = model.damper_rows @ x[:N], model.damper_rows @ x[N : 2 * N]
    for k in range(4):  # y, on which the force is affine (eq. 1): f_c midway between the ends'
        p = model.dampers[k].pack()
        mean = [sum(spencer_rates(p, stroke[k], rate[k], y, x[kernel.Z0 + k], i)[0]
                    for i in (0.0, i_max)) / 2 for y in (0.0, 1e-3)]  # fmt: skip
        x[kernel.Y0 + k] = 1e-3 * (desired[k] - mean[0]) / (mean[1] - mean[0])
    states = [(stroke[k], rate[k], x[kernel.Y0 + k], x[kernel.Z0 + k]) for k in range(4)]
    for k in range(4):  # so each desired force lies inside its damper's range
        ends = [spencer_rates(model.dampers[k].pack(), *states[k], i)[0] for i in (0.0, i_max)]
        assert (ends[0] - desired[k]) * (ends[1] - desired[k]) < 0.0, k
    work = kernel.new_work(system)
    commands = np.empty(8)
    kernel.sample_laws(x, np.zeros(kernel.N_STATE), system, work, commands)
    for k in range(4):
        expected = plain_bisection(model.dampers[k].pack(), desired[k], *states[k], i_max)
        assert commands[4 + k] == expected, k
    assert len(set(commands[4:])) == 4  # four different currents: each damper's own inverse


def test_sensors_act_on_the_laws_inputs_at_each_sample():
    """A one-sample delay on the pallet's velocity sensor (``v_s``) under continuous skyhook,
    whose command ``clip(c_sky |v_s| / F_ref I_max, 0, I_max)`` if ``v_s v_rel >= 0`` shows
    the sensed value itself (Karnopp et al. 1974): at the second sample each damper's law sees
    the first sample's ``v_s`` and the second's ``v_rel``; with ideal sensors, the second's
    own."""
    model, _ = truck()
    delayed = ControlLaw("skyhook_continuous", rate=RATE, c_sky=3000.0,
                         sensors={"v_s": Sensor(delay=1.0 / RATE)})  # fmt: skip
    ideal = ControlLaw("skyhook_continuous", rate=RATE, c_sky=3000.0)
    rows = model.damper_rows
    rng = np.random.default_rng(8)
    first = second = None
    while first is None or not (second[1] * second[2] >= 0.0).all():  # every damper on twice
        x0, dx0, _ = random_state(rng, model)
        x1, dx1, _ = random_state(rng, model)
        first = (x0, rows[:, PALLET:] @ x0[N + PALLET : 2 * N], rows @ x0[N : 2 * N])
        second = (x1, first[1], rows @ x1[N : 2 * N])
        if not (first[1] * first[2] >= 0.0).all():
            first = None
    for control, v_s in ((delayed, first[1]), (ideal, rows[:, PALLET:] @ x1[N + PALLET : 2 * N])):
        system = system_of(control)
        work = kernel.new_work(system)
        commands = np.empty(8)
        for x, dx in ((x0, dx0), (x1, dx1)):
            kernel.sample_laws(x, dx, system, work, commands)
            kernel.hold_commands(x, system, work, commands)
        v_rel = second[2]
        expected = np.where(v_s * v_rel >= 0.0,
                            np.clip(3000.0 * np.abs(v_s) / control.f_ref * I_MAX, 0.0, I_MAX),
                            0.0)  # fmt: skip
        np.testing.assert_allclose(commands[4:], expected, rtol=1e-12)


def test_the_schedule_takes_each_points_value_at_its_time():
    """A schedule passes through its points: at a point's time its value exactly, also where
    interpolating from the neighbour, ``v_a + 1.0 (v_b - v_a)``, rounds off ``v_b``
    (``1.8 + (0.06 - 1.8) = 0.06000000000000005``)."""
    points = ((0.0, 1.8), (0.01, 0.06), (0.02, 1.87), (0.03, 0.84))
    system = system_of(ControlLaw("schedule", rate=RATE, schedule=points))
    for t, value in points:
        assert kernel.scheduled(system, t) == value, t
