"""The controller's samples inside the integrator's steps (solver/dopri5.py) against closed forms.

A truck whose dampers are linear dashpots with a damping rate that follows the held current,
``c(I) = C_OFF + (C_ON - C_OFF) I / I_MAX``, and no coil lag, is a linear system between two
controller samples: ``x(t) = expm(A(I_k) (t - t_k)) x(t_k)`` on ``[t_k, t_(k+1))``, with ``I_k``
the law's definition applied by hand to the exact state at ``t_k`` (on-off skyhook, Karnopp,
Crosby, Harwood 1974: ``I_max`` if ``v_s v_rel >= 0``; the acceleration-driven damper,
Savaresi et al. 2005: ``I_max`` if ``a_s v_rel > 0``, the acceleration under the command held
before the sample). A coil of lag rate ``eta`` on a schedule follows the first-order filter's
closed form ``u = I_k + (u_k - I_k) exp(-eta (t - t_k))``. Fixed steps of a truck at rest are
counted by hand: where a step ends at a switching sample, at a breakpoint and at the tolerance
``1e-12 max(1, t)`` s that decides whether a sample is at a step's end. Every right-hand side
is accounted for: six per step tried, one at the start, one per restart without FSAL (a
switching sample or a breakpoint), one at the first sample if it switches, and one per sample
of a law that reads the rates.

The runs are short (0.1-0.2 s) so that they stay quick without the compiler (mutation
testing, docs/reliability.md §9).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import scipy.linalg

from cargoride.control import ControlLaw
from cargoride.damper.spencer import CurrentLaw, SpencerDamper
from cargoride.presets.paper import paper_configuration
from cargoride.road import BumpRoad
from cargoride.solver import dopri5 as dp
from cargoride.solver.dopri5 import integrate, solver_settings
from cargoride.solver.kernel import N_STATE, S_PERIOD, U0
from cargoride.solver.system import default_atol, pack_system
from cargoride.vehicle import build_model
from cargoride.vehicle.assembly import N_DOF

C_OFF, C_ON = 300.0, 6000.0  # damping rate at 0 A and at I_MAX [N s/m]
I_MAX = 2.0  # [A]
PALLET = 7  # the pallet's heave, pitch and roll are q[7:10]
RATE = 1000.0  # controller [Hz]
DURATION = 0.1  # [s], 100 controller samples


def switched_dashpot(eta: float = 0.0) -> SpencerDamper:
    """A linear dashpot ``F = c(I) x_dot`` with ``c`` linear in the current."""
    law = CurrentLaw.linear(C_OFF, (C_ON - C_OFF) / I_MAX)
    return SpencerDamper(kind="dashpot", c0=law, eta=eta, max_input=I_MAX, provenance="test")


@functools.cache
def truck(eta: float = 0.0):
    """The paper's truck (layout A) with switched dashpots on a level road (the bump far
    ahead): the assembled model and its compiled road."""
    model = build_model(paper_configuration("A", "layout", damper=switched_dashpot(eta)))
    return model, BumpRoad(distance=1000.0).compile(model.wheelbase, 2.0)


def system_of(control: ControlLaw, eta: float = 0.0) -> np.ndarray:
    model, road = truck(eta)
    return pack_system(model, road, np.zeros(4), control=control)


def initial_state(model) -> np.ndarray:
    """Pallet and wheels displaced and moving: the dampers' rates change sign within 0.1 s."""
    x0 = np.zeros(N_STATE)
    x0[[0, 3, 4, 5, 7, 8, 9]] = (0.01, -0.01, 0.02, 0.01, 0.03, 0.01, -0.02)
    x0[[10, 12, 17]] = (0.3, -0.2, 0.25)
    x0[20:24] = model.damper_rows @ x0[:N_DOF]  # a dashpot's y is its stroke
    return x0


def state_matrix(model, commands: np.ndarray) -> np.ndarray:
    """``A`` of ``[q, v]`` with each damper at the damping rate of its held current."""
    rates = C_OFF + (C_ON - C_OFF) * commands / I_MAX
    damping = model.C + model.damper_rows.T @ np.diag(rates) @ model.damper_rows
    minv = np.linalg.inv(model.M)
    return np.block([[np.zeros((N_DOF, N_DOF)), np.eye(N_DOF)], [-minv @ model.K, -minv @ damping]])


def by_hand(law: str, model, qv: np.ndarray, held: np.ndarray) -> np.ndarray:
    """The law's command of each damper at the state ``[q, v]``; ``held`` the commands before
    the sample (the acceleration is that under them)."""
    rows = model.damper_rows
    v = qv[N_DOF:]
    v_rel = rows @ v  # extension rate, pallet side minus chassis side
    v_s = rows[:, PALLET:] @ v[PALLET:]  # the pallet's vertical velocity at the mount
    if law == "skyhook":
        return np.where(v_s * v_rel >= 0.0, I_MAX, 0.0)
    a_s = rows[:, PALLET:] @ (state_matrix(model, held) @ qv)[N_DOF + PALLET :]
    return np.where(a_s * v_rel > 0.0, I_MAX, 0.0)


def exact(law: str, model, x0: np.ndarray, t_out: np.ndarray):
    """The exact solution ``[q, v]`` at ``t_out`` and the command held at each sample."""
    n = round(DURATION * RATE)
    expm = functools.lru_cache(maxsize=None)(
        lambda c, dt: scipy.linalg.expm(state_matrix(model, np.array(c)) * dt)
    )
    x = x0[: 2 * N_DOF].copy()
    held = np.zeros(4)
    commands = np.empty((n, 4))
    out = np.empty((t_out.size, 2 * N_DOF))
    period = 1.0 / RATE
    for k in range(n):
        held = commands[k] = by_hand(law, model, x, held)
        key = tuple(held)
        inside = (t_out >= k * period) & (t_out < (k + 1) * period)
        for i in np.flatnonzero(inside):
            out[i] = expm(key, round(t_out[i] - k * period, 12)) @ x
        x = expm(key, period) @ x
    out[t_out >= n * period] = x
    return out, commands


def restarts(commands: np.ndarray, initial: np.ndarray) -> tuple[int, int]:
    """Whether the first sample changes a command, and the later samples that do."""
    first = int(np.any(commands[0] != initial))
    return first, int(np.count_nonzero(np.any(np.diff(commands, axis=0) != 0.0, axis=1)))


def resting_run(control, settings, breakpoints, t_out=None):
    """The truck at rest (nothing moves; the commands only switch) with fixed steps."""
    t_out = np.array([0.0, settings[dp.SET_T_END]]) if t_out is None else t_out
    system = system_of(control)
    x, stats, filled = integrate(
        system, np.zeros(N_STATE), t_out, settings, default_atol(), np.asarray(breakpoints)
    )
    assert stats[0] == dp.SUCCESS and filled == t_out.size
    return x, stats


@pytest.mark.parametrize(
    ("breakpoints", "steps", "shortest", "stops"),
    [
        # the schedule changes at the sample of 49 ms, 1 ms into the step from 48 ms: that step
        # ends there (the shortest), then steps of 4 ms from it and 3 ms to the end at 60 ms
        ((), 16, 1e-3, 1),
        # a breakpoint at 49.5 ms: the step from 48 ms is cut to it but ends at the sample of
        # 49 ms inside it, the next one at the breakpoint (0.5 ms), and on to 61.2 ms
        ((0.0495,), 17, 0.5e-3, 2),
    ],
)
def test_fixed_steps_end_at_a_switching_sample_and_at_the_breakpoint_after_it(
    breakpoints, steps, shortest, stops
):
    """Fixed steps of 4 ms (steps counted by hand): a step ends at the sample where the held
    command changes and the integration restarts there without FSAL; a breakpoint beyond that
    sample is still stopped at. The first sample (t = 0) changes the command from the initial
    0 A to 1 A: one more right-hand side there."""
    t_switch = 49 * (1.0 / RATE)  # the kernel's sample time
    schedule = ((0.0, 1.0), (0.0485, 1.0), (0.0486, 2.0))
    control = ControlLaw("schedule", rate=RATE, schedule=schedule)
    t_end = 0.0612 if breakpoints else 0.06
    settings = solver_settings(t_end, 1e-6, 0.004, 0.004, fixed_step=True)
    t_out = np.array([0.0, 0.02, t_switch, t_switch + 1e-4, t_end])
    x, stats = resting_run(control, settings, breakpoints, t_out)
    assert stats[1] == steps and stats[2] == 0 and stats[6] == t_end
    assert stats[4] == pytest.approx(shortest, rel=1e-9)
    assert stats[5] == pytest.approx(0.004, rel=1e-9)
    assert stats[3] == 1 + 1 + 6 * steps + stops
    np.testing.assert_array_equal(x[:, N_STATE], [0.0, 1.0, 1.0, 2.0, 2.0])
    np.testing.assert_array_equal(x[:, U0], [0.0, 1.0, 1.0, 2.0, 2.0])


@pytest.mark.parametrize(
    ("rate", "k", "h", "offset", "sliver"),
    [
        # a sample within 1e-12 max(1, t) s after a step's end is taken at that end, one further
        # in the next step, whose first part is a sliver of that length
        (RATE, 50, 0.011, -0.5e-12, False),
        (RATE, 50, 0.011, -1.5e-12, True),
        # the same before a step's end: within the tolerance at the end, else inside the step
        # and a sliver follows to the end
        (RATE, 50, 0.011, 0.5e-12, False),
        (RATE, 50, 0.011, 1.5e-12, True),
        # near t = 2 s the tolerance is 2e-12 s
        (10.0, 20, 0.6, -1.5e-12, False),
        (10.0, 20, 0.6, -2.5e-12, True),
        (10.0, 20, 0.6, 1.5e-12, False),
        (10.0, 20, 0.6, 2.5e-12, True),
    ],
)
def test_a_sample_at_a_step_end_within_the_tolerance(rate, k, h, offset, sliver):
    """A step ends at a breakpoint ``offset`` s from the switching sample ``t_k = k / rate``
    (fixed steps of ``h``, ``t_k`` not a multiple of it): the sample is at that step's end if
    within ``1e-12 max(1, t)`` s of it, and no step is then shorter than a millionth of ``h``;
    otherwise a step of ``|offset|`` is taken between the two. Steps by hand: to the
    breakpoint, the sliver if any, three to the end at ``t_k + 2.3 h`` (not a whole number of
    steps from the sample, so that no sliver is left at the end either way)."""
    t_k = k * (1.0 / rate)  # the kernel's sample time
    schedule = ((0.0, 0.0), (t_k - 0.3 / rate, 0.0), (t_k - 0.2 / rate, 1.0))
    control = ControlLaw("schedule", rate=rate, schedule=schedule)
    t_end = t_k + 2.3 * h
    settings = solver_settings(t_end, 1e-6, h, h, fixed_step=True)
    _, stats = resting_run(control, settings, [t_k + offset])
    if sliver:
        assert stats[4] == pytest.approx(abs(offset), rel=1e-3)
    else:
        assert stats[4] > 1e-6 * h
    assert stats[1] == int(t_k / h) + 1 + sliver + 3


def test_a_step_that_ends_within_the_tolerance_of_a_stop_near_2_s_is_stretched():
    """Near t = 2 s the stretch tolerance is 2e-12 s (``1e-12 max(1, |t_stop|)``): fixed steps
    of ``1 - 0.75e-12`` s end 1.5e-12 s short of 2 s and are stretched to it (two steps), of
    ``1 - 1.25e-12`` s 2.5e-12 s short and taken as they are (a sliver follows)."""
    for h, steps in ((1 - 0.75e-12, 2), (1 - 1.25e-12, 3)):
        settings = solver_settings(2.0, 1e-6, h, h, fixed_step=True)
        _, stats = resting_run(ControlLaw(), settings, [])
        assert stats[1] == steps and stats[6] == 2.0


def test_a_single_sample_at_the_start_is_the_initial_state():
    """Output times of one sample at t = 0: it is the initial state, and the run goes on to
    its end time."""
    model, _ = truck()
    x0 = initial_state(model)
    settings = solver_settings(0.01, 1e-6, 0.005)
    system = system_of(ControlLaw())
    x, stats, filled = integrate(system, x0, np.zeros(1), settings, default_atol(), np.zeros(0))
    assert stats[0] == dp.SUCCESS and stats[6] == 0.01 and filled == 1
    np.testing.assert_array_equal(x[0, :N_STATE], x0)


# The longer runs last: a mutant that fails the quick tests above stops there (-x).


@pytest.mark.parametrize("law", ["skyhook", "add"])
@pytest.mark.parametrize("every_sample", [False, True])
def test_sampled_law_matches_the_piecewise_exact_solution(law, every_sample):
    """On-off skyhook and ADD at 1 kHz for 0.1 s, outputs at a quarter period: the states
    within 1e-7 of the exact solution (relative to each state's peak) at ``rtol = 1e-9``, the
    recorded command at each output the law's at the last sample before it (at a sample's own
    time the one before), the coil current the held command (no lag), and each right-hand side
    accounted for. With a breakpoint at every sample each sample falls at a step's end (the
    reference of tests/test_control_sampling.py) and the same holds."""
    model, _ = truck()
    control = ControlLaw(law, rate=RATE)
    system = system_of(control)
    assert system[S_PERIOD] == 1.0 / RATE
    x0 = initial_state(model)
    n_samples = round(DURATION * RATE)
    period = 1.0 / RATE  # sample k at k * period, as the kernel has it
    t_out = np.arange(4 * n_samples + 1) / 4.0 * period
    reference, commands = exact(law, model, x0, t_out)
    first, later = restarts(commands, np.zeros(4))
    assert later >= 3  # the case switches inside the run
    breakpoints = np.arange(1, n_samples) * period if every_sample else np.zeros(0)
    settings = solver_settings(DURATION, 1e-9, 0.05)
    x, stats, filled = integrate(system, x0, t_out, settings, default_atol(1e-3), breakpoints)
    assert stats[0] == dp.SUCCESS and filled == t_out.size
    peak = np.abs(reference).max(axis=0)
    assert (np.abs(x[:, : 2 * N_DOF] - reference).max(axis=0) <= 1e-7 * peak + 1e-15).all()
    sample = np.ceil(t_out * RATE - 1e-6).astype(int) - 1  # the last sample before each output
    recorded = np.where(sample[:, None] >= 0, commands[np.maximum(sample, 0)], 0.0)
    np.testing.assert_array_equal(x[:, N_STATE:], recorded)
    np.testing.assert_array_equal(x[:, U0:N_STATE], recorded)
    rate_samples = n_samples - 1 if law == "add" else 0  # the first uses the start's rates
    stops = breakpoints.size if every_sample else later  # each switch is at a breakpoint
    expected = 1 + 6 * (stats[1] + stats[2]) + first + stops + rate_samples
    assert stats[3] == expected
    if law == "skyhook" and not every_sample:  # (ADD chatters: it switches at every sample)
        assert stats[1] < n_samples  # the steps span the samples that do not switch


def test_the_coil_follows_a_schedule_through_its_first_order_lag():
    """A schedule ramp of 0 to 2 A over 0.1 s at 300 Hz (a period that does not divide the
    run) into a coil of lag rate 190 1/s: between samples the current is the first-order
    filter's ``u = I_k + (u_k - I_k) exp(-eta (t - t_k))`` with ``I_k`` the schedule at
    ``t_k = k / 300`` s, the last sample at 29 / 300 s; within 1e-7 A at ``rtol = 1e-9``, the
    recorded command exactly the schedule's."""
    eta, rate = 190.0, 300.0
    control = ControlLaw("schedule", rate=rate, schedule=((0.0, 0.0), (DURATION, 2.0)))
    system = system_of(control, eta)
    t_out = np.r_[0.0, (np.arange(30) + 0.37) / rate, DURATION]  # none at a sample
    settings = solver_settings(DURATION, 1e-9, 0.05)
    x, stats, filled = integrate(
        system, np.zeros(N_STATE), t_out, settings, default_atol(1e-3), np.zeros(0)
    )
    assert stats[0] == dp.SUCCESS and filled == t_out.size
    n = 30  # samples k / 300 s in [0, 0.1)
    t_k = np.arange(n) / rate
    held = 2.0 * t_k / DURATION
    u = np.zeros(n + 1)  # the current at each sample
    for k in range(n):
        u[k + 1] = held[k] + (u[k] - held[k]) * np.exp(-eta / rate)
    k = np.minimum(np.floor(t_out * rate).astype(int), n - 1)  # the last sample before
    current = held[k] + (u[k] - held[k]) * np.exp(-eta * (t_out - t_k[k]))
    np.testing.assert_allclose(x[:, U0:N_STATE], current[:, None] * np.ones(4), atol=1e-7)
    recorded = np.where(t_out > 0.0, held[k], 0.0)
    np.testing.assert_allclose(x[:, N_STATE:], recorded[:, None] * np.ones(4), rtol=1e-12)
    assert stats[1] >= n - 1  # every sample changes the command: a step ends at each


@pytest.mark.parametrize(
    ("breakpoints", "h_first", "steps", "shortest"),
    [
        # the cap never bites: 4, 4, 2 ms in each of the six 10-ms intervals
        ((), 4e-3, 18, 2e-3),
        # the first step after the first switch is cut to 0.5 ms by a breakpoint: the first
        # step after each later switch is capped at twice the last one's, 1, 2 and 4 ms:
        # 4, 4, 2 | 0.5, 4, 4, 1.5 | 1, 4, 4, 1 | 2, 4, 4 | 4, 4, 2 | 4, 4, 2
        ((0.0105,), 4e-3, 20, 0.5e-3),
        # a first step of 0.5 ms at t = 0 sets no cap (no switch before it):
        # 0.5, 4, 4, 1.5 | then 4, 4, 2 five times
        ((), 0.5e-3, 19, 0.5e-3),
        # a breakpoint cuts the first step after the first switch to 0.1 ms (the next grows
        # by FAC_MAX = 10 only): caps of 0.2, 0.4, 0.8 and 1.6 ms, 4, 4, 2 | 0.1, 1, 4, 4,
        # 0.9 | 0.2, 2, 4, 3.8 | 0.4, 4, 4, 1.6 | 0.8, 4, 4, 1.2 | 1.6, 4, 4, 0.4; a growth
        # of 3 (caps 0.3, 0.9, 2.7, 8.1 ms) would take 22 steps
        ((0.0101,), 4e-3, 24, 0.1e-3),
    ],
)
def test_the_first_step_after_a_switch_is_capped_by_the_last_ones_growth(
    breakpoints, h_first, steps, shortest
):
    """The truck at rest, adaptive steps of at most 4 ms, a schedule that switches every
    10 ms: the scaled error is 0, so the controller proposes ``h_max`` after every step, and
    the first step after a switch is at most ``RESTART_GROWTH`` = 2 times the first step
    after the switch before it (its own error's proposal, ``0.9 err^(-1/5)``, is larger).
    Steps counted by hand; without the cap the second case takes 19 steps, with a cap that
    shrank instead (the last first step halved) 0.25 ms after the fifth switch; with a cap
    set by the run's first step the third case takes 20."""
    schedule = [(0.0, 1.0)]
    for k in range(1, 6):  # 2, 1, 2, 1, 2 A from the samples at 10, 20, ..., 50 ms
        value = 2.0 if k % 2 else 1.0
        schedule += [(k * 0.01 - 0.0005, schedule[-1][1]), (k * 0.01 - 0.0004, value)]
    control = ControlLaw("schedule", rate=RATE, schedule=tuple(schedule))
    settings = solver_settings(0.06, 1e-6, 0.004, h_first)
    x, stats = resting_run(control, settings, breakpoints, np.array([0.0, 0.015, 0.025, 0.06]))
    assert stats[1] == steps and stats[2] == 0
    assert stats[4] == pytest.approx(shortest, rel=1e-9)
    assert stats[5] == pytest.approx(0.004, rel=1e-9)
    np.testing.assert_array_equal(x[:, N_STATE], [0.0, 2.0, 1.0, 2.0])  # 0 A before t = 0


def test_the_first_switch_of_a_run_is_not_capped():
    """Nothing caps the first step after a run's first switch: the truck at rest, steps of
    up to 4 s (the scaled error is 0, so each step proposes ten times itself, FAC_MAX), a
    100 Hz schedule from 1 to 2 A at the sample of 10 s, a 20 s run. Counted by hand:
    0.001, 0.01, 0.1, 1, 4, 4, 0.889 (cut at 10 s) | 4, 4, 2: ten steps; a cap of 1 s
    before any switch would take eleven (| 1, 4, 4, 1)."""
    control = ControlLaw("schedule", rate=100.0, schedule=((9.995, 1.0), (9.996, 2.0)))
    settings = solver_settings(20.0, 1e-6, 4.0, 1e-3)
    x, stats = resting_run(control, settings, (), np.array([0.0, 9.0, 20.0]))
    assert stats[1] == 10 and stats[2] == 0
    assert stats[5] == pytest.approx(4.0, rel=1e-12)
    np.testing.assert_array_equal(x[:, N_STATE], [0.0, 1.0, 2.0])


@pytest.mark.parametrize("err", [0.0, 1e-12, 1e-3, 0.018, 0.05, 0.3, 1.0, 7.0, 1e4])
def test_the_restart_cap_is_the_elementary_controllers_proposal(err):
    """The cap on the first step after a switch from the last switch's first step ``h`` and
    its scaled error ``err``: ``h min(2, max(0.2, 0.9 max(err, 1e-10)^(-1/5)))``, the
    elementary step-size controller of Hairer, Norsett & Wanner (*Solving ODEs I*, §II.4,
    eq. 4.13: safety factor 0.9, exponent 1/(q + 1) for the order q = 4 error estimate, at
    most a fifth), its growth at most twice (docs/control.md). Written out here: 2 h up to
    err = 0.45^5 = 0.018, 0.9 err^(-1/5) h above, 0.2 h from err = 4.5^5 = 1845."""
    h = 1.5e-3
    if err <= 0.45**5:
        expected = 2.0 * h
    elif err < 4.5**5:
        expected = 0.9 * err**-0.2 * h
    else:
        expected = 0.2 * h
    assert dp.restart_step(h, err) == pytest.approx(expected, rel=1e-14)
