"""Many scenarios in one compiled call: the batch API the studies use.

Every case is one :func:`cargoride.simulation.simulate` scenario (a configuration or assembled
model, a road, a damper current), and all cases share the duration, the output rate and the
solver settings. The cases are packed in Python, then integrated by one compiled loop that runs
in parallel over the cases on all cores, each case with the very integrator ``simulate()``
uses, so a case's channels are bit-identical to ``simulate()``'s. Time histories run on numba's
thread pool (``prange``); metrics-only cases run on ``workers`` Python threads, each taking the
next chunk of packed cases as soon as it is free and integrating it in compiled code that
releases the GIL, while one more thread packs (no thread waits at the end of a chunk, and
numba's thread pool is not used, so that a process that forks, a pool of study workers, can
use it). A metrics-only batch of a single chunk, or on one worker, starts no thread: it packs
and integrates in the calling thread (in the main thread, the compiled call waits on
:mod:`cargoride.solver.interrupt`'s helper thread, so that Ctrl-C stops it and the finished
cases are kept).

What comes back is what the caller asks for, so that memory stays bounded however many cases
run: every channel of ``simulate()``'s Dataset with a leading ``case`` dimension, a chosen list
of channels, or metrics only (``channels="metrics"``: peak and RMS per case, no time
histories). Metrics-only batches are run in chunks of at most ``CASES_PER_CHUNK`` cases
(shrinking towards the end on several workers), at most ``2 workers`` of them packed ahead,
and each case's samples pass :data:`cargoride.solver.batch_loops.BLOCK` at a time through the
metrics
(:func:`cargoride.solver.dopri5.integrate_metrics`), so that a 10 000-case Monte Carlo holds no
more than a few chunks of roads and one block of samples per thread in memory. With
``accelerations=True`` a metrics-only batch also keeps each case's generalised accelerations
from the same pass (80 bytes a sample), the one history the cargo items' spectra need
(:func:`cargoride.studies.monte_carlo.road_seed_psd_monte_carlo`). The metrics
are those of :meth:`cargoride.results.Result.metrics`, equal to ``simulate()``'s to rounding
(the sums run sample by sample instead of numpy's pairwise order). Each case carries the
warnings ``simulate()`` gives it (damper stroke beyond its limit, tyre lift-off from a given
time), the same texts, from peaks and the first lift-off sample tracked in the same pass.

>>> from cargoride.presets.paper import paper_configuration
>>> from cargoride.road import ISO8608Road
>>> roads = [ISO8608Road(seed=s) for s in range(4)]
>>> out = simulate_batch(paper_configuration("A"), roads, 0.5, duration=2.0, channels="metrics")
>>> out.data.sizes["case"]
4
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import queue
import threading
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from typing import Any, Literal

import numba
import numpy as np
import xarray as xr

from cargoride.cargo.kinematics import axis_rows
from cargoride.control import ControlLaw
from cargoride.errors import InputError, RunInterrupted, SimulationError, UnknownNameError
from cargoride.metrics import (
    CARGO_ITEM,
    COIL_POWER,
    ENERGY,
    FIRST_NEGATIVE,
    HISTORY_METRICS,
    IN_G,
    RUN_METRICS,
    source_variables,
    summary,
)
from cargoride.results import (
    CARGO_ITEM_ATTRS,
    TIME_ATTRS,
    build_dataset,
    corner_coords,
    file_attrs,
)
from cargoride.road import Road
from cargoride.simulation import simulation_warnings, status_message
from cargoride.solver.batch_loops import (
    Histories,
    StackedCases,
    run_channels_parallel,
    run_metrics_serial,
    stack_cases,
)
from cargoride.solver.case import (
    MAX_SAMPLES,
    Current,
    PreparedCase,
    check_truck,
    output_times,
    prepare_case,
)
from cargoride.solver.dopri5 import N_STATS
from cargoride.solver.interrupt import interruptible, requested, run_compiled
from cargoride.solver.kernel import N_DAMPER, N_DOF, N_RECORD, N_STATE
from cargoride.solver.metrics_layout import (
    ITEM_SLOTS,
    M_DAMPER_STROKE,
    M_LIFT_OFF,
    MEAN_FIXED,
    N_METRICS_FIXED,
    SUM_OF_SQUARES_FIXED,
    new_metrics,
)
from cargoride.solver.options import SolverOptions
from cargoride.solver.status import Status, status_attrs
from cargoride.solver.system import STATE_NAMES, default_atol, pack_model
from cargoride.vehicle.assembly import GRAVITY, VehicleModel, build_model
from cargoride.vehicle.parameters import TruckConfiguration

Configuration = TruckConfiguration | VehicleModel
CASES_PER_CHUNK = 8  # most cases a metrics-only worker thread takes at a time
CHANNEL_SAMPLES = 160_000  # output samples of full histories per chunk (about 80 MB)


@dataclass
class BatchResult:
    """The outcome of :func:`simulate_batch`.

    ``data`` is an xarray Dataset over ``case``: the requested channels over (case, time, ...)
    unless metrics only were asked for; the metrics of :meth:`cargoride.results.Result.metrics`
    (:data:`cargoride.metrics.RUN_METRICS`: ``peak_z_p``, ``rms_z_p``, ..., ``peak_acc`` and
    ``rms_acc`` over ``cargo_item``, and the items' peak ``peak_g_x`` .. ``peak_g_z`` and
    broadband RMS ``rms_g_x`` .. ``rms_g_z`` [g]; over ``damper`` the ``peak_stroke`` of each
    damper [m]; over ``wheel`` the ``peak_tyre_extension`` (largest ``z_wheel - h``, the tyre's
    extension from its static compression) [m] and the ``lift_off_time`` (first output time at
    which the tyre force would be tensile, NaN if none) [s]; with time histories also the
    :data:`~cargoride.metrics.HISTORY_METRICS`, the items' 1-200 Hz ``grms_x`` .. ``grms_z``
    [g], which a metrics-only batch leaves out); ``warnings``, the warnings
    :func:`~cargoride.simulation.simulate` gives the case (damper stroke beyond its limit, tyre
    lift-off) as JSON list text; and the solver's ``status``,
    ``steps``, ``rejected_steps``, ``rhs_calls``, ``fail_time``, ``fail_state`` and ``samples``
    (``status`` a :class:`~cargoride.solver.status.Status` value with CF flag attributes).
    """

    data: xr.Dataset
    accelerations: xr.DataArray | None = None
    """With ``accelerations=True``: the generalised accelerations q'' of each case over
    (case, time, dof) [m/s^2, rad/s^2] (dof 0-9: wheels fl, fr, rl, rr, chassis heave, pitch,
    roll, pallet heave, pitch, roll), NaN after a failure; ``None`` otherwise."""

    @property
    def ok(self) -> np.ndarray:
        """One boolean per case: did it reach the end time?"""
        return np.asarray(self.data["status"].values == Status.SUCCESS)

    def metrics(self, case: int) -> xr.Dataset:
        """The metrics of one case, the Dataset :meth:`cargoride.results.Result.metrics` gives
        (the cargo items of the case's layout only)."""
        names = [m.name for m in RUN_METRICS if m.name in self.data]
        one = self.data[names].isel(case=case, drop=True)
        items = one["peak_acc"].notnull().values if "peak_acc" in one else np.zeros(0, bool)
        return one.isel({CARGO_ITEM: np.flatnonzero(items)}) if CARGO_ITEM in one.dims else one

    def message(self, case: int) -> str:
        """The message :func:`~cargoride.simulation.simulate` gives the case's solver status."""
        d = self.data
        return status_message(
            int(d["status"].values[case]),
            float(d["fail_time"].values[case]),
            str(d["fail_state"].values[case]) or "unknown",
            int(d["steps"].values[case]),
        )

    def warnings(self, case: int) -> list[str]:
        """The warnings of one case (damper stroke beyond its limit, tyre lift-off)."""
        return list(json.loads(str(self.data["warnings"].values[case])))


def simulate_batch(
    configurations: Configuration | Sequence[Configuration],
    roads: Road | Sequence[Road],
    currents: Current | Sequence[Current] = 0.0,
    *,
    duration: float = 10.0,
    sample_rate: float = 1000.0,
    solver: SolverOptions | None = None,
    channels: Literal["metrics"] | Sequence[str] | None = None,
    workers: int | None = None,
    labels: Sequence[str] | None = None,
    throw: bool = True,
    control: ControlLaw | Sequence[ControlLaw] | None = None,
    accelerations: bool = False,
) -> BatchResult:
    """Simulate many scenarios that share duration, output rate and solver in one compiled call.

    Parameters
    ----------
    configurations : one configuration (or assembled model) for every case, or one per case.
    roads : one road for every case, or one per case.
    currents : damper current [A]: a number or a tuple of four (corner order) for every case,
        or a list with one such entry per case.
    duration : simulated time of every case. [s]
    sample_rate : output rate. [Hz]
    solver : integrator settings; only the compiled ``"dopri5"`` method runs in a batch.
    channels : ``None`` for every channel of :func:`~cargoride.simulation.simulate`'s Dataset,
        a list of its variable names, or ``"metrics"`` for metrics only (no time histories).
    workers : threads to run on; ``None`` takes every core. Metrics-only batches never start
        numba's thread pool (GNU OpenMP, once started, aborts a forked child at its first loop);
        with ``workers=1`` they run in the calling thread, packing included.
    labels : a name for each case (the ``case`` coordinate); default ``0 .. n-1``.
    throw : raise :class:`~cargoride.errors.SimulationError` naming the first failed case;
        with ``False`` failed cases are recorded (``status`` != 0, NaN after the failure).
        Ctrl-C stops the cases running, starts no more and raises
        :class:`~cargoride.errors.RunInterrupted` carrying the cases that ran (finished, or
        ``INTERRUPTED`` with their samples so far), whatever ``throw`` says.
    control : the dampers' control law (:class:`~cargoride.control.ControlLaw`) for every
        case, or a list with one per case; default the constant ``currents``.
    accelerations : with ``channels="metrics"``, also keep each case's generalised
        accelerations (:attr:`BatchResult.accelerations`), from the metrics pass's own
        right-hand side calls: what a spectrum of the cargo items needs (their accelerations
        are :func:`~cargoride.cargo.kinematics.axis_rows` times q''), 80 bytes a sample.

    Returns
    -------
    BatchResult
    """
    solver = solver or SolverOptions()
    if solver.method != "dopri5":
        raise InputError("solver.method", solver.method, '"dopri5" (the only compiled method)')
    t_out = output_times(duration, sample_rate)
    configs, road_list, current_list, control_list = _broadcast(
        configurations, roads, currents, control
    )
    n_cases = len(configs)
    case_labels = list(labels) if labels is not None else list(range(n_cases))
    if len(case_labels) != n_cases:
        raise InputError("labels", len(case_labels), f"one label per case ({n_cases})")
    metrics_only = isinstance(channels, str)
    if metrics_only and channels != "metrics":
        raise UnknownNameError("channels", str(channels), ("metrics",))
    if accelerations and not metrics_only:
        raise InputError("accelerations", accelerations, 'False unless channels="metrics"')
    kept = np.empty((n_cases, t_out.size, N_DOF)) if accelerations else None
    most = int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
    n_workers = most if workers is None else int(workers)
    if not 1 <= n_workers <= most:
        raise InputError("workers", workers, f"1 .. {most} threads (the cores numba uses)")
    models: dict[int, tuple[VehicleModel, dict[int, np.ndarray]]] = {}

    def prepare(index: int) -> PreparedCase:
        return _prepare(
            configs[index],
            road_list[index],
            current_list[index],
            duration,
            solver,
            models,
            control_list[index],
        )

    with interruptible(deferred=True) as abort:  # Ctrl-C: the cases that ran are kept
        if metrics_only:
            data, ran_cases = _run_metrics(
                prepare, n_cases, t_out, solver, n_workers, case_labels, abort, kept
            )
        else:
            data = _run_channels(prepare, n_cases, t_out, solver, channels, n_workers, abort)
            ran = case_labels[: data.sizes["case"]]
            data = data.assign_coords(case=("case", ran, {"long_name": "case"}))
        interrupted = requested()
    data.attrs.update(file_attrs("cargoride batch"))
    data.attrs["solver"] = json.dumps(asdict(solver))
    laws = [(law or ControlLaw()).attrs() for law in control_list]
    data.attrs["control"] = json.dumps(laws[0] if all(law == laws[0] for law in laws) else laws)
    data.attrs["duration"] = float(duration)
    data.attrs["sample_rate"] = float(sample_rate)
    result = BatchResult(
        data, None if kept is None else _accelerations(kept, ran_cases, data, t_out)
    )
    if interrupted:
        finished = int(np.sum(result.ok))
        raise RunInterrupted(
            f"{finished} of {n_cases} cases finished, {data.sizes['case'] - finished} stopped",
            float(np.nanmax(data["fail_time"].values, initial=0.0)),
            result,
        )
    failed = np.flatnonzero(~result.ok)
    if throw and failed.size:
        first = int(failed[0])
        status = Status(int(data["status"].values[first]))
        raise SimulationError(
            f"case {case_labels[first]!r}: {status.message} at t = "
            f"{float(data['fail_time'].values[first]):.6g} s ({failed.size} of {n_cases} cases "
            "failed; pass throw=False to keep the others)",
            float(data["fail_time"].values[first]),
            str(data["fail_state"].values[first]),
            result,
        )
    return result


@contextlib.contextmanager
def _numba_threads(n_workers: int) -> Iterator[None]:
    """Run numba's parallel loops on ``n_workers`` threads, one case handed out at a time."""
    previous = numba.get_num_threads()
    previous_chunk = numba.get_parallel_chunksize()
    numba.set_num_threads(n_workers)
    # Cases differ in cost and a core may be busy with the packing thread: hand the cases out
    # one at a time instead of in equal static shares.
    numba.set_parallel_chunksize(1)
    try:
        yield
    finally:
        numba.set_num_threads(previous)
        numba.set_parallel_chunksize(previous_chunk)


def _broadcast(configurations, roads, currents, control):  # type: ignore[no-untyped-def]
    configs = list(configurations) if isinstance(configurations, list | tuple) else [configurations]
    road_list = list(roads) if isinstance(roads, list | tuple) else [roads]
    current_list = list(currents) if isinstance(currents, list) else [currents]
    control_list = list(control) if isinstance(control, list | tuple) else [control]
    sizes = {len(configs), len(road_list), len(current_list), len(control_list)} - {1}
    if len(sizes) > 1:
        raise InputError(
            "batch sizes",
            {
                "configurations": len(configs),
                "roads": len(road_list),
                "currents": len(current_list),
                "control": len(control_list),
            },
            "lists of one common length (or single values, which apply to every case)",
        )
    n = sizes.pop() if sizes else 1
    if n == 0:
        raise InputError("batch size", 0, "at least one case")

    def spread(values: list) -> list:
        return values * n if len(values) == 1 else values

    return spread(configs), spread(road_list), spread(current_list), spread(control_list)


@functools.lru_cache(maxsize=64)
def _packed_model(
    configuration: TruckConfiguration, notes: tuple[str, ...]
) -> tuple[VehicleModel, dict[int, np.ndarray]]:
    """The assembled model of a configuration and its packed blocks, kept across calls (about
    0.3 ms a call saved): configurations are frozen, so equal ones share them. ``notes`` is part
    of the key because configurations compare without it. The blocks are read-only; the model
    is shared and only read."""
    model = build_model(configuration)
    blocks = pack_model(model)
    for block in blocks.values():
        block.flags.writeable = False
    return model, blocks


def _prepare(configuration, road, current, duration, solver, models, control) -> PreparedCase:  # type: ignore[no-untyped-def]
    """Build and pack the model (once per equal configuration, across calls), then prepare one
    case. ``models`` holds ``(model, pack_model(model))`` by ``id`` of the configuration for
    this call."""
    key = id(configuration)
    if key not in models:
        check_truck(configuration)
        if isinstance(configuration, VehicleModel):
            models[key] = (configuration, pack_model(configuration))
        else:
            try:
                hash(configuration)
            except TypeError:  # a configuration holding an unhashable value: no cache
                model = build_model(configuration)
                models[key] = (model, pack_model(model))
            else:
                models[key] = _packed_model(configuration, configuration.notes)
    model, blocks = models[key]
    return prepare_case(
        model, road, current, duration=duration, solver=solver, blocks=blocks, control=control
    )


def _chunk_bounds(n_cases: int, n_workers: int) -> list[tuple[int, int]]:
    """Chunks ``(first, end)`` of at most ``CASES_PER_CHUNK`` cases. On several workers they
    shrink towards the end (guided self-scheduling): each takes ``1 / (2 n_workers)`` of the
    cases left, so that every worker starts early and the workers finish within about one case
    of each other."""
    bounds = []
    first = 0
    while first < n_cases:
        size = CASES_PER_CHUNK
        if n_workers > 1:
            size = min(size, math.ceil((n_cases - first) / (2 * n_workers)))
        end = min(first + size, n_cases)
        bounds.append((first, end))
        first = end
    return bounds


def _run_metrics(
    prepare, n_cases, t_out, solver, n_workers, labels, abort, kept=None
) -> tuple[xr.Dataset, np.ndarray]:  # type: ignore[no-untyped-def]  # noqa: E501
    """Metrics only, in chunks of cases packed in Python and integrated by the serial compiled
    loop, which releases the GIL. A batch of one chunk, or on one worker, runs in the calling
    thread; otherwise :func:`_run_threads` packs in one thread while the others integrate.
    Once ``abort`` is set no chunk starts: the Dataset holds the chunks that ran, whose case
    indices come with it. With ``kept`` (n_cases, n_out, 10) each case's generalised
    accelerations are filled in."""
    bounds = _chunk_bounds(n_cases, n_workers)
    atol = default_atol(solver.atol_scale)
    stats = np.zeros((n_cases, N_STATS))
    filled = np.zeros(n_cases, dtype=np.int64)
    finished: dict[int, tuple[list[VehicleModel], np.ndarray]] = {}

    def run(a: int, b: int, cases: list[PreparedCase]) -> None:
        """Integrate the packed cases ``a .. b-1``; keep their models and metrics."""
        stacked, metrics = _stacked(cases)
        run_compiled(
            run_metrics_serial,
            stacked,
            t_out,
            atol,
            metrics,
            stats[a:b],
            filled[a:b],
            abort,
            None if kept is None else kept[a:b],
        )
        _finish_metrics(metrics, filled[a:b])
        finished[a] = ([c.model for c in cases], metrics)  # not the road tables

    threads = min(n_workers, len(bounds))
    if threads == 1:
        for a, b in bounds:
            # the previous chunk's cases stay alive while this one is packed: freed first, their
            # memory went back to the OS and was faulted in again (15 times the page faults of
            # ten-second cases, 3 % more time)
            cases = [prepare(i) for i in range(a, b)]
            run(a, b, cases)
            if requested():
                break
    else:
        _run_threads(prepare, run, bounds, threads)
    ran = [(a, b) for a, b in bounds if a in finished]  # all of them unless interrupted
    cases_ran = np.concatenate([np.arange(a, b) for a, b in ran])
    width = max(finished[a][1].shape[1] for a, _ in ran)
    metrics = np.full((cases_ran.size, width), np.nan)
    models: list[VehicleModel] = []
    for a, b in ran:
        chunk_models, chunk_metrics = finished.pop(a)
        row = len(models)
        metrics[row : row + b - a, : chunk_metrics.shape[1]] = chunk_metrics
        models += chunk_models
    labels_ran = [labels[i] for i in cases_ran]
    data = _metrics_dataset(models, metrics, stats[cases_ran], filled[cases_ran], t_out, labels_ran)
    return data, cases_ran


def _run_threads(prepare, run, bounds, n_workers) -> None:  # type: ignore[no-untyped-def]
    """One thread packs the chunks ``bounds`` while ``n_workers`` threads ``run`` them, each
    taking the next chunk as soon as it is done (none waits for the others at the end of a
    chunk; at most ``2 n_workers`` packed chunks wait in memory). The first failure, packing or
    integrating, stops every thread and is raised."""
    packed: queue.Queue[tuple[int, int, list[PreparedCase]] | None] = queue.Queue(2 * n_workers)
    stop = threading.Event()

    def produce() -> None:
        try:
            for a, b in bounds:
                if stop.is_set():
                    break
                packed.put((a, b, [prepare(i) for i in range(a, b)]))
                # hand the GIL over now: a worker waiting for it to start on this chunk would
                # otherwise wait out the switch interval (5 ms) while this thread packs on
                time.sleep(0)
        finally:
            for _ in range(n_workers):
                packed.put(None)

    def consume() -> None:
        failure = None
        while (item := packed.get()) is not None:
            if stop.is_set() or failure is not None:
                continue  # drain, so that the packing thread never blocks
            try:
                run(*item)
            except BaseException as error:  # re-raised by the caller through the future
                failure = error
                stop.set()
            if requested():  # Ctrl-C: no chunk starts after this one
                stop.set()
        if failure is not None:
            raise failure

    with ThreadPoolExecutor(max_workers=n_workers + 1) as pool:
        futures = [pool.submit(produce)] + [pool.submit(consume) for _ in range(n_workers)]
        try:
            for future in futures:
                future.result()
        except BaseException:
            stop.set()
            raise


def _stacked(cases: list[PreparedCase]) -> tuple[StackedCases, np.ndarray]:
    """The chunk's ``cases`` stacked for the compiled loops, each with the rows of its items'
    accelerations along x, y, z (:func:`~cargoride.cargo.kinematics.axis_rows`), and their
    empty metrics rows."""
    rows = [axis_rows(c.model).reshape(-1, N_DOF) for c in cases]
    n_items = max(len(c.model.items) for c in cases)
    return stack_cases(cases, rows), new_metrics(len(cases), n_items)


def _finish_metrics(metrics: np.ndarray, filled: np.ndarray) -> None:
    """Sums of squares to RMS, sums to means (in place); NaN for a case without samples."""
    n = filled.astype(float)[:, None]
    rms = [*SUM_OF_SQUARES_FIXED, *range(N_METRICS_FIXED + 1, metrics.shape[1], 2)]
    with np.errstate(invalid="ignore", divide="ignore"):
        metrics[:, rms] = np.sqrt(metrics[:, rms] / n)
        metrics[:, MEAN_FIXED] = metrics[:, MEAN_FIXED] / n
    metrics[filled == 0] = np.nan


def _accelerations(
    kept: np.ndarray, ran: np.ndarray, data: xr.Dataset, t_out: np.ndarray
) -> xr.DataArray:
    """The kept generalised accelerations of the cases that ran (rows ``ran`` of ``kept``),
    NaN after each one's last sample, labelled like ``data``."""
    if ran.size < kept.shape[0] or np.any(ran != np.arange(ran.size)):  # interrupted
        kept = kept[ran]
    for case, samples in enumerate(data["samples"].values):
        kept[case, samples:] = np.nan
    return xr.DataArray(
        kept,
        dims=("case", "time", "dof"),
        coords={"case": data["case"], "time": ("time", t_out, TIME_ATTRS)},
        attrs={"units": "m/s^2 or rad/s^2", "long_name": "generalised accelerations q''"},
    )


def _lift_off_times(metrics: np.ndarray, t_out: np.ndarray) -> np.ndarray:
    """The first time of a tensile force of each tyre, from the finished metrics rows'
    first samples (NaN: none). [s]"""
    first = metrics[:, M_LIFT_OFF : M_LIFT_OFF + 4]
    found = np.isfinite(first)
    return np.where(found, t_out[np.where(found, first, 0).astype(np.int64)], np.nan)


def _metrics_dataset(models, metrics, stats, filled, t_out, labels=None) -> xr.Dataset:  # type: ignore[no-untyped-def]
    """The metrics Dataset (:data:`cargoride.metrics.RUN_METRICS`) of cases with these models
    and finished metrics rows, over a ``case`` coordinate of ``labels`` if given. The
    ``cargo_item`` axis is the union of the cases' items in order of appearance, NaN for an
    item a case does not have."""
    n = metrics.shape[0]
    layouts: dict[tuple[str, ...], list[int]] = {}
    for i, model in enumerate(models):
        layouts.setdefault(tuple(model.items), []).append(i)
    item_names = list(dict.fromkeys(name for layout in layouts for name in layout))
    column = {name: j for j, name in enumerate(item_names)}
    lift_off = _lift_off_times(metrics, t_out)
    variables: dict[str, Any] = {}
    for metric in RUN_METRICS:
        slot = metric.slot
        if slot is None:  # not accumulated by the compiled pass (see cargoride.metrics)
            continue
        if metric.keeps == CARGO_ITEM:
            values = np.full((n, len(item_names)), np.nan)
            for layout, cases in layouts.items():
                if layout:  # a whole layout at once: its cases' rows, its items' columns
                    where = np.ix_(cases, [column[name] for name in layout])
                    first = N_METRICS_FIXED + slot
                    end = first + ITEM_SLOTS * len(layout)
                    values[where] = metrics[cases, first:end:ITEM_SLOTS]
            if metric.statistic in IN_G:  # the compiled pass holds m/s^2
                values = values / GRAVITY
        elif metric.channel == COIL_POWER:
            values = _coil_power(metric, metrics[:, slot : slot + N_DAMPER], models, t_out, filled)
        elif metric.statistic == FIRST_NEGATIVE:
            values = lift_off
        elif metric.keeps is not None:
            values = metrics[:, slot : slot + N_DAMPER]
        else:
            values = metrics[:, slot]
        dims = ("case",) if metric.keeps is None else ("case", metric.keeps)
        variables[metric.name] = (dims, values, metric.attrs)
    warnings = [
        json.dumps(
            simulation_warnings(
                model,
                row[M_DAMPER_STROKE : M_DAMPER_STROKE + 4],
                first,
                {"theta_p": float(row[2]), "phi_p": float(row[4])},  # accumulate_metrics' peaks
            )
        )
        for model, row, first in zip(models, metrics, lift_off, strict=True)
    ]
    variables["warnings"] = (
        "case",
        np.array(warnings, dtype=object),
        {"long_name": "simulation warnings (damper stroke, tyre lift-off), JSON list"},
    )
    variables.update(_stats_variables(stats, filled))
    coords: dict[str, Any] = {
        CARGO_ITEM: (CARGO_ITEM, item_names, CARGO_ITEM_ATTRS),
        **corner_coords(),
    }
    if labels is not None:
        coords["case"] = ("case", labels, {"long_name": "case"})
    return xr.Dataset(variables, coords=coords)


def _coil_power(metric, mean_squares, models, t_out, filled) -> np.ndarray:  # type: ignore[no-untyped-def]
    """A coil power metric (:data:`cargoride.metrics.COIL_POWER`) of each case from the mean
    ``I^2`` of its dampers [A^2] and their coil resistances (NaN: none): per damper, in total
    [W], or the energy over the run's duration (``t_out[filled - 1]``) [J]."""
    resistance = np.array(
        [[np.nan if d.coil_resistance is None else d.coil_resistance for d in m.dampers]
         for m in models]
    ).reshape(-1, N_DAMPER)  # fmt: skip
    power = mean_squares * resistance
    if metric.statistic == "mean":
        return power
    total = power.sum(axis=1)
    if metric.statistic == ENERGY:
        return total * np.where(filled > 0, t_out[np.maximum(filled - 1, 0)] - t_out[0], np.nan)
    return total


def _stats_variables(stats: np.ndarray, filled: np.ndarray) -> dict[str, Any]:
    state = [STATE_NAMES[int(s)] if 0 <= s < N_STATE else "" for s in stats[:, 7]]
    return {
        "status": ("case", stats[:, 0].astype(np.int64), status_attrs()),
        "steps": ("case", stats[:, 1].astype(np.int64), {"units": "1", "long_name": "steps"}),
        "rejected_steps": (
            "case",
            stats[:, 2].astype(np.int64),
            {"units": "1", "long_name": "rejected steps"},
        ),
        "rhs_calls": (
            "case",
            stats[:, 3].astype(np.int64),
            {"units": "1", "long_name": "right-hand-side evaluations"},
        ),
        "fail_time": (
            "case",
            np.where(stats[:, 0] == Status.SUCCESS, np.nan, stats[:, 6]),
            {"units": "s", "long_name": "time of the failure (NaN: none)"},
        ),
        "fail_state": (
            "case",
            np.array(state, dtype=object),
            {"long_name": "state that failed first"},
        ),
        "samples": (
            "case",
            filled.astype(np.int64),
            {"units": "1", "long_name": "output samples computed"},
        ),
    }


def _run_channels(prepare, n_cases, t_out, solver, channels, n_workers, abort) -> xr.Dataset:  # type: ignore[no-untyped-def]
    """Time histories: the cases in chunks of about ``CHANNEL_SAMPLES`` output samples (at least
    one case per worker), each chunk integrated in one parallel call and labelled, and only the
    requested channels of each case kept, so that the full histories of at most one chunk are
    in memory at a time. Once ``abort`` is set no chunk starts: the Dataset holds the first
    cases, those that ran."""
    n_out = t_out.size
    if n_cases * n_out > MAX_SAMPLES:
        raise InputError(
            "cases * duration * sample_rate",
            n_cases * n_out,
            f"at most {MAX_SAMPLES:.0e} samples of time histories in one batch; ask for "
            'channels="metrics", or fewer cases or samples per call',
        )
    per_chunk = max(n_workers, CHANNEL_SAMPLES // n_out)
    stats = np.zeros((n_cases, N_STATS))
    filled = np.zeros(n_cases, dtype=np.int64)
    per_case: list[xr.Dataset] = []
    history_metrics: list[xr.Dataset] = []
    models: list[VehicleModel] = []
    descriptions: list[str] = []
    finished: list[tuple[int, int, np.ndarray]] = []
    for a in range(0, n_cases, per_chunk):
        b = min(a + per_chunk, n_cases)
        cases = [prepare(i) for i in range(a, b)]
        metrics = _channels_of_chunk(
            cases,
            t_out,
            solver,
            channels,
            stats[a:b],
            filled[a:b],
            per_case,
            history_metrics,
            n_workers,
            abort,
        )
        finished.append((a, b, metrics))
        models += [c.model for c in cases]
        descriptions += [c.road for c in cases]
        del cases
        if requested():
            break
    ran = finished[-1][1]  # the first cases, all of them unless interrupted
    stats, filled = stats[:ran], filled[:ran]
    width = max(m.shape[1] for _, _, m in finished)
    metrics = np.full((ran, width), np.nan)
    for a, b, chunk_metrics in finished:
        metrics[a:b, : chunk_metrics.shape[1]] = chunk_metrics
    joined = xr.concat(
        per_case, dim="case", join="outer", data_vars="all", coords="minimal", compat="override"
    )
    compiled = _metrics_dataset(models, metrics, stats, filled, t_out)
    if CARGO_ITEM in joined.dims:
        compiled = compiled.reindex({CARGO_ITEM: joined[CARGO_ITEM].values})
    from_histories = xr.concat(history_metrics, dim="case", join="outer").reindex(
        {CARGO_ITEM: compiled[CARGO_ITEM].values}
    )
    out = xr.merge([joined, compiled, from_histories], compat="override", join="outer")
    out["road"] = ("case", np.array(descriptions, dtype=object), {"long_name": "road"})
    return out


def _channels_on_threads(n_workers: int, *args: Any) -> None:
    """:func:`run_channels_parallel` on ``n_workers`` of numba's threads (a setting of the
    calling thread, which :func:`~cargoride.solver.interrupt.run_compiled` may change)."""
    with _numba_threads(n_workers):
        run_channels_parallel(*args)


def _channels_of_chunk(
    cases, t_out, solver, channels, stats, filled, per_case, history_metrics, n_workers, abort
) -> np.ndarray:  # type: ignore[no-untyped-def]  # noqa: E501
    """Integrate one chunk of cases with their full histories, append each case's Dataset of
    the requested channels to ``per_case`` and of its :data:`~cargoride.metrics.HISTORY_METRICS`
    to ``history_metrics``; fill ``stats`` and ``filled``; return the chunk's finished metrics
    rows."""
    n, n_out = len(cases), t_out.size
    out = Histories(
        np.empty((n, n_out, N_RECORD)),
        np.empty((n, n_out, N_DOF)),
        *(np.empty((n, n_out, N_DAMPER)) for _ in range(5)),
    )
    stacked, metrics = _stacked(cases)
    run_compiled(
        _channels_on_threads,
        n_workers,
        stacked,
        t_out,
        default_atol(solver.atol_scale),
        out,
        metrics,
        stats,
        filled,
        abort,
    )
    _finish_metrics(metrics, filled)
    # only the variables asked for and those the history metrics reduce
    names = None if channels is None else {*channels, *source_variables(HISTORY_METRICS)}
    for i, c in enumerate(cases):
        k = int(filled[i])
        histories = Histories(*(a[i, :k] for a in out))
        data = build_dataset(t_out[:k], histories, c.model, {}, names)
        history_metrics.append(summary(data, HISTORY_METRICS))
        if channels is not None:
            unknown = [name for name in channels if name not in data.data_vars]
            if unknown:
                known = build_dataset(t_out[:k], histories, c.model, {}).data_vars
                raise UnknownNameError("channels", unknown[0], [str(v) for v in known])
            data = data[list(channels)]
        data.attrs = {}
        per_case.append(data.copy(deep=True) if channels is not None else data)
    return metrics


__all__ = ["BatchResult", "simulate_batch"]
