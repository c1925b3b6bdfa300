"""Peak, RMS and amplitude spectra against closed forms (a sinusoid of amplitude a: peak a,
RMS a / sqrt 2, one spectral line of height a; a constant: its value at 0 Hz)."""

from __future__ import annotations

import numpy as np
import pytest

from cargoride.metrics import PALLET_CHANNELS, amplitude_spectrum, peak, rms, summary
from cargoride.presets.paper import paper_configuration
from cargoride.road import BumpRoad
from cargoride.simulation import simulate


def test_peak_and_rms_of_a_sinusoid():
    """Over whole periods: peak = a (sampled at the crests), RMS = a / sqrt(2); an offset b adds
    b^2 to the mean square."""
    t = np.arange(4000) / 1000.0
    x = -0.3 * np.sin(2 * np.pi * 2.0 * t)
    assert peak(x) == pytest.approx(0.3, rel=1e-12)
    assert rms(x) == pytest.approx(0.3 / np.sqrt(2), rel=1e-12)
    assert rms(x + 0.1) == pytest.approx(np.sqrt(0.3**2 / 2 + 0.1**2), rel=1e-12)
    assert peak(np.array([1.0, -2.5, 2.0])) == 2.5
    assert np.isnan(peak(np.zeros(0))) and np.isnan(rms(np.zeros(0)))


@pytest.mark.parametrize("n", [1000, 1001])
def test_amplitude_spectrum_lines(n):
    """Sinusoids on bins 1, 20 and the last one below Nyquist have one line of their
    amplitude each; the mean stays as it is at 0 Hz; the Nyquist line of an even record is not
    doubled (cos(pi k) has amplitude 1)."""
    rate = 200.0
    t = np.arange(n) / rate
    last = (n - 1) // 2
    lines = {1: 0.1, 20: 0.25, last: 0.05}
    x = 0.7 + sum(a * np.sin(2 * np.pi * k * rate / n * t + 1.0) for k, a in lines.items())
    frequency, amplitude = amplitude_spectrum(x, rate)
    np.testing.assert_allclose(frequency, np.arange(n // 2 + 1) * rate / n, rtol=1e-14)
    assert amplitude[0] == pytest.approx(0.7, rel=1e-12)
    for k, a in lines.items():
        assert amplitude[k] == pytest.approx(a, rel=1e-10)
    others = np.delete(amplitude, [0, *lines])
    assert others.max() < 1e-12
    if n % 2 == 0:
        _, nyquist = amplitude_spectrum(np.cos(np.pi * np.arange(n)), rate)
        assert nyquist[-1] == pytest.approx(1.0, rel=1e-12)
        assert nyquist[:-1].max() < 1e-12


def test_summary_of_a_run():
    """summary() holds max |x| and sqrt(mean x^2) of every pallet channel, item acceleration
    and damper channel of the run (written here with numpy on the Dataset's arrays)."""
    result = simulate(paper_configuration("A"), BumpRoad(), 0.5, duration=3.0, sample_rate=200.0)
    data = result.data
    out = summary(data)
    for name in PALLET_CHANNELS:
        values = data[name].values
        assert float(out[f"peak_{name}"]) == np.abs(values).max()
        assert float(out[f"rms_{name}"]) == pytest.approx(np.sqrt(np.mean(values**2)), rel=1e-14)
    acceleration = data["item_acceleration"]
    items = acceleration.coords[acceleration.dims[-1]].values
    for i, item in enumerate(items):
        values = acceleration.values[:, i] if acceleration.dims[0] == "time" else None
        assert values is not None
        at = {acceleration.dims[-1]: item}
        assert float(out["peak_acc"].sel(at)) == np.abs(values).max()
        rms = float(out["rms_acc"].sel(at))
        assert rms == pytest.approx(np.sqrt(np.mean(values**2)), rel=1e-14)
    assert float(out["peak_damper_stroke"]) == np.abs(data["damper_stroke"].values).max()
    assert float(out["peak_damper_force"]) == np.abs(data["damper_force"].values).max()
