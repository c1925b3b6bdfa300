"""Road inputs (docs/model.md): harmonic, half-sine and haversine bumps, ISO 8608 random, measured,
four-post rig.

A road gives the height under each wheel as a function of time. On a road the front wheels at
time t see ``h(s0 + V t)`` and the rear wheels ``h(s0 + V t - wheelbase)``; a four-post rig moves
all four posts with the same signal of time and no delay. Every road compiles to a
:class:`CompiledRoad`: a small set of arrays the compiled kernel evaluates without calling back
into Python, plus the times of the road's kinks so that the integrator stops at them.

Compiled representation (``kind``): 0 sine ``H sin(2 pi s / lambda + phase)``; 1 half-sine bump
``H sin(pi (s - s_b) / L)`` on ``s_b < s < s_b + L`` (0 elsewhere, the edges too); 2 cubic
spline tables, one per track, on a uniform grid of spacing ``ds`` starting at ``s_first`` (a
haversine bump is one of them), the end segments extended beyond the grid.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import scipy.interpolate

from cargoride.csv_files import read_csv_table
from cargoride.errors import (
    InputError,
    UnknownNameError,
    check_finite,
    check_positive,
    check_range,
)
from cargoride.road_profile import (
    ISO_BAND,
    MAX_ROAD_POINTS,
    fade_in_ramp,
    iso8608_profile,
    spline_table,
)

SINE, BUMP, SPLINE = 0, 1, 2
ISO_CLASS_MEAN = {  # geometric-mean Gd(n0) [m^3] of the ISO 8608 classes
    letter: 16e-6 * 4**i for i, letter in enumerate("ABCDEFGH")
}
MAX_SPEED = 100.0  # [m/s]: 360 km/h, beyond any truck
MAX_HEIGHT = 1.0
"""Largest bump height or harmonic amplitude [m]: beyond any obstacle a truck drives over, so
a height given in millimetres (150 for 0.15 m) is refused instead of run."""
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
        check_range("road.height", self.height, 0.0, MAX_HEIGHT, "m")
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


def _check_bump(bump: BumpRoad | HaversineBumpRoad) -> None:
    """Refuse a bump's height outside (0, MAX_HEIGHT], non-positive length, speed out of range,
    negative distance."""
    check_range("road.height", bump.height, 0.0, MAX_HEIGHT, "m")
    check_positive("road.length", bump.length)
    check_range("road.speed", bump.speed, 0.0, MAX_SPEED, "m/s")
    check_finite("road.distance", bump.distance)
    if bump.distance < 0:
        raise InputError("road.distance", bump.distance, ">= 0 (bump ahead of the truck)")


def _edge_times(
    bump: BumpRoad | HaversineBumpRoad, wheelbase: float, duration: float
) -> np.ndarray:
    """Times [s] inside ``(0, duration)`` at which an axle reaches an edge of the bump."""
    edges = [bump.distance, bump.distance + bump.length]
    times = sorted({(e + off) / bump.speed for e in edges for off in (0.0, wheelbase)})
    return np.array([t for t in times if 0 < t < duration])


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
        _check_bump(self)

    def compile(self, wheelbase: float, duration: float) -> CompiledRoad:
        return CompiledRoad(
            BUMP,
            np.array([self.height, self.length, self.distance]),
            _EMPTY_TABLE,
            self.speed,
            0.0,
            _offsets(wheelbase),
            _edge_times(self, wheelbase, duration),
            self.length / self.speed,
            f"speed bump: {self.height} m high, {self.length} m long at {self.speed} m/s",
        )


HAVERSINE_SEGMENTS = 200
"""Cubic segments of a compiled haversine bump: the interpolant's error is below
``H (2 pi / n)^4 / 768``, 1.3e-9 of the height for 200."""


@dataclass(frozen=True)
class HaversineBumpRoad:
    """A haversine ("1 - cos") bump ``h = height/2 (1 - cos(2 pi (s - s_b) / length))`` on
    ``s_b <= s <= s_b + length``, flat elsewhere: the ISO discrete obstacle of quarter-car
    benchmarks (its slope is continuous at the edges, unlike the half-sine :class:`BumpRoad`).

    Compiled as a cubic spline: exact values and slopes at :data:`HAVERSINE_SEGMENTS` + 1
    knots (cubic Hermite segments), between two zero segments that cover the flat road.

    Parameters
    ----------
    height : height of the bump. [m]
    length : length of the bump along the road. [m]
    speed : driving speed. [m/s]
    distance : road ahead of the front axle before the bump at t = 0. [m]
    """

    height: float = 0.05
    length: float = 1.0
    speed: float = 12.5
    distance: float = 6.25

    def __post_init__(self) -> None:
        _check_bump(self)

    def profile(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Height [m] and slope dh/ds [-] of the bump at distances ``s`` [m]."""
        tau = (np.asarray(s, dtype=float) - self.distance) / self.length
        on = (tau >= 0.0) & (tau <= 1.0)
        w = 2.0 * np.pi * tau
        height = np.where(on, 0.5 * self.height * (1.0 - np.cos(w)), 0.0)
        slope = np.where(on, 0.5 * self.height * 2.0 * np.pi / self.length * np.sin(w), 0.0)
        return height, slope

    def compile(self, wheelbase: float, duration: float) -> CompiledRoad:
        n = HAVERSINE_SEGMENTS
        ds = self.length / n
        knots = self.distance + ds * np.arange(n + 1)
        f, m = self.profile(knots)
        secant = np.diff(f) / ds
        segments = np.zeros((n + 2, 4))  # highest power first, in d = s - knot
        segments[1:-1, 0] = (m[:-1] + m[1:] - 2.0 * secant) / ds**2
        segments[1:-1, 1] = (3.0 * secant - 2.0 * m[:-1] - m[1:]) / ds
        segments[1:-1, 2] = m[:-1]
        segments[1:-1, 3] = f[:-1]
        return CompiledRoad(
            SPLINE,
            np.array([self.distance - ds, ds]),
            np.stack([segments, segments]),
            self.speed,
            0.0,
            _offsets(wheelbase),
            _edge_times(self, wheelbase, duration),
            self.length / self.speed,
            f"haversine bump: {self.height} m high, {self.length} m long at {self.speed} m/s",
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


@dataclass(frozen=True)
class ISO8608Road:
    """A random road of ISO 8608 class ``road_class`` (A..H) or roughness index ``k``.

    Left and right tracks are independent realisations by default (``coherence``), drawn from
    ``seed``. The road is level under the whole truck at the start (from the rear axle to the
    front axle), and the profile is faded in with a half-cosine over the first ``fade_in``
    metres ahead of the front axle, so that the truck starts at rest on a level road. Paper:
    k = 7, 12 m/s, 125 m.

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

    def profile(self, length: float, level: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Distance [m] and (2, n) track heights [m] from s = 0: zero for ``s < level`` [m],
        then faded in over ``fade_in``."""
        s, h = iso8608_profile(
            length, self.gd0, self.seed, self.spacing, self.band, 2, self.coherence
        )
        start = int(np.searchsorted(s, level))  # the first point at s >= level
        h[:, :start] = 0.0
        if self.fade_in > 0:
            ramp = fade_in_ramp(s.size - start, self.spacing, self.fade_in)
            h[:, start : start + ramp.size] *= ramp
        return s, h

    def compile(self, wheelbase: float, duration: float) -> CompiledRoad:
        needed = self.speed * duration + wheelbase + 4 * self.spacing
        s, h = self.profile(needed, level=wheelbase)  # s = 0 is under the rear axle at t = 0
        return CompiledRoad(
            SPLINE,
            np.array([-wheelbase, self.spacing]),
            spline_table(s, h, periodic=True),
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
        table = read_csv_table(path, "road.file", ("distance", "left", "right"))
        scales = np.ones(3)
        if table.header is not None:
            scales = header_scales(table.header, f"{path}: line {table.header_line}")
        data = table.values * scales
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
            spline_table(d, h, periodic=False),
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


Road = HarmonicRoad | BumpRoad | HaversineBumpRoad | ISO8608Road | MeasuredRoad | FourPostRig
