"""Metrics of a result: one registry (:data:`METRICS`) for single runs, batches and studies;
amplitude spectra (paper Figs. 7-10).

Each :class:`Metric` is defined once: its name, the result channel it reduces over time, the
statistic (peak ``max |x|`` and RMS ``sqrt(mean x^2)``, paper Tables 4 and 5; the largest
value; the first time a value is negative; a mean; an energy), units, long name,
description, the dimension it keeps (``cargo_item``, ``damper``, ``wheel`` or none) and where
the compiled metrics pass (:func:`cargoride.solver.kernel.accumulate_metrics`) keeps it.
Every metrics Dataset is built from this registry with the same names, dimensions and
attributes:
:meth:`cargoride.results.Result.metrics` (:func:`summary`), a batch's metrics
(:func:`cargoride.batch.simulate_batch`) and a study's (:mod:`cargoride.studies.runner`).
Flat names such as ``peak_acc_m5`` exist only in CSV columns and tables, made by
:func:`flatten`.

Adding a metric is one entry in :data:`METRICS`: a :class:`Metric` with a ``channel`` of the
result Dataset (or of :data:`DERIVED_CHANNELS`) and a ``statistic`` of :data:`STATISTICS` (add
the statistic there if it is new). Single runs, batches with time histories and studies then
give it; a metrics-only batch gives it once the compiled pass accumulates it (its ``slot``).
A metric without a slot (``slot=None``) needs the time histories: single runs and batches with
histories (any ``channels`` but ``"metrics"``) give it; a metrics-only batch and studies (whose
cases give the same metrics batched or one by one, :data:`COMPILED_METRICS`) leave it out.
The cargo items' ``grms_x`` .. ``grms_z`` (Grms over 1-200 Hz of ``acc`` along each axis, from
its Welch PSD) are such metrics: a spectrum needs the history. Their peak ``peak_g_x`` ..
``peak_g_z`` and broadband RMS ``rms_g_x`` .. ``rms_g_z`` (in g, over every output sample: all
frequencies from 0 Hz to the Nyquist frequency, so not the band-limited Grms) have slots, and so
are in metrics-only batches and studies. So are the coil power metrics (``mean_coil_power``
per damper, ``total_coil_power`` [W] and ``coil_energy`` [J], from ``I^2 R`` of the actual
current and each damper's ``coil_resistance``): the compiled pass holds the mean of ``I^2``.

>>> from cargoride.presets.paper import paper_configuration
>>> from cargoride.road import BumpRoad
>>> from cargoride.simulation import simulate
>>> m = simulate(paper_configuration("A"), BumpRoad(), 0.5, duration=4.0).metrics()
>>> f"{m['peak_z_p']:.3f} {m['peak_z_p'].attrs['units']}", m["peak_acc"].dims
('0.099 m', ('cargo_item',))
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

from cargoride.solver import metrics_layout as layout
from cargoride.vehicle.assembly import GRAVITY
from cargoride.vehicle.parameters import CORNERS

PALLET_CHANNELS = ("z_p", "theta_p", "phi_p")
CARGO_ITEM = "cargo_item"
"""The dimension of the cargo items (named so that it does not shadow ``DataArray.item``)."""
ITEM_AXIS = "axis"
"""The dimension of an item's acceleration axes (ISO 8855: x forward, y left, z up)."""
ITEM_AXES = ("x", "y", "z")
"""Labels of :data:`ITEM_AXIS`, the axes of :data:`cargoride.cargo.kinematics.AXES`."""
DIMENSION_ATTRS = {
    CARGO_ITEM: {"long_name": "cargo item"},
    ITEM_AXIS: {"long_name": "axis (ISO 8855: x longitudinal, y lateral, z vertical)"},
    "damper": {"long_name": "damper corner (front/rear, side)"},
    "wheel": {"long_name": "wheel corner (front/rear, side)"},
}
"""CF attributes of the coordinates a metric keeps."""


def peak(signal: np.ndarray) -> float:
    """max |x|."""
    x = np.asarray(signal, dtype=float)
    return float(np.max(np.abs(x))) if x.size else float("nan")


def rms(signal: np.ndarray) -> float:
    """sqrt(mean(x^2)) over equally spaced samples."""
    x = np.asarray(signal, dtype=float)
    return float(np.sqrt(np.mean(x**2))) if x.size else float("nan")


def largest(signal: np.ndarray) -> float:
    """max x."""
    x = np.asarray(signal, dtype=float)
    return float(np.max(x)) if x.size else float("nan")


def peak_g(signal: np.ndarray) -> float:
    """max |x| / g of an acceleration in m/s^2 (g = 9.80665 m/s^2). [g]"""
    return peak(signal) / GRAVITY


def rms_g(signal: np.ndarray) -> float:
    """sqrt(mean(x^2)) / g of an acceleration in m/s^2 over equally spaced samples: the
    broadband RMS (every frequency the samples hold, the mean included). [g]"""
    return rms(signal) / GRAVITY


def mean(signal: np.ndarray) -> float:
    """The mean of every sample."""
    x = np.asarray(signal, dtype=float)
    return float(np.mean(x)) if x.size else float("nan")


def total_mean(signal: np.ndarray) -> float:
    """The sum over the channel's elements of their means over time (time the first axis):
    the mean of their total."""
    x = np.asarray(signal, dtype=float)
    return float(np.sum(np.mean(x, axis=0))) if x.size else float("nan")


STATISTICS: dict[str, Callable[[np.ndarray], float]] = {
    "peak": peak,
    "rms": rms,
    "max": largest,
    "peak_g": peak_g,
    "rms_g": rms_g,
    "mean": mean,
    "total mean": total_mean,
}
"""Statistics of a sampled signal (every sample of the array, any shape)."""
IN_G = ("peak_g", "rms_g")
"""The statistics in g of an acceleration whose compiled slot holds the value in m/s^2 (a
metrics-only batch divides it by g = 9.80665 m/s^2, as :func:`peak_g` and :func:`rms_g` do)."""
FIRST_NEGATIVE = "first negative"
"""The statistic "first time the channel is negative" (NaN if never). [s]"""
GRMS = "grms"
"""The statistic Grms over :data:`cargoride.cargo.spectra.DEFAULT_BAND` (1-200 Hz) of the
Welch PSD with the default 2 s segments (:func:`grms_of`). [g]"""
ENERGY = "energy"
"""The statistic "time integral of a power" over the run: its :func:`total_mean` times the
run's duration (last minus first output time). [J]"""
COIL_POWER = "coil_power"
"""The channel of the coil power metrics; the compiled pass holds the mean of ``I^2`` (its
:data:`~cargoride.solver.metrics_layout.MEAN_FIXED` slots), which a metrics-only batch
multiplies by each damper's ``coil_resistance``."""
STEADY_STATE = "steady-state fit"
"""The statistic of the four-post metrics: a sine fitted over the last periods
(:func:`cargoride.studies.cases.steady_sine`)."""


def tyre_extension(data: xr.Dataset) -> np.ndarray:
    """Each tyre's extension from its static compression, ``z_wheel - h`` over (time, wheel). [m]"""
    wheels = np.stack([data.variables[f"z_{corner}"].values for corner in CORNERS], axis=1)
    return np.asarray(wheels - data.variables["road_height"].values)


def grms_of(
    acceleration: np.ndarray,
    time: np.ndarray,
    band: tuple[float, float] = (1.0, 200.0),
    segment_duration: float = 2.0,
) -> np.ndarray | float:
    """Grms over ``band`` [Hz] of accelerations [m/s^2] (time along the last axis, any leading
    shape) sampled at ``time`` [s]: the root of the Welch PSD's integral
    (:func:`cargoride.cargo.spectra.grms`); NaN for fewer than two samples. Records that are
    linear combinations of others share their transforms
    (:func:`cargoride.cargo.spectra.acceleration_psd`). [g]"""
    from cargoride.cargo.spectra import acceleration_psd, grms  # on first use

    x = np.asarray(acceleration, dtype=float)
    if time.size < 2:
        return np.full(x.shape[:-1], math.nan) if x.ndim > 1 else math.nan
    fs = 1.0 / float(time[1] - time[0])
    psd = acceleration_psd(x, fs, segment_duration=segment_duration)
    return grms(psd, band)


def _axis_channel(axis: str) -> Callable[[xr.Dataset], np.ndarray]:
    index = ITEM_AXES.index(axis)  # acc is over (cargo_item, axis, time)

    def channel(data: xr.Dataset) -> np.ndarray:
        return np.asarray(data.variables["acc"].values[:, index, :].T)

    channel.__doc__ = f"Each item's acceleration along {axis} over (time, cargo_item). [m/s^2]"
    return channel


ITEM_AXIS_CHANNELS = tuple(f"acc_{axis}" for axis in ITEM_AXES)
"""The derived channels of ``acc`` along x, y, z (over time and cargo item)."""
DERIVED_CHANNELS: dict[str, tuple[Callable[[xr.Dataset], np.ndarray], tuple[str, ...]]] = {
    "tyre_extension": (tyre_extension, ("time", "wheel")),
    **{
        channel: (_axis_channel(axis), ("time", CARGO_ITEM))
        for channel, axis in zip(ITEM_AXIS_CHANNELS, ITEM_AXES, strict=True)
    },
}
"""Channels computed from a result Dataset's variables: (function, dimensions)."""
DERIVED_SOURCES: dict[str, tuple[str, ...]] = {
    "tyre_extension": (*(f"z_{corner}" for corner in CORNERS), "road_height"),
    **dict.fromkeys(ITEM_AXIS_CHANNELS, ("acc",)),
}
"""The result Dataset's variables each derived channel is computed from."""


def source_variables(metrics: Iterable[Metric]) -> set[str]:
    """The result Dataset's variables that ``metrics`` reduce (a derived channel's sources).

    Parameters
    ----------
    metrics : entries of :data:`METRICS`.

    Returns
    -------
    set of str
        Variable names of :func:`cargoride.results.build_dataset`.
    """
    return {name for m in metrics for name in DERIVED_SOURCES.get(m.channel, (m.channel,))}


@dataclass(frozen=True)
class Metric:
    """One metric of a run.

    Parameters
    ----------
    name : variable name in every metrics Dataset.
    channel : the result Dataset's variable (or :data:`DERIVED_CHANNELS` entry) it reduces.
    statistic : a key of :data:`STATISTICS`, :data:`FIRST_NEGATIVE`, :data:`ENERGY` or
        :data:`STEADY_STATE`.
    units : units of the value (UDUNITS).
    long_name : a short label (CF ``long_name``).
    description : what it is, one sentence.
    keeps : the dimension it keeps (``cargo_item``, ``damper``, ``wheel``) or ``None`` (one
        value over every sample and every channel element).
    slot : where the compiled metrics pass keeps it (``layout.M_*``; for ``cargo_item``
        metrics the offset in each item's block of ``layout.ITEM_SLOTS``: peak and sum of
        squares along x, y, z); ``None`` if it does not.
    """

    name: str
    channel: str
    statistic: str
    units: str
    long_name: str
    description: str
    keeps: str | None = None
    slot: int | None = None

    @property
    def attrs(self) -> dict[str, str]:
        """CF attributes of the metric's variable."""
        return {"units": self.units, "long_name": self.long_name, "description": self.description}


_PALLET = {"z_p": ("pallet heave", "m"), "theta_p": ("pallet pitch", "rad"),
           "phi_p": ("pallet roll", "rad")}  # fmt: skip
_AXIS_NAMES = ("longitudinal", "lateral", "vertical")
_Z = ITEM_AXES.index("z")
METRICS: dict[str, Metric] = {
    m.name: m
    for m in (
        *(
            Metric(f"{stat}_{channel}", channel, stat, units, f"{label} {name}",
                   f"{label} {name} over the run (paper Tables 4 and 5)", slot=2 * c + k)
            for c, (channel, (name, units)) in enumerate(_PALLET.items())
            for k, (stat, label) in enumerate((("peak", "peak"), ("rms", "RMS")))
        ),  # fmt: skip
        Metric("peak_acc", "item_acceleration", "peak", "m/s^2",
               "peak vertical acceleration at the item",
               "peak |vertical acceleration| of the pallet at each cargo item's plan position",
               CARGO_ITEM, 2 * _Z),
        Metric("rms_acc", "item_acceleration", "rms", "m/s^2",
               "RMS vertical acceleration at the item",
               "RMS vertical acceleration of the pallet at each cargo item's plan position",
               CARGO_ITEM, 2 * _Z + 1),
        *(
            Metric(f"peak_g_{axis}", f"acc_{axis}", "peak_g", "g",
                   f"peak {name} acceleration of the item in g",
                   f"peak |{name} acceleration| at each cargo item's box centre (acc, axis "
                   f"{axis}) over g = 9.80665 m/s^2", CARGO_ITEM, 2 * a)
            for a, (axis, name) in enumerate(zip(ITEM_AXES, _AXIS_NAMES, strict=True))
        ),
        *(
            Metric(f"rms_g_{axis}", f"acc_{axis}", "rms_g", "g",
                   f"broadband RMS {name} acceleration of the item in g",
                   f"RMS over every output sample (0 Hz to the Nyquist frequency, not the "
                   f"1-200 Hz Grms) of each cargo item's {name} acceleration (acc, axis {axis}) "
                   "over g = 9.80665 m/s^2", CARGO_ITEM, 2 * a + 1)
            for a, (axis, name) in enumerate(zip(ITEM_AXES, _AXIS_NAMES, strict=True))
        ),
        *(
            Metric(f"grms_{axis}", f"acc_{axis}", GRMS, "g",
                   f"Grms of the item's {name} acceleration",
                   f"RMS in g of each cargo item's {name} acceleration (acc, axis {axis}) over "
                   "1-200 Hz, from its Welch PSD with 2 s segments", CARGO_ITEM)
            for axis, name in zip(ITEM_AXES, _AXIS_NAMES, strict=True)
        ),
        Metric("peak_damper_stroke", "damper_stroke", "peak", "m", "peak damper stroke",
               "peak |extension from static| over the four dampers", slot=layout.M_PEAK_STROKE),
        Metric("peak_damper_force", "damper_force", "peak", "N", "peak damper force",
               "peak |force| over the four dampers", slot=layout.M_PEAK_FORCE),
        Metric("peak_stroke", "damper_stroke", "peak", "m", "peak stroke of each damper",
               "peak |extension from static| of each damper", "damper", layout.M_DAMPER_STROKE),
        Metric("peak_tyre_extension", "tyre_extension", "max", "m",
               "largest tyre extension from static compression",
               "largest z_wheel - h of each tyre (positive: the tyre unloads)", "wheel",
               layout.M_TYRE_EXTENSION),
        Metric("lift_off_time", "tyre_force", FIRST_NEGATIVE, "s",
               "first time of a tensile tyre force",
               "first output time at which the linear tyre force would be tensile (the wheel "
               "leaves the road); NaN if never", "wheel", layout.M_LIFT_OFF),
        Metric("mean_coil_power", COIL_POWER, "mean", "W", "mean coil power of each damper",
               "mean over the run of I^2 R, I each damper's actual coil current (damper_current, "
               "after the slew limit and the coil's lag) and R its coil_resistance; NaN when "
               "the damper has no coil resistance (not known, or a voltage-driven damper)",
               "damper", layout.M_CURRENT_SQUARES),
        Metric("total_coil_power", COIL_POWER, "total mean", "W", "mean coil power in total",
               "the four dampers' mean coil power I^2 R summed; NaN when a damper has no coil "
               "resistance", slot=layout.M_CURRENT_SQUARES),
        Metric("coil_energy", COIL_POWER, ENERGY, "J", "coil energy over the run",
               "total_coil_power times the run's duration (last minus first output time): the "
               "energy the four coils dissipate", slot=layout.M_CURRENT_SQUARES),
        Metric("heave_amplitude", "z_p", STEADY_STATE, "m", "steady-state heave amplitude",
               "amplitude of the sine fitted to the pallet heave over the last periods "
               "(four-post rig)"),
        Metric("heave_phase", "z_p", STEADY_STATE, "rad", "steady-state heave phase",
               "phase of the fitted pallet-heave sine against sin(w t) (four-post rig)"),
        Metric("transmissibility", "z_p", STEADY_STATE, "1", "heave transmissibility",
               "steady-state pallet-heave amplitude over the rig's input amplitude"),
        Metric("steady_change", "z_p", STEADY_STATE, "1", "relative change of the amplitude",
               "relative change of the fitted amplitude from the window before the last; "
               "small when the transient has died out"),
    )
}  # fmt: skip
"""Every metric, by name, in the order of every metrics Dataset."""
RUN_METRICS = tuple(m for m in METRICS.values() if m.statistic != STEADY_STATE)
"""The metrics of every run (all but the four-post rig's steady-state fit)."""
HISTORY_METRICS = tuple(m for m in RUN_METRICS if m.slot is None)
"""The run metrics the compiled pass does not accumulate: computed from the time histories."""
ITEM_AXIS_METRICS = tuple(m for m in RUN_METRICS if m.channel in DERIVED_CHANNELS and
                          m.channel.startswith("acc_"))  # fmt: skip
"""The run metrics of the items' accelerations along x, y, z (``acc``), in g."""
COIL_POWER_METRICS = tuple(m for m in RUN_METRICS if m.channel == COIL_POWER)
"""The coil power metrics (per damper and in total [W], energy [J])."""
COMPILED_METRICS = tuple(m for m in RUN_METRICS if m.slot is not None)
"""The run metrics the compiled pass accumulates: a study's metrics, whether its cases run
batched (metrics only) or one by one."""


def _channel(data: xr.Dataset, name: str) -> tuple[np.ndarray, tuple[str, ...]]:
    if name in DERIVED_CHANNELS:
        function, dims = DERIVED_CHANNELS[name]
        return function(data), dims
    variable = data.variables[name]  # not data[name]: a DataArray with every coordinate
    return variable.values, tuple(str(d) for d in variable.dims)


def _reduce(metric: Metric, values: np.ndarray, time: np.ndarray) -> float:
    if metric.statistic == FIRST_NEGATIVE:
        negative = values < 0
        return float(time[np.argmax(negative)]) if negative.any() else math.nan
    if metric.statistic == ENERGY:
        return total_mean(values) * float(time[-1] - time[0]) if time.size else math.nan
    return STATISTICS[metric.statistic](values)


def summary(
    data: xr.Dataset, metrics: Iterable[Metric] = RUN_METRICS, item_grms: np.ndarray | None = None
) -> xr.Dataset:
    """The ``metrics`` (every one of :data:`RUN_METRICS` by default) of one result Dataset
    (:mod:`cargoride.results`).

    Parameters
    ----------
    data : a result Dataset.
    metrics : the metrics to compute.
    item_grms : (cargo_item, axis) each item's Grms as :func:`grms_of` gives it from ``acc``
        (a Result's kept PSD, :meth:`cargoride.results.Result.metrics`); computed if None. [g]

    Returns
    -------
    xarray.Dataset
        One variable per metric, with its units.
    """
    time = data["time"].values
    variables: dict[str, Any] = {}
    metrics = tuple(metrics)
    channels: dict[str, tuple[np.ndarray, tuple[str, ...]]] = {}  # each channel read once
    columns: dict[tuple[str, str], np.ndarray] = {}  # and split along a kept dimension once
    for metric in metrics:
        if metric.statistic == GRMS and metric.channel in ITEM_AXIS_CHANNELS and metric.keeps:
            if item_grms is None:
                item_grms = np.asarray(grms_of(data["acc"].values, time))
            column = ITEM_AXIS_CHANNELS.index(metric.channel)
            variables[metric.name] = (metric.keeps, item_grms[..., column], metric.attrs)
            continue
        if metric.channel not in channels:
            channels[metric.channel] = _channel(data, metric.channel)
        values, dims = channels[metric.channel]
        if metric.statistic == GRMS:  # one Welch call for every column (time last)
            along = np.moveaxis(values, dims.index("time"), -1)
            value = grms_of(along if metric.keeps else along.reshape(-1), time)
            variables[metric.name] = (metric.keeps or (), value, metric.attrs)
        elif metric.keeps is None:
            variables[metric.name] = ((), _reduce(metric, values, time), metric.attrs)
        else:
            key = (metric.channel, metric.keeps)
            if key not in columns:  # column j contiguous, as np.take(values, j, axis) gives it
                columns[key] = np.ascontiguousarray(
                    np.moveaxis(values, dims.index(metric.keeps), 0)
                )
            reduced = [_reduce(metric, column, time) for column in columns[key]]
            variables[metric.name] = (metric.keeps, np.array(reduced), metric.attrs)
    coords = {dim: data[dim] for dim in {m.keeps for m in metrics if m.keeps} if dim in data.coords}
    return xr.Dataset(variables, coords=coords)


def record(metrics: xr.Dataset) -> dict[str, Any]:
    """One case's metrics as JSON-ready values: a number, or ``{label: number}`` over the
    metric's kept dimension (``NaN`` values left out: a cargo item the case does not have, a
    tyre that never lifts off). The inverse is :func:`from_records`."""
    out: dict[str, Any] = {}
    for name, variable in metrics.data_vars.items():
        if variable.ndim == 0:
            out[str(name)] = float(variable)
        else:
            labels = variable[variable.dims[0]].values
            out[str(name)] = {
                str(label): float(value)
                for label, value in zip(labels, variable.values, strict=True)
                if not math.isnan(value)
            }
    return out


def from_records(
    records: Iterable[Mapping[str, Any] | None], dims: tuple[str, ...], shape: tuple[int, ...]
) -> xr.Dataset:
    """The metrics over ``dims`` (of ``shape``) from one :func:`record` per grid point in C
    order (``None``: not run, NaN). A metric's kept dimension comes last; its labels are the
    union over the records and metrics in order of appearance."""
    rows = [r or {} for r in records]
    names = [name for name in METRICS if any(name in r for r in rows)]
    names += [n for r in rows for n in r if n not in METRICS and n not in names]
    labels: dict[str, list[str]] = {}
    for name in names:
        metric = METRICS.get(name)
        if metric is not None and metric.keeps is not None:
            seen = labels.setdefault(metric.keeps, [])
            for r in rows:
                seen += [label for label in r.get(name) or {} if label not in seen]
    data = xr.Dataset(
        coords={dim: (dim, values, DIMENSION_ATTRS[dim]) for dim, values in labels.items()}
    )
    for name in names:
        metric = METRICS.get(name)
        attrs = metric.attrs if metric else {"long_name": name.replace("_", " ")}
        values = [r.get(name) for r in rows]
        if metric is None or metric.keeps is None:
            flat = np.array([math.nan if v is None else v for v in values], dtype=float)
            data[name] = (dims, flat.reshape(shape), attrs)
            continue
        kept = labels[metric.keeps]
        grid = np.array([[(v or {}).get(label, math.nan) for label in kept] for v in values])
        data[name] = ((*dims, metric.keeps), grid.reshape((*shape, len(kept))), attrs)
    return data


def flatten(metrics: xr.Dataset) -> xr.Dataset:
    """``metrics`` with every variable over a kept dimension split into one variable per label,
    ``peak_acc`` over ``cargo_item`` into ``peak_acc_m5``, ...: the one place flat names are
    made (CSV columns, tables)."""
    variables: dict[str, xr.DataArray] = {}
    for name, variable in metrics.data_vars.items():
        metric = METRICS.get(str(name))
        if metric is None or metric.keeps is None or metric.keeps not in variable.dims:
            variables[str(name)] = variable
            continue
        for label in variable[metric.keeps].values:
            part = variable.sel({metric.keeps: label}, drop=True)
            part.attrs = {**variable.attrs, "long_name": f"{variable.attrs['long_name']} {label}"}
            variables[f"{name}_{label}"] = part
    return xr.Dataset(variables, attrs=metrics.attrs)


def amplitude_spectrum(signal: np.ndarray, sample_rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Single-sided amplitude spectrum: a sinusoid of amplitude a gives a peak of a.

    Returns ``(frequency [Hz], amplitude [units of the signal])``. The mean is kept (bin 0).
    """
    x = np.asarray(signal, dtype=float)
    n = x.size
    spectrum = np.abs(np.fft.rfft(x)) / n
    spectrum[1:] *= 2.0
    if n % 2 == 0:
        spectrum[-1] /= 2.0
    return np.fft.rfftfreq(n, 1.0 / sample_rate), spectrum


__all__ = [
    "CARGO_ITEM",
    "COIL_POWER",
    "COIL_POWER_METRICS",
    "COMPILED_METRICS",
    "ENERGY",
    "HISTORY_METRICS",
    "IN_G",
    "ITEM_AXES",
    "ITEM_AXIS_METRICS",
    "ITEM_AXIS",
    "METRICS",
    "RUN_METRICS",
    "STATISTICS",
    "Metric",
    "amplitude_spectrum",
    "flatten",
    "from_records",
    "grms_of",
    "mean",
    "peak",
    "peak_g",
    "record",
    "rms",
    "rms_g",
    "source_variables",
    "summary",
    "total_mean",
]
