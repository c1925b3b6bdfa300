"""A truck design search from start to finish: optimise, pick, compare, write (docs/design.md).

:func:`run_design` runs the engine on a :class:`~cargoride.design.truck.TruckProblem` with a
checkpoint in the output folder, picks the recommended design from the front, evaluates it
next to the paper's design (the base truck with the base damper, force scale 1, constant 0 A
and 1.6 A) on the same road set, finds which constraint binds at the recommendation, and
writes ``designs.nc`` (every evaluated design), ``designs.csv``, ``front.csv``,
``comparison.csv`` and ``recommended.toml`` (the recommended design as a scenario file).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr

from cargoride.design.engine import FAILED, DesignResult, optimise
from cargoride.design.space import Choice, Design
from cargoride.design.truck import TruckEvaluation, TruckProblem, describe_design
from cargoride.files import atomic_write
from cargoride.results import file_attrs, save_dataset
from cargoride.studies.executors import Executor
from cargoride.vehicle.assembly import build_model
from cargoride.vehicle.locking import locking_at_zero_current

CHECKPOINT = "checkpoint.npz"
RECOMMENDED = "recommended.toml"
PAPER_DESIGNS = {
    "paper 0 A": {"force_scale": 1.0, "current": 0.0, "law": "constant"},
    "paper 1.6 A": {"force_scale": 1.0, "current": 1.6, "law": "constant"},
}
ACTIVE_MARGIN = 0.02  # a constraint within 2 % of its limit counts as reached [-]


@dataclass
class DesignRun:
    """A finished truck design search.

    Attributes
    ----------
    problem : the search.
    result : the engine's result (every evaluated design, the front).
    recommended : the row of the recommended design in ``result``.
    comparison : objectives and constraint values of the recommended design and the paper's
        designs, one row each (a DataFrame indexed by design label), with each damper's
        equivalent damping ratio at 0 A and the limit it points to
        (:func:`cargoride.vehicle.locking.locking_at_zero_current`).
    active : the constraints that bind at the recommendation: a design that breaks only that
        constraint is better in every objective, or the recommendation is within 2 % of it.
    files : the files written, by name.
    """

    problem: TruckProblem
    result: DesignResult
    recommended: int
    comparison: pd.DataFrame
    active: list[str]
    files: dict[str, Path]


def recommend(result: DesignResult) -> int:
    """The front member nearest the ideal point, objectives scaled to 0 .. 1 over the front
    (for one objective simply the best).

    Parameters
    ----------
    result : the engine's result.

    Returns
    -------
    int
        A row of ``result``; -1 if no design is feasible.
    """
    if result.front.size == 0:
        return -1
    F = result.F[result.front] * result.signs  # every objective minimised
    span = np.ptp(F, axis=0)
    scaled = (F - F.min(axis=0)) / np.where(span > 0, span, 1.0)
    return int(result.front[int(np.argmin(np.linalg.norm(scaled, axis=1)))])


def active_constraints(result: DesignResult, row: int, upper: list[float]) -> list[str]:
    """The constraints that bind at ``row`` (see :class:`DesignRun`).

    Parameters
    ----------
    result : the engine's result.
    row : the design looked at.
    upper : each constraint's limit, for the 2 % margin.

    Returns
    -------
    list of str
        Constraint names.
    """
    if row < 0 or not result.constraints:
        return []
    F, G = result.F * result.signs, result.G
    better = np.all(F <= F[row], axis=1) & np.any(F < F[row], axis=1)
    active = []
    for j, name in enumerate(result.constraints):
        others = np.delete(G, j, axis=1)
        only_this = (G[:, j] > 0) & np.all(others <= 0, axis=1)
        near = G[row, j] >= -ACTIVE_MARGIN * max(abs(upper[j]), 1e-12) and upper[j] != 0.0
        if np.any(only_this & better) or near:
            active.append(name)
    return active


def run_design(
    problem: TruckProblem,
    folder: str | Path,
    *,
    resume: bool = False,
    workers: int | None = None,
    progress: Callable[[int, int, dict[str, float]], None] | None = None,
    executor: Executor | None = None,
) -> DesignRun:
    """Run the design search of ``problem`` into ``folder`` (see the module docstring).

    Parameters
    ----------
    problem : the truck design search (:func:`cargoride.design.truck.load_design`).
    folder : where the checkpoint and the tables go.
    resume : continue from the checkpoint in ``folder``.
    workers : threads of each generation's batch (default every core).
    progress : as :func:`cargoride.design.engine.optimise`.
    executor : run each generation in chunks on this executor (e.g. a Dask cluster,
        :func:`cargoride.studies.executors.make_executor`); ``None``: one batch here.

    Returns
    -------
    DesignRun
    """
    folder = Path(folder)
    result = optimise(
        problem.space,
        lambda designs: problem.evaluate(designs, workers, executor),
        problem.objectives,
        problem.constraints,
        generations=problem.generations,
        population=problem.population,
        seed=problem.seed,
        method=problem.method,
        checkpoint=folder / CHECKPOINT,
        resume=resume,
        progress=progress,
    )
    row = recommend(result)
    upper = [c.upper for c in problem.constraints]
    active = active_constraints(result, row, upper)
    labelled: dict[str, Design] = dict(PAPER_DESIGNS)
    if row >= 0:
        labelled = {"recommended": result.designs([row])[0], **labelled}
    evaluations = problem.evaluate(list(labelled.values()), workers, executor)
    comparison = _comparison(problem, labelled, evaluations)
    files = {
        "designs.nc": save_dataset(designs_dataset(problem, result), folder / "designs.nc"),
        **(
            {
                RECOMMENDED: write_recommended(
                    problem, result.designs([row])[0], folder / RECOMMENDED
                )
            }
            if row >= 0
            else {}
        ),
        "designs.csv": _write_csv(_table(problem, result, None), folder / "designs.csv"),
        "front.csv": _write_csv(_table(problem, result, result.front), folder / "front.csv"),
        "comparison.csv": _write_csv(comparison, folder / "comparison.csv"),
    }
    return DesignRun(problem, result, row, comparison, active, files)


def write_recommended(problem: TruckProblem, design: Design, path: Path) -> Path:
    """Write ``design`` as a scenario file on the road set's first road, which ``cargoride
    run`` simulates as the search did (:meth:`TruckProblem.scenario_dict`).

    Parameters
    ----------
    problem : the search.
    design : the design (the recommended one).
    path : the file written (atomically).

    Returns
    -------
    Path
    """
    from cargoride.scenario import scenario_toml

    roads = problem.roads.labels
    header = [
        f"# The recommended design of the search {problem.name!r} ({problem.source}):",
        f"# {describe_design(design)}.",
        f"# On its first road, {roads[0]!r}; the search also ran it on: "
        + (", ".join(roads[1:]) or "no other road")
        + ". Change [road] to run another.",
        "",
    ]
    scenario = scenario_toml(problem.scenario_dict(design), problem.scenario.base_dir)
    text = "\n".join(header) + scenario
    return atomic_write(path, lambda handle: handle.write(text))


def _comparison(
    problem: TruckProblem, labelled: dict[str, Design], evaluations: list[TruckEvaluation]
) -> pd.DataFrame:
    rows = []
    for (label, design), evaluation in zip(labelled.items(), evaluations, strict=True):
        row: dict[str, Any] = {"design": label}
        row.update({o.name: o.function(evaluation) for o in problem.objectives})
        for c in problem.constraints:
            row[f"{c.name} (limit {c.upper:g})"] = c.function(evaluation)
        row["feasible"] = all(c.function(evaluation) <= c.upper for c in problem.constraints)
        if not any(c.name == "static_sag" for c in problem.constraints):
            row["static_sag"] = evaluation.static_sag
        verdict = locking_at_zero_current(build_model(problem.configuration(design)))
        row["damping ratio at 0 A"] = verdict.damping_ratio
        row["limit at 0 A"] = verdict.limit
        row["variables"] = json.dumps(design, sort_keys=True)
        rows.append(row)
    return pd.DataFrame(rows).set_index("design")


def _plain(value: Any) -> Any:
    return json.dumps(value, sort_keys=True) if isinstance(value, dict) else value


def _table(problem: TruckProblem, result: DesignResult, rows: np.ndarray | None) -> pd.DataFrame:
    index = np.arange(len(result.X)) if rows is None else rows
    designs = result.designs(index) if len(index) else []
    table = pd.DataFrame(
        {name: [_plain(d[name]) for d in designs] for name in problem.space.names}, index=index
    )
    table.index.name = "design"
    for j, name in enumerate(result.objectives):
        table[name] = np.where(result.F[index, j] < FAILED, result.F[index, j], np.nan)
    for j, name in enumerate(result.constraints):
        table[f"{name} margin"] = result.G[index, j]
    table["feasible"] = result.feasible[index]
    table["generation"] = result.generation[index]
    return table


def _write_csv(table: pd.DataFrame, path: Path) -> Path:
    return atomic_write(path, lambda handle: table.to_csv(handle, lineterminator="\n"))


def designs_dataset(problem: TruckProblem, result: DesignResult) -> xr.Dataset:
    """Every evaluated design as a Dataset over ``design``: the variables (a choice as its
    option's index, the options in the attributes), objectives, constraint margins,
    ``feasible``, ``on_front`` and ``generation``.

    Parameters
    ----------
    problem : the search.
    result : its result.

    Returns
    -------
    xarray.Dataset
    """
    designs = result.designs(np.arange(len(result.X)))
    data: dict[str, Any] = {}
    for variable in problem.space.variables:
        values = [d[variable.name] for d in designs]
        if isinstance(variable, Choice):
            codes = [variable.options.index(v) for v in values]
            attrs = {"options": json.dumps(list(variable.options))}
            data[variable.name] = ("design", np.array(codes, dtype=np.int64), attrs)
        else:
            data[variable.name] = ("design", np.array(values, dtype=float))
    for j, name in enumerate(result.objectives):
        column = np.where(result.F[:, j] < FAILED, result.F[:, j], np.nan)
        data[f"objective_{j}"] = ("design", column, {"long_name": name})
    for j, name in enumerate(result.constraints):
        data[f"margin_{name}"] = ("design", result.G[:, j], {"long_name": f"{name} - limit"})
    on_front = np.zeros(len(result.X), bool)
    on_front[result.front] = True
    data["feasible"] = ("design", result.feasible)
    data["on_front"] = ("design", on_front)
    data["generation"] = ("design", result.generation.astype(np.int64))
    file: dict[str, Any] = {
        **file_attrs("cargoride design optimise"),
        "design_name": problem.name,
        "roads": json.dumps(list(problem.roads.labels)),
        "seed": problem.seed,
    }
    return xr.Dataset(data, coords={"design": np.arange(len(result.X))}, attrs=file)
