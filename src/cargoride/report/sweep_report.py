"""A sweep's report: the grid, the metrics (with Monte Carlo means and spreads), the failures.

Written by ``cargoride study sweep`` into the output folder: ``report.md``, a self-contained
``report.html``, ``tables/results.csv`` (and ``tables/monte_carlo.csv``) and a figure.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd
import xarray as xr

from cargoride.metrics import flatten
from cargoride.report.document import Document
from cargoride.simulation import count_warnings
from cargoride.solver.status import Status
from cargoride.studies.runner import StudyResult

SWEEP_SECTIONS = (
    ("grid", "The grid"),
    ("results", "Results"),
    ("failures", "Failed cases and warnings"),
    ("reproduce", "How this report was made"),
)
"""Section ids and titles of a sweep's report."""


def write_sweep_report(result: StudyResult, folder: str | Path) -> dict[str, Path]:
    """Write a sweep's ``report.md``, ``report.html``, ``tables/results.csv`` and figure.

    Parameters
    ----------
    result : the sweep's Dataset and run statistics.
    folder : the output folder.

    Returns
    -------
    dict[str, Path]
        The report files written, by name (``markdown``, ``html``).
    """
    from cargoride.report.sweep_figure import grid_axes, plot_sweep

    folder = Path(folder)
    data = result.data
    report = Document(folder, SWEEP_SECTIONS)
    tables = folder / "tables"
    tables.mkdir(parents=True, exist_ok=True)
    ordinary, carlo = grid_axes(data)
    report.section("grid")
    if data.attrs.get("description"):
        report.paragraph(str(data.attrs["description"]))
    rows = []
    for dim in (*ordinary, *carlo):
        values = data[dim].to_numpy()
        shown = ", ".join(str(v) for v in values[:12]) + (" ..." if values.size > 12 else "")
        attrs = data[dim].attrs
        rows.append([dim, attrs.get("field", "(choices)"), values.size, attrs.get("units", ""),
                     "yes" if dim in carlo else "no", shown])  # fmt: skip
    report.table(["axis", "scenario field", "values", "units", "Monte Carlo", "values"], rows)
    swept = [str(data[dim].attrs["field"]) for dim in (*ordinary, *carlo)
             if "field" in data[dim].attrs]  # fmt: skip
    base = _without(json.loads(data.attrs.get("base_scenario", "{}")), swept)
    left_out = f" (the swept fields {', '.join(swept)} left out)" if swept else ""
    report.paragraph(f"Base scenario{left_out}: `{json.dumps(base, sort_keys=True)}`")
    report.section("results")
    report.figure(plot_sweep(data), "sweep", "Metrics against the first axis of the sweep.")
    metrics = [
        v for v in data.data_vars if data[v].dtype.kind == "f" and "time" not in data[v].dims
    ]
    flat = flatten(data[metrics])
    columns = [str(v) for v in flat.data_vars]
    frame = flat.assign(status=data["status"]).to_dataframe()
    frame.to_csv(tables / "results.csv")
    if carlo:
        grouped = flat.mean(carlo).rename({m: f"{m}_mean" for m in columns})
        spread = flat.std(carlo).rename({m: f"{m}_std" for m in columns})
        _table_frame(grouped.merge(spread)).to_csv(tables / "monte_carlo.csv")
        report.paragraph(
            f"Mean and standard deviation over {', '.join(carlo)}: `tables/monte_carlo.csv`."
        )
    shown_metrics = [m for m in ("peak_z_p", "rms_z_p", "rms_theta_p", "rms_phi_p",
                                 "transmissibility") if m in data]  # fmt: skip
    view = data[shown_metrics].mean(carlo) if carlo else data[shown_metrics]
    flat = _table_frame(view).reset_index()
    headers = [str(c) for c in flat.columns]
    report.table(headers, flat.to_numpy().tolist()[:200])
    report.section("failures")
    failed = frame[frame["status"] != Status.SUCCESS]
    warned = count_warnings(data["warnings"].values.ravel().tolist())
    if warned:
        report.paragraph(
            "Warnings: " + "; ".join(warned) + " (each case's are in the Dataset's `warnings`)."
        )
    if failed.empty:
        report.paragraph(
            "Every case reached its end time" + ("." if warned else ", without a warning.")
        )
    else:
        messages = data["message"].to_dataframe()
        report.table(
            [*messages.index.names, "message"],
            [[*(idx if isinstance(idx, tuple) else (idx,)), m]
             for idx, m in messages.loc[failed.index, "message"].items()],
        )  # fmt: skip
    report.section("reproduce")
    stats = result.stats
    report.paragraph(
        f"{stats.cases} cases ({stats.ran} simulated, {stats.resumed} resumed, {stats.failed} "
        f"failed) on the {stats.executor} executor with {stats.workers} worker(s) in "
        f"{stats.wall_time:.1f} s."
    )
    return report.write(f"cargoride sweep: {data.attrs.get('study', 'sweep')}")


def _without(scenario: dict[str, Any], fields: list[str]) -> dict[str, Any]:
    """``scenario`` without the dotted ``fields`` (``current``, ``road.height``)."""
    out = json.loads(json.dumps(scenario))
    for name in fields:
        *parents, key = name.split(".")
        table = out
        for parent in parents:
            table = table.get(parent, {}) if isinstance(table, dict) else {}
        if isinstance(table, dict):
            table.pop(key, None)
    return out


def _table_frame(data: xr.Dataset) -> pd.DataFrame:
    """``data`` as a table; a dimensionless one (a sweep whose only axes are averaged over)
    becomes a single row."""
    return data.to_dataframe() if data.dims else data.expand_dims("row").to_dataframe()


__all__ = ["SWEEP_SECTIONS", "write_sweep_report"]
