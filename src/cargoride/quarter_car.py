"""Simulate a lumped car (quarter car or three-mass car) on the truck's solver.

The car is assembled in the 10-DOF layout (:mod:`cargoride.vehicle.quarter_car`) and runs
through the same case preparation, compiled kernel, control laws, road and DP5(4) integrator
as the truck (:func:`cargoride.simulation.simulate`); only the channels of its own coordinates
and damper are kept (docs/quarter_car.md).

>>> from cargoride.presets.baig import baig_quarter_car
>>> from cargoride.road import HaversineBumpRoad
>>> data = simulate_quarter_car(baig_quarter_car(), HaversineBumpRoad(), 0.0, duration=1.0)
>>> sorted(data.data_vars)[:4]
['a_s', 'a_u', 'command', 'current']
"""

from __future__ import annotations

import json
from dataclasses import asdict

import numpy as np
import xarray as xr

from cargoride.control import ControlLaw
from cargoride.errors import InputError, RunInterrupted, SimulationError
from cargoride.results import file_attrs
from cargoride.road import Road
from cargoride.simulation import status_message
from cargoride.solver.case import Current, output_times, prepare_case
from cargoride.solver.dopri5 import integrate
from cargoride.solver.interrupt import interruptible, run_compiled
from cargoride.solver.kernel import N_DOF, N_STATE, U0, outputs
from cargoride.solver.options import SolverOptions
from cargoride.solver.status import Status, status_attrs
from cargoride.solver.system import STATE_NAMES, default_atol
from cargoride.vehicle.quarter_car import LumpedCar, LumpedModel, QuarterCar, ThreeMassCar
from cargoride.version import __version__


def simulate_quarter_car(
    car: LumpedCar | LumpedModel,
    road: Road,
    current: Current = 0.0,
    *,
    control: ControlLaw | None = None,
    duration: float = 2.5,
    sample_rate: float = 1000.0,
    solver: SolverOptions | None = None,
    initial_current: float | None = None,
    throw: bool = True,
) -> xr.Dataset:
    """Simulate a quarter car or three-mass car on ``road`` from rest.

    The state starts at the static equilibrium (zero displacements and Spencer states), as the
    truck's does: gravity only shifts the equilibrium of a linear spring, and the damper's
    ``k1 (x - x0)`` acts from t = 0 (Spencer et al. 1997 keep the preload).

    Parameters
    ----------
    car : the car (:class:`~cargoride.vehicle.quarter_car.QuarterCar`,
        :class:`~cargoride.vehicle.quarter_car.ThreeMassCar`) or its assembled model.
    road : the road under its wheel (a four-post rig for a transmissibility). [-]
    current : the damper's commanded input; with a control law the initial one. [A or V]
    control : the damper's semi-active control law; default the constant ``current``.
    duration : simulated time. [s]
    sample_rate : output rate. [Hz]
    solver : integrator settings (default :class:`SolverOptions`); the compiled DP5(4) only.
    initial_current : the coil's input at t = 0; ``None`` starts it at its command. [A or V]
    throw : on a numerical failure raise :class:`~cargoride.errors.SimulationError` (the
        partial Dataset in its ``partial``); with ``False`` return the partial Dataset. Ctrl-C
        raises :class:`~cargoride.errors.RunInterrupted` (a ``KeyboardInterrupt``) with the
        Dataset up to the stop in its ``partial``, whatever ``throw`` says.

    Returns
    -------
    xarray.Dataset
        Over ``time`` [s]: each coordinate of the car (``z_s``, ``z_u``; ``z_w``, ``z_c``,
        ``z_p``) with its rate ``v_*`` and acceleration ``a_*``, the damper's ``stroke``,
        ``stroke_rate``, ``force`` (tension positive), ``current`` and ``command`` (as
        ``damper_current`` and ``damper_command`` of :mod:`cargoride.results`), the ``road``
        height and ``road_rate`` under the wheel, the ``tyre_deflection`` and the run's ``status``.
    """
    solver = solver or SolverOptions()
    if solver.method != "dopri5":
        raise InputError("solver.method", solver.method, "dopri5 (the compiled integrator)")
    if not isinstance(car, QuarterCar | ThreeMassCar | LumpedModel):
        raise InputError(
            "car",
            type(car).__name__,
            "a QuarterCar, a ThreeMassCar or its LumpedModel (a truck runs with "
            "cargoride.simulate)",
        )
    model = car if isinstance(car, LumpedModel) else car.assemble()
    t_out = output_times(duration, sample_rate)
    case = prepare_case(model, road, current, duration=duration, solver=solver, control=control)
    x0 = case.x0.copy()
    if initial_current is not None:
        damper = model.dampers[0]
        if not 0.0 <= initial_current <= damper.max_input:
            raise InputError(
                "initial_current", initial_current, f"0 .. {damper.max_input} {damper.input_unit}"
            )
        x0[U0 : U0 + 4] = initial_current
    atol = default_atol(solver.atol_scale)
    with interruptible() as abort:
        x_out, stats, filled = run_compiled(
            integrate, case.system, x0, t_out, case.settings, atol, case.breakpoints, abort
        )
    t, x = t_out[:filled], np.ascontiguousarray(x_out[:filled])
    n = t.size
    acc, force = np.empty((n, N_DOF)), np.empty((n, 4))
    stroke, velocity = np.empty((n, 4)), np.empty((n, 4))
    h, hd = np.empty((n, 4)), np.empty((n, 4))
    outputs(t, x, case.system, acc, force, stroke, velocity, h, hd)
    status = Status(int(stats[0]))
    index = int(stats[7])
    state = STATE_NAMES[index] if 0 <= index < N_STATE else "unknown"
    unit = model.dampers[0].input_unit
    channels: dict[str, tuple[np.ndarray, str, str]] = {}
    for name, i in model.coordinates.items():
        suffix = name.removeprefix("z_")
        channels[name] = (x[:, i], "m", f"heave {name}")
        channels[f"v_{suffix}"] = (x[:, N_DOF + i], "m/s", f"heave rate of {name}")
        channels[f"a_{suffix}"] = (acc[:, i], "m/s^2", f"heave acceleration of {name}")
    wheel = next(iter(model.coordinates.values()))
    channels.update(
        stroke=(stroke[:, 0], "m", "damper extension"),
        stroke_rate=(velocity[:, 0], "m/s", "damper extension rate"),
        force=(force[:, 0], "N", "damper tension"),
        current=(x[:, U0], unit, "damper input"),
        command=(x[:, N_STATE], unit, "commanded damper input (the control law's, held)"),
        road=(h[:, 0], "m", "road height under the wheel"),
        road_rate=(hd[:, 0], "m/s", "road height rate under the wheel"),
        tyre_deflection=(x[:, wheel] - h[:, 0], "m", "tyre extension (wheel minus road)"),
    )
    data = xr.Dataset(
        {
            name: ("time", values, {"units": units, "long_name": long_name})
            for name, (values, units, long_name) in channels.items()
        },
        coords={"time": ("time", t, {"units": "s", "standard_name": "time"})},
        attrs={
            **file_attrs(f"cargoride quarter car: {model.name} on {case.road}"),
            "cargoride_version": __version__,
            "car": json.dumps(_car_summary(car), default=str),
            "road": case.road,
            "solver": json.dumps(asdict(solver)),
            "control": json.dumps(case.control.attrs()),
            "message": status_message(status, float(stats[6]), state, int(stats[1])),
            "steps": int(stats[1]),
            "rejected_steps": int(stats[2]),
            "rhs_calls": int(stats[3]),
            "notes": json.dumps(model.notes),
        },
    )
    data["status"] = ((), int(status), status_attrs())
    if status is Status.INTERRUPTED:
        raise RunInterrupted(str(data.attrs["message"]), float(stats[6]), data)
    if not status.ok and throw:
        raise SimulationError(str(data.attrs["message"]), float(stats[6]), state, data)
    return data


def _car_summary(car: LumpedCar | LumpedModel) -> dict[str, object]:
    if isinstance(car, LumpedModel):
        return {"name": car.name, "damper": car.dampers[0].provenance}
    summary = {k: v for k, v in asdict(car).items() if k != "damper"}
    return {**summary, "damper": car.damper.provenance}


__all__ = ["simulate_quarter_car"]
