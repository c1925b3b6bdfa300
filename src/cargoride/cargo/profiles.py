"""Standard transport test profiles as data, the margin of a PSD against one, and the test
time that does the damage of a trip (mission synthesis).

A profile file is TOML (the shipped ones are in ``cargoride/cargo/profiles/``)::

    name = "My company's truck spec"          # required
    source = "Spec XY-123 rev. B, table 4"    # required: where the numbers come from
    verified = false                          # checked against the source? (default false)
    distance_km = 1609.0                      # route length the test stands for (optional)
    notes = "..."                             # optional

    [axes.vertical]                           # vertical, lateral, longitudinal or envelope
    duration_minutes = 60.0                   # test time per axis (optional)
    grms = 1.08                               # stated overall level, checked (optional)
    breakpoints = [[5.0, 0.015], [40.0, 0.015], [500.0, 0.00015]]   # [Hz, g^2/Hz]

Densities are straight lines between breakpoints on log-log axes (:mod:`cargoride.cargo.spectra`).
An ``envelope`` axis applies to cargo of unknown orientation, i.e. to every axis. A stated
``grms`` must agree with the breakpoints' own integral to 3 % (printed levels are rounded),
which catches a mistyped breakpoint.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from cargoride.cargo.fatigue import FatigueSpectra, fatigue_spectra_from_psd
from cargoride.cargo.kinematics import AXES
from cargoride.cargo.spectra import Psd, breakpoint_power, loglog_interpolate
from cargoride.errors import InputError, UnknownNameError, check_positive

PROFILE_AXES = (*AXES, "envelope")
GRMS_TOLERANCE = 0.03  # relative agreement of a stated Grms with the breakpoints' integral
_TOP = {"name", "source", "verified", "distance_km", "notes", "axes"}
_AXIS = {"duration_minutes", "grms", "breakpoints"}


@dataclass(frozen=True)
class ProfileAxis:
    """One axis of a test profile.

    Attributes
    ----------
    axis : one of :data:`PROFILE_AXES`.
    frequency : breakpoint frequencies, increasing. [Hz]
    density : breakpoint densities. [g^2/Hz]
    duration : test time on this axis, or None if the file gives none. [s]
    stated_grms : the overall level the source prints, or None. [g]
    """

    axis: str
    frequency: np.ndarray
    density: np.ndarray
    duration: float | None
    stated_grms: float | None

    @property
    def grms(self) -> float:
        """Overall level of the breakpoints, integrated exactly. [g]

        Examples
        --------
        >>> round(standard_profile("mil_std_810g_common_carrier").axes["vertical"].grms, 3)
        1.043
        """
        return float(np.sqrt(breakpoint_power(self.frequency, self.density)))

    def density_at(self, frequency: np.ndarray) -> np.ndarray:
        """The profile's density, log-log between its breakpoints.

        Parameters
        ----------
        frequency : [Hz]

        Returns
        -------
        The density, 0 outside the profile's range. [g^2/Hz]

        Examples
        --------
        >>> v = standard_profile("mil_std_810h_common_carrier").axes["vertical"]
        >>> v.density_at(np.array([1.0, 20.0, 500.0])).round(8).tolist()
        [0.0, 0.015, 0.00015]
        """
        return loglog_interpolate(self.frequency, self.density, frequency)


@dataclass(frozen=True)
class Profile:
    """A test profile: one or more axes with their provenance.

    Attributes
    ----------
    name, source, notes : what it is and where its numbers come from.
    verified : whether the numbers were checked against the source.
    distance : route length the test stands for, or None. [m]
    axes : axis name -> :class:`ProfileAxis`.
    path : the file it was read from.
    """

    name: str
    source: str
    verified: bool
    notes: str
    distance: float | None
    axes: dict[str, ProfileAxis]
    path: str

    def for_axis(self, axis: str) -> ProfileAxis:
        """The profile that applies to an item axis.

        Parameters
        ----------
        axis : "longitudinal", "lateral" or "vertical".

        Returns
        -------
        :class:`ProfileAxis`: the axis' own, else the envelope.

        Examples
        --------
        >>> round(standard_profile("mil_std_810h_common_carrier").for_axis("lateral").grms, 3)
        0.205
        """
        if axis in self.axes:
            return self.axes[axis]
        if "envelope" in self.axes:
            return self.axes["envelope"]
        raise UnknownNameError(f"axis of profile {self.name!r}", axis, self.axes, self.path)


def _reject_unknown(table: dict[str, Any], allowed: set[str], where: str, source: str) -> None:
    for key in table:
        if key not in allowed:
            raise UnknownNameError(f"{where}{key}", key, allowed, source)


def _number(value: Any, field: str, source: str, allowed: str = "a finite number > 0") -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise InputError(field, value, allowed, source)
    if value <= 0:
        raise InputError(field, value, allowed, source)
    return float(value)


def _axis(name: str, table: Any, source: str) -> ProfileAxis:
    where = f"axes.{name}"
    if not isinstance(table, dict):
        raise InputError(where, table, "a table with breakpoints", source)
    _reject_unknown(table, _AXIS, f"{where}.", source)
    points = table.get("breakpoints")
    shape = "a list of at least two [frequency Hz, density g^2/Hz] pairs"
    if not isinstance(points, list) or len(points) < 2:
        raise InputError(f"{where}.breakpoints", points, shape, source)
    pairs = []
    for i, point in enumerate(points):
        if not isinstance(point, list) or len(point) != 2:
            raise InputError(f"{where}.breakpoints[{i}]", point, shape, source)
        pairs.append(
            (
                _number(
                    point[0], f"{where}.breakpoints[{i}] frequency", source, "a frequency > 0 Hz"
                ),
                _number(
                    point[1], f"{where}.breakpoints[{i}] density", source, "a density > 0 g^2/Hz"
                ),
            )
        )
    frequency, density = (np.array(v) for v in zip(*pairs, strict=True))
    bad = np.flatnonzero(np.diff(frequency) <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise InputError(
            f"{where}.breakpoints[{i}] frequency",
            float(frequency[i]),
            f"a frequency above the one before it ({frequency[i - 1]:g} Hz)",
            source,
        )
    duration = table.get("duration_minutes")
    if duration is not None:
        duration = 60.0 * _number(duration, f"{where}.duration_minutes", source, "minutes > 0")
    stated = table.get("grms")
    result = ProfileAxis(name, frequency, density, duration, None)
    if stated is not None:
        stated = _number(stated, f"{where}.grms", source, "a level > 0 g")
        actual = result.grms
        if abs(actual - stated) > GRMS_TOLERANCE * stated:
            raise InputError(
                f"{where}.grms",
                stated,
                f"within {GRMS_TOLERANCE:.0%} of the breakpoints' own {actual:.4g} Grms "
                "(is a breakpoint mistyped?)",
                source,
            )
    return ProfileAxis(name, frequency, density, duration, stated)


def load_profile(path: str | Path) -> Profile:
    """Read and check a profile file (format in the module docstring).

    Parameters
    ----------
    path : the TOML file.

    Returns
    -------
    :class:`Profile`; errors name the file, the field, the value and what is allowed.

    Examples
    --------
    >>> p = standard_profile("mil_std_810h_common_carrier")
    >>> sorted(p.axes), round(p.axes["vertical"].grms, 2), p.distance
    (['envelope', 'lateral', 'longitudinal', 'vertical'], 1.08, 1609000.0)
    """
    source = str(path)
    try:
        data = tomllib.loads(Path(path).read_text())
    except OSError as error:
        raise InputError("profile file", source, f"a readable file ({error.strerror})") from None
    except tomllib.TOMLDecodeError as error:
        raise InputError("profile file", source, f"valid TOML ({error})", source) from None
    _reject_unknown(data, _TOP, "", source)
    for key in ("name", "source"):
        if not isinstance(data.get(key), str) or not data[key].strip():
            raise InputError(key, data.get(key), "a non-empty string", source)
    verified = data.get("verified", False)
    if not isinstance(verified, bool):
        raise InputError("verified", verified, "true or false", source)
    notes = data.get("notes", "")
    if not isinstance(notes, str):
        raise InputError("notes", notes, "a string", source)
    distance = data.get("distance_km")
    if distance is not None:
        distance = 1e3 * _number(distance, "distance_km", source, "a distance > 0 km")
    axes = data.get("axes")
    if not isinstance(axes, dict) or not axes:
        raise InputError(
            "axes", axes, f"at least one table [axes.NAME], NAME in {PROFILE_AXES}", source
        )
    for name in axes:
        if name not in PROFILE_AXES:
            raise UnknownNameError("axes", name, PROFILE_AXES, source)
    return Profile(
        data["name"],
        data["source"],
        verified,
        notes,
        distance,
        {name: _axis(name, table, source) for name, table in axes.items()},
        source,
    )


def _shipped() -> dict[str, Path]:
    folder = resources.files("cargoride.cargo") / "profiles"
    return {Path(str(f)).stem: Path(str(f)) for f in folder.iterdir() if str(f).endswith(".toml")}


def standard_profiles() -> list[str]:
    """Names of the shipped profiles.

    Returns
    -------
    The file names in ``cargoride/cargo/profiles/`` without ``.toml``, sorted.

    Examples
    --------
    >>> standard_profiles()[:2]
    ['astm_d4169_truck_level_1', 'astm_d4169_truck_level_2']
    """
    return sorted(_shipped())


def standard_profile(name: str) -> Profile:
    """A shipped profile by name, or a profile file by path.

    Parameters
    ----------
    name : one of :func:`standard_profiles`, or a path ending in ``.toml``.

    Returns
    -------
    :class:`Profile`.

    Examples
    --------
    >>> round(standard_profile("astm_d4169_truck_level_2").axes["vertical"].grms, 3)
    0.517
    """
    shipped = _shipped()
    if name in shipped:
        return load_profile(shipped[name])
    if Path(name).suffix == ".toml":
        return load_profile(name)
    raise UnknownNameError("profile", name, shipped)


@dataclass(frozen=True)
class BandMargins:
    """Margin of a PSD below a profile, band by band.

    Attributes
    ----------
    low, centre, high : (n_band,) band edges and centres. [Hz]
    margin_db : (..., n_band) 10 log10(profile power / PSD power) in each band: > 0 where the
        test is more severe than the record, NaN where the PSD has no bin in the band. [dB]
    worst_db : (...) the smallest margin over the bands. [dB]
    """

    low: np.ndarray
    centre: np.ndarray
    high: np.ndarray
    margin_db: np.ndarray
    worst_db: np.ndarray | float


def third_octave_bands(f_low: float, f_high: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Base-10 one-third-octave bands lying wholly in a frequency range.

    Parameters
    ----------
    f_low, f_high : the range. [Hz]

    Returns
    -------
    low, centre, high : band edges and centres (10^(n/10) Hz, edges x 10^(+-1/20)). [Hz]

    Examples
    --------
    >>> low, centre, high = third_octave_bands(5.0, 500.0)
    >>> centre.size, round(float(centre[0]), 3), round(float(high[-1]), 1)
    (19, 6.31, 446.7)
    """
    n = np.arange(np.floor(10 * np.log10(f_low)) - 1, np.ceil(10 * np.log10(f_high)) + 2)
    centre = 10.0 ** (n / 10.0)
    low, high = centre * 10 ** (-1 / 20), centre * 10 ** (1 / 20)
    keep = (low >= f_low * (1 - 1e-9)) & (high <= f_high * (1 + 1e-9))
    return low[keep], centre[keep], high[keep]


def band_margins(psd: Psd, profile: ProfileAxis, bands: np.ndarray | None = None) -> BandMargins:
    """Margin of ``psd`` below ``profile`` in each band, in dB.

    Parameters
    ----------
    psd : the record's PSD. [g^2/Hz]
    profile : the profile axis to compare with.
    bands : (n_band, 2) band edges [Hz]; one-third-octave bands inside the profile by default.

    Returns
    -------
    :class:`BandMargins`. The PSD's power in a band counts each bin as the resolution-wide
    strip around its centre, in proportion to how much of the strip lies in the band; the
    profile's is its exact integral.

    Examples
    --------
    >>> f = np.arange(0.0, 501.0, 0.5)
    >>> psd = Psd(f, np.full(f.size, 0.0015), 0.5, 1)  # 10 dB below 810H vertical's plateau
    >>> m = band_margins(psd, standard_profile("mil_std_810h_common_carrier").axes["vertical"])
    >>> round(float(m.margin_db[2]), 1)
    10.0
    """
    if bands is None:
        low, centre, high = third_octave_bands(profile.frequency[0], profile.frequency[-1])
    else:
        edges = np.asarray(bands, dtype=float)
        if edges.ndim != 2 or edges.shape[1] != 2 or np.any(edges[:, 1] <= edges[:, 0]):
            raise InputError("bands", bands, "an (n, 2) array of (low, high) edges, high > low")
        low, high = edges[:, 0], edges[:, 1]
        centre = np.sqrt(low * high)
    reference = np.array(
        [
            breakpoint_power(profile.frequency, profile.density, b)
            for b in zip(low, high, strict=True)
        ]
    )
    half = 0.5 * psd.resolution
    overlap = np.clip(
        np.minimum(psd.frequency[None, :] + half, high[:, None])
        - np.maximum(psd.frequency[None, :] - half, low[:, None]),
        0.0,
        None,
    )  # (n_band, n_bin) width of each bin inside each band [Hz]
    measured = np.einsum("...p,bp->...b", psd.density, overlap)  # no BLAS threads for this
    with np.errstate(divide="ignore", invalid="ignore"):
        margin = 10.0 * np.log10(reference / measured)
    margin = np.where(overlap.sum(axis=1) > 0.0, margin, np.nan)
    worst = np.nanmin(margin, axis=-1) if np.isfinite(margin).any() else np.nan
    return BandMargins(low, centre, high, margin, float(worst) if np.ndim(worst) == 0 else worst)


@dataclass(frozen=True)
class EquivalentTestTime:
    """Test time on a profile that does the fatigue damage of a trip.

    Attributes
    ----------
    duration : the longest of the per-frequency times, the time the test needs to cover the
        trip at every natural frequency. [s]
    governing_frequency : the natural frequency that sets it. [Hz]
    frequency : (n_freq,) the natural frequencies compared (inside the profile's range). [Hz]
    per_frequency : (..., n_freq) trip damage over the profile's damage per second. [s]
    """

    duration: np.ndarray | float
    governing_frequency: np.ndarray | float
    frequency: np.ndarray
    per_frequency: np.ndarray


def equivalent_test_time(
    trip: FatigueSpectra, distance: float, route_length: float, profile: ProfileAxis
) -> EquivalentTestTime:
    """Minutes of a profile test equal in fatigue damage to a route (mission synthesis).

    The record's damage ``trip`` (an FDS over the simulated ``distance``) is scaled to the
    route, ``D_route = D_trip * route_length / distance``; the profile's FDS per second of test
    (narrow-band, same b and Q) gives, at each natural frequency, the time that matches it; the
    test must match at every frequency, so the longest time counts (Lalanne, vol. 5, ch. 4).

    Parameters
    ----------
    trip : FDS of the simulated record (from the time history or a PSD).
    distance : road length the record covers (speed x duration). [m]
    route_length : the route to stand for. [m]
    profile : the test profile's axis.

    Returns
    -------
    :class:`EquivalentTestTime` (durations in seconds).

    Examples
    --------
    >>> p = standard_profile("mil_std_810h_common_carrier").axes["vertical"]
    >>> f = np.geomspace(p.frequency[0], p.frequency[-1], 4000)
    >>> fn = np.array([10.0, 50.0])
    >>> hour = fatigue_spectra_from_psd(f, p.density_at(f), fn, 3600.0)
    >>> t = equivalent_test_time(hour, 1609e3, 1609e3, p)  # the test's own hour, its own route
    >>> round(float(t.duration) / 60, 3)
    60.0
    """
    distance = check_positive("distance", distance)
    route = check_positive("route_length", route_length)
    inside = (trip.frequency >= profile.frequency[0]) & (trip.frequency <= profile.frequency[-1])
    if not inside.any():
        raise InputError(
            "trip frequencies",
            f"{trip.frequency.min():g}-{trip.frequency.max():g} Hz",
            f"some inside the profile's {profile.frequency[0]:g}-{profile.frequency[-1]:g} Hz",
        )
    fn = trip.frequency[inside]
    dense = np.geomspace(profile.frequency[0], profile.frequency[-1], 4000)
    rate = fatigue_spectra_from_psd(
        dense, profile.density_at(dense), fn, 1.0, b=trip.b, q=trip.q
    ).fds
    per_frequency = trip.fds[..., inside] * (route / distance) / rate
    k = np.argmax(per_frequency, axis=-1)
    duration = np.max(per_frequency, axis=-1)
    governing = fn[k]
    if np.ndim(duration) == 0:
        return EquivalentTestTime(float(duration), float(governing), fn, per_frequency)
    return EquivalentTestTime(duration, governing, fn, per_frequency)


__all__ = [
    "PROFILE_AXES",
    "BandMargins",
    "EquivalentTestTime",
    "Profile",
    "ProfileAxis",
    "band_margins",
    "equivalent_test_time",
    "load_profile",
    "standard_profile",
    "standard_profiles",
    "third_octave_bands",
]
