"""The study runner: grid Dataset (dimensions, units), failed cases, interrupt and resume."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from cargoride.presets.paper import paper_configuration
from cargoride.solver.status import Status
from cargoride.studies.cases import run_case, run_chunk, steady_sine
from cargoride.studies.executors import SerialExecutor
from cargoride.studies.grid import Axis, Study, make_case, merge, nested
from cargoride.studies.runner import run_study
from cargoride.studies.store import CaseStore
from cargoride.vehicle import build_model


def small_study() -> Study:
    return Study(
        "small",
        {"duration": 1.5, "sample_rate": 100.0, "road": {"type": "bump", "distance": 0.2}},
        (
            Axis.over("current", "current", [0.0, 1.6], "A", "damper current"),
            Axis.choices(
                "road",
                {
                    "bump": {"road": {"type": "bump", "distance": 0.2}},
                    "rig": {"road": {"type": "four-post", "frequency": 4.0}, "duration": 5.0},
                },
            ),
            Axis.over("seed_like", "vehicle.geometry", ["paper-table3", "layout"]),
        ),
        history=("z_p", "theta_p"),
    )


def test_grid_patches_merge_and_replace():
    assert nested("road.seed", 3) == {"road": {"seed": 3}}
    base = {"road": {"type": "bump", "height": 0.1}, "current": 0.0}
    assert merge(base, {"road": {"height": 0.2}})["road"] == {"type": "bump", "height": 0.2}
    assert merge(base, {"road": {"type": "harmonic"}})["road"] == {"type": "harmonic"}
    assert base["road"]["height"] == 0.1


def test_dataset_has_declared_dimensions_and_units():
    study = small_study()
    data = run_study(study, SerialExecutor(), progress=False).data
    assert data["peak_z_p"].dims == ("current", "road", "seed_like")
    assert data["peak_z_p"].shape == (2, 2, 2)
    assert data["z_p"].dims == ("current", "road", "seed_like", "time")
    assert data["current"].attrs["units"] == "A"
    assert data["time"].attrs["units"] == "s"
    assert data["peak_z_p"].attrs["units"] == "m"
    assert data["rms_theta_p"].attrs["units"] == "rad"
    assert data["peak_acc"].attrs["units"] == "m/s^2"
    assert data["peak_acc"].dims == ("current", "road", "seed_like", "cargo_item")
    assert data["peak_damper_force"].attrs["units"] == "N"
    assert data["transmissibility"].attrs["units"] == "1"
    assert set(np.unique(data["status"].values)) == {Status.SUCCESS}
    assert np.all(np.isnan(data["transmissibility"].sel(road="bump")))
    assert np.all(data["transmissibility"].sel(road="rig") > 0)
    # the bump cases are shorter than the rig cases: padded with NaN, not cut
    assert np.isnan(data["z_p"].sel(road="bump").isel(time=-1)).all()
    assert json.loads(data.attrs["base_scenario"])["duration"] == 1.5


def test_failed_case_is_recorded_and_the_study_goes_on():
    study = Study(
        "failing",
        {"duration": 1.0, "sample_rate": 100.0},
        (Axis.over("current", "current", [0.5, 9.0], "A"),),
    )
    result = run_study(study, SerialExecutor(), progress=False)
    status = result.data["status"]
    assert status.sel(current=0.5) == Status.SUCCESS
    assert status.sel(current=9.0) == Status.ERROR
    assert "current" in str(result.data["message"].sel(current=9.0).item())
    assert np.isnan(result.data["peak_z_p"].sel(current=9.0))
    assert result.stats.failed == 1


def test_interrupted_study_resumes_with_identical_results(tmp_path):
    study = small_study()
    reference = run_study(study, SerialExecutor(), progress=False).data
    folder = tmp_path / "cases"
    finished = []

    def interrupt(output):
        finished.append(output["id"])
        if len(finished) == 3:
            raise KeyboardInterrupt

    phases: list[str] = []
    with pytest.raises(KeyboardInterrupt):
        run_study(study, SerialExecutor(), folder, progress=False, chunk_size=2, on_case=interrupt,
                  phase=phases.append)  # fmt: skip
    assert CaseStore(folder).done() == set(finished)
    resumed = run_study(study, SerialExecutor(), folder, resume=True, progress=False,
                        phase=phases.append, of="small")  # fmt: skip
    assert resumed.stats.resumed == 3
    assert resumed.stats.ran == len(study.cases()) - 3
    xr.testing.assert_identical(resumed.data, reference)
    again = run_study(study, SerialExecutor(), folder, resume=True, progress=False,
                      phase=phases.append)  # fmt: skip
    assert again.stats.ran == 0
    xr.testing.assert_identical(again.data, reference)
    n = len(study.cases())  # the phase lines count the loaded cases apart from those that run
    assert phases == [f"running the {n} cases", f"running {n - 3} of {n} cases of small; 3 loaded",
                      f"running 0 of {n} cases; {n} loaded"]  # fmt: skip


def test_case_ids_depend_on_the_scenario_only():
    a = small_study().cases()
    b = small_study().cases()
    assert [c["id"] for c in a] == [c["id"] for c in b]
    assert len({c["id"] for c in a}) == len(a)


def test_four_post_case_measures_steady_transmissibility():
    rig = next(c for c in small_study().cases() if c["coords"]["road"] == "rig")
    output = run_case(rig)
    assert output["status"] == Status.SUCCESS
    # The paper's damper locks the pallet to the chassis (docs/paper_study.md): the linear
    # response of the truck with rigid dampers, |(K - w^2 M + i w C)^-1 B| of the pallet heave
    model = build_model(paper_configuration("A", rig["coords"]["seed_like"]))
    # consistency with the package's linear frequency response; 2 % is room for the locked MR
    # damper against the 1e9 N s/m dashpot standing in for it (measured 0.4-0.6 %; a margin)
    locked = abs(model.frequency_response(np.array([4.0]), damper_damping=1e9)[0, 7])
    assert output["metrics"]["transmissibility"] == pytest.approx(locked, rel=0.02)


def test_steady_sine_recovers_amplitude_and_flags_transients():
    t = np.arange(0.0, 30.0, 0.01)
    # a least-squares fit of an exact sine recovers its amplitude and phase to rounding
    amplitude, phase, change = steady_sine(t, 2.0 + 0.3 * np.sin(2 * np.pi * t + 0.5), 1.0)
    assert amplitude == pytest.approx(0.3, rel=1e-9)
    assert phase == pytest.approx(0.5, rel=1e-9)
    assert change == pytest.approx(0.0, abs=1e-9)
    decaying = np.exp(-t / 5.0) * np.sin(2 * np.pi * t)
    # 10 periods (10 s) later the record is exp(-10 / 5) times itself, so the change
    # |a_last - a_before| / a_last is exp(2) - 1 = 6.4
    assert steady_sine(t, decaying, 1.0)[2] > 0.5
    assert np.isnan(steady_sine(t[:50], decaying[:50], 1.0)[0])


ROUGH_BUMP = {"type": "bump", "height": 0.3, "speed": 6.0, "distance": 0.5}


def metrics_only_cases() -> list[dict]:
    """Metrics-only cases: a batch of four (stroke and lift-off warnings, another layout, other
    currents), a scenario that fails to build, a batch that raises (a current out of range), a
    solver failure, and a four-post case (run by run_case)."""
    base = {"duration": 2.0, "sample_rate": 200.0, "road": ROUGH_BUMP}
    scenarios = [
        base,
        {**base, "damper": {"overrides": {"stroke": 0.01}}},
        {**base, "road": {"type": "iso8608", "seed": 4}, "vehicle": {"layout": "C"}},
        {**base, "road": {"type": "harmonic"}, "current": [0.0, 0.4, 0.8, 1.2]},
        {**base, "duration": 1.0, "current": 9.0},
        {**base, "vehicle": {"layout": "Q"}},
        {**base, "duration": 1.0, "solver": {"max_steps": 20}},
        {**base, "duration": 1.0},
        {**base, "duration": 2.5, "road": {"type": "four-post", "frequency": 10.0}},
    ]
    return [make_case(s, study="batch", coords={"k": k}) for k, s in enumerate(scenarios)]


def flatten_record(metrics: dict) -> list[float]:
    """Every number of a case's metrics record (kept dimensions included)."""
    return [x for v in metrics.values() for x in (v.values() if isinstance(v, dict) else [v])]


def test_batched_cases_give_run_case_outputs():
    """Consistency: same keys, status, message and warnings as run_case; metrics to
    rounding (other order of sums)."""
    cases = metrics_only_cases()
    outputs = run_chunk(cases)
    assert [o["id"] for o in outputs] == [c["id"] for c in cases]
    for case, output in zip(cases, outputs, strict=True):
        expected = run_case(case)
        assert list(output) == list(expected)
        for key in ("id", "study", "coords", "status", "message", "warnings", "history"):
            assert output[key] == expected[key], key
        assert list(output["metrics"]) == list(expected["metrics"])
        for name, value in expected["metrics"].items():
            assert output["metrics"][name] == pytest.approx(
                value, rel=1e-12, abs=1e-300, nan_ok=True
            ), name
        finite = {k: v for k, v in output["metrics"].items() if k != "lift_off_time"}
        assert all(np.isfinite(list(flatten_record(finite))))
        assert output["elapsed"] > 0 and output["cpu_time"] > 0
    status = [o["status"] for o in outputs]
    errors = [Status.ERROR, Status.ERROR, Status.TOO_MANY_STEPS]
    assert status == [Status.SUCCESS] * 4 + errors + [Status.SUCCESS] * 2
    assert any("exceeds its +-10 mm" in w for w in outputs[1]["warnings"])  # stroke = 0.01
    assert any("from t = " in w for w in outputs[0]["warnings"])
    assert "current[fl] = 9.0" in outputs[4]["message"]
    assert "vehicle.layout" in outputs[5]["message"]
    assert "maximum number of steps" in outputs[6]["message"] and outputs[6]["metrics"]


def test_batched_case_gives_the_same_output_alone_or_in_a_chunk():
    cases = metrics_only_cases()
    together = run_chunk(cases)
    for case, output in zip(cases, together, strict=True):
        (alone,) = run_chunk([case])
        assert {k: v for k, v in alone.items() if k not in ("elapsed", "cpu_time")} == {
            k: v for k, v in output.items() if k not in ("elapsed", "cpu_time")
        }


def test_study_dataset_has_cf_attributes_and_not_run_cases():
    """CF 1.10 §3.1-3.5: long_name on every variable and coordinate, units on every float,
    flag attributes on status; a case not run is NaN with status not_run."""
    study = Study(
        "cf",
        {"duration": 0.5, "sample_rate": 100.0},
        (Axis.over("current", "current", [0.5], "A"),),
    )
    data = study.assemble({})
    assert data["status"].values.tolist() == [Status.NOT_RUN]
    assert data["message"].values.tolist() == ["not run"]
    data = run_study(study, SerialExecutor(), progress=False).data
    for name, variable in data.variables.items():
        assert "long_name" in variable.attrs, name
        if variable.dtype.kind == "f":
            assert "units" in variable.attrs, name
    assert data["status"].attrs["flag_meanings"].split()[Status.NOT_RUN] == "not_run"
    assert data["peak_stroke"].dims == ("current", "damper")
    assert data.attrs["Conventions"] == "CF-1.10"
