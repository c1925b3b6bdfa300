"""The controller's sample-and-hold inside the integrator's steps (solver/dopri5.py).

A step spans the controller's samples while the held command does not change; where it
changes, the step ends at that sample on the dense output (Shampine 1986, the quartic
interpolant of Dormand and Prince's pair). The reference is the integration that stops at
every sample (each sample a breakpoint, as Hairer, Norsett and Wanner, *Solving ODEs I*,
§II.6, recommend for a right-hand side with discontinuities at known times), run at
``rtol = 1e-10``. The held command's semantics are the same (the command on ``[t_k,
t_(k+1))`` is the law on the state at ``t_k``), so both approach it as the tolerance tightens.
"""

from __future__ import annotations

import numpy as np
import pytest

from cargoride.control import ControlLaw
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.simulation import simulate
from cargoride.solver.case import output_times, prepare_case
from cargoride.solver.dopri5 import integrate
from cargoride.solver.kernel import N_STATE
from cargoride.solver.options import SolverOptions
from cargoride.solver.system import default_atol

DURATION = 10.0
ROAD = ISO8608Road(seed=1)  # the case of benchmarks/bench_control.py
I_MAX = 2.0  # the paper damper's max_input [A]


@pytest.fixture(scope="module")
def paper():
    return paper_configuration("A")


def run(configuration, control, rtol, every_sample):
    """States at 1 kHz and the stats; ``every_sample`` adds each controller sample to the
    breakpoints (the integrator then stops at every sample)."""
    case = prepare_case(
        configuration, ROAD, duration=DURATION, control=control, solver=SolverOptions(rtol=rtol)
    )
    breakpoints = case.breakpoints
    if every_sample:
        n = int(np.floor(DURATION * control.rate - 1e-9))
        breakpoints = np.union1d(breakpoints, np.arange(1, n + 1) / control.rate)
    atol = default_atol(1.0 if rtol >= 1e-8 else 1e-4)
    t_out = output_times(DURATION, 1000.0)
    x, stats, filled = integrate(case.system, case.x0, t_out, case.settings, atol, breakpoints)
    assert filled == t_out.size
    return x, stats


def error(x, reference):
    """The largest error over time of the 20 mechanical states, each relative to its peak."""
    mechanical = slice(0, 20)
    peak = np.abs(reference[:, mechanical]).max(axis=0)
    return float((np.abs(x[:, mechanical] - reference[:, mechanical]).max(axis=0) / peak).max())


@pytest.mark.parametrize(
    ("law", "settings", "tolerance"),
    [
        # a time schedule: a new command at every sample, none depending on the state
        ("schedule", {"schedule": [[0.0, 0.0], [DURATION, 2.0]]}, 3e-6),
        ("skyhook", {}, 1e-5),
        # reads the acceleration: a right-hand side at each sample. ADD chatters: on this road
        # a burst of switching at t = 1.415 s lies within the integration error of its
        # switching function, one decision there differs from the reference's (the commands
        # differ at 17 of the 10 000 output samples) and the states by 6.7e-4 of their peak
        # afterwards; at rtol = 1e-7 both agree to 1.7e-6 (below)
        ("add", {}, 1e-3),
        ("skyhook_continuous", {}, 2e-5),
    ],
)
def test_samples_inside_steps_agree_with_a_breakpoint_at_every_sample(
    paper, law, settings, tolerance
):
    """At the default ``rtol = 1e-6`` within ``tolerance`` of the reference (measured:
    8e-7 schedule, 1.1e-6 skyhook, 6.7e-4 add (see above), 5.6e-6 continuous skyhook; stopping at
    every sample at ``rtol = 1e-6`` gives 0.4-2.8e-6), and within 1e-8 at ``rtol = 1e-10``:
    the held command is the same law on the same samples, only the integration differs.
    A sample's interpolation at ``0.999 theta`` fails all four cases (3.5e-3 for skyhook)."""
    control = ControlLaw(law, **settings)
    reference, _ = run(paper, control, 1e-10, True)
    x, _ = run(paper, control, 1e-6, False)
    assert error(x, reference) < tolerance
    if law != "skyhook_continuous":  # on-off and scheduled commands: equal but a few
        commands = slice(N_STATE, N_STATE + 4)
        differ = np.any(x[:, commands] != reference[:, commands], axis=1)
        assert np.count_nonzero(differ) <= 0.005 * differ.size
    if tolerance > 1e-5:
        finer, _ = run(paper, control, 1e-7, False)
        assert error(finer, reference) < 1e-5
    tight, _ = run(paper, control, 1e-10, False)
    assert error(tight, reference) < 1e-8


def test_on_off_skyhook_costs_a_few_steps_per_switch(paper):
    """A step ends at a sample only where the command changes: on-off skyhook (Karnopp,
    Crosby, Harwood 1974) takes at most the constant current's steps plus four per switching
    sample (the truncated step and the steps that resolve the ringing the force's jump
    excites: 12 064 against 6 686 + 4 x 1 858), at most 21 right-hand sides more per switching
    sample (20.0: 79 637 against 42 451), and under 0.7 of the steps of stopping at every one
    of the 10 000 samples (18 061). The counts are measured (a regression snapshot of the
    integrator's cost on this road, session 9), the bounds a margin over them, not physics
    values."""
    control = ControlLaw("skyhook")
    constant = simulate(paper, ROAD, duration=DURATION)
    result = simulate(paper, ROAD, duration=DURATION, control=control)
    # no coil lag in the paper damper: the current jumps to the held command at a sample, so
    # the samples where it changes are where the 1 kHz output's current changes
    current = result.data["damper_current"].values
    switches = int(np.count_nonzero(np.any(np.diff(current, axis=0) != 0.0, axis=1)))
    # snapshot: 1858 samples change the command of at least one damper on this road
    assert 1000 < switches < 2000
    steps = result.data.attrs["steps"]
    assert steps <= constant.data.attrs["steps"] + 4 * switches
    assert result.data.attrs["rhs_calls"] <= constant.data.attrs["rhs_calls"] + 21 * switches
    _, every = run(paper, control, 1e-6, True)
    assert steps < 0.7 * every[1]


def test_a_law_that_never_switches_takes_fewer_steps_than_samples(paper):
    """Hybrid at ``alpha = 0.5`` (Goncalves, Ahmadian 2003) has ``sigma v_rel = v_rel^2 / 2
    >= 0``: always on, so no sample ends a step, and the run takes the steps of the constant
    maximum current, not one per sample."""
    control = ControlLaw("hybrid", alpha=0.5)
    hybrid = simulate(paper, ROAD, duration=DURATION, control=control)
    on = simulate(paper, ROAD, I_MAX, duration=DURATION)
    assert hybrid.data.attrs["steps"] == on.data.attrs["steps"]
    assert hybrid.data.attrs["steps"] < 0.5 * DURATION * control.rate  # 10 000 samples
