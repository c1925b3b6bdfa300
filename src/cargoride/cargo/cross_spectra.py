"""Welch cross-spectral matrix of a few records, and the PSD and band Grms of their linear
combinations as quadratic forms.

A record that is a combination ``y = w @ x`` of records ``x`` (real weights) has the Welch PSD
``P_y(f) = w^T Re C(f) w``, where ``C_ij(f)`` is the cross-spectral density of ``x_i`` and
``x_j`` (the average over the segments of ``X_i X_j^*``, scaled as the PSD is; Bendat & Piersol,
*Random Data*, §5.2 and §11.6: the spectrum of a sum of records is the sum of their cross
spectra). ``C`` is Hermitian, so only its real part counts. The band power of ``y`` is then
``w^T S w``, ``S`` the real cross-spectral matrix summed over the band's bins times the
resolution: each cargo item's band Grms along each axis from the 3 x 3 matrix of the pallet's
heave, pitch and roll accelerations (:func:`cargoride.cargo.kinematics.axis_rows` gives the
weights), with no record of the item and no transform of its own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cargoride.cargo.kinematics import in_g
from cargoride.cargo.spectra import DEFAULT_BAND, Psd, _band, _Welch
from cargoride.errors import InputError


@dataclass(frozen=True)
class CrossSpectra:
    """The real part of a one-sided cross-spectral density matrix.

    Attributes
    ----------
    frequency : (n_freq,) bin centres. [Hz]
    density : (n_freq, n, n) ``Re C_ij(f)``, symmetric; its diagonal is each record's PSD.
        [g^2/Hz for records in g]
    resolution : bin spacing. [Hz]
    averages : number of (overlapping) segments averaged.
    """

    frequency: np.ndarray
    density: np.ndarray
    resolution: float
    averages: int


def real_cross_spectra(
    acceleration: np.ndarray,
    sample_rate: float,
    *,
    segment_duration: float = 2.0,
    window: str = "hann",
    overlap: float = 0.5,
) -> CrossSpectra:
    """Welch estimate of the real cross-spectral matrix of a few records, in g^2/Hz.

    Parameters
    ----------
    acceleration : (n, n_time) records. [m/s^2 (or rad/s^2: a record is only a basis the
        weights of :func:`combination_psd` combine)]
    sample_rate : [Hz]
    segment_duration, window, overlap : Welch's settings, as for
        :func:`cargoride.cargo.spectra.acceleration_psd` (its segments, taper, mean removal
        and one-sided density scaling).

    Returns
    -------
    CrossSpectra
        ``Re C(f)`` of the records over g; its diagonal is
        :func:`~cargoride.cargo.spectra.acceleration_psd` of each record.

    Examples
    --------
    >>> t = np.arange(4000) / 1000.0
    >>> x = np.sin(2 * np.pi * 10.0 * t)
    >>> c = real_cross_spectra(9.80665 * np.stack([x, -2 * x]), 1000.0)
    >>> s = band_matrix(c, (5.0, 15.0))
    >>> round(float(s[0, 0]), 4), round(float(s[0, 1] / s[0, 0]), 4)  # 1/sqrt(2) g RMS; -2
    (0.5, -2.0)
    """
    x = in_g(acceleration)
    if x.ndim != 2:
        raise InputError("acceleration", x.shape, "records of shape (n_records, n_time)")
    welch = _Welch.of(x.shape[-1], sample_rate, segment_duration, window, overlap)
    spectra = np.ascontiguousarray(welch.spectra(x))  # (n, segments, frequencies)
    parts = spectra.view(np.float64)  # real and imaginary parts interleaved
    scale = welch.power(np.ones((1, 1, spectra.shape[-1])))[0] / welch.averages  # per bin
    density = np.empty((spectra.shape[-1], x.shape[0], x.shape[0]))
    for i in range(x.shape[0]):  # a few records: elementwise products, no BLAS call per bin
        for j in range(i, x.shape[0]):
            both = (parts[i] * parts[j]).sum(axis=0)  # sum over the segments
            density[:, i, j] = density[:, j, i] = (both[0::2] + both[1::2]) * scale
    psd = welch.psd(density)
    return CrossSpectra(psd.frequency, density, psd.resolution, psd.averages)


def band_matrix(cross: CrossSpectra, band: tuple[float, float] = DEFAULT_BAND) -> np.ndarray:
    """The real cross-spectral matrix integrated over a band.

    Parameters
    ----------
    cross : the cross spectra.
    band : (f_low, f_high); bins whose centre lies in [f_low, f_high] count, as
        :func:`cargoride.cargo.spectra.grms` counts them. [Hz]

    Returns
    -------
    (n, n) the sum of ``Re C`` over the band's bins times the resolution: the band
    covariance of the records. [g^2]
    """
    low, high = _band(band)
    inside = (cross.frequency >= low) & (cross.frequency <= high)
    return np.asarray(cross.density[inside].sum(axis=0) * cross.resolution)


def combination_psd(cross: CrossSpectra, weights: np.ndarray) -> Psd:
    """The Welch PSD of linear combinations of the records, ``w^T Re C(f) w``.

    Parameters
    ----------
    cross : the records' cross spectra.
    weights : (..., n) the combinations' weights on the records.

    Returns
    -------
    Psd
        Density of shape (..., n_freq); equal to the PSD of the combined record to rounding.
        [g^2/Hz]
    """
    w = _weights(weights, cross.density.shape[-1])
    flat = w.reshape(-1, w.shape[-1])
    density = (flat.T[None] * (cross.density @ flat.T)).sum(axis=1).T.reshape(*w.shape[:-1], -1)
    return Psd(cross.frequency, np.maximum(density, 0.0), cross.resolution, cross.averages)


def combination_grms(
    cross: CrossSpectra, weights: np.ndarray, band: tuple[float, float] = DEFAULT_BAND
) -> np.ndarray:
    """Band Grms of linear combinations of the records, ``sqrt(w^T S w)``.

    Parameters
    ----------
    cross : the records' cross spectra.
    weights : (..., n) the combinations' weights on the records.
    band : (f_low, f_high), as for :func:`band_matrix`. [Hz]

    Returns
    -------
    (...) the Grms of :func:`cargoride.cargo.spectra.grms` of each combined record, to
    rounding. [g]
    """
    w = _weights(weights, cross.density.shape[-1])
    power = np.einsum("...i,ij,...j->...", w, band_matrix(cross, band), w)
    return np.asarray(np.sqrt(np.maximum(power, 0.0)))


def _weights(weights: np.ndarray, n: int) -> np.ndarray:
    w = np.asarray(weights, dtype=float)
    if w.ndim < 1 or w.shape[-1] != n:
        raise InputError("weights", w.shape, f"weights over the {n} records (last axis {n})")
    return w


__all__ = [
    "CrossSpectra",
    "band_matrix",
    "combination_grms",
    "combination_psd",
    "real_cross_spectra",
]
