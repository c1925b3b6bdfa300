"""Welch PSD in g^2/Hz, Grms and the power of breakpoint profiles."""

import numpy as np
import pytest
import scipy.integrate

from cargoride.cargo.spectra import (
    Psd,
    acceleration_psd,
    breakpoint_power,
    grms,
    record_duration,
)
from cargoride.errors import InputError
from cargoride.vehicle.assembly import GRAVITY


def test_parseval_exact_for_one_boxcar_segment() -> None:
    # One rectangular-window segment: the one-sided periodogram sums to the mean square.
    rng = np.random.default_rng(5)
    x = rng.standard_normal(4096)
    x -= x.mean()
    psd = acceleration_psd(GRAVITY * x, 512.0, segment_duration=8.0, window="boxcar")
    assert psd.averages == 1
    assert psd.resolution == pytest.approx(1 / 8)
    assert np.sum(psd.density) * psd.resolution == pytest.approx(np.var(x), rel=1e-12)


def test_parseval_welch_integral_is_the_variance() -> None:
    # Hann segments with 50 % overlap: the integral of the PSD estimates the variance; for a
    # long white record the two agree to well within 1 %.
    rng = np.random.default_rng(6)
    x = rng.standard_normal((2, 200_000))
    psd = acceleration_psd(GRAVITY * x, 1000.0)
    np.testing.assert_allclose(psd.density.sum(axis=-1) * psd.resolution, x.var(axis=-1), rtol=5e-3)


def test_sine_power_falls_in_one_bin() -> None:
    # A sine on a bin centre with a rectangular window: all its power A^2/2 in that bin.
    fs, f, amplitude = 1000.0, 12.5, 0.3
    t = np.arange(10_000) / fs
    psd = acceleration_psd(amplitude * GRAVITY * np.sin(2 * np.pi * f * t), fs, window="boxcar")
    k = int(np.argmax(psd.density))
    assert psd.frequency[k] == f
    assert psd.density[k] * psd.resolution == pytest.approx(amplitude**2 / 2, rel=1e-10)
    others = np.delete(psd.density, k)
    assert others.max() < 1e-20


def test_white_noise_level() -> None:
    # White noise of variance s^2 sampled at fs has the one-sided density 2 s^2 / fs; Welch
    # averages ~2000 segments here: each bin scatters by ~1/sqrt(2000), the mean far less.
    fs, s = 1000.0, 0.5
    rng = np.random.default_rng(7)
    psd = acceleration_psd(GRAVITY * s * rng.standard_normal(2_000_000), fs)
    inner = psd.density[5:-5]
    assert np.mean(inner) == pytest.approx(2 * s**2 / fs, rel=5e-3)
    assert np.std(inner) / np.mean(inner) < 0.06


def test_grms_over_a_band() -> None:
    f = np.arange(0.0, 500.5, 0.5)
    psd = Psd(f, np.where((f >= 10) & (f < 110), 0.01, 0.0), 0.5, 1)
    # a flat G over a band B: Grms = sqrt(G B)
    assert grms(psd) == pytest.approx(np.sqrt(0.01 * 100))  # default 1-200 Hz holds the band
    assert grms(psd, (10.0, 59.5)) == pytest.approx(np.sqrt(0.01 * 50))


def test_breakpoint_power_closed_forms() -> None:
    # MIL-STD-810H Method 514.8 Annex A: a segment of slope m integrates to
    # G1 f1 / (m + 1) ((f2/f1)^(m+1) - 1), and to G1 f1 ln(f2/f1) for m = -1.
    assert breakpoint_power(np.array([10.0, 100.0]), np.array([0.1, 0.01])) == pytest.approx(
        0.1 * 10 * np.log(10)
    )
    assert breakpoint_power(np.array([10.0, 100.0]), np.array([0.1, 0.001])) == pytest.approx(
        0.1 * 10 / (-1) * (10**-1 - 1)
    )
    # a sub-band of a flat segment, and the clip to the profile's range
    flat = (np.array([5.0, 40.0]), np.array([0.015, 0.015]))
    assert breakpoint_power(*flat, (10.0, 20.0)) == pytest.approx(0.15)
    assert breakpoint_power(*flat, (1.0, 1000.0)) == pytest.approx(0.015 * 35)


def test_numerical_integral_agrees_with_breakpoint_power() -> None:
    f = np.array([1.0, 4.0, 16.0, 40.0, 80.0, 200.0])
    g = np.array([5e-5, 0.01, 0.01, 0.001, 0.001, 1e-5])
    dense = np.geomspace(1.0, 200.0, 200_001)
    values = np.exp(np.interp(np.log(dense), np.log(f), np.log(g)))
    # log-log interpolation integrated independently by scipy.integrate.trapezoid on 200 001
    # geometric points (its error ~1e-8 there): 1e-6
    assert breakpoint_power(f, g) == pytest.approx(
        scipy.integrate.trapezoid(values, dense), rel=1e-6
    )


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"window": "nope"}, "window"),
        ({"overlap": 1.0}, "overlap"),
        ({"segment_duration": 0}, "segment"),
    ],
)
def test_psd_input_errors(kwargs: dict, field: str) -> None:
    with pytest.raises(InputError, match=field):
        acceleration_psd(np.zeros(1000), 100.0, **kwargs)


def test_record_duration_gives_the_asked_resolution_and_averages() -> None:
    fs = 1000.0
    # Welch: resolution 1 / T_seg, and n segments at overlap o span T_seg (1 + (n - 1)(1 - o))
    duration = record_duration(0.5, averages=20, overlap=0.5)
    psd = acceleration_psd(np.zeros(round(duration * fs)), fs, segment_duration=2.0)
    assert (psd.resolution, psd.averages) == (0.5, 20)
    assert record_duration(0.25, averages=1) == 4.0
