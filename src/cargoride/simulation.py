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
import re
from collections.abc import Iterable, Mapping
from dataclasses import asdict
from typing import Any

import numpy as np

from cargoride.control import ControlLaw
from cargoride.errors import InputError, RunInterrupted, SimulationError
from cargoride.results import Result, build_dataset, file_attrs
from cargoride.road import Road
from cargoride.solver.batch_loops import Histories
from cargoride.solver.case import Current, PreparedCase, check_truck, output_times, prepare_case
from cargoride.solver.dopri5 import N_STATS, integrate
from cargoride.solver.interrupt import interruptible, run_compiled
from cargoride.solver.kernel import N_RECORD, N_STATE, outputs
from cargoride.solver.options import METHODS, SolverOptions
from cargoride.solver.reference import solve_scipy
from cargoride.solver.status import Status, status_attrs
from cargoride.solver.system import STATE_NAMES, default_atol
from cargoride.vehicle.assembly import VehicleModel
from cargoride.vehicle.parameters import CORNERS, TruckConfiguration
from cargoride.version import __version__


def simulate(
    configuration: TruckConfiguration | VehicleModel,
    road: Road,
    current: Current = 0.0,
    *,
    duration: float = 10.0,
    sample_rate: float = 1000.0,
    solver: SolverOptions | None = None,
    scenario: dict[str, Any] | None = None,
    throw: bool = True,
    control: ControlLaw | None = None,
) -> Result:
    """Simulate the truck on ``road`` with constant damper ``current`` for ``duration``.

    Parameters
    ----------
    configuration : the truck configuration, or its assembled model.
    road : the road (bump, harmonic, ISO 8608, measured, four-post rig).
    current : damper input, one value or four (corner order), in the dampers' ``input_unit``.
        [A or V]
    duration : simulated time. [s]
    sample_rate : output rate. [Hz]
    solver : integrator settings (default :class:`SolverOptions`).
    scenario : the resolved scenario, kept in the result's attributes.
    throw : on a numerical failure raise :class:`~cargoride.errors.SimulationError` carrying
        the partial result; with ``False`` return the partial result (``ok`` false). Ctrl-C
        during the integration (compiled or scipy's) raises
        :class:`~cargoride.errors.RunInterrupted` (a ``KeyboardInterrupt``) carrying the
        partial result (status ``INTERRUPTED``) whatever ``throw`` says.
    control : the dampers' semi-active control law (:class:`~cargoride.control.ControlLaw`);
        default the constant ``current``, which is then the initial command of a law.

    Returns
    -------
    Result
        The Dataset of :mod:`cargoride.results` over the output times computed.
    """
    check_truck(configuration)
    solver = solver or SolverOptions()
    t_out = output_times(duration, sample_rate)
    case = prepare_case(
        configuration, road, current, duration=duration, solver=solver, control=control
    )
    if case.control.switching and solver.method != "dopri5":
        raise InputError(
            "solver.method", solver.method, "dopri5 with a control law (its sample-and-hold)"
        )
    model = case.model
    atol = default_atol(solver.atol_scale)
    if solver.method == "dopri5":
        with interruptible() as abort:
            x_out, stats, filled = run_compiled(
                integrate, case.system, case.x0, t_out, case.settings, atol, case.breakpoints, abort
            )
    else:  # Python code: SIGINT only sets the flag, which stops solve_ivp after its step
        with interruptible(deferred=True) as abort:
            x_out, stats, filled = _run_scipy(case, t_out, solver, atol, abort)
    status = Status(int(stats[0]))
    keep = slice(0, filled)
    t_kept, x_kept = t_out[keep], np.ascontiguousarray(x_out[keep])
    n = t_kept.size
    acc, force = np.empty((n, 10)), np.empty((n, 4))
    stroke, velocity = np.empty((n, 4)), np.empty((n, 4))
    h, hd = np.empty((n, 4)), np.empty((n, 4))
    outputs(t_kept, x_kept, case.system, acc, force, stroke, velocity, h, hd)
    warnings = _warnings(model, t_kept, stroke, h, x_kept)
    attrs = {
        **file_attrs(f"cargoride run: {model.config.name} on {case.road}"),
        "cargoride_version": __version__,
        "scenario": json.dumps(scenario or {}, default=str),
        "configuration": configuration_summary(model),
        "road": case.road,
        "solver": json.dumps(asdict(solver)),
        "control": json.dumps(case.control.attrs()),
        "message": status_message(status, float(stats[6]), _state_name(stats), int(stats[1])),
        "steps": int(stats[1]),
        "rejected_steps": int(stats[2]),
        "rhs_calls": int(stats[3]),
        "min_step": float(stats[4]) if n > 1 else 0.0,
        "max_step_taken": float(stats[5]),
        "max_step_allowed": case.h_max,
        "warnings": json.dumps(warnings),
        "notes": json.dumps(model.notes),
    }
    data = build_dataset(
        t_kept, Histories(x_kept, acc, force, stroke, velocity, h, hd), model, attrs
    )
    data["status"] = ((), int(status), status_attrs())
    result = Result(data)
    if status is Status.INTERRUPTED:
        raise RunInterrupted(str(attrs["message"]), float(stats[6]), result)
    if not status.ok and throw:
        raise SimulationError(str(attrs["message"]), float(stats[6]), _state_name(stats), result)
    return result


def _state_name(stats: np.ndarray) -> str:
    index = int(stats[7])
    return STATE_NAMES[index] if 0 <= index < N_STATE else "unknown"


def status_message(status: int, fail_time: float, state: str, steps: int) -> str:
    """The message of a run's solver ``status``; a failure names its time [s] and state."""
    status = Status(status)
    if status.ok:
        return status.message
    if status is Status.INTERRUPTED:
        return f"{status.message} at t = {fail_time:.6g} s; the result holds the samples before"
    message = (
        f"{status.message} at t = {fail_time:.6g} s (state {state}); "
        "the result holds the samples computed before the failure"
    )
    if status in (Status.TOO_MANY_STEPS, Status.STEP_UNDERFLOW) and steps > 0:
        message += (
            f". The mean step was {fail_time / steps:.3g} s: the model is probably too stiff "
            "for the explicit method (check for extreme masses or stiffnesses), or use "
            "solver.method = 'scipy-Radau'"
        )
    return message


def _run_scipy(
    case: PreparedCase,
    t_out: np.ndarray,
    solver: SolverOptions,
    atol: np.ndarray,
    abort: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, int]:
    """A scipy method on the prepared case: (states at ``t_out``, stats, samples filled);
    ``abort`` stops it as interrupted."""
    sol = solve_scipy(
        case.system,
        case.x0,
        t_out,
        case.duration,
        method=solver.method.removeprefix("scipy-"),
        rtol=solver.rtol,
        atol=atol,
        max_step=case.h_max,
        breakpoints=case.breakpoints,
        rhs_kind=solver.rhs,
        abort=abort,
    )
    x_out = np.full((t_out.size, N_RECORD), np.nan)
    x_out[: sol.y.shape[1], :N_STATE] = sol.y.T
    x_out[: sol.y.shape[1], N_STATE:] = case.command  # constant: no law runs under scipy
    stats = np.zeros(N_STATS)
    stats[0] = Status.SUCCESS if sol.status == 0 else Status.NON_FINITE
    if sol.interrupted:
        stats[0] = Status.INTERRUPTED
    stats[3] = sol.nfev
    stats[6] = sol.t_stop if sol.interrupted else sol.t[-1] if sol.t.size else 0.0
    stats[7] = -1
    return x_out, stats, sol.y.shape[1]


def _warnings(
    model: VehicleModel, t: np.ndarray, stroke: np.ndarray, h: np.ndarray, x: np.ndarray
) -> list[str]:
    peak_stroke = np.max(np.abs(stroke), axis=0) if stroke.size else np.zeros(4)
    static = model.static_tyre_load()
    kt = model.config.truck.tyre_stiffness
    tensile = static - kt * (x[:, :4] - h) < 0
    lift_off = [float(t[np.argmax(wheel)]) if wheel.any() else None for wheel in tensile.T]
    angles = {name: float(np.max(np.abs(x[:, i]))) if x.size else 0.0 for name, i in
              (("theta_p", 8), ("phi_p", 9))}  # fmt: skip
    return simulation_warnings(model, peak_stroke, lift_off, angles)


def simulation_warnings(
    model: VehicleModel,
    peak_stroke: Iterable[float],
    lift_off: Iterable[float | None],
    peak_angles: Mapping[str, float] | None = None,
) -> list[str]:
    """The warnings of a run: a damper stroke beyond its limit, a tyre that would lift off, a
    pallet angle beyond the small-angle model (:func:`small_angle_warnings`).

    Parameters
    ----------
    model : the simulated model (the dampers' stroke limits).
    peak_stroke : peak |stroke| of each damper, corner order. [m]
    lift_off : for each tyre, the first output time at which its force would be tensile
        (``static load - kt (z_wheel - h) < 0``), or ``None`` (or NaN). [s]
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
        if first is not None and not np.isnan(first):
            out.append(
                f"tyre {corner}: the tyre force would be tensile (wheel leaves the road) "
                f"from t = {first:.6g} s; the linear tyre model does not represent lift-off"
            )
    return out


SMALL_ANGLE_LIMIT = 0.1
"""Largest pallet pitch or roll the linear model is trusted at without a warning [rad]
(5.7 degrees): there ``cos`` and ``sin`` differ from their small-angle forms 1 and the angle by
0.5 % and 0.17 %; at the paper's 0.28 rad on the ISO road by 3.9 % and 1.3 %."""
ANGLE_NAMES = {"theta_p": "pallet pitch", "phi_p": "pallet roll"}


def small_angle_warnings(peak_angles: Mapping[str, float]) -> list[str]:
    """A warning for each angle of ``peak_angles`` (peak |angle| [rad] by coordinate name)
    beyond :data:`SMALL_ANGLE_LIMIT`: the model's kinematics are linearised in the angles."""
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


WARNING_KINDS = (
    ("a wheel leaves the road", "wheel leaves the road"),
    ("a damper's stroke exceeds its limit", "mm exceeds its"),
    ("the pallet angle is beyond the small-angle model", "beyond the small-angle model"),
)
"""The kinds of :func:`simulation_warnings`: (what is said, the text that marks it)."""
_FROM_TIME = re.compile(r"from t = ([-+0-9.eE]+) s")


def count_warnings(case_warnings: Iterable[str | Iterable[str]]) -> list[str]:
    """Warnings counted per case: "63 of 180 cases: a wheel leaves the road (first at t =
    0.52 s)", one line per kind that occurs (:data:`WARNING_KINDS`); none: an empty list.

    Parameters
    ----------
    case_warnings : each case's warnings, as a list of texts or one text (a study Dataset's
        ``warnings`` variable joins them with "; ").

    Returns
    -------
    list of str
        One line per kind of warning: how many cases gave it, and the earliest time for a
        tyre lift-off. [s]
    """
    texts = [w if isinstance(w, str) else " ".join(w) for w in case_warnings]
    lines = []
    for said, mark in WARNING_KINDS:
        cases = [t for t in texts if mark in t]
        if not cases:
            continue
        line = f"{len(cases)} of {len(texts)} cases: {said}"
        times = [float(m) for t in cases for m in _FROM_TIME.findall(t)]
        if times and mark == WARNING_KINDS[0][1]:
            line += f" (first at t = {min(times):.6g} s)"
        lines.append(line)
    return lines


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
    "WARNING_KINDS",
    "count_warnings",
    "simulate",
    "simulation_warnings",
    "small_angle_warnings",
    "status_message",
]
