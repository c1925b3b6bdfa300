"""What the dashboard computes, without any user interface: a design is a scenario dict.

Each control of the dashboard sets one key of a scenario (``road.speed``, ``current``,
``control.law``, ...), so that a design is validated by the scenario reader
(:func:`cargoride.scenario.scenario_from_dict`), and a bad value raises the same
:class:`~cargoride.errors.InputError` as ``cargoride run`` on a file holding it. This module
imports no web framework, so that it can be tested and reused on its own.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from cargoride.cargo.profiles import Profile
from cargoride.errors import InputError
from cargoride.results import Result
from cargoride.scenario import ROAD_SPECS, Scenario, scenario_from_dict, without_none
from cargoride.toml_files import read_toml

FRAGILITY = "fragility"
"""The control that gives every cargo item the same fragility [g] (not a scenario key)."""
FILE_CARGO = "file"
"""The layout choice that keeps the cargo items of the scenario file."""
ROAD_TYPES = ("bump", "harmonic", "iso8608", "four-post")
"""The road types the dashboard offers (a measured road stays as its file gives it)."""
DEFAULT_SCENARIO: dict[str, Any] = {
    "name": "dashboard",
    "duration": 10.0,
    "current": 0.5,
    "vehicle": {"preset": "paper", "layout": "A", "geometry": "paper-table3"},
    "damper": {"preset": "paper-prototype"},
    "road": {"type": "bump", "height": 0.15, "length": 1.2, "speed": 1.5},
    "cargo": {"profile": "astm_d4169_truck_level_1"},
}
"""The design the dashboard starts with when no scenario file is given: the paper's speed bump
(§4.1.1) at 0.5 A, layout A, with the ASTM D4169 truck profile for the PSD margins."""


def read_design(path: str | Path | None) -> tuple[dict[str, Any], str, str]:
    """The scenario dict of a file (validated), its source name and its folder.

    Parameters
    ----------
    path : a scenario TOML file, or None for :data:`DEFAULT_SCENARIO`.

    Returns
    -------
    (data, source, base_dir): the file's data as written, the name errors give, and the folder
    relative paths inside it are taken from.
    """
    if path is None:
        return copy.deepcopy(DEFAULT_SCENARIO), "<dashboard>", str(Path.cwd())
    path = Path(path)
    if not path.is_file():
        raise InputError("scenario file", str(path), "an existing TOML file")
    data = read_toml(path, "scenario file")
    source, base_dir = str(path), str(path.parent.resolve())
    scenario_from_dict(data, source, base_dir)  # a bad file is refused before the app starts
    return data, source, base_dir


def get_value(data: Mapping[str, Any], key: str) -> Any:
    """The value at the dotted ``key`` of a scenario dict, with the scenario's default where the
    dict has none (``road.speed``, ``control.law``; :data:`FRAGILITY`: the items' common one).
    """
    scenario = scenario_from_dict(copy.deepcopy(dict(data)))
    if key == FRAGILITY:
        values = {item.fragility for item in scenario.configuration().cargo}
        return values.pop() if len(values) == 1 else None
    if key == "vehicle.secondary.spring_stiffness":
        return float(scenario.configuration().secondary.spring_stiffness[0])
    if key == "vehicle.layout" and scenario.vehicle.cargo is not None:
        return FILE_CARGO
    node: Any = scenario.model_dump(by_alias=True)
    for part in key.split("."):
        node = node.get(part) if isinstance(node, dict) else None
    return node


def apply(base: Mapping[str, Any], values: Mapping[str, Any]) -> dict[str, Any]:
    """A scenario dict: ``base`` with the controls' ``values`` set (dotted keys).

    Parameters
    ----------
    base : the scenario dict the dashboard started from (a file's data).
    values : dotted key -> value; None removes the key (the scenario's default applies).
        ``road.type`` keeps only the road keys that type has; ``road.class`` and ``road.k``
        exclude each other; ``vehicle.layout`` = :data:`FILE_CARGO` keeps the file's items;
        :data:`FRAGILITY` gives every item that fragility [g].

    Returns
    -------
    dict
        A new scenario dict (``base`` is not changed).
    """
    data = copy.deepcopy(dict(base))
    values = dict(values)
    road_type = values.pop("road.type", data.get("road", {}).get("type", "bump"))
    road = data.get("road", {}) if data.get("road", {}).get("type") == road_type else {}
    spec = ROAD_SPECS[road_type]
    valid = {field.alias or name for name, field in spec.model_fields.items()}
    road = {key: value for key, value in road.items() if key in valid}
    for key in [k for k in values if k.startswith("road.")]:
        name = key.removeprefix("road.")
        value = values.pop(key)
        if name in valid:
            road[name] = value
    if road.get("class") is not None:
        road.pop("k", None)
    data["road"] = {"type": road_type, **road}
    fragility = values.pop(FRAGILITY, None)
    layout = values.pop("vehicle.layout", None)
    vehicle = data.setdefault("vehicle", {})
    if layout is not None and layout != FILE_CARGO:
        vehicle.pop("cargo", None)
        vehicle["layout"] = layout
    for key, value in values.items():
        _set(data, key, value)
    if fragility is not None:
        scenario = scenario_from_dict(copy.deepcopy(data))
        items = [_item_dict(item) for item in scenario.configuration().cargo]
        vehicle["cargo"] = [{**item, "fragility": fragility} for item in items]
    return without_none(data)


def _item_dict(item: Any) -> dict[str, Any]:
    """A cargo item as the ``[[vehicle.cargo]]`` table of a scenario."""
    fields = ("name", "mass", "x", "y", "length", "width", "height")
    extra = ("fragility", "cushion_frequency", "cushion_damping")
    table = {name: getattr(item, name) for name in fields}
    table.update({name: getattr(item, name) for name in extra if getattr(item, name) is not None})
    return table


def _set(data: dict[str, Any], key: str, value: Any) -> None:
    *parents, last = key.split(".")
    node = data
    for part in parents:
        node = node.setdefault(part, {})
    if value is None:
        node.pop(last, None)
    else:
        node[last] = value


@dataclass
class Evaluation:
    """One design simulated: the scenario, its result and what the cargo feels.

    ``cargo`` is :func:`cargoride.item_metrics.cargo_metrics`, ``psd`` and ``srs`` the items'
    spectra, ``profile`` the chosen test profile (or None), ``pallet`` the pallet's
    (length, width) [m] and ``items`` each item's plan box (name, x, y, length, width) [m].
    """

    data: dict[str, Any]
    scenario: Scenario
    result: Result
    cargo: xr.Dataset
    psd: xr.Dataset
    srs: xr.Dataset
    profile: Profile | None
    pallet: tuple[float, float]
    items: list[tuple[str, float, float, float, float]]
    seconds: float

    def margins(self) -> dict[str, float]:
        """Each item's margin, the smallest over its axes: the profile margin [dB] with a
        profile, else the fragility margin [g]; NaN where neither is known."""
        name = "profile_margin" if "profile_margin" in self.cargo else "fragility_margin"
        if name not in self.cargo:
            return {str(item): math.nan for item in self.cargo["cargo_item"].values}
        worst = self.cargo[name].min("axis", skipna=True)
        items = worst["cargo_item"].values
        return {str(k): float(v) for k, v in zip(items, worst.values, strict=True)}

    @property
    def margin_unit(self) -> str:
        """The unit of :meth:`margins`: dB (profile) or g (fragility)."""
        return "dB" if "profile_margin" in self.cargo else "g"


def evaluate(data: Mapping[str, Any], source: str, base_dir: str) -> Evaluation:
    """Validate and simulate the scenario dict ``data``; its cargo metrics and spectra.

    Parameters
    ----------
    data : a scenario dict (:func:`apply`).
    source : the name errors give for the scenario (its file).
    base_dir : the folder relative paths are taken from.

    Returns
    -------
    Evaluation

    Raises
    ------
    InputError
        For a value the scenario reader or a model refuses (the same message as the CLI).
    """
    import time

    started = time.perf_counter()
    scenario = scenario_from_dict(copy.deepcopy(dict(data)), source, base_dir)
    options = scenario.cargo_options()
    configuration = scenario.configuration()
    result = scenario.run()
    cargo = result.cargo_metrics(options)
    items = [(c.name, c.x, c.y, c.length, c.width) for c in configuration.cargo]
    return Evaluation(
        data=dict(data),
        scenario=scenario,
        result=result,
        cargo=cargo,
        psd=result.psd(options),
        srs=result.srs(q=options.q),
        profile=options.profile_model(),
        pallet=(configuration.pallet.length, configuration.pallet.width),
        items=items,
        seconds=time.perf_counter() - started,
    )


MONTE_CARLO_METRICS = ("peak_z_p", "rms_z_p", "peak_acc", "rms_acc")
"""The metrics a Monte Carlo summarises (:data:`cargoride.metrics.RUN_METRICS` names)."""


def monte_carlo(
    scenario: Scenario,
    seeds: Sequence[int],
    progress: Callable[[int, int], None] | None = None,
    cancelled: Callable[[], bool] | None = None,
    chunk: int = 16,
) -> xr.Dataset | None:
    """The metrics of ``scenario`` on its ISO 8608 road for every seed, in chunks.

    Parameters
    ----------
    scenario : a scenario with an ``iso8608`` road; its seed is replaced by each of ``seeds``.
    seeds : the road seeds. [-]
    progress : called with (done, total) after each chunk.
    cancelled : asked before each chunk; True stops the run.
    chunk : cases per compiled batch call. [-]

    Returns
    -------
    The batch's metrics over ``case`` (one per seed done), or None if cancelled before any.
    """
    from cargoride.batch import simulate_batch

    if scenario.road.type != "iso8608":
        raise InputError(
            "road.type", scenario.road.type, "iso8608 for a Monte Carlo over road seeds"
        )
    road = scenario.road_model()
    configuration = scenario.configuration()
    given = scenario.current
    current = tuple(given) if isinstance(given, list) else given
    parts: list[xr.Dataset] = []
    for start in range(0, len(seeds), chunk):
        if cancelled is not None and cancelled():
            break
        part = [int(s) for s in seeds[start : start + chunk]]
        roads = [_with_seed(road, seed) for seed in part]
        batch = simulate_batch(
            configuration, roads, current, duration=scenario.duration,
            sample_rate=scenario.sample_rate, solver=scenario.solver_options(),
            channels="metrics", workers=1, labels=[str(s) for s in part],
            control=scenario.control_law(), throw=False,
        )  # fmt: skip
        parts.append(batch.data)
        if progress is not None:
            progress(start + len(part), len(seeds))
    if not parts:
        return None
    return xr.concat(parts, dim="case")


def _with_seed(road: Any, seed: int) -> Any:
    return dataclasses.replace(road, seed=seed)


def monte_carlo_table(metrics: xr.Dataset) -> list[tuple[str, str, float, float, float]]:
    """Rows (metric, unit, mean, standard deviation, 95th percentile) over the seeds of a
    :func:`monte_carlo` result; per-item metrics get one row per item (``peak_acc_m5``)."""
    from cargoride.metrics import flatten

    rows = []
    chosen = metrics[[m for m in MONTE_CARLO_METRICS if m in metrics]]
    flat = flatten(chosen.isel(case=0)).data_vars
    for key in flat:
        name = str(key)
        values = _flat_values(chosen, name)
        unit = str(flat[key].attrs.get("units", ""))
        rows.append((name, unit, float(np.mean(values)), float(np.std(values)), _p95(values)))
    return rows


def _flat_values(metrics: xr.Dataset, flat_name: str) -> np.ndarray:
    """The values over ``case`` of a flat metric name (``peak_acc_m5`` or ``rms_z_p``)."""
    if flat_name in metrics:
        return np.asarray(metrics[flat_name].values, dtype=float)
    for name in metrics.data_vars:
        prefix = f"{name}_"
        if flat_name.startswith(prefix) and "cargo_item" in metrics[name].dims:
            item = flat_name.removeprefix(prefix)
            return np.asarray(metrics[name].sel(cargo_item=item).values, dtype=float)
    raise KeyError(flat_name)


def _p95(values: np.ndarray) -> float:
    return float(np.percentile(values, 95.0))


def describe_scenario(data: Mapping[str, Any]) -> str:
    """One line naming a scenario dict's road and its current or control law (the pinned
    and last designs of the dashboard; :func:`cargoride.design.truck.describe_design` names a
    design's variables)."""
    road = data.get("road", {})
    control = data.get("control", {}).get("law", "constant")
    current = data.get("current", 0.0)
    damper = f"{current} A" if control == "constant" else control
    shown = {k: v for k, v in road.items() if k != "type"}
    return f"{road.get('type', 'bump')} {json.dumps(shown)}; {damper}"


SEARCH_BOUNDS = {
    "damper.force_scale": (0.02, 1.0),
    "vehicle.secondary.spring_stiffness": (1.5e4, 1.2e5),
}
"""The dashboard's design search: the control it varies -> its (low, high) bounds (force scale
[-], spring rate of each corner [N/m])."""
SEARCH_SEEDS = 4
"""ISO 8608 road seeds every design of the search runs (common random numbers)."""


class SearchCancelled(Exception):
    """Raised inside a dashboard search when the user cancels it."""


@dataclass
class SearchOutcome:
    """What the dashboard's design search found.

    Attributes
    ----------
    objective : the metric minimised (``worst_item_rms_g_z+1std`` or ``worst_item_peak_g_z``).
    units : its units.
    best : the best feasible design found, control key -> value (None if none).
    best_value : its objective.
    start_value : the objective of the design the search started from (the page's).
    start : the page's values of the varied controls.
    generations : generations finished (fewer than asked when cancelled).
    cancelled : True if the user stopped it.
    """

    objective: str
    units: str
    best: dict[str, float] | None
    best_value: float
    start_value: float
    start: dict[str, float]
    generations: int
    cancelled: bool


def design_search(
    data: Mapping[str, Any],
    source: str,
    base_dir: str,
    generations: int = 8,
    population: int = 12,
    progress: Callable[[int, int], None] | None = None,
    cancelled: Callable[[], bool] | None = None,
) -> SearchOutcome:
    """A small design search around the page's design (:mod:`cargoride.design`): the damper
    force scale and the corners' common spring rate (:data:`SEARCH_BOUNDS`), everything else
    as the page sets it; on an ISO 8608 road the worst item's vertical RMS acceleration, mean
    + 1 std over :data:`SEARCH_SEEDS` seeds, else its vertical peak, is minimised, with the
    damper strokes within +-50 mm and the tyres on the road.

    Parameters
    ----------
    data : the page's scenario dict (:func:`apply`).
    source, base_dir : as :func:`evaluate`.
    generations, population : of the genetic algorithm.
    progress : called with (generations done, generations) after each.
    cancelled : asked before each generation; True stops the search (best so far kept).

    Returns
    -------
    SearchOutcome
    """
    from cargoride.design.engine import optimise
    from cargoride.design.truck import ROAD_METRICS, design_from_dict

    scenario = scenario_from_dict(copy.deepcopy(dict(data)), source, base_dir)
    start = {key: float(get_value(data, key)) for key in SEARCH_BOUNDS}
    base = copy.deepcopy(dict(data))
    road = base.pop("road", {})
    base.setdefault("damper", {})["force_scale"] = 1.0
    base.get("vehicle", {}).get("secondary", {}).pop("spring_stiffness", None)
    iso = scenario.road.type == "iso8608"
    metric = "worst_item_rms_g_z" if iso else "worst_item_peak_g_z"
    names = {
        "damper.force_scale": "force_scale",
        "vehicle.secondary.spring_stiffness": "spring_stiffness",
    }
    spec = {
        "base": base,
        "variables": {names[k]: {"low": lo, "high": hi} for k, (lo, hi) in SEARCH_BOUNDS.items()},
        "roads": [{**road, "name": "road", **({"seeds": SEARCH_SEEDS} if iso else {})}],
        "objectives": [{"metric": metric, "k": 1.0 if iso else 0.0}],
        "constraints": {"stroke_limit": 0.05, "tyre_lift_off": False},
        "generations": generations,
        "population": population,
        "method": "ga",
    }
    problem = design_from_dict(spec, source, base_dir)
    (objective,) = problem.objectives
    seen: list[tuple[float, dict[str, float]]] = []
    done = [0]

    def evaluate(designs: list[dict[str, Any]]) -> list[Any]:
        if cancelled is not None and cancelled():
            raise SearchCancelled
        evaluations = problem.evaluate(designs, workers=1)
        for e in evaluations:
            value = objective.function(e)
            if math.isfinite(value) and all(c.function(e) <= c.upper for c in problem.constraints):
                seen.append((value, dict(e.design)))
        done[0] += 1
        if progress is not None:
            progress(done[0], generations)
        return evaluations

    first = {names[k]: v for k, v in start.items()}
    start_value = objective.function(problem.evaluate([first], workers=1)[0])
    stopped = False
    try:
        optimise(
            problem.space, evaluate, problem.objectives, problem.constraints,
            generations=generations, population=population, seed=problem.seed, method="ga",
        )  # fmt: skip
    except SearchCancelled:
        stopped = True
    best_value, best = min(seen, key=lambda row: row[0]) if seen else (math.nan, None)
    keys = {v: k for k, v in names.items()}
    return SearchOutcome(
        objective=objective.name,
        units=ROAD_METRICS[metric].units,
        best=None if best is None else {keys[n]: float(v) for n, v in best.items()},
        best_value=float(best_value),
        start_value=float(start_value),
        start=start,
        generations=done[0],
        cancelled=stopped,
    )
