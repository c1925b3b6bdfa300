"""Lockstep lanes: the lane right-hand side equals kernel.rhs per lane, lockstep metrics agree
with the scalar integrator within tolerance, a failing lane leaves the others alone, and
simulate_batch(lanes=2) gives the Dataset of lanes=1 to tolerance."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from cargoride import batch
from cargoride.batch import simulate_batch
from cargoride.errors import InputError
from cargoride.presets.paper import paper_configuration
from cargoride.presets.paper_damper import paper_prototype_damper
from cargoride.road import BumpRoad, HarmonicRoad, ISO8608Road
from cargoride.simulate import SolverOptions
from cargoride.solver import lanes
from cargoride.solver.dopri5 import N_STATS, NON_FINITE, SUCCESS
from cargoride.solver.kernel import (
    N_STATE,
    S_N_SEGMENTS,
    S_OFFSETS,
    S_ROAD_PARAMS,
    S_START,
    S_TABLE,
    U0,
    new_metrics,
    new_work,
    rhs,
)
from cargoride.solver.system import default_atol

DURATION = 1.5


@pytest.fixture(scope="module")
def configuration():
    return paper_configuration("A")


def pack(configuration, roads, currents, duration=DURATION, solver=None):
    """Prepared cases and ``batch._stack``'s arrays; ``configuration`` one or one per case."""
    solver = solver or SolverOptions()
    models: dict = {}
    configurations = (
        configuration if isinstance(configuration, list) else [configuration] * len(roads)
    )
    cases = [
        batch._prepare(c, road, current, duration, solver, models)
        for c, road, current in zip(configurations, roads, currents, strict=True)
    ]
    n_items = max(len(c.model.items) for c in cases)
    return cases, batch._stack(cases, n_items, solver, duration)


def run(kernel, packed, duration=DURATION, solver=None):
    """Metrics (RMS finished), stats and filled samples of ``kernel`` on packed cases."""
    solver = solver or SolverOptions()
    systems, x0, settings, breakpoints, rows, counts = packed
    n = systems.shape[0]
    metrics = new_metrics(n, rows.shape[1])
    stats = np.zeros((n, N_STATS))
    filled = np.zeros(n, dtype=np.int64)
    t_out = np.arange(int(round(duration * 1000)) + 1) / 1000.0
    atol = default_atol(solver.atol_scale)
    kernel(systems, x0, t_out, settings, atol, breakpoints, rows, counts, metrics, stats, filled)
    batch._finish_metrics(metrics, filled)
    return metrics, stats, filled


def scalar_run(packed, duration=DURATION, solver=None):
    return run(batch._metrics_serial, packed, duration, solver)


def assert_lanes_equal_kernel_rhs(cases, systems, times, states) -> None:
    """``rhs_lanes`` of every lane equals ``kernel.rhs`` of its case bit for bit, at each time
    and (lanes, N_STATE) state of ``states``."""
    n_lanes = len(cases)
    tag = lanes.lane_tag(n_lanes)
    coef = np.empty(lanes.C_ROWS * n_lanes)
    lanes.lane_coefficients(tag, systems, coef)
    work = lanes.new_lane_work(n_lanes)
    dx_lanes = np.empty(N_STATE * n_lanes)
    for t, x in zip(times, states, strict=True):
        lanes.rhs_lanes(tag, t, lanes.to_lanes(x), dx_lanes, systems, coef, work)
        got = lanes.from_lanes(dx_lanes, n_lanes)
        for lane, case in enumerate(cases):
            expected = np.empty(N_STATE)
            rhs(t, x[lane].copy(), expected, case.system, new_work())
            np.testing.assert_array_equal(got[lane], expected)


def test_rhs_lanes_equals_kernel_rhs_per_lane(configuration):
    """Different roads, currents and models (pallet layouts) in the lanes of one call."""
    roads = [ISO8608Road(seed=1), BumpRoad(distance=0.2), HarmonicRoad(), ISO8608Road(seed=2)]
    currents = [0.0, 0.7, (0.2, 0.4, 1.5, 2.0), 2.0]
    layout = paper_configuration("C", "layout")
    cases, (systems, *_) = pack([configuration, layout, layout, configuration], roads, currents)
    rng = np.random.default_rng(7)
    states = 0.02 * rng.standard_normal((3, len(cases), N_STATE))
    states[:, :, U0:] = rng.uniform(0.0, 2.0, (3, len(cases), 4))
    assert_lanes_equal_kernel_rhs(cases, systems, (0.0, 0.31, 1.27), states)


def test_rhs_lanes_spline_path_equals_kernel_rhs(configuration):
    """Every lane on an ISO road: the vectorised spline lookup."""
    cases, (systems, *_) = pack(
        configuration, [ISO8608Road(k=7.0, seed=s) for s in range(4)], [1.0, 0.2, 2.0, 0.0]
    )
    coef = np.empty(lanes.C_ROWS * 4)
    lanes.lane_coefficients(lanes.lane_tag(4), systems, coef)
    assert np.all(coef[lanes.C_FLAGS * 4 : lanes.C_LAWS * 4] == 1.0)  # the vectorised paths
    states = 0.02 * np.random.default_rng(3).standard_normal((3, 4, N_STATE))
    states[:, :, U0:] = 1.0
    assert_lanes_equal_kernel_rhs(cases, systems, (0.05, 0.9, DURATION), states)


@pytest.mark.parametrize("n_lanes", [4, 8])
def test_lockstep_metrics_agree_with_scalar(configuration, n_lanes):
    roads = [ISO8608Road(k=7.0, speed=12.0, seed=s) for s in range(9)] + [BumpRoad()]
    layout = paper_configuration("C", "layout")
    configurations = [configuration, configuration, layout] * 3 + [configuration]
    _, packed = pack(configurations, roads, [1.0] * len(roads))
    expected, scalar_stats, scalar_filled = scalar_run(packed)
    got, stats, filled = run(lanes.metrics_lanes(n_lanes), packed)
    assert np.all(stats[:, 0] == SUCCESS)
    np.testing.assert_array_equal(filled, scalar_filled)
    np.testing.assert_allclose(got, expected, rtol=1e-3)
    finite = np.isfinite(expected)  # lift-off slots hold inf when a tyre never lifts off
    scale = np.where(expected != 0.0, np.abs(expected), 1.0)  # unused item slots hold 0
    assert np.max(np.abs(got[finite] - expected[finite]) / scale[finite]) < 3e-4
    # a group takes at least the steps of its hardest member
    assert np.all(stats[:, 1] >= scalar_stats[:, 1])


def test_tight_lockstep_agrees_with_tight_scalar(configuration):
    solver = SolverOptions(rtol=1e-10, atol_scale=1e-4)
    roads = [ISO8608Road(k=7.0, speed=12.0, seed=s) for s in range(4)]
    _, packed = pack(configuration, roads, [1.0] * 4, 1.0, solver)
    expected, *_ = scalar_run(packed, 1.0, solver)
    got, stats, _ = run(lanes.metrics_lanes(4), packed, 1.0, solver)
    assert np.all(stats[:, 0] == SUCCESS)
    np.testing.assert_allclose(got, expected, rtol=2e-7)


def test_a_lane_that_fails_at_once_leaves_the_others_unchanged(configuration):
    roads = [ISO8608Road(k=7.0, speed=12.0, seed=s) for s in range(3)]
    _, good = pack(configuration, [*roads, roads[0]], [1.0] * 4)
    _, bad = pack(configuration, [*roads, roads[0]], [1.0] * 4)
    bad[0][3, S_START] = np.nan  # the road of lane 3 is NaN everywhere
    reference, reference_stats, _ = run(lanes.metrics_lanes(4), good)
    got, stats, filled = run(lanes.metrics_lanes(4), bad)
    assert stats[3, 0] == NON_FINITE
    assert stats[3, 6] == 0.0
    assert filled[3] == 1  # the sample at t = 0 only
    np.testing.assert_array_equal(stats[:3, 0], SUCCESS)
    np.testing.assert_array_equal(got[:3], reference[:3])
    np.testing.assert_array_equal(stats[:3, 1], reference_stats[:3, 1])


def test_a_lane_that_fails_midway_stops_there_and_the_others_go_on(configuration):
    roads = [ISO8608Road(k=7.0, speed=12.0, seed=s) for s in range(4)]
    _, packed = pack(configuration, roads, [1.0] * 4)
    systems = packed[0]
    # NaN road from where the front wheels are at t = 0.5 s
    lane = 1
    p0, p1 = systems[lane, S_ROAD_PARAMS], systems[lane, S_ROAD_PARAMS + 1]
    s_fail = systems[lane, S_START] + 12.0 * 0.5 + systems[lane, S_OFFSETS : S_OFFSETS + 4].max()
    n_seg = int(systems[lane, S_N_SEGMENTS])
    table = systems[lane, int(systems[lane, S_TABLE]) :][: 2 * n_seg * 4].reshape(2, n_seg, 4)
    first = int(np.floor((s_fail - p0) / p1))
    table[:, first:, :] = np.nan
    systems[lane, int(systems[lane, S_TABLE]) :][: 2 * n_seg * 4] = table.ravel()
    expected, expected_stats, _ = scalar_run(packed)
    got, stats, filled = run(lanes.metrics_lanes(4), packed)
    assert stats[lane, 0] == NON_FINITE
    assert stats[lane, 7] == expected_stats[lane, 7] >= 0  # the state to blame
    assert 0.4 < stats[lane, 6] < 0.5
    assert 400 < filled[lane] <= 500
    others = [0, 2, 3]
    np.testing.assert_array_equal(stats[others, 0], SUCCESS)
    np.testing.assert_array_equal(filled[others], int(DURATION * 1000) + 1)
    np.testing.assert_allclose(got[others], expected[others], rtol=1e-3)


def test_a_group_of_copies_is_bit_identical_to_the_scalar_run(configuration):
    """Identical lanes take the scalar integrator's steps with its arithmetic: the padding of a
    short last group leaves its cases exact."""
    _, packed = pack(configuration, [ISO8608Road(k=7.0, speed=12.0, seed=5)] * 2, [1.0] * 2)
    expected, expected_stats, _ = scalar_run(packed)
    got, stats, _ = run(lanes.metrics_lanes(2), packed)
    np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(stats, expected_stats)


BATCH_DURATION = 0.5
BATCH_ROADS = [ISO8608Road(k=7.0, speed=12.0, seed=s) for s in range(67)]


@pytest.fixture(scope="module")
def scalar_batch(configuration):
    return simulate_batch(configuration, BATCH_ROADS, 1.0, BATCH_DURATION, channels="metrics")


@pytest.fixture(scope="module")
def lanes_batch(configuration):
    return simulate_batch(
        configuration, BATCH_ROADS, 1.0, BATCH_DURATION, channels="metrics", lanes=2, workers=2
    )


def test_batch_lanes_agree_with_the_per_case_integrator(scalar_batch, lanes_batch):
    """67 cases: two chunks on two workers, the last group padded."""
    expected, got = scalar_batch.data, lanes_batch.data
    assert list(got.data_vars) == list(expected.data_vars)
    assert got.sizes == expected.sizes
    assert got.attrs == expected.attrs
    for name in expected.coords:
        np.testing.assert_array_equal(got[name].values, expected[name].values, err_msg=name)
    for name in ("status", "samples", "lift_off_sample", "warnings", "fail_state"):
        np.testing.assert_array_equal(got[name].values, expected[name].values, err_msg=name)
    for name in ("rms_z_p", "rms_theta_p", "rms_phi_p", "rms_acc"):
        np.testing.assert_allclose(got[name].values, expected[name].values, rtol=1e-5)
    peaks = ("peak_acc", "peak_z_p", "peak_theta_p", "peak_phi_p", "peak_stroke")
    for name in (*peaks, "peak_damper_force", "peak_tyre_extension"):
        np.testing.assert_allclose(got[name].values, expected[name].values, rtol=1e-3)
    assert (got["steps"].values >= expected["steps"].values).all()
    for case in (0, 66):
        assert lanes_batch.metrics(case).keys() == scalar_batch.metrics(case).keys()
    # the last case runs with a copy of itself: the scalar integrator's result
    last = got.isel(case=66)
    for name in peaks:
        np.testing.assert_array_equal(last[name].values, expected.isel(case=66)[name].values)


def test_batch_lanes_do_not_depend_on_workers(configuration, lanes_batch):
    serial = simulate_batch(
        configuration, BATCH_ROADS, 1.0, BATCH_DURATION, channels="metrics", lanes=2, workers=1
    )
    xr.testing.assert_identical(serial.data, lanes_batch.data)


def test_batch_lanes_give_the_warnings_of_the_per_case_integrator():
    """Damper stroke beyond its limit and tyre lift-off (with its first sample), 3 cases."""
    short_stroke = paper_configuration("A", damper=paper_prototype_damper().with_(stroke=0.01))
    configurations = [short_stroke, paper_configuration("B"), paper_configuration("A")]
    rough = BumpRoad(height=0.3, speed=6.0, distance=0.5)
    roads = [rough, rough, ISO8608Road(seed=2)]
    expected = simulate_batch(configurations, roads, 0.0, 1.0, 200.0, channels="metrics")
    got = simulate_batch(configurations, roads, 0.0, 1.0, 200.0, channels="metrics", lanes=2)
    for case in range(3):
        assert got.warnings(case) == expected.warnings(case)
    np.testing.assert_array_equal(
        got.data["lift_off_sample"].values, expected.data["lift_off_sample"].values
    )
    assert any(w.startswith("damper rl: stroke") for w in got.warnings(0))
    assert "from sample" in " ".join(got.warnings(1))


@pytest.mark.parametrize(
    ("lanes_value", "channels", "allowed"),
    [(3, "metrics", "2, 4, 8"), (0, "metrics", "2, 4, 8"), (2, None, 'channels="metrics"')],
)
def test_batch_lanes_refuse_what_they_cannot_run(configuration, lanes_value, channels, allowed):
    with pytest.raises(InputError, match=f"lanes = {lanes_value}.*{allowed}"):
        simulate_batch(configuration, BumpRoad(), 0.0, 0.5, channels=channels, lanes=lanes_value)


def test_fixed_step_lanes_take_the_scalar_steps(configuration):
    """Fixed steps on roads without kinks: every lane steps as its scalar run, bit for bit."""
    solver = SolverOptions(fixed_step=True, max_step=1e-3)
    roads = BATCH_ROADS[:3]
    expected = simulate_batch(configuration, roads, 1.0, 0.3, solver=solver, channels="metrics")
    got = simulate_batch(configuration, roads, 1.0, 0.3, solver=solver, channels="metrics", lanes=2)
    xr.testing.assert_identical(got.data, expected.data)
