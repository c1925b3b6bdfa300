"""Scoring candidate dampers on the records, serially or on threads or processes."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
from scipy.optimize import (
    least_squares,
)

from cargoride.damper.identify.options import FitOptions
from cargoride.damper.identify.residuals import INVALID_RESIDUAL, PreparedRecord, record_residuals
from cargoride.damper.rig import stable_substeps


class _Evaluator:
    """Scores packed dampers on a set of prepared records, serially."""

    def __init__(self, records: list[PreparedRecord], options: FitOptions):
        self.records = records
        self.options = options
        self.count = 0

    def substeps(self, packed: np.ndarray, indices: Sequence[int]) -> list[int]:
        return [
            stable_substeps(
                packed,
                self.records[i].current,
                self.records[i].dt,
                self.records[i].peak_velocity,
                self.options.step_factor,
            )
            for i in indices
        ]

    def residuals(
        self, packed: np.ndarray, indices: Sequence[int], substeps: Sequence[int] | None = None
    ) -> np.ndarray:
        if substeps is None:
            substeps = self.substeps(packed, indices)
        out = np.empty(sum(self.records[i].size for i in indices))
        start = 0
        for i, s in zip(indices, substeps, strict=True):
            r = self.records[i]
            record_residuals(
                packed,
                r.t,
                r.x,
                r.v,
                r.command,
                r.force,
                r.fit_from,
                int(s),
                self.options.fit_offset,
                out[start : start + r.size],
            )
            start += r.size
        self.count += len(indices)
        return out

    def cost(self, packed: np.ndarray, indices: Sequence[int]) -> float:
        if packed is None:
            return INVALID_RESIDUAL**2 * len(indices)
        return float(np.sum(self.residuals(packed, indices) ** 2))


_WORKER: _Evaluator | None = None


def _init_worker(records: list[PreparedRecord], options: FitOptions) -> None:
    global _WORKER
    _WORKER = _Evaluator(records, options)


def _worker_costs(job: tuple[list[np.ndarray | None], list[int]]) -> list[float]:
    assert _WORKER is not None
    packs, indices = job
    return [_WORKER.cost(p, indices) for p in packs]  # type: ignore[arg-type]


def _worker_residuals(job: tuple[np.ndarray, list[int], list[int]]) -> np.ndarray:
    assert _WORKER is not None
    packed, indices, substeps = job
    return _WORKER.residuals(packed, indices, substeps)


class EvaluationPool:
    """Evaluates many candidates on ``workers`` threads or processes."""

    def __init__(self, records: list[PreparedRecord], options: FitOptions):
        self.local = _Evaluator(records, options)
        self.workers = options.workers
        self.executor: Executor | None = None
        self.remote = 0
        if options.workers > 1:
            if options.parallel == "threads":
                self.executor = ThreadPoolExecutor(options.workers)
            else:
                self.executor = ProcessPoolExecutor(
                    options.workers, initializer=_init_worker, initargs=(records, options)
                )

    def close(self) -> None:
        if self.executor is not None:
            self.executor.shutdown()

    @property
    def count(self) -> int:
        return self.local.count + self.remote

    def costs(self, packs: Sequence[np.ndarray | None], indices: list[int]) -> np.ndarray:
        if self.executor is None or len(packs) < 2:
            return np.array([self.local.cost(p, indices) for p in packs])  # type: ignore[arg-type]
        chunks = [packs[k :: self.workers] for k in range(self.workers)]
        if isinstance(self.executor, ThreadPoolExecutor):
            results = list(
                self.executor.map(lambda c: [self.local.cost(p, indices) for p in c], chunks)
            )
        else:
            results = list(self.executor.map(_worker_costs, [(c, indices) for c in chunks]))
            self.remote += len(packs) * len(indices)
        out = np.empty(len(packs))
        for k, values in enumerate(results):
            out[k :: self.workers] = values
        return out

    def residuals(self, packed: np.ndarray, indices: list[int], substeps: list[int]) -> np.ndarray:
        """One candidate's residuals, its records split over the threads."""
        if not isinstance(self.executor, ThreadPoolExecutor) or len(indices) < 2:
            return self.local.residuals(packed, indices, substeps)
        parts = [
            (indices[k :: self.workers], substeps[k :: self.workers]) for k in range(self.workers)
        ]
        pieces = list(self.executor.map(lambda part: self.local.residuals(packed, *part), parts))
        sizes = [self.local.records[i].size for i in indices]
        starts = np.concatenate([[0], np.cumsum(sizes)])
        out = np.empty(int(starts[-1]))
        for k, piece in enumerate(pieces):
            offset = 0
            for j in range(k, len(indices), self.workers):
                out[starts[j] : starts[j + 1]] = piece[offset : offset + sizes[j]]
                offset += sizes[j]
        return out

    def residual_columns(
        self, packs: list[np.ndarray], indices: list[int], substeps: list[int]
    ) -> list[np.ndarray]:
        if self.executor is None:
            return [self.local.residuals(p, indices, substeps) for p in packs]
        if isinstance(self.executor, ThreadPoolExecutor):
            return list(
                self.executor.map(lambda p: self.local.residuals(p, indices, substeps), packs)
            )
        self.remote += len(packs) * len(indices)
        return list(self.executor.map(_worker_residuals, [(p, indices, substeps) for p in packs]))


def parallel_least_squares(
    pool: EvaluationPool,
    to_pack: Callable[[np.ndarray], np.ndarray | None],
    theta0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    scale: np.ndarray,
    indices: list[int],
    max_nfev: int,
):
    """``least_squares`` with a parallel forward-difference Jacobian at fixed substeps."""
    size = sum(pool.local.records[i].size for i in indices)
    cache: dict[str, object] = {}

    def evaluate(theta: np.ndarray) -> tuple[np.ndarray, list[int] | None]:
        if "theta" in cache and np.array_equal(cache["theta"], theta):  # type: ignore[arg-type]
            return cache["residual"], cache["substeps"]  # type: ignore[return-value]
        packed = to_pack(theta)
        if packed is None:
            residual, substeps = np.full(size, INVALID_RESIDUAL / math.sqrt(size)), None
        else:
            substeps = pool.local.substeps(packed, indices)
            residual = pool.residuals(packed, indices, substeps)
        cache.update(theta=theta.copy(), residual=residual, substeps=substeps)
        return residual, substeps

    def fun(theta: np.ndarray) -> np.ndarray:
        return evaluate(theta)[0]

    def jac(theta: np.ndarray) -> np.ndarray:
        base, substeps = evaluate(theta)
        out = np.zeros((size, theta.size))
        if substeps is None:
            return out
        steps = 1e-6 * np.maximum(np.abs(theta), scale)
        packs, used = [], []
        for j in range(theta.size):
            trial = theta.copy()
            step = steps[j] if theta[j] + steps[j] <= upper[j] else -steps[j]
            trial[j] += step
            packed = to_pack(trial)
            if packed is not None:
                packs.append(packed)
                used.append((j, step))
        columns = pool.residual_columns(packs, indices, substeps)
        for (j, step), column in zip(used, columns, strict=True):
            out[:, j] = (column - base) / step
        return out

    theta0 = np.clip(theta0, lower, upper)
    return least_squares(
        fun,
        theta0,
        jac=jac,
        bounds=(lower, upper),
        x_scale=scale,
        max_nfev=max_nfev,
        method="trf",
        xtol=1e-8,
        ftol=1e-8,
    )
