"""Non-stationary road vibration: the moving-RMS distribution and the kurtosis.

Road vibration is a sequence of quiet stretches and bursts (bumps, rough patches): its average
PSD under-represents the bursts. Two statistics show how far a record is from a stationary
Gaussian one: the distribution of its RMS over short windows (one value per window; a
stationary record gives a narrow one) and its kurtosis E[(x - mean)^4] / sigma^4, which is 3
for a Gaussian process (what a shaker's random test produces), 1.5 for a sine, and larger for
bursts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cargoride.cargo.kinematics import in_g
from cargoride.cargo.spectra import check_overlap
from cargoride.errors import InputError, check_positive

DEFAULT_PERCENTILES = (5.0, 50.0, 95.0, 99.0)


@dataclass(frozen=True)
class MovingRms:
    """RMS of consecutive windows of a record.

    Attributes
    ----------
    time : (n_windows,) centre of each window. [s]
    rms : (..., n_windows) RMS of each window. [g]
    percentiles : the percentile levels. [%]
    distribution : (..., n_percentiles) the RMS at those percentiles. [g]
    window : window length. [s]
    """

    time: np.ndarray
    rms: np.ndarray
    percentiles: tuple[float, ...]
    distribution: np.ndarray
    window: float


def moving_rms(
    acceleration: np.ndarray,
    sample_rate: float,
    *,
    window: float = 1.0,
    overlap: float = 0.0,
    percentiles: tuple[float, ...] = DEFAULT_PERCENTILES,
) -> MovingRms:
    """Moving RMS of an acceleration and the distribution of its values, in g.

    Parameters
    ----------
    acceleration : samples along the last axis, any leading shape. [m/s^2]
    sample_rate : [Hz]
    window : window length; at most the record's. [s]
    overlap : fraction of a window shared with the next, in [0, 1).
    percentiles : levels of the distribution to report, in [0, 100]. [%]

    Returns
    -------
    :class:`MovingRms`.

    Examples
    --------
    >>> t = np.arange(10000) / 1000.0
    >>> m = moving_rms(9.80665 * np.sin(2 * np.pi * 5.0 * t), 1000.0)
    >>> m.rms.shape, round(float(m.rms.min()), 4), round(float(m.rms.max()), 4)
    ((10,), 0.7071, 0.7071)
    """
    fs = check_positive("sample_rate", sample_rate)
    check_positive("window", window)
    check_overlap(overlap)
    if any(not 0.0 <= p <= 100.0 for p in percentiles):
        raise InputError("percentiles", percentiles, "levels in [0, 100] %")
    x = in_g(acceleration)
    n = x.shape[-1]
    length = round(window * fs)
    if not 1 <= length <= n:
        raise InputError("window", window, f"a length in [{1 / fs:g}, {n / fs:g}] s (the record)")
    step = max(1, round(length * (1.0 - overlap)))
    starts = np.arange(0, n - length + 1, step)
    energy = np.concatenate([np.zeros((*x.shape[:-1], 1)), np.cumsum(x**2, axis=-1)], axis=-1)
    rms = np.sqrt(np.maximum(energy[..., starts + length] - energy[..., starts], 0.0) / length)
    distribution = np.moveaxis(np.percentile(rms, percentiles, axis=-1), 0, -1)
    return MovingRms(
        (starts + 0.5 * length) / fs, rms, tuple(percentiles), distribution, length / fs
    )


def kurtosis(signal: np.ndarray) -> np.ndarray | float:
    """Kurtosis E[(x - mean)^4] / sigma^4 (Pearson's, 3 for a Gaussian process).

    Parameters
    ----------
    signal : samples along the last axis, any leading shape.

    Returns
    -------
    The kurtosis, shape of ``signal`` without its last axis. [-]

    Examples
    --------
    >>> t = np.arange(1000) / 1000.0
    >>> round(float(kurtosis(np.sin(2 * np.pi * 4.0 * t))), 6)  # a sine: 3/8 / (1/2)^2
    1.5
    """
    x = np.asarray(signal, dtype=float)
    d = x - x.mean(axis=-1, keepdims=True)
    value = np.mean(d**4, axis=-1) / np.mean(d**2, axis=-1) ** 2
    return float(value) if np.ndim(value) == 0 else value
