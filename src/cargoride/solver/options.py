"""Integrator settings: :class:`SolverOptions`, checked when made, and the compiled
integrator's settings vector they give for a run."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cargoride.errors import InputError, UnknownNameError, check_positive
from cargoride.solver.dopri5 import solver_settings
from cargoride.solver.reference import SCIPY_METHODS

METHODS = ("dopri5", *[f"scipy-{m}" for m in SCIPY_METHODS])


@dataclass(frozen=True)
class SolverOptions:
    """Integrator settings.

    Parameters
    ----------
    method : ``"dopri5"`` (compiled, default) or ``"scipy-RK45"``, ``"scipy-Radau"``, ...
    rtol : relative tolerance.
    atol_scale : multiplies the per-state absolute tolerances of
        :func:`cargoride.solver.system.default_atol` (1e-9 m, 1e-8 m/s, ...).
    max_step : longest step [s]; ``None`` takes 5 ms or a quarter of the road's shortest
        feature, whichever is shorter.
    first_step : first trial step. [s]
    fixed_step : take every step at ``max_step`` without error control (convergence studies).
    divergence_limit : a state beyond this magnitude stops the run as diverged. [SI]
    max_steps : step budget; ``None`` allows 200 000 steps per simulated second (a mean step of
        5 us), enough for any model an explicit method suits, so that a too-stiff model stops
        in seconds with an error instead of running for hours.
    rhs : ``"compiled"`` or ``"numpy"`` (scipy methods only: the readable reference).
    """

    method: str = "dopri5"
    rtol: float = 1e-6
    atol_scale: float = 1.0
    max_step: float | None = None
    first_step: float = 1e-4
    fixed_step: bool = False
    divergence_limit: float = 1e3
    max_steps: int | None = None
    rhs: str = "compiled"

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise UnknownNameError("solver.method", self.method, METHODS)
        check_positive("solver.rtol", self.rtol)
        check_positive("solver.atol_scale", self.atol_scale)
        if self.max_step is not None:
            check_positive("solver.max_step", self.max_step)
        check_positive("solver.first_step", self.first_step)
        check_positive("solver.divergence_limit", self.divergence_limit)
        if self.rhs not in ("compiled", "numpy"):
            raise UnknownNameError("solver.rhs", self.rhs, ("compiled", "numpy"))
        if self.max_steps is not None:
            whole = isinstance(self.max_steps, int | np.integer) and not isinstance(
                self.max_steps, bool
            )
            if not (whole and self.max_steps >= 1):
                raise InputError("solver.max_steps", self.max_steps, "a whole number >= 1")
            if self.method != "dopri5":
                raise InputError(
                    "solver.max_steps", self.max_steps,
                    f"not set for method {self.method!r}: the step budget is the compiled "
                    "'dopri5' method's (scipy's solve_ivp has none)",
                )  # fmt: skip

    def step_budget(self, duration: float) -> int:
        """Most steps allowed for a run of ``duration`` [s]."""
        if self.max_steps is not None:
            return int(self.max_steps)
        return int(200_000 * duration) + 10_000

    def settings(self, duration: float, h_max: float) -> np.ndarray:
        """The compiled integrator's settings vector for a run of ``duration`` [s] with maximum
        step ``h_max`` [s] (:func:`cargoride.solver.dopri5.solver_settings`)."""
        return solver_settings(
            float(duration),
            self.rtol,
            h_max,
            self.first_step,
            self.fixed_step,
            self.divergence_limit,
            self.step_budget(duration),
        )

    def step_limit(self, shortest_feature: float) -> float:
        """The longest step [s]: ``max_step`` as given for fixed steps, else capped."""
        if self.fixed_step:
            if self.max_step is None:
                raise InputError("solver.max_step", None, "a step [s] when fixed_step is set")
            return self.max_step
        limit = min(5e-3, 0.25 * shortest_feature)
        return limit if self.max_step is None else min(self.max_step, limit)


__all__ = ["METHODS", "SolverOptions"]
