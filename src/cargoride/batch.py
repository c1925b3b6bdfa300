"""Many scenarios in one compiled call: the batch API the studies use.

Every case is one :func:`cargoride.simulate.simulate` scenario (a configuration or assembled
model, a road, a damper current), and all cases share the duration, the output rate and the
solver settings. The cases are packed in Python, then integrated by one compiled loop that runs
in parallel over the cases on all cores, each case with the very integrator ``simulate()``
uses, so a case's channels are bit-identical to ``simulate()``'s. Time histories run on numba's
thread pool (``prange``); metrics-only cases run on ``workers`` Python threads, each taking the
next chunk of packed cases as soon as it is free and integrating it in compiled code that
releases the GIL, while one more thread packs (no thread waits at the end of a chunk, and
numba's thread pool is not used, so that a process that forks, a pool of study workers, can
use it). A metrics-only batch of a single chunk, or on one worker, starts no thread: it packs
and integrates in the calling thread.

What comes back is what the caller asks for, so that memory stays bounded however many cases
run: every channel of ``simulate()``'s Dataset with a leading ``case`` dimension, a chosen list
of channels, or metrics only (``channels="metrics"``: peak and RMS per case, no time
histories). Metrics-only batches are run in chunks of at most ``CASES_PER_CHUNK`` cases
(shrinking towards the end on several workers), at most ``2 workers`` of them packed ahead,
and each case's samples pass ``BLOCK`` at a time through the metrics
(:func:`cargoride.solver.dopri5.integrate_metrics`), so that a 10 000-case Monte Carlo holds no
more than a few chunks of roads and one block of samples per thread in memory. The metrics
are those of :meth:`cargoride.results.Result.metrics`, equal to ``simulate()``'s to rounding
(the sums run sample by sample instead of numpy's pairwise order). Each case carries the
warnings ``simulate()`` gives it (damper stroke beyond its limit, tyre lift-off from a given
sample), the same texts, from peaks and the first lift-off sample tracked in the same pass.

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
from numba import njit, prange

from cargoride.errors import InputError, SimulationError, UnknownNameError, check_positive
from cargoride.results import CORNERS, build_dataset
from cargoride.road import Road
from cargoride.simulate import (
    MAX_SAMPLES,
    SolverOptions,
    check_samples,
    damper_commands,
    simulation_warnings,
    status_message,
)
from cargoride.solver.compiler import VectorisingCompiler
from cargoride.solver.dopri5 import (
    N_STATS,
    STATUS_MESSAGES,
    SUCCESS,
    integrate,
    integrate_metrics,
)
from cargoride.solver.kernel import (
    M_DAMPER_STROKE,
    M_LIFT_OFF,
    M_TYRE_EXTENSION,
    N_DAMPER,
    N_DOF,
    N_METRICS_FIXED,
    N_STATE,
    SUM_OF_SQUARES_FIXED,
    accumulate_metrics,
    new_metrics,
    outputs,
)
from cargoride.solver.system import (
    STATE_NAMES,
    default_atol,
    initial_state,
    pack_model,
    pack_system,
)
from cargoride.vehicle.assembly import VehicleModel, build_model
from cargoride.vehicle.parameters import TruckConfiguration

Configuration = TruckConfiguration | VehicleModel
Current = float | Sequence[float]
CASES_PER_CHUNK = 8  # most cases a metrics-only worker thread takes at a time
BLOCK = 1024  # samples held per case in metrics-only runs
CHANNEL_SAMPLES = 160_000  # output samples of full histories per chunk (about 80 MB)


@dataclass
class BatchResult:
    """The outcome of :func:`simulate_batch`.

    ``data`` is an xarray Dataset over ``case``: the requested channels over (case, time, ...)
    unless metrics only were asked for; the metrics of :meth:`cargoride.results.Result.metrics`
    (``peak_z_p``, ``rms_z_p``, ..., ``peak_acc`` and ``rms_acc`` over ``item``); over
    ``damper`` the ``peak_stroke`` of each damper [m]; over ``wheel`` the ``peak_tyre_extension``
    (largest ``z_wheel - h``, the tyre's extension from its static compression) [m] and the
    ``lift_off_sample`` (first output sample at which the tyre force would be tensile, -1 if
    none); ``warnings``, the warnings :func:`~cargoride.simulate.simulate` gives the case (damper
    stroke beyond its limit, tyre lift-off) as JSON list text; and the solver's ``status``,
    ``steps``, ``rejected_steps``, ``rhs_calls``, ``fail_time``, ``fail_state`` and ``samples``.
    """

    data: xr.Dataset

    @property
    def ok(self) -> np.ndarray:
        """One boolean per case: did it reach the end time?"""
        return np.asarray(self.data["status"].values == SUCCESS)

    def metrics(self, case: int) -> dict[str, float]:
        """The metrics of one case under the names, and in the order, :meth:`Result.metrics`
        uses."""
        d = self.data

        def value(name: str) -> float:
            return float(d[name].values[case])

        out = {}
        for channel in ("z_p", "theta_p", "phi_p"):
            out[f"peak_{channel}"] = value(f"peak_{channel}")
            out[f"rms_{channel}"] = value(f"rms_{channel}")
        peak_acc, rms_acc = d["peak_acc"].values[case], d["rms_acc"].values[case]
        for item, peak, rms in zip(d["item"].values, peak_acc, rms_acc, strict=True):
            if not math.isnan(peak):  # the item axis is the union over the cases' layouts
                out[f"peak_acc_{item}"] = float(peak)
                out[f"rms_acc_{item}"] = float(rms)
        out["peak_damper_stroke"] = value("peak_damper_stroke")
        out["peak_damper_force"] = value("peak_damper_force")
        return out

    def message(self, case: int) -> str:
        """The message :func:`~cargoride.simulate.simulate` gives the case's solver status."""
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


def _fixed_metric_names() -> list[str]:
    names = []
    for channel in ("z_p", "theta_p", "phi_p"):
        names += [f"peak_{channel}", f"rms_{channel}"]
    return [*names, "peak_damper_stroke", "peak_damper_force"]


@dataclass
class _Case:
    model: VehicleModel
    system: np.ndarray
    x0: np.ndarray
    h_max: float
    breakpoints: np.ndarray
    description: str


def simulate_batch(
    configurations: Configuration | Sequence[Configuration],
    roads: Road | Sequence[Road],
    currents: Current | Sequence[Current] = 0.0,
    duration: float = 10.0,
    sample_rate: float = 1000.0,
    solver: SolverOptions | None = None,
    channels: Literal["metrics"] | Sequence[str] | None = None,
    workers: int | None = None,
    labels: Sequence[str] | None = None,
    throw: bool = True,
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
    channels : ``None`` for every channel of :func:`~cargoride.simulate.simulate`'s Dataset,
        a list of its variable names, or ``"metrics"`` for metrics only (no time histories).
    workers : threads to run on; ``None`` takes every core. Metrics-only batches never start
        numba's thread pool (GNU OpenMP, once started, aborts a forked child at its first loop);
        with ``workers=1`` they run in the calling thread, packing included.
    labels : a name for each case (the ``case`` coordinate); default ``0 .. n-1``.
    throw : raise :class:`~cargoride.errors.SimulationError` naming the first failed case;
        with ``False`` failed cases are recorded (``status`` != 0, NaN after the failure).

    Returns
    -------
    BatchResult
    """
    solver = solver or SolverOptions()
    if solver.method != "dopri5":
        raise InputError("solver.method", solver.method, '"dopri5" (the only compiled method)')
    check_positive("duration", duration)
    check_positive("sample_rate", sample_rate)
    configs, road_list, current_list = _broadcast(configurations, roads, currents)
    n_cases = len(configs)
    case_labels = list(labels) if labels is not None else list(range(n_cases))
    if len(case_labels) != n_cases:
        raise InputError("labels", len(case_labels), f"one label per case ({n_cases})")
    metrics_only = isinstance(channels, str)
    if metrics_only and channels != "metrics":
        raise UnknownNameError("channels", str(channels), ("metrics",))
    most = int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
    n_workers = most if workers is None else int(workers)
    if not 1 <= n_workers <= most:
        raise InputError("workers", workers, f"1 .. {most} threads (the cores numba uses)")
    check_samples(duration, sample_rate)
    n_out = int(np.floor(duration * sample_rate + 1e-9)) + 1
    t_out = np.arange(n_out) / sample_rate
    models: dict[int, tuple[VehicleModel, dict[int, np.ndarray]]] = {}

    def prepare(index: int) -> _Case:
        return _prepare(
            configs[index], road_list[index], current_list[index], duration, solver, models
        )

    if metrics_only:
        data = _run_metrics(prepare, n_cases, t_out, duration, solver, n_workers, case_labels)
    else:
        with _numba_threads(n_workers):
            data = _run_channels(prepare, n_cases, t_out, duration, solver, channels, n_workers)
        data = data.assign_coords(case=("case", case_labels))
    data.attrs["solver"] = json.dumps(asdict(solver))
    data.attrs["duration"] = float(duration)
    data.attrs["sample_rate"] = float(sample_rate)
    result = BatchResult(data)
    failed = np.flatnonzero(~result.ok)
    if throw and failed.size:
        first = int(failed[0])
        status = int(data["status"].values[first])
        raise SimulationError(
            f"case {case_labels[first]!r}: {STATUS_MESSAGES[status]} at t = "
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


def _broadcast(configurations, roads, currents):  # type: ignore[no-untyped-def]
    configs = list(configurations) if isinstance(configurations, list | tuple) else [configurations]
    road_list = list(roads) if isinstance(roads, list | tuple) else [roads]
    current_list = list(currents) if isinstance(currents, list) else [currents]
    sizes = {len(configs), len(road_list), len(current_list)} - {1}
    if len(sizes) > 1:
        raise InputError(
            "batch sizes",
            {
                "configurations": len(configs),
                "roads": len(road_list),
                "currents": len(current_list),
            },
            "lists of one common length (or single values, which apply to every case)",
        )
    n = sizes.pop() if sizes else 1
    if n == 0:
        raise InputError("batch size", 0, "at least one case")

    def spread(values: list) -> list:
        return values * n if len(values) == 1 else values

    return spread(configs), spread(road_list), spread(current_list)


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


def _prepare(configuration, road, current, duration, solver, models) -> _Case:  # type: ignore[no-untyped-def]
    """Build and pack the model (once per equal configuration, across calls), compile the road,
    pack one case. ``models`` holds ``(model, pack_model(model))`` by ``id`` of the
    configuration for this call."""
    key = id(configuration)
    if key not in models:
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
    command = damper_commands(current, model)
    compiled = road.compile(model.wheelbase, duration)
    return _Case(
        model,
        pack_system(model, compiled, command, blocks),
        initial_state(command),
        solver.step_limit(compiled.shortest_feature),
        np.ascontiguousarray(compiled.breakpoints, dtype=float),
        compiled.description,
    )


def _stack(cases: list[_Case], n_items: int, solver: SolverOptions, duration: float):  # type: ignore[no-untyped-def]
    """The cases as padded 2-D arrays for the compiled loop (``settings``: one row per case of
    :meth:`SolverOptions.settings`, whose maximum step depends on the case's road)."""
    n = len(cases)
    systems = np.zeros((n, max(c.system.size for c in cases)))
    breakpoints = np.full((n, max(1, max(c.breakpoints.size for c in cases))), np.inf)
    rows = np.zeros((n, max(1, n_items), N_DOF))
    counts = np.zeros(n, dtype=np.int64)
    for i, c in enumerate(cases):
        systems[i, : c.system.size] = c.system
        breakpoints[i, : c.breakpoints.size] = c.breakpoints
        item_rows = c.model.item_rows()
        rows[i, : item_rows.shape[0]] = item_rows
        counts[i] = item_rows.shape[0]
    x0 = np.stack([c.x0 for c in cases])
    settings = np.stack([solver.settings(duration, c.h_max) for c in cases])
    return systems, x0, settings, breakpoints, rows, counts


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


def _run_metrics(prepare, n_cases, t_out, duration, solver, n_workers, labels) -> xr.Dataset:  # type: ignore[no-untyped-def]
    """Metrics only, in chunks of cases packed in Python and integrated by the serial compiled
    loop, which releases the GIL. A batch of one chunk, or on one worker, runs in the calling
    thread; otherwise :func:`_run_threads` packs in one thread while the others integrate."""
    bounds = _chunk_bounds(n_cases, n_workers)
    atol = default_atol(solver.atol_scale)
    stats = np.zeros((n_cases, N_STATS))
    filled = np.zeros(n_cases, dtype=np.int64)
    finished: dict[int, tuple[list[VehicleModel], np.ndarray]] = {}

    def run(a: int, b: int, cases: list[_Case]) -> None:
        """Integrate the packed cases ``a .. b-1``; keep their models and metrics."""
        n_items = max(len(c.model.items) for c in cases)
        systems, x0, settings, breakpoints, rows, counts = _stack(cases, n_items, solver, duration)
        metrics = new_metrics(b - a, n_items)
        _metrics_serial(
            systems,
            x0,
            t_out,
            settings,
            atol,
            breakpoints,
            rows,
            counts,
            metrics,
            stats[a:b],
            filled[a:b],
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
    else:
        _run_threads(prepare, run, bounds, threads)
    width = max(finished[a][1].shape[1] for a, _ in bounds)
    metrics = np.full((n_cases, width), np.nan)
    models: list[VehicleModel] = []
    for a, b in bounds:
        chunk_models, chunk_metrics = finished.pop(a)
        metrics[a:b, : chunk_metrics.shape[1]] = chunk_metrics
        models += chunk_models
    return _metrics_dataset(models, metrics, stats, filled, labels)


def _run_threads(prepare, run, bounds, n_workers) -> None:  # type: ignore[no-untyped-def]
    """One thread packs the chunks ``bounds`` while ``n_workers`` threads ``run`` them, each
    taking the next chunk as soon as it is done (none waits for the others at the end of a
    chunk; at most ``2 n_workers`` packed chunks wait in memory). The first failure, packing or
    integrating, stops every thread and is raised."""
    packed: queue.Queue[tuple[int, int, list[_Case]] | None] = queue.Queue(2 * n_workers)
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


def _finish_metrics(metrics: np.ndarray, filled: np.ndarray) -> None:
    """Sums of squares to RMS (in place); NaN for a case without samples."""
    n = filled.astype(float)[:, None]
    rms = [*SUM_OF_SQUARES_FIXED, *range(N_METRICS_FIXED + 1, metrics.shape[1], 2)]
    with np.errstate(invalid="ignore", divide="ignore"):
        metrics[:, rms] = np.sqrt(metrics[:, rms] / n)
    metrics[filled == 0] = np.nan


def _warnings_text(model: VehicleModel, metrics: np.ndarray) -> str:
    """The warnings of one case from its finished metrics row, as JSON list text."""
    lift_off = metrics[M_LIFT_OFF : M_LIFT_OFF + 4]
    first = [int(sample) if math.isfinite(sample) else None for sample in lift_off]
    peak_stroke = metrics[M_DAMPER_STROKE : M_DAMPER_STROKE + N_DAMPER]
    angles = {"theta_p": float(metrics[2]), "phi_p": float(metrics[4])}  # accumulate_metrics
    return json.dumps(simulation_warnings(model, peak_stroke, first, angles))


def _metrics_dataset(models, metrics, stats, filled, labels=None) -> xr.Dataset:  # type: ignore[no-untyped-def]
    """The metrics Dataset of cases with these models and finished metrics rows, over a
    ``case`` coordinate of ``labels`` if given. The item axis is the union of the cases' items
    in order of appearance, NaN for an item a case does not have."""
    n = metrics.shape[0]
    fixed = metrics[:, :N_METRICS_FIXED]
    layouts: dict[tuple[str, ...], list[int]] = {}
    for i, model in enumerate(models):
        layouts.setdefault(tuple(model.items), []).append(i)
    item_names = list(dict.fromkeys(name for layout in layouts for name in layout))
    column = {name: j for j, name in enumerate(item_names)}
    peak = np.full((n, len(item_names)), np.nan)
    rms = np.full((n, len(item_names)), np.nan)
    for layout, cases in layouts.items():
        if layout:  # a whole layout at once: its cases' rows, its items' columns
            where = np.ix_(cases, [column[name] for name in layout])
            end = N_METRICS_FIXED + 2 * len(layout)
            peak[where] = metrics[cases, N_METRICS_FIXED:end:2]
            rms[where] = metrics[cases, N_METRICS_FIXED + 1 : end : 2]
    warnings = [_warnings_text(model, row) for model, row in zip(models, metrics, strict=True)]
    variables: dict[str, Any] = {}
    units = {"z_p": "m", "theta_p": "rad", "phi_p": "rad"}
    for j, name in enumerate(_fixed_metric_names()):
        channel = name.split("_", 1)[1]
        unit = units.get(channel, "m" if "stroke" in name else "N")
        variables[name] = ("case", fixed[:, j], {"units": unit})
    acc = {"units": "m/s^2", "long_name": "vertical acceleration at item"}
    variables["peak_acc"] = (("case", "item"), peak, acc)
    variables["rms_acc"] = (("case", "item"), rms, acc)
    variables["peak_stroke"] = (
        ("case", "damper"),
        fixed[:, M_DAMPER_STROKE : M_DAMPER_STROKE + N_DAMPER],
        {"units": "m", "long_name": "peak |stroke| of each damper"},
    )
    variables["peak_tyre_extension"] = (
        ("case", "wheel"),
        fixed[:, M_TYRE_EXTENSION : M_TYRE_EXTENSION + 4],
        {"units": "m", "long_name": "largest tyre extension from static compression (z - h)"},
    )
    lift_off = fixed[:, M_LIFT_OFF : M_LIFT_OFF + 4]
    variables["lift_off_sample"] = (
        ("case", "wheel"),
        np.where(np.isfinite(lift_off), lift_off, -1).astype(np.int64),
        {"long_name": "first sample with a tensile tyre force (-1: none)"},
    )
    variables["warnings"] = (
        "case",
        np.array(warnings, dtype=object),
        {"long_name": "simulation warnings (damper stroke, tyre lift-off), JSON list"},
    )
    variables.update(_stats_variables(stats, filled))
    coords = {
        "item": ("item", item_names),
        "damper": ("damper", CORNERS),
        "wheel": ("wheel", CORNERS),
    }
    if labels is not None:
        coords["case"] = ("case", labels)
    return xr.Dataset(variables, coords=coords)


def _stats_variables(stats: np.ndarray, filled: np.ndarray) -> dict[str, Any]:
    state = [STATE_NAMES[int(s)] if 0 <= s < N_STATE else "" for s in stats[:, 7]]
    return {
        "status": ("case", stats[:, 0].astype(np.int64), {"long_name": "0 = success"}),
        "steps": ("case", stats[:, 1].astype(np.int64)),
        "rejected_steps": ("case", stats[:, 2].astype(np.int64)),
        "rhs_calls": ("case", stats[:, 3].astype(np.int64)),
        "fail_time": (
            "case",
            np.where(stats[:, 0] == SUCCESS, np.nan, stats[:, 6]),
            {"units": "s"},
        ),
        "fail_state": ("case", np.array(state, dtype=object)),
        "samples": ("case", filled.astype(np.int64), {"long_name": "output samples computed"}),
    }


def _run_channels(prepare, n_cases, t_out, duration, solver, channels, n_workers) -> xr.Dataset:  # type: ignore[no-untyped-def]
    """Time histories: the cases in chunks of about ``CHANNEL_SAMPLES`` output samples (at least
    one case per worker), each chunk integrated in one parallel call and labelled, and only the
    requested channels of each case kept, so that the full histories of at most one chunk are
    in memory at a time."""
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
    models: list[VehicleModel] = []
    descriptions: list[str] = []
    finished: list[tuple[int, int, np.ndarray]] = []
    for a in range(0, n_cases, per_chunk):
        b = min(a + per_chunk, n_cases)
        cases = [prepare(i) for i in range(a, b)]
        metrics = _channels_of_chunk(
            cases, t_out, duration, solver, channels, stats[a:b], filled[a:b], per_case
        )
        finished.append((a, b, metrics))
        models += [c.model for c in cases]
        descriptions += [c.description for c in cases]
        del cases
    width = max(m.shape[1] for _, _, m in finished)
    metrics = np.full((n_cases, width), np.nan)
    for a, b, chunk_metrics in finished:
        metrics[a:b, : chunk_metrics.shape[1]] = chunk_metrics
    joined = xr.concat(
        per_case, dim="case", join="outer", data_vars="all", coords="minimal", compat="override"
    )
    summary = _metrics_dataset(models, metrics, stats, filled)
    if "item" in joined.dims:
        summary = summary.reindex(item=joined["item"].values)
    out = xr.merge([joined, summary], compat="override", join="outer")
    out["road"] = ("case", np.array(descriptions, dtype=object))
    return out


def _channels_of_chunk(
    cases, t_out, duration, solver, channels, stats, filled, per_case
) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Integrate one chunk of cases with their full histories, append each case's Dataset of
    the requested channels to ``per_case``; fill ``stats`` and ``filled``; return the chunk's
    finished metrics rows."""
    n, n_out = len(cases), t_out.size
    n_items = max(len(c.model.items) for c in cases)
    systems, x0, settings, breakpoints, rows, counts = _stack(cases, n_items, solver, duration)
    states = np.empty((n, n_out, N_STATE))
    acc = np.empty((n, n_out, N_DOF))
    force, stroke, velocity, h, hd = (np.empty((n, n_out, N_DAMPER)) for _ in range(5))
    metrics = new_metrics(n, n_items)
    _channels_chunk(
        systems,
        x0,
        t_out,
        settings,
        default_atol(solver.atol_scale),
        breakpoints,
        rows,
        counts,
        states,
        acc,
        force,
        stroke,
        velocity,
        h,
        hd,
        metrics,
        stats,
        filled,
    )
    _finish_metrics(metrics, filled)
    for i, c in enumerate(cases):
        k = int(filled[i])
        data = build_dataset(
            t_out[:k],
            states[i, :k],
            acc[i, :k],
            force[i, :k],
            stroke[i, :k],
            velocity[i, :k],
            h[i, :k],
            hd[i, :k],
            c.model.item_rows(),
            list(c.model.items),
            c.model.static_tyre_load(),
            {"tyre_stiffness": c.model.config.truck.tyre_stiffness},
        )
        if channels is not None:
            unknown = [name for name in channels if name not in data.data_vars]
            if unknown:
                raise UnknownNameError("channels", unknown[0], [str(v) for v in data.data_vars])
            data = data[list(channels)]
        data.attrs = {}
        per_case.append(data.copy(deep=True) if channels is not None else data)
    return metrics


@njit(cache=True, nogil=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def _metrics_serial(
    systems,
    x0,
    t_out,
    settings,
    atol,
    breakpoints,
    rows,
    counts,
    metrics,
    stats,
    filled,
):
    """Metrics-only cases one after the other in this thread, compiled and without the GIL
    (no numba thread pool: once started, GNU OpenMP aborts a forked process at its first
    parallel loop, and a pool of study workers forks)."""
    for c in range(systems.shape[0]):
        case_stats, n = integrate_metrics(
            systems[c],
            x0[c],
            t_out,
            settings[c],
            atol,
            breakpoints[c],
            rows[c],
            counts[c],
            metrics[c],
            BLOCK,
        )
        stats[c] = case_stats
        filled[c] = n


@njit(
    cache=True, parallel=True, nogil=True, error_model="numpy", pipeline_class=VectorisingCompiler
)
def _channels_chunk(
    systems,
    x0,
    t_out,
    settings,
    atol,
    breakpoints,
    rows,
    counts,
    states,
    acc,
    force,
    stroke,
    velocity,
    h,
    hd,
    metrics,
    stats,
    filled,
):
    for c in prange(systems.shape[0]):
        x_out, case_stats, n = integrate(
            systems[c],
            x0[c],
            t_out,
            settings[c],
            atol,
            breakpoints[c],
        )
        stats[c] = case_stats
        filled[c] = n
        states[c] = x_out
        x_kept = np.ascontiguousarray(x_out[:n])
        outputs(
            t_out[:n],
            x_kept,
            systems[c],
            acc[c, :n],
            force[c, :n],
            stroke[c, :n],
            velocity[c, :n],
            h[c, :n],
            hd[c, :n],
        )
        accumulate_metrics(t_out, x_out, n, 0, systems[c], rows[c], counts[c], metrics[c])


__all__ = ["BatchResult", "simulate_batch"]
