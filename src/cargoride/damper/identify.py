"""Identification of Spencer MR-damper parameters from test records (MODEL.md §4, §8 E16).

The procedure, :func:`fit_records`, follows the usual laboratory practice:

1. **Per current.** The records at one current (typically 0.25 and 0.5 Hz) are fitted by a
   global search (``scipy.optimize.differential_evolution``) followed by local least squares
   (``scipy.optimize.least_squares``) over six parameters: the yield force ``alpha z_max``
   [N], ``c0``, ``c1`` [N s/m], ``k0`` [N/m], the Bouc-Wen yield displacement
   ``z_max / A`` [m] and the loop-shape ratio ``(gamma - beta) / (gamma + beta)`` [-].
   ``A`` is held fixed: it only sets the scale of ``z`` (``alpha, A, beta, gamma`` ->
   ``alpha / s, s A, beta / s^(n-1), gamma / s^(n-1)`` gives the same force for any ``s``),
   so fixing it removes an exact redundancy; ``n``, ``k1``, ``x0`` and ``eta`` are held too.
   The global search scores the first ``global_cycles`` after the warm-up (cheaper), the least
   squares whole records.
2. **Shared loop shape.** The parameters not listed in ``current_dependent`` (by default
   ``k0``, ``gamma``, ``beta``, as in Spencer et al. 1997) are set to the median of the
   per-current values, and the current-dependent ones are re-fitted per current with that shape.
3. **Current laws.** For each current-dependent parameter, a constant, polynomial (degree 1 to
   ``max_degree``) and exponential law (``c0 + c1 (1 - exp(-c2 I))``) are fitted to the
   per-current values and the one with the smallest corrected Akaike criterion
   ``AICc = m ln(RSS / m) + 2 k + 2 k (k + 1) / (m - k - 1)`` (m currents, k coefficients) is
   kept: fit quality with a penalty for extra terms.
4. **Joint refinement.** Every law coefficient and the shared shape are refined together by least
   squares over all records.

The residual of a record is ``(F_model - F_measured) / std(F_measured)`` over the samples after
``warmup_cycles`` (the model starts at rest at the record's first sample, as the virtual rig
does), so every record weighs the same whatever its force level. A record cut from a longer test
does not start at rest; its initial-state error decays with the time constant ``(c0 + c1) / k0``
of the internal ``y`` (6 to 13 s for the paper damper), so give such records a longer
``warmup_cycles``. The model force comes from the
compiled :func:`cargoride.damper.spencer.prescribed_motion_force` on the packed parameter
vector; a candidate's RK4 substeps follow from its own stiffness
(:func:`cargoride.damper.rig.stable_substeps`). Candidates are evaluated in parallel on
``workers`` threads (the kernel runs without the Python lock) or, with
``parallel="processes"``, in a process pool; ``benchmarks/bench_identification.py`` compares them.

The reported NRMSE of each record, :func:`record_nrmse`, is computed afresh from the final
damper over the whole record after the warm-up.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numba import njit
from scipy.optimize import (
    OptimizeResult,
    differential_evolution,
    least_squares,
    minimize_scalar,
)

from cargoride.damper.records import TestRecord
from cargoride.damper.rig import stable_substeps
from cargoride.damper.spencer import (
    CURRENT_PARAMETERS,
    HEADER,
    LAW_ROW,
    CurrentLaw,
    SpencerDamper,
    prescribed_motion_force,
)
from cargoride.errors import InputError, UnknownNameError, check_non_negative, check_positive

FITTED = ("alpha", "c0", "c1", "k0", "gamma", "beta")
LAWS_FITTED = ("alpha", "c0", "c1", "k0")  # parameters that may get a current law
_INVALID = 10.0  # residual of an inadmissible candidate (NRMSE units)

Progress = Callable[[float, str], None]


@dataclass(frozen=True)
class FitOptions:
    """Settings of :func:`fit_records`.

    Parameters
    ----------
    current_dependent : parameters that get a current law; the others (of ``alpha, c0, c1,
        k0``) are constant; ``gamma`` and ``beta`` are always constant.
    A : the fixed Bouc-Wen scale (a gauge, see the module doc). [-]
    n : Bouc-Wen exponent, fixed. [-]
    law_kinds : law families to try: ``"polynomial"``, ``"exponential"``.
    max_degree : highest polynomial degree tried.
    warmup_cycles : periods at the start of each record left out of the residual. [-]
    global_cycles : periods after the warm-up that the global search scores (the local stages
        use the whole record). [-]
    step_factor : ``h lambda`` of the RK4 steps inside the fit (see ``stable_substeps``).
    fit_offset : remove each record's mean residual (a load-cell offset) before scoring.
    workers : parallel workers (threads or processes).
    parallel : ``"threads"`` or ``"processes"``.
    popsize, maxiter, tol : differential evolution settings (population = popsize x 6).
    max_nfev : least-squares function evaluations per local stage.
    joint : run the joint refinement (stage 4).
    seed : random seed of the global search.
    """

    current_dependent: tuple[str, ...] = ("alpha", "c0", "c1")
    A: float = 301.0
    n: float = 2.0
    law_kinds: tuple[str, ...] = ("polynomial", "exponential")
    max_degree: int = 2
    warmup_cycles: float = 1.0
    global_cycles: float = 1.0
    step_factor: float = 2.0
    fit_offset: bool = False
    workers: int = 2
    parallel: Literal["threads", "processes"] = "threads"
    popsize: int = 8
    maxiter: int = 30
    tol: float = 1e-3
    max_nfev: int = 30
    joint: bool = True
    seed: int = 0

    def __post_init__(self) -> None:
        for name in self.current_dependent:
            if name not in LAWS_FITTED:
                raise UnknownNameError("current_dependent parameter", name, LAWS_FITTED)
        for kind in self.law_kinds:
            if kind not in ("polynomial", "exponential"):
                raise UnknownNameError("law kind", kind, ("polynomial", "exponential"))
        if self.parallel not in ("threads", "processes"):
            raise UnknownNameError("parallel", self.parallel, ("threads", "processes"))
        if self.workers < 1:
            raise InputError("workers", self.workers, "an integer >= 1")
        if not 0 <= self.max_degree <= 4:
            raise InputError("max_degree", self.max_degree, "0 to 4")
        for name in ("popsize", "maxiter", "max_nfev"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise InputError(name, value, "a whole number >= 1")
        for name in ("tol", "global_cycles", "step_factor"):
            check_positive(name, getattr(self, name))
        check_non_negative("warmup_cycles", self.warmup_cycles)


@dataclass(frozen=True)
class LawChoice:
    """The current law chosen for one parameter and the score of every candidate."""

    name: str
    law: CurrentLaw
    scores: dict[str, float]


@dataclass
class FitResult:
    """What :func:`fit_records` found.

    Attributes
    ----------
    damper : the identified damper.
    labels : record labels, in the order of ``nrmse``.
    currents, frequencies : of each record. [A], [Hz]
    nrmse : per-record force NRMSE, ``rms(F_model - F_meas) / std(F_meas)``. [-]
    per_current : stage-2 parameter values at each current (SI).
    laws : the chosen law of each current-dependent parameter, with candidate scores.
    coefficient_std : standard error of each refined coefficient, from the Jacobian of the
        joint refinement (white-noise assumption, so a lower bound). Same layout as the laws.
    sensitivity : change of the mean record NRMSE when one parameter's law is scaled by
        1 %, per parameter. [-]
    stage_seconds : wall time of each stage. [s]
    evaluations : number of record simulations.
    """

    damper: SpencerDamper
    labels: list[str]
    currents: np.ndarray
    frequencies: np.ndarray
    nrmse: np.ndarray
    per_current: dict[float, dict[str, float]]
    laws: dict[str, LawChoice]
    coefficient_std: dict[str, tuple[float, ...]] = field(default_factory=dict)
    sensitivity: dict[str, float] = field(default_factory=dict)
    stage_seconds: dict[str, float] = field(default_factory=dict)
    evaluations: int = 0

    @property
    def seconds(self) -> float:
        """Total wall time. [s]"""
        return float(sum(self.stage_seconds.values()))

    def summary(self) -> str:
        """A plain-text report: per-record NRMSE, the laws, sensitivities and timing."""
        lines = ["record                         current [A]  freq [Hz]  NRMSE [%]"]
        for label, i, f, e in zip(
            self.labels, self.currents, self.frequencies, self.nrmse, strict=True
        ):
            lines.append(f"{label[:30]:30s} {i:11.3g} {f:10.3g} {100 * e:10.3f}")
        lines.append(f"mean NRMSE {100 * float(np.mean(self.nrmse)):.3f} %")
        lines.append("laws:")
        for name in CURRENT_PARAMETERS:
            law = getattr(self.damper, name)
            std = self.coefficient_std.get(name)
            coefficients = ", ".join(f"{c:.6g}" for c in law.coefficients)
            err = f"  (std {', '.join(f'{s:.3g}' for s in std)})" if std else ""
            lines.append(f"  {name:6s} {law.kind:11s} [{coefficients}]{err}")
        if self.sensitivity:
            lines.append("NRMSE change for a 1 % change of each parameter:")
            for name, s in self.sensitivity.items():
                lines.append(f"  {name:6s} {100 * s:.4f} %")
        lines.append(
            "time: "
            + ", ".join(f"{k} {v:.1f} s" for k, v in self.stage_seconds.items())
            + f"; {self.evaluations} record simulations"
        )
        return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# Model force on a record.


@njit(nogil=True, cache=True)
def _record_residuals(p, t, x, v, command, force, fit_from, substeps, fit_offset, out):
    """Normalised residual of one record into ``out``; returns the sum of squares."""
    model = prescribed_motion_force(p, t, x, v, command, substeps)
    n = t.shape[0]
    m = n - fit_from
    mean = 0.0
    for i in range(fit_from, n):
        mean += force[i]
    mean /= m
    var = 0.0
    for i in range(fit_from, n):
        var += (force[i] - mean) ** 2
    scale = 1.0 / math.sqrt(var / m) / math.sqrt(m)
    offset = 0.0
    if fit_offset:
        for i in range(fit_from, n):
            offset += model[i] - force[i]
        offset /= m
    total = 0.0
    for i in range(fit_from, n):
        r = (model[i] - force[i] - offset) * scale
        if not math.isfinite(r):
            r = _INVALID
        out[i - fit_from] = r
        total += r * r
    return total


@dataclass
class _Prepared:
    """One record as the compiled kernel wants it."""

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    command: np.ndarray
    force: np.ndarray
    fit_from: int
    current: float
    dt: float
    peak_velocity: float

    @property
    def size(self) -> int:
        return self.t.size - self.fit_from


def _prepare(record: TestRecord, warmup_cycles: float, cycles: float | None = None) -> _Prepared:
    """The record for the kernel; with ``cycles``, only its first ``warmup + cycles`` periods."""
    if cycles is not None:
        end = np.searchsorted(
            record.time - record.time[0], (warmup_cycles + cycles) * record.period + 1e-9, "right"
        )
        record = record.with_(
            time=record.time[:end],
            displacement=record.displacement[:end],
            force=record.force[:end],
            velocity=record.v[:end],
        )
    t = np.ascontiguousarray(record.time - record.time[0])
    fit_from = int(np.searchsorted(t, warmup_cycles * record.period))
    if t.size - fit_from < 10:
        raise InputError(
            "warmup_cycles",
            warmup_cycles,
            f"fewer than the record's {record.cycles:.2f} cycles",
            record.source,
        )
    # The model starts at rest at the first sample: y = x[0] in the record's coordinates.
    x = np.ascontiguousarray(record.displacement - record.displacement[0])
    return _Prepared(
        t=t,
        x=x,
        v=np.ascontiguousarray(record.v),
        command=np.full(t.size, record.current),
        force=np.ascontiguousarray(record.force),
        fit_from=fit_from,
        current=record.current,
        dt=float(np.max(np.diff(t))),
        peak_velocity=float(np.max(np.abs(record.v))),
    )


def simulate_record(
    damper: SpencerDamper, record: TestRecord, step_factor: float = 0.5
) -> np.ndarray:
    """The model force [N] of ``damper`` driven by the record's displacement and velocity.

    The model starts at rest at the first sample (internal states ``y = x[0]``, ``z = 0``), as a
    record of the virtual rig does.
    """
    prepared = _prepare(record, 0.0)
    packed = damper.pack()
    substeps = stable_substeps(
        packed, record.current, prepared.dt, prepared.peak_velocity, step_factor
    )
    return prescribed_motion_force(
        packed, prepared.t, prepared.x, prepared.v, prepared.command, substeps
    )


def nrmse(measured: np.ndarray, model: np.ndarray) -> float:
    """Normalised root-mean-square error ``rms(model - measured) / std(measured)``. [-]

    >>> round(nrmse(np.array([1.0, -1.0, 1.0, -1.0]), np.array([1.1, -0.9, 1.1, -0.9])), 3)
    0.1
    """
    f = np.asarray(measured, dtype=float)
    g = np.asarray(model, dtype=float)
    return float(np.sqrt(np.mean((g - f) ** 2)) / np.std(f))


def record_nrmse(
    damper: SpencerDamper,
    record: TestRecord,
    warmup_cycles: float = 1.0,
    fit_offset: bool = False,
) -> float:
    """Force NRMSE of ``damper`` on ``record`` over the samples after ``warmup_cycles``. [-]"""
    model = simulate_record(damper, record)
    keep = record.time - record.time[0] >= warmup_cycles * record.period - 1e-12
    residual = model[keep] - record.force[keep]
    if fit_offset:
        residual = residual - residual.mean()
    return float(np.sqrt(np.mean(residual**2)) / np.std(record.force[keep]))


# ---------------------------------------------------------------------------------------------
# Parameter vectors.


def _shape_to_natural(A: float, n: float, k0: float, yield_disp: float, ratio: float):
    z_max = A * yield_disp
    total = A / z_max**n
    return z_max, k0, total * (1.0 + ratio) / 2.0, total * (1.0 - ratio) / 2.0


def _local_natural(theta: np.ndarray, A: float, n: float) -> dict[str, float]:
    """Per-current vector ``[ln fy, ln c0, ln c1, ln k0, ln z_max/A, ratio]`` -> parameters."""
    fy, c0, c1, k0, yd = np.exp(theta[:5])
    z_max, k0, gamma, beta = _shape_to_natural(A, n, k0, yd, float(theta[5]))
    return {"alpha": fy / z_max, "c0": c0, "c1": c1, "k0": k0, "gamma": gamma, "beta": beta}


def _pack_constants(template: np.ndarray, values: dict[str, float]) -> np.ndarray:
    p = template.copy()
    for i, name in enumerate(CURRENT_PARAMETERS):
        if name in values:
            base = HEADER + i * LAW_ROW
            p[base : base + LAW_ROW] = 0.0
            p[base + 1] = values[name]
    return p


def _template(options: FitOptions, max_input: float) -> SpencerDamper:
    return SpencerDamper(
        alpha=CurrentLaw.constant(1.0),
        c0=CurrentLaw.constant(1.0),
        c1=CurrentLaw.constant(1.0),
        A=CurrentLaw.constant(options.A),
        n=options.n,
        max_input=max_input,
    )


# ---------------------------------------------------------------------------------------------
# Parallel evaluation.


class _Evaluator:
    """Scores packed dampers on a set of prepared records, serially."""

    def __init__(self, records: list[_Prepared], options: FitOptions):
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
            _record_residuals(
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
            return _INVALID**2 * len(indices)
        return float(np.sum(self.residuals(packed, indices) ** 2))


_WORKER: _Evaluator | None = None


def _init_worker(records: list[_Prepared], options: FitOptions) -> None:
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


class _Pool:
    """Evaluates many candidates on ``workers`` threads or processes."""

    def __init__(self, records: list[_Prepared], options: FitOptions):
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


def _least_squares(
    pool: _Pool,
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
            residual, substeps = np.full(size, _INVALID / math.sqrt(size)), None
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


# ---------------------------------------------------------------------------------------------
# Current laws.


def fit_law(currents: np.ndarray, values: np.ndarray, kind: str, degree: int = 1) -> CurrentLaw:
    """Least-squares law of ``kind`` through ``values`` at ``currents`` [A].

    ``polynomial`` of ``degree``, or ``exponential`` ``c0 + c1 (1 - exp(-c2 I))`` (linear in
    ``c0, c1`` for a given rate ``c2``, which is searched over 0.05 to 20 1/A).
    """
    i = np.asarray(currents, dtype=float)
    y = np.asarray(values, dtype=float)
    if kind == "polynomial":
        degree = min(degree, i.size - 1)
        return CurrentLaw("polynomial", tuple(np.polynomial.polynomial.polyfit(i, y, degree)))
    if kind != "exponential":
        raise UnknownNameError("law kind", kind, ("polynomial", "exponential"))

    def linear_part(log_rate: float) -> tuple[float, np.ndarray]:
        basis = np.column_stack([np.ones_like(i), 1.0 - np.exp(-math.exp(log_rate) * i)])
        coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
        return float(np.sum((basis @ coef - y) ** 2)), coef

    grid = np.linspace(math.log(0.05), math.log(20.0), 25)
    best = grid[int(np.argmin([linear_part(g)[0] for g in grid]))]
    found = minimize_scalar(
        lambda g: linear_part(g)[0], bounds=(best - 0.3, best + 0.3), method="bounded"
    )
    coef = linear_part(float(found.x))[1]
    return CurrentLaw("exponential", (float(coef[0]), float(coef[1]), math.exp(found.x)))


def select_law(
    name: str,
    currents: np.ndarray,
    values: np.ndarray,
    kinds: Sequence[str] = ("polynomial", "exponential"),
    max_degree: int = 2,
    max_current: float | None = None,
) -> LawChoice:
    """The law with the smallest AICc among a constant, polynomials and an exponential.

    ``AICc = m ln(RSS / m) + 2 k + 2 k (k + 1) / (m - k - 1)`` with ``m`` currents and ``k``
    coefficients (plain AIC where ``m - k - 1 <= 0``); a law must stay >= 0 (> 0 for ``c0`` and
    ``c1``) over 0..``max_current``, and has at most ``m - 1`` coefficients (a law through every
    point has no residual to judge it by).
    """
    i = np.asarray(currents, dtype=float)
    y = np.asarray(values, dtype=float)
    m = i.size
    top = float(max(i.max(), max_current or 0.0))
    grid = np.linspace(0.0, top, 41)
    floor = (1e-12 * float(np.mean(np.abs(y))) + 1e-300) ** 2 * m
    candidates: list[tuple[str, CurrentLaw]] = [("constant", CurrentLaw.constant(float(y.mean())))]
    if "polynomial" in kinds:
        for degree in range(1, min(max_degree, m - 2) + 1):
            candidates.append((f"polynomial {degree}", fit_law(i, y, "polynomial", degree)))
    if "exponential" in kinds and m >= 4:
        candidates.append(("exponential", fit_law(i, y, "exponential")))
    scores: dict[str, float] = {}
    best: tuple[float, str, CurrentLaw] | None = None
    for label, law in candidates:
        k = len(law.coefficients)
        on_grid = law(grid)
        if np.any(on_grid < 0) or (name in ("c0", "c1") and np.any(on_grid <= 0)):
            continue
        rss = max(float(np.sum((law(i) - y) ** 2)), floor)
        score = m * math.log(rss / m) + 2 * k
        if m - k - 1 > 0:
            score += 2 * k * (k + 1) / (m - k - 1)
        scores[label] = score
        if best is None or score < best[0]:
            best = (score, label, law)
    assert best is not None  # the constant is always admissible
    return LawChoice(name, best[2], scores)


# ---------------------------------------------------------------------------------------------
# The fit.


def fit_records(
    records: Sequence[TestRecord],
    options: FitOptions | None = None,
    progress: Progress | None = None,
    max_input: float | None = None,
    provenance: str = "",
) -> FitResult:
    """Identify a Spencer damper from test records (procedure in the module doc).

    Parameters
    ----------
    records : checked test records, at one or more currents.
    options : fit settings.
    progress : called as ``progress(fraction_done, message)``.
    max_input : the damper's largest current; default the largest record current (at least
        the current of any record). [A]
    provenance : text for the damper's provenance; default a summary of the fit.

    Returns
    -------
    FitResult
    """
    options = options or FitOptions()
    if not records:
        raise InputError("records", 0, "at least one test record")
    for r in records:
        r.check(min_cycles=options.warmup_cycles + 0.5)
    currents = np.array([r.current for r in records])
    levels = np.unique(np.round(currents, 6))
    top = float(max(max_input or 0.0, levels.max(), 1e-3))
    report = progress or (lambda fraction, message: None)
    prepared = [_prepare(r, options.warmup_cycles) for r in records]
    # The global search scores the first cycles after the warm-up only (cheaper); the local
    # stages see whole records. Record j's short copy is number n + j.
    prepared += [_prepare(r, options.warmup_cycles, options.global_cycles) for r in records]
    short = len(records)
    pool = _Pool(prepared, options)
    seconds: dict[str, float] = {}
    try:
        template = _template(options, top).pack()
        rng = np.random.default_rng(options.seed)

        # Stage 1: per current, global then local.
        clock = time.perf_counter()
        local: dict[float, np.ndarray] = {}
        previous: np.ndarray | None = None
        for k, level in enumerate(levels):
            report(0.6 * k / levels.size, f"global search at {level:g} A")
            indices = [j for j, c in enumerate(currents) if abs(c - level) < 1e-6]
            lower, upper = _local_bounds([records[j] for j in indices])
            theta = _global_local(
                pool, template, options, indices, short, lower, upper, previous, rng
            )
            local[float(level)] = theta
            previous = theta
        seconds["per-current"] = time.perf_counter() - clock

        # Stage 2: shared loop shape, then the current-dependent parameters again.
        clock = time.perf_counter()
        report(0.6, "shared loop shape")
        stack = np.array(list(local.values()))
        shared_theta = np.median(stack, axis=0)
        fixed = [name for name in ("c0", "c1", "k0") if name not in options.current_dependent]
        per_current: dict[float, dict[str, float]] = {}
        for level, theta in local.items():
            indices = [j for j, c in enumerate(currents) if abs(c - level) < 1e-6]
            free = [0, 1, 2, 3]
            start = theta.copy()
            start[4:] = shared_theta[4:]
            for name in fixed:
                j = {"c0": 1, "c1": 2, "k0": 3}[name]
                free.remove(j)
                start[j] = shared_theta[j]
            if "alpha" not in options.current_dependent:
                free.remove(0)
                start[0] = shared_theta[0]
            lower, upper = _local_bounds([records[j] for j in indices])
            theta = (
                _refit_subset(pool, template, options, indices, start, free, lower, upper)
                if free
                else start
            )
            values = _local_natural(theta, options.A, options.n)
            values["fy"] = float(math.exp(theta[0]))
            per_current[level] = values
        seconds["shared shape"] = time.perf_counter() - clock

        # Stage 3: current laws (for fy = alpha z_max, c0, c1, k0).
        clock = time.perf_counter()
        report(0.7, "current laws")
        law_levels = np.array(sorted(per_current))
        laws: dict[str, LawChoice] = {}
        for name in ("alpha", "c0", "c1", "k0"):
            key = "fy" if name == "alpha" else name
            series = np.array([per_current[level][key] for level in law_levels])
            if name in options.current_dependent and law_levels.size > 1:
                laws[name] = select_law(
                    name, law_levels, series, options.law_kinds, options.max_degree, top
                )
            else:
                laws[name] = LawChoice(name, CurrentLaw.constant(float(np.median(series))), {})
        seconds["laws"] = time.perf_counter() - clock

        # Stage 4: joint refinement of all law coefficients and the shared shape.
        clock = time.perf_counter()
        report(0.75, "joint refinement")
        joint = _Joint(laws, shared_theta, options, top)
        all_indices = list(range(len(records)))
        coefficient_std: dict[str, tuple[float, ...]] = {}
        theta = joint.theta0
        if options.joint:
            solution = _least_squares(
                pool,
                joint.pack_or_none(template),
                joint.theta0,
                joint.lower,
                joint.upper,
                joint.scale,
                all_indices,
                options.max_nfev,
            )
            theta = solution.x
            coefficient_std = joint.standard_errors(solution)
        damper = joint.damper(theta, provenance)
        seconds["joint"] = time.perf_counter() - clock

        clock = time.perf_counter()
        report(0.95, "scores")
        errors = np.array(
            [record_nrmse(damper, r, options.warmup_cycles, options.fit_offset) for r in records]
        )
        sensitivity = _sensitivity(damper, records, options, errors)
        seconds["report"] = time.perf_counter() - clock
        evaluations = pool.count + len(records) * (1 + len(sensitivity))
    finally:
        pool.close()
    chosen = {name: laws[name] for name in options.current_dependent}
    for name, choice in chosen.items():
        chosen[name] = LawChoice(name, getattr(damper, name), choice.scores)
    result = FitResult(
        damper=damper,
        labels=[r.label for r in records],
        currents=currents,
        frequencies=np.array([r.frequency for r in records]),
        nrmse=errors,
        per_current=per_current,
        laws=chosen,
        coefficient_std=coefficient_std,
        sensitivity=sensitivity,
        stage_seconds=seconds,
        evaluations=evaluations,
    )
    if not provenance:
        result.damper = damper.with_(provenance=_provenance(result))
    report(1.0, "done")
    return result


def _provenance(result: FitResult) -> str:
    frequencies = ", ".join(f"{f:g}" for f in sorted(set(result.frequencies.tolist())))
    currents = ", ".join(f"{c:g}" for c in sorted(set(result.currents.tolist())))
    return (
        f"Identified by cargoride.damper.identify.fit_records from {len(result.labels)} records "
        f"({frequencies} Hz; {currents} A); force NRMSE mean {100 * result.nrmse.mean():.2f} %, "
        f"max {100 * result.nrmse.max():.2f} %."
    )


def _local_bounds(records: list[TestRecord]) -> tuple[np.ndarray, np.ndarray]:
    """Search box of the per-current vector, scaled by the records' force, speed, amplitude."""
    force = max(float(np.max(np.abs(r.force))) for r in records)
    speed = max(float(np.max(np.abs(r.v))) for r in records)
    amplitude = max(float(r.amplitude or 0.0) for r in records)
    damping = force / speed
    lower = np.log(
        [0.01 * force, 0.01 * damping, 0.1 * damping, 1e-3 * force / amplitude, 5e-4 * amplitude]
    )
    upper = np.log(
        [1.5 * force, 3.0 * damping, 1e3 * damping, 1.0 * force / amplitude, 0.3 * amplitude]
    )
    return np.append(lower, -1.0), np.append(upper, 1.0)


def _global_local(
    pool: _Pool,
    template: np.ndarray,
    options: FitOptions,
    indices: list[int],
    short: int,
    lower: np.ndarray,
    upper: np.ndarray,
    previous: np.ndarray | None,
    rng: np.random.Generator,
) -> np.ndarray:
    short_indices = [short + j for j in indices]

    def population_cost(thetas: np.ndarray) -> np.ndarray:
        packs = [_pack_local(template, options, th) for th in thetas.T]
        return pool.costs(packs, short_indices)

    x0 = None if previous is None else np.clip(previous, lower, upper)
    found = differential_evolution(
        population_cost,
        list(zip(lower, upper, strict=True)),
        popsize=options.popsize,
        maxiter=options.maxiter,
        tol=options.tol,
        init="latinhypercube",
        mutation=(0.5, 1.0),
        recombination=0.7,
        rng=rng,
        polish=False,
        vectorized=True,
        updating="deferred",
        x0=x0,
    )
    return _refit_subset(pool, template, options, indices, found.x, list(range(6)), lower, upper)


def _pack_local(template: np.ndarray, options: FitOptions, theta: np.ndarray) -> np.ndarray:
    return _pack_constants(template, _local_natural(theta, options.A, options.n))


def _refit_subset(
    pool: _Pool,
    template: np.ndarray,
    options: FitOptions,
    indices: list[int],
    theta: np.ndarray,
    free: list[int],
    lower: np.ndarray,
    upper: np.ndarray,
) -> np.ndarray:
    """Least squares over the entries ``free`` of a per-current vector."""
    base = theta.copy()

    def to_pack(sub: np.ndarray) -> np.ndarray:
        full = base.copy()
        full[free] = sub
        return _pack_local(template, options, full)

    lo = np.minimum(lower[free], base[free])
    hi = np.maximum(upper[free], base[free])
    solution = _least_squares(
        pool, to_pack, base[free], lo, hi, np.ones(len(free)), indices, options.max_nfev
    )
    out = base.copy()
    out[free] = solution.x
    return out


class _Joint:
    """The joint vector: law coefficients of ``fy = alpha z_max``, c0, c1, k0, then the shape
    ``ln(z_max / A)`` and ``(gamma - beta) / (gamma + beta)``."""

    def __init__(
        self,
        laws: dict[str, LawChoice],
        shared_theta: np.ndarray,
        options: FitOptions,
        max_input: float,
    ):
        self.options = options
        self.max_input = max_input
        self.kinds = {name: laws[name].law.kind for name in LAWS_FITTED}
        self.sizes = {name: len(laws[name].law.coefficients) for name in LAWS_FITTED}
        theta, lower, upper, scale = [], [], [], []
        for name in LAWS_FITTED:
            c = laws[name].law.coefficients
            magnitude = max(abs(c[0]), abs(c[1]) if len(c) > 1 else 0.0, 1e-12)
            for j, value in enumerate(c):
                theta.append(value)
                if self.kinds[name] == "exponential" and j == 2:
                    lower.append(1e-3)
                    upper.append(100.0)
                    scale.append(max(value, 0.1))
                else:
                    lower.append(-np.inf)
                    upper.append(np.inf)
                    scale.append(
                        magnitude / max_input ** (j if self.kinds[name] == "polynomial" else 0)
                    )
        theta += [shared_theta[4], shared_theta[5]]
        lower += [shared_theta[4] - 5.0, -1.0]
        upper += [shared_theta[4] + 5.0, 1.0]
        scale += [1.0, 0.5]
        self.theta0 = np.array(theta)
        self.lower = np.array(lower)
        self.upper = np.array(upper)
        self.scale = np.array(scale)
        self.grid = np.linspace(0.0, max_input, 21)

    def laws(self, theta: np.ndarray) -> dict[str, CurrentLaw]:
        out = {}
        start = 0
        for name in LAWS_FITTED:
            size = self.sizes[name]
            out[name] = CurrentLaw(self.kinds[name], tuple(theta[start : start + size]))
            start += size
        return out

    def parts(self, theta: np.ndarray) -> tuple[dict[str, CurrentLaw], float, float, float]:
        laws = self.laws(theta)
        yd, ratio = float(math.exp(theta[-2])), float(theta[-1])
        z_max, _, gamma, beta = _shape_to_natural(self.options.A, self.options.n, 0.0, yd, ratio)
        fy = laws["alpha"]
        scale = [1.0 / z_max] * len(fy.coefficients)
        if fy.kind == "exponential":
            scale[2] = 1.0
        laws["alpha"] = CurrentLaw(
            fy.kind, tuple(c * s for c, s in zip(fy.coefficients, scale, strict=True))
        )
        return laws, z_max, gamma, beta

    def admissible(self, laws: dict[str, CurrentLaw]) -> bool:
        for name, law in laws.items():
            values = law(self.grid)
            if not np.all(np.isfinite(values)):
                return False
            if np.any(values < 0) or (name in ("c0", "c1") and np.any(values <= 0)):
                return False
        return True

    def pack_or_none(self, template: np.ndarray) -> Callable[[np.ndarray], np.ndarray | None]:
        def to_pack(theta: np.ndarray) -> np.ndarray | None:
            laws, _, gamma, beta = self.parts(theta)
            if not self.admissible(laws):
                return None
            p = _pack_constants(template, {"gamma": gamma, "beta": beta})
            for i, name in enumerate(CURRENT_PARAMETERS):
                if name in laws:
                    p[HEADER + i * LAW_ROW : HEADER + (i + 1) * LAW_ROW] = laws[name].row()
            return p

        return to_pack

    def damper(self, theta: np.ndarray, provenance: str) -> SpencerDamper:
        laws, _, gamma, beta = self.parts(theta)
        return SpencerDamper(
            **laws,  # type: ignore[arg-type]
            gamma=CurrentLaw.constant(gamma),
            beta=CurrentLaw.constant(beta),
            A=CurrentLaw.constant(self.options.A),
            n=self.options.n,
            max_input=self.max_input,
            provenance=provenance,
        )

    def standard_errors(self, solution: OptimizeResult) -> dict[str, tuple[float, ...]]:
        """Standard errors of the law coefficients (fy's are converted to alpha's)."""
        jac = solution.jac
        dof = max(jac.shape[0] - jac.shape[1], 1)
        s2 = float(np.sum(solution.fun**2)) / dof
        try:
            cov = np.linalg.pinv(jac.T @ jac) * s2
        except np.linalg.LinAlgError:
            return {}
        std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        laws, z_max, _, _ = self.parts(solution.x)
        out = {}
        start = 0
        for name in LAWS_FITTED:
            size = self.sizes[name]
            values = std[start : start + size].copy()
            if name == "alpha":
                values[: 2 if self.kinds[name] == "exponential" else size] /= z_max
            out[name] = tuple(float(v) for v in values)
            start += size
        return out


def _sensitivity(
    damper: SpencerDamper,
    records: Sequence[TestRecord],
    options: FitOptions,
    base: np.ndarray,
) -> dict[str, float]:
    """Mean NRMSE change when one parameter's law is scaled by 1 %."""
    out = {}
    for name in FITTED:
        law = getattr(damper, name)
        scaled = list(law.coefficients)
        count = 2 if law.kind == "exponential" else len(scaled)
        for j in range(count):
            scaled[j] *= 1.01
        changed = damper.with_(**{name: CurrentLaw(law.kind, tuple(scaled))})
        errors = [
            record_nrmse(changed, r, options.warmup_cycles, options.fit_offset) for r in records
        ]
        out[name] = float(np.mean(errors) - np.mean(base))
    return out
