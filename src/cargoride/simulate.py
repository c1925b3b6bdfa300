"""One scenario -> one result: build the model, compile the road, integrate, measure.

>>> from cargoride.presets.paper import paper_configuration
>>> from cargoride.road import BumpRoad
>>> result = simulate(paper_configuration("A"), BumpRoad(), current=0.5, duration=4.0)
>>> result.ok
True
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from cargoride import __version__
from cargoride.errors import InputError, SimulationError, UnknownNameError, check_positive
from cargoride.results import Result, build_dataset
from cargoride.road import Road
from cargoride.solver.dopri5 import (
    N_STATS,
    STATUS_MESSAGES,
    STEP_UNDERFLOW,
    SUCCESS,
    TOO_MANY_STEPS,
    integrate,
    solver_settings,
)
from cargoride.solver.kernel import N_STATE, outputs
from cargoride.solver.reference import SCIPY_METHODS, solve_scipy
from cargoride.solver.system import STATE_NAMES, default_atol, initial_state, pack_system
from cargoride.vehicle.assembly import VehicleModel, build_model
from cargoride.vehicle.parameters import CORNERS, TruckConfiguration

MAX_SAMPLES = 10_000_000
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


def damper_commands(
    current: float | list[float] | tuple[float, ...], model: VehicleModel
) -> np.ndarray:
    """Commanded current of each damper, corner order, checked against the dampers' range. [A]"""
    given = np.asarray(current, dtype=float)
    if given.shape not in ((), (1,), (4,)):
        raise InputError("current", current, "one value or four (fl, fr, rl, rr) [A]")
    values = np.broadcast_to(given, (4,)).copy()
    for corner, value, damper in zip(("fl", "fr", "rl", "rr"), values, model.dampers, strict=True):
        if not np.isfinite(value) or value < 0 or value > damper.max_input:
            raise InputError(
                f"current[{corner}]",
                float(value),
                f"0 .. {damper.max_input} {damper.input_unit} (the damper's max_input)",
            )
    return values


def simulate(
    configuration: TruckConfiguration | VehicleModel,
    road: Road,
    current: float | list[float] | tuple[float, ...] = 0.0,
    duration: float = 10.0,
    sample_rate: float = 1000.0,
    solver: SolverOptions | None = None,
    scenario: dict[str, Any] | None = None,
    throw: bool = True,
) -> Result:
    """Simulate the truck on ``road`` with constant damper ``current`` [A] for ``duration`` [s].

    Outputs are sampled at ``sample_rate`` [Hz]. On a numerical failure a
    :class:`~cargoride.errors.SimulationError` carrying the partial result is raised, or with
    ``throw=False`` the partial result is returned with ``status = "failed"``.
    """
    solver = solver or SolverOptions()
    check_positive("duration", duration)
    check_positive("sample_rate", sample_rate)
    model = configuration if isinstance(configuration, VehicleModel) else build_model(configuration)
    command = damper_commands(current, model)
    compiled = road.compile(model.wheelbase, duration)
    system = pack_system(model, compiled, command)
    x0 = initial_state(command)
    check_samples(duration, sample_rate)
    n_out = int(np.floor(duration * sample_rate + 1e-9)) + 1
    t_out = np.arange(n_out) / sample_rate
    atol = default_atol(solver.atol_scale)
    h_max = solver.step_limit(compiled.shortest_feature)
    if solver.method == "dopri5":
        x_out, stats, filled = integrate(
            system,
            x0,
            t_out,
            solver.settings(duration, h_max),
            atol,
            np.ascontiguousarray(compiled.breakpoints, dtype=float),
        )
    else:
        x_out, stats, filled = _run_scipy(
            system, x0, t_out, duration, solver, atol, h_max, compiled.breakpoints
        )
    status = int(stats[0])
    keep = slice(0, filled)
    t_kept, x_kept = t_out[keep], np.ascontiguousarray(x_out[keep])
    n = t_kept.size
    acc, force = np.empty((n, 10)), np.empty((n, 4))
    stroke, velocity = np.empty((n, 4)), np.empty((n, 4))
    h, hd = np.empty((n, 4)), np.empty((n, 4))
    outputs(t_kept, x_kept, system, acc, force, stroke, velocity, h, hd)
    warnings = _warnings(model, stroke, h, x_kept)
    attrs = {
        "cargoride_version": __version__,
        "scenario": json.dumps(scenario or {}, default=str),
        "configuration": configuration_summary(model),
        "road": compiled.description,
        "solver": json.dumps(asdict(solver)),
        "status": "success" if status == SUCCESS else "failed",
        "message": status_message(status, float(stats[6]), _state_name(stats), int(stats[1])),
        "steps": int(stats[1]),
        "rejected_steps": int(stats[2]),
        "rhs_calls": int(stats[3]),
        "min_step": float(stats[4]) if n > 1 else 0.0,
        "max_step_taken": float(stats[5]),
        "max_step_allowed": h_max,
        "warnings": json.dumps(warnings),
        "notes": json.dumps(model.notes),
        "tyre_stiffness": model.config.truck.tyre_stiffness,
    }
    data = build_dataset(
        t_kept,
        x_kept,
        acc,
        force,
        stroke,
        velocity,
        h,
        hd,
        model.item_rows(),
        list(model.items),
        model.static_tyre_load(),
        attrs,
    )
    result = Result(data)
    if status != SUCCESS and throw:
        raise SimulationError(str(attrs["message"]), float(stats[6]), _state_name(stats), result)
    return result


def _state_name(stats: np.ndarray) -> str:
    index = int(stats[7])
    return STATE_NAMES[index] if 0 <= index < N_STATE else "unknown"


def status_message(status: int, fail_time: float, state: str, steps: int) -> str:
    """The message of a run's solver ``status``; a failure names its time [s] and state."""
    if status == SUCCESS:
        return STATUS_MESSAGES[SUCCESS]
    message = (
        f"{STATUS_MESSAGES[status]} at t = {fail_time:.6g} s (state {state}); "
        "the result holds the samples computed before the failure"
    )
    if status in (TOO_MANY_STEPS, STEP_UNDERFLOW) and steps > 0:
        message += (
            f". The mean step was {fail_time / steps:.3g} s: the model is probably too stiff "
            "for the explicit method (check for extreme masses or stiffnesses), or use "
            "solver.method = 'scipy-Radau'"
        )
    return message


def _run_scipy(system, x0, t_out, duration, solver, atol, h_max, breakpoints):  # type: ignore[no-untyped-def]
    sol = solve_scipy(
        system,
        x0,
        t_out,
        float(duration),
        method=solver.method.removeprefix("scipy-"),
        rtol=solver.rtol,
        atol=atol,
        max_step=h_max,
        breakpoints=breakpoints,
        rhs_kind=solver.rhs,
    )
    x_out = np.full((t_out.size, N_STATE), np.nan)
    x_out[: sol.y.shape[1]] = sol.y.T
    stats = np.zeros(N_STATS)
    stats[0] = SUCCESS if sol.status == 0 else 1
    stats[3] = sol.nfev
    stats[6] = sol.t[-1] if sol.t.size else 0.0
    stats[7] = -1
    return x_out, stats, sol.y.shape[1]


def check_samples(duration: float, sample_rate: float) -> None:
    """Refuse a run of more than ``MAX_SAMPLES`` output samples (before memory runs out)."""
    if duration * sample_rate > MAX_SAMPLES:
        raise InputError(
            "duration * sample_rate",
            duration * sample_rate,
            f"at most {MAX_SAMPLES:.0e} output samples ({MAX_SAMPLES * 8 * 100 / 1e9:.0f} GB of "
            "channels); lower the sample_rate or split the run",
        )


def _warnings(model: VehicleModel, stroke: np.ndarray, h: np.ndarray, x: np.ndarray) -> list[str]:
    peak_stroke = np.max(np.abs(stroke), axis=0) if stroke.size else np.zeros(4)
    static = model.static_tyre_load()
    kt = model.config.truck.tyre_stiffness
    tensile = static - kt * (x[:, :4] - h) < 0
    lift_off = [int(np.argmax(wheel)) if wheel.any() else None for wheel in tensile.T]
    angles = {name: float(np.max(np.abs(x[:, i]))) if x.size else 0.0 for name, i in
              (("theta_p", 8), ("phi_p", 9))}  # fmt: skip
    return simulation_warnings(model, peak_stroke, lift_off, angles)


def simulation_warnings(
    model: VehicleModel,
    peak_stroke: Iterable[float],
    lift_off: Iterable[int | None],
    peak_angles: Mapping[str, float] | None = None,
) -> list[str]:
    """The warnings of a run: a damper stroke beyond its limit, a tyre that would lift off, a
    pallet angle beyond the small-angle model (:func:`small_angle_warnings`).

    Parameters
    ----------
    model : the simulated model (the dampers' stroke limits).
    peak_stroke : peak |stroke| of each damper, corner order. [m]
    lift_off : for each tyre, the first output sample at which its force would be tensile
        (``static load - kt (z_wheel - h) < 0``), or ``None``.
    peak_angles : peak |angle| by coordinate name (``theta_p``, ``phi_p``). [rad]
    """
    out = small_angle_warnings(peak_angles or {})
    for corner, peak, damper in zip(CORNERS, peak_stroke, model.dampers, strict=True):
        if peak > damper.stroke:
            out.append(
                f"damper {corner}: stroke {peak * 1000:.1f} mm exceeds its +-"
                f"{damper.stroke * 1000:.0f} mm"
            )
    for corner, first in zip(CORNERS, lift_off, strict=True):
        if first is not None:
            out.append(
                f"tyre {corner}: the tyre force would be tensile (wheel leaves the road) "
                f"from sample {first}; the linear tyre model does not represent lift-off"
            )
    return out


SMALL_ANGLE_LIMIT = 0.1
"""Largest pallet pitch or roll the linear model is trusted at without a warning [rad]
(5.7 degrees): there ``cos`` and ``sin`` differ from their small-angle forms 1 and the angle by
0.5 % and 0.17 %; at the paper's 0.28 rad on the ISO road by 3.9 % and 1.3 %."""
ANGLE_NAMES = {"theta_p": "pallet pitch", "phi_p": "pallet roll"}


def small_angle_warnings(peak_angles: Mapping[str, float]) -> list[str]:
    """A warning for each angle of ``peak_angles`` (peak |angle| [rad] by coordinate name)
    beyond :data:`SMALL_ANGLE_LIMIT`: the model's kinematics are linearised (MODEL.md §2)."""
    out = []
    for name, peak in peak_angles.items():
        if peak > SMALL_ANGLE_LIMIT:
            out.append(
                f"{ANGLE_NAMES.get(name, name)} {name} reaches {peak:.3g} rad "
                f"({math.degrees(peak):.1f} deg), beyond the small-angle model's "
                f"{SMALL_ANGLE_LIMIT:g} rad ({math.degrees(SMALL_ANGLE_LIMIT):.1f} deg): its "
                f"linearised kinematics are off by up to {100 * (1 - math.cos(peak)):.1f} % "
                "(1 - cos) there"
            )
    return out


def configuration_summary(model: VehicleModel) -> str:
    """A JSON summary of the assembled model (masses, centre of mass, dampers' provenance)."""
    cfg = model.config
    return json.dumps(
        {
            "name": cfg.name,
            "geometry": cfg.geometry,
            "pallet_mass": model.pallet_mass.mass,
            "pallet_centre_of_mass": model.pallet_centre_of_mass,
            "cargo": [asdict(item) for item in cfg.cargo],
            "damper": cfg.secondary.dampers[0].provenance,
            "static_sag": model.static_sag(),
        },
        default=str,
    )


__all__ = [
    "METHODS",
    "SolverOptions",
    "simulate",
    "simulation_warnings",
    "small_angle_warnings",
    "status_message",
]
