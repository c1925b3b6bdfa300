"""The study runner: the cases of a grid (:mod:`cargoride.studies.grid`) run in chunks on
any executor (:mod:`cargoride.studies.cases`), each finished case written at once
(:mod:`cargoride.studies.store`), resumable.

Each finished case is written at once to the study's case folder, where its ``id`` is a hash
of the case's scenario and outputs. A run with ``resume=True`` loads the cases already there
and runs only the others, so an interrupted study loses nothing. The results are assembled by
case id, never by order of completion, so every executor and every resumed run gives
bit-identical results.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import xarray as xr

from cargoride.solver.status import Status
from cargoride.studies.cases import run_chunk, warm_up
from cargoride.studies.executors import Executor, SerialExecutor
from cargoride.studies.grid import Study
from cargoride.studies.store import CaseStore


@dataclass
class RunStats:
    """What a run did: cases run and loaded, wall time [s], summed case wall and CPU time [s]
    (a case's wall time exceeds its CPU time when other processes share the cores), workers."""

    cases: int = 0
    ran: int = 0
    resumed: int = 0
    failed: int = 0
    wall_time: float = 0.0
    case_time: float = 0.0
    case_cpu_time: float = 0.0
    workers: int = 1
    executor: str = "serial"

    def plus(self, other: RunStats) -> RunStats:
        """The statistics of this run and ``other`` run one after the other on the same
        executor (counts and times added).

        Parameters
        ----------
        other : the later run.

        Returns
        -------
        RunStats
        """
        return RunStats(
            cases=self.cases + other.cases,
            ran=self.ran + other.ran,
            resumed=self.resumed + other.resumed,
            failed=self.failed + other.failed,
            wall_time=self.wall_time + other.wall_time,
            case_time=self.case_time + other.case_time,
            case_cpu_time=self.case_cpu_time + other.case_cpu_time,
            workers=self.workers,
            executor=self.executor,
        )

    def throughput(self) -> float:
        """Cases run per second of wall time. [1/s]"""
        return self.ran / self.wall_time if self.wall_time > 0 else math.nan


def run_cases(
    cases: Sequence[dict[str, Any]],
    executor: Executor | None = None,
    folder: str | Path | None = None,
    resume: bool = False,
    progress: bool = True,
    chunk_size: int | None = None,
    on_case: Callable[[dict[str, Any]], None] | None = None,
    description: str = "cases",
    phase: Callable[[str], None] | None = None,
    of: str = "",
) -> tuple[dict[str, dict[str, Any]], RunStats]:
    """Run ``cases`` (skipping those already in ``folder`` if ``resume``); outputs by id.

    Parameters
    ----------
    cases : case dicts (:meth:`Study.cases`, :func:`make_case`).
    executor : where the chunks run; default :class:`SerialExecutor`.
    folder : where every finished case is written; ``None`` keeps them in memory only.
    resume : load the cases already in ``folder`` instead of running them again.
    progress : show a rich progress bar.
    chunk_size : cases per chunk; default about four chunks per worker, at most 4 cases.
    on_case : called with each finished output after it is written (tests interrupt here).
    description : label of the progress bar.
    phase : called with :func:`running` once the cases to run are known.
    of : what the cases are of, in that phase's text (``"bump sweep"``).
    """
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    executor = executor or SerialExecutor()
    started = time.perf_counter()
    unique = {case["id"]: case for case in cases}
    store = CaseStore(folder) if folder is not None else None
    outputs: dict[str, dict[str, Any]] = {}
    stats = RunStats(cases=len(unique), workers=executor.workers, executor=executor.name)
    if store is not None and resume:
        outputs.update(store.resume(set(unique)))
        stats.resumed = len(outputs)
    pending = [c for c in unique.values() if c["id"] not in outputs]
    if phase is not None:
        phase(running(len(unique), stats.resumed, of))
    # Longest first (by simulated duration), so that the last chunks to finish are short ones.
    pending.sort(key=lambda c: -float(c["scenario"].get("duration", 10.0)))
    # Small chunks: an interruption loses only the chunks in flight, and the load balances.
    size = chunk_size or max(1, min(4, math.ceil(len(pending) / (4 * executor.workers))))
    chunks = [pending[i : i + size] for i in range(0, len(pending), size)]
    if chunks and executor.name != "serial":
        warm_up()  # compile once here (cold cache) so that the workers only load it
    with Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        disable=not progress,
    ) as bar:
        task = bar.add_task(description, total=len(unique), completed=stats.resumed)
        for _, results in executor.map_chunks(run_chunk, chunks):
            for output in results:
                if store is not None:
                    store.save(output)
                outputs[output["id"]] = output
                stats.ran += 1
                stats.case_time += float(output.get("elapsed", 0.0))
                stats.case_cpu_time += float(output.get("cpu_time", 0.0))
                bar.advance(task)
                if on_case is not None:
                    on_case(output)
    stats.failed = sum(1 for o in outputs.values() if o["status"] != Status.SUCCESS)
    stats.wall_time = time.perf_counter() - started
    return outputs, stats


def running(cases: int, loaded: int, of: str = "") -> str:
    """The phase line of a run of ``cases`` of which ``loaded`` come from a previous run.

    >>> running(36, 0), running(36, 9, "the paper study")
    ('running the 36 cases', 'running 27 of 36 cases of the paper study; 9 loaded')
    """
    of = f" of {of}" if of else ""
    if not loaded:
        return f"running the {cases} cases{of}"
    return f"running {cases - loaded} of {cases} cases{of}; {loaded} loaded"


def run_grids(
    studies: dict[str, Study],
    folder: str | Path,
    executor: Executor | None = None,
    resume: bool = False,
    progress: bool = True,
    phase: Callable[[str], None] | None = None,
    description: str = "cases",
) -> tuple[dict[str, xr.Dataset], RunStats, float]:
    """Run the cases of several grids together (a case two grids share runs once), each
    written to ``folder/cases/``, and assemble each grid's Dataset (the callers save them).

    Parameters
    ----------
    studies : the grids, by name.
    folder : the output folder (the cases go to its ``cases/``).
    executor : where the chunks run; default :class:`SerialExecutor`.
    resume : load the cases already in ``folder/cases/`` instead of running them again.
    progress : show a rich progress bar.
    phase : called with the name of each phase as it starts.
    description : label of the progress bar.

    Returns
    -------
    tuple
        The Datasets by grid name, the run statistics and the wall time of the cases [s].
    """
    cases = [case for study in studies.values() for case in study.cases()]
    phase = phase or (lambda name: None)
    started = time.perf_counter()
    outputs, stats = run_cases(
        cases, executor or SerialExecutor(), Path(folder) / "cases", resume, progress,
        description=description, phase=phase,
    )  # fmt: skip
    elapsed = time.perf_counter() - started
    phase("assembling and saving the study datasets")
    return {name: study.assemble(outputs) for name, study in studies.items()}, stats, elapsed


@dataclass
class StudyResult:
    """A study's Dataset and the statistics of the run that produced it."""

    data: xr.Dataset
    stats: RunStats


def run_study(
    study: Study,
    executor: Executor | None = None,
    folder: str | Path | None = None,
    resume: bool = False,
    progress: bool = True,
    **options: Any,
) -> StudyResult:
    """Run every case of ``study`` and assemble its Dataset (see :func:`run_cases`).

    Parameters
    ----------
    study : the study whose cases are run.
    executor : where the chunks run; default :class:`SerialExecutor`.
    folder : where every finished case is written; ``None`` keeps them in memory only.
    resume : load the cases already in ``folder`` instead of running them again.
    progress : show a rich progress bar.
    **options : forwarded to :func:`run_cases` (``chunk_size``, ``on_case``, ``phase``,
        ``of``).

    Returns
    -------
    StudyResult
        The study's Dataset and the run statistics.
    """
    outputs, stats = run_cases(
        study.cases(), executor, folder, resume, progress, description=study.name, **options
    )
    return StudyResult(study.assemble(outputs), stats)


__all__ = ["RunStats", "StudyResult", "run_cases", "run_grids", "run_study", "running"]
