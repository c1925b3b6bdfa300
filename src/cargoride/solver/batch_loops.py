"""The compiled loops of a batch: many packed cases integrated in one call.

:func:`stack_cases` pads the prepared cases of a chunk to common 2-D arrays
(:class:`StackedCases`); :func:`run_metrics_serial` integrates them one after the other in the
calling thread, metrics only (and, if asked, the generalised accelerations), without the
GIL; :func:`run_channels_parallel` integrates them on numba's thread pool with their full
histories. Each case runs the very integrator
:func:`cargoride.simulation.simulate` runs, so a case's samples are bit-identical to a single
run's.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from cargoride.solver.case import PreparedCase
from cargoride.solver.compiler import VectorisingCompiler
from cargoride.solver.dopri5 import integrate, integrate_metrics
from cargoride.solver.kernel import N_DOF, accumulate_metrics, outputs

BLOCK = 1024
"""Samples held per case in metrics-only runs."""


class StackedCases(NamedTuple):
    """The cases of one chunk as padded arrays, one row per case (the compiled loops' input).

    ``settings`` holds :attr:`PreparedCase.settings` of each case, whose maximum step depends
    on the case's road; ``breakpoints`` is padded with ``inf``; ``rows`` holds each case's
    rows of item accelerations (:func:`cargoride.cargo.kinematics.axis_rows`, item-major: the
    row of item i along axis a is ``3 i + a``), ``counts`` how many of them.
    """

    systems: np.ndarray
    x0: np.ndarray
    settings: np.ndarray
    breakpoints: np.ndarray
    rows: np.ndarray
    counts: np.ndarray


class Histories(NamedTuple):
    """Full histories of a chunk of cases, over (case, time, ...), as
    :func:`cargoride.solver.kernel.outputs` fills them."""

    states: np.ndarray
    acceleration: np.ndarray
    force: np.ndarray
    stroke: np.ndarray
    velocity: np.ndarray
    road_height: np.ndarray
    road_rate: np.ndarray


def stack_cases(cases: list[PreparedCase], item_rows: list[np.ndarray]) -> StackedCases:
    """The prepared ``cases`` padded to common arrays.

    Parameters
    ----------
    cases : the prepared cases of one chunk (at least one).
    item_rows : for each case, the (n_rows, 10) rows whose products with the generalised
        accelerations the compiled metrics pass reduces (peak and sum of squares of each):
        :func:`cargoride.cargo.kinematics.axis_rows` of the case's model, item-major.

    Returns
    -------
    StackedCases
        One row per case; systems zero-padded, breakpoints ``inf``-padded.
    """
    n = len(cases)
    systems = np.zeros((n, max(c.system.size for c in cases)))
    breakpoints = np.full((n, max(1, max(c.breakpoints.size for c in cases))), np.inf)
    rows = np.zeros((n, max(1, max(r.shape[0] for r in item_rows)), N_DOF))
    counts = np.zeros(n, dtype=np.int64)
    for i, (c, case_rows) in enumerate(zip(cases, item_rows, strict=True)):
        systems[i, : c.system.size] = c.system
        breakpoints[i, : c.breakpoints.size] = c.breakpoints
        rows[i, : case_rows.shape[0]] = case_rows
        counts[i] = case_rows.shape[0]
    x0 = np.stack([c.x0 for c in cases])
    settings = np.stack([c.settings for c in cases])
    return StackedCases(systems, x0, settings, breakpoints, rows, counts)


def run_metrics_serial(
    cases: StackedCases,
    t_out: np.ndarray,
    atol: np.ndarray,
    metrics: np.ndarray,
    stats: np.ndarray,
    filled: np.ndarray,
    abort: np.ndarray | None = None,
    accelerations: np.ndarray | None = None,
) -> None:
    """Integrate the stacked ``cases`` one after the other, metrics only: ``metrics`` (rows of
    :func:`~cargoride.solver.metrics_layout.new_metrics`), ``stats`` and ``filled`` (output samples
    computed) are filled in place; with ``accelerations``, also each case's generalised
    accelerations, the only history a spectrum of the cargo items needs (their accelerations
    are the rows of :func:`cargoride.cargo.kinematics.axis_rows` times q'').

    Parameters
    ----------
    cases : the chunk's cases, from :func:`stack_cases`.
    t_out : the output times, shared by all cases. [s]
    atol : absolute tolerance of each state (:func:`~cargoride.solver.system.default_atol`).
        [SI]
    metrics : the metrics to fill, one row per case
        (:func:`~cargoride.solver.metrics_layout.new_metrics`).
    stats : the integrator statistics to fill, one row of ``N_STATS`` per case (status,
        steps, rejected steps, rhs calls, min and max step, fail time, fail state).
    filled : the number of output samples computed, one per case (filled in).
    abort : the abort flag (:data:`cargoride.solver.interrupt.ABORT`): once non-zero, the case
        running stops and the cases after it do not start (status ``INTERRUPTED``); ``None``:
        none.
    accelerations : ``None``, or (n_cases, n_out, 10) to fill with the generalised
        accelerations at the output times, up to each case's ``filled`` samples, from the
        metrics pass's own right-hand side calls (the metrics stay bit-identical; each case is
        integrated with its history of states, then passed over once). [m/s^2, rad/s^2]
    """
    _metrics_serial(
        cases.systems,
        cases.x0,
        t_out,
        cases.settings,
        atol,
        cases.breakpoints,
        cases.rows,
        cases.counts,
        metrics,
        stats,
        filled,
        np.zeros(1, dtype=np.int64) if abort is None else abort,
        accelerations,
    )


def run_channels_parallel(
    cases: StackedCases,
    t_out: np.ndarray,
    atol: np.ndarray,
    out: Histories,
    metrics: np.ndarray,
    stats: np.ndarray,
    filled: np.ndarray,
    abort: np.ndarray | None = None,
) -> None:
    """Integrate the stacked ``cases`` on numba's thread pool, one case per thread at a time,
    with their full histories (``out``) and metrics, all filled in place.

    Parameters
    ----------
    cases : the chunk's cases, from :func:`stack_cases`.
    t_out : the output times, shared by all cases. [s]
    atol : absolute tolerance of each state (:func:`~cargoride.solver.system.default_atol`).
        [SI]
    out : the histories to fill, each over (case, time, ...).
    metrics : the metrics to fill, one row per case
        (:func:`~cargoride.solver.metrics_layout.new_metrics`).
    stats : the integrator statistics to fill, one row of ``N_STATS`` per case (status,
        steps, rejected steps, rhs calls, min and max step, fail time, fail state).
    filled : the number of output samples computed, one per case (filled in).
    abort : the abort flag, as for :func:`run_metrics_serial`.
    """
    _channels_chunk(
        cases.systems,
        cases.x0,
        t_out,
        cases.settings,
        atol,
        cases.breakpoints,
        cases.rows,
        cases.counts,
        *out,
        metrics,
        stats,
        filled,
        np.zeros(1, dtype=np.int64) if abort is None else abort,
    )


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
    abort,
    accelerations,
):
    """Metrics-only cases one after the other in this thread, compiled and without the GIL
    (no numba thread pool: once started, GNU OpenMP aborts a forked process at its first
    parallel loop, and a pool of study workers forks). With ``accelerations`` (not ``None``)
    each case is integrated with its history of states, then its metrics and accelerations
    come from one pass over the samples."""
    for c in range(systems.shape[0]):
        if accelerations is not None:
            x_out, case_stats, n = integrate(
                systems[c], x0[c], t_out, settings[c], atol, breakpoints[c], abort
            )
            stats[c] = case_stats
            filled[c] = n
            accumulate_metrics(
                t_out, x_out, n, 0, systems[c], rows[c], counts[c], metrics[c], accelerations[c]
            )
            continue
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
            abort,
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
    abort,
):
    for c in prange(systems.shape[0]):
        x_out, case_stats, n = integrate(
            systems[c],
            x0[c],
            t_out,
            settings[c],
            atol,
            breakpoints[c],
            abort,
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


__all__ = [
    "BLOCK",
    "Histories",
    "StackedCases",
    "run_channels_parallel",
    "run_metrics_serial",
    "stack_cases",
]
