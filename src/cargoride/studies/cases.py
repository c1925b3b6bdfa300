"""Running the cases of a study: one chunk at a time, the unit of work an executor receives
(:func:`run_chunk`).

A case that needs no more than its metrics (it keeps no time histories, its road is not a
four-post rig, whose steady-state fit needs the heave history, and its solver is the compiled
``"dopri5"``) runs through :func:`cargoride.batch.simulate_batch` with ``channels="metrics"``,
together with the cases of its chunk that share its duration, output rate and solver
settings, each with its own control law: no Dataset is built for it. Every other case runs
alone through :meth:`Scenario.run <cargoride.scenario.Scenario.run>` (:func:`run_case`). A
case's batch metrics do not depend on the cases it shares a batch with, and equal
:func:`run_case`'s to rounding (the sums of squares run in another order); its message and
warnings are the same texts. Every case runs with ``throw=False``: a failure is recorded in its
output (``status``, ``message``), never raised.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from cargoride.errors import InputError, with_source
from cargoride.metrics import COMPILED_METRICS, record, summary
from cargoride.solver.status import Status

if TYPE_CHECKING:
    from cargoride.control import ControlLaw
    from cargoride.road import Road
    from cargoride.scenario import Scenario
    from cargoride.solver.options import SolverOptions
    from cargoride.vehicle.parameters import TruckConfiguration

STEADY_PERIODS = 10
"""Whole periods of a four-post run the steady-state sine is fitted over (the last ones)."""


def steady_sine(
    time_s: np.ndarray, signal: np.ndarray, frequency: float, periods: int = STEADY_PERIODS
) -> tuple[float, float, float]:
    """Fit ``a + d t + b sin(w t) + c cos(w t)`` over the last whole ``periods`` of a record.

    The linear term takes up what is left of a slow transient (free vibration at the low
    modes), which would otherwise bias a small response at a high drive frequency.

    Parameters
    ----------
    time_s : sample times. [s]
    signal : the record. [any unit]
    frequency : the drive frequency. [Hz]
    periods : whole periods fitted, counted back from the end. [-]

    Returns
    -------
    ``(amplitude, phase, change)``: amplitude [signal unit] and phase [rad] of the fitted sine
    (``amplitude sin(w t + phase)``), and the relative change of the amplitude from the
    ``periods`` periods before (NaN if the record is shorter): a check of steady state.

    Examples
    --------
    >>> t = np.arange(0, 20, 0.01)
    >>> round(steady_sine(t, 0.3 * np.sin(2 * np.pi * t + 0.5), 1.0)[0], 6)
    0.3
    """

    def fit(end: float) -> tuple[float, float] | None:
        start = end - periods / frequency
        keep = (time_s >= start - 1e-9) & (time_s <= end + 1e-9)
        if start < time_s[0] - 1e-9 or np.count_nonzero(keep) < 4:
            return None
        t = time_s[keep]
        w = 2.0 * np.pi * frequency * t
        basis = np.column_stack([np.ones_like(w), t - t.mean(), np.sin(w), np.cos(w)])
        (_, _, b, c), *_ = np.linalg.lstsq(basis, signal[keep], rcond=None)
        return float(np.hypot(b, c)), float(np.arctan2(c, b))

    end = float(time_s[-1])
    last = fit(end)
    if last is None:
        return math.nan, math.nan, math.nan
    before = fit(end - periods / frequency)
    change = math.nan if before is None else abs(last[0] - before[0]) / max(last[0], 1e-300)
    return last[0], last[1], change


def empty_output(case: dict[str, Any]) -> dict[str, Any]:
    """A case's output before it has run: ``error``, no message, metrics or histories."""
    return {
        "id": case["id"],
        "study": case.get("study", ""),
        "coords": case.get("coords", {}),
        "status": int(Status.ERROR),
        "message": "",
        "warnings": [],
        "metrics": {},
        "history": {},
    }


def run_case(case: dict[str, Any]) -> dict[str, Any]:
    """Simulate one case (``throw=False``); any error is recorded, never raised."""
    from cargoride.scenario import scenario_from_dict

    start = time.perf_counter()
    cpu_start = time.process_time()
    output = empty_output(case)
    try:
        scenario = scenario_from_dict(
            case["scenario"], source=f"case {case['id']}", base_dir=case.get("base_dir", ".")
        )
        result = scenario.run(throw=False)
        data = result.data
        output["status"] = int(result.status)
        output["message"] = result.message
        output["warnings"] = result.warnings
        if data.time.size:
            metrics = record(summary(data, COMPILED_METRICS))
            road = scenario.road
            if road.type == "four-post":
                amplitude, phase, change = steady_sine(
                    data.time.to_numpy(), data["z_p"].to_numpy(), road.frequency
                )
                metrics["heave_amplitude"] = amplitude
                metrics["heave_phase"] = phase
                metrics["transmissibility"] = amplitude / road.amplitude
                metrics["steady_change"] = change
            output["metrics"] = metrics
            if case.get("history"):
                output["history"] = {"time": data.time.to_numpy()} | {
                    c: data[c].to_numpy() for c in case["history"]
                }
    except Exception as error:  # a failed case is recorded, the study goes on
        output["message"] = f"{type(error).__name__}: {error}"
    output["elapsed"] = time.perf_counter() - start
    output["cpu_time"] = time.process_time() - cpu_start
    return output


def _error_message(error: Exception, source: str) -> str:
    """A failed case's message: the error's type and text, an input error naming its source."""
    if isinstance(error, InputError):
        error = with_source(error, source)
    return f"{type(error).__name__}: {error}"


@dataclass
class _BatchCase:
    """A case ready for :func:`cargoride.batch.simulate_batch`, and what building it took."""

    case: dict[str, Any]
    scenario: Scenario
    configuration: TruckConfiguration
    road: Road
    solver: SolverOptions
    control: ControlLaw
    elapsed: float  # wall time of building it [s]
    cpu_time: float  # CPU time of building it [s]

    @property
    def group(self) -> tuple[float, float, SolverOptions]:
        """What the cases of one batch share: duration [s], output rate [Hz], solver."""
        return self.scenario.duration, self.scenario.sample_rate, self.solver


def _batch_case(case: dict[str, Any]) -> _BatchCase | None:
    """The case built for a metrics-only batch; ``None`` if it keeps histories, drives a
    four-post rig, uses another solver, or fails to build (:func:`run_case` records why)."""
    from cargoride.scenario import scenario_from_dict

    if case.get("history"):
        return None
    start = time.perf_counter()
    cpu_start = time.process_time()
    try:
        scenario = scenario_from_dict(
            case["scenario"], source=f"case {case['id']}", base_dir=case.get("base_dir", ".")
        )
        if scenario.road.type == "four-post" or scenario.solver.method != "dopri5":
            return None
        configuration = scenario.configuration()
        road = scenario.road_model()
        solver = scenario.solver_options()
        control = scenario.control_law()
    except Exception:  # run_case records the error
        return None
    return _BatchCase(
        case,
        scenario,
        configuration,
        road,
        solver,
        control,
        time.perf_counter() - start,
        time.process_time() - cpu_start,
    )


def _run_batch(members: list[_BatchCase]) -> list[dict[str, Any]]:
    """Outputs of cases that share duration, output rate and solver, from one metrics batch.

    If the batch raises (a case's current out of range, a road that does not compile), every
    case runs again in a batch of its own, so that the error lands on its case only.
    """
    from cargoride.batch import simulate_batch

    start = time.perf_counter()
    cpu_start = time.process_time()
    duration, sample_rate, solver = members[0].group
    try:
        result = simulate_batch(
            [m.configuration for m in members],
            [m.road for m in members],
            [m.scenario.current for m in members],
            duration=duration,
            sample_rate=sample_rate,
            solver=solver,
            channels="metrics",
            workers=1,
            throw=False,
            control=[m.control for m in members],
        )
    except Exception as error:  # recorded on its case; the other cases go on
        if len(members) > 1:
            return [output for m in members for output in _run_batch([m])]
        output = _batch_output(members[0])
        output["message"] = _error_message(error, members[0].scenario.source)
        output["elapsed"] += time.perf_counter() - start
        output["cpu_time"] += time.process_time() - cpu_start
        return [output]
    share = (time.perf_counter() - start) / len(members)
    cpu_share = (time.process_time() - cpu_start) / len(members)
    outputs = []
    for index, member in enumerate(members):
        output = _batch_output(member)
        output["status"] = int(result.data["status"].values[index])
        output["message"] = result.message(index)
        output["warnings"] = result.warnings(index)
        if result.data["samples"].values[index] > 0:
            output["metrics"] = record(result.metrics(index))
        output["elapsed"] += share
        output["cpu_time"] += cpu_share
        outputs.append(output)
    return outputs


def _batch_output(member: _BatchCase) -> dict[str, Any]:
    """The output dict of :func:`run_case` for a batch case, not yet run (``error``)."""
    return empty_output(member.case) | {"elapsed": member.elapsed, "cpu_time": member.cpu_time}


def run_chunk(chunk: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Run the cases of one chunk (the unit of work an executor receives); outputs in order.

    Metrics-only cases run in one batch per duration, output rate and solver settings, the
    others one by one (see the module docstring).
    """
    outputs: dict[int, dict[str, Any]] = {}
    groups: dict[tuple[float, float, SolverOptions], list[tuple[int, _BatchCase]]] = {}
    for index, case in enumerate(chunk):
        member = _batch_case(case)
        if member is None:
            outputs[index] = run_case(case)
        else:
            groups.setdefault(member.group, []).append((index, member))
    for group in groups.values():
        indices = [index for index, _ in group]
        results = _run_batch([member for _, member in group])
        outputs.update(zip(indices, results, strict=True))
    return [outputs[index] for index in range(len(chunk))]


def warm_up() -> None:
    """Load (or compile) the numba kernels with one tiny simulation and one tiny batch."""
    from cargoride.batch import simulate_batch
    from cargoride.presets.paper import paper_configuration
    from cargoride.road import BumpRoad
    from cargoride.simulation import simulate

    configuration = paper_configuration("A")
    simulate(configuration, BumpRoad(), 0.0, duration=0.01, sample_rate=100.0)
    simulate_batch(
        configuration,
        BumpRoad(),
        0.0,
        duration=0.01,
        sample_rate=100.0,
        channels="metrics",
        workers=1,
    )


__all__ = ["STEADY_PERIODS", "empty_output", "run_case", "run_chunk", "steady_sine", "warm_up"]
