"""Executors: where the chunks of a study's cases run (serial, local processes, Dask).

An executor takes a function of one *chunk* (a list of case dicts, returning a list of output
dicts in the same order) and a sequence of chunks, and yields ``(chunk index, outputs)`` as the
chunks finish, in whatever order they finish. The study runner writes every finished case at
once and assembles the results by case id, so the order of completion never reaches the
results. A chunk is the unit of work so that the runner can simulate a chunk's metrics-only
cases in one compiled batch (:func:`cargoride.studies.cases.run_chunk`).

>>> with SerialExecutor() as executor:
...     list(executor.map_chunks(lambda chunk: [c * 2 for c in chunk], [[1, 2], [3]]))
[(0, [2, 4]), (1, [6])]
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import select
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any, Protocol

from cargoride.errors import InputError

Chunk = list[dict[str, Any]]
ChunkFunction = Callable[[Chunk], Chunk]


class Executor(Protocol):
    """What the study runner needs of an executor."""

    name: str
    workers: int

    def map_chunks(
        self, function: ChunkFunction, chunks: Sequence[Chunk]
    ) -> Iterator[tuple[int, Chunk]]:
        """Run ``function`` on every chunk; yield ``(index, outputs)`` as chunks finish."""
        ...

    def close(self) -> None:
        """Release the workers."""
        ...

    def __enter__(self) -> Executor: ...

    def __exit__(self, *exc: object) -> None: ...


class _Closing:
    def __enter__(self):  # type: ignore[no-untyped-def]
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Nothing to release."""


class SerialExecutor(_Closing):
    """Run the chunks one after the other in this process (debugging, tests, one core)."""

    name = "serial"
    workers = 1

    def map_chunks(
        self, function: ChunkFunction, chunks: Sequence[Chunk]
    ) -> Iterator[tuple[int, Chunk]]:
        """Run ``function`` on every chunk in order."""
        for index, chunk in enumerate(chunks):
            yield index, function(chunk)


def _warm_worker() -> None:
    """Load the compiled kernel once per worker (numba's cache), before the first case."""
    from cargoride.studies.cases import warm_up

    warm_up()


FORKSERVER_PRELOAD = ["cargoride.forkserver_signals", "cargoride.studies.runner"]
"""What a study's forkserver imports before it forks workers: first the module that makes it
ignore Ctrl-C (a Ctrl-C during the import printed a traceback), then cargoride's runner."""


def _pool_worker(parent: int) -> None:
    """Pool initializer: leave Ctrl-C to the main process (no worker tracebacks), end with the
    main process ``parent`` (pid), then warm."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    exit_with(parent)
    _warm_worker()


def exit_with(parent: int, poll: float = 0.5) -> threading.Thread:
    """End this process when process ``parent`` ends: a daemon thread waits on it.

    A worker's parent is the forkserver, not the main process, so a killed main process
    (SIGKILL, the OOM killer) would otherwise leave its workers computing, and with them the
    forkserver and the resource tracker, which live as long as a worker holds their pipes. The
    thread blocks on a pidfd of ``parent`` (Linux >= 5.3) or polls it every ``poll`` seconds,
    then calls ``os._exit``. It needs the GIL, so a worker inside a compiled integration exits
    when that call returns (one case's integration, seconds).
    """

    def watch() -> None:
        try:
            handle = os.pidfd_open(parent)
        except (AttributeError, OSError):  # no pidfd (not Linux), or the parent is gone
            while _alive(parent):
                time.sleep(poll)
        else:
            select.select([handle], [], [])
        os._exit(1)

    thread = threading.Thread(target=watch, name="cargoride-exit-with-parent", daemon=True)
    thread.start()
    return thread


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, owned by another user
        return True
    return True


class ProcessExecutor(_Closing):
    """Run the chunks in a pool of local worker processes (the default: one per core).

    Parameters
    ----------
    workers : number of processes; ``None`` takes every core (``os.cpu_count()``).
    start_method : ``"forkserver"`` (default on Linux: the server imports cargoride once and
        forks workers from it, safe with threads in the parent), ``"spawn"`` or ``"fork"``.
    """

    name = "processes"

    def __init__(self, workers: int | None = None, start_method: str | None = None):
        count = os.cpu_count() or 1
        self.workers = count if workers is None else int(workers)
        if self.workers < 1:
            raise InputError("workers", workers, "a number of processes >= 1")
        methods = multiprocessing.get_all_start_methods()
        default = "forkserver" if "forkserver" in methods else "spawn"
        self.start_method = start_method or default
        if self.start_method not in methods:
            raise InputError("start_method", self.start_method, f"one of {', '.join(methods)}")
        context = multiprocessing.get_context(self.start_method)
        if self.start_method == "forkserver":
            context.set_forkserver_preload(FORKSERVER_PRELOAD)
        self._pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=context,
            initializer=_pool_worker,
            initargs=(os.getpid(),),
        )

    def map_chunks(
        self, function: ChunkFunction, chunks: Sequence[Chunk]
    ) -> Iterator[tuple[int, Chunk]]:
        """Submit every chunk; yield each as it finishes. Pending chunks are cancelled on exit;
        on Ctrl-C the workers are stopped at once (the chunks in flight are lost, the finished
        ones are the runner's)."""
        futures = {self._pool.submit(function, chunk): i for i, chunk in enumerate(chunks)}
        try:
            for future in concurrent.futures.as_completed(futures):
                yield futures[future], future.result()
        except KeyboardInterrupt:
            self._stop_workers()
            raise
        finally:
            for future in futures:
                future.cancel()

    def _stop_workers(self) -> None:
        """Terminate the worker processes: they ignore SIGINT and would otherwise finish their
        chunks (minutes of compiled integration) before ``close`` returns."""
        for process in list(getattr(self._pool, "_processes", {}).values()):
            process.terminate()

    def close(self) -> None:
        """Stop the worker processes (pending chunks are dropped)."""
        self._pool.shutdown(wait=True, cancel_futures=True)


SCHEDULER_TIMEOUT = "10s"  # how long to try to reach an existing scheduler


class DaskExecutor(_Closing):
    """Run the chunks on a Dask distributed cluster.

    Parameters
    ----------
    scheduler : address of a running scheduler (``tcp://host:8786``); ``None`` starts a
        ``LocalCluster`` of ``workers`` single-threaded worker processes and stops it on close.
        Workers of an existing cluster must have cargoride installed.
    workers : workers of the local cluster; ``None`` takes every core.
    """

    name = "dask"

    def __init__(self, scheduler: str | None = None, workers: int | None = None):
        try:
            from distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover - the dask extra is not installed
            raise InputError(
                "--dask", "distributed", "pip install 'cargoride[dask]' to use Dask"
            ) from None
        self._cluster = None
        if scheduler is None:
            n = (os.cpu_count() or 1) if workers is None else int(workers)
            if n < 1:
                raise InputError("workers", workers, "a number of workers >= 1")
            _warm_worker()  # compile here once (cold cache) so that the workers only load it
            self._cluster = LocalCluster(
                n_workers=n,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=40,
            )
            self._client = Client(self._cluster)
        else:
            try:
                self._client = Client(scheduler, timeout=SCHEDULER_TIMEOUT)
            except (OSError, TimeoutError, ValueError) as error:
                raise InputError(
                    "--scheduler",
                    scheduler,
                    f"the address of a running Dask scheduler, e.g. tcp://host:8786 ({error})",
                ) from None
        info = self._client.scheduler_info()
        self.workers = max(1, len(info.get("workers", {})))
        self.scheduler = scheduler or str(self._cluster.scheduler_address)  # type: ignore[union-attr]
        self._client.run(_warm_worker)

    def map_chunks(
        self, function: ChunkFunction, chunks: Sequence[Chunk]
    ) -> Iterator[tuple[int, Chunk]]:
        """Submit every chunk to the cluster; yield each as it finishes."""
        from distributed import as_completed

        futures = [
            self._client.submit(function, chunk, pure=False, key=f"cargoride-chunk-{i}-{id(self)}")
            for i, chunk in enumerate(chunks)
        ]
        index = {future.key: i for i, future in enumerate(futures)}
        try:
            for future, outputs in as_completed(futures, with_results=True):
                yield index[future.key], outputs
        finally:
            self._client.cancel(futures)

    def close(self) -> None:
        """Disconnect; stop the local cluster if this executor started it."""
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(
    kind: str = "processes",
    workers: int | None = None,
    scheduler: str | None = None,
) -> Executor:
    """An executor by name: ``"serial"``, ``"processes"`` or ``"dask"``.

    A ``scheduler`` address implies Dask. ``workers`` is the number of processes (ignored for
    an existing Dask cluster).

    Parameters
    ----------
    kind : ``"serial"``, ``"processes"`` or ``"dask"``.
    workers : number of worker processes (or local Dask workers); ``None`` takes every core.
        Unused by ``"serial"``.
    scheduler : address of a running Dask scheduler (``tcp://host:8786``); given, the
        executor is Dask whatever ``kind`` says.

    Returns
    -------
    Executor
        A :class:`SerialExecutor`, :class:`ProcessExecutor` or :class:`DaskExecutor`.
    """
    if scheduler is not None or kind == "dask":
        return DaskExecutor(scheduler, workers)
    if kind == "serial":
        return SerialExecutor()
    if kind == "processes":
        return ProcessExecutor(workers)
    raise InputError("executor", kind, "one of serial, processes, dask")


__all__ = ["DaskExecutor", "Executor", "ProcessExecutor", "SerialExecutor", "make_executor"]
