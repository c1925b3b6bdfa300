"""A sweep's report: the grid, the metrics (with Monte Carlo means, spreads and percentiles,
the cargo's worst item), the failures.

Written by ``cargoride study sweep`` into the output folder: ``report.md``, a self-contained
``report.html``, ``tables/results.csv`` (and ``tables/monte_carlo.csv``) and a figure.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd
import xarray as xr

from cargoride.metrics import CARGO_ITEM, flatten
from cargoride.report.document import Document
from cargoride.simulation import count_warnings
from cargoride.solver.status import Status
from cargoride.studies.monte_carlo import seed_statistics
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
    from cargoride.report.sweep_figure import DEFAULT_METRICS, grid_axes, plot_sweep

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
    data = _with_worst_items(data)
    report.figure(
        plot_sweep(data, (*DEFAULT_METRICS, *WORST_ITEM)),
        "sweep",
        "Metrics against the first axis of the sweep; the cargo's are the worst item's.",
    )
    metrics = [
        v for v in data.data_vars if data[v].dtype.kind == "f" and "time" not in data[v].dims
    ]
    flat = flatten(data[metrics])
    columns = [str(v) for v in flat.data_vars]
    frame = flat.assign(status=data["status"]).to_dataframe()
    frame.to_csv(tables / "results.csv")
    if carlo:
        stacked = flat.stack(realisation=carlo).drop_vars(["realisation", *carlo])
        stats = seed_statistics(stacked, "realisation")
        wide = xr.Dataset(
            {f"{m}_{label}": stats[m].sel(statistic=label, drop=True) for m in columns
             for label in stats["statistic"].values}
        )  # fmt: skip
        _table_frame(wide).to_csv(tables / "monte_carlo.csv")
        labels = ", ".join(str(v) for v in stats["statistic"].values)
        report.paragraph(
            f"Over {', '.join(carlo)} ({stats.attrs['realisations']} realisations) each metric's "
            f"{labels} (mean, standard deviation, standard error of the mean, percentiles): "
            "`tables/monte_carlo.csv`."
        )
    shown_metrics = [m for m in ("peak_z_p", "rms_z_p", "rms_theta_p", "rms_phi_p",
                                 "transmissibility", *WORST_ITEM) if m in data]  # fmt: skip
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
    run = result.stats
    report.paragraph(
        f"{run.cases} cases ({run.ran} simulated, {run.resumed} resumed, {run.failed} "
        f"failed) on the {run.executor} executor with {run.workers} worker(s) in "
        f"{run.wall_time:.3g} s of wall time; the simulated cases took {run.case_time:.3g} s of "
        f"wall time and {run.case_cpu_time:.3g} s of CPU time between them (resumed cases "
        "count none; start-up, compilation and writing are the rest)."
    )
    return report.write(f"cargoride sweep: {data.attrs.get('study', 'sweep')}")


WORST_ITEM = {"worst_peak_g_z": "worst item's peak vertical acc.",
              "worst_rms_g_z": "worst item's RMS vertical acc."}  # fmt: skip
"""The cargo metrics of a sweep's figure and table (the largest over the cargo items of
``peak_g_z`` and of the broadband ``rms_g_z``), with their labels."""


def _with_worst_items(data: xr.Dataset) -> xr.Dataset:
    """``data`` with :data:`WORST_ITEM`: the largest ``peak_g_z`` and ``rms_g_z`` over the
    cargo items (NaN for an item a case does not have is skipped), where the study has them."""
    out = data
    for name, long_name in WORST_ITEM.items():
        source = name.removeprefix("worst_")
        if source in data and CARGO_ITEM in data[source].dims:
            worst = data[source].max(CARGO_ITEM)
            description = f"largest over the cargo items of {source}"
            out = out.assign({name: worst.assign_attrs(
                units=data[source].attrs.get("units", "g"), long_name=long_name,
                description=description,
            )})  # fmt: skip
    return out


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
