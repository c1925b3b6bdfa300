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
from cargoride.solver import kernel
from cargoride.solver.system import lqr_gains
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


def plain_bisection(p, desired, x, x_dot, y, z):
    """The inverse of the damper's force in the current, written out: halve ``[0, I_max]``
    until it is at most 1e-9 I_max wide, keeping the half whose ends' forces bracket the
    desired one; its midpoint."""
    low, high = 0.0, I_MAX
    f_low = spencer_rates(p, x, x_dot, y, z, low)[0] - desired
    while high - low > 1e-9 * I_MAX:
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
