"""The truck's design search, declared in a TOML file (docs/design.md)::

    name = "pallet suspension for layout A"
    scenario = "base.toml"        # optional base scenario file (relative to this file)
    generations = 40
    population = 48
    seed = 1

    [base]                        # optional changes to the base scenario (vehicle, damper, ...)
    duration = 10.0

    [variables]                   # the design space; any subset of VARIABLES
    spring_stiffness = { low = 10000.0, high = 60000.0 }   # [N/m], the four corners alike
    # or per corner: spring_stiffness_fl, _fr, _rl, _rr (a corner left out keeps the base's)
    force_scale = { low = 0.02, high = 1.0 }               # [-] on the base damper's force
    current = { low = 0.0, high = 1.6 }                    # [A], the constant current
    law = { options = ["constant", "skyhook"] }            # control law (docs/control.md)
    mounts = { options = [{ corner_front = 1.52, corner_rear = 1.52 },
                          { corner_front = 1.2, corner_rear = 1.2 }] }

    [[roads]]                     # the road set every design runs (common random numbers)
    name = "iso"
    type = "iso8608"
    seeds = 6                     # Monte Carlo: seeds 0 .. 5 (or a list of seeds)
    [[roads]]
    name = "bump"
    type = "bump"
    height = 0.1

    [[objectives]]
    metric = "worst_item_rms_g_z" # a name of ROAD_METRICS
    roads = "iso"                 # the road group; default every road
    k = 1.0                       # mean + k * std over the group's roads

    [constraints]
    stroke_limit = 0.05           # [m] peak damper stroke on every road
    tyre_lift_off = false         # true allows a tyre to leave the road
    static_sag = 0.08             # [m] or "levelling" (a levelling system takes up the sag)

Every generation of designs runs as one metrics-only :func:`cargoride.batch.simulate_batch`
call over designs x roads, on all cores.
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np
import xarray as xr
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from cargoride.batch import simulate_batch
from cargoride.control import LAWS, ControlLaw
from cargoride.design.engine import Constraint, Objective
from cargoride.design.space import Choice, Continuous, Design, DesignSpace, Integer, Variable
from cargoride.errors import InputError, UnknownNameError, with_source
from cargoride.road import ISO8608Road, Road
from cargoride.scenario import Scenario, load_scenario, scenario_from_dict
from cargoride.studies.executors import Executor
from cargoride.studies.grid import merge
from cargoride.toml_files import model_keys, read_toml, schema_error
from cargoride.vehicle.parameters import CORNERS, TruckConfiguration

G = 9.80665  # standard gravity [m/s^2]
MOUNT_KEYS = ("corner_front", "corner_rear", "corner_left", "corner_right")
GAINS = ("c_sky", "f_ref", "alpha", "crossover", "i_max")
VARIABLES = {
    "spring_stiffness": "secondary spring rate of each corner [N/m]",
    **{
        f"spring_stiffness_{corner}": f"secondary spring rate of corner {corner} alone [N/m]"
        for corner in CORNERS
    },
    "force_scale": "factor on the base damper's force for a given motion [-]",
    "current": "constant damper current (law constant; the initial one otherwise) [A]",
    "law": f"control law, options among {', '.join(LAWS)}",
    "c_sky": "skyhook gain [N s/m]",
    "f_ref": "reference force of the continuous laws [N]",
    "alpha": "hybrid blend [-]",
    "crossover": "ADD crossover [rad/s]",
    "i_max": "largest current a law commands [A]",
    "mounts": f"spring/damper corner positions, options of tables of {', '.join(MOUNT_KEYS)} [m]",
}


@dataclass(frozen=True)
class RoadMetric:
    """One number per run from a metrics-only batch Dataset (vectorised over ``case``)."""

    units: str
    description: str
    of: Callable[[xr.Dataset], np.ndarray]


AXIS_NAMES = {"z": "vertical", "x": "longitudinal", "y": "lateral"}


def _worst_item(name: str) -> Callable[[xr.Dataset], np.ndarray]:
    return lambda data: np.asarray(data[name].max("cargo_item").values, dtype=float)


ROAD_METRICS: dict[str, RoadMetric] = {
    # The cargo objectives: each item's acceleration at its centre of mass, from the compiled
    # metrics pass (broadband RMS and peak in g along x, y, z; the 1-200 Hz Grms needs histories)
    **{
        f"worst_item_rms_g_{axis}": RoadMetric(
            "g",
            f"largest broadband RMS {name} acceleration over the cargo items",
            _worst_item(f"rms_g_{axis}"),
        )
        for axis, name in AXIS_NAMES.items()
    },
    **{
        f"worst_item_peak_g_{axis}": RoadMetric(
            "g",
            f"largest peak {name} acceleration over the cargo items",
            _worst_item(f"peak_g_{axis}"),
        )
        for axis, name in AXIS_NAMES.items()
    },
    "worst_item_rms_acc": RoadMetric(
        "m/s^2", "largest RMS vertical acceleration over the cargo items", _worst_item("rms_acc")
    ),
    "worst_item_peak_acc": RoadMetric(
        "m/s^2", "largest peak vertical acceleration over the cargo items", _worst_item("peak_acc")
    ),
    "rms_pallet_heave": RoadMetric(
        "m", "RMS pallet heave", lambda d: np.asarray(d["rms_z_p"].values, dtype=float)
    ),
    "peak_damper_stroke": RoadMetric(
        "m",
        "peak stroke over the four dampers",
        lambda d: np.asarray(d["peak_damper_stroke"].values, dtype=float),
    ),
    "lift_off": RoadMetric(
        "1",
        "1 if a tyre leaves the road, else 0",
        lambda d: np.asarray(np.isfinite(d["lift_off_time"].values).any(axis=-1), dtype=float),
    ),
}


def describe_design(design: Mapping[str, Any]) -> str:
    """A design's values for people: 4 significant digits and the unit of each variable
    (:data:`VARIABLES`), e.g. ``spring_stiffness = 42951 N/m, force_scale = 0.1297``.

    Parameters
    ----------
    design : variable name -> value.

    Returns
    -------
    str
        One line, in the variables' order of :data:`VARIABLES`.
    """

    def number(value: float) -> str:
        return f"{value:.0f}" if abs(value) >= 1000 else f"{value:.4g}"

    def shown(name: str, value: Any) -> str:
        unit = re.search(r"\[([^\]]+)\]$", VARIABLES.get(name, ""))
        suffix = f" {unit.group(1)}" if unit and unit.group(1) != "-" else ""
        if isinstance(value, float):
            return f"{name} = {number(value)}{suffix}"
        if isinstance(value, Mapping):
            inner = ", ".join(f"{k} = {number(v)}" for k, v in value.items())
            return f"{name} = {{{inner}}}{suffix}"
        return f"{name} = {value}{suffix}"

    order = [n for n in VARIABLES if n in design] + [n for n in design if n not in VARIABLES]
    return ", ".join(shown(name, design[name]) for name in order)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class VariableSpec(_Strict):
    low: float | None = Field(default=None, allow_inf_nan=False)
    high: float | None = Field(default=None, allow_inf_nan=False)
    type: Literal["continuous", "integer"] = "continuous"
    options: list[Any] | None = None


class ObjectiveSpec(_Strict):
    metric: str
    roads: str | None = None
    k: float = Field(default=0.0, allow_inf_nan=False)
    sense: Literal["min", "max"] = "min"


class ConstraintSpec(_Strict):
    stroke_limit: float | None = Field(default=None, gt=0.0, allow_inf_nan=False)
    tyre_lift_off: bool = True
    static_sag: float | Literal["levelling"] = "levelling"


class DesignSpec(_Strict):
    name: str = "design"
    description: str = ""
    scenario: str | None = None
    base: dict[str, Any] = Field(default_factory=dict)
    generations: int = Field(default=40, ge=1, le=100_000, strict=True)
    population: int = Field(default=48, ge=2, le=100_000, strict=True)
    seed: int = Field(default=1, ge=0, strict=True)
    method: Literal["auto", "nsga2", "ga", "de"] = "auto"
    variables: dict[str, VariableSpec]
    roads: list[dict[str, Any]]
    objectives: list[ObjectiveSpec]
    constraints: ConstraintSpec = Field(default_factory=ConstraintSpec)


@dataclass
class RoadSet:
    """The roads every design runs, in groups (a Monte Carlo group holds one road per seed),
    each with its scenario ``[road]`` table (``tables``; a Monte Carlo road with its seed)."""

    roads: tuple[Road, ...]
    labels: tuple[str, ...]
    groups: dict[str, tuple[int, ...]]
    tables: tuple[dict[str, Any], ...] = ()


@dataclass
class TruckEvaluation:
    """What one design gave: each road metric over the road set, and its static sag [m]."""

    design: Design
    values: dict[str, np.ndarray]
    static_sag: float
    warnings: list[str] = field(default_factory=list)


@dataclass
class TruckProblem:
    """A truck design search: the base scenario, the space, the roads, objectives, limits.

    Attributes
    ----------
    name, description : labels.
    scenario : the base scenario (vehicle, damper, current, control, solver, duration).
    space : the design space.
    roads : the road set.
    objectives, constraints : the engine's objectives and constraints.
    generations, population, seed, method : the engine's settings.
    source : the file it was read from.
    """

    name: str
    description: str
    scenario: Scenario
    space: DesignSpace
    roads: RoadSet
    objectives: tuple[Objective, ...]
    constraints: tuple[Constraint, ...]
    generations: int = 40
    population: int = 48
    seed: int = 1
    method: str = "auto"
    source: str = "<design>"

    def configuration(self, design: Design) -> TruckConfiguration:
        """The truck of ``design`` (variables it leaves out keep the base scenario's values).

        Parameters
        ----------
        design : variable name to value; ``"damper"`` may give a
            :class:`~cargoride.damper.spencer.SpencerDamper` for the four corners.

        Returns
        -------
        TruckConfiguration
        """
        config = self.scenario.configuration()
        secondary = config.secondary
        if "spring_stiffness" in design:
            secondary = secondary.with_(spring_stiffness=(float(design["spring_stiffness"]),) * 4)
        if any(f"spring_stiffness_{corner}" in design for corner in CORNERS):
            rates = tuple(
                float(design.get(f"spring_stiffness_{corner}", rate))
                for corner, rate in zip(CORNERS, secondary.spring_stiffness, strict=True)
            )
            secondary = secondary.with_(spring_stiffness=rates)
        if "mounts" in design:
            secondary = secondary.with_(**design["mounts"])
        if "damper" in design:  # a damper object (the hardware chain), not a file variable
            secondary = secondary.with_(dampers=(design["damper"],) * 4)
        config = replace(config, secondary=secondary)
        scale = float(design.get("force_scale", 1.0))
        return config.with_damper_force_scale(scale) if scale != 1.0 else config

    def control(self, design: Design) -> ControlLaw:
        """The control law of ``design``.

        Parameters
        ----------
        design : variable name to value.

        Returns
        -------
        ControlLaw
        """
        law = self.scenario.control_law()
        changes = {k: design[k] for k in ("law", *GAINS) if k in design}
        return replace(law, **changes) if changes else law

    def current(self, design: Design) -> Any:
        """The constant (or initial) damper current of ``design`` [A]."""
        return float(design["current"]) if "current" in design else self.scenario.current

    def scenario_dict(self, design: Design, road: int = 0) -> dict[str, Any]:
        """``design`` on the road set's road ``road`` as a scenario dict (the schema of
        :mod:`cargoride.scenario`): the base scenario with the design's variables written into
        the tables that hold them, so that ``cargoride run`` simulates what the search did.

        Parameters
        ----------
        design : variable name to value (of the file's variables).
        road : index into :attr:`roads`.

        Returns
        -------
        dict
            The scenario, validated (:func:`cargoride.scenario.scenario_from_dict`).
        """
        data = self.scenario.resolved()
        data["name"] = f"{self.name}: {describe_design(design)}"
        data["road"] = dict(self.roads.tables[road])
        vehicle, damper = data["vehicle"], data["damper"]
        secondary = vehicle.setdefault("secondary", {})
        if "spring_stiffness" in design:
            secondary["spring_stiffness"] = float(design["spring_stiffness"])
        if any(f"spring_stiffness_{corner}" in design for corner in CORNERS):
            rates = self.configuration(design).secondary.spring_stiffness
            secondary["spring_stiffness"] = [float(k) for k in rates]
        if "mounts" in design:
            secondary.update({k: float(v) for k, v in design["mounts"].items()})
        damper["force_scale"] = self.scenario.damper.force_scale * float(
            design.get("force_scale", 1.0)
        )
        if "current" in design:
            data["current"] = float(design["current"])
        data["control"].update({k: design[k] for k in ("law", *GAINS) if k in design})
        scenario_from_dict(copy.deepcopy(data), f"{self.source} (a design)", self.scenario.base_dir)
        return data

    def evaluate(
        self, designs: list[Design], workers: int | None = None, executor: Executor | None = None
    ) -> list[TruckEvaluation]:
        """Run every design on every road in ONE metrics-only batch (or in chunks of it on an
        executor's workers, e.g. a Dask cluster; the numbers are the same).

        Parameters
        ----------
        designs : the designs of a generation.
        workers : threads of the batch in this process (default every core); unused with an
            executor, whose chunks run one thread each.
        executor : a :mod:`cargoride.studies.executors` executor; ``None`` runs here.

        Returns
        -------
        list of TruckEvaluation
            One per design.
        """
        n_roads = len(self.roads.roads)
        configs = [self.configuration(d) for d in designs]
        s = self.scenario
        settings = {
            "duration": s.duration,
            "sample_rate": s.sample_rate,
            "solver": s.solver_options(),
        }
        cases = [
            {"configuration": config, "road": road, "current": self.current(d),
             "control": self.control(d), **settings}
            for d, config in zip(designs, configs, strict=True)
            for road in self.roads.roads
        ]  # fmt: skip
        if executor is None:
            rows = _metrics_of_cases(cases, workers)
        else:
            size = max(1, -(-len(cases) // (2 * executor.workers)))
            chunks = [cases[i : i + size] for i in range(0, len(cases), size)]
            parts: list[list[dict[str, Any]]] = [[] for _ in chunks]
            for index, part in executor.map_chunks(_metrics_of_cases, chunks):
                parts[index] = part
            rows = [row for part in parts for row in part]
        ok = np.array([row["ok"] for row in rows], dtype=bool)
        messages = [row["message"] for row in rows]
        values = {name: np.array([row[name] for row in rows], dtype=float) for name in ROAD_METRICS}
        table = {
            name: np.where(ok, v, np.nan).reshape(len(designs), n_roads)
            for name, v in values.items()
        }
        evaluations = []
        for j, (design, config) in enumerate(zip(designs, configs, strict=True)):
            notes = [
                f"road {self.roads.labels[r]}: {messages[j * n_roads + r]}"
                for r in range(n_roads)
                if not ok[j * n_roads + r]
            ]
            evaluations.append(
                TruckEvaluation(
                    design, {k: v[j] for k, v in table.items()}, static_sag(config), notes
                )
            )
        return evaluations


def _metrics_of_cases(cases: list[dict[str, Any]], workers: int | None = 1) -> list[dict[str, Any]]:
    """The road metrics of ``cases`` (each a dict of ``configuration``, ``road``, ``current``,
    ``control``, ``duration``, ``sample_rate``, ``solver``) in one metrics-only batch: per case
    a dict of every :data:`ROAD_METRICS` value, ``ok`` and ``message`` (a module function, so
    that a process or a Dask worker can run a chunk of them)."""
    first = cases[0]
    out = simulate_batch(
        [c["configuration"] for c in cases],
        [c["road"] for c in cases],
        [c["current"] for c in cases],
        duration=first["duration"],
        sample_rate=first["sample_rate"],
        solver=first["solver"],
        channels="metrics",
        workers=workers,
        throw=False,
        control=[c["control"] for c in cases],
    )
    ok = np.asarray(out.ok, dtype=bool)
    values = {name: metric.of(out.data) for name, metric in ROAD_METRICS.items()}
    return [
        {
            **{name: float(v[i]) for name, v in values.items()},
            "ok": bool(ok[i]),
            "message": "" if ok[i] else out.message(i),
        }
        for i in range(len(cases))
    ]


def static_sag(config: TruckConfiguration) -> float:
    """Mean static deflection of the secondary springs under the loaded pallet: m g / sum k [m]."""
    mass = config.pallet.mass + sum(item.mass for item in config.cargo)
    return mass * G / sum(config.secondary.spring_stiffness)


def _aggregate(values: np.ndarray, k: float) -> float:
    """mean + k std over a group's roads (population std; NaN if a run failed)."""
    return float(np.mean(values) + k * np.std(values)) if values.size else math.nan


def _objective(spec: ObjectiveSpec, roads: RoadSet, source: str) -> Objective:
    if spec.metric not in ROAD_METRICS:
        raise UnknownNameError("objectives.metric", spec.metric, ROAD_METRICS, source)
    group = spec.roads or "all"
    if group not in roads.groups:
        raise UnknownNameError("objectives.roads", group, roads.groups, source)
    rows = np.array(roads.groups[group])
    name = spec.metric if group == "all" else f"{spec.metric}:{group}"
    if spec.k:
        name += f"+{spec.k:g}std"
    metric, k = spec.metric, spec.k
    units = ROAD_METRICS[metric].units
    return Objective(name, lambda e: _aggregate(e.values[metric][rows], k), spec.sense, units)


def _constraints(spec: ConstraintSpec) -> tuple[Constraint, ...]:
    out = []
    if spec.stroke_limit is not None:
        out.append(
            Constraint(
                "peak_damper_stroke",
                lambda e: float(np.max(e.values["peak_damper_stroke"])),
                spec.stroke_limit,
            )
        )
    if not spec.tyre_lift_off:
        out.append(Constraint("lift_off", lambda e: float(np.max(e.values["lift_off"])), 0.0))
    if spec.static_sag != "levelling":
        out.append(Constraint("static_sag", lambda e: e.static_sag, float(spec.static_sag)))
    return tuple(out)


def _variable(name: str, spec: VariableSpec, source: str) -> Variable:
    if name not in VARIABLES:
        raise UnknownNameError("variables", name, VARIABLES, source)
    where = f"variables.{name}"
    if spec.options is not None:
        if spec.low is not None or spec.high is not None:
            raise InputError(where, "options and low/high", "either options or low and high")
        for option in spec.options:
            _check_option(name, option, source)
        return Choice(name, tuple(spec.options))
    if spec.low is None or spec.high is None:
        raise InputError(where, spec.model_dump(), "low and high, or options", source)
    if name in ("law", "mounts"):
        raise InputError(where, spec.model_dump(), "options (a choice variable)", source)
    try:
        if spec.type == "integer":
            if spec.low != int(spec.low) or spec.high != int(spec.high):
                raise InputError(f"{where} bounds", [spec.low, spec.high], "whole numbers")
            return Integer(name, int(spec.low), int(spec.high))
        return Continuous(name, spec.low, spec.high)
    except InputError as error:
        raise with_source(error, source) from None


def _check_option(name: str, option: Any, source: str) -> None:
    where = f"variables.{name}.options"
    if name == "law":
        if option not in LAWS:
            raise UnknownNameError(where, str(option), LAWS, source)
    elif name == "mounts":
        if not isinstance(option, dict) or not option:
            raise InputError(where, option, f"tables of {', '.join(MOUNT_KEYS)} [m]", source)
        for key in option:
            if key not in MOUNT_KEYS:
                raise UnknownNameError(f"{where} key", key, MOUNT_KEYS, source)
    elif isinstance(option, bool) or not isinstance(option, int | float):
        raise InputError(where, option, "numbers", source)


def _road_set(entries: list[dict[str, Any]], source: str, base_dir: str) -> RoadSet:
    if not entries:
        raise InputError("roads", [], "at least one [[roads]] table", source)
    roads: list[Road] = []
    labels: list[str] = []
    tables: list[dict[str, Any]] = []
    groups: dict[str, list[int]] = {}
    for i, entry in enumerate(entries):
        table = dict(entry)
        name = str(table.pop("name", table.get("type", f"road{i}")))
        if name == "all" or name in groups:
            raise InputError(f"roads[{i}].name", name, "a unique group name other than 'all'")
        seeds = table.pop("seeds", None)
        where = f"{source} roads[{i}]"
        road = scenario_from_dict({"road": table}, where, base_dir).road_model()
        if seeds is None:
            variants: list[Road] = [road]
            changes: list[dict[str, Any]] = [{}]
        else:
            if not isinstance(road, ISO8608Road):
                raise InputError(f"roads[{i}].seeds", seeds, "only for type = 'iso8608'", source)
            ok = isinstance(seeds, int) and not isinstance(seeds, bool) and 1 <= seeds <= 10_000
            listed = isinstance(seeds, list) and all(
                isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds
            )
            if not (ok or (listed and seeds)):
                raise InputError(
                    f"roads[{i}].seeds", seeds, "a count 1 .. 10000 or a list of seeds", source
                )
            variants = [replace(road, seed=s) for s in (range(seeds) if ok else seeds)]
            changes = [{"seed": s} for s in (range(seeds) if ok else seeds)]
        groups[name] = []
        for j, variant in enumerate(variants):
            groups[name].append(len(roads))
            roads.append(variant)
            labels.append(name if len(variants) == 1 else f"{name}[{j}]")
            tables.append({**table, **changes[j]})
    groups_t = {k: tuple(v) for k, v in groups.items()}
    groups_t["all"] = tuple(range(len(roads)))
    return RoadSet(tuple(roads), tuple(labels), groups_t, tuple(tables))


def design_from_dict(
    data: dict[str, Any], source: str = "<design>", base_dir: str = "."
) -> TruckProblem:
    """Validate a design file given as a dict (see the module docstring).

    Parameters
    ----------
    data : the file's tables.
    source : the file's name, for errors.
    base_dir : the folder relative paths are taken from.

    Returns
    -------
    TruckProblem
    """
    try:
        spec = DesignSpec.model_validate(data)
    except ValidationError as error:
        raise schema_error(error, source, "design", model_keys(DesignSpec)) from None
    base: dict[str, Any] = {}
    if spec.scenario is not None:
        path = Path(spec.scenario)
        base = load_scenario(path if path.is_absolute() else Path(base_dir) / path).resolved()
        base.pop("road", None)
    scenario = scenario_from_dict(merge(base, spec.base), f"{source} [base]", base_dir)
    if not spec.variables:
        raise InputError("variables", {}, "at least one design variable", source)
    variables = tuple(_variable(n, v, source) for n, v in spec.variables.items())
    corners = [n for n in spec.variables if n.startswith("spring_stiffness_")]
    if corners and "spring_stiffness" in spec.variables:
        raise InputError(
            "variables",
            ["spring_stiffness", *corners],
            "either spring_stiffness (the four corners alike) or per-corner rates",
            source,
        )
    roads = _road_set(spec.roads, source, base_dir)
    if not spec.objectives:
        raise InputError("objectives", [], "at least one [[objectives]] table", source)
    objectives = tuple(_objective(o, roads, source) for o in spec.objectives)
    names = [o.name for o in objectives]
    if len(set(names)) < len(names):
        raise InputError("objectives", names, "different objectives", source)
    problem = TruckProblem(
        spec.name,
        spec.description,
        scenario,
        DesignSpace(variables),
        roads,
        objectives,
        _constraints(spec.constraints),
        spec.generations,
        spec.population,
        spec.seed,
        spec.method,
        source,
    )
    # every bound and choice builds, named as the file writes it: a mount outside the pallet
    # or a current beyond the damper's range fails here, not in generation 7
    for variable in variables:
        for where, value in _probe_values(variable):
            try:
                configuration = problem.configuration({variable.name: value})
                problem.control({variable.name: value})
                if variable.name == "current":
                    _check_current(value, configuration)
            except InputError as error:
                field = f"variables.{variable.name}.{where}"
                raise InputError(field, value, error.allowed, source) from None
    return problem


def _probe_values(variable: Variable) -> Sequence[tuple[str, Any]]:
    """(the key that holds it, value) of every bound or option of ``variable``."""
    if isinstance(variable, Choice):
        return [("options", option) for option in variable.options]
    return [("low", variable.low), ("high", variable.high)]


def _check_current(value: Any, configuration: TruckConfiguration) -> None:
    """A design current within every damper's input range."""
    limit = min(d.max_input for d in configuration.secondary.dampers)
    for current in np.atleast_1d(np.asarray(value, dtype=float)):
        if not 0.0 <= current <= limit:
            raise InputError("current", float(current), f"0 .. {limit:g} (the dampers' max_input)")


def load_design(path: str | Path) -> TruckProblem:
    """Read and validate a design TOML file.

    Parameters
    ----------
    path : the design file; relative paths inside it are taken from its folder.

    Returns
    -------
    TruckProblem
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("design file", str(path), "an existing TOML file")
    data = read_toml(path, "design file")
    return design_from_dict(data, str(path), str(path.parent.resolve()))
