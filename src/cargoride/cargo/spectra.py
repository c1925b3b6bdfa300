"""Acceleration power spectral density in g^2/Hz, Grms, and the power of breakpoint profiles.

The PSD is Welch's averaged periodogram (the numbers of ``scipy.signal.welch``, computed here so
that records that are linear combinations of others share their segment transforms), one-sided
and scaled as a density, so that its integral over frequency is the variance of the signal
(Parseval). Grms over a band is the
square root of that integral over the band. Test profiles are given as breakpoints joined by
straight lines on log-log axes, as MIL-STD-810H Method 514 and ASTM D4169 print them; their
power is integrated exactly: the area between breakpoints (f1, G1), (f2, G2) with slope
m = ln(G2/G1) / ln(f2/f1) is G1 f1 / (m + 1) ((f2/f1)^(m+1) - 1), and G1 f1 ln(f2/f1) for
m = -1.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.signal

from cargoride.cargo.kinematics import in_g
from cargoride.cargo.linear import LinearBasis, check_basis, linear_basis
from cargoride.errors import InputError, check_positive, check_range

DEFAULT_BAND = (1.0, 200.0)  # [Hz]


def check_overlap(overlap: float) -> float:
    """Check the overlap of consecutive windows.

    Parameters
    ----------
    overlap : fraction of a window shared with the next.

    Returns
    -------
    ``overlap`` if it lies in [0, 1); else :class:`InputError`.

    Examples
    --------
    >>> check_overlap(0.5)
    0.5
    """
    if not 0.0 <= overlap < 1.0:
        raise InputError("overlap", overlap, "a fraction in [0, 1)")
    return float(overlap)


@dataclass(frozen=True)
class Psd:
    """A one-sided power spectral density.

    Attributes
    ----------
    frequency : (n_freq,) bin centres. [Hz]
    density : (..., n_freq) one-sided density. [g^2/Hz]
    resolution : bin spacing df = sample_rate / segment length. [Hz]
    averages : number of (overlapping) segments averaged.
    """

    frequency: np.ndarray
    density: np.ndarray
    resolution: float
    averages: int


def acceleration_psd(
    acceleration: np.ndarray,
    sample_rate: float,
    *,
    segment_duration: float = 2.0,
    window: str = "hann",
    overlap: float = 0.5,
    basis: LinearBasis | None = None,
) -> Psd:
    """One-sided acceleration PSD in g^2/Hz by Welch's method, transforming only a basis of
    the records.

    Welch's segment spectra are linear in the record: the spectra of ``w @ basis`` are
    ``w @`` the basis' spectra. :func:`cargoride.cargo.linear.linear_basis` finds the records
    that are linear combinations of others (to 1e-12 of each record's peak); only a basis is
    transformed, a scaling ``c x`` of a basis record has ``c^2`` times its PSD, and every
    other combination's segment spectra are formed from the basis' before their squared
    magnitudes are averaged. The 3 n records of n cargo items on the rigid pallet (x, y, z)
    need three transforms instead of 3 n. Records that are no combination of others (one
    record; independent signals) are transformed directly, as ``scipy.signal.welch`` does.

    Parameters
    ----------
    acceleration : samples along the last axis, any leading shape (items, axes). [m/s^2]
        The basis is sought over every record, comparing each with the basis so far: give
        one case's records, not a batch of many cases, whose records share no basis.
    sample_rate : [Hz]
    segment_duration : length of each Welch segment, which sets the resolution
        df = 1 / segment_duration; cut to the record's length if longer. [s]
    window : any window name ``scipy.signal.get_window`` knows ("hann", "boxcar", ...).
    overlap : fraction of a segment shared with the next, in [0, 1).
    basis : the records' :func:`~cargoride.cargo.linear.linear_basis` (of the records
        flattened to (n_records, n_time)) if found already; sought here if None.

    Returns
    -------
    Psd
        The density in g^2/Hz with its resolution and number of averages. The segments'
        means are removed (``detrend="constant"``); the numbers are ``scipy.signal.welch``'s
        of each record (tested to 1e-12 of its largest density).

    Examples
    --------
    >>> t = np.arange(10000) / 1000.0
    >>> psd = acceleration_psd(9.80665 * np.sin(2 * np.pi * 10.0 * t), 1000.0)
    >>> psd.resolution, psd.averages, round(grms(psd), 4)  # a 1 g sine: 1/sqrt(2) g RMS
    (0.5, 9, 0.7071)
    """
    x = in_g(acceleration)
    welch = _Welch.of(x.shape[-1], sample_rate, segment_duration, window, overlap)
    flat = x.reshape(-1, x.shape[-1])
    fit = check_basis(basis, flat.shape[0]) if basis is not None else None
    if fit is None and flat.shape[0] > 1:
        fit = linear_basis(flat)
    if fit is None or fit.basis.size == flat.shape[0]:  # no record combines others
        return welch.psd(welch.power(welch.spectra(x)))
    spectra = welch.spectra(flat[fit.basis])  # (n_basis, segments, frequencies)
    own = welch.power(spectra)
    column, factor = fit.scaling()
    power = np.empty((flat.shape[0], own.shape[-1]))
    single = column >= 0
    power[single] = factor[single, None] ** 2 * own[column[single]]
    mixed = np.flatnonzero(~single)
    if mixed.size:
        combined = np.zeros((mixed.size, *spectra.shape[1:]), dtype=spectra.dtype)
        for j, basis_spectra in enumerate(spectra):  # elementwise: no BLAS threads for 3 x 3
            combined += fit.weights[mixed, j, None, None] * basis_spectra
        power[mixed] = welch.power(combined)
    return welch.psd(power.reshape(*x.shape[:-1], -1))


@functools.lru_cache(maxsize=16)
def _taper(window: str, nperseg: int) -> np.ndarray:
    """``scipy.signal.get_window(window, nperseg)``, read-only, kept (about 0.3 ms a call)."""
    try:
        taper = scipy.signal.get_window(window, nperseg)
    except (ValueError, TypeError) as error:
        raise InputError("window", window, f"a scipy.signal window name ({error})") from None
    taper.flags.writeable = False
    return np.asarray(taper)


@dataclass(frozen=True)
class _Welch:
    """Welch's segmentation of a record (``scipy.signal.welch``'s, density scaling)."""

    sample_rate: float
    nperseg: int
    step: int
    averages: int
    taper: np.ndarray

    @classmethod
    def of(
        cls, n: int, sample_rate: float, segment_duration: float, window: str, overlap: float
    ) -> _Welch:
        fs = check_positive("sample_rate", sample_rate)
        check_positive("segment_duration", segment_duration)
        check_overlap(overlap)
        if n < 2:
            raise InputError("acceleration", f"{n} samples", "a record of at least 2 samples")
        nperseg = min(n, max(2, round(segment_duration * fs)))
        noverlap = min(nperseg - 1, round(overlap * nperseg))
        step = nperseg - noverlap
        return cls(fs, nperseg, step, 1 + (n - nperseg) // step, _taper(window, nperseg))

    def spectra(self, x: np.ndarray) -> np.ndarray:
        """(..., segments, frequencies) rFFTs of the windowed segments, means removed."""
        segments = np.lib.stride_tricks.sliding_window_view(x, self.nperseg, axis=-1)
        segments = segments[..., :: self.step, :][..., : self.averages, :]
        tapered = segments - segments.mean(axis=-1, keepdims=True)
        tapered *= self.taper  # in place: one temporary of the segments' size, not two
        return np.asarray(scipy.fft.rfft(tapered, axis=-1, overwrite_x=True))

    def power(self, spectra: np.ndarray) -> np.ndarray:
        """One-sided density from segment spectra: the mean of |X|^2 over the segments, scaled
        by 1 / (fs sum w^2) and doubled but at 0 Hz (and at Nyquist for an even segment)."""
        power = (spectra.real**2 + spectra.imag**2).mean(axis=-2)
        power *= 1.0 / (self.sample_rate * float(np.sum(self.taper**2)))
        power[..., 1 : None if self.nperseg % 2 else -1] *= 2.0
        return np.asarray(power)

    def psd(self, density: np.ndarray) -> Psd:
        frequency = np.fft.rfftfreq(self.nperseg, 1.0 / self.sample_rate)
        return Psd(frequency, density, self.sample_rate / self.nperseg, int(self.averages))


def record_duration(resolution: float, averages: int = 20, overlap: float = 0.5) -> float:
    """Record length that gives a Welch PSD of a resolution with a number of averages.

    Parameters
    ----------
    resolution : frequency resolution df = 1 / segment duration. [Hz]
    averages : number of segments averaged, >= 1.
    overlap : fraction of a segment shared with the next, in [0, 1).

    Returns
    -------
    The duration (1 + (averages - 1)(1 - overlap)) / resolution. [s]

    Examples
    --------
    >>> record_duration(0.5)  # 20 averages of 2 s segments, half overlapping
    21.0
    """
    check_positive("resolution", resolution)
    if not isinstance(averages, int | np.integer) or averages < 1:
        raise InputError("averages", averages, "a whole number >= 1")
    check_overlap(overlap)
    return (1.0 + (averages - 1) * (1.0 - overlap)) / resolution


RANDOM_ROAD_AVERAGES = 20
"""Disjoint Welch segments a random-road run holds by default (:func:`random_road_duration`)."""


def random_road_duration(
    segment_duration: float = 2.0, averages: int = RANDOM_ROAD_AVERAGES
) -> float:
    """Default duration of a random-road run: long enough for its PSD at the resolution asked.

    Parameters
    ----------
    segment_duration : the Welch segment; the lowest frequency of interest is resolved at
        1 / segment_duration (0.5 Hz for 2 s, below the pallet's first modes). [s]
    averages : disjoint segments (independent averages), >= 1.

    Returns
    -------
    float
        ``(averages + 1) segment_duration`` [s]: ``averages`` disjoint segments and one more
        for the run's start from rest (the road's fade-in and the transient). With half
        overlapping segments (the default) the Welch average then has ``2 averages + 1``
        segments.

    Examples
    --------
    >>> random_road_duration()  # 20 disjoint 2 s segments (0.5 Hz resolution) and one more
    42.0
    """
    check_positive("cargo.segment_duration", segment_duration)
    if not isinstance(averages, int | np.integer) or averages < 1:
        raise InputError("averages", averages, "a whole number >= 1")
    return float((averages + 1) * segment_duration)


def grms(psd: Psd, band: tuple[float, float] = DEFAULT_BAND) -> np.ndarray | float:
    """RMS over a band from a PSD: sqrt(sum of the density over the bins in the band * df).

    Parameters
    ----------
    psd : the PSD (its density in g^2/Hz gives g).
    band : (f_low, f_high), bins whose centre lies in [f_low, f_high] count. [Hz]

    Returns
    -------
    Grms, shape of the density without its frequency axis. [g]

    Examples
    --------
    >>> flat = Psd(np.arange(0.0, 501.0), np.full(501, 0.01), 1.0, 1)
    >>> round(float(grms(flat, (10.0, 109.0))), 6)  # 100 bins of 0.01 g^2/Hz * 1 Hz
    1.0
    """
    low, high = _band(band)
    inside = (psd.frequency >= low) & (psd.frequency <= high)
    value = np.sqrt(psd.density[..., inside].sum(axis=-1) * psd.resolution)
    return float(value) if np.ndim(value) == 0 else value


def breakpoint_power(
    frequency: np.ndarray, density: np.ndarray, band: tuple[float, float] | None = None
) -> float:
    """Power of a breakpoint profile (straight lines on log-log axes) over a band, exactly.

    Parameters
    ----------
    frequency : breakpoint frequencies, strictly increasing. [Hz]
    density : breakpoint densities, > 0. [g^2/Hz]
    band : (f_low, f_high) to integrate over, clipped to the profile's range; the whole
        profile when None. [Hz]

    Returns
    -------
    The integral of the density over the band. [g^2]

    Examples
    --------
    >>> f, g = np.array([5.0, 40.0, 500.0]), np.array([0.015, 0.015, 0.00015])
    >>> round(float(np.sqrt(breakpoint_power(f, g))), 3)  # MIL-STD-810H vertical: 1.08 Grms
    1.078
    """
    f = np.asarray(frequency, dtype=float)
    g = np.asarray(density, dtype=float)
    low, high = (f[0], f[-1]) if band is None else _band(band)
    low, high = max(low, f[0]), min(high, f[-1])
    total = 0.0
    for f1, f2, g1, g2 in zip(f[:-1], f[1:], g[:-1], g[1:], strict=True):
        a, b = max(f1, low), min(f2, high)
        if b <= a:
            continue
        m = np.log(g2 / g1) / np.log(f2 / f1)
        ga = g1 * (a / f1) ** m  # the segment's density at the sub-band's lower edge
        if np.isclose(m, -1.0, rtol=0.0, atol=1e-12):
            total += ga * a * np.log(b / a)
        else:
            total += ga * a / (m + 1.0) * ((b / a) ** (m + 1.0) - 1.0)
    return float(total)


def loglog_interpolate(frequency: np.ndarray, density: np.ndarray, at: np.ndarray) -> np.ndarray:
    """A breakpoint profile's density between its breakpoints, log-log.

    Parameters
    ----------
    frequency : breakpoint frequencies, increasing. [Hz]
    density : breakpoint densities, > 0. [g^2/Hz]
    at : where to evaluate. [Hz]

    Returns
    -------
    The density at ``at``, 0 outside the breakpoints' range. [g^2/Hz]

    Examples
    --------
    >>> g = loglog_interpolate(np.array([1.0, 100.0]), np.array([1.0, 1e-4]), np.array([10.0]))
    >>> round(float(g[0]), 12)  # a decade down two decades of density: halfway in log-log
    0.01
    """
    f = np.asarray(at, dtype=float)
    out = np.zeros_like(f)
    inside = (f >= frequency[0]) & (f <= frequency[-1])
    out[inside] = np.exp(np.interp(np.log(f[inside]), np.log(frequency), np.log(density)))
    return out


def _band(band: tuple[float, float]) -> tuple[float, float]:
    try:
        low, high = (float(v) for v in band)
    except (TypeError, ValueError):
        raise InputError("band", band, "a pair (f_low, f_high) in Hz") from None
    check_range("band upper frequency", high, max(low, 0.0), np.inf, "Hz")
    if low < 0.0:
        raise InputError("band lower frequency", low, "a frequency >= 0 Hz below the upper one")
    return low, high
