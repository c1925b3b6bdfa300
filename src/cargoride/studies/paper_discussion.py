"""The analysis behind the paper report's discussion of the differences from the paper.

:func:`discuss` computes, from the paper study's Datasets, its comparison with the paper and its
trend checks, the few numbers the discussion states: how much the damper current changes our
Table 4, how close the 0 A transmissibility is to the linear model with locked dampers, how many
of the paper's trends hold, the harmonic-over-random RMS pitch ratio in the paper and in ours,
and where Table 5's peak heave rises as the cargo gets lighter. The report only renders them
(:mod:`cargoride.report.paper_report`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from cargoride.presets.paper import PAPER_HARMONIC, TABLE_METRICS


@dataclass(frozen=True)
class CurrentEffect:
    """How much the damper current changes Table 4.

    Attributes
    ----------
    lowest_current, highest_current : the current range of Table 4. [A]
    largest_change : the largest relative change of a Table 4 peak or RMS over that range. [-]
    peak_stroke : the largest damper stroke of Table 4. [m]
    peak_force : the largest damper force of Table 4. [N]
    """

    lowest_current: float
    highest_current: float
    largest_change: float
    peak_stroke: float
    peak_force: float


@dataclass(frozen=True)
class LockedComparison:
    """The 0 A transmissibility against the linear model with locked dampers.

    Attributes
    ----------
    geometry : the geometry mode compared.
    median_gap : median over frequency of ``|TR(0 A) / TR_locked - 1|``. [-]
    """

    geometry: str
    median_gap: float


@dataclass(frozen=True)
class LayoutRise:
    """A Table 5 case whose peak heave rises from layout A to layout C (lighter cargo).

    Attributes
    ----------
    road, geometry : the case.
    change : relative change of the peak pallet heave from A to C. [-]
    """

    road: str
    geometry: str
    change: float


@dataclass(frozen=True)
class Discussion:
    """The numbers of the report's discussion (see the module docstring).

    Attributes
    ----------
    current_effect : Table 4's sensitivity to the current (None without Table 4).
    paper_heave_changes : the smallest and largest relative change of the paper's Table 4
        peak and RMS heave from its lowest to its highest current (NaN without them). [-]
    locked : the transmissibility against the locked linear model (None without Fig. 11).
    claims_held : per geometry mode, (trends that hold, trends checked).
    geometry_dependent : trends that hold in one geometry mode only.
    paper_pitch_ratio : median over currents of the paper's harmonic-road over random-road RMS
        pitch (NaN without both roads). [-]
    our_pitch_ratio : the same ratio of ours (median over every case). [-]
    layout_rises : Table 5 cases whose peak heave rises as the cargo gets lighter.
    harmonic_frequency : the frequency at which the truck meets the harmonic road. [Hz]
    """

    current_effect: CurrentEffect | None
    paper_heave_changes: tuple[float, float]
    locked: LockedComparison | None
    claims_held: dict[str, tuple[int, int]]
    geometry_dependent: list[str]
    paper_pitch_ratio: float
    our_pitch_ratio: float
    layout_rises: list[LayoutRise] = field(default_factory=list)
    harmonic_frequency: float = PAPER_HARMONIC.speed / PAPER_HARMONIC.wavelength


def current_effect(table4: xr.Dataset) -> CurrentEffect:
    """Table 4's largest relative change from the lowest to the highest current.

    Parameters
    ----------
    table4 : the Table 4 Dataset (road x current x geometry).

    Returns
    -------
    CurrentEffect
    """
    metrics = list(TABLE_METRICS)
    low = table4[metrics].sel(current=table4.current.min())
    change = table4[metrics].sel(current=table4.current.max()) - low
    largest = max(float(np.nanmax(np.abs((change[m] / low[m]).to_numpy()))) for m in metrics)
    return CurrentEffect(
        float(table4.current.min()),
        float(table4.current.max()),
        largest,
        float(table4["peak_damper_stroke"].max()),
        float(table4["peak_damper_force"].max()),
    )


def paper_heave_changes(comparison: list[dict[str, Any]]) -> tuple[float, float]:
    """The range of the paper's Table 4 heave changes from its lowest to its highest current.

    Parameters
    ----------
    comparison : the rows of :func:`cargoride.studies.paper.compare_with_paper`.

    Returns
    -------
    tuple of float
        ``(smallest, largest)`` relative change of peak and RMS heave over the roads. [-]
    """
    heave = {
        (r["road"], r["metric"], float(r["current"])): float(r["paper"])
        for r in comparison
        if str(r["table"]) == "4" and r["metric"] in ("peak_z_p", "rms_z_p")
    }
    if not heave:
        return float("nan"), float("nan")
    low = min(c for _, _, c in heave)
    high = max(c for _, _, c in heave)
    changes = [
        heave[(road, metric, high)] / heave[(road, metric, low)] - 1.0
        for (road, metric, current) in heave
        if current == low and (road, metric, high) in heave
    ]
    return float(min(changes)), float(max(changes))


def locked_comparison(
    fig11: xr.Dataset, linear: dict[str, dict[str, np.ndarray]]
) -> LockedComparison | None:
    """The lowest-current transmissibility of the first geometry mode against the locked model.

    Parameters
    ----------
    fig11 : the Fig. 11 Dataset (current x frequency x geometry).
    linear : per geometry mode, ``frequency`` [Hz] and the linear ``locked`` transmissibility.

    Returns
    -------
    LockedComparison or None
        None when the linear model of that geometry mode is missing.
    """
    geometry = str(fig11.geometry.values[0])
    reference = linear.get(geometry)
    if reference is None:
        return None
    locked = np.interp(fig11.frequency, reference["frequency"], reference["locked"])
    tr0 = fig11["transmissibility"].sel(geometry=geometry, current=fig11.current.min())
    return LockedComparison(geometry, float(np.median(np.abs(tr0.to_numpy() / locked - 1.0))))


def pitch_ratios(table4: xr.Dataset, comparison: list[dict[str, Any]]) -> tuple[float, float]:
    """The paper's and our harmonic-road over random-road RMS pitch (medians). [-]

    Parameters
    ----------
    table4 : the Table 4 Dataset.
    comparison : the rows of :func:`cargoride.studies.paper.compare_with_paper`.

    Returns
    -------
    tuple of float
        ``(paper, ours)``.
    """
    ours = float(
        (table4.rms_theta_p.sel(road="harmonic") / table4.rms_theta_p.sel(road="random")).median()
    )
    paper = {
        (r["road"], r["current"]): r["paper"]
        for r in comparison
        if str(r["table"]) == "4" and r["metric"] == "rms_theta_p"
    }
    paper_ratio = float(
        np.median(
            [
                paper[("harmonic", c)] / paper[("random", c)]
                for (road, c) in paper
                if road == "random" and ("harmonic", c) in paper
            ]
        )
    )
    return paper_ratio, ours


def layout_rises(table5: xr.Dataset) -> list[LayoutRise]:
    """The Table 5 cases whose peak heave rises from layout A to layout C.

    Parameters
    ----------
    table5 : the Table 5 Dataset (road x layout x geometry).

    Returns
    -------
    list of LayoutRise
    """
    changes = table5.peak_z_p.sel(layout="C") / table5.peak_z_p.sel(layout="A") - 1.0
    return [
        LayoutRise(str(road), str(geometry), float(changes.sel(road=road, geometry=geometry)))
        for road in table5.road.to_numpy()
        for geometry in table5.geometry.to_numpy()
        if float(changes.sel(road=road, geometry=geometry)) > 0
    ]


def discuss(
    datasets: dict[str, xr.Dataset],
    comparison: list[dict[str, Any]],
    claims: list[dict[str, Any]],
    linear: dict[str, dict[str, np.ndarray]],
) -> Discussion:
    """The numbers of the discussion from what the paper study computed.

    Parameters
    ----------
    datasets : the paper study's Datasets by study name.
    comparison : the rows of :func:`cargoride.studies.paper.compare_with_paper`.
    claims : the rows of :func:`cargoride.studies.paper_claims.check_claims`.
    linear : per geometry mode, the linear transmissibility references.

    Returns
    -------
    Discussion
    """
    table4 = datasets.get("table4")
    by_geometry: dict[str, list[dict[str, Any]]] = {}
    outcomes: dict[str, set[bool | None]] = {}
    for claim in claims:
        by_geometry.setdefault(claim["geometry"], []).append(claim)
        outcomes.setdefault(claim["claim"], set()).add(claim["holds"])
    paper_ratio = our_ratio = float("nan")
    if table4 is not None and "random" in table4.road and "harmonic" in table4.road:
        paper_ratio, our_ratio = pitch_ratios(table4, comparison)
    return Discussion(
        current_effect=current_effect(table4) if table4 is not None else None,
        paper_heave_changes=paper_heave_changes(comparison),
        locked=(
            locked_comparison(datasets["fig11"], linear) if "fig11" in datasets and linear else None
        ),
        claims_held={
            g: (sum(1 for c in rows if c["holds"]), len(rows)) for g, rows in by_geometry.items()
        },
        geometry_dependent=[name for name, seen in outcomes.items() if len(seen) > 1],
        paper_pitch_ratio=paper_ratio,
        our_pitch_ratio=our_ratio,
        layout_rises=layout_rises(datasets["table5"]) if "table5" in datasets else [],
    )


__all__ = ["CurrentEffect", "Discussion", "LayoutRise", "LockedComparison", "discuss"]
