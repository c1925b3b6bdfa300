"""Shock response spectrum (SRS): maximax, primary and residual, by Smallwood's filter.

For each natural frequency f_n, the peak absolute acceleration of a base-excited oscillator of
damping zeta = 1/(2Q) (:mod:`cargoride.cargo.sdof`): *primary* over the record, *residual* over
a free-vibration tail of zero input after it (at least one period of the lowest f_n, so that
every oscillator completes a cycle), *maximax* the larger of the two. Q = 10 is customary
(Smallwood 1981; ISO 18431-4). Frequencies are on a fractional-octave grid, 1/12 octave by
default.

The recursion runs compiled, four frequencies at a time (see :func:`_peaks`), and keeps only
the running peaks, no response history.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numba
import numpy as np

from cargoride.cargo.linear import LinearBasis, check_basis, linear_basis
from cargoride.cargo.sdof import DEFAULT_Q, check_frequencies, ramp_invariant_filter
from cargoride.errors import InputError, check_positive
from cargoride.solver.compiler import VectorisingCompiler
from cargoride.solver.fma import fma

DEFAULT_RANGE = (1.0, 200.0)  # [Hz]


@dataclass(frozen=True)
class ShockSpectrum:
    """A shock response spectrum (peak absolute acceleration per natural frequency).

    Attributes
    ----------
    frequency : (n_freq,) natural frequencies. [Hz]
    maximax : (..., n_freq) peak over the record and its tail. [units of the input]
    primary : (..., n_freq) peak over the record.
    residual : (..., n_freq) peak over the free-vibration tail.
    q : amplification Q = 1 / (2 zeta).
    tail_duration : length of the tail. [s]
    """

    frequency: np.ndarray
    maximax: np.ndarray
    primary: np.ndarray
    residual: np.ndarray
    q: float
    tail_duration: float


def octave_grid(
    f_low: float = DEFAULT_RANGE[0], f_high: float = DEFAULT_RANGE[1], fraction: int = 12
) -> np.ndarray:
    """A fractional-octave frequency grid.

    Parameters
    ----------
    f_low : first frequency. [Hz]
    f_high : last frequency at most. [Hz]
    fraction : bands per octave (12: 1/12 octave).

    Returns
    -------
    f_low * 2^(k / fraction), k = 0, 1, ... up to f_high. [Hz]

    Examples
    --------
    >>> g = octave_grid(1.0, 200.0)
    >>> g.size, round(float(g[12]), 12), round(float(g[-1]), 2)
    (92, 2.0, 191.78)
    """
    check_positive("f_low", f_low)
    if not isinstance(fraction, int | np.integer) or fraction < 1:
        raise InputError("fraction", fraction, "a whole number of bands per octave >= 1")
    if not f_high >= f_low:
        raise InputError("f_high", f_high, f"a frequency >= f_low = {f_low:g} Hz")
    count = int(np.floor(fraction * np.log2(f_high / f_low) + 1e-9)) + 1
    return f_low * 2.0 ** (np.arange(count) / fraction)


def shock_response_spectrum(
    acceleration: np.ndarray,
    sample_rate: float,
    frequency: np.ndarray | None = None,
    *,
    q: float = DEFAULT_Q,
    tail_duration: float | None = None,
) -> ShockSpectrum:
    """Maximax, primary and residual SRS of base accelerations (zero initial state).

    Parameters
    ----------
    acceleration : samples along the last axis; any leading shape (items, axes). [any unit]
    sample_rate : [Hz]
    frequency : natural frequencies; :func:`octave_grid` (1-200 Hz, 1/12 octave) if None. [Hz]
    q : Q = 1 / (2 zeta), > 0.5.
    tail_duration : free vibration after the record; at least one period of the lowest
        frequency, which is the default. [s]

    Returns
    -------
    :class:`ShockSpectrum`, in the units of ``acceleration``.

    Examples
    --------
    >>> fs, width = 20000.0, 0.011
    >>> t = np.arange(int(width * fs) + 1) / fs
    >>> pulse = np.sin(np.pi * t / width)  # a 1 g, 11 ms half-sine
    >>> s = shock_response_spectrum(pulse, fs, np.array([0.5 / width]), q=1e6)
    >>> round(float(s.maximax[0]), 3), round(float(s.residual[0]), 3)  # pi/2 at f_n T = 1/2
    (1.571, 1.571)
    """
    fs = check_positive("sample_rate", sample_rate)
    fn = octave_grid() if frequency is None else check_frequencies("frequency", frequency)
    fn = fn.reshape(-1)
    if not q > 0.5:
        raise InputError("q", q, "a number > 0.5 (an underdamped oscillator)")
    longest_period = 1.0 / fn.min()
    tail = longest_period if tail_duration is None else float(tail_duration)
    if not tail >= longest_period * (1 - 1e-12):
        raise InputError(
            "tail_duration",
            tail_duration,
            f">= one period of the lowest frequency, {longest_period:g} s",
        )
    x = np.asarray(acceleration, dtype=float)
    lead = x.shape[:-1]
    signals = np.ascontiguousarray(x.reshape(-1, x.shape[-1]))
    coefficients = _blocks(fn.astype(float).tobytes(), float(q), fs)
    primary = np.empty((signals.shape[0], *coefficients.shape[::2]))
    residual = np.empty_like(primary)
    _peaks(signals, int(np.ceil(tail * fs)), coefficients, primary, residual)
    primary = primary.reshape(signals.shape[0], -1)[:, : fn.size].reshape(*lead, fn.size)
    residual = residual.reshape(signals.shape[0], -1)[:, : fn.size].reshape(*lead, fn.size)
    return ShockSpectrum(fn, np.maximum(primary, residual), primary, residual, float(q), tail)


def shock_response_spectrum_by_scaling(
    records: np.ndarray,
    sample_rate: float,
    frequency: np.ndarray | None = None,
    *,
    q: float = DEFAULT_Q,
    basis: LinearBasis | None = None,
) -> ShockSpectrum:
    """:func:`shock_response_spectrum` of many records, filtering a record that is a scaling of
    another only once.

    The oscillator is linear and starts at rest, so the SRS (maximax, primary and residual) of
    ``c x(t)`` is ``|c|`` times that of ``x``: a cargo item's longitudinal and lateral
    accelerations, ``h theta_p''`` and ``-h phi_p''``, are scalings of the pallet's pitch and
    roll accelerations, so for n items the 3 n records need n + 2 filter runs. Which records
    are scalings (to 1e-12 of their peak) :func:`cargoride.cargo.linear.linear_basis` finds;
    a record that combines several others (an item's vertical acceleration) is filtered
    itself, since its peaks are not those of its parts.

    Parameters
    ----------
    records : (..., n_time) accelerations (any leading shape).
    sample_rate : [Hz]
    frequency : natural frequencies; 1-200 Hz on a 1/12-octave grid if None. [Hz]
    q : Q = 1 / (2 zeta).
    basis : the records' :func:`~cargoride.cargo.linear.linear_basis` (of the records
        flattened to (n_records, n_time)) if found already; sought here if None.

    Returns
    -------
    ShockSpectrum
        Arrays (..., n_freq), equal to :func:`shock_response_spectrum`'s to rounding.
    """
    x = np.asarray(records, dtype=float)
    flat = x.reshape(-1, x.shape[-1])
    fit = linear_basis(flat) if basis is None else check_basis(basis, flat.shape[0])
    column, factor = fit.scaling()
    single = column >= 0
    reference = np.arange(flat.shape[0])  # the record filtered for each record
    reference[single] = fit.basis[column[single]]
    own = np.unique(reference)
    filtered = shock_response_spectrum(flat[own], sample_rate, frequency, q=q)
    pick = np.searchsorted(own, reference)
    scale = np.abs(np.where(single, factor, 1.0))[:, None]

    def spread(values: np.ndarray) -> np.ndarray:
        return (scale * values[pick]).reshape((*x.shape[:-1], filtered.frequency.size))

    return ShockSpectrum(
        filtered.frequency,
        spread(filtered.maximax),
        spread(filtered.primary),
        spread(filtered.residual),
        filtered.q,
        filtered.tail_duration,
    )


LANES = 4  # frequencies advanced together by one pass of the compiled loop


@functools.lru_cache(maxsize=32)
def _blocks(frequencies: bytes, q: float, sample_rate: float) -> np.ndarray:
    """(n_block, 5, LANES) coefficients b0, b1, b2, -a1, -a2 of the oscillators at the float64
    ``frequencies`` [Hz]; padding lanes are all zero. Kept per grid (read-only): the design
    of the default 92 filters took about as long as filtering one 10 s record."""
    b, a = ramp_invariant_filter(np.frombuffer(frequencies), 1.0 / (2.0 * q), 1.0 / sample_rate)
    n_block = -(-b.shape[0] // LANES)
    c = np.zeros((n_block * LANES, 5))
    c[: b.shape[0], :3] = b
    c[: b.shape[0], 3:] = -a[:, 1:]
    blocks = np.ascontiguousarray(c.reshape(n_block, LANES, 5).transpose(0, 2, 1))
    blocks.flags.writeable = False
    return blocks


@numba.njit(cache=True, pipeline_class=VectorisingCompiler)
def _peaks(signals, n_tail, c, primary, residual):  # type: ignore[no-untyped-def]
    """Running peaks |y| of four filters at a time over each signal, then over n_tail zeros.

    y[k] = -a1 y[k-1] - a2 y[k-2] + b0 x[k] + b1 x[k-1] + b2 x[k-2] as fused multiply-adds
    with the y[k-1] term last, so that one sample waits on the last one's output for a single
    FMA (summed left to right, a multiply and three adds). The four recursions are written out
    as scalars, which LLVM's SLP vectoriser packs into one vector register. Measured on a 10 s,
    1 kHz record, 6 records x 92 frequencies, same process (2 loaded cores, AMD EPYC with
    AVX2): 2.1 ms for 4 lanes, 2.4 ms for two records x 8 lanes, 6-12 ms for 8 lanes (not
    vectorised); the left-to-right sum over 8 lanes took 2.9 ms.
    """
    n = signals.shape[1]
    for s in range(signals.shape[0]):
        for blk in range(c.shape[0]):
            b00, b01, b02, b03 = c[blk, 0]
            b10, b11, b12, b13 = c[blk, 1]
            b20, b21, b22, b23 = c[blk, 2]
            a10, a11, a12, a13 = c[blk, 3]
            a20, a21, a22, a23 = c[blk, 4]
            u0 = u1 = u2 = u3 = 0.0  # y[k-1]
            v0 = v1 = v2 = v3 = 0.0  # y[k-2]
            x1 = x2 = 0.0
            for phase in range(2):  # 0: the record, 1: the free-vibration tail
                p0 = p1 = p2 = p3 = 0.0
                for k in range(n if phase == 0 else n_tail):
                    x0 = signals[s, k] if phase == 0 else 0.0
                    y0 = fma(a10, u0, fma(a20, v0, fma(b20, x2, fma(b10, x1, b00 * x0))))
                    y1 = fma(a11, u1, fma(a21, v1, fma(b21, x2, fma(b11, x1, b01 * x0))))
                    y2 = fma(a12, u2, fma(a22, v2, fma(b22, x2, fma(b12, x1, b02 * x0))))
                    y3 = fma(a13, u3, fma(a23, v3, fma(b23, x2, fma(b13, x1, b03 * x0))))
                    v0, v1, v2, v3 = u0, u1, u2, u3
                    u0, u1, u2, u3 = y0, y1, y2, y3
                    p0 = max(p0, abs(y0))
                    p1 = max(p1, abs(y1))
                    p2 = max(p2, abs(y2))
                    p3 = max(p3, abs(y3))
                    x2 = x1
                    x1 = x0
                out = primary if phase == 0 else residual
                out[s, blk] = (p0, p1, p2, p3)
