"""The inverse question of the paper study, and its re-run with a damper sized for the pallet
(docs/paper_study.md, docs/design.md).

*Inverse*: for each heave row of Table 4 (peak and RMS pallet heave on the harmonic, bump and
random road at 0, 0.5 and 1.6 A, layout A) the paper's truck runs with its damper's force
scaled by s (:meth:`cargoride.vehicle.parameters.TruckConfiguration.with_damper_force_scale`,
``[damper] force_scale``) over a logarithmic grid of s, and the scales at which cargoride's
value crosses the paper's are interpolated (linear in log s, :func:`inverse_table`). The ratio
of the scale that reproduces the 1.6 A row to the one that reproduces the 0 A row is the force
range the paper's numbers imply (:func:`implied_force_range`), to be set against Table 2's 1.92
(2 A over 0 A). In the paper study the grid is the study ``inverse`` (resumable like the
others); :func:`inverse_force_scales` runs the same grid as one batch on its own.

*Sized*: :func:`sized_force_scale` picks from the same grid the scale whose 0 A runs give the
cargo the least RMS acceleration on the paper's roads, and the paper's Table 4 and 5 cases run
again with it (the studies ``sized_table4`` and ``sized_table5``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr

from cargoride.batch import simulate_batch
from cargoride.presets.paper import PAPER_ROADS, paper_configuration
from cargoride.solver.status import Status
from cargoride.studies.paper_values import paper_values

HEAVE_METRICS = ("peak_z_p", "rms_z_p")
SCALES = tuple(float(s) for s in np.round(np.geomspace(0.01, 1.0, 7), 6))
"""The force scales tried: 0.01 to 1, 7 points evenly spaced in log s (a factor 2.15 between
neighbours). Below 0.01 no Table 4 value is reproduced and a run costs several times more. [-]"""


def _crossings(scales: np.ndarray, values: np.ndarray, target: float) -> list[float]:
    """Scales where ``values - target`` changes sign, interpolated linearly in log s."""
    found: list[float] = []
    diff = values - target
    for k in range(len(scales) - 1):
        a, b = diff[k], diff[k + 1]
        if not (math.isfinite(a) and math.isfinite(b)) or a * b > 0 or a == b:
            continue
        u = a / (a - b)
        s = float(math.exp((1 - u) * math.log(scales[k]) + u * math.log(scales[k + 1])))
        if not found or not math.isclose(s, found[-1], rel_tol=1e-12):  # a grid point hit
            found.append(s)
    return found


def heave_rows(
    values: list[dict[str, Any]] | None = None, roads: Sequence[str] | None = None
) -> list[dict[str, Any]]:
    """The heave rows of the paper's Table 4 (peak and RMS pallet heave, layout A).

    Parameters
    ----------
    values : the paper's values (:func:`cargoride.studies.paper_values.paper_values`).
    roads : the roads kept (default all three).

    Returns
    -------
    list of dict
        The rows of ``values``, in their order.
    """
    values = paper_values() if values is None else values
    chosen = tuple(PAPER_ROADS) if roads is None else tuple(roads)
    return [
        r
        for r in values
        if str(r["table"]) == "4" and r["metric"] in HEAVE_METRICS and r["road"] in chosen
    ]


def inverse_table(
    grid: xr.Dataset, reference: xr.Dataset, values: list[dict[str, Any]] | None = None
) -> pd.DataFrame:
    """The force scales at which the runs of ``grid`` reproduce each heave row of Table 4.

    Parameters
    ----------
    grid : runs over ``road``, ``current`` [A] and ``force_scale`` [-] (increasing) with the
        heave metrics and ``status`` (a failed run counts as missing).
    reference : the same roads and currents with the paper's damper (s = 1), over ``road``
        and ``current``.
    values : the paper's values (default :func:`cargoride.studies.paper_values.paper_values`).

    Returns
    -------
    pandas.DataFrame
        One row per Table 4 heave row of a road in ``grid``: ``road``, ``current``, ``metric``,
        ``paper``, ``at_scale_1`` (cargoride with the paper's damper), ``lowest`` and
        ``highest`` over the scales, ``force_scale`` (the crossing nearest s = 1; NaN if
        none) and ``crossings`` (every crossing, as text).
    """
    scales = np.asarray(grid.force_scale.values, dtype=float)
    ok = grid["status"] == int(Status.SUCCESS)
    table = []
    for r in heave_rows(values, [str(road) for road in grid.road.values]):
        where = {"road": r["road"], "current": float(r["current"])}
        series = grid[r["metric"]].where(ok).sel(where).transpose("force_scale")
        found = _crossings(scales, np.asarray(series.values, dtype=float), r["value"])
        table.append(
            {
                "road": r["road"],
                "current": float(r["current"]),
                "metric": r["metric"],
                "paper": float(r["value"]),
                "at_scale_1": float(reference[r["metric"]].sel(where).item()),
                "lowest": float(series.min(skipna=True)),
                "highest": float(series.max(skipna=True)),
                "force_scale": min(found, key=lambda s: abs(math.log(s))) if found else math.nan,
                "crossings": ", ".join(f"{s:.3g}" for s in found),
            }
        )
    return pd.DataFrame(table)


def inverse_force_scales(
    scales: Sequence[float] = SCALES,
    roads: Sequence[str] | None = None,
    duration: float = 10.0,
    sample_rate: float = 1000.0,
    workers: int | None = None,
) -> pd.DataFrame:
    """The force scales at which cargoride reproduces each heave row of the paper's Table 4,
    all rows and scales in ONE metrics-only batch (the paper study's ``inverse`` grid, alone).

    Parameters
    ----------
    scales : the force scales tried, increasing. [-]
    roads : the paper roads to use (``harmonic``, ``bump``, ``random``); default all.
    duration : simulated time of every run (the paper study's 10 s). [s]
    sample_rate : output rate. [Hz]
    workers : threads of the batch (default every core).

    Returns
    -------
    pandas.DataFrame
        :func:`inverse_table` of the batch.
    """
    scale_array = np.asarray(scales, dtype=float)
    rows = heave_rows(roads=roads)
    road_names = list(dict.fromkeys(r["road"] for r in rows))
    currents = sorted({float(r["current"]) for r in rows})
    cases = [(road, current, s) for road in road_names for current in currents
             for s in [*scale_array, 1.0]]  # fmt: skip
    base = paper_configuration("A")
    out = simulate_batch(
        [base.with_damper_force_scale(s) if s != 1.0 else base for _, _, s in cases],
        [PAPER_ROADS[road] for road, _, _ in cases],
        [current for _, current, _ in cases],
        duration=duration,
        sample_rate=sample_rate,
        channels="metrics",
        workers=workers,
        throw=False,
    )
    shape = (len(road_names), len(currents), len(scale_array) + 1)
    data = xr.Dataset(
        {
            **{
                m: (("road", "current", "force_scale"), out.data[m].values.reshape(shape))
                for m in HEAVE_METRICS
            },
            "status": (
                ("road", "current", "force_scale"),
                np.where(out.ok, int(Status.SUCCESS), -1).reshape(shape),
            ),
        },  # fmt: skip
        coords={"road": road_names, "current": currents, "force_scale": [*scale_array, -1.0]},
    )
    reference = data.isel(force_scale=-1, drop=True)
    return inverse_table(data.isel(force_scale=slice(None, -1)), reference)


def implied_force_range(table: pd.DataFrame) -> pd.DataFrame:
    """Per road and metric: the force scale that reproduces the paper at its highest current
    over the one at 0 A (NaN where a row has no crossing).

    Parameters
    ----------
    table : the result of :func:`inverse_table` or :func:`inverse_force_scales`.

    Returns
    -------
    pandas.DataFrame
        ``road``, ``metric``, ``scale_at_0A``, ``scale_at_top``, ``top_current``,
        ``implied_range`` (their ratio; Table 2's range from 0 to 2 A is 1.92).
    """
    out = []
    for (road, metric), group in table.groupby(["road", "metric"], sort=True):
        low = group.loc[group["current"].idxmin()]
        top = group.loc[group["current"].idxmax()]
        out.append(
            {
                "road": road,
                "metric": metric,
                "scale_at_0A": low["force_scale"],
                "scale_at_top": top["force_scale"],
                "top_current": top["current"],
                "implied_range": top["force_scale"] / low["force_scale"],
            }
        )
    return pd.DataFrame(out)


def sized_force_scale(
    grid: xr.Dataset, reference: xr.Dataset, current: float = 0.0
) -> tuple[float, pd.DataFrame]:
    """The force scale of ``grid`` whose runs at ``current`` give the cargo the least RMS
    acceleration on the paper's roads, relative to the paper's damper.

    The score of a scale is the geometric mean over the roads of the worst cargo item's
    broadband vertical RMS acceleration (``rms_g_z``, the largest over the items) over the same
    with the paper's damper (s = 1): each road counts alike, whatever its level.

    Parameters
    ----------
    grid : runs over ``road``, ``current`` and ``force_scale`` with ``rms_g_z`` and
        ``status`` (the paper study's ``inverse`` grid).
    reference : the same roads and currents with the paper's damper (over ``road`` and
        ``current``).
    current : the damper current the damper is sized at. [A]

    Returns
    -------
    tuple
        The chosen scale [-] and a DataFrame over ``force_scale``: one column per road (the
        ratio to the paper's damper) and ``score`` (their geometric mean); a scale with a
        failed run scores NaN and is never chosen.
    """
    ok = grid["status"] == int(Status.SUCCESS)
    worst = grid["rms_g_z"].max("cargo_item").where(ok).sel(current=current)
    paper = reference["rms_g_z"].max("cargo_item").sel(current=current)
    ratio = (worst / paper).transpose("force_scale", "road")
    table = pd.DataFrame(
        ratio.values,
        index=pd.Index(np.asarray(grid.force_scale.values, dtype=float), name="force_scale"),
        columns=[str(r) for r in grid.road.values],
    )
    table["score"] = np.exp(np.log(table).mean(axis=1, skipna=False))
    if not np.isfinite(table["score"]).any():
        return math.nan, table
    return float(table["score"].idxmin()), table


def sized_findings(
    table4: xr.Dataset,
    sized4: xr.Dataset,
    comparison: list[dict[str, Any]],
    claims: list[dict[str, Any]],
    sized_claims: list[dict[str, Any]],
    geometry: str,
) -> dict[str, Any]:
    """The numbers of the paper report's statements on the sized re-run (``heave``, ``cargo``,
    ``held``), computed from the two Table 4 grids and the trend checks.

    Parameters
    ----------
    table4, sized4 : Table 4 with the paper's damper and with the sized one (road x current x
        geometry).
    comparison : :func:`cargoride.studies.paper.compare_with_paper` (the paper's values).
    claims, sized_claims : :func:`cargoride.studies.paper_claims.check_claims` of the paper's
        damper's grids and of the sized ones.
    geometry : the geometry mode looked at.

    Returns
    -------
    dict
        ``heave``: per road, the relative change of RMS heave from the lowest to the highest
        current in the paper (``paper``), with the paper's damper (``at_1``) and the sized one
        (``sized``); ``cargo``: the same for the worst item's RMS g, and the sized damper's
        value over the paper's at the lowest current (``sized_vs_paper``); ``held``: trends
        checked, how many hold with each damper, and which the sized damper gains and loses.
    """
    paper4 = table4
    low, high = float(paper4.current.min()), float(paper4.current.max())
    published = {(r["road"], float(r["current"])): r["paper"] for r in comparison
                 if str(r["table"]) == "4" and r["metric"] == "rms_z_p"
                 and r["geometry"] == geometry}  # fmt: skip

    def change(data: Any, road: str, name: str) -> float:
        values = data[name].sel(road=road, geometry=geometry)
        if "cargo_item" in values.dims:
            values = values.max("cargo_item")
        return float(values.sel(current=high) / values.sel(current=low)) - 1.0

    heave, cargo = [], []
    for road in [str(r) for r in paper4.road.to_numpy()]:
        p0, p1 = published.get((road, low), math.nan), published.get((road, high), math.nan)
        heave.append({"road": road, "low": low, "high": high, "paper": p1 / p0 - 1.0,
                      "at_1": change(paper4, road, "rms_z_p"),
                      "sized": change(sized4, road, "rms_z_p")})  # fmt: skip
        off = {"road": road, "current": low, "geometry": geometry}
        ratio = float(sized4["rms_g_z"].sel(off).max() / paper4["rms_g_z"].sel(off).max())
        cargo.append({"road": road, "low": low, "high": high,
                      "at_1": change(paper4, road, "rms_g_z"),
                      "sized": change(sized4, road, "rms_g_z"),
                      "sized_vs_paper": ratio - 1.0})  # fmt: skip
    mine = [c for c in claims if c["geometry"] == geometry]
    sized = {c["claim"]: c for c in sized_claims if c["geometry"] == geometry}
    pairs = [(c, sized[c["claim"]]) for c in mine if c["claim"] in sized]
    held = {
        "checked": len(pairs),
        "at_1": sum(1 for a, _ in pairs if a["holds"]),
        "sized": sum(1 for _, b in pairs if b["holds"]),
        "gained": [a["claim"] for a, b in pairs if b["holds"] and not a["holds"]],
        "lost": [a["claim"] for a, b in pairs if a["holds"] and not b["holds"]],
    }
    return {"heave": heave, "cargo": cargo, "held": held}
