"""ISO 2631-1 frequency weightings and ride metrics."""

import numpy as np
import pytest
import scipy.signal

from cargoride.cargo.comfort import (
    ride_metrics,
    weighted_acceleration,
    weighting_filter,
    weighting_magnitude,
)
from cargoride.errors import InputError, UnknownNameError

# ISO 8041-1 Annex B weighting factors, at the nominal frequencies 10^(n/10) Hz.
ISO8041 = [("Wk", 0, 0.4825), ("Wk", 8, 1.054), ("Wk", 12, 0.7743), ("Wd", 0, 1.011)]


@pytest.mark.parametrize(("name", "band", "factor"), ISO8041)
def test_analog_weighting_matches_iso_8041_factors(name: str, band: int, factor: float) -> None:
    # ISO 8041-1 Annex B tabulates four significant digits: half a unit of the last is 5e-4
    assert weighting_magnitude(name, 10 ** (band / 10)) == pytest.approx(factor, abs=5e-4)


@pytest.mark.parametrize(("name", "band", "factor"), ISO8041)
def test_digital_weighting_matches_iso_8041_factors(name: str, band: int, factor: float) -> None:
    # ISO 8041-1 Annex B factors; 1e-3 = the table's rounding (5e-4) plus the bilinear
    # filter's departure from the analog weighting at these bands at fs = 1 kHz (< 2e-4)
    _, h = scipy.signal.sosfreqz(
        weighting_filter(name, 1000.0), worN=[10 ** (band / 10)], fs=1000.0
    )
    assert abs(h[0]) == pytest.approx(factor, abs=1e-3)


@pytest.mark.parametrize("name", ["Wk", "Wd", "Wf"])
def test_digital_follows_analog_to_a_fifth_of_a_percent(name: str) -> None:
    """The digital filter against the analog ISO 2631-1 Annex A transfer functions (weighting_
    magnitude); 0.2 % is the bilinear transform's frequency warping at f / fs <= 0.02."""
    f = np.geomspace(0.02, 2.0, 200) if name == "Wf" else np.geomspace(0.5, 20.0, 200)
    _, h = scipy.signal.sosfreqz(weighting_filter(name, 1000.0), worN=f, fs=1000.0)
    np.testing.assert_allclose(np.abs(h), weighting_magnitude(name, f), rtol=2e-3)


def test_low_sample_rates_stay_within_a_few_percent() -> None:
    # The bilinear transform's warping grows with f / fs between the prewarped corners: at
    # 250 Hz (2.5 x the 100 Hz band limit) Wk and Wd stay within 2.5 % of analog to 20 Hz.
    f = np.geomspace(0.5, 20.0, 200)
    for name in ("Wk", "Wd"):
        _, h = scipy.signal.sosfreqz(weighting_filter(name, 250.0), worN=f, fs=250.0)
        np.testing.assert_allclose(np.abs(h), weighting_magnitude(name, f), rtol=2.5e-2)


def test_a_w_vdv_crest_and_mtvv_of_a_sine() -> None:
    # A sine A sin(2 pi f t) through a weighting of gain W at f: a_w = W A / sqrt 2,
    # VDV = W A (3 T / 8)^(1/4) (the mean of sin^4 is 3/8), crest factor sqrt 2, and every
    # 1 s running RMS equals a_w once the start transient has passed (MTVV: see the burst).
    # 2e-3: the digital filter's departure from the analog gain W (0.2 %, test above).
    fs, f, amplitude, duration = 1000.0, 10**0.8, 0.8, 120.0
    t = np.arange(int(duration * fs)) / fs
    gain = weighting_magnitude("Wk", f)
    m = ride_metrics(amplitude * np.sin(2 * np.pi * f * t), fs, "Wk")
    assert m.a_w == pytest.approx(gain * amplitude / np.sqrt(2), rel=2e-3)
    assert m.vdv == pytest.approx(gain * amplitude * (3 * duration / 8) ** 0.25, rel=2e-3)
    # the filter's start transient overshoots for a few seconds; after it, the crest factor
    # of the weighted sine is sqrt 2
    aw = weighted_acceleration(amplitude * np.sin(2 * np.pi * f * t), fs, "Wk")[10000:]
    assert np.max(np.abs(aw)) / np.sqrt(np.mean(aw**2)) == pytest.approx(np.sqrt(2), rel=2e-3)


def analog_wd(x: np.ndarray, fs: float) -> np.ndarray:
    """``x`` through the analog Wd weighting of ISO 2631-1 Annex A (Table A.2: f1 = 0.4 Hz,
    f2 = 100 Hz, f3 = f4 = 2 Hz, Q4 = 0.63, Q1 = Q2 = 1/sqrt 2, no upward step), written out
    here and integrated by scipy.signal.lsim: H = s^2 / (s^2 + w1 s / Q1 + w1^2) *
    w2^2 / (s^2 + w2 s / Q2 + w2^2) * (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2)."""
    w1, w2, w3, w4, q4, q = (*(2 * np.pi * np.array([0.4, 100.0, 2.0, 2.0])), 0.63, 2**-0.5)
    num = np.polymul([w2**2, 0.0, 0.0], [1 / w3, 1.0])
    den = np.polymul(np.polymul([1, w1 / q, w1**2], [1, w2 / q, w2**2]),
                     [1 / w4**2, 1 / (q4 * w4), 1.0])  # fmt: skip
    return scipy.signal.lsim((num, den), x, np.arange(x.size) / fs)[1]


def test_mtvv_finds_a_burst() -> None:
    """ISO 2631-1 MTVV, the largest running 1 s RMS, of a one-second 5 Hz burst in 60 s:
    that of the analog weighting (``analog_wd``) with a rectangular 1 s window, to 1e-3 (the
    digital filter's departure from the analog one; measured 9e-5). It is 5 % above
    W(5 Hz) 2 / sqrt 2: the high-pass's transient at the burst's start is in the window.
    a_w spreads the burst over 60 s, so MTVV / a_w ~ sqrt(60 / 1) = 7.7 > 5."""
    fs = 400.0
    x = np.zeros(int(60 * fs))
    x[8000:8400] = 2.0 * np.sin(2 * np.pi * 5.0 * np.arange(400) / fs)  # one second of 5 Hz
    m = ride_metrics(x, fs, "Wd")
    energy = np.r_[0.0, np.cumsum(analog_wd(x, fs) ** 2)]
    expected = np.sqrt(np.max(energy[400:] - energy[:-400]) / 400)
    assert m.mtvv == pytest.approx(expected, rel=1e-3)
    assert m.mtvv > 5 * m.a_w


def test_errors() -> None:
    with pytest.raises(UnknownNameError, match="Wk"):
        weighting_filter("Wz", 1000.0)
    with pytest.raises(InputError, match="sample_rate"):
        weighting_filter("Wk", 150.0)
