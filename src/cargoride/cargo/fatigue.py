"""Fatigue damage spectrum (FDS) and extreme response spectrum (ERS), after Lalanne.

For each natural frequency f_n, an oscillator of damping zeta = 1/(2Q) on the base motion
(:mod:`cargoride.cargo.sdof`) stands for a part of the product whose stress is proportional
to its relative displacement z (sigma = K z) and whose material follows the S-N law
N sigma^b = C (Basquin). C. Lalanne, *Mechanical Vibration and Shock Analysis*, vol. 4 (Fatigue
Damage) and vol. 5 (Specification Development), ISTE/Wiley 2009:

- from a time history: rainflow-count z(t) (ASTM E1049-85, the ``rainflow`` package) and sum
  Miner's damage D = (K^b / C) sum n_i (r_i / 2)^b over cycles of range r_i; the ERS is the
  largest pseudo-acceleration w_n^2 max|z|;
- from a PSD G of the base acceleration (narrow-band response, Rayleigh peaks):
  sigma_z^2 = int G |H|^2 df and sigma_z'^2 = int G w^2 |H|^2 df with
  H = 1 / (w_n^2 - w^2 + 2 i zeta w_n w), n0+ = sigma_z' / (2 pi sigma_z),
  D = (K^b / C) n0+ T (sqrt(2) sigma_z)^b Gamma(1 + b/2) and
  ERS = w_n^2 sigma_z sqrt(2 ln(n0+ T)).

K = C = 1 by default: the FDS is then a relative damage (z in metres), which is what comparing
a trip with a test needs (:func:`cargoride.cargo.profiles.equivalent_test_time`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import rainflow
import scipy.signal
import scipy.special

from cargoride.cargo.sdof import DEFAULT_Q, check_frequencies, ramp_invariant_filter
from cargoride.errors import InputError, check_positive
from cargoride.vehicle.assembly import GRAVITY

DEFAULT_B = 8.0  # S-N exponent, a common choice for metals: set the material's own


@dataclass(frozen=True)
class FatigueSpectra:
    """FDS and ERS of one base acceleration.

    Attributes
    ----------
    frequency : (n_freq,) natural frequencies. [Hz]
    fds : (..., n_freq) Miner damage with K = stress per relative displacement and C the S-N
        constant. [-]
    ers : (..., n_freq) extreme pseudo-acceleration w_n^2 z_max. [g]
    b : S-N exponent.
    q : Q = 1 / (2 zeta).
    duration : exposure time the damage is for. [s]
    """

    frequency: np.ndarray
    fds: np.ndarray
    ers: np.ndarray
    b: float
    q: float
    duration: float


def _check(b: float, q: float) -> None:
    check_positive("b", b)
    if not q > 0.5:
        raise InputError("q", q, "a number > 0.5 (an underdamped oscillator)")


def fatigue_spectra_from_time(
    acceleration: np.ndarray,
    sample_rate: float,
    frequency: np.ndarray,
    *,
    b: float = DEFAULT_B,
    q: float = DEFAULT_Q,
    stress_per_displacement: float = 1.0,
    sn_constant: float = 1.0,
) -> FatigueSpectra:
    """FDS (rainflow and Miner) and ERS of a base-acceleration time history.

    Parameters
    ----------
    acceleration : samples along the last axis; any leading shape. [m/s^2]
    sample_rate : [Hz]
    frequency : natural frequencies. [Hz]
    b : S-N exponent.
    q : Q = 1 / (2 zeta).
    stress_per_displacement : K in sigma = K z. [Pa/m]
    sn_constant : C in N sigma^b = C. [Pa^b]

    Returns
    -------
    :class:`FatigueSpectra` for the record's duration.

    Examples
    --------
    >>> fs = 1000.0
    >>> t = np.arange(10000) / fs
    >>> s = fatigue_spectra_from_time(np.sin(2 * np.pi * 20 * t), fs, np.array([20.0]), b=2)
    >>> round(float(s.ers[0] * 9.80665), 1)  # at resonance the pseudo-acceleration -> Q * 1
    10.0
    """
    _check(b, q)
    fs = check_positive("sample_rate", sample_rate)
    fn = check_frequencies("frequency", frequency).reshape(-1)
    x = np.asarray(acceleration, dtype=float)
    lead = x.shape[:-1]
    signals = x.reshape(-1, x.shape[-1])
    coefficients = ramp_invariant_filter(fn, 1.0 / (2.0 * q), 1.0 / fs, "relative_displacement")
    damage = np.empty((signals.shape[0], fn.size))
    extreme = np.empty_like(damage)
    for j, (bj, aj) in enumerate(zip(*coefficients, strict=True)):
        z = scipy.signal.lfilter(bj, aj, signals, axis=-1)
        extreme[:, j] = (2.0 * np.pi * fn[j]) ** 2 * np.max(np.abs(z), axis=-1)
        for i, zi in enumerate(z):
            damage[i, j] = _miner(zi, b)
    scale = stress_per_displacement**b / sn_constant
    return FatigueSpectra(
        fn,
        (scale * damage).reshape(*lead, fn.size),
        (extreme / GRAVITY).reshape(*lead, fn.size),
        float(b),
        float(q),
        x.shape[-1] / fs,
    )


def rainflow_cycles(series: np.ndarray) -> np.ndarray:
    """Rainflow cycles of a series (ASTM E1049-85), by the ``rainflow`` package.

    Parameters
    ----------
    series : the load history (here a relative displacement). [any unit]

    Returns
    -------
    (n, 2) (range, count) pairs sorted by range; half cycles count 0.5.

    Examples
    --------
    >>> rainflow_cycles(np.array([-2, 1, -3, 5, -1, 3, -4, 4, -2.0])).tolist()
    [[3.0, 0.5], [4.0, 1.5], [6.0, 0.5], [8.0, 1.0], [9.0, 0.5]]
    """
    x = np.asarray(series, dtype=float)
    if x.size < 2:
        return np.zeros((0, 2))
    return np.array(rainflow.count_cycles(_reversals(x)), dtype=float).reshape(-1, 2)


def _reversals(x: np.ndarray) -> np.ndarray:
    """The series' end points and turning points (numpy, so that ``rainflow`` loops over few)."""
    dx = np.diff(x)
    keep = dx != 0.0
    x = np.concatenate([x[:1], x[1:][keep]])
    dx = np.diff(x)
    turning = np.flatnonzero(dx[1:] * dx[:-1] < 0.0) + 1
    return x[np.concatenate([[0], turning, [x.size - 1]])] if x.size > 1 else x


def _miner(z: np.ndarray, b: float) -> float:
    cycles = rainflow_cycles(z)
    return float(np.sum(cycles[:, 1] * (0.5 * cycles[:, 0]) ** b))


def response_rms_from_psd(
    frequency: np.ndarray, density: np.ndarray, natural_frequency: np.ndarray, q: float = DEFAULT_Q
) -> tuple[np.ndarray, np.ndarray]:
    """RMS relative displacement and velocity of oscillators under a base-acceleration PSD.

    Parameters
    ----------
    frequency : PSD frequencies, increasing; the density is linear between them and 0
        outside. [Hz]
    density : (..., n_psd) one-sided base-acceleration PSD. [g^2/Hz]
    natural_frequency : (n_freq,) oscillators. [Hz]
    q : Q = 1 / (2 zeta).

    Returns
    -------
    sigma_z [m], sigma_z' [m/s], each (..., n_freq).

    Notes
    -----
    The integrals run over f = r f_n on one grid of frequency ratios r: 200 points a decade
    from 1e-3 to 1e3 plus 801 across the resonance (r = 1 +- 20 zeta), which resolves the
    half-power band at any Q; flat PSDs reproduce sigma_z^2 = G Q / (4 w_n^3) to 1e-4.

    Examples
    --------
    >>> f = np.array([0.0, 1e6])
    >>> sz, _ = response_rms_from_psd(f, np.full(2, 0.01), np.array([10.0]))
    >>> round(float(sz[0] / np.sqrt(0.01 * 9.80665**2 * 10 / 4 / (2 * np.pi * 10) ** 3)), 4)
    1.0
    """
    fn = check_frequencies("natural_frequency", natural_frequency).reshape(-1)
    zeta = 1.0 / (2.0 * q)
    ratio = np.concatenate([np.logspace(-3.0, 3.0, 1201), 1.0 + zeta * np.linspace(-20, 20, 801)])
    ratio = np.unique(ratio[ratio > 0.0])
    f = fn[:, None] * ratio[None, :]  # (n_freq, n_ratio)
    g = np.asarray(density, dtype=float) * GRAVITY**2
    lead = g.shape[:-1]
    g = g.reshape(-1, g.shape[-1])
    psd_f = np.asarray(frequency, dtype=float)
    wn = 2.0 * np.pi * fn[:, None]
    w = 2.0 * np.pi * f
    # Trapezoid weights times |H|^2 on each oscillator's grid ...
    step = np.diff(f, axis=-1)
    trapezoid = 0.5 * (np.pad(step, ((0, 0), (1, 0))) + np.pad(step, ((0, 0), (0, 1))))
    kernel = trapezoid / ((wn**2 - w**2) ** 2 + (2.0 * zeta * wn * w) ** 2)
    kernel[(f < psd_f[0]) | (f > psd_f[-1])] = 0.0
    # ... and the PSD linear between its points: both integrals are linear in the PSD's
    # values, sigma^2 = g @ M.T, with M gathered once for every PSD.
    upper = np.clip(np.searchsorted(psd_f, f), 1, psd_f.size - 1)
    lower = upper - 1
    weight = (f - psd_f[lower]) / (psd_f[upper] - psd_f[lower])
    rows = np.arange(fn.size)[:, None] * psd_f.size

    def gather(k: np.ndarray) -> np.ndarray:
        size = fn.size * psd_f.size
        m = np.bincount((rows + lower).ravel(), (k * (1.0 - weight)).ravel(), size)
        m += np.bincount((rows + upper).ravel(), (k * weight).ravel(), size)
        return m.reshape(fn.size, psd_f.size)

    # einsum, not BLAS: OpenBLAS's threads made this small product 60x slower on a busy machine
    sz = np.sqrt(np.einsum("ip,fp->if", g, gather(kernel)))
    sv = np.sqrt(np.einsum("ip,fp->if", g, gather(kernel * w**2)))
    return sz.reshape(*lead, fn.size), sv.reshape(*lead, fn.size)


def fatigue_spectra_from_psd(
    frequency: np.ndarray,
    density: np.ndarray,
    natural_frequency: np.ndarray,
    duration: float,
    *,
    b: float = DEFAULT_B,
    q: float = DEFAULT_Q,
    stress_per_displacement: float = 1.0,
    sn_constant: float = 1.0,
) -> FatigueSpectra:
    """FDS and ERS of a stationary Gaussian base acceleration given by its PSD (narrow band).

    Parameters
    ----------
    frequency : PSD frequencies. [Hz]
    density : (..., n_psd) one-sided PSD. [g^2/Hz]
    natural_frequency : oscillators. [Hz]
    duration : exposure T. [s]
    b, q, stress_per_displacement, sn_constant : as :func:`fatigue_spectra_from_time`.

    Returns
    -------
    :class:`FatigueSpectra` for the exposure ``duration``.

    Examples
    --------
    >>> s = fatigue_spectra_from_psd(np.array([0.0, 1e5]), np.full(2, 0.01),
    ...                              np.array([50.0]), 3600.0)
    >>> round(float(s.ers[0]), 2)  # sqrt(pi/2 f_n Q G) sqrt(2 ln(f_n T)) in g
    13.79
    """
    _check(b, q)
    check_positive("duration", duration)
    fn = check_frequencies("natural_frequency", natural_frequency).reshape(-1)
    sz, sv = response_rms_from_psd(frequency, density, fn, q)
    n0 = sv / (2.0 * np.pi * sz)
    scale = stress_per_displacement**b / sn_constant
    fds = scale * n0 * duration * (np.sqrt(2.0) * sz) ** b * scipy.special.gamma(1.0 + b / 2.0)
    ers = (2.0 * np.pi * fn) ** 2 * sz * np.sqrt(2.0 * np.log(np.maximum(n0 * duration, 1.0)))
    return FatigueSpectra(fn, fds, ers / GRAVITY, float(b), float(q), float(duration))


def variance_below(acceleration: np.ndarray, sample_rate: float, frequency: float) -> np.ndarray:
    """The fraction of each record's variance that lies below ``frequency`` (its mean removed;
    the periodogram's bins 0 < f < ``frequency`` over all f > 0, Parseval): how much of the
    motion an FDS on natural frequencies from ``frequency`` up leaves out.

    Parameters
    ----------
    acceleration : (..., n_time) records, time on the last axis.
    sample_rate : samples per second. [Hz]
    frequency : the band's lower edge. [Hz]

    Returns
    -------
    numpy.ndarray
        (...) fractions in 0 .. 1; NaN for a constant record.

    Examples
    --------
    >>> t = np.arange(2000) / 100.0  # 20 s: 10 and 100 whole cycles
    >>> x = 3.0 * np.sin(2 * np.pi * 0.5 * t) + 4.0 * np.sin(2 * np.pi * 5.0 * t)
    >>> round(float(variance_below(x, 100.0, 1.0)), 6)  # 3^2 / (3^2 + 4^2)
    0.36
    """
    check_positive("sample_rate", sample_rate)
    x = np.asarray(acceleration, dtype=float)
    power = np.abs(np.fft.rfft(x - x.mean(axis=-1, keepdims=True), axis=-1)) ** 2
    f = np.fft.rfftfreq(x.shape[-1], 1.0 / sample_rate)
    power[..., 0] = 0.0
    if x.shape[-1] % 2 == 0:
        power[..., -1] *= 0.5  # the Nyquist bin stands once in the two-sided sum, the rest twice
    total = power.sum(axis=-1)
    below = power[..., (f > 0.0) & (f < frequency)].sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0.0, below / total, np.nan)
