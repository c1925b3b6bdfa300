"""The compiled integrator and right-hand side against references (linear closed forms, scipy)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from cargoride.errors import SimulationError
from cargoride.presets.paper import paper_configuration
from cargoride.road import BumpRoad, FourPostRig, HarmonicRoad, ISO8608Road
from cargoride.simulation import SolverOptions, simulate
from cargoride.solver.kernel import N_STATE, new_work, rhs
from cargoride.solver.reference import numpy_rhs
from cargoride.solver.status import Status
from cargoride.solver.system import pack_system, unpack_system
from cargoride.vehicle import build_model
from cargoride.vehicle.assembly import COORDINATES
from tests.conftest import dashpot

CHANNELS = ("z_p", "theta_p", "phi_p", "z_c", "theta_c", "phi_c")


def relative_error(result, reference) -> float:
    """max |x - x_ref| / max |x_ref| over the body coordinates that move.

    A coordinate that a symmetric input leaves at rest (roll on identical tracks, ~1e-20 rad of
    rounding) does not count: its "relative error" would be rounding noise.
    """
    errors = []
    scales = {c: float(np.max(np.abs(reference.data[c].values))) for c in CHANNELS}
    for c in CHANNELS:
        scale = scales[c]
        if scale > 1e-9 * max(scales.values()):
            errors.append(float(np.max(np.abs(result.data[c].values - reference.data[c].values))))
            errors[-1] /= scale
    return max(errors)


@pytest.mark.parametrize("road", [BumpRoad(), ISO8608Road(seed=5), HarmonicRoad()])
def test_compiled_rhs_equals_numpy_rhs(road, paper_a):
    """The compiled kernel and the independent numpy version of the model's equations agree."""
    model = build_model(paper_a)
    system = pack_system(model, road.compile(model.wheelbase, 10.0), np.full(4, 0.7))
    unpacked = unpack_system(system)
    rng = np.random.default_rng(0)
    work = new_work(system)
    for _ in range(20):
        x = rng.normal(scale=0.02, size=N_STATE)
        x[28:32] = 0.7
        t = rng.uniform(0, 10)
        dx = np.empty(N_STATE)
        rhs(t, x, dx, system, work)
        np.testing.assert_allclose(dx, numpy_rhs(t, x, unpacked), rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize(
    "road, duration", [(BumpRoad(), 5.0), (ISO8608Road(k=7, speed=12.0, seed=1), 3.0)]
)
def test_dopri5_matches_radau_reference(road, duration, paper_a):
    """Default tolerances: relative error <= 1e-5 against scipy Radau at rtol 1e-10 (an
    independent implicit integrator); the bound is a chosen 10 times the default rtol 1e-6,
    room for the global error an error-per-step controller accumulates over the run."""
    reference = simulate(
        paper_a,
        road,
        0.5,
        duration=duration,
        solver=SolverOptions(method="scipy-Radau", rtol=1e-10, atol_scale=1e-2),
    )
    result = simulate(paper_a, road, 0.5, duration=duration)
    assert result.ok and reference.ok
    assert relative_error(result, reference) <= 1e-5


def test_observed_order_of_convergence():
    """Fixed steps on a smooth problem (dashpots, harmonic road): error ~ h^5 (DP5)."""
    config = paper_configuration("C", "layout", damper=dashpot(3000.0))
    road = HarmonicRoad(height=0.05, wavelength=5.0, speed=4.0)

    def run(h):
        return simulate(
            config,
            road,
            0.0,
            duration=2.0,
            sample_rate=100.0,
            solver=SolverOptions(fixed_step=True, max_step=h),
        )

    reference = run(2.5e-4)
    steps = np.array([1.6e-2, 8e-3, 4e-3])
    errors = np.array([relative_error(run(h), reference) for h in steps])
    order = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert 4.5 < order < 5.6


def test_steady_state_matches_frequency_response():
    """The steady state of a linear system: a harmonic four-post input run to steady state matches
    ``(K - w^2 M + i w C)^-1 B`` (MR dampers replaced by linear dashpots), to 1e-4."""
    c = 2500.0
    config = paper_configuration("A", "layout", damper=dashpot(c))
    model = build_model(config)
    amplitude = 0.01
    for frequency in (0.7, 1.6, 4.0):
        periods = 4
        duration = 30.0
        result = simulate(
            model,
            FourPostRig(amplitude, frequency),
            0.0,
            duration=duration,
            sample_rate=400.0,
            solver=SolverOptions(rtol=1e-10),
        )
        t = result.data.time.values
        last = t >= duration - periods / frequency
        w = 2 * np.pi * frequency
        basis = np.column_stack([np.sin(w * t[last]), np.cos(w * t[last])])
        expected = model.frequency_response(np.array([frequency]), damper_damping=c)[0]
        for name in ("z_fl", "z_rr", "z_c", "theta_c", "phi_c", "z_p", "theta_p", "phi_p"):
            index = COORDINATES.index(name)
            coef, *_ = np.linalg.lstsq(basis, result.data[name].values[last], rcond=None)
            simulated = (coef[0] + 1j * coef[1]) / amplitude  # sin -> e^{iwt} of Im part
            # r = R sin(wt) = Im(R e^{iwt}): response Im(H R e^{iwt}) = |H| R sin(wt + arg H)
            linear = expected[index]
            scale = np.max(np.abs(expected[[4, 7]]))  # heave amplitudes set the scale
            assert abs(simulated - linear) <= 1e-4 * max(abs(linear), 0.05 * scale), (
                frequency,
                name,
            )


def test_symmetric_layout_on_symmetric_road_gives_zero_roll():
    """Mirror symmetry (layout C symmetric about x, left = right on a bump): roll stays at
    rounding level (1e-12 rad); the bump does excite pitch (1e-3 rad: a sanity bound)."""
    config = paper_configuration("C", "layout")
    result = simulate(config, BumpRoad(), 1.0, duration=6.0)
    assert np.max(np.abs(result.data.phi_p.values)) < 1e-12
    assert np.max(np.abs(result.data.phi_c.values)) < 1e-12
    assert np.max(np.abs(result.data.theta_p.values)) > 1e-3  # pitch is excited


def test_failure_stops_with_time_state_and_partial_result(paper_a):
    with pytest.raises(SimulationError) as caught:
        simulate(
            paper_a, BumpRoad(), 0.0, duration=6.0, solver=SolverOptions(divergence_limit=0.02)
        )
    error = caught.value
    assert 0.5 < error.time < 6.0
    assert error.state.startswith(("q:", "v:"))
    partial = error.partial
    assert partial.data["status"] != Status.SUCCESS
    assert "state" in partial.data.attrs["message"]
    assert 0 < partial.data.time.size < 6001
    assert np.all(np.isfinite(partial.data.z_p.values))
    kept = simulate(
        paper_a,
        BumpRoad(),
        0.5,
        duration=6.0,
        solver=SolverOptions(divergence_limit=0.02),
        throw=False,
    )
    assert not kept.ok


def test_non_finite_parameters_stop_cleanly(paper_a):
    """A step size that underflows is reported, not returned as NaN."""
    result = simulate(
        paper_a,
        ISO8608Road(road_class="H", speed=30.0),
        0.0,
        duration=2.0,
        solver=SolverOptions(max_steps=50),
        throw=False,
    )
    assert not result.ok
    assert "maximum number of steps" in result.message


def test_max_step_below_shortest_feature():
    """SolverOptions caps the step at a quarter of the shortest feature (0.25 L / V for a bump,
    ``SolverOptions.step_limit``); the run sees the 0.15 m bump (its default height)."""
    options = SolverOptions()
    road = BumpRoad(length=0.05, speed=10.0).compile(3.8, 2.0)
    assert options.step_limit(road.shortest_feature) <= 0.25 * 0.05 / 10.0
    result = simulate(
        paper_configuration("A"), BumpRoad(length=0.05, speed=10.0), 0.0, duration=2.0
    )
    attrs = result.data.attrs
    assert attrs["max_step_taken"] <= 0.25 * 0.05 / 10.0 + 1e-15
    # the step statistics bound the mean step: min <= duration / steps <= max
    assert 0.0 < attrs["min_step"] <= 2.0 / attrs["steps"] <= attrs["max_step_taken"]
    assert np.max(np.abs(result.data.road_height.values)) > 0.14  # the bump was seen


def test_too_stiff_model_stops_with_a_hint():
    """A 10 g pallet on MR dampers is far too stiff for an explicit method: it stops in about
    a second with the step budget (200 000 steps per simulated second) and says why."""
    config = paper_configuration("C", "layout")
    config = config.with_(pallet=config.pallet.with_(mass=0.01), cargo=())
    result = simulate(config, BumpRoad(distance=0.0), 0.5, duration=1.0, throw=False)
    assert not result.ok
    assert "too stiff" in result.message and "scipy-Radau" in result.message
    budget = SolverOptions().step_budget(1.0)
    assert result.data.attrs["steps"] == budget
    assert SolverOptions().step_budget(3.0) - budget == 2 * 200_000  # per simulated second


def test_divergence_limit_ignores_the_coil_currents(paper_a):
    """A limit below the commanded current must not count the current as diverged."""
    result = simulate(
        paper_a, BumpRoad(), 1.5, duration=2.0, solver=SolverOptions(divergence_limit=1.0)
    )
    assert result.ok


def test_fma_rounds_once():
    """IEEE 754 fusedMultiplyAdd: (1 + 2^-30)(1 - 2^-30) - 1 = -2^-60 exactly; the separate
    product rounds to 1 and gives 0."""
    from numba import njit

    from cargoride.solver.fma import fma

    fused = njit(lambda a, b, c: fma(a, b, c))
    a, b = 1.0 + 2.0**-30, 1.0 - 2.0**-30
    assert a * b - 1.0 == 0.0
    assert fused(a, b, -1.0) == -(2.0**-60)
    assert fused(2.0, 3.0, 1.0) == 7.0


STATES_DIGEST = """\
import hashlib
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.simulation import simulate
data = simulate(paper_configuration("A"), ISO8608Road(seed=2), 1.0, duration=2.0).data
print(hashlib.sha256(b"".join(data[v].values.tobytes() for v in sorted(data.data_vars)
                              if data[v].dtype.kind == "f")).hexdigest())
"""


@pytest.mark.slow
def test_the_vectoriser_changes_no_bit_of_a_result(tmp_path):
    """solver/compiler.py compiles with LLVM's SLP vectoriser on; without fast-math flags that
    must leave every result bit as it is. Two cold compiles in fresh caches, one with the
    vectoriser kept off (NUMBA_SLP_VECTORIZE=0), the same ISO run: the same channels."""
    runs = []
    for setting in ("1", "0"):
        environment = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / setting)}
        if setting == "0":
            environment["NUMBA_SLP_VECTORIZE"] = "0"
        runs.append(
            subprocess.Popen(
                [sys.executable, "-c", STATES_DIGEST],
                env=environment,
                stdout=subprocess.PIPE,
                text=True,
            )
        )
    digests = [run.communicate(timeout=600)[0].strip() for run in runs]
    assert all(run.returncode == 0 for run in runs)
    assert len(digests[0]) == 64 and digests[0] == digests[1]


def test_scipy_pieces_take_breakpoints_in_order_and_once():
    """``solve_scipy`` restarts at each breakpoint once, in time order: unsorted and repeated
    breakpoints give the same solution as the sorted unique ones (a repeated one used to make
    an empty piece)."""
    from cargoride.presets.paper import paper_configuration
    from cargoride.road import BumpRoad
    from cargoride.solver.case import prepare_case
    from cargoride.solver.reference import solve_scipy

    case = prepare_case(paper_configuration("A"), BumpRoad(), 0.5, duration=1.0)
    t_out = np.linspace(0.0, 1.0, 51)
    kinks = np.sort(np.concatenate([case.breakpoints, [0.25]]))  # the bump's kink(s) and one
    messy = np.concatenate([kinks[::-1], kinks[:1]])

    def run(breakpoints):
        return solve_scipy(
            case.system, case.x0, t_out, 1.0, "RK45", 1e-8, 1e-9, 0.01, breakpoints=breakpoints
        )

    clean, shuffled = run(kinks), run(messy)
    assert shuffled.status == 0
    np.testing.assert_array_equal(shuffled.y, clean.y)
