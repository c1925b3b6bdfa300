"""Random road profiles and the cubic-spline tables the compiled kernel reads (docs/model.md).

An ISO 8608 profile is a sum of harmonics with the class's displacement PSD and random phases
(:func:`iso8608_profile`, synthesised by an inverse FFT); every spline road, random or measured,
is stored as one cubic per grid interval and track (:func:`spline_table`), a periodic spline for
the random profiles solved by a cyclic Thomas algorithm (:func:`periodic_spline_table`).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any, Literal, TypeVar

import numpy as np
import scipy.interpolate
from numba import njit

from cargoride.errors import InputError, check_positive

ISO_N0 = 0.1  # reference spatial frequency [cycles/m]
ISO_BAND = (0.011, 2.83)  # ISO 8608 band [cycles/m]
MAX_ROAD_POINTS = 20_000_000  # per track: 400 km at 2 cm, 320 MB for two tracks


CACHED_GRID_POINTS = 2**17  # grids up to this size keep their per-grid arrays (<= 3 MB each)
T = TypeVar("T")


def _cache_small_grids(function: Callable[..., T]) -> Callable[..., T]:
    """``function(n_points, ...)`` memoised (16 entries, arguments told apart by type too) for
    grids of at most :data:`CACHED_GRID_POINTS` points, so that a batch of equal roads computes
    it once; its arrays must be read-only."""
    cached = functools.lru_cache(maxsize=16, typed=True)(function)

    @functools.wraps(function)
    def call(n_points: int, *args: Any) -> T:
        if n_points <= CACHED_GRID_POINTS:
            return cached(n_points, *args)
        return function(n_points, *args)

    return call


@_cache_small_grids
def _spectrum_magnitude(
    n_points: int, spacing: float, gd0: float, n1: float, n2: float
) -> tuple[int, np.ndarray]:
    """The first harmonic of non-zero amplitude and ``n_points a_i / 2`` [m] (read-only) from it
    to the last non-zero one: the magnitudes of the one-sided spectrum of
    :func:`iso8608_profile` on ``n_points`` points of ``spacing`` [m]."""
    true_length = n_points * spacing
    dn = 1.0 / true_length
    i = np.arange(n_points // 2 + 1)
    lo = np.clip((i - 0.5) * dn, n1, n2)
    hi = np.clip((i + 0.5) * dn, n1, n2)
    band_variance = (
        gd0 * ISO_N0**2 * (1.0 / np.where(lo > 0, lo, 1.0) - 1.0 / np.where(hi > 0, hi, 1.0))
    )
    band_variance[hi <= lo] = 0.0
    amplitude = np.sqrt(2.0 * band_variance)
    nonzero = np.flatnonzero(amplitude)
    first, stop = (int(nonzero[0]), int(nonzero[-1]) + 1) if nonzero.size else (0, 0)
    magnitude = 0.5 * n_points * amplitude[first:stop]
    magnitude.flags.writeable = False
    return first, magnitude


def iso8608_profile(
    length: float,
    gd0: float,
    seed: int,
    spacing: float = 0.02,
    band: tuple[float, float] = ISO_BAND,
    tracks: int = 2,
    coherence: Literal["independent", "identical"] = "independent",
) -> tuple[np.ndarray, np.ndarray]:
    """A periodic ISO 8608 profile by harmonic superposition with random phases (inverse FFT).

    ``h(s) = sum_i a_i cos(2 pi n_i s + phi_i)`` with ``n_i = i / length`` and each harmonic
    carrying the PSD of its band: ``a_i^2 / 2 = integral of Gd(n) = Gd(n0) (n/n0)^-2`` over
    ``[n_i - dn/2, n_i + dn/2]`` clipped to ``band``. This is eq. 29 with its amplitude taken
    from the band around each harmonic instead of its centre (so the variance equals
    ``Gd(n0) n0^2 (1/n1 - 1/n2)`` exactly: the ISO 8608 band integral) and from i = 1 (eq. 29's
    i = 0 divides by zero).

    Returns ``(s [m], heights [m])`` with heights of shape (tracks, n_points).
    """
    check_positive("road.length", length)
    check_positive("Gd(n0)", gd0)
    check_positive("road.spacing", spacing)
    n1, n2 = band
    if not 0 < n1 < n2:
        raise InputError("road.band", band, "0 < n1 < n2 [cycles/m]")
    if n2 > 0.5 / spacing:
        raise InputError("road.spacing", spacing, f"<= 1/(2 n2) = {0.5 / n2:g} m (Nyquist)")
    if length / spacing > MAX_ROAD_POINTS:
        raise InputError(
            "road length / spacing",
            length / spacing,
            f"at most {MAX_ROAD_POINTS:.0e} points per track (shorten the run or coarsen the grid)",
        )
    n_points = int(math.ceil(length / spacing))
    n_points += n_points % 2
    n_harmonics = n_points // 2 + 1
    first, magnitude = _spectrum_magnitude(n_points, spacing, gd0, n1, n2)
    n_draw = 1 if coherence == "identical" else tracks
    # The phases are default_rng(seed).uniform(0, 2 pi, size=(n_draw, n_harmonics)), drawn only
    # for the harmonics in the band (the others are zero whatever their phase): a uniform double
    # is one step of PCG64, so advancing past the others leaves every drawn phase unchanged.
    bits = np.random.PCG64(seed)  # what default_rng(seed) wraps
    rng = np.random.Generator(bits)
    phases = np.empty((n_draw, magnitude.size))
    for track in range(n_draw):
        bits.advance(first if track == 0 else n_harmonics - magnitude.size)
        phases[track] = rng.uniform(0.0, 2.0 * np.pi, size=magnitude.size)
    spectrum = np.zeros((n_draw, n_harmonics), dtype=complex)
    spectrum[:, first : first + magnitude.size] = magnitude * np.exp(1j * phases)
    heights = np.fft.irfft(spectrum, n=n_points, axis=-1)
    if coherence == "identical":
        heights = np.repeat(heights, tracks, axis=0)
    s = np.arange(n_points) * spacing
    return s, heights


def spline_table(s: np.ndarray, heights: np.ndarray, periodic: bool) -> np.ndarray:
    """Cubic-spline coefficients (tracks, segments, 4) on the uniform grid ``s``.

    Periodic tables (ISO roads) come from :func:`periodic_spline_table`; measured profiles use
    scipy's not-a-knot spline.
    """
    if periodic:
        return periodic_spline_table(np.ascontiguousarray(heights, dtype=float), s[1] - s[0])
    spline = scipy.interpolate.CubicSpline(s, heights, axis=1, bc_type="not-a-knot")
    return np.ascontiguousarray(np.transpose(spline.c, (2, 1, 0)))


def periodic_spline_table(heights: np.ndarray, spacing: float) -> np.ndarray:
    """Periodic cubic spline through ``heights`` (tracks, n) on a uniform grid [m].

    Segment ``i`` of a track spans ``[i, i + 1) * spacing`` (the last one wraps to the first
    point); its row is ``(c3, c2, c1, c0)`` of ``c3 d^3 + c2 d^2 + c1 d + c0``, ``d`` the
    distance into the segment, the layout of scipy's ``CubicSpline(..., "periodic").c``.

    The knot slopes ``m`` solve the cyclic tridiagonal system ``m[i-1] + 4 m[i] + m[i+1] =
    3 (y[i+1] - y[i-1]) / spacing`` (C2 continuity), by the Thomas algorithm with the
    Sherman-Morrison correction for the two corner entries (Press et al., *Numerical Recipes*,
    §2.7): O(n), about 40 times faster than scipy's general periodic spline. The factorisation
    depends on n only and is cached (:func:`_periodic_factorisation`).
    """
    heights = np.ascontiguousarray(heights, dtype=float)
    pivot, factor, z, z_scale = _periodic_factorisation(heights.shape[1])
    return _periodic_spline_solve(heights, spacing, pivot, factor, z, z_scale)


GAMMA = -4.0  # Sherman-Morrison corner weight of the periodic spline system


@_cache_small_grids
def _periodic_factorisation(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Thomas factorisation of the periodic spline system on n points (read-only arrays):
    ``(pivot, factor, z, z_scale)``, see :func:`_factorise`."""
    pivot, factor, z, z_scale = _factorise(n)
    for array in (pivot, factor, z):
        array.flags.writeable = False
    return pivot, factor, z, float(z_scale)


@njit(cache=True)
def _factorise(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Thomas forward sweep of the tridiagonal part (diagonal 4, off-diagonals 1), with the
    corners moved onto the diagonal: diagonal[0] = 4 - GAMMA, diagonal[n-1] = 4 - 1/GAMMA; and
    ``z``, the solution for ``u = (GAMMA, 0, ..., 0, 1)``, with its Sherman-Morrison scale."""
    diagonal = np.full(n, 4.0)
    diagonal[0] = 4.0 - GAMMA
    diagonal[n - 1] = 4.0 - 1.0 / GAMMA
    pivot = np.empty(n)
    factor = np.empty(n)
    pivot[0] = diagonal[0]
    for i in range(1, n):
        factor[i] = 1.0 / pivot[i - 1]
        pivot[i] = diagonal[i] - factor[i]
    z = np.zeros(n)
    z[0] = GAMMA
    z[n - 1] = 1.0
    _tridiagonal_solve(pivot, factor, z.reshape((1, n)))
    z_scale = 1.0 + z[0] + z[n - 1] / GAMMA
    return pivot, factor, z, z_scale


@njit(cache=True)
def _periodic_spline_solve(
    heights: np.ndarray,
    spacing: float,
    pivot: np.ndarray,
    factor: np.ndarray,
    z: np.ndarray,
    z_scale: float,
) -> np.ndarray:
    """The table of :func:`periodic_spline_table` from the factorisation of its system."""
    tracks, n = heights.shape
    table = np.empty((tracks, n, 4))
    slopes = np.empty((tracks, n))
    for k in range(tracks):
        y = heights[k]
        slopes[k, 0] = 3.0 * (y[1 % n] - y[n - 1]) / spacing
        for i in range(1, n - 1):
            slopes[k, i] = 3.0 * (y[i + 1] - y[i - 1]) / spacing
        if n > 1:
            slopes[k, n - 1] = 3.0 * (y[0] - y[n - 2]) / spacing
    _tridiagonal_solve(pivot, factor, slopes)
    spacing_squared = spacing**2  # outside the loop, so that it vectorises
    for k in range(tracks):
        y = heights[k]
        m = slopes[k]
        correction = (m[0] + m[n - 1] / GAMMA) / z_scale
        for i in range(n):
            m[i] -= correction * z[i]
        for i in range(n - 1):
            _segment(table, k, i, y[i], y[i + 1], m[i], m[i + 1], spacing, spacing_squared)
        _segment(table, k, n - 1, y[n - 1], y[0], m[n - 1], m[0], spacing, spacing_squared)
    return table


@njit(cache=True, inline="always")
def _segment(
    table: np.ndarray,
    k: int,
    i: int,
    y_start: float,
    y_end: float,
    m_start: float,
    m_end: float,
    spacing: float,
    spacing_squared: float,
) -> None:
    """Row ``table[k, i]`` of the segment from height ``y_start`` [m] and slope ``m_start`` to
    ``y_end`` and ``m_end``, ``spacing`` [m] long (``spacing_squared`` its square [m^2])."""
    chord = (y_end - y_start) / spacing
    table[k, i, 0] = (m_start + m_end - 2.0 * chord) / spacing_squared
    table[k, i, 1] = (3.0 * chord - 2.0 * m_start - m_end) / spacing
    table[k, i, 2] = m_start
    table[k, i, 3] = y_start


@njit(cache=True, inline="always")
def _tridiagonal_solve(pivot: np.ndarray, factor: np.ndarray, rhs: np.ndarray) -> None:
    """Solve in place for every row of ``rhs`` (tracks, n) with the factorisation of
    :func:`_factorise` (off-diagonals 1), the rows in one sweep so that they overlap."""
    tracks, n = rhs.shape
    for i in range(1, n):
        for k in range(tracks):
            rhs[k, i] -= factor[i] * rhs[k, i - 1]
    for k in range(tracks):
        rhs[k, n - 1] /= pivot[n - 1]
    for i in range(n - 2, -1, -1):
        for k in range(tracks):
            rhs[k, i] = (rhs[k, i] - rhs[k, i + 1]) / pivot[i]


@_cache_small_grids
def fade_in_ramp(n_points: int, spacing: float, fade_in: float) -> np.ndarray:
    """Half-cosine weights rising from 0 at the points ``s = i spacing < fade_in`` [m] of the
    grid of :func:`iso8608_profile` (read-only)."""
    s = np.arange(n_points) * spacing
    s = s[s < fade_in]
    ramp = 0.5 * (1.0 - np.cos(np.pi * s / fade_in))
    ramp.flags.writeable = False
    return ramp


__all__ = [
    "ISO_BAND",
    "ISO_N0",
    "MAX_ROAD_POINTS",
    "fade_in_ramp",
    "iso8608_profile",
    "periodic_spline_table",
    "spline_table",
]
