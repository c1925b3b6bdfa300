"""What each cargo item feels, as xarray: PSD, Grms, SRS, FDS and the per-item cargo metrics of a
result Dataset (its ``acc(cargo_item, axis, time)``, :mod:`cargoride.results`).

The numbers come from :mod:`cargoride.cargo` (``docs/cargo_metrics.md``); this module labels
them over ``cargo_item``, ``axis`` (x, y, z) and ``frequency`` with units. Peak g and Grms are
the registry's definitions (:func:`cargoride.metrics.peak_g`, :func:`cargoride.metrics.grms_of`,
the metrics ``peak_g_x`` .. ``grms_z``), so :func:`cargo_metrics` gives the same numbers as
:meth:`cargoride.results.Result.metrics` for the default band and segment length.

>>> from cargoride.presets.paper import paper_configuration
>>> from cargoride.road import BumpRoad
>>> from cargoride.simulation import simulate
>>> r = simulate(paper_configuration("C"), BumpRoad(), 0.5, duration=4.0)
>>> m = r.cargo_metrics()
>>> m["peak_g"].dims, m["peak_g"].attrs["units"]
(('cargo_item', 'axis'), 'g')
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr
from xarray.indexes import PandasIndex

from cargoride.cargo.fatigue import DEFAULT_B, fatigue_spectra_from_time
from cargoride.cargo.kinematics import AXES, in_g
from cargoride.cargo.linear import LinearBasis, linear_basis
from cargoride.cargo.packaging import Cushion, cushion_response
from cargoride.cargo.profiles import Profile, band_margins, standard_profile
from cargoride.cargo.sdof import DEFAULT_Q, check_frequencies
from cargoride.cargo.shock import ShockSpectrum, octave_grid, shock_response_spectrum_by_scaling
from cargoride.cargo.spectra import DEFAULT_BAND, Psd, acceleration_psd, grms
from cargoride.errors import InputError, check_positive
from cargoride.metrics import CARGO_ITEM, ITEM_AXIS
from cargoride.vehicle.assembly import GRAVITY, VehicleModel

FREQUENCY_ATTRS = {"units": "Hz", "long_name": "frequency"}


@dataclass(frozen=True)
class CargoOptions:
    """How the cargo metrics are computed (the scenario's ``[cargo]`` table).

    Parameters
    ----------
    profile : a shipped test profile (:func:`cargoride.cargo.profiles.standard_profiles`) or a
        profile TOML file to compare each item's PSD with; None for none. [-]
    band : (f_low, f_high) of the Grms. [Hz]
    segment_duration : Welch segment length; the PSD's resolution is its inverse. [s]
    window : the Welch window (a ``scipy.signal.get_window`` name). [-]
    overlap : fraction of a segment shared with the next, in [0, 1). [-]
    q : amplification Q = 1 / (2 zeta) of the SRS and FDS oscillators, > 0.5. [-]
    """

    profile: str | None = None
    band: tuple[float, float] = DEFAULT_BAND
    segment_duration: float = 2.0
    window: str = "hann"
    overlap: float = 0.5
    q: float = DEFAULT_Q

    def __post_init__(self) -> None:
        low, high = self.band
        if not (math.isfinite(low) and math.isfinite(high) and 0.0 <= low < high):
            raise InputError(
                "cargo.band", list(self.band), "[f_low, f_high] in Hz, 0 <= low < high"
            )
        check_positive("cargo.segment_duration", self.segment_duration)
        if not 0.0 <= self.overlap < 1.0:
            raise InputError("cargo.overlap", self.overlap, "a fraction in [0, 1)")
        if not self.q > 0.5:
            raise InputError("cargo.q", self.q, "a number > 0.5 (an underdamped oscillator)")
        if self.profile is not None:
            standard_profile(self.profile)  # a clear error now rather than after the run
        if self.window != "hann":
            acceleration_psd(np.zeros(4), 1.0, segment_duration=4.0, window=self.window)

    def profile_model(self) -> Profile | None:
        """The chosen test profile, or None."""
        return None if self.profile is None else standard_profile(self.profile)


def _acceleration(data: xr.Dataset) -> tuple[np.ndarray, float]:
    """The items' ``acc`` (n_items, 3, n_time) [m/s^2] and the sample rate [Hz] (read from
    ``data.variables``: ``data[name]`` builds a DataArray with every coordinate)."""
    time = data.variables["time"].values
    if time.size < 2:
        raise InputError("result", f"{time.size} samples", "a record of at least 2 samples")
    return data.variables["acc"].values, 1.0 / float(time[1] - time[0])


_FRAMES: dict[tuple[Any, ...], xr.Dataset] = {}
"""Empty Datasets of item coordinates (:func:`_labelled`), by their coordinates and variables."""
KEPT_FRAMES = 64


def _labelled(
    data: xr.Dataset,
    variables: dict[str, tuple[tuple[str, ...], np.ndarray, dict[str, str]]],
    frequency: np.ndarray | None = None,
    attrs: dict[str, Any] | None = None,
) -> xr.Dataset:
    """``variables`` ({name: (dims, values, attrs)}, copied) over the ``cargo_item`` and
    ``axis`` coordinates of ``data`` and ``frequency`` [Hz] if given.

    Made as a copy of an empty Dataset of those coordinates and variable names, kept for the
    next result with the same items and frequencies: xarray builds a Dataset (indexes,
    alignment) in three times what the copy takes, half a millisecond for a PSD.
    """
    items = data.variables[CARGO_ITEM]
    axes = data.variables[ITEM_AXIS]
    key = (
        tuple(items.values.tolist()), tuple(axes.values.tolist()),
        repr(sorted(items.attrs.items())), repr(sorted(axes.attrs.items())),
        None if frequency is None else frequency.tobytes(),
        tuple((name, dims, values.dtype.str) for name, (dims, values, _) in variables.items()),
    )  # fmt: skip
    frame = _FRAMES.get(key)
    if frame is None:
        if len(_FRAMES) >= KEPT_FRAMES:
            _FRAMES.clear()
        empty = {
            name: (dims, np.zeros_like(values)) for name, (dims, values, _) in variables.items()
        }
        frame = _FRAMES[key] = xr.Dataset(empty, coords=_coords(data, frequency))
    out = frame.copy(deep=False, data={name: np.array(values) for name, (_, values, _) in
                                       variables.items()})  # fmt: skip
    for name, (_, _, variable_attrs) in variables.items():
        out.variables[name].attrs = dict(variable_attrs)
    out.attrs = dict(attrs or {})
    return out


def _coords(data: xr.Dataset, frequency: np.ndarray | None = None) -> xr.Coordinates:
    """The ``cargo_item`` and ``axis`` coordinates of ``data`` with its indexes, and
    ``frequency`` [Hz] if given: a Dataset made with them builds no index (half its cost)."""
    names = (CARGO_ITEM, ITEM_AXIS)
    coords = {name: data.variables[name] for name in names}
    indexes = {name: data.xindexes[name] for name in names if name in data.xindexes}
    if frequency is not None:
        variable = xr.Variable("frequency", frequency, FREQUENCY_ATTRS)
        index = PandasIndex(frequency, "frequency")
        coords.update(index.create_variables({"frequency": variable}))
        indexes["frequency"] = index
    if len(indexes) < len(coords):  # a coordinate without its index: xarray makes them all
        return xr.Coordinates({name: coords[name] for name in coords})
    return xr.Coordinates(coords, indexes=indexes)


def _sources(data: xr.Dataset) -> tuple[Any, ...]:
    """What the spectra are computed from: the ``acc`` array and the ``time`` index (the
    sample rate; an index's ``values`` are a new array each time)."""
    time = data.xindexes["time"] if "time" in data.xindexes else data.variables["time"].values
    return data.variables["acc"].values, time


class ItemSpectra:
    """The items' PSD and SRS of one result Dataset, each computed once for its options.

    The PSD is kept per (segment duration, window, overlap), the SRS per (frequency grid, Q);
    :meth:`cargoride.results.Result.psd`, ``.grms()``, ``.srs()`` and ``.cargo_metrics()``
    share one. The spectra belong to the ``acc`` and ``time`` arrays they were computed from
    (:meth:`fits`); writing into those arrays in place is not noticed. :meth:`psd` and
    :meth:`srs` hand out the kept arrays (:func:`item_psd` and :func:`item_srs` copies).

    Parameters
    ----------
    data : a result Dataset (its ``acc`` and ``time``).

    Attributes
    ----------
    computed : how many spectra were computed rather than found kept, by kind ("psd", "srs").
    """

    def __init__(self, data: xr.Dataset) -> None:
        self._data = data
        self._sources = _sources(data)
        self._psd: dict[tuple[float, str, float], Psd] = {}
        self._srs: dict[tuple[bytes, float], ShockSpectrum] = {}
        self._basis: LinearBasis | None = None
        self.computed = {"psd": 0, "srs": 0}

    def fits(self, data: xr.Dataset) -> bool:
        """Are these the spectra of ``data``: its ``acc`` and ``time`` the very arrays they
        were computed from?

        Parameters
        ----------
        data : a result Dataset.

        Returns
        -------
        bool
            False once ``acc`` or ``time`` has been replaced (or ``data`` is another run's,
            or a copy).
        """
        variables = data.variables
        if "acc" not in variables or "time" not in variables:
            return False
        return all(a is b for a, b in zip(_sources(data), self._sources, strict=True))

    def psd(self, options: CargoOptions) -> Psd:
        """The items' Welch PSD (:func:`~cargoride.cargo.spectra.acceleration_psd`: the rigid
        pallet's three motions span every item's x, y and z, so three records are
        transformed).

        Parameters
        ----------
        options : its segment duration, window and overlap.

        Returns
        -------
        Psd
            In g^2/Hz over (cargo_item, axis, frequency).
        """
        key = (float(options.segment_duration), options.window, float(options.overlap))
        if key not in self._psd:
            acc, fs = _acceleration(self._data)
            self._psd[key] = acceleration_psd(
                acc, fs, segment_duration=options.segment_duration, window=options.window,
                overlap=options.overlap, basis=self.basis(),
            )  # fmt: skip
            self.computed["psd"] += 1
        return self._psd[key]

    def srs(self, frequency: np.ndarray | None, q: float) -> ShockSpectrum:
        """The items' shock response spectra in g
        (:func:`~cargoride.cargo.shock.shock_response_spectrum_by_scaling`).

        Parameters
        ----------
        frequency : natural frequencies; 1-200 Hz on a 1/12-octave grid if None. [Hz]
        q : Q = 1 / (2 zeta).

        Returns
        -------
        ShockSpectrum
            Over (cargo_item, axis, frequency). [g]
        """
        fn = octave_grid() if frequency is None else check_frequencies("frequency", frequency)
        key = (fn.reshape(-1).tobytes(), float(q))
        if key not in self._srs:
            acc, fs = _acceleration(self._data)
            self._srs[key] = shock_response_spectrum_by_scaling(
                acc / GRAVITY, fs, fn, q=q, basis=self.basis()
            )
            self.computed["srs"] += 1
        return self._srs[key]

    def basis(self) -> LinearBasis:
        """The :func:`~cargoride.cargo.linear.linear_basis` of the items' records in g, found
        once for the PSD and the SRS (the pallet's three motions for a rigid pallet).

        Returns
        -------
        LinearBasis
            Of ``acc`` / g flattened to (cargo_item x axis, time).
        """
        if self._basis is None:
            acc = _acceleration(self._data)[0]
            self._basis = linear_basis(in_g(acc).reshape(-1, acc.shape[-1]))
        return self._basis


def _spectra(data: xr.Dataset, spectra: ItemSpectra | None) -> ItemSpectra:
    """``spectra`` if they are those of ``data`` (a Result's), else new ones (computed on
    demand)."""
    return spectra if spectra is not None and spectra.fits(data) else ItemSpectra(data)


def item_psd(
    data: xr.Dataset, options: CargoOptions | None = None, spectra: ItemSpectra | None = None
) -> xr.Dataset:
    """One-sided acceleration PSD of every item and axis by Welch's method.

    Parameters
    ----------
    data : a result Dataset.
    options : segment length, window and overlap (:class:`CargoOptions`).
    spectra : the spectra of ``data`` kept so far (a Result's); computed here if None.

    Returns
    -------
    Dataset with ``psd(cargo_item, axis, frequency)`` [g^2/Hz]; its attrs give the frequency
    ``resolution`` [Hz] and the number of ``averages``.
    """
    options = options or CargoOptions()
    kept = _spectra(data, spectra)
    psd = kept.psd(options)
    return _labelled(
        data,
        {"psd": ((CARGO_ITEM, ITEM_AXIS, "frequency"), psd.density,
                 {"units": "g^2/Hz", "long_name": "acceleration PSD at the item"})},
        psd.frequency,
        {"resolution": psd.resolution, "averages": psd.averages,
         "segment_duration": options.segment_duration, "window": options.window,
         "overlap": options.overlap},
    )  # fmt: skip


def item_grms(
    data: xr.Dataset, options: CargoOptions | None = None, spectra: ItemSpectra | None = None
) -> xr.DataArray:
    """Grms of every item and axis over ``options.band`` from :func:`item_psd`.

    Parameters
    ----------
    data : a result Dataset.
    options : the band and the PSD's segment length, window and overlap.
    spectra : the spectra of ``data`` kept so far (a Result's); computed here if None.

    Returns
    -------
    DataArray ``grms(cargo_item, axis)``. [g]
    """
    options = options or CargoOptions()
    kept = _spectra(data, spectra)
    value = grms(kept.psd(options), options.band)
    low, high = options.band
    attrs = {"units": "g", "long_name": f"Grms {low:g}-{high:g} Hz at the item"}
    return _labelled(data, {"grms": ((CARGO_ITEM, ITEM_AXIS), np.asarray(value), attrs)})["grms"]


def item_srs(
    data: xr.Dataset,
    frequency: np.ndarray | None = None,
    q: float = DEFAULT_Q,
    spectra: ItemSpectra | None = None,
) -> xr.Dataset:
    """Shock response spectra (maximax, primary, residual) of every item and axis.

    Parameters
    ----------
    data : a result Dataset.
    frequency : natural frequencies; 1-200 Hz on a 1/12-octave grid if None. [Hz]
    q : Q = 1 / (2 zeta).
    spectra : the spectra of ``data`` kept so far (a Result's); computed here if None.

    Returns
    -------
    Dataset with ``maximax``, ``primary`` and ``residual`` over (cargo_item, axis, frequency)
    [g]; attrs ``q`` and the free-vibration ``tail_duration`` [s].
    """
    kept = _spectra(data, spectra)
    srs = kept.srs(frequency, q)
    dims = (CARGO_ITEM, ITEM_AXIS, "frequency")
    return _labelled(
        data,
        {name: (dims, getattr(srs, name), {"units": "g", "long_name": f"{name} SRS at the item"})
         for name in ("maximax", "primary", "residual")},
        srs.frequency,
        {"q": srs.q, "tail_duration": srs.tail_duration},
    )  # fmt: skip


def item_fds(
    data: xr.Dataset,
    frequency: np.ndarray | None = None,
    b: float = DEFAULT_B,
    q: float = DEFAULT_Q,
) -> xr.Dataset:
    """Fatigue damage and extreme response spectra (Lalanne) of every item and axis.

    Parameters
    ----------
    data : a result Dataset.
    frequency : natural frequencies; 1-200 Hz on a 1/12-octave grid if None. [Hz]
    b : S-N exponent.
    q : Q = 1 / (2 zeta).

    Returns
    -------
    Dataset with ``fds`` [1] (Miner damage, unit stress per displacement and S-N constant) and
    ``ers`` [g] over (cargo_item, axis, frequency); attrs ``b``, ``q``, ``duration`` [s].
    """
    acc, fs = _acceleration(data)
    fn = octave_grid() if frequency is None else np.asarray(frequency, dtype=float)
    spectra = fatigue_spectra_from_time(acc, fs, fn, b=b, q=q)
    dims = (CARGO_ITEM, ITEM_AXIS, "frequency")
    return xr.Dataset(
        {"fds": (dims, spectra.fds, {"units": "1", "long_name": "fatigue damage spectrum"}),
         "ers": (dims, spectra.ers, {"units": "g", "long_name": "extreme response spectrum"})},
        coords=_coords(data, spectra.frequency),
        attrs={"b": spectra.b, "q": spectra.q, "duration": spectra.duration},
    )  # fmt: skip


def _item_values(data: xr.Dataset, *fields: str) -> list[np.ndarray]:
    """:class:`~cargoride.vehicle.parameters.CargoItem` fields of every item of ``data``, from
    the run's configuration summary (attrs ``configuration``); NaN where not given."""
    cargo = json.loads(data.attrs.get("configuration", "{}")).get("cargo", [])
    names = [str(name) for name in data.variables[CARGO_ITEM].values]
    out = []
    for field in fields:
        given = {item["name"]: item.get(field) for item in cargo}
        values = [given.get(name) for name in names]
        out.append(np.array([math.nan if v is None else float(v) for v in values], dtype=float))
    return out


def cargo_metrics(
    data: xr.Dataset, options: CargoOptions | None = None, spectra: ItemSpectra | None = None
) -> xr.Dataset:
    """Per item and axis: peak g, Grms, SRS peak; fragility margin and verdict; profile margin.

    Parameters
    ----------
    data : a result Dataset (its ``acc``; the items' ``fragility``, ``cushion_frequency`` and
        ``cushion_damping`` from its ``configuration`` attribute).
    options : band, PSD and SRS settings and the test profile (:class:`CargoOptions`).
    spectra : the spectra of ``data`` kept so far (a Result's); computed here if None.

    Returns
    -------
    Dataset over (cargo_item, axis) with ``peak_g`` [g] (max |acc| / g), ``grms`` [g],
    ``srs_peak`` [g] (the largest maximax SRS value, 1-200 Hz); if an item has a cushion
    ``product_peak_g`` [g] (the product on its cushion, NaN for items without); if an item has
    a fragility ``fragility_margin`` [g] (fragility less the product's peak, the item's own if
    it has no cushion; negative: exceeded) and ``fragility_verdict`` ("exceeded", "within", or
    "" for items without); with a profile ``profile_margin`` [dB] (the worst one-third-octave
    band margin of the item's PSD below the profile axis, negative: the trip is more severe
    than the test there; NaN on an axis the profile does not cover; attrs name the profile).
    """
    options = options or CargoOptions()
    acc, fs = _acceleration(data)
    dims = (CARGO_ITEM, ITEM_AXIS)
    peak = np.max(np.abs(acc), axis=-1) / GRAVITY
    kept = _spectra(data, spectra)
    psd = kept.psd(options)
    low, high = options.band
    srs = kept.srs(None, options.q)
    variables: dict[str, Any] = {
        "peak_g": (dims, peak, {"units": "g", "long_name": "peak acceleration at the item"}),
        "grms": (dims, grms(psd, options.band),
                 {"units": "g", "long_name": f"Grms {low:g}-{high:g} Hz at the item"}),
        "srs_peak": (dims, srs.maximax.max(axis=-1),
                     {"units": "g", "long_name": f"largest maximax SRS value, Q = {srs.q:g}"}),
    }  # fmt: skip
    felt = peak
    frequency, damping, fragility = _item_values(
        data, "cushion_frequency", "cushion_damping", "fragility"
    )
    cushioned = np.isfinite(frequency)
    if cushioned.any():
        product = np.full_like(peak, np.nan)
        for i in np.flatnonzero(cushioned):
            product[i] = cushion_response(acc[i], fs, Cushion(frequency[i], damping[i])).peak_g
        variables["product_peak_g"] = (
            dims, product, {"units": "g", "long_name": "peak acceleration of the cushioned product"}
        )  # fmt: skip
        felt = np.where(cushioned[:, None], product, peak)
    if np.isfinite(fragility).any():
        margin = fragility[:, None] - felt
        verdict = np.where(np.isnan(margin), "", np.where(margin < 0, "exceeded", "within"))
        variables["fragility_margin"] = (
            dims, margin, {"units": "g", "long_name": "fragility less the product's peak"}
        )  # fmt: skip
        variables["fragility_verdict"] = (
            dims, verdict.astype(object), {"long_name": "peak above the fragility?"}
        )  # fmt: skip
    profile = options.profile_model()
    attrs: dict[str, Any] = {"band": list(options.band), "resolution": psd.resolution}
    if profile is not None:
        worst = np.full_like(peak, np.nan)
        for k, axis in enumerate(AXES):
            if axis not in profile.axes and "envelope" not in profile.axes:
                continue  # e.g. ASTM D4169's truck profile is vertical only
            one = Psd(psd.frequency, psd.density[:, k], psd.resolution, psd.averages)
            worst[:, k] = band_margins(one, profile.for_axis(axis)).worst_db
        variables["profile_margin"] = (
            dims, worst, {"units": "dB", "long_name": f"worst band margin below {profile.name}"}
        )  # fmt: skip
        attrs["profile"] = profile.name
    return _labelled(data, variables, attrs=attrs)


def resolution_warning(resolution: float, model: VehicleModel) -> str | None:
    """A warning if a PSD's resolution is coarser than the first pallet mode, else None.

    Parameters
    ----------
    resolution : the PSD's bin spacing (:func:`item_psd`'s ``resolution``). [Hz]
    model : the assembled model; its lowest mode dominated by the pallet's heave, pitch or
        roll (dampers removed, :meth:`~cargoride.vehicle.assembly.VehicleModel.modes`).

    Returns
    -------
    The warning text, or None if the resolution resolves that mode.
    """
    modes = model.modes("removed")
    pallet = [f for f, c in zip(modes.frequencies, modes.dominant_coordinate(), strict=True)
              if c.endswith("_p")]  # fmt: skip
    if not pallet or resolution <= min(pallet):
        return None
    first = float(min(pallet))
    return (
        f"the PSD resolution {resolution:g} Hz is coarser than the first pallet mode "
        f"({first:.3g} Hz): give [cargo] segment_duration >= {1.0 / first:.3g} s and a run "
        f"long enough for several segments (duration >= {20.0 / first:.3g} s for 20 averages "
        "at half overlap)"
    )


def band_warning(band: tuple[float, float], sample_rate: float) -> str | None:
    """A warning if the Grms band reaches above the Nyquist frequency of the output samples
    (the PSD ends there, so the Grms covers less than its label says), else None.

    Parameters
    ----------
    band : (f_low, f_high) of the Grms ([cargo] band). [Hz]
    sample_rate : the run's output sample rate. [Hz]

    Returns
    -------
    The warning text, or None if the band lies below ``sample_rate / 2``.
    """
    low, high = band
    nyquist = sample_rate / 2.0
    if high <= nyquist:
        return None
    return (
        f"the Grms band {low:g}-{high:g} Hz reaches above half the sample rate "
        f"({nyquist:g} Hz): the PSD, the Grms and the profile margins stop at {nyquist:g} Hz; "
        f"give sample_rate >= {2.0 * high:g} Hz for the whole band"
    )


__all__ = [
    "CargoOptions",
    "ItemSpectra",
    "band_warning",
    "cargo_metrics",
    "item_fds",
    "item_grms",
    "item_psd",
    "item_srs",
    "resolution_warning",
]
