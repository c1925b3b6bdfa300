"""The study runner: a grid of scenarios run as one batch, resumable, on any executor.

A *study* is a base scenario (a dict of the schema of :mod:`cargoride.scenario`) and a list of
:class:`Axis` objects; every combination of one value per axis is a *case*: the base scenario
with each axis's patch applied, plus its grid coordinates. Cases are independent; each runs
with ``throw=False``, so a failed case is recorded with its message and the study goes on.

The cases reach an executor in chunks (:func:`run_chunk`). A case that needs no more than its
metrics (it keeps no time histories, its road is not a four-post rig, whose steady-state fit
needs the heave history, and its solver is the compiled ``"dopri5"``) runs through
:func:`cargoride.batch.simulate_batch` with ``channels="metrics"``, together with the cases of
its chunk that share its duration, output rate and solver settings: no Dataset is built for
it. Every other case runs alone through :meth:`Scenario.run <cargoride.scenario.Scenario.run>`
(:func:`run_case`). A case's batch metrics do not depend on the cases it shares a batch with,
and equal :func:`run_case`'s to rounding (the sums of squares run in another order); its
message and warnings are the same texts.

Each finished case is written at once to the study's case folder (``<id>.json``, with the time
histories it keeps in ``<id>.npz``, both written atomically, the JSON last), where ``id`` is a
hash of the case's scenario and outputs. A run with ``resume=True`` loads the cases already
there and runs only the others, so an interrupted study loses nothing. The results are
assembled by case id, never by order of completion, so every executor and every resumed run
gives bit-identical results.

The study's result is an xarray Dataset with one dimension per axis: every metric of
:func:`cargoride.metrics.summary` (peak and RMS of pallet heave, pitch, roll, item
accelerations, damper stroke and force), the steady-state heave amplitude and transmissibility
of four-post cases, ``status``, ``message`` and ``warnings`` of each case, and the time
histories the study asks for over an extra ``time`` dimension.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import time
import warnings
import zipfile
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import xarray as xr

from cargoride import __version__
from cargoride.errors import InputError, with_source
from cargoride.files import atomic_output
from cargoride.studies.executors import Executor, SerialExecutor

if TYPE_CHECKING:
    from cargoride.road import Road
    from cargoride.scenario import Scenario
    from cargoride.simulate import SolverOptions
    from cargoride.vehicle.parameters import TruckConfiguration

HISTORY_UNITS = {
    "z_p": "m",
    "theta_p": "rad",
    "phi_p": "rad",
    "z_c": "m",
    "theta_c": "rad",
    "phi_c": "rad",
}
STEADY_PERIODS = 10
"""Whole periods of a four-post run the steady-state sine is fitted over (the last ones)."""


@dataclass(frozen=True)
class Axis:
    """One dimension of a study grid.

    Parameters
    ----------
    name : dimension name in the result Dataset.
    values : coordinate values (numbers or strings), one per grid point.
    patches : for each value, the change it makes to the base scenario (a nested dict merged
        into it; a road dict of another ``type`` replaces the road).
    attrs : coordinate attributes (``units``, ``long_name``).
    """

    name: str
    values: tuple[Any, ...]
    patches: tuple[dict[str, Any], ...]
    attrs: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if len(self.values) != len(self.patches) or not self.values:
            raise InputError(f"axis {self.name!r}", len(self.values), "one patch per value, >= 1")
        if len(set(self.values)) != len(self.values):
            raise InputError(f"axis {self.name!r} values", list(self.values), "distinct values")

    @classmethod
    def over(
        cls,
        name: str,
        path: str,
        values: Iterable[Any],
        units: str | None = None,
        long_name: str | None = None,
        labels: Iterable[Any] | None = None,
    ) -> Axis:
        """An axis setting the scenario field ``path`` (dotted: ``"road.seed"``) to each value.

        ``labels`` are the coordinate values (default: the values themselves; needed when the
        values are dicts).
        """
        values = list(values)
        coords = list(labels) if labels is not None else values
        if any(isinstance(v, dict | list) for v in coords):
            raise InputError(f"axis {name!r}", coords, "scalar labels for dict or list values")
        attrs = {"field": path}
        if units:
            attrs["units"] = units
        if long_name:
            attrs["long_name"] = long_name
        patches = tuple(nested(path, value) for value in values)
        return cls(name, tuple(_plain(c) for c in coords), patches, attrs)

    @classmethod
    def choices(
        cls,
        name: str,
        patches: dict[Any, dict[str, Any]],
        units: str | None = None,
        long_name: str | None = None,
    ) -> Axis:
        """An axis of named patches: ``{"bump": {"road": {...}, "duration": 8.0}, ...}``."""
        attrs = {}
        if units:
            attrs["units"] = units
        if long_name:
            attrs["long_name"] = long_name
        return cls(name, tuple(patches), tuple(patches.values()), attrs)


def nested(path: str, value: Any) -> dict[str, Any]:
    """``nested("road.seed", 3) == {"road": {"seed": 3}}``."""
    keys = [k for k in path.split(".") if k]
    if not keys:
        raise InputError("axis field", path, "a dotted scenario field such as 'road.seed'")
    out: Any = value
    for key in reversed(keys):
        out = {key: out}
    return dict(out)


def merge(base: dict[str, Any], patch: dict[str, Any]) -> dict[str, Any]:
    """Deep-merge ``patch`` into a copy of ``base``; a dict with another ``type`` replaces."""
    out = copy.deepcopy(base)
    for key, value in patch.items():
        old = out.get(key)
        if isinstance(value, dict) and isinstance(old, dict):
            replaces = "type" in value and value.get("type") != old.get("type")
            out[key] = copy.deepcopy(value) if replaces else merge(old, value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _plain(value: Any) -> Any:
    return value.item() if isinstance(value, np.generic) else value


RESERVED_NAMES = frozenset(
    {
        "status",
        "message",
        "warnings",
        "time",
        "transmissibility",
        "heave_amplitude",
        "heave_phase",
        "steady_change",
        "elapsed",
        "cpu_time",
    }
)
RESERVED_NAMES = RESERVED_NAMES | frozenset(HISTORY_UNITS)
MAX_CASES = 1_000_000


@dataclass(frozen=True)
class Study:
    """A grid of scenarios (see the module docstring).

    Parameters
    ----------
    name : study name (the Dataset's ``study`` attribute and its file name).
    base : the base scenario (the schema of :mod:`cargoride.scenario`).
    axes : the grid's dimensions, outermost first.
    history : channels whose time histories the study keeps (``z_p``, ``theta_p``, ...).
    description : one line for reports.
    base_dir : folder that relative paths inside the scenario (damper or road files) are
        relative to.
    """

    name: str
    base: dict[str, Any]
    axes: tuple[Axis, ...]
    history: tuple[str, ...] = ()
    description: str = ""
    base_dir: str = "."

    def __post_init__(self) -> None:
        names = [a.name for a in self.axes]
        cases = math.prod(len(a.values) for a in self.axes)
        if cases > MAX_CASES:
            raise InputError(
                f"study {self.name!r} cases", cases, f"at most {MAX_CASES:.0e} cases in one study"
            )
        if len(set(names)) != len(names):
            raise InputError(f"study {self.name!r} axes", names, "distinct axis names")
        for name in names:
            if name in RESERVED_NAMES or name.startswith(("peak_", "rms_")):
                raise InputError(
                    "axis name",
                    name,
                    "a name that is not a result variable (status, message, warnings, time, "
                    "channels, peak_* and rms_* metrics)",
                )
        unknown = [c for c in self.history if c not in HISTORY_UNITS]
        if unknown:
            raise InputError("history", unknown, f"channels among {', '.join(HISTORY_UNITS)}")

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes)

    def cases(self) -> list[dict[str, Any]]:
        """Every case of the grid in C order: ``{"id", "study", "coords", "scenario", ...}``."""
        out = []
        for combination in itertools.product(*(range(len(a.values)) for a in self.axes)):
            scenario = copy.deepcopy(self.base)
            coords = {}
            for axis, k in zip(self.axes, combination, strict=True):
                scenario = merge(scenario, axis.patches[k])
                coords[axis.name] = axis.values[k]
            out.append(make_case(scenario, self.history, self.name, coords, base_dir=self.base_dir))
        return out

    def assemble(self, outputs: dict[str, dict[str, Any]]) -> xr.Dataset:
        """The study Dataset from the outputs of its cases (by case id; missing cases NaN)."""
        cases = self.cases()
        shape = self.shape
        results = [outputs.get(case["id"]) for case in cases]
        names: list[str] = []
        for result in results:
            for key in (result or {}).get("metrics", {}):
                if key not in names:
                    names.append(key)
        data: dict[str, Any] = {}
        for key in names:
            values = np.array(
                [np.nan if r is None else r["metrics"].get(key, np.nan) for r in results],
                dtype=float,
            ).reshape(shape)
            data[key] = (self.dims, values, metric_attrs(key))
        for key, missing in (("status", "missing"), ("message", "not run")):
            values = np.array([missing if r is None else r[key] for r in results], dtype=object)
            data[key] = (self.dims, values.reshape(shape), {"long_name": f"case {key}"})
        warnings = ["" if r is None else "; ".join(r["warnings"]) for r in results]
        data["warnings"] = (
            self.dims,
            np.array(warnings, dtype=object).reshape(shape),
            {"long_name": "simulation warnings (damper stroke, tyre lift-off)"},
        )
        coords: dict[str, Any] = {
            a.name: (a.name, list(a.values), dict(a.attrs)) for a in self.axes
        }
        histories = [r["history"] for r in results if r is not None and r.get("history")]
        if self.history and histories:
            longest = max(histories, key=lambda h: h["time"].size)
            t = longest["time"]
            coords["time"] = ("time", t, {"units": "s", "long_name": "time"})
            for channel in self.history:
                values = np.full((len(results), t.size), np.nan)
                for i, r in enumerate(results):
                    if r is not None and r.get("history"):
                        series = r["history"][channel]
                        values[i, : series.size] = series
                data[channel] = (
                    (*self.dims, "time"),
                    values.reshape((*shape, t.size)),
                    {"units": HISTORY_UNITS[channel], "long_name": f"{channel} time history"},
                )
        attrs = {
            "study": self.name,
            "description": self.description,
            "base_scenario": json.dumps(self.resolved_base(), sort_keys=True),
            "axes": json.dumps(
                {a.name: dict(zip(map(str, a.values), a.patches, strict=True)) for a in self.axes}
            ),
            "cargoride_version": __version__,
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes)

    def resolved_base(self) -> dict[str, Any]:
        """The base scenario with every default (solver settings included) filled in.

        A base that is only valid once the axes complete it is recorded as given.
        """
        from cargoride.scenario import scenario_from_dict

        try:
            return scenario_from_dict(self.base, f"study {self.name}", self.base_dir).resolved()
        except InputError:
            return self.base


def make_case(
    scenario: dict[str, Any],
    history: Sequence[str] = (),
    study: str = "",
    coords: dict[str, Any] | None = None,
    base_dir: str = ".",
) -> dict[str, Any]:
    """A case dict; its ``id`` hashes what determines its outputs.

    That is the scenario, the histories kept, the folder relative paths start from and the
    cargoride version (so that ``resume`` never mixes results of two versions).
    """
    what = {"scenario": scenario, "history": list(history), "version": __version__}
    if base_dir != ".":
        what["base_dir"] = str(base_dir)
    key = json.dumps(what, sort_keys=True)
    return {
        "id": hashlib.sha256(key.encode()).hexdigest()[:20],
        "study": study,
        "coords": dict(coords or {}),
        "scenario": scenario,
        "history": list(history),
        "base_dir": str(base_dir),
    }


def metric_attrs(name: str) -> dict[str, str]:
    """Units and a long name of a metric from its name (``peak_z_p`` -> m)."""
    if name.startswith("transmissibility") or name.startswith("steady_change"):
        units = "1"
    elif name.startswith("heave_phase"):
        units = "rad"
    elif "acc" in name:
        units = "m/s^2"
    elif name.endswith("force"):
        units = "N"
    elif "theta" in name or "phi" in name:
        units = "rad"
    else:
        units = "m"
    return {"units": units, "long_name": _long_name(name)}


_CHANNEL_NAMES = {
    "z_p": "pallet heave",
    "theta_p": "pallet pitch",
    "phi_p": "pallet roll",
    "damper_stroke": "damper stroke",
    "damper_force": "damper force",
}
_STATISTICS = {"peak": "peak", "rms": "RMS"}


def _long_name(name: str) -> str:
    head, _, rest = name.partition("_")
    if head in _STATISTICS:
        if rest.startswith("acc_"):
            return f"{_STATISTICS[head]} vertical acceleration at item {rest[4:]}"
        return f"{_STATISTICS[head]} {_CHANNEL_NAMES.get(rest, rest.replace('_', ' '))}"
    return name.replace("_", " ")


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
    """A case's output before it has run: ``failed``, no message, metrics or histories."""
    return {
        "id": case["id"],
        "study": case.get("study", ""),
        "coords": case.get("coords", {}),
        "status": "failed",
        "message": "",
        "warnings": [],
        "metrics": {},
        "history": {},
    }


def run_case(case: dict[str, Any]) -> dict[str, Any]:
    """Simulate one case (``throw=False``); any error is recorded, never raised."""
    from cargoride.metrics import summary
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
        output["status"] = "success" if result.ok else "failed"
        output["message"] = result.message
        output["warnings"] = result.warnings
        if data.time.size:
            metrics = summary(data)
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
    except Exception:  # run_case records the error
        return None
    return _BatchCase(
        case,
        scenario,
        configuration,
        road,
        solver,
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
            duration,
            sample_rate,
            solver,
            channels="metrics",
            workers=1,
            throw=False,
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
        output["status"] = "success" if result.ok[index] else "failed"
        output["message"] = result.message(index)
        output["warnings"] = result.warnings(index)
        if result.data["samples"].values[index] > 0:
            output["metrics"] = result.metrics(index)
        output["elapsed"] += share
        output["cpu_time"] += cpu_share
        outputs.append(output)
    return outputs


def _batch_output(member: _BatchCase) -> dict[str, Any]:
    """The output dict of :func:`run_case` for a batch case, not yet run (``failed``)."""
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
    from cargoride.simulate import simulate

    configuration = paper_configuration("A")
    simulate(configuration, BumpRoad(), 0.0, duration=0.01, sample_rate=100.0)
    simulate_batch(configuration, BumpRoad(), 0.0, 0.01, 100.0, channels="metrics", workers=1)


class CaseStore:
    """The folder of finished cases: ``<id>.json`` (+ ``<id>.npz`` histories), atomic writes."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)

    def done(self) -> set[str]:
        """Ids of the cases already written."""
        return {p.stem for p in self.folder.glob("*.json")}

    def save(self, output: dict[str, Any]) -> None:
        """Write one finished case: its histories first, then the JSON that marks it done."""
        history = output.get("history") or {}
        if history:
            _atomic(self.folder / f"{output['id']}.npz", lambda f: np.savez(f, **history))
        record = {k: v for k, v in output.items() if k != "history"}
        record["history"] = sorted(history)
        text = json.dumps(record, default=_jsonable)
        _atomic(self.folder / f"{output['id']}.json", lambda f: f.write(text.encode()))

    def load(self, case_id: str) -> dict[str, Any]:
        """Read one finished case back; a damaged file is an :class:`InputError` naming it."""
        path = self.folder / f"{case_id}.json"
        try:
            record = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as error:  # JSONDecodeError and UnicodeDecodeError
            raise InputError(
                "case file", str(path), f"a whole JSON case record ({error})"
            ) from None
        if not _is_case_record(record, case_id):
            raise InputError("case file", str(path), f"the JSON record of case {case_id}")
        channels = record["history"]
        record["history"] = {}
        if channels:
            arrays_path = self.folder / f"{case_id}.npz"
            try:
                with np.load(arrays_path) as arrays:
                    record["history"] = {c: arrays[c] for c in channels}
            except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as error:
                raise InputError(
                    "case file", str(arrays_path), f"the time histories {channels} ({error})"
                ) from None
        return record

    def resume(self, case_ids: set[str]) -> dict[str, dict[str, Any]]:
        """The finished cases among ``case_ids``, by id. A damaged case file (truncated, empty,
        not a case record) is reported with a :class:`CaseFileWarning` and left out, so that the
        case runs again and its file is rewritten."""
        outputs = {}
        for case_id in sorted(self.done() & case_ids):
            try:
                outputs[case_id] = self.load(case_id)
            except InputError as error:
                message = f"{error.value}: not {error.allowed}; the case runs again"
                warnings.warn(message, CaseFileWarning, stacklevel=2)
        return outputs


class CaseFileWarning(UserWarning):
    """A case file of a resumed study was damaged; its case runs again."""


def _is_case_record(record: object, case_id: str) -> bool:
    """Whether ``record`` has the fields and types :meth:`CaseStore.save` writes."""
    return (
        isinstance(record, dict)
        and record.get("id") == case_id
        and record.get("status") in ("success", "failed")
        and isinstance(record.get("message"), str)
        and isinstance(record.get("warnings"), list)
        and isinstance(record.get("metrics"), dict)
        and isinstance(record.get("history", []), list)
        and all(isinstance(c, str) for c in record.get("history", []))
    )


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def _atomic(path: Path, write: Callable[[Any], Any]) -> None:
    with atomic_output(path) as tmp, tmp.open("wb") as handle:
        write(handle)


@dataclass
class RunStats:
    """What a run did: cases run and loaded, wall time [s], summed case wall and CPU time [s]
    (a case's wall time exceeds its CPU time when other processes share the cores), workers."""

    cases: int = 0
    ran: int = 0
    resumed: int = 0
    failed: int = 0
    wall_time: float = 0.0
    case_time: float = 0.0
    case_cpu_time: float = 0.0
    workers: int = 1
    executor: str = "serial"

    def throughput(self) -> float:
        """Cases run per second of wall time. [1/s]"""
        return self.ran / self.wall_time if self.wall_time > 0 else math.nan


def run_cases(
    cases: Sequence[dict[str, Any]],
    executor: Executor | None = None,
    folder: str | Path | None = None,
    resume: bool = False,
    progress: bool = True,
    chunk_size: int | None = None,
    on_case: Callable[[dict[str, Any]], None] | None = None,
    description: str = "cases",
) -> tuple[dict[str, dict[str, Any]], RunStats]:
    """Run ``cases`` (skipping those already in ``folder`` if ``resume``); outputs by id.

    Parameters
    ----------
    cases : case dicts (:meth:`Study.cases`, :func:`make_case`).
    executor : where the chunks run; default :class:`SerialExecutor`.
    folder : where every finished case is written; ``None`` keeps them in memory only.
    resume : load the cases already in ``folder`` instead of running them again.
    progress : show a rich progress bar.
    chunk_size : cases per chunk; default about four chunks per worker, at most 4 cases.
    on_case : called with each finished output after it is written (tests interrupt here).
    description : label of the progress bar.
    """
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    executor = executor or SerialExecutor()
    started = time.perf_counter()
    unique = {case["id"]: case for case in cases}
    store = CaseStore(folder) if folder is not None else None
    outputs: dict[str, dict[str, Any]] = {}
    stats = RunStats(cases=len(unique), workers=executor.workers, executor=executor.name)
    if store is not None and resume:
        outputs.update(store.resume(set(unique)))
        stats.resumed = len(outputs)
    pending = [c for c in unique.values() if c["id"] not in outputs]
    # Longest first (by simulated duration), so that the last chunks to finish are short ones.
    pending.sort(key=lambda c: -float(c["scenario"].get("duration", 10.0)))
    # Small chunks: an interruption loses only the chunks in flight, and the load balances.
    size = chunk_size or max(1, min(4, math.ceil(len(pending) / (4 * executor.workers))))
    chunks = [pending[i : i + size] for i in range(0, len(pending), size)]
    if chunks and executor.name != "serial":
        warm_up()  # compile once here (cold cache) so that the workers only load it
    with Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        disable=not progress,
    ) as bar:
        task = bar.add_task(description, total=len(unique), completed=stats.resumed)
        for _, results in executor.map_chunks(run_chunk, chunks):
            for output in results:
                if store is not None:
                    store.save(output)
                outputs[output["id"]] = output
                stats.ran += 1
                stats.case_time += float(output.get("elapsed", 0.0))
                stats.case_cpu_time += float(output.get("cpu_time", 0.0))
                bar.advance(task)
                if on_case is not None:
                    on_case(output)
    stats.failed = sum(1 for o in outputs.values() if o["status"] != "success")
    stats.wall_time = time.perf_counter() - started
    return outputs, stats


@dataclass
class StudyResult:
    """A study's Dataset and the statistics of the run that produced it."""

    data: xr.Dataset
    stats: RunStats


def run_study(
    study: Study,
    executor: Executor | None = None,
    folder: str | Path | None = None,
    resume: bool = False,
    progress: bool = True,
    **options: Any,
) -> StudyResult:
    """Run every case of ``study`` and assemble its Dataset (see :func:`run_cases`)."""
    outputs, stats = run_cases(
        study.cases(), executor, folder, resume, progress, description=study.name, **options
    )
    return StudyResult(study.assemble(outputs), stats)


__all__ = [
    "Axis",
    "CaseStore",
    "RunStats",
    "Study",
    "StudyResult",
    "make_case",
    "merge",
    "nested",
    "run_case",
    "run_chunk",
    "run_cases",
    "run_study",
    "steady_sine",
]
