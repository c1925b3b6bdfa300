"""Cross-spectral matrix and quadratic forms (cargoride.cargo.cross_spectra) against
``scipy.signal.welch`` of each combined record, and the band-Grms Monte Carlo against Welch of
each item's own acceleration record (an independent implementation)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.signal

from cargoride.cargo.cross_spectra import (
    band_matrix,
    combination_grms,
    combination_psd,
    real_cross_spectra,
)
from cargoride.errors import InputError
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.simulation import simulate
from cargoride.studies.monte_carlo import road_seed_psd_monte_carlo

G = 9.80665  # [m/s^2], standard gravity (CGPM 1901)


def welch_grms(x: np.ndarray, fs: float, nperseg: int, band: tuple[float, float]):  # type: ignore[no-untyped-def]
    """scipy's Welch PSD (Hann, half overlap, means removed) and its band integral."""
    f, p = scipy.signal.welch(x / G, fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2)
    inside = (f >= band[0]) & (f <= band[1])
    return p, np.sqrt(p[..., inside].sum(axis=-1) * (f[1] - f[0]))


def test_quadratic_forms_are_welch_of_the_combined_records() -> None:
    rng = np.random.default_rng(7)
    fs, n = 500.0, 6000
    basis = np.cumsum(rng.normal(size=(3, n)), axis=1) + rng.normal(size=(3, n))  # red + white
    basis[1] += 0.3 * basis[0]  # correlated records: the cross terms matter
    weights = rng.normal(size=(4, 2, 3))
    cross = real_cross_spectra(basis, fs, segment_duration=1.0)
    # Welch with 500-sample segments at half overlap: 500 / 2 + 1 = 251 frequencies and
    # (6000 - 500) / 250 + 1 = 23 averages; a real cross-spectral matrix is symmetric
    assert cross.density.shape == (251, 3, 3) and cross.averages == 23
    np.testing.assert_array_equal(cross.density, cross.density.transpose(0, 2, 1))
    records = weights @ basis
    expected, expected_grms = welch_grms(records, fs, 500, (2.0, 120.0))
    psd = combination_psd(cross, weights)
    # the quadratic form rounds at eps times the basis' cross spectra: to 1e-12 of each
    # record's largest density (the test of the PSD by linearity against scipy's, likewise)
    assert np.all(np.abs(psd.density - expected) <= 1e-12 * expected.max(axis=-1, keepdims=True))
    np.testing.assert_allclose(combination_grms(cross, weights, (2.0, 120.0)), expected_grms,
                               rtol=1e-12)  # fmt: skip
    diagonal = welch_grms(basis, fs, 500, (0.0, 250.0))[1] ** 2
    np.testing.assert_allclose(np.diag(band_matrix(cross, (0.0, 250.0))), diagonal, rtol=1e-12)
    with pytest.raises(InputError, match="weights"):
        combination_psd(cross, np.ones(2))


def test_band_grms_monte_carlo_is_welch_of_each_items_record() -> None:
    """The Monte Carlo's seed Grms and mean PSD against scipy.signal.welch of each seed's own
    simulated record (same records, so only rounding differs: 1e-12)."""
    # layout A: three items off the pallet's centre line (x and y non-zero), so every item's
    # vertical acceleration mixes heave, pitch and roll
    config = paper_configuration("A", "layout")
    road, seeds, duration, fs, skip = ISO8608Road(k=7.0, speed=12.0), [2, 5], 8.0, 500.0, 1.0
    band = (1.0, 200.0)
    mc = road_seed_psd_monte_carlo(
        config, road, seeds, 1.0, duration=duration, sample_rate=fs, skip=skip, workers=1
    )
    psds = []
    for seed in seeds:
        run = simulate(config, dataclasses.replace(road, seed=seed), 1.0, duration=duration,
                       sample_rate=fs)  # fmt: skip
        acc = run.data["acc"].sel(time=slice(skip, None)).transpose("cargo_item", "axis", "time")
        psd, grms = welch_grms(acc.values, fs, round(2.0 * fs), band)
        got = mc["seed_grms"].sel(seed=seed, cargo_item=acc["cargo_item"])
        np.testing.assert_allclose(got.transpose("cargo_item", "axis").values, grms, rtol=1e-12)
        psds.append(psd)
    mean = mc["psd"].sel(statistic="mean").transpose("cargo_item", "axis", "frequency").values
    scale = np.max(psds, axis=(0, -1))[..., None]  # each item and axis' largest density
    assert np.all(np.abs(mean - np.mean(psds, axis=0)) <= 1e-12 * scale)
