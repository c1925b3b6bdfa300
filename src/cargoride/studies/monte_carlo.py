"""Monte Carlo over road seeds: the metrics of many realisations of one random road, and their
mean, spread and percentiles.

:func:`seed_statistics` reduces any metrics Dataset (a batch's, a study's) over one dimension
into a ``statistic`` dimension: ``mean``, ``std`` (sample standard deviation, ``ddof = 1``),
``sem`` (standard error of the mean, ``std / sqrt(n)``) and the percentiles asked for (``p5``,
``p50``, ``p95`` by default; linear interpolation between order statistics, numpy's default).
:func:`road_seed_monte_carlo` runs the seeds as one metrics-only batch
(:func:`cargoride.batch.simulate_batch`, ``channels="metrics"``), whose metrics include every
cargo item's peak and broadband RMS in g along x, y, z (``peak_g_*``, ``rms_g_*``).
:func:`road_seed_psd_monte_carlo` gives the statistics over the seeds of each item's Welch PSD
per frequency and of its band Grms per axis (the settings of
:class:`~cargoride.item_metrics.CargoOptions`): a metrics-only batch a chunk of seeds at a time
that keeps the generalised accelerations, the real cross-spectral matrix of the pallet's
heave, pitch and roll accelerations per seed, and each item's PSD and band power as quadratic
forms in it (:mod:`cargoride.cargo.cross_spectra`, the weights of
:func:`cargoride.cargo.kinematics.axis_rows`): no record of an item, no Dataset per seed.

>>> from cargoride.presets.paper import paper_configuration
>>> from cargoride.road import ISO8608Road
>>> mc = road_seed_monte_carlo(paper_configuration("A", "layout"), ISO8608Road(), range(4),
...                            0.5, duration=2.0, sample_rate=200.0, workers=1)
>>> mc.statistics["rms_g_z"].dims, mc.statistics["statistic"].values.tolist()
(('statistic', 'cargo_item'), ['mean', 'std', 'sem', 'p5', 'p50', 'p95'])
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Hashable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

from cargoride.batch import Configuration, simulate_batch
from cargoride.cargo.cross_spectra import combination_grms, combination_psd, real_cross_spectra
from cargoride.cargo.kinematics import axis_rows
from cargoride.cargo.spectra import random_road_duration
from cargoride.errors import InputError, check_positive
from cargoride.item_metrics import FREQUENCY_ATTRS, CargoOptions
from cargoride.metrics import CARGO_ITEM, DIMENSION_ATTRS, ITEM_AXES, ITEM_AXIS
from cargoride.results import CARGO_ITEM_ATTRS
from cargoride.road import ISO8608Road
from cargoride.solver.case import Current, check_truck, output_times
from cargoride.vehicle.assembly import VehicleModel, build_model

DEFAULT_PERCENTILES = (5.0, 50.0, 95.0)
"""The percentiles :func:`seed_statistics` gives by default. [%]"""
STATISTIC = "statistic"
"""The dimension of :func:`seed_statistics`' output."""


def percentile_label(q: float) -> str:
    """The ``statistic`` label of a percentile.

    Parameters
    ----------
    q : the percentile. [%]

    Returns
    -------
    str
        ``p5``, ``p50``, ``p97.5``, ...
    """
    return f"p{q:g}"


def nan_quantiles(values: np.ndarray, quantiles: Sequence[float]) -> np.ndarray:
    """Quantiles of each row of ``values`` over its last axis, NaN left out.

    The 'linear' method of :func:`numpy.nanquantile` (Hyndman & Fan 1996, definition 7): in
    the ``n`` sorted values that are not NaN, the virtual index ``(n - 1) q`` and the same
    interpolation ``a + (b - a) g`` (``b - (b - a)(1 - g)`` for ``g >= 0.5``) between its
    neighbours; NaN where a row has no value. Vectorised over the rows, where
    :func:`numpy.nanquantile` takes one row at a time.

    Parameters
    ----------
    values : (..., n) the samples, each row over the last axis.
    quantiles : the quantiles, each in [0, 1].

    Returns
    -------
    numpy.ndarray
        (len(quantiles), ...) the quantiles of each row.
    """
    ordered = np.sort(values, axis=-1)  # NaN sorts last
    count = np.count_nonzero(~np.isnan(ordered), axis=-1)
    last = np.maximum(count - 1, 0)[..., np.newaxis]
    out = np.empty((len(quantiles), *values.shape[:-1]))
    for k, q in enumerate(quantiles):
        virtual = (count - 1) * np.float64(q)
        below = np.clip(np.floor(virtual), 0.0, None).astype(np.intp)[..., np.newaxis]
        previous = np.minimum(below, last)
        a = np.take_along_axis(ordered, previous, axis=-1)[..., 0]
        b = np.take_along_axis(ordered, np.minimum(previous + 1, last), axis=-1)[..., 0]
        gamma = virtual - previous[..., 0]
        difference = b - a
        out[k] = np.where(gamma >= 0.5, b - difference * (1.0 - gamma), a + difference * gamma)
    out[:, count == 0] = np.nan
    return out


def seed_statistics(
    data: xr.Dataset, dim: str = "seed", percentiles: Iterable[float] = DEFAULT_PERCENTILES
) -> xr.Dataset:
    """Mean, standard deviation, standard error of the mean and percentiles over ``dim``.

    Parameters
    ----------
    data : metrics over ``dim`` (and any other dimensions); variables that are not numbers, or
        do not have ``dim``, are left out.
    dim : the dimension of the realisations (road seeds).
    percentiles : the percentiles to give, each in [0, 100]. [%]

    Returns
    -------
    xr.Dataset
        Each numeric variable over ``statistic`` (``mean``, ``std`` with ``ddof = 1``, ``sem``
        = std / sqrt(n), n the values that are not NaN, then ``p<q>``) and its other
        dimensions, with its attributes; the attribute ``realisations`` is the size of ``dim``.
    """
    qs = [float(q) for q in percentiles]
    bad = [q for q in qs if not 0.0 <= q <= 100.0]
    if bad:
        raise InputError("percentiles", bad[0], "percentiles from 0 to 100 [%]")
    if dim not in data.dims:
        raise InputError(
            "dim", dim, f"a dimension of the metrics: {', '.join(map(str, data.dims))}"
        )
    labels = ["mean", "std", "sem", *(percentile_label(q) for q in qs)]
    size = data.sizes[dim]
    variables = {  # Variables, not DataArrays: no coordinates attached per variable
        name: data.variables[name]
        for name in data.data_vars
        if dim in data.variables[name].dims and np.issubdtype(data.variables[name].dtype, np.number)
    }
    coordinates = {name: data.variables[name] for name in data.coords}
    # numpy sums a variable pairwise along its last axis and one row after another along any
    # other: the values whose dim is last (pairwise) and the others are stacked apart and each
    # block reduced the same way, so that every number equals numpy's for the variable alone
    blocks: dict[bool, list[np.ndarray]] = {True: [], False: []}
    places = []
    for variable in variables.values():
        values, axis = variable.values, variable.dims.index(dim)
        pairwise = math.prod(values.shape[axis + 1 :]) == 1
        start = sum(block.shape[1] for block in blocks[pairwise])
        blocks[pairwise].append(np.moveaxis(values, axis, 0).reshape(size, -1))
        places.append((pairwise, start, values.shape[:axis] + values.shape[axis + 1 :]))
    tables = {
        pairwise: _statistics(
            np.concatenate(group, axis=1).astype(float) if group else np.empty((size, 0)),
            pairwise,
            [q / 100.0 for q in qs],
        )
        for pairwise, group in blocks.items()
    }
    out: dict[str, tuple[tuple[str, ...], np.ndarray, dict[str, Any]]] = {}
    coords: dict[Hashable, xr.Variable] = {}
    for (name, variable), (pairwise, start, shape) in zip(variables.items(), places, strict=True):
        values = tables[pairwise][:, start : start + math.prod(shape)]
        kept = tuple(str(d) for d in variable.dims if d != dim)
        out[str(name)] = ((STATISTIC, *kept), values.reshape(-1, *shape), dict(variable.attrs))
        coords.update({k: c for k, c in coordinates.items() if set(c.dims) <= set(kept)})
    coords[STATISTIC] = xr.Variable(STATISTIC, labels)
    return xr.Dataset(out, coords=coords, attrs={"realisations": size})


def _statistics(values: np.ndarray, pairwise: bool, quantiles: list[float]) -> np.ndarray:
    """(mean, std, sem, quantiles..., columns) of the columns of ``values`` (n, columns),
    summed as numpy sums a contiguous axis (``pairwise``) or across rows."""
    values, axis = (np.ascontiguousarray(values.T), -1) if pairwise else (values, 0)
    with warnings.catch_warnings():  # all NaN (a tyre that never lifts off), one seed: NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(values, axis=axis)
        std = np.nanstd(values, axis=axis, ddof=1) if values.shape[axis] > 1 else mean * np.nan
        sem = std / np.sqrt(np.count_nonzero(~np.isnan(values), axis=axis))
    ranked = values if pairwise else values.T
    return np.concatenate([np.stack([mean, std, sem]), nan_quantiles(ranked, quantiles)])


@dataclass
class MonteCarloResult:
    """Per-seed metrics (``data``, over ``seed``) and their :func:`seed_statistics`."""

    data: xr.Dataset
    statistics: xr.Dataset


def road_seed_monte_carlo(
    configuration: Configuration,
    road: ISO8608Road,
    seeds: Iterable[int],
    current: Current = 0.0,
    *,
    duration: float = 10.0,
    sample_rate: float = 1000.0,
    workers: int | None = None,
    percentiles: Sequence[float] = DEFAULT_PERCENTILES,
) -> MonteCarloResult:
    """The metrics of ``road`` with each of ``seeds``, metrics only, and their statistics.

    Parameters
    ----------
    configuration : the truck (configuration or assembled model).
    road : the random road; its ``seed`` is replaced by each of ``seeds``.
    seeds : the road seeds (distinct whole numbers).
    current : damper current of every case. [A]
    duration : simulated time of each case. [s]
    sample_rate : output rate, over which peaks and RMS are taken. [Hz]
    workers : threads (:func:`~cargoride.batch.simulate_batch`); ``None``: every core.
    percentiles : the percentiles of :func:`seed_statistics`. [%]

    Returns
    -------
    MonteCarloResult
        ``data``: the batch's metrics over ``seed``; ``statistics``: their mean, spread and
        percentiles over the seeds.
    """
    seed_list = _seed_list(seeds)
    roads = [dataclasses.replace(road, seed=s) for s in seed_list]
    out = simulate_batch(
        configuration,
        roads,
        current,
        duration=duration,
        sample_rate=sample_rate,
        channels="metrics",
        workers=workers,
    )
    data = out.data.rename({"case": "seed"}).assign_coords(
        seed=("seed", seed_list, {"long_name": "road seed"})
    )
    data.attrs["monte_carlo"] = f"{len(seed_list)} road seeds"
    solver_variables = ["status", "steps", "rejected_steps", "rhs_calls", "fail_time", "samples"]
    stats = seed_statistics(data.drop_vars(solver_variables), "seed", percentiles)
    return MonteCarloResult(data, stats)


PSD_CHUNK = 16
"""Seeds :func:`road_seed_psd_monte_carlo` simulates at a time (their histories in memory)."""


def road_seed_psd_monte_carlo(
    configuration: Configuration,
    road: ISO8608Road,
    seeds: Iterable[int],
    current: Current = 0.0,
    *,
    duration: float | None = None,
    sample_rate: float = 1000.0,
    options: CargoOptions | None = None,
    skip: float = 0.0,
    workers: int | None = None,
    percentiles: Sequence[float] = DEFAULT_PERCENTILES,
    chunk: int = PSD_CHUNK,
) -> xr.Dataset:
    """Statistics over road seeds of each item's acceleration PSD per frequency and band Grms.

    Parameters
    ----------
    configuration : the truck (configuration or assembled model).
    road : the random road; its ``seed`` is replaced by each of ``seeds``.
    seeds : the road seeds (distinct whole numbers).
    current : damper current of every case. [A]
    duration : simulated time of each case; ``None``: ``random_road_duration`` of the Welch
        segment (20 disjoint segments and one more). [s]
    sample_rate : output rate, the PSD's sampling rate. [Hz]
    options : Welch segment, window, overlap and Grms band (:class:`CargoOptions`).
    skip : time cut from the start of each record before the PSD (the run starts at rest and
        the road fades in), in [0, duration). [s]
    workers : threads (:func:`~cargoride.batch.simulate_batch`); ``None``: every core.
    percentiles : the percentiles of :func:`seed_statistics`. [%]
    chunk : seeds simulated at a time: the generalised accelerations of ``chunk`` cases (80
        bytes a sample) are in memory at once, and the per-seed PSDs of all seeds (seeds x
        items x 3 x frequencies).

    Returns
    -------
    xr.Dataset
        ``psd(statistic, cargo_item, axis, frequency)`` [g^2/Hz] and
        ``grms(statistic, cargo_item, axis)`` [g]: their ``mean``, ``std``, ``sem`` and
        percentiles over the seeds (:func:`seed_statistics`); ``seed_grms(seed, cargo_item,
        axis)`` [g], the Grms of each seed, equal to :meth:`cargoride.results.Result.grms` of
        the same run when ``skip`` is 0. Attributes: ``realisations``, the PSD's
        ``resolution`` [Hz] and ``averages`` per seed, the Welch settings, ``band`` [Hz],
        ``duration``, ``skip`` [s] and ``sample_rate`` [Hz].
    """
    options = options or CargoOptions()
    seed_list = _seed_list(seeds)
    if not isinstance(chunk, int) or chunk < 1:
        raise InputError("chunk", chunk, "a whole number of seeds >= 1")
    if duration is None:
        duration = random_road_duration(options.segment_duration)
    check_positive("duration", duration)
    if not 0.0 <= skip < duration:
        raise InputError("skip", skip, f"a time in [0, {duration:g}) s (the duration)")
    check_truck(configuration)
    model = configuration if isinstance(configuration, VehicleModel) else build_model(configuration)
    rows = axis_rows(model)  # (items, 3, 10): each item's acceleration along x, y, z from q''
    basis = np.flatnonzero(np.any(rows != 0.0, axis=(0, 1)))  # the pallet's heave, pitch, roll
    weights = rows[..., basis]
    t_out = output_times(duration, sample_rate)
    first = int(np.searchsorted(t_out, skip, side="left"))
    psds, values = [], []
    for start in range(0, len(seed_list), chunk):
        roads = [dataclasses.replace(road, seed=s) for s in seed_list[start : start + chunk]]
        kept = simulate_batch(
            configuration,
            roads,
            current,
            duration=duration,
            sample_rate=sample_rate,
            channels="metrics",
            workers=workers,
            accelerations=True,
        ).accelerations
        assert kept is not None
        for one in kept.values[:, first:, basis]:  # each case's basis records (time, basis)
            cross = real_cross_spectra(
                one.T,
                sample_rate,
                segment_duration=options.segment_duration,
                window=options.window,
                overlap=options.overlap,
            )
            psd = combination_psd(cross, weights)
            psds.append(psd.density)
            values.append(combination_grms(cross, weights, options.band))
    coords = {
        CARGO_ITEM: (CARGO_ITEM, list(model.items), CARGO_ITEM_ATTRS),
        ITEM_AXIS: (ITEM_AXIS, list(ITEM_AXES), DIMENSION_ATTRS[ITEM_AXIS]),
    }
    seed = ("seed", seed_list, {"long_name": "road seed"})
    low, high = options.band
    grms_attrs = {"units": "g", "long_name": f"Grms {low:g}-{high:g} Hz at the item"}
    per_seed = xr.Dataset(
        {
            "psd": (
                ("seed", CARGO_ITEM, ITEM_AXIS, "frequency"),
                np.stack(psds),
                {"units": "g^2/Hz", "long_name": "acceleration PSD at the item"},
            ),
            "grms": (("seed", CARGO_ITEM, ITEM_AXIS), np.stack(values), grms_attrs),
        },
        coords={**coords, "seed": seed, "frequency": ("frequency", psd.frequency, FREQUENCY_ATTRS)},
    )
    out = seed_statistics(per_seed, "seed", percentiles)
    out["seed_grms"] = per_seed["grms"].assign_attrs(
        long_name=f"Grms {low:g}-{high:g} Hz at the item, per road seed"
    )
    out.attrs.update(
        resolution=psd.resolution,
        averages=psd.averages,
        segment_duration=options.segment_duration,
        window=options.window,
        overlap=options.overlap,
        band=[low, high],
        duration=float(duration),
        skip=float(skip),
        sample_rate=float(sample_rate),
        monte_carlo=f"{len(seed_list)} road seeds",
    )
    return out


def _seed_list(seeds: Iterable[int]) -> list[int]:
    """The seeds as a list of whole numbers, checked: at least one, each once."""
    seed_list = [int(s) for s in seeds]
    if not seed_list or len(set(seed_list)) != len(seed_list):
        raise InputError("seeds", seed_list[:5], "at least one seed, each once")
    return seed_list


def percentile_standard_error(std: float, n: int, q: float) -> float:
    """Large-sample standard error of a percentile of ``n`` draws of a normal variable.

    Parameters
    ----------
    std : the variable's standard deviation.
    n : number of draws.
    q : the percentile, strictly between 0 and 100. [%]

    Returns
    -------
    float
        ``sqrt(p (1 - p) / n) / f(x_p)``, ``f`` the normal density at the ``p = q / 100``
        quantile (Kendall & Stuart, *The Advanced Theory of Statistics*, vol. 1, §10.10):
        1.2533 std / sqrt(n) for the median.
    """
    from scipy.stats import norm  # on first use

    p = q / 100.0
    if not 0.0 < p < 1.0 or n < 1:
        raise InputError("q", q, "a percentile strictly between 0 and 100 and n >= 1")
    density = float(norm.pdf(norm.ppf(p))) / std
    return math.sqrt(p * (1.0 - p) / n) / density


__all__ = [
    "DEFAULT_PERCENTILES",
    "STATISTIC",
    "MonteCarloResult",
    "nan_quantiles",
    "percentile_label",
    "percentile_standard_error",
    "road_seed_monte_carlo",
    "road_seed_psd_monte_carlo",
    "seed_statistics",
]
