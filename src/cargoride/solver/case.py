"""One case, prepared once for every path that runs it: checked inputs, packed for the
compiled integrator.

:func:`output_times` checks the duration and output rate and gives the output grid;
:func:`prepare_case` checks the damper commands against the dampers' range, compiles the road,
packs the system (:func:`cargoride.solver.system.pack_system`) and gives the initial state, the
longest step and the breakpoints. :func:`cargoride.simulation.simulate`,
:func:`cargoride.batch.simulate_batch` and the benchmarks all run what these return.

>>> from cargoride.presets.paper import paper_configuration
>>> from cargoride.road import BumpRoad
>>> t_out = output_times(2.0, 100.0)
>>> case = prepare_case(paper_configuration("A"), BumpRoad(), 0.5, duration=2.0)
>>> t_out.size, case.system.ndim, case.x0.size
(201, 1, 32)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar, overload

import numpy as np

from cargoride.control import ControlLaw
from cargoride.errors import InputError, check_positive
from cargoride.road import Road
from cargoride.solver.kernel import N_DAMPER
from cargoride.solver.options import SolverOptions
from cargoride.solver.system import initial_state, pack_system
from cargoride.vehicle.assembly import VehicleModel, build_model
from cargoride.vehicle.parameters import CORNERS, TruckConfiguration
from cargoride.vehicle.quarter_car import AssembledModel, LumpedModel

MAX_SAMPLES = 10_000_000
"""Most output samples of one run (about 8 GB of channels)."""

Current = float | Sequence[float]
ModelT = TypeVar("ModelT", bound=AssembledModel, covariant=True)


def output_times(duration: float, sample_rate: float) -> np.ndarray:
    """The output times ``0, 1/rate, ...`` up to ``duration`` [s], checked. [s]

    Refuses a non-positive duration [s] or rate [Hz] and more than :data:`MAX_SAMPLES`
    samples (before memory runs out).

    Parameters
    ----------
    duration : simulated time; the last output time is at most this. [s]
    sample_rate : output rate. [Hz]

    Returns
    -------
    numpy.ndarray
        The output times. [s]
    """
    check_positive("duration", duration)
    check_positive("sample_rate", sample_rate)
    if duration * sample_rate > MAX_SAMPLES:
        raise InputError(
            "duration * sample_rate",
            duration * sample_rate,
            f"at most {MAX_SAMPLES:.0e} output samples ({MAX_SAMPLES * 8 * 100 / 1e9:.0f} GB of "
            "channels); lower the sample_rate or split the run",
        )
    n_out = int(np.floor(duration * sample_rate + 1e-9)) + 1
    return np.arange(n_out) / sample_rate


def damper_commands(current: Current, model: AssembledModel) -> np.ndarray:
    """Commanded input of each damper, corner order, checked against the dampers' range.

    ``current`` is one value for every damper or four (fl, fr, rl, rr), in the dampers'
    ``input_unit`` (A for a current-driven damper, V for a voltage-driven one).

    Parameters
    ----------
    current : damper input, one value or four (fl, fr, rl, rr), each within
        ``0 .. max_input`` of its damper. [A or V]
    model : the vehicle model whose dampers set the range.

    Returns
    -------
    numpy.ndarray
        The four inputs, corner order. [A or V]
    """
    given = np.asarray(current, dtype=float)
    if given.shape not in ((), (1,), (N_DAMPER,)):
        raise InputError("current", current, "one value or four (fl, fr, rl, rr) [A]")
    values = np.broadcast_to(given, (N_DAMPER,)).copy()
    for corner, value, damper in zip(CORNERS, values, model.dampers, strict=True):
        if not np.isfinite(value) or value < 0 or value > damper.max_input:
            raise InputError(
                f"current[{corner}]",
                float(value),
                f"0 .. {damper.max_input} {damper.input_unit} (the damper's max_input)",
            )
    return values


def check_truck(configuration: object) -> None:
    """Refuse anything but a truck configuration or its model, naming the quarter-car entry
    point for a lumped car (which ``simulate`` and ``simulate_batch`` do not take).

    Parameters
    ----------
    configuration : what the caller gave as the configuration.
    """
    if not isinstance(configuration, TruckConfiguration | VehicleModel):
        raise InputError(
            "configuration",
            type(configuration).__name__,
            "a TruckConfiguration or its VehicleModel (a quarter car or three-mass car runs "
            "with cargoride.simulate_quarter_car)",
        )


@dataclass(frozen=True)
class PreparedCase(Generic[ModelT]):
    """One case packed for the compiled integrator.

    Parameters
    ----------
    model : the assembled vehicle model (or a lumped car's).
    command : commanded input of each damper, corner order (with a control law, the initial
        one). [A or V]
    control : the dampers' control law.
    system : the packed system vector (:func:`cargoride.solver.system.pack_system`).
    x0 : initial state (static equilibrium, the dampers' inputs at their commands).
    duration : simulated time. [s]
    settings : the integrator's settings vector (:meth:`SolverOptions.settings`).
    h_max : longest step. [s]
    breakpoints : times of the road's kinks, where the integration stops (a control law's
        samples are not: steps span them while the held command does not change). [s]
    road : the compiled road's one-line description.
    """

    model: ModelT
    command: np.ndarray
    control: ControlLaw
    system: np.ndarray
    x0: np.ndarray
    duration: float
    settings: np.ndarray
    h_max: float
    breakpoints: np.ndarray
    road: str


@overload
def prepare_case(
    configuration: TruckConfiguration | VehicleModel,
    road: Road,
    current: Current = 0.0,
    *,
    duration: float,
    solver: SolverOptions | None = None,
    blocks: dict[int, np.ndarray] | None = None,
    control: ControlLaw | None = None,
) -> PreparedCase[VehicleModel]: ...


@overload
def prepare_case(
    configuration: LumpedModel,
    road: Road,
    current: Current = 0.0,
    *,
    duration: float,
    solver: SolverOptions | None = None,
    blocks: dict[int, np.ndarray] | None = None,
    control: ControlLaw | None = None,
) -> PreparedCase[LumpedModel]: ...


def prepare_case(
    configuration: TruckConfiguration | AssembledModel,
    road: Road,
    current: Current = 0.0,
    *,
    duration: float,
    solver: SolverOptions | None = None,
    blocks: dict[int, np.ndarray] | None = None,
    control: ControlLaw | None = None,
) -> PreparedCase[AssembledModel]:
    """Check and pack one case: the model (built unless given), the damper commands, the
    compiled road, the system, the initial state, the step limit and the breakpoints.

    Parameters
    ----------
    configuration : the truck configuration, or its assembled model (or a lumped car's).
    road : the road, compiled here for the model's wheelbase and ``duration``.
    current : damper input, one value or four (corner order); with a control law the initial
        one. [A or V]
    duration : simulated time. [s]
    solver : integrator settings (default :class:`SolverOptions`).
    blocks : the model's packed blocks (:func:`cargoride.solver.system.pack_model`), if
        already packed (a batch packs each model once).
    control : the dampers' control law (default: the constant ``current``).
    """
    solver = solver or SolverOptions()
    control = control or ControlLaw()
    check_positive("duration", duration)
    if control.switching and duration * control.rate > MAX_SAMPLES:
        raise InputError(
            "control.rate",
            control.rate,
            f"at most {MAX_SAMPLES:.0e} controller samples over the duration "
            f"({MAX_SAMPLES / duration:.4g} Hz for {duration:g} s)",
        )
    model = (
        build_model(configuration)
        if isinstance(configuration, TruckConfiguration)
        else configuration
    )
    command = damper_commands(current, model)
    compiled = road.compile(model.wheelbase, duration)
    h_max = solver.step_limit(compiled.shortest_feature)
    return PreparedCase(
        model=model,
        command=command,
        control=control,
        system=pack_system(model, compiled, command, blocks, control),
        x0=initial_state(command),
        duration=float(duration),
        settings=solver.settings(duration, h_max),
        h_max=h_max,
        breakpoints=np.ascontiguousarray(compiled.breakpoints, dtype=float),
        road=compiled.description,
    )


__all__ = [
    "MAX_SAMPLES",
    "PreparedCase",
    "check_truck",
    "damper_commands",
    "output_times",
    "prepare_case",
]
