"""A Result keeps its items' spectra: each PSD and SRS computed once, the same numbers as fresh.

The references are the uncached computations of :mod:`cargoride.item_metrics` and
:func:`cargoride.metrics.summary` on the same Dataset (equal to the bit), and for a changed
Dataset ``scipy.signal.welch`` (Welch 1967) of its item signals.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.signal
import xarray as xr

from cargoride import item_metrics
from cargoride.cargo import spectra
from cargoride.cli.run import write_outputs
from cargoride.item_metrics import CargoOptions, cargo_metrics, item_grms, item_psd, item_srs
from cargoride.metrics import summary
from cargoride.presets.paper import paper_configuration
from cargoride.results import Result
from cargoride.road import BumpRoad, ISO8608Road
from cargoride.scenario import scenario_from_dict
from cargoride.simulation import simulate
from cargoride.vehicle.assembly import GRAVITY


@pytest.fixture(scope="module")
def run() -> Result:
    """Paper layout A on an ISO 8608 road with independent tracks (the pallet rolls too)."""
    return simulate(paper_configuration("A"), ISO8608Road(k=7.0, speed=12.0, seed=2), 1.0,
                    duration=4.0)  # fmt: skip


@pytest.fixture
def counted(monkeypatch):  # type: ignore[no-untyped-def]
    """How often the items' PSD and SRS are computed, wherever from."""
    calls = {"psd": 0, "srs": 0}

    def counting(kind, function):  # type: ignore[no-untyped-def]
        def wrapper(*args, **kwargs):  # type: ignore[no-untyped-def]
            calls[kind] += 1
            return function(*args, **kwargs)

        return wrapper

    psd = counting("psd", spectra.acceleration_psd)
    monkeypatch.setattr(spectra, "acceleration_psd", psd)  # metrics.grms_of's
    monkeypatch.setattr(item_metrics, "acceleration_psd", psd)
    srs = counting("srs", item_metrics.shock_response_spectrum_by_scaling)
    monkeypatch.setattr(item_metrics, "shock_response_spectrum_by_scaling", srs)
    return calls


def test_cached_spectra_equal_fresh_ones_to_the_bit(run: Result, counted) -> None:  # type: ignore[no-untyped-def]
    data = run.data
    result = Result(data)
    options = CargoOptions(profile="mil_std_810h_common_carrier")
    fresh = {
        "psd": item_psd(data, options),
        "grms": item_grms(data, CargoOptions(band=(2.0, 100.0))),
        "srs": item_srs(data, q=options.q),
        "cargo": cargo_metrics(data, options),
        "metrics": summary(data),
    }
    assert counted == {"psd": 4, "srs": 2}  # without a Result, each call computes its own
    for _ in range(2):  # computed, then kept
        cached = {
            "psd": result.psd(options),
            "grms": result.grms((2.0, 100.0)),
            "srs": result.srs(q=options.q),
            "cargo": result.cargo_metrics(options),
            "metrics": result.metrics(),
        }
        for name, value in fresh.items():
            xr.testing.assert_identical(cached[name], value)
            ours = cached[name].variables if name != "grms" else {"grms": cached[name].variable}
            theirs = value.variables if name != "grms" else {"grms": value.variable}
            for key, variable in theirs.items():
                if variable.dtype.kind == "f":  # equal to the bit, NaN where NaN
                    assert ours[key].values.tobytes() == variable.values.tobytes(), (name, key)
    assert counted == {"psd": 5, "srs": 3}  # the Result: one PSD, one SRS
    assert result.spectra().computed == {"psd": 1, "srs": 1}
    acc = data["acc"].values  # and the cargo functions themselves, each finding its basis
    assert (cached["psd"]["psd"].values.tobytes()
            == spectra.acceleration_psd(acc, 1000.0).density.tobytes())  # fmt: skip
    srs = item_metrics.shock_response_spectrum_by_scaling(acc / GRAVITY, 1000.0)
    assert cached["srs"]["maximax"].values.tobytes() == srs.maximax.tobytes()


def test_writing_into_a_returned_spectrum_leaves_the_kept_one(run: Result) -> None:
    result = Result(run.data)
    psd, srs = result.psd(), result.srs()
    expected_psd, expected_srs = psd["psd"].values.copy(), srs["maximax"].values.copy()
    psd["psd"][:] = 0.0
    srs["maximax"] *= 2.0
    np.testing.assert_array_equal(result.psd()["psd"].values, expected_psd)
    np.testing.assert_array_equal(result.srs()["maximax"].values, expected_srs)


def test_spectra_do_not_leak_between_results(run: Result) -> None:
    """Consistency: each Result's PSD is the uncached item_psd of its own data."""
    other = simulate(paper_configuration("A"), BumpRoad(), 1.0, duration=4.0)
    first, second = Result(run.data), Result(other.data)
    a, b = first.psd()["psd"].values, second.psd()["psd"].values
    assert first.spectra() is not second.spectra()
    assert not np.array_equal(a, b)
    np.testing.assert_array_equal(b, item_psd(other.data)["psd"].values)
    np.testing.assert_array_equal(first.psd()["psd"].values, a)
    assert Result(run.data).spectra().computed == {"psd": 0, "srs": 0}  # a new Result: none


def welch_of_items(acc: np.ndarray, fs: float) -> np.ndarray:
    """``scipy.signal.welch`` of each item signal in g, 2 s Hann segments half overlapping."""
    nperseg = round(2.0 * fs)
    return scipy.signal.welch(acc / GRAVITY, fs, nperseg=nperseg, noverlap=nperseg // 2)[1]


def test_a_replaced_dataset_or_acc_drops_the_kept_spectra(run: Result) -> None:
    result = Result(run.data.copy())  # a shallow copy: the same acc, its own time index
    before = result.psd()["psd"].values
    kept = result.spectra()
    assert kept.fits(result.data) and not kept.fits(run.data)
    result.data["acc"] = 2.0 * result.data["acc"]  # a new acc: the PSD four times
    after = result.psd()["psd"].values
    assert result.spectra() is not kept
    expected = welch_of_items(result.data["acc"].values, 1000.0)
    scale = expected.max(axis=-1, keepdims=True)
    assert np.max(np.abs(after - expected) / np.where(scale > 0, scale, 1.0)) <= 1e-12
    # a PSD is quadratic in its record: twice the acceleration, four times the density
    np.testing.assert_allclose(after, 4.0 * before, rtol=1e-12, atol=1e-12 * before.max())
    other = simulate(paper_configuration("A"), BumpRoad(), 1.0, duration=4.0)
    result.data = other.data
    np.testing.assert_array_equal(result.srs()["maximax"].values,
                                  item_srs(other.data)["maximax"].values)  # fmt: skip
    np.testing.assert_array_equal(result.grms().values, item_grms(other.data).values)


def test_cargoride_run_computes_each_spectrum_once(tmp_path: Path, counted) -> None:  # type: ignore[no-untyped-def]
    """``cargoride run``'s summary, cargo table and PSD and SRS figures share one PSD and one
    SRS (the default [cargo] options: the metrics' 2 s Welch segments)."""
    scenario = scenario_from_dict(
        {"name": "cached", "duration": 2.0, "current": 0.5, "road": {"type": "bump"},
         "vehicle": {"cargo": [{"name": "tv", "mass": 300.0, "height": 0.8},
                               {"name": "crate", "mass": 500.0, "x": 1.0, "height": 1.2}]},
         "cargo": {"profile": "mil_std_810h_common_carrier"}},
        "cached.toml", str(tmp_path),
    )  # fmt: skip
    result = scenario.run()
    steps: list[str] = []
    write_outputs(scenario, result, tmp_path, True, steps.append)
    assert "plotting psd.png" in steps and any("srs.png" in step for step in steps)
    assert counted == {"psd": 1, "srs": 1}


def test_the_dashboard_evaluation_computes_each_spectrum_once(counted) -> None:  # type: ignore[no-untyped-def]
    """The dashboard's evaluation shows the cargo table, the PSD and the SRS of one run."""
    from cargoride.dashboard.design import DEFAULT_SCENARIO, evaluate

    evaluation = evaluate(DEFAULT_SCENARIO, "dashboard", ".")
    assert evaluation.psd["psd"].sizes["cargo_item"] == evaluation.cargo.sizes["cargo_item"]
    assert counted == {"psd": 1, "srs": 1}
