"""The trends the paper's §4 text states, checked on the paper's own tables and on our results.

:data:`CLAIMS` lists them (which metric, along which axis, which way); :func:`check_claims`
computes each one's relative change in the paper's table and in ours and whether it holds;
:func:`seed_trend` counts over road seeds how often a trend holds on the random road.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from cargoride.presets.paper import ROAD_NAMES

TOLERANCE = 0.01
"""A relative change smaller than this counts as "no change" when a trend is checked. [-]"""


@dataclass(frozen=True)
class Claim:
    """A trend the paper's text states, checked on the paper's own table and on our results.

    ``metric`` changes from ``axis = start`` to ``axis = end`` (the other coordinates fixed by
    ``where``) in ``direction`` (-1 falls, +1 rises). For ``fig11`` claims ``metric`` names a
    derived quantity (see :func:`fig11_quantity`).
    """

    id: str
    text: str
    source: str
    study: str
    metric: str
    axis: str
    start: Any
    end: Any
    direction: int
    where: dict[str, Any] = field(default_factory=dict)


def _current_claims() -> list[Claim]:
    rows = [
        ("peak heave falls as current rises (0 -> 1.6 A)", "peak_z_p", -1,
         [("bump", "§4.1.1: -43 %"), ("harmonic", "§4.1.2: -49 %")]),
        ("RMS heave falls as current rises", "rms_z_p", -1,
         [("bump", "§4.1: -33 %"), ("harmonic", "§4.1.2: -59 %"), ("random", "§4.1.3: -10 %")]),
        ("peak pitch falls as current rises", "peak_theta_p", -1, [("bump", "§4.1.1, §4.1")]),
        ("peak pitch rises with current on the harmonic road", "peak_theta_p", +1,
         [("harmonic", "§4.1.2")]),
        ("RMS pitch falls as current rises", "rms_theta_p", -1,
         [("bump", "§4.1"), ("random", "§4.1.3: -59 %")]),
        ("peak roll rises with current", "peak_phi_p", +1,
         [("bump", "§4.1"), ("harmonic", "§4.1.2")]),
        ("RMS roll rises with current", "rms_phi_p", +1, [("random", "§4.1.3")]),
    ]  # fmt: skip
    claims = []
    for text, metric, direction, roads in rows:
        for road, source in roads:
            claims.append(
                Claim(
                    f"t4-{metric}-{road}",
                    f"{ROAD_NAMES[road]}: {text}",
                    source,
                    "table4",
                    metric,
                    "current",
                    0.0,
                    1.6,
                    direction,
                    {"road": road},
                )  # fmt: skip
            )
    return claims


def _mass_claims() -> list[Claim]:
    rows = [
        ("peak heave falls as cargo mass falls (2300 -> 1200 kg)", "peak_z_p", "C",
         [("bump", "§4.2 (1): -5 %"), ("harmonic", "§4.2 (1): -22 %")]),
        ("RMS heave falls as cargo mass falls (2300 -> 1200 kg)", "rms_z_p", "C",
         [("bump", "§4.2 (1): -12 %"), ("harmonic", "§4.2 (1): -15.6 %"),
          ("random", "§4.2 (1): -8 %")]),
        ("RMS pitch falls ~70 % from 2300 to 1600 kg", "rms_theta_p", "B",
         [("bump", "§4.2 (2)"), ("harmonic", "§4.2 (2)")]),
    ]  # fmt: skip
    claims = []
    for text, metric, end, roads in rows:
        for road, source in roads:
            claims.append(
                Claim(
                    f"t5-{metric}-{road}",
                    f"{ROAD_NAMES[road]}: {text}",
                    source,
                    "table5",
                    metric,
                    "layout",
                    "A",
                    end,
                    -1,
                    {"road": road},
                )  # fmt: skip
            )
    return claims


CLAIMS: tuple[Claim, ...] = (
    *_current_claims(),
    *_mass_claims(),
    Claim("f11-peak", "peak transmissibility falls as current rises (0 -> 1.6 A)", "§4.3",
          "fig11", "peak_transmissibility", "current", 0.0, 1.6, -1),
    Claim("f11-isolation", "isolation above resonance stays comparable to the off state "
          "(TR at 1.6 A within 2x of 0 A above the 0 A peak)", "§4.3", "fig11",
          "isolation_ratio", "current", 0.0, 1.6, 0),
)  # fmt: skip
"""The trends of the paper's §4 text, checked by :func:`check_claims`."""


def fig11_quantity(data: xr.Dataset, name: str, current: float, geometry: str) -> float:
    """A scalar of the transmissibility curve at ``current`` [A].

    ``peak_transmissibility``: the largest TR over frequency. ``isolation_ratio``: the median
    over frequencies above the 0 A peak of TR(current) / TR(0 A).
    """
    tr = data["transmissibility"].sel(geometry=geometry)
    if name == "peak_transmissibility":
        return float(tr.sel(current=current).max())
    off = tr.sel(current=0.0)
    above = off.frequency > float(off.idxmax("frequency"))
    ratio = tr.sel(current=current).where(above) / off.where(above)
    return float(ratio.median(skipna=True))


def _paper_lookup(values: list[dict[str, Any]], claim: Claim, coordinate: Any) -> float:
    table = {"table4": "4", "table5": "5"}.get(claim.study)
    for row in values:
        if str(row["table"]) != table or row["metric"] != claim.metric:
            continue
        if row["road"] != claim.where.get("road"):
            continue
        if claim.axis == "current" and math.isclose(row["current"], float(coordinate)):
            return float(row["value"])
        if claim.axis == "layout" and row["layout"] == coordinate:
            return float(row["value"])
    return math.nan


def trend_holds(change: float, direction: int) -> bool | None:
    """Whether a relative ``change`` goes in ``direction`` by more than :data:`TOLERANCE`."""
    if not math.isfinite(change):
        return None
    if direction == 0:
        return None
    return bool(change * direction > TOLERANCE)


def check_claims(
    datasets: dict[str, xr.Dataset],
    values: list[dict[str, Any]],
    claims: tuple[Claim, ...] = CLAIMS,
) -> list[dict[str, Any]]:
    """Each claim's relative change in the paper's table and in ours, and whether it holds."""
    out = []
    for claim in claims:
        data = datasets.get(claim.study)
        if data is None:
            continue
        p0, p1 = (_paper_lookup(values, claim, c) for c in (claim.start, claim.end))
        paper_change = (p1 - p0) / p0 if p0 else math.nan
        for geometry in [str(g) for g in data.geometry.values]:
            if claim.study == "fig11":
                if claim.metric == "isolation_ratio":
                    ratio = fig11_quantity(data, claim.metric, claim.end, geometry)
                    out.append(_claim_row(claim, geometry, math.nan, ratio - 1.0, ratio <= 2.0))
                    continue
                o0, o1 = (fig11_quantity(data, claim.metric, c, geometry)
                          for c in (claim.start, claim.end))  # fmt: skip
            else:
                series = data[claim.metric].sel(geometry=geometry, **claim.where)
                o0 = float(series.sel({claim.axis: claim.start}).item())
                o1 = float(series.sel({claim.axis: claim.end}).item())
            ours = (o1 - o0) / o0 if o0 else math.nan
            out.append(
                _claim_row(claim, geometry, paper_change, ours, trend_holds(ours, claim.direction))
            )
    return out


def _claim_row(
    claim: Claim, geometry: str, paper_change: float, ours: float, holds: bool | None
) -> dict[str, Any]:
    return {
        "claim": claim.text,
        "source": claim.source,
        "geometry": geometry,
        "paper_change": paper_change,
        "paper_holds": trend_holds(paper_change, claim.direction),
        "our_change": ours,
        "holds": holds,
    }


def seed_trend(
    seeds: xr.Dataset, metric: str = "rms_z_p", start: float = 0.0, end: float = 1.6
) -> dict[str, dict[str, float]]:
    """Per geometry: how often ``metric`` falls from ``start`` to ``end`` A over the road seeds.

    Returns, per geometry mode, the number of seeds, how many show a fall of more than
    :data:`TOLERANCE`, and the median relative change [-].
    """
    out = {}
    for geometry in [str(g) for g in seeds.geometry.values]:
        values = seeds[metric].sel(geometry=geometry)
        change = (values.sel(current=end) / values.sel(current=start) - 1.0).to_numpy()
        out[geometry] = {
            "seeds": float(change.size),
            "falls": float(np.sum(change < -TOLERANCE)),
            "median_change": float(np.median(change)),
        }
    return out


__all__ = [
    "CLAIMS",
    "TOLERANCE",
    "Claim",
    "check_claims",
    "fig11_quantity",
    "seed_trend",
    "trend_holds",
]
