"""The batch API: each case equals simulate(), metrics-only equals the metrics of full mode.

Consistency checks throughout: every expected number is another path of the package (a single
``simulate()``, full mode, one chunk or one thread), not a physics value; the physics of the
runs and metrics is checked in the tests of the solver, model and metrics.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from cargoride import batch
from cargoride.batch import simulate_batch
from cargoride.errors import InputError, SimulationError, UnknownNameError
from cargoride.metrics import CARGO_ITEM, flatten
from cargoride.presets.paper import paper_configuration
from cargoride.presets.paper_damper import paper_prototype_damper
from cargoride.road import BumpRoad, HarmonicRoad, ISO8608Road
from cargoride.simulation import SolverOptions, simulate
from cargoride.solver.status import Status

DURATION = 2.0
ROADS = [ISO8608Road(seed=3), BumpRoad(distance=0.5), HarmonicRoad(), ISO8608Road(seed=4)]
CURRENTS = [0.5, 2.0, (0.2, 0.4, 0.6, 0.8), 0.0]


@pytest.fixture(scope="module")
def configurations():
    return [paper_configuration("A"), paper_configuration("C", "layout")] * 2


@pytest.fixture(scope="module")
def full(configurations):
    return simulate_batch(configurations, ROADS, CURRENTS, duration=DURATION, workers=2)


@pytest.fixture(scope="module")
def singles(configurations):
    return [
        simulate(c, r, i, duration=DURATION)
        for c, r, i in zip(configurations, ROADS, CURRENTS, strict=True)
    ]


def test_every_channel_is_bit_identical_to_simulate(full, singles):
    for case, single in enumerate(singles):
        batch = full.data.isel(case=case)
        for name, variable in single.data.data_vars.items():
            values = batch[name]
            if CARGO_ITEM in variable.dims:  # the batch's item axis is the union over layouts
                values = values.sel(cargo_item=single.data[CARGO_ITEM].values)
            np.testing.assert_array_equal(values.values, variable.values, err_msg=name)
        assert int(batch["steps"]) == single.data.attrs["steps"]
        assert int(batch["rhs_calls"]) == single.data.attrs["rhs_calls"]


def test_metrics_equal_those_of_simulate(full, singles):
    for case, single in enumerate(singles):
        expected = {k: float(v) for k, v in flatten(single.metrics()).data_vars.items()}
        got = {k: float(v) for k, v in flatten(full.metrics(case)).data_vars.items()}
        assert got.keys() == expected.keys()
        for name, value in expected.items():
            assert got[name] == pytest.approx(value, rel=1e-12, abs=1e-300, nan_ok=True), name


@pytest.mark.parametrize("workers", [1, 2], ids=["serial", "parallel"])
def test_metrics_only_equals_full_mode(configurations, full, workers):
    metrics = simulate_batch(
        configurations, ROADS, CURRENTS, duration=DURATION, channels="metrics", workers=workers
    )
    assert "time" not in metrics.data.dims
    for name, variable in metrics.data.data_vars.items():
        if name == "road":
            continue
        np.testing.assert_array_equal(
            variable.values,
            full.data[name].sel(cargo_item=variable[CARGO_ITEM]).values
            if CARGO_ITEM in variable.dims
            else full.data[name].values,
            err_msg=name,
        )


@pytest.mark.parametrize("channels", ["metrics", None], ids=["metrics", "channels"])
def test_warnings_and_messages_equal_those_of_simulate(channels):
    """Damper stroke beyond its limit, tyre lift-off (with its first time), a failed run."""
    short_stroke = paper_configuration("A", damper=paper_prototype_damper().with_(stroke=0.01))
    configurations = [short_stroke, paper_configuration("B"), paper_configuration("A")]
    rough = BumpRoad(height=0.3, speed=6.0, distance=0.5)
    roads = [rough, rough, ISO8608Road(seed=2)]
    out = simulate_batch(
        configurations, roads, 0.0, duration=1.0, sample_rate=200.0, channels=channels, workers=1
    )
    tiny = SolverOptions(max_steps=30)
    failed = simulate_batch(configurations[2], roads[2], 0.0, duration=1.0, sample_rate=200.0,
                            solver=tiny, channels=channels, throw=False)  # fmt: skip
    for case, config in enumerate(configurations):
        single = simulate(config, roads[case], 0.0, duration=1.0, sample_rate=200.0)
        assert out.warnings(case) == single.warnings
        assert out.message(case) == single.message
        tyre_force, t = single.data["tyre_force"].values, single.data["time"].values
        first = [t[np.argmax(f < 0)] if (f < 0).any() else np.nan for f in tyre_force.T]
        np.testing.assert_array_equal(out.data["lift_off_time"].values[case], first)
    peaks = np.abs(
        simulate(short_stroke, rough, 0.0, duration=1.0, sample_rate=200.0)
        .data["damper_stroke"]
        .values
    )
    corners = ("fl", "fr", "rl", "rr")
    beyond = [c for c, p in zip(corners, peaks.max(axis=0), strict=True) if p > 0.01]
    warned = [w.split(":")[0].removeprefix("damper ") for w in out.warnings(0) if "stroke" in w]
    assert warned == beyond and beyond  # the stroke limit set above: 10 mm
    assert "from t = " in " ".join(out.warnings(1))
    single = simulate(
        configurations[2], roads[2], 0.0, duration=1.0, sample_rate=200.0, solver=tiny, throw=False
    )
    assert failed.message(0) == single.message
    assert "maximum number of steps" in single.message


def test_selected_channels_only(configurations):
    out = simulate_batch(
        configurations[:2], ROADS[:2], 1.0, duration=0.5, channels=["z_p", "damper_force"]
    )
    histories = [n for n, v in out.data.data_vars.items() if "time" in v.dims]
    assert sorted(histories) == ["damper_force", "z_p"]
    assert out.data["damper_force"].dims == ("case", "time", "damper")


def test_one_configuration_road_and_current_broadcast_to_every_case():
    roads = [ISO8608Road(seed=s) for s in range(3)]
    out = simulate_batch(paper_configuration("A"), roads, 1.0, duration=0.5, channels="metrics")
    assert out.data.sizes["case"] == 3
    assert out.ok.all()
    assert len(set(out.data["peak_z_p"].values)) == 3  # three different roads


def test_errors_name_what_to_change():
    config = paper_configuration("A")
    with pytest.raises(InputError, match="batch sizes"):
        simulate_batch([config, config], [BumpRoad()] * 3, 0.0, duration=0.5)
    with pytest.raises(UnknownNameError, match="did you mean"):
        simulate_batch(config, BumpRoad(), 0.0, duration=0.5, channels="metric")
    with pytest.raises(UnknownNameError, match="z_p"):
        simulate_batch(config, BumpRoad(), 0.0, duration=0.5, channels=["z_pp"])
    with pytest.raises(InputError, match="solver.method"):
        simulate_batch(
            config, BumpRoad(), 0.0, duration=0.5, solver=SolverOptions(method="scipy-RK45")
        )
    with pytest.raises(InputError, match="current"):
        simulate_batch(config, BumpRoad(), [0.5, 3.0], duration=0.5)


def test_a_failed_case_is_recorded_or_raised():
    config = paper_configuration("A")
    roads = [BumpRoad(), BumpRoad()]
    tiny = SolverOptions(max_steps=10)
    out = simulate_batch(
        config, roads, 0.0, duration=0.5, solver=tiny, channels="metrics", throw=False
    )
    assert not out.ok.any()
    assert (out.data["samples"].values < 501).all()  # 0.5 s at 1 kHz has 501 samples
    kept = simulate_batch(
        config, roads, 0.0, duration=0.5, solver=tiny, channels="metrics", throw=False,
        accelerations=True,
    ).accelerations  # fmt: skip
    assert kept is not None
    for case, samples in enumerate(out.data["samples"].values):  # NaN after the failure
        assert np.isfinite(kept.values[case, :samples]).all()
        assert np.isnan(kept.values[case, samples:]).all()
    with pytest.raises(SimulationError, match="case 0"):
        simulate_batch(config, roads, 0.0, duration=0.5, solver=tiny, channels="metrics")


def test_metrics_only_batch_refuses_too_many_samples(paper_a):
    """The sample limit of simulate() holds for metrics-only batches too (the t_out grid alone
    would take 8 bytes a sample)."""
    with pytest.raises(InputError, match="duration \\* sample_rate"):
        simulate_batch(paper_a, BumpRoad(), 0.0, duration=1e6, sample_rate=1e3, channels="metrics")


@pytest.mark.parametrize("workers", [1, 2])
def test_a_bad_case_deep_in_a_metrics_batch_raises_its_error(workers):
    """An error while packing a later chunk (here a current out of range) reaches the caller
    from the packing thread; the worker threads stop instead of waiting for more chunks."""
    config = paper_configuration("A")
    currents = [0.5] * 30
    currents[25] = 3.0
    with pytest.raises(InputError, match="current"):
        simulate_batch(
            config, BumpRoad(), currents, duration=0.2, channels="metrics", workers=workers
        )


def assert_same_bits(got: xr.Dataset, expected: xr.Dataset) -> None:
    """The same variables, coordinates and attributes in the same order, the same bits."""
    xr.testing.assert_identical(got, expected)
    assert list(got.variables) == list(expected.variables)
    assert list(got.coords) == list(expected.coords)
    assert list(got.sizes.items()) == list(expected.sizes.items())
    for name, variable in expected.variables.items():
        values, expected_values = got[name].values, variable.values
        assert values.dtype == expected_values.dtype, name
        if values.dtype.kind == "O":
            assert values.tolist() == expected_values.tolist(), name
        else:
            assert values.tobytes() == expected_values.tobytes(), name


def test_metrics_in_the_calling_thread_equal_the_threaded_run(monkeypatch):
    """One worker, or a batch of one chunk, runs without threads: bit for bit the result of the
    packing thread and worker threads."""
    threads = []
    run_threads = batch._run_threads

    def counted(prepare, run, bounds, n_workers):  # type: ignore[no-untyped-def]
        threads.append(n_workers)
        run_threads(prepare, run, bounds, n_workers)

    monkeypatch.setattr(batch, "_run_threads", counted)
    configurations = [paper_configuration("A"), paper_configuration("C", "layout")] * 3
    roads = [ISO8608Road(seed=s) for s in range(5)] + [BumpRoad(height=0.3, distance=0.2)]
    options = {"duration": 0.5, "channels": "metrics", "labels": [f"run {i}" for i in range(6)]}
    threaded = simulate_batch(configurations, roads, 1.0, workers=2, **options).data
    assert threads == [2]
    serial = simulate_batch(configurations, roads, 1.0, workers=1, **options).data
    assert threads == [2]
    assert_same_bits(serial, threaded)
    same_layout = simulate_batch(
        configurations[0], roads[:4], 1.0, duration=0.5, channels="metrics"
    )
    assert threads == [2, 2]
    one = simulate_batch(
        configurations[0], roads[2], 1.0, duration=0.5, channels="metrics", labels=[2]
    )
    assert threads == [2, 2]
    assert_same_bits(one.data, same_layout.data.isel(case=[2]))


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failed_integration_in_a_metrics_batch_raises_and_stops_it(monkeypatch, workers):
    """An exception while integrating a chunk reaches the caller; no further chunk starts
    (with two workers the other one may be in the middle of its chunk)."""
    calls = []
    integrate = batch.run_metrics_serial

    def failing(*args):  # type: ignore[no-untyped-def]
        calls.append(len(calls))
        if len(calls) == 2:
            raise RuntimeError("chunk failed")
        integrate(*args)

    monkeypatch.setattr(batch, "run_metrics_serial", failing)
    config = paper_configuration("A")
    with pytest.raises(RuntimeError, match="chunk failed"):
        simulate_batch(
            config, BumpRoad(), [0.5] * 40, duration=0.2, channels="metrics", workers=workers
        )
    assert len(calls) <= (2 if workers == 1 else 3)


def test_equal_configurations_share_one_packed_model_across_calls():
    """Frozen configurations that compare equal are assembled once per process; configurations
    compare without their notes, so the notes are part of the cache key."""
    first, blocks = batch._packed_model(paper_configuration("A"), ())
    again, _ = batch._packed_model(paper_configuration("A"), ())
    assert again is first
    noted = paper_configuration("A").with_(notes=("measured in the lab",))
    other, _ = batch._packed_model(noted, noted.notes)
    assert other is not first and "measured in the lab" in other.notes
    assert not any(block.flags.writeable for block in blocks.values())
    assert first.damper_rows.flags.writeable  # the model's own arrays stay as they were
    road = ISO8608Road(seed=3)
    out = simulate_batch(
        [paper_configuration("A"), noted], road, 1.0, duration=1.0, channels="metrics"
    )
    np.testing.assert_array_equal(out.data["peak_z_p"].values[0], out.data["peak_z_p"].values[1])


@pytest.mark.parametrize("channels", [None, ["z_p", "item_acceleration", "damper_force"]])
def test_time_histories_in_several_chunks_equal_one_chunk(
    configurations, full, monkeypatch, channels
):
    """Histories run in chunks of about CHANNEL_SAMPLES samples (here two cases a chunk, with
    different item layouts in one batch): the same Dataset, bit for bit, as in one chunk."""
    monkeypatch.setattr(batch, "CHANNEL_SAMPLES", 1)
    chunked = simulate_batch(
        configurations, ROADS, CURRENTS, duration=DURATION, workers=2, channels=channels
    ).data
    whole = full.data if channels is None else full.data[[*channels, *_summary(full.data)]]
    xr.testing.assert_identical(chunked[list(whole.data_vars)], whole)
    for name in whole.data_vars:
        if whole[name].dtype.kind == "f":
            np.testing.assert_array_equal(
                chunked[name].values.view(np.int64), whole[name].values.view(np.int64), name
            )


def _summary(data: xr.Dataset) -> list[str]:
    """The per-case variables (metrics, warnings, solver statistics) of a batch Dataset."""
    return [name for name, v in data.data_vars.items() if "time" not in v.dims]


@pytest.mark.parametrize("channels", ["metrics", None], ids=["metrics", "channels"])
def test_every_batch_variable_and_coordinate_has_cf_attributes(configurations, channels):
    """CF 1.10 §3.1-3.3: long_name on every variable and coordinate, units on every float."""
    out = simulate_batch(configurations[:2], ROADS[:2], 1.0, duration=0.2, channels=channels)
    for name, variable in out.data.variables.items():
        assert "long_name" in variable.attrs, name
        if variable.dtype.kind == "f":
            assert "units" in variable.attrs, name
    assert out.data.attrs["Conventions"] == "CF-1.10"
    assert list(out.data.status.attrs["flag_values"]) == [int(s) for s in Status]


@pytest.mark.parametrize("workers", [1, 2], ids=["serial", "parallel"])
def test_kept_accelerations_are_the_item_channels_and_leave_the_metrics_alone(
    configurations, full, workers
):
    from cargoride.cargo.kinematics import axis_rows
    from cargoride.vehicle import build_model

    plain = simulate_batch(
        configurations, ROADS, CURRENTS, duration=DURATION, channels="metrics", workers=workers
    )
    kept = simulate_batch(
        configurations,
        ROADS,
        CURRENTS,
        duration=DURATION,
        channels="metrics",
        workers=workers,
        accelerations=True,
    )
    assert plain.accelerations is None and kept.accelerations is not None
    for name, variable in plain.data.data_vars.items():
        np.testing.assert_array_equal(kept.data[name].values, variable.values, err_msg=name)
    q_dd = kept.accelerations
    assert q_dd.dims == ("case", "time", "dof") and q_dd.sizes["dof"] == 10
    np.testing.assert_array_equal(q_dd["time"].values, full.data["time"].values)
    for case, config in enumerate(configurations):
        model = build_model(config)
        acc = full.data["acc"].isel(case=case).sel(cargo_item=list(model.items)).values
        # the item channels from the history path (cargoride.results.item_axes_acceleration)
        # against axis_rows times the kept q'': the same numbers to rounding
        items = np.einsum("iad,td->iat", axis_rows(model), q_dd.isel(case=case).values)
        assert np.all(np.abs(items - acc) <= 1e-13 * np.abs(acc).max(axis=-1, keepdims=True))
    with pytest.raises(InputError, match="accelerations"):
        simulate_batch(configurations[0], ROADS[0], duration=DURATION, accelerations=True)
