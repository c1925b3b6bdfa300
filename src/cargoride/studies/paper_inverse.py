"""The inverse question of the paper study: at which damper force scale does cargoride give
the heave the paper's Table 4 reports? (docs/design.md)

For each heave row of Table 4 (peak and RMS pallet heave on the harmonic, bump and random road
at 0, 0.5 and 1.6 A, layout A) the paper's truck is run with its damper's force scaled by s
(:meth:`cargoride.vehicle.parameters.TruckConfiguration.with_damper_force_scale`) over a
logarithmic grid of s, all rows and scales in ONE metrics-only batch, and the scales at which
cargoride's value crosses the paper's are interpolated (linear in log s). The ratio of the
scale that reproduces the 1.6 A row to the one that reproduces the 0 A row is the force range
the paper's numbers imply, to be set against Table 2's 1.92 (2 A over 0 A).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from cargoride.batch import simulate_batch
from cargoride.presets.paper import PAPER_ROADS, paper_configuration
from cargoride.studies.paper import paper_values

HEAVE_METRICS = ("peak_z_p", "rms_z_p")
SCALES = tuple(float(s) for s in np.geomspace(0.003, 3.0, 16))
"""The force scales tried: 0.003 to 3, 16 points evenly spaced in log s. [-]"""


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


def inverse_force_scales(
    scales: Sequence[float] = SCALES,
    roads: Sequence[str] | None = None,
    duration: float = 10.0,
    sample_rate: float = 1000.0,
    workers: int | None = None,
) -> pd.DataFrame:
    """The force scales at which cargoride reproduces each heave row of the paper's Table 4.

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
        One row per Table 4 heave row: ``road``, ``current``, ``metric``, ``paper``,
        ``at_scale_1`` (cargoride with the paper's damper), ``lowest`` and ``highest`` over the
        scales, ``force_scale`` (the crossing nearest s = 1; NaN if none) and ``crossings``
        (every crossing, as text).
    """
    scale_array = np.asarray(scales, dtype=float)
    chosen = tuple(PAPER_ROADS) if roads is None else tuple(roads)
    rows = [
        r
        for r in paper_values()
        if r["table"] == "4" and r["metric"] in HEAVE_METRICS and r["road"] in chosen
    ]
    cases = sorted({(r["road"], float(r["current"])) for r in rows})
    base = paper_configuration("A")
    configs = [base.with_damper_force_scale(s) for s in scale_array]
    n = len(scale_array)
    out = simulate_batch(
        [c for _ in cases for c in configs],
        [PAPER_ROADS[road] for road, _ in cases for _ in range(n)],
        [current for _, current in cases for _ in range(n)],
        duration=duration,
        sample_rate=sample_rate,
        channels="metrics",
        workers=workers,
        throw=False,
    )
    reference = simulate_batch(
        [base] * len(cases),
        [PAPER_ROADS[road] for road, _ in cases],
        [current for _, current in cases],
        duration=duration,
        sample_rate=sample_rate,
        channels="metrics",
        workers=workers,
        throw=False,
    )
    table = []
    for r in rows:
        i = cases.index((r["road"], float(r["current"])))
        values = np.where(out.ok, out.data[r["metric"]].values, np.nan)[i * n : (i + 1) * n]
        found = _crossings(scale_array, values, r["value"])
        nearest = min(found, key=lambda s: abs(math.log(s))) if found else math.nan
        table.append(
            {
                "road": r["road"],
                "current": float(r["current"]),
                "metric": r["metric"],
                "paper": r["value"],
                "at_scale_1": float(reference.data[r["metric"]].values[i]),
                "lowest": float(np.nanmin(values)),
                "highest": float(np.nanmax(values)),
                "force_scale": nearest,
                "crossings": ", ".join(f"{s:.3g}" for s in found),
            }
        )
    return pd.DataFrame(table)


def implied_force_range(table: pd.DataFrame) -> pd.DataFrame:
    """Per road and metric: the force scale that reproduces the paper at its highest current
    over the one at 0 A (NaN where a row has no crossing).

    Parameters
    ----------
    table : the result of :func:`inverse_force_scales`.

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
