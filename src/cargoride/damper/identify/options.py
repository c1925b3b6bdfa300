"""Settings and results of the identification (:func:`cargoride.damper.identify.fit_records`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from cargoride.damper.spencer import (
    CURRENT_PARAMETERS,
    LAW_KINDS,
    CurrentLaw,
    SpencerDamper,
    parameter_units,
)
from cargoride.errors import InputError, UnknownNameError, check_non_negative, check_positive

FITTED = ("alpha", "c0", "c1", "k0", "gamma", "beta")
LAWS_FITTED = ("alpha", "c0", "c1", "k0")  # parameters that may get a current law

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
    law_kinds : law families to try: ``"polynomial"``, ``"exponential"``, ``"clamped"``
        (a polynomial held at 0 below its root: a field force with a threshold).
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
    law_kinds: tuple[str, ...] = LAW_KINDS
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
            if kind not in LAW_KINDS:
                raise UnknownNameError("law kind", kind, LAW_KINDS)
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
        lines.append("laws (I: coil current [A]):")
        units = parameter_units()
        for name in CURRENT_PARAMETERS:
            law = getattr(self.damper, name)
            std = self.coefficient_std.get(name)
            coefficients = ", ".join(f"{c:.6g}" for c in law.coefficients)
            err = f"  (std {', '.join(f'{s:.3g}' for s in std)})" if std else ""
            lines.append(
                f"  {name:6s} = {law.formula()} [{units[name]}]   "
                f"({law.kind}, coefficients [{coefficients}]){err}"
            )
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
