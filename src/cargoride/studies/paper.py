"""The paper study: the seed paper's §4 (Tables 4 and 5, Figs. 7-11) and §2 (Fig. 2, Table 2).

Four grids of scenarios, each in both geometry modes of MODEL.md §2 (``paper-table3``: the
loaded pallet's centre of mass at Table 3's point for every layout, as the paper computes;
``layout``: the centre of mass of the cargo items):

- ``table4``: road (harmonic, speed bump, ISO 8608 random) x current (0, 0.5, 1.6 A), layout A;
  peak and RMS of pallet heave, pitch and roll, with their time histories (Figs. 7-9);
- ``table5``: road x layout (A, B, C: 2300, 1600, 1200 kg of cargo) at 0.6 A (Fig. 10);
- ``fig11``: four-post stepped sine (0.3..20 Hz, ``rig_amplitude``) at 0, 0.6, 1.6 A, layout A:
  steady-state pallet-heave amplitude over the input amplitude (transmissibility);
- ``seeds``: the random road of Table 4 over several road seeds (the paper's realisation is
  unknown), to show how much of a random-road difference one seed explains.

The comparison with the paper is computed from ``cargoride/data/paper_values.csv`` (the
paper's values with their table, row and column) and from :data:`CLAIMS` (the trends the
paper's text states), never typed in.
"""

from __future__ import annotations

import csv
import importlib.resources
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from cargoride.studies.executors import Executor, SerialExecutor
from cargoride.studies.grid import Axis, Study
from cargoride.studies.runner import RunStats, run_cases

GEOMETRIES = ("paper-table3", "layout")
LAYOUT_CARGO_MASS = {"A": 2300.0, "B": 1600.0, "C": 1200.0}  # paper §4.2 [kg]
ROADS: dict[str, dict[str, Any]] = {
    "harmonic": {"type": "harmonic", "height": 0.10, "wavelength": 5.0, "speed": 4.0},  # §4.1.2
    "bump": {"type": "bump", "height": 0.15, "length": 1.2, "speed": 1.5},  # §4.1.1
    "random": {"type": "iso8608", "k": 7.0, "speed": 12.0, "seed": 1},  # §4.1.3
}
ROAD_NAMES = {"harmonic": "harmonic road", "bump": "speed bump", "random": "ISO 8608 random road"}
PALLET_CHANNELS = ("z_p", "theta_p", "phi_p")
TOLERANCE = 0.01
"""A relative change smaller than this counts as "no change" when a trend is checked. [-]"""


@dataclass(frozen=True)
class PaperStudyOptions:
    """What the paper study runs (defaults: the paper's conditions; smaller ones for tests).

    Parameters
    ----------
    geometries : geometry modes of MODEL.md §2.
    duration : simulated time of the road cases (the paper: 10 s). [s]
    sample_rate : output rate of the road cases. [Hz]
    table4_currents : damper currents of Table 4. [A]
    table5_current : damper current of Table 5. [A]
    fig11_currents : damper currents of Fig. 11. [A]
    frequencies : four-post drive frequencies. [Hz]
    rig_amplitude : four-post displacement amplitude. [m]
    settle_time : simulated time allowed for the transient before the two fitted windows of
        :data:`cargoride.studies.cases.STEADY_PERIODS` periods each. [s]
    seeds : random-road seeds of the ``seeds`` study (empty: no such study). [-]
    """

    geometries: tuple[str, ...] = GEOMETRIES
    duration: float = 10.0
    sample_rate: float = 1000.0
    table4_currents: tuple[float, ...] = (0.0, 0.5, 1.6)
    table5_current: float = 0.6
    fig11_currents: tuple[float, ...] = (0.0, 0.6, 1.6)
    frequencies: tuple[float, ...] = tuple(
        float(f) for f in np.round(np.logspace(np.log10(0.3), np.log10(20.0), 30), 4)
    )
    rig_amplitude: float = 0.01
    settle_time: float = 15.0
    seeds: tuple[int, ...] = tuple(range(1, 11))

    def four_post_duration(self, frequency: float) -> float:
        """Simulated time at ``frequency`` [Hz]: settling time + 20 periods. [s]

        The last 10 periods give the amplitude, the 10 before them the steady-state check;
        both come after the settling time.
        """
        from cargoride.studies.cases import STEADY_PERIODS

        return float(self.settle_time + 2 * STEADY_PERIODS / frequency)


def _geometry_axis(options: PaperStudyOptions) -> Axis:
    return Axis.over(
        "geometry", "vehicle.geometry", options.geometries, long_name="geometry mode (MODEL.md §2)"
    )


def _road_axis() -> Axis:
    return Axis.choices(
        "road", {name: {"road": spec} for name, spec in ROADS.items()}, long_name="road profile"
    )


def paper_studies(options: PaperStudyOptions | None = None) -> dict[str, Study]:
    """The paper study's grids (see the module docstring), by name."""
    options = options or PaperStudyOptions()
    road_base = {
        "duration": options.duration,
        "sample_rate": options.sample_rate,
        "vehicle": {"preset": "paper", "layout": "A"},
        "damper": {"preset": "paper-prototype"},
    }
    current = Axis.over("current", "current", options.table4_currents, "A", "damper current")
    studies = {
        "table4": Study(
            "table4",
            road_base,
            (_road_axis(), current, _geometry_axis(options)),
            history=PALLET_CHANNELS,
            description="paper Table 4 and Figs. 7-9: three roads at three currents, layout A",
        ),
        "table5": Study(
            "table5",
            {**road_base, "current": options.table5_current},
            (
                _road_axis(),
                Axis.over("layout", "vehicle.layout", ("A", "B", "C"), long_name="cargo layout"),
                _geometry_axis(options),
            ),
            history=PALLET_CHANNELS,
            description=(
                f"paper Table 5 and Fig. 10: three roads, layouts A, B, C at "
                f"{options.table5_current:g} A"
            ),
        ),
    }
    if options.frequencies:
        frequency = Axis.choices(
            "frequency",
            {
                f: {
                    "road": {
                        "type": "four-post",
                        "amplitude": options.rig_amplitude,
                        "frequency": f,
                    },
                    "duration": options.four_post_duration(f),
                    "sample_rate": float(max(100.0, 50.0 * f)),
                }  # fmt: skip
                for f in options.frequencies
            },
            units="Hz",
            long_name="four-post drive frequency",
        )
        studies["fig11"] = Study(
            "fig11",
            {**road_base, "road": {"type": "four-post", "amplitude": options.rig_amplitude}},
            (
                Axis.over("current", "current", options.fig11_currents, "A", "damper current"),
                frequency,
                _geometry_axis(options),
            ),
            description=(
                f"paper Fig. 11: four-post stepped sine, {1e3 * options.rig_amplitude:g} mm, "
                "steady-state pallet-heave transmissibility"
            ),
        )
    if options.seeds:
        studies["seeds"] = Study(
            "seeds",
            {**road_base, "road": ROADS["random"]},
            (
                Axis.over("seed", "road.seed", options.seeds, long_name="ISO 8608 road seed"),
                current,
                _geometry_axis(options),
            ),
            description="Table 4's random road over several road realisations (seeds)",
        )
    return studies


def paper_values(path: str | Path | None = None) -> list[dict[str, Any]]:
    """The paper's published values (Tables 2, 4, 5) from ``cargoride/data/paper_values.csv``.

    Each row: ``table``, ``row``, ``column`` (as the paper labels them), ``road``, ``layout``,
    ``current`` [A], ``metric`` (our name), ``value``, ``unit``, ``note``.
    """
    if path is None:
        text = importlib.resources.files("cargoride").joinpath("data/paper_values.csv").read_text()
    else:
        text = Path(path).read_text()
    rows = []
    for row in csv.DictReader(line for line in text.splitlines() if not line.startswith("#")):
        row = dict(row)
        row["value"] = float(row["value"])
        row["current"] = float(row["current"]) if row["current"] else math.nan
        rows.append(row)
    return rows


def our_value(datasets: dict[str, xr.Dataset], row: dict[str, Any], geometry: str) -> float:
    """Our value of one paper row (Tables 4, 5) in ``geometry`` mode; NaN if not computed."""
    table = {"4": "table4", "5": "table5"}.get(str(row["table"]))
    data = datasets.get(table or "")
    if data is None or row["metric"] not in data or geometry not in data.geometry:
        return math.nan
    where: dict[str, Any] = {"road": row["road"], "geometry": geometry}
    if table == "table4":
        where["current"] = row["current"]
    else:
        where["layout"] = row["layout"]
    try:
        return float(data[row["metric"]].sel(where).item())
    except KeyError:
        return math.nan


def compare_with_paper(
    datasets: dict[str, xr.Dataset],
    values: list[dict[str, Any]],
    damper_ratios: dict[float, float] | None = None,
) -> list[dict[str, Any]]:
    """The paper's values side by side with ours, one row per paper value and geometry mode.

    ``relative_difference = (ours - paper) / paper``. Table 2 rows take ``damper_ratios``
    (current [A] -> our dynamic range), which do not depend on the geometry.
    """
    geometries = _geometries(datasets)
    out = []
    for row in values:
        modes = ["-"] if str(row["table"]) == "2" else geometries
        for geometry in modes:
            if str(row["table"]) == "2":
                ours = (damper_ratios or {}).get(float(row["current"]), math.nan)
            else:
                ours = our_value(datasets, row, geometry)
            paper = float(row["value"])
            out.append(
                {
                    "table": row["table"],
                    "row": row["row"],
                    "column": row["column"],
                    "geometry": geometry,
                    "road": row["road"],
                    "layout": row["layout"],
                    "current": row["current"],
                    "metric": row["metric"],
                    "unit": row["unit"],
                    "paper": paper,
                    "ours": ours,
                    "relative_difference": (ours - paper) / paper if paper else math.nan,
                    "note": row.get("note", ""),
                }
            )
    return out


def _geometries(datasets: dict[str, xr.Dataset]) -> list[str]:
    for data in datasets.values():
        if "geometry" in data.coords:
            return [str(g) for g in data.geometry.values]
    return []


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


def linear_transmissibility(
    frequencies: np.ndarray, geometry: str = "paper-table3", layout: str = "A"
) -> dict[str, np.ndarray]:
    """|z_p| per unit four-post input of the linear model, MR dampers removed or locked.

    ``removed``: the secondary springs alone carry the pallet. ``locked``: the dampers
    replaced by stiff dashpots of 1e7 N s/m (the pallet moves with the chassis).
    """
    from cargoride.presets.paper import paper_configuration
    from cargoride.vehicle.assembly import PALLET, build_model

    model = build_model(paper_configuration(layout, geometry))
    return {
        "removed": np.abs(model.frequency_response(frequencies, 0.0)[:, PALLET]),
        "locked": np.abs(model.frequency_response(frequencies, 1e7)[:, PALLET]),
    }


def damper_table2(currents: tuple[float, ...] = (0.5, 1.0, 1.5, 2.0)) -> dict[str, Any]:
    """Table 2's dynamic range (peak force over the 0 A one, 0.5 Hz, +-15 mm) of our dampers.

    Returns the identified Spencer damper's ratios (``identified``), the design model's
    (``design``, eqs. 1-13) and the design model's Fig. 2 test (``design_test``: 1 Hz,
    +-15 mm, 0..2 A).
    """
    from cargoride.damper.design import design_test, paper_geometry, peak_forces
    from cargoride.damper.spencer import peak_force_ratio
    from cargoride.presets.paper_damper import paper_prototype_damper

    geometry = paper_geometry()
    identified = peak_force_ratio(paper_prototype_damper(), list(currents))
    design = peak_forces(geometry, [0.0, *currents], frequency=0.5)
    off_state = float(peak_forces(geometry, [0.0])[0])
    return {
        "damping_ratio": equivalent_damping_ratio(off_state),
        "currents": currents,
        "identified": dict(zip(currents, map(float, identified), strict=True)),
        "design": dict(zip(currents, map(float, design[1:] / design[0]), strict=True)),
        "design_peaks": dict(
            zip((0.0, 2.0), map(float, peak_forces(geometry, [0.0, 2.0])), strict=True)
        ),
        "design_test": design_test(geometry),
    }


def model_facts(geometries: tuple[str, ...] = GEOMETRIES) -> list[dict[str, Any]]:
    """Per layout and geometry mode: masses, centre of mass, first modes and static sag.

    Modes are those of the linear part with the MR dampers removed and locked (rigid); the
    sag is the largest static compression of a secondary spring (MODEL.md §8 E14).
    """
    from cargoride.presets.paper import paper_configuration
    from cargoride.vehicle.assembly import build_model

    out = []
    for geometry in geometries:
        for layout, cargo in LAYOUT_CARGO_MASS.items():
            model = build_model(paper_configuration(layout, geometry))
            sag = model.static_sag()
            out.append(
                {
                    "geometry": geometry,
                    "layout": layout,
                    "cargo_mass": cargo,
                    "pallet_mass": float(model.pallet_mass.mass),
                    "centre_of_mass": model.pallet_centre_of_mass,
                    "modes_removed": [float(f) for f in model.modes("removed").frequencies[:3]],
                    "modes_locked": [float(f) for f in model.modes("locked").frequencies[:3]],
                    "secondary_sag": max(v for k, v in sag.items() if k.startswith("secondary")),
                    "primary_sag": max(v for k, v in sag.items() if k.startswith("primary")),
                }
            )
    return out


def equivalent_damping_ratio(
    peak_force: float,
    speed: float = 2.0 * math.pi * 1.0 * 0.015,
    layout: str = "A",
) -> dict[str, float]:
    """Damping ratio of the pallet's heave if each damper were a dashpot ``peak_force / speed``.

    The paper's damper is sized for ``peak_force`` at the peak ``speed`` of its 1 Hz, +-15 mm
    design test; as four dashpots on the loaded pallet on its four secondary springs this is
    ``zeta = 4 c / (2 sqrt(4 k m))``.

    Parameters
    ----------
    peak_force : damper force at ``speed``, one damper. [N]
    speed : damper speed. [m/s]
    layout : cargo layout (the pallet mass). [-]

    Returns
    -------
    ``dashpot`` [N s/m], ``pallet_mass`` [kg], ``spring_stiffness`` [N/m] and
    ``damping_ratio`` [-].
    """
    from cargoride.presets.paper import paper_configuration
    from cargoride.vehicle.assembly import build_model

    model = build_model(paper_configuration(layout))
    stiffness = float(sum(model.config.secondary.spring_stiffness))
    c = peak_force / speed
    zeta = 4.0 * c / (2.0 * math.sqrt(stiffness * model.pallet_mass.mass))
    return {"dashpot": c, "pallet_mass": float(model.pallet_mass.mass),
            "spring_stiffness": stiffness / 4.0, "damping_ratio": zeta}  # fmt: skip


@dataclass
class PaperStudy:
    """Everything the paper study computed (input of :mod:`cargoride.report.paper_report`)."""

    options: PaperStudyOptions
    datasets: dict[str, xr.Dataset]
    comparison: list[dict[str, Any]]
    claims: list[dict[str, Any]]
    damper: dict[str, Any]
    linear: dict[str, dict[str, np.ndarray]]
    facts: list[dict[str, Any]]
    stats: RunStats
    timings: dict[str, float] = field(default_factory=dict)


def run_paper_study(
    out: str | Path,
    executor: Executor | None = None,
    resume: bool = False,
    progress: bool = True,
    options: PaperStudyOptions | None = None,
    values: list[dict[str, Any]] | None = None,
) -> PaperStudy:
    """Run the paper study, write its netCDF results and return what the report needs.

    Every case is written to ``out/cases/`` as it finishes (``resume`` skips those there);
    each study's Dataset goes to ``out/<study>.nc``.
    """
    import time

    from cargoride.results import save_dataset

    options = options or PaperStudyOptions()
    out = Path(out)
    studies = paper_studies(options)
    cases = [case for study in studies.values() for case in study.cases()]
    started = time.perf_counter()
    outputs, stats = run_cases(
        cases, executor or SerialExecutor(), out / "cases", resume, progress,
        description="paper study",
    )  # fmt: skip
    simulated = time.perf_counter()
    datasets = {name: study.assemble(outputs) for name, study in studies.items()}
    for name in ("table5",):
        if name in datasets:
            cargo = [LAYOUT_CARGO_MASS[str(k)] for k in datasets[name].layout.values]
            datasets[name] = datasets[name].assign_coords(
                cargo_mass=("layout", cargo, {"units": "kg", "long_name": "cargo mass"})
            )
    for name, data in datasets.items():
        save_dataset(data, out / f"{name}.nc")
    damper = damper_table2()
    values = paper_values() if values is None else values
    comparison = compare_with_paper(datasets, values, damper["identified"])
    claims = check_claims(datasets, values)
    linear: dict[str, dict[str, np.ndarray]] = {}
    if "fig11" in datasets:
        f = np.logspace(np.log10(min(options.frequencies)), np.log10(max(options.frequencies)), 200)
        for geometry in options.geometries:
            linear[geometry] = {"frequency": f, **linear_transmissibility(f, geometry)}
    finished = time.perf_counter()
    return PaperStudy(
        options, datasets, comparison, claims, damper, linear,
        model_facts(options.geometries), stats,
        {"simulation": simulated - started, "analysis": finished - simulated},
    )  # fmt: skip


__all__ = [
    "CLAIMS",
    "Claim",
    "PaperStudy",
    "PaperStudyOptions",
    "check_claims",
    "compare_with_paper",
    "damper_table2",
    "equivalent_damping_ratio",
    "linear_transmissibility",
    "model_facts",
    "paper_studies",
    "paper_values",
    "seed_trend",
    "run_paper_study",
]
