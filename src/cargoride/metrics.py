"""Metrics of a result: peak and RMS (paper Tables 4, 5), amplitude spectra (Figs. 7-10)."""

from __future__ import annotations

import numpy as np
import xarray as xr

PALLET_CHANNELS = ("z_p", "theta_p", "phi_p")


def peak(signal: np.ndarray) -> float:
    """max |x|."""
    x = np.asarray(signal, dtype=float)
    return float(np.max(np.abs(x))) if x.size else float("nan")


def rms(signal: np.ndarray) -> float:
    """sqrt(mean(x^2)) over equally spaced samples."""
    x = np.asarray(signal, dtype=float)
    return float(np.sqrt(np.mean(x**2))) if x.size else float("nan")


def amplitude_spectrum(signal: np.ndarray, sample_rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Single-sided amplitude spectrum: a sinusoid of amplitude a gives a peak of a.

    Returns ``(frequency [Hz], amplitude [units of the signal])``. The mean is kept (bin 0).
    """
    x = np.asarray(signal, dtype=float)
    n = x.size
    spectrum = np.abs(np.fft.rfft(x)) / n
    spectrum[1:] *= 2.0
    if n % 2 == 0:
        spectrum[-1] /= 2.0
    return np.fft.rfftfreq(n, 1.0 / sample_rate), spectrum


def summary(data: xr.Dataset) -> dict[str, float]:
    """Peak and RMS of pallet heave, pitch, roll and of every item's vertical acceleration."""
    out: dict[str, float] = {}
    for name in PALLET_CHANNELS:
        out[f"peak_{name}"] = peak(data[name].values)
        out[f"rms_{name}"] = rms(data[name].values)
    for item in data["item"].values:
        acc = data["item_acceleration"].sel(item=item).values
        out[f"peak_acc_{item}"] = peak(acc)
        out[f"rms_acc_{item}"] = rms(acc)
    out["peak_damper_stroke"] = peak(data["damper_stroke"].values)
    out["peak_damper_force"] = peak(data["damper_force"].values)
    return out
