"""The four stages of :func:`fit_records` (see :mod:`cargoride.damper.identify`)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence

import numpy as np
from scipy.optimize import (
    OptimizeResult,
    differential_evolution,
)

from cargoride.damper.identify.laws import select_law
from cargoride.damper.identify.options import (
    FITTED,
    LAWS_FITTED,
    FitOptions,
    FitResult,
    LawChoice,
    Progress,
)
from cargoride.damper.identify.parallel import EvaluationPool, parallel_least_squares
from cargoride.damper.identify.parameters import (
    local_natural,
    pack_constants,
    shape_to_natural,
    template_damper,
)
from cargoride.damper.identify.residuals import prepare_record, record_nrmse
from cargoride.damper.records import TestRecord
from cargoride.damper.spencer import (
    CURRENT_PARAMETERS,
    HEADER,
    LAW_ROW,
    CurrentLaw,
    SpencerDamper,
)
from cargoride.errors import InputError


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
    prepared = [prepare_record(r, options.warmup_cycles) for r in records]
    # The global search scores the first cycles after the warm-up only (cheaper); the local
    # stages see whole records. Record j's short copy is number n + j.
    prepared += [prepare_record(r, options.warmup_cycles, options.global_cycles) for r in records]
    short = len(records)
    pool = EvaluationPool(prepared, options)
    seconds: dict[str, float] = {}
    try:
        template = template_damper(options, top).pack()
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
            values = local_natural(theta, options.A, options.n)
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
            solution = parallel_least_squares(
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
    pool: EvaluationPool,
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

    # strictly inside the box: scipy rejects an x0 on a bound after its own rescaling
    inset = 1e-9 * (upper - lower)
    x0 = None if previous is None else np.clip(previous, lower + inset, upper - inset)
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
    return pack_constants(template, local_natural(theta, options.A, options.n))


def _refit_subset(
    pool: EvaluationPool,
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
    solution = parallel_least_squares(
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
                        magnitude / max_input ** (0 if self.kinds[name] == "exponential" else j)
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
        z_max, _, gamma, beta = shape_to_natural(self.options.A, self.options.n, 0.0, yd, ratio)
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
            p = pack_constants(template, {"gamma": gamma, "beta": beta})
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
