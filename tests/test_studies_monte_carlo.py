"""Monte Carlo over road seeds (cargoride.studies.monte_carlo): statistics against numpy, and
the median over seeds of an item's RMS acceleration against the linear random-vibration closed
form on an ISO 8608 road."""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable

import numpy as np
import pytest
import scipy.signal
import xarray as xr

from cargoride.errors import InputError
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.road_profile import ISO_BAND
from cargoride.simulation import simulate
from cargoride.studies.monte_carlo import (
    nan_quantiles,
    percentile_standard_error,
    road_seed_monte_carlo,
    road_seed_psd_monte_carlo,
    seed_statistics,
)
from cargoride.vehicle import build_model
from tests.conftest import dashpot

C_DAMPER = 3000.0  # [N s/m], the MR damper's linear limit (Spencer et al. 1997: a dashpot)
SPEED, DURATION, SEEDS = 12.0, 60.0, 24
G = 9.80665  # [m/s^2], standard gravity (CGPM 1901)


def test_seed_statistics_are_numpys() -> None:
    rng = np.random.default_rng(1)
    values = rng.normal(2.0, 0.5, size=(40, 3))
    data = xr.Dataset(
        {"x": (("seed", "cargo_item"), values, {"units": "g"}), "label": ("seed", ["a"] * 40)}
    )
    stats = seed_statistics(data, percentiles=(10, 50, 97.5))
    assert stats["statistic"].values.tolist() == ["mean", "std", "sem", "p10", "p50", "p97.5"]
    assert "label" not in stats and stats["x"].attrs["units"] == "g"
    x = stats["x"]
    np.testing.assert_allclose(x.sel(statistic="mean"), values.mean(0), rtol=1e-14)
    np.testing.assert_allclose(x.sel(statistic="std"), values.std(0, ddof=1), rtol=1e-14)
    np.testing.assert_allclose(x.sel(statistic="sem"), values.std(0, ddof=1) / np.sqrt(40))
    for q in (10, 50, 97.5):
        np.testing.assert_allclose(x.sel(statistic=f"p{q:g}"), np.percentile(values, q, axis=0))
    with pytest.raises(InputError, match="percentiles"):
        seed_statistics(data, percentiles=(101,))


def metrics_with_gaps(n: int) -> xr.Dataset:
    """Per-seed metrics of every layout seed_statistics meets: seed first, middle and last, a
    column with some NaN, an all-NaN column (a tyre that never lifts off), integers, float32, a
    dimension of one."""
    rng = np.random.default_rng(7)
    spread = rng.normal(0.0, 1.0, size=(4, n, 5))
    spread[0, : n // 2, 1] = np.nan
    spread[2, :, 3] = np.nan
    return xr.Dataset(
        {
            "spread": (("cargo_item", "seed", "frequency"), spread, {"units": "g^2/Hz"}),
            "lift_off_time": ("seed", np.full(n, np.nan), {"units": "s"}),
            "counts": ("seed", rng.integers(0, 50, n)),
            "peak": (("seed", "wheel"), rng.gamma(2.0, size=(n, 4)).astype(np.float32)),
            "one_damper": (("seed", "damper"), rng.normal(size=(n, 1))),
            "label": ("seed", ["a"] * n),
        },
        coords={"cargo_item": ("cargo_item", list("pqrs"), {"long_name": "item"})},
    )


@pytest.mark.parametrize("n", [2, 9, 48, 300])
def test_seed_statistics_equal_numpy_per_variable(n: int) -> None:
    # the reference is numpy's own reduction of each variable alone: nanmean, nanstd (ddof 1)
    # and nanquantile ('linear', Hyndman & Fan 1996 definition 7)
    data = metrics_with_gaps(n)
    qs = (0.0, 5.0, 50.0, 95.0, 100.0)
    stats = seed_statistics(data, "seed", qs)
    assert set(stats.data_vars) == {"spread", "lift_off_time", "counts", "peak", "one_damper"}
    assert stats.attrs == {"realisations": n}
    for name in stats.data_vars:
        variable = data[name]
        values, axis = variable.values.astype(float), variable.dims.index("seed")
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            std = np.nanstd(values, axis=axis, ddof=1)
            expected = [
                np.nanmean(values, axis=axis),
                std,
                std / np.sqrt(np.sum(~np.isnan(values), axis=axis)),
                *np.nanquantile(values, [q / 100 for q in qs], axis=axis),
            ]
        got = stats[name]
        assert got.attrs == variable.attrs
        assert got.dims == ("statistic", *(d for d in variable.dims if d != "seed"))
        np.testing.assert_allclose(got.values, np.stack(expected), rtol=1e-15, atol=0)
        np.testing.assert_array_equal(got.values, np.stack(expected))  # numpy's own sums
    assert np.isnan(stats["lift_off_time"]).all()
    assert stats["cargo_item"].attrs == {"long_name": "item"}


def test_seed_statistics_of_one_seed() -> None:
    data = metrics_with_gaps(1)
    stats = seed_statistics(data, "seed")
    peak = data["peak"].values[0].astype(float)
    np.testing.assert_array_equal(stats["peak"].sel(statistic="mean"), peak)
    for label in ("p5", "p50", "p95"):  # every percentile of one value is that value
        np.testing.assert_array_equal(stats["peak"].sel(statistic=label), peak)
    assert np.isnan(stats["peak"].sel(statistic=["std", "sem"])).all()


def test_nan_quantiles_are_numpys() -> None:
    rng = np.random.default_rng(11)
    values = rng.integers(0, 6, size=(200, 13)).astype(float)  # ties
    values[rng.random(values.shape) < 0.3] = np.nan
    values[0] = np.nan
    quantiles = [0.0, 0.01, 0.25, 0.5, 0.7, 0.975, 1.0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        expected = np.nanquantile(values, quantiles, axis=-1)
    np.testing.assert_array_equal(nan_quantiles(values, quantiles), expected)


def test_percentile_standard_error_of_the_median() -> None:
    # Kendall & Stuart vol. 1 §10.10: the median of n normal draws has standard error
    # sqrt(pi / 2) sigma / sqrt(n) = 1.2533 sigma / sqrt(n).
    assert percentile_standard_error(2.0, 100, 50) == pytest.approx(np.sqrt(np.pi / 2) * 0.2)


def item_response(model, frequency: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    """|H(f)|^2 [1/s^4] of each item's vertical acceleration per road height on identical
    tracks: ``H = -w^2 row (K - w^2 M + i w C)^-1 (B_k + i w B_c) u``, u = (1, 1, e^-iwT,
    e^-iwT), the rear axle a wheelbase T = L / v behind; shape (n_freq, n_items)."""
    c = model.C + C_DAMPER * model.damper_rows.T @ model.damper_rows
    delay = model.config.truck.wheelbase / SPEED
    rows = model.item_rows()
    response = np.empty((np.size(frequency), rows.shape[0]))
    for i, f in enumerate(np.atleast_1d(frequency)):
        w = 2.0 * np.pi * f
        u = np.array([1.0, 1.0, np.exp(-1j * w * delay), np.exp(-1j * w * delay)])
        q = np.linalg.solve(
            model.K - w**2 * model.M + 1j * w * c, (model.B_k + 1j * w * model.B_c) @ u
        )
        response[i] = np.abs(w**2 * (rows @ q)) ** 2
    return response


def road_psd(frequency: np.ndarray, gd0: float) -> np.ndarray:
    """One-sided road-height PSD [m^2/Hz] in time at speed v: G(f) = Gd(f / v) / v, Gd(n) =
    Gd(n0) (n / n0)^-2 with n0 = 0.1 cycles/m inside the band (ISO 8608:2016)."""
    n = np.asarray(frequency) / SPEED
    inside = (n >= ISO_BAND[0]) & (n <= ISO_BAND[1])
    return np.where(inside, gd0 * (n / 0.1) ** -2.0, 0.0) / SPEED


def linear_item_rms_g(model, gd0: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Stationary RMS [g] of each item's vertical acceleration: sigma^2 = integral over the ISO
    8608 band of Gd(n) |H(2 pi n v)|^2 dn (the response spectral density is |H|^2 times the
    input's: Newland, An Introduction to Random Vibrations, ch. 7)."""
    f = np.geomspace(*ISO_BAND, 20001) * SPEED
    density = road_psd(f, gd0)[:, None] * item_response(model, f)
    return np.sqrt(np.trapezoid(density, f, axis=0)) / G


def test_median_item_rms_over_seeds_is_the_linear_closed_form() -> None:
    config = paper_configuration("A", "layout", damper=dashpot(C_DAMPER))
    road = ISO8608Road(speed=SPEED, k=7.0, coherence="identical")
    mc = road_seed_monte_carlo(
        config, road, range(SEEDS), 0.0, duration=DURATION, sample_rate=200.0, workers=2
    )
    expected = linear_item_rms_g(build_model(config), road.gd0)
    stats = mc.statistics["rms_g_z"]
    assert mc.data["rms_g_z"].sizes["seed"] == SEEDS
    # The run starts at rest and the road fades in: the first t0 = (fade-in + wheelbase) / v
    # plus 2 s of settling are not stationary, which can lower the RMS by up to t0 / (2 T).
    t0 = (road.fade_in + config.truck.wheelbase) / SPEED + 2.0
    start = t0 / (2.0 * DURATION)
    for item, sigma in zip(stats["cargo_item"].values, expected, strict=True):
        one = stats.sel(cargo_item=item)
        error = percentile_standard_error(float(one.sel(statistic="std")), SEEDS, 50.0)
        median = float(one.sel(statistic="p50"))
        assert sigma * (1.0 - start) - 3.0 * error <= median <= sigma + 3.0 * error, item
        assert float(one.sel(statistic="p5")) < median < float(one.sel(statistic="p95"))
        assert error < 0.01 * sigma  # the check is tight: 24 seeds of 60 s


def expected_welch(density: Callable[[np.ndarray], np.ndarray], frequency: np.ndarray,
                   fs: float, nperseg: int) -> np.ndarray:  # fmt: skip
    """Expected value of a one-sided Welch estimate (periodic Hann, ``nperseg`` samples) of a
    process of one-sided PSD ``density``: E P(f) = integral over nu > 0 of S(nu) (K(f - nu) +
    K(f + nu)) dnu, K = |W|^2 / (fs sum w^2) the window's spectral kernel (Bendat & Piersol,
    Random Data, 4th ed., §8.5: the estimate is the true PSD smoothed by the window). The
    kernel comes from a zero-padded FFT, on whose grid the integral is a sum."""
    pad = 64 * nperseg
    w = scipy.signal.get_window("hann", nperseg)
    kernel = np.abs(np.fft.fft(w, pad)) ** 2 / (fs * np.sum(w**2))
    dnu = fs / pad
    j = np.arange(1, pad // 2)
    s = density(j * dnu)
    out = []
    for f in frequency:
        k = round(f / dnu)
        weight = kernel[(k - j) % pad] + kernel[(k + j) % pad]
        out.append(weight @ s * dnu)
    return np.array(out)


def test_mean_item_psd_over_seeds_is_the_linear_closed_form() -> None:
    config = paper_configuration("A", "layout", damper=dashpot(C_DAMPER))
    road = ISO8608Road(speed=SPEED, k=7.0, coherence="identical")
    skip = (road.fade_in + config.truck.wheelbase) / SPEED + 2.0  # start from rest, fade-in
    fs, seeds = 200.0, 16
    mc = road_seed_psd_monte_carlo(
        config, road, range(seeds), 0.0, duration=40.0, sample_rate=fs, skip=skip, workers=2,
        chunk=6,
    )  # fmt: skip
    model = build_model(config)
    frequency = np.arange(1.0, 10.01, 0.5)
    expected = expected_welch(
        lambda f: road_psd(f, road.gd0)[:, None] * item_response(model, f) / G**2,
        frequency, fs, round(2.0 * fs),
    )  # fmt: skip
    psd = mc["psd"].sel(axis="z", cargo_item=list(model.items), frequency=frequency)
    psd = psd.transpose("statistic", "frequency", "cargo_item")
    mean, sem = psd.sel(statistic="mean").values, psd.sel(statistic="sem").values
    # Identical tracks put deep wheelbase notches in |H|^2 (front and rear inputs cancel):
    # the window's smoothing changes the expected estimate by up to a factor 40 there.
    assert np.all(np.abs(mean - expected) <= 3.0 * sem)
    assert np.all(sem < 0.05 * expected)  # the check is tight: 16 seeds of 40 s


def test_per_seed_psd_and_grms_are_single_runs_and_percentiles_numpys() -> None:
    """Consistency with single runs of each seed; the statistics against numpy.percentile."""
    config = paper_configuration("A", "layout")
    road, seeds, duration, fs = ISO8608Road(), [3, 7, 11], 6.0, 200.0
    mc = road_seed_psd_monte_carlo(
        config, road, seeds, 0.5, duration=duration, sample_rate=fs, workers=1, chunk=2,
        percentiles=(10.0, 50.0, 90.0),
    )  # fmt: skip
    runs = [
        simulate(config, dataclasses.replace(road, seed=s), 0.5, duration=duration, sample_rate=fs)
        for s in seeds
    ]
    order = ("cargo_item", "axis")
    for seed, run in zip(seeds, runs, strict=True):
        single = run.grms().transpose(*order)
        one = mc["seed_grms"].sel(seed=seed, cargo_item=single["cargo_item"]).transpose(*order)
        np.testing.assert_allclose(one.values, single.values, rtol=1e-12, atol=0.0)
    grms = mc["seed_grms"].transpose("seed", *order).values
    psds = np.stack([r.psd()["psd"].sel(cargo_item=mc["cargo_item"]).values for r in runs])
    # the Monte Carlo's PSD is a quadratic form in the pallet's cross spectra, which rounds at
    # eps times them: to 1e-12 of each item and axis' largest density
    scale = psds.max(axis=(0, -1))[..., None]
    assert mc["psd"].attrs["units"] == "g^2/Hz" and mc["grms"].attrs["units"] == "g"
    assert mc["statistic"].values.tolist() == ["mean", "std", "sem", "p10", "p50", "p90"]
    for q in (10.0, 50.0, 90.0):
        label = f"p{q:g}"
        got = mc["grms"].sel(statistic=label).transpose(*order).values
        np.testing.assert_allclose(got, np.percentile(grms, q, axis=0), rtol=1e-14)
        psd = mc["psd"].sel(statistic=label).transpose(*order, "frequency").values
        assert np.all(np.abs(psd - np.percentile(psds, q, axis=0)) <= 1e-12 * scale)
    mean = mc["psd"].sel(statistic="mean").transpose(*order, "frequency").values
    assert np.all(np.abs(mean - psds.mean(axis=0)) <= 1e-12 * scale)
    with pytest.raises(InputError, match="skip"):
        road_seed_psd_monte_carlo(config, road, seeds, duration=duration, skip=duration)
    with pytest.raises(InputError, match="seeds"):
        road_seed_psd_monte_carlo(config, road, [1, 1], duration=duration)
