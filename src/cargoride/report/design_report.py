"""The design search's report: the Pareto front with the paper's designs marked, the
recommended design next to the paper's at 0 A and 1.6 A, and the constraint that binds."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cargoride.design.engine import FAILED
from cargoride.design.search import DesignRun
from cargoride.design.space import Choice, Variable
from cargoride.design.truck import describe_design
from cargoride.report.document import Document

DESIGN_SECTIONS = (
    ("search", "The search"),
    ("front", "Pareto front"),
    ("recommended", "Recommended design"),
    ("reproduce", "Reproduce"),
)


def plot_front(run: DesignRun) -> Figure:
    """The first two objectives of every evaluated design (grey: infeasible), the front, the
    recommended design and the paper's designs; one objective: its value per generation.

    Parameters
    ----------
    run : a finished design search.

    Returns
    -------
    A figure on the Agg canvas.
    """
    result, comparison = run.result, run.comparison
    figure = Figure(figsize=(7.0, 5.0), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots()
    F = np.where(result.F < FAILED, result.F, np.nan)
    names = result.objectives
    if len(names) >= 2:
        x, y = F[:, 0], F[:, 1]
        ok = result.feasible
        axes.scatter(x[~ok], y[~ok], s=8, c="0.8", label="infeasible")
        axes.scatter(x[ok], y[ok], s=8, c="tab:blue", alpha=0.4, label="feasible")
        front = result.front
        axes.plot(x[front], y[front], "o-", c="tab:red", ms=4, label="Pareto front")
        for label, marker in (("paper 0 A", "s"), ("paper 1.6 A", "^"), ("recommended", "*")):
            if label in comparison.index:
                px, py = comparison.loc[label, names[0]], comparison.loc[label, names[1]]
                axes.plot(px, py, marker, c="k", ms=11 if marker == "*" else 8, label=label)
        axes.set_xlabel(_label(run, 0))
        axes.set_ylabel(_label(run, 1))
    else:
        axes.scatter(result.generation, F[:, 0], s=8, c="tab:blue", alpha=0.4, label="designs")
        for label, style in (("paper 0 A", "--"), ("paper 1.6 A", ":")):
            if label in comparison.index:
                axes.axhline(comparison.loc[label, names[0]], ls=style, c="k", label=label)
        axes.set_xlabel("generation")
        axes.set_ylabel(_label(run, 0))
    axes.legend(fontsize="small")
    axes.grid(alpha=0.3)
    axes.set_title(run.problem.name)
    return figure


def write_design_report(run: DesignRun, folder: str | Path) -> dict[str, Path]:
    """Write the search's ``report.md``, ``report.html`` and ``figures/front.png``.

    Parameters
    ----------
    run : a finished design search.
    folder : the output folder.

    Returns
    -------
    dict[str, Path]
        The report files written, by name (``markdown``, ``html``).
    """
    problem, result = run.problem, run.result
    report = Document(Path(folder), DESIGN_SECTIONS)
    report.section("search")
    if problem.description:
        report.paragraph(problem.description)
    report.table(
        ["variable", "type", "range or options"],
        [[v.name, type(v).__name__.lower(), _range(v)] for v in problem.space.variables],
    )
    limits = ", ".join(f"{c.name} <= {c.upper:g}" for c in problem.constraints) or "none"
    report.paragraph(
        f"{result.generation.max()} generations x {problem.population} designs on "
        f"{len(problem.roads.roads)} roads ({', '.join(problem.roads.labels)}), the same roads "
        f"for every design; seed {problem.seed}. Objectives: "
        f"{', '.join(f'{o.name} [{o.units}]' if o.units else o.name for o in problem.objectives)}"
        f". Constraints: {limits}."
    )
    report.section("front")
    report.figure(plot_front(run), "front", "Objectives of every evaluated design.")
    report.paragraph(
        f"{result.front.size} designs on the front of {len(result.X)} evaluated "
        f"({int(result.feasible.sum())} feasible): `front.csv`, `designs.csv`, `designs.nc`."
    )
    report.section("recommended")
    if run.recommended < 0:
        report.paragraph("No evaluated design keeps every constraint.")
    else:
        design = result.designs([run.recommended])[0]
        report.paragraph(f"Recommended design: {describe_design(design)}.")
        columns = [c for c in run.comparison.columns if c != "variables"]
        table = run.comparison[columns]
        rows = [[label, *table.loc[label].tolist()] for label in table.index]
        units = {o.name: o.units for o in problem.objectives if o.units}
        report.table(["design", *(f"{c} [{units[c]}]" if c in units else c for c in columns)], rows)
        broken = _broken_constraints(run.comparison)
        if broken:
            report.paragraph(
                "Why the others are not feasible: "
                + "; ".join(f"{label} breaks {', '.join(why)}" for label, why in broken.items())
                + "."
            )
        locked = [
            label
            for label in run.comparison.index
            if run.comparison.loc[label, "limit at 0 A"] == "locked"
        ]
        if locked:
            report.paragraph(
                f"Warning: the damper of {', '.join(locked)} locks the pallet to the chassis "
                "even at 0 A (equivalent damping above the critical damping of a corner on a "
                "+-15 mm stroke at the heave frequency): the suspension does not isolate, "
                "whatever the current."
            )
        if run.active:
            report.paragraph(
                f"Active constraint(s) at the recommended design: {', '.join(run.active)} "
                "(a design that breaks only this limit is better in every objective, or the "
                "design is within 2 % of it): relaxing it would buy the cargo more."
            )
        else:
            report.paragraph("No constraint is active at the recommended design.")
        if "recommended.toml" in run.files:
            report.paragraph(
                "The recommended design as a scenario file, on the search's first road "
                f"({run.problem.roads.labels[0]}): `cargoride run recommended.toml -o OUT/`."
            )
    report.section("reproduce")
    report.paragraph(f"`cargoride design optimise {problem.source} -o OUT/`")
    return report.write(f"cargoride design search: {problem.name}")


def _label(run: DesignRun, index: int) -> str:
    objective = run.problem.objectives[index]
    return f"{objective.name} [{objective.units}]" if objective.units else objective.name


def _range(variable: Variable) -> str:
    if isinstance(variable, Choice):
        return ", ".join(json.dumps(o, sort_keys=True) for o in variable.options)
    return f"{variable.low} .. {variable.high}"


def _broken_constraints(comparison: Any) -> dict[str, list[str]]:
    """The constraints each row of the comparison breaks: ``name (value > limit)``, from its
    ``"name (limit L)"`` columns."""
    broken: dict[str, list[str]] = {}
    for column in comparison.columns:
        match = re.fullmatch(r"(.+) \(limit (.+)\)", str(column))
        if match is None:
            continue
        limit = float(match.group(2))
        for label in comparison.index:
            value = float(comparison.loc[label, column])
            if value > limit * (1.0 + 1e-12):
                broken.setdefault(str(label), []).append(
                    f"{match.group(1)} ({value:.3g} > {limit:g})"
                )
    return broken
