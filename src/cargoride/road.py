"""Road inputs (docs/model.md): harmonic, half-sine bump, ISO 8608 random, measured, four-post rig.

A road gives the height under each wheel as a function of time. On a road the front wheels at
time t see ``h(s0 + V t)`` and the rear wheels ``h(s0 + V t - wheelbase)``; a four-post rig moves
all four posts with the same signal of time and no delay. Every road compiles to a
:class:`CompiledRoad`: a small set of arrays the compiled kernel evaluates without calling back
into Python, plus the times of the road's kinks so that the integrator stops at them.

Compiled representation (``kind``): 0 sine ``H sin(2 pi s / lambda + phase)``; 1 half-sine bump
``H sin(pi (s - s_b) / L)`` on ``s_b <= s <= s_b + L``; 2 cubic spline tables, one per track,
on a uniform grid of spacing ``ds`` starting at ``s_first``.
"""

from __future__ import annotations

import csv
import functools
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, TypeVar

import numpy as np
import scipy.interpolate
from numba import njit

from cargoride.errors import (
    InputError,
    UnknownNameError,
    check_finite,
    check_positive,
    check_range,
)

SINE, BUMP, SPLINE = 0, 1, 2
ISO_N0 = 0.1  # reference spatial frequency [cycles/m]
ISO_BAND = (0.011, 2.83)  # ISO 8608 band [cycles/m]
ISO_CLASS_MEAN = {  # geometric-mean Gd(n0) [m^3] of the ISO 8608 classes
    letter: 16e-6 * 4**i for i, letter in enumerate("ABCDEFGH")
}
MAX_SPEED = 100.0  # [m/s]: 360 km/h, beyond any truck
MAX_ROAD_POINTS = 20_000_000  # per track: 400 km at 2 cm, 320 MB for two tracks
LEFT, RIGHT = 0, 1
WHEEL_TRACKS = np.array([LEFT, RIGHT, LEFT, RIGHT], dtype=np.int64)  # fl, fr, rl, rr


@dataclass(frozen=True)
class CompiledRoad:
    """What the compiled kernel reads (see the module docstring).

    Attributes
    ----------
    kind : SINE, BUMP or SPLINE.
    params : sine (H, lambda, phase); bump (H, L, s_b); spline (s_first, ds).
    table : spline coefficients, shape (2 tracks, n_segments, 4), highest power first.
    speed : ds/dt. [m/s] (1 for a four-post rig, whose "distance" is time)
    start : distance of the front axle at t = 0. [m]
    offsets : distance offset of each wheel from the front axle (0 or -wheelbase). [m]
    breakpoints : times where the input has a kink. [s]
    shortest_feature : length of the shortest feature in time units, for the maximum step. [s]
    """

    kind: int
    params: np.ndarray
    table: np.ndarray
    speed: float
    start: float
    offsets: np.ndarray
    breakpoints: np.ndarray
    shortest_feature: float
    description: str


def _offsets(wheelbase: float) -> np.ndarray:
    return np.array([0.0, 0.0, -wheelbase, -wheelbase])


_EMPTY_TABLE = np.zeros((2, 1, 4))


@dataclass(frozen=True)
class HarmonicRoad:
    """A sinusoidal road ``h(s) = height sin(2 pi s / wavelength)`` (paper eq. 27).

    Both tracks are the same; the rear axle sees it ``wheelbase / speed`` later.
    Paper: height 0.10 m, wavelength 5 m, speed 4 m/s.

    Parameters
    ----------
    height : amplitude of the sine. [m]
    wavelength : length of one period along the road. [m]
    speed : driving speed. [m/s]
    """

    height: float = 0.10
    wavelength: float = 5.0
    speed: float = 4.0

    def __post_init__(self) -> None:
        check_positive("road.height", self.height)
        check_positive("road.wavelength", self.wavelength)
        check_range("road.speed", self.speed, 0.0, MAX_SPEED, "m/s")

    def compile(self, wheelbase: float, duration: float) -> CompiledRoad:
        return CompiledRoad(
            SINE,
            np.array([self.height, self.wavelength, 0.0]),
            _EMPTY_TABLE,
            self.speed,
            0.0,
            _offsets(wheelbase),
            np.zeros(0),
            self.wavelength / self.speed / 2.0,
            f"harmonic road: {self.height} m, {self.wavelength} m wavelength at {self.speed} m/s",
        )


@dataclass(frozen=True)
class BumpRoad:
    """A half-sine speed bump of ``height`` and ``length`` (paper eq. 28).

    The front axle reaches the bump's leading edge ``distance`` metres after t = 0.
    Paper: 0.15 m high, 1.2 m long, crossed at 1.5 m/s.

    Parameters
    ----------
    height : height of the bump. [m]
    length : length of the bump along the road. [m]
    speed : driving speed. [m/s]
    distance : road ahead of the front axle before the bump at t = 0. [m]
    """

    height: float = 0.15
    length: float = 1.2
    speed: float = 1.5
    distance: float = 1.0

    def __post_init__(self) -> None:
        check_positive("road.height", self.height)
        check_positive("road.length", self.length)
        check_range("road.speed", self.speed, 0.0, MAX_SPEED, "m/s")
        check_finite("road.distance", self.distance)
        if self.distance < 0:
            raise InputError("road.distance", self.distance, ">= 0 (bump ahead of the truck)")

    def compile(self, wheelbase: float, duration: float) -> CompiledRoad:
        edges = [self.distance, self.distance + self.length]
        times = sorted({(e + off) / self.speed for e in edges for off in (0.0, wheelbase)})
        return CompiledRoad(
            BUMP,
            np.array([self.height, self.length, self.distance]),
            _EMPTY_TABLE,
            self.speed,
            0.0,
            _offsets(wheelbase),
            np.array([t for t in times if 0 < t < duration]),
            self.length / self.speed,
            f"speed bump: {self.height} m high, {self.length} m long at {self.speed} m/s",
        )


def iso8608_gd0(road_class: str | None = None, k: float | None = None) -> float:
    """Displacement PSD at n0 = 0.1 cycles/m, ``Gd(n0)`` [m^3], from a class letter or ``k``.

    ``k`` follows the paper's eq. 29 (Agostinacchio et al. 2014): amplitude
    ``sqrt(dn) 2^k 1e-3 n0 / n`` equals a one-sided PSD ``2^(2k-1) 1e-6`` (ISO 8608):
    k = 3 .. 9 are the upper limits of classes A .. G. A letter gives the class's geometric mean.

    >>> iso8608_gd0(k=7)
    0.008192
    >>> iso8608_gd0("A")
    1.6e-05
    """
    if (road_class is None) == (k is None):
        raise InputError("road.class/road.k", (road_class, k), "exactly one of class or k")
    if road_class is not None:
        if road_class not in ISO_CLASS_MEAN:
            raise UnknownNameError("road.class", road_class, ISO_CLASS_MEAN)
        return ISO_CLASS_MEAN[road_class]
    check_finite("road.k", k)  # type: ignore[arg-type]
    if not 0 <= float(k) <= 12:  # type: ignore[arg-type]
        raise InputError("road.k", k, "a number from 0 to 12 (3..9 are the ISO class limits)")
    return 2.0 ** (2.0 * float(k) - 1.0) * 1e-6  # type: ignore[arg-type]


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


def _spline_table(s: np.ndarray, heights: np.ndarray, periodic: bool) -> np.ndarray:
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
def _fade_in_ramp(n_points: int, spacing: float, fade_in: float) -> np.ndarray:
    """Half-cosine weights rising from 0 at the points ``s = i spacing < fade_in`` [m] of the
    grid of :func:`iso8608_profile` (read-only)."""
    s = np.arange(n_points) * spacing
    s = s[s < fade_in]
    ramp = 0.5 * (1.0 - np.cos(np.pi * s / fade_in))
    ramp.flags.writeable = False
    return ramp


@dataclass(frozen=True)
class ISO8608Road:
    """A random road of ISO 8608 class ``road_class`` (A..H) or roughness index ``k``.

    Left and right tracks are independent realisations by default (``coherence``), drawn from
    ``seed``. The profile is faded in with a half-cosine over the first ``fade_in`` metres that
    the rear axle crosses, so that the truck starts at rest on a level road. Paper: k = 7,
    12 m/s, 125 m.

    Parameters
    ----------
    speed : driving speed. [m/s]
    k : roughness index, 0..12 (3..9 are the upper limits of classes A..G). [-]
    road_class : ISO 8608 class A..H instead of ``k`` (``class`` in a scenario file). [-]
    seed : seed of the random phases. [-]
    spacing : distance between profile points. [m]
    fade_in : length of the half-cosine fade-in. [m]
    coherence : ``"independent"`` or ``"identical"`` left and right tracks. [-]
    band : spatial-frequency band of the profile. [cycles/m]
    """

    speed: float = 12.0
    k: float | None = 7.0
    road_class: str | None = None
    seed: int = 0
    spacing: float = 0.02
    fade_in: float = 5.0
    coherence: Literal["independent", "identical"] = "independent"
    band: tuple[float, float] = ISO_BAND

    def __post_init__(self) -> None:
        check_range("road.speed", self.speed, 0.0, MAX_SPEED, "m/s")
        iso8608_gd0(self.road_class, self.k if self.road_class is None else None)
        if self.coherence not in ("independent", "identical"):
            raise UnknownNameError("road.coherence", self.coherence, ("independent", "identical"))
        if not self.fade_in >= 0 or self.fade_in == float("inf"):
            raise InputError("road.fade_in", self.fade_in, "a finite number >= 0 [m]")
        check_positive("road.spacing", self.spacing)
        if not isinstance(self.seed, int | np.integer) or not 0 <= self.seed < 2**63:
            raise InputError("road.seed", self.seed, "a whole number from 0 to 2^63 - 1")

    @property
    def gd0(self) -> float:
        return iso8608_gd0(self.road_class, self.k if self.road_class is None else None)

    def profile(self, length: float) -> tuple[np.ndarray, np.ndarray]:
        """Distance [m] and (2, n) track heights [m], fade-in applied, starting at s = 0."""
        s, h = iso8608_profile(
            length, self.gd0, self.seed, self.spacing, self.band, 2, self.coherence
        )
        if self.fade_in > 0:
            ramp = _fade_in_ramp(s.size, self.spacing, self.fade_in)
            h[:, : ramp.size] *= ramp
        return s, h

    def compile(self, wheelbase: float, duration: float) -> CompiledRoad:
        needed = self.speed * duration + wheelbase + 4 * self.spacing
        s, h = self.profile(needed)
        return CompiledRoad(
            SPLINE,
            np.array([-wheelbase, self.spacing]),
            _spline_table(s, h, periodic=True),
            self.speed,
            0.0,
            _offsets(wheelbase),
            np.zeros(0),
            1.0 / self.band[1] / self.speed / 2.0,
            f"ISO 8608 road: Gd(n0) = {self.gd0 * 1e6:g}e-6 m^3, seed {self.seed}, "
            f"{self.speed} m/s",
        )


ROAD_FILE_UNITS = {"m": 1.0, "mm": 1e-3}
"""Units a measured road file's header may give its columns, as factors to metres."""


def header_scales(cells: list[str], where: str) -> np.ndarray:
    """Factors to metres of the columns of a road file's header line.

    A cell may give a unit in brackets or parentheses (``distance [mm]``, ``left (m)``); one
    without is in metres. A unit other than those of :data:`ROAD_FILE_UNITS` is refused with
    its column, so that millimetres are never read as metres.

    >>> header_scales(["distance [m]", "left [mm]", "right (mm)"], "road.csv").tolist()
    [1.0, 0.001, 0.001]
    """
    scales = []
    for column, cell in enumerate(cells, start=1):
        match = re.search(r"[\[(]\s*([^\])]*?)\s*[\])]\s*$", cell)
        unit = match.group(1) if match else "m"
        if unit not in ROAD_FILE_UNITS:
            raise InputError(
                f"{where}: column {column} ({cell.strip()!r}) unit",
                unit,
                f"one of {', '.join(ROAD_FILE_UNITS)} (no unit: m)",
            )
        scales.append(ROAD_FILE_UNITS[unit])
    return np.array((scales + [1.0, 1.0, 1.0])[:3])


@dataclass(frozen=True)
class MeasuredRoad:
    """A measured profile: distance [m] and left and right heights [m] (CSV or arrays).

    The profile is resampled onto a uniform grid if it is not uniform and interpolated with a
    cubic spline. The rear axle starts at the first distance, so the file must cover
    ``wheelbase + speed * duration`` metres.

    Parameters
    ----------
    distance : distance along the road of each point. [m]
    left, right : heights of the left and right tracks. [m]
    speed : driving speed. [m/s]
    source : where the profile was read from. [-]
    """

    distance: tuple[float, ...]
    left: tuple[float, ...]
    right: tuple[float, ...]
    speed: float = 10.0
    source: str = "arrays"

    def __post_init__(self) -> None:
        check_range("road.speed", self.speed, 0.0, MAX_SPEED, "m/s")
        d = np.asarray(self.distance, dtype=float)
        if not (d.size == len(self.left) == len(self.right)) or d.size < 4:
            raise InputError(
                "road profile", self.source, "columns distance, left, right of one length >= 4"
            )
        for name, col in (("distance", d), ("left", self.left), ("right", self.right)):
            if not np.all(np.isfinite(col)):
                bad = int(np.flatnonzero(~np.isfinite(np.asarray(col, dtype=float)))[0])
                raise InputError(f"{self.source}: {name}[{bad}]", col[bad], "a finite number")
        if np.any(np.diff(d) <= 0):
            bad = int(np.flatnonzero(np.diff(d) <= 0)[0]) + 1
            raise InputError(
                f"{self.source}: distance[{bad}]", float(d[bad]), "strictly increasing distances"
            )

    @classmethod
    def from_csv(cls, path: str | Path, speed: float = 10.0) -> MeasuredRoad:
        """Read a CSV with columns distance, left, right (a header line is allowed)."""
        path = Path(path)
        if not path.is_file():
            raise InputError("road.file", str(path), "an existing CSV file")
        try:
            text = path.read_text(encoding="utf-8-sig")
        except UnicodeDecodeError as exc:
            raise InputError(
                "road.file", str(path), f"a UTF-8 CSV text file (byte {exc.start} is not text)"
            ) from None
        if "\0" in text:
            raise InputError("road.file", str(path), "a CSV text file (it holds NUL bytes)")
        rows: list[list[float]] = []
        scales = np.ones(3)
        for number, row in enumerate(csv.reader(text.splitlines()), start=1):
            if not row or row[0].lstrip().startswith("#"):
                continue
            try:
                values = [float(v) for v in row]
            except ValueError:
                if not rows:
                    scales = header_scales(row, f"{path}: line {number}")
                    continue  # a header line
                raise InputError(f"{path}: line {number}", row, "three numbers") from None
            if len(values) != 3:
                raise InputError(
                    f"{path}: line {number}", row, "three columns: distance, left, right"
                )
            rows.append(values)
        if not rows:
            raise InputError("road.file", str(path), "a CSV with rows distance, left, right")
        data = np.array(rows) * scales
        return cls(tuple(data[:, 0]), tuple(data[:, 1]), tuple(data[:, 2]), speed, str(path))

    def compile(self, wheelbase: float, duration: float) -> CompiledRoad:
        d = np.asarray(self.distance)
        h = np.array([self.left, self.right], dtype=float)
        needed = wheelbase + self.speed * duration
        if d[-1] - d[0] < needed:
            raise InputError(
                f"{self.source}: profile length",
                float(d[-1] - d[0]),
                f">= wheelbase + speed * duration = {needed:g} m",
            )
        steps = np.diff(d)
        spacing = float(np.median(steps))
        if np.ptp(steps) > 1e-6 * spacing:
            points = (d[-1] - d[0]) / spacing
            if points > MAX_ROAD_POINTS:
                raise InputError(
                    f"{self.source}: distance steps",
                    f"from {float(np.min(steps)):g} to {float(np.max(steps)):g} m",
                    f"steps even enough to resample at the median step {spacing:g} m in at most "
                    f"{MAX_ROAD_POINTS:g} points (it would take {points:.3g}): remove the "
                    "near-duplicate distances or resample the profile",
                )
            grid = np.arange(d[0], d[-1] + 0.5 * spacing, spacing)
            grid = grid[grid <= d[-1]]
            h = scipy.interpolate.CubicSpline(d, h, axis=1)(grid)
            d = grid
        return CompiledRoad(
            SPLINE,
            np.array([d[0], spacing]),
            _spline_table(d, h, periodic=False),
            self.speed,
            d[0] + wheelbase,
            _offsets(wheelbase),
            np.zeros(0),
            spacing / self.speed,
            f"measured road {self.source} at {self.speed} m/s",
        )


@dataclass(frozen=True)
class FourPostRig:
    """A four-post rig: ``h(t) = amplitude sin(2 pi frequency t)`` under all four tyres.

    Parameters
    ----------
    amplitude : displacement amplitude of the posts. [m]
    frequency : drive frequency. [Hz]
    """

    amplitude: float = 0.01
    frequency: float = 1.0

    def __post_init__(self) -> None:
        check_positive("road.amplitude", self.amplitude)
        check_positive("road.frequency", self.frequency)

    def compile(self, wheelbase: float, duration: float) -> CompiledRoad:
        return CompiledRoad(
            SINE,
            np.array([self.amplitude, 1.0 / self.frequency, 0.0]),
            _EMPTY_TABLE,
            1.0,
            0.0,
            np.zeros(4),
            np.zeros(0),
            0.5 / self.frequency,
            f"four-post rig: {self.amplitude} m at {self.frequency} Hz",
        )


Road = HarmonicRoad | BumpRoad | ISO8608Road | MeasuredRoad | FourPostRig
