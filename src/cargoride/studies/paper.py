"""The paper study: the seed paper's §4 (Tables 4 and 5, Figs. 7-11) and §2 (Fig. 2, Table 2).

Grids of scenarios, in both geometry modes (docs/model.md: ``paper-table3``: the
loaded pallet's centre of mass at Table 3's point for every layout, as the paper computes;
``layout``: the centre of mass of the cargo items):

- ``table4``: road (harmonic, speed bump, ISO 8608 random) x current (0, 0.5, 1.6 A), layout A;
  peak and RMS of pallet heave, pitch and roll, with their time histories (Figs. 7-9);
- ``table5``: road x layout (A, B, C: 2300, 1600, 1200 kg of cargo) at 0.6 A (Fig. 10);
- ``fig11``: four-post stepped sine (0.3..20 Hz, ``rig_amplitude``) at 0, 0.6, 1.6 A, layout A:
  steady-state pallet-heave amplitude over the input amplitude (transmissibility);
- ``seeds``: the random road of Table 4 over several road seeds (the paper's realisation is
  unknown), to show how much of a random-road difference one seed explains.
- ``inverse``: Table 4's roads and currents with the damper's force scaled over a log grid
  (the first geometry mode): which scale gives the paper's heave
  (:mod:`cargoride.studies.paper_inverse`);
- ``sized_table4``, ``sized_table5``: Tables 4 and 5 again with the damper sized for the
  pallet, the scale of the ``inverse`` grid that gives the cargo the least RMS g at 0 A (they
  run after the others).

The comparison with the paper is computed from ``cargoride/data/paper_values.csv`` (the
paper's values with their table, row and column) and from :data:`CLAIMS` (the trends the
paper's text states), never typed in.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr

from cargoride.presets.paper import (
    LAYOUT_CARGO_MASS,
    LAYOUTS,
    PAPER_RIG,
    PAPER_ROADS,
    paper_road_table,
)
from cargoride.presets.paper_damper import TABLE2_AMPLITUDE, TABLE2_CURRENTS, TABLE2_FREQUENCY
from cargoride.presets.registry import DEFAULT_DAMPER, DEFAULT_VEHICLE
from cargoride.studies.executors import Executor
from cargoride.studies.grid import Axis, Study
from cargoride.studies.paper_claims import check_claims
from cargoride.studies.paper_discussion import Discussion, discuss
from cargoride.studies.paper_inverse import (
    SCALES,
    inverse_table,
    sized_force_scale,
)
from cargoride.studies.paper_values import paper_values
from cargoride.studies.runner import RunStats, run_grids

GEOMETRIES = ("paper-table3", "layout")
PALLET_CHANNELS = ("z_p", "theta_p", "phi_p")


@dataclass(frozen=True)
class PaperStudyOptions:
    """What the paper study runs (defaults: the paper's conditions; smaller ones for tests).

    Parameters
    ----------
    geometries : geometry modes (``paper-table3``, ``layout``).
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
    inverse_scales : damper force scales of the ``inverse`` study (Table 4's roads and currents
        in the first geometry mode; empty: neither it nor the sized studies). [-]
    sized_scale : the damper force scale of the ``sized_table4`` and ``sized_table5`` studies;
        ``None``: :func:`cargoride.studies.paper_inverse.sized_force_scale` of the ``inverse``
        study. [-]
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
    rig_amplitude: float = PAPER_RIG.amplitude
    settle_time: float = 15.0
    seeds: tuple[int, ...] = tuple(range(1, 11))
    inverse_scales: tuple[float, ...] = SCALES
    sized_scale: float | None = None

    def four_post_duration(self, frequency: float) -> float:
        """Simulated time at ``frequency`` [Hz]: settling time + 20 periods. [s]

        The last 10 periods give the amplitude, the 10 before them the steady-state check;
        both come after the settling time.
        """
        from cargoride.studies.cases import STEADY_PERIODS

        return float(self.settle_time + 2 * STEADY_PERIODS / frequency)


def _geometry_axis(options: PaperStudyOptions) -> Axis:
    return Axis.over(
        "geometry",
        "vehicle.geometry",
        options.geometries,
        long_name="geometry mode (paper-table3 or layout)",
    )


def _road_axis() -> Axis:
    return Axis.choices(
        "road",
        {name: {"road": paper_road_table(name)} for name in PAPER_ROADS},
        long_name="road profile",
    )


def _road_base(options: PaperStudyOptions, force_scale: float = 1.0) -> dict[str, Any]:
    damper: dict[str, Any] = {"preset": DEFAULT_DAMPER}
    if force_scale != 1.0:
        damper["force_scale"] = force_scale
    return {
        "duration": options.duration,
        "sample_rate": options.sample_rate,
        "vehicle": {"preset": DEFAULT_VEHICLE, "layout": "A"},
        "damper": damper,
    }


def road_grids(
    options: PaperStudyOptions, force_scale: float = 1.0, prefix: str = ""
) -> dict[str, Study]:
    """The road grids of Tables 4 and 5 with the paper's damper scaled by ``force_scale``.

    Parameters
    ----------
    options : the study's roads' duration, output rate, currents and geometry modes.
    force_scale : the damper force scale (``[damper] force_scale``); 1: the paper's damper,
        whose grids keep the pallet's time histories (Figs. 7-10). [-]
    prefix : put before the grids' names (``sized_``).

    Returns
    -------
    dict[str, Study]
        ``<prefix>table4`` (road x current x geometry, layout A) and ``<prefix>table5`` (road x
        layout x geometry at the Table 5 current).
    """
    base = _road_base(options, force_scale)
    history = PALLET_CHANNELS if force_scale == 1.0 else ()
    damper = "" if force_scale == 1.0 else f", damper force scale {force_scale:.3g}"
    current = Axis.over("current", "current", options.table4_currents, "A", "damper current")
    layout = Axis.over("layout", "vehicle.layout", tuple(LAYOUTS), long_name="cargo layout")
    return {
        f"{prefix}table4": Study(
            f"{prefix}table4",
            base,
            (_road_axis(), current, _geometry_axis(options)),
            history=history,
            description="paper Table 4 and Figs. 7-9: three roads at three currents, layout A"
            + damper,
        ),
        f"{prefix}table5": Study(
            f"{prefix}table5",
            {**base, "current": options.table5_current},
            (_road_axis(), layout, _geometry_axis(options)),
            history=history,
            description=(
                f"paper Table 5 and Fig. 10: three roads, layouts A, B, C at "
                f"{options.table5_current:g} A{damper}"
            ),
        ),
    }


def paper_studies(options: PaperStudyOptions | None = None) -> dict[str, Study]:
    """The paper study's grids (see the module docstring), by name."""
    options = options or PaperStudyOptions()
    road_base = _road_base(options)
    studies = road_grids(options)
    current = Axis.over("current", "current", options.table4_currents, "A", "damper current")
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
    if options.inverse_scales:
        primary = options.geometries[0]
        studies["inverse"] = Study(
            "inverse",
            {**road_base, "vehicle": {**road_base["vehicle"], "geometry": primary}},
            (
                _road_axis(),
                current,
                Axis.over(
                    "force_scale",
                    "damper.force_scale",
                    options.inverse_scales,
                    "1",
                    "damper force scale",
                ),
            ),  # fmt: skip
            description=(
                f"Table 4's roads and currents with the damper's force scaled, layout A, "
                f"geometry {primary}: which scale gives the paper's heave"
            ),
        )
    if options.seeds:
        studies["seeds"] = Study(
            "seeds",
            {**road_base, "road": paper_road_table("random")},
            (
                Axis.over("seed", "road.seed", options.seeds, long_name="ISO 8608 road seed"),
                current,
                _geometry_axis(options),
            ),
            description="Table 4's random road over several road realisations (seeds)",
        )
    return studies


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


def damper_table2(currents: tuple[float, ...] = TABLE2_CURRENTS) -> dict[str, Any]:
    """Table 2's dynamic range (peak force over the 0 A one in Table 2's test) of our dampers.

    Parameters
    ----------
    currents : the currents of the ratios. [A]

    Returns
    -------
    dict
        The identified Spencer damper's ratios (``identified``), the design model's
        (``design``, eqs. 1-13), the test's ``frequency`` [Hz] and ``amplitude`` [m], the design
        model's peak forces at 0 A and its largest current (``design_peaks`` [N]), its Fig. 2
        test (``design_test``) and the pallet's heave ``damping_ratio`` at 0 A
        (:func:`paper_damping_ratio`).
    """
    from cargoride.damper.sizing import design_test, peak_forces
    from cargoride.damper.spencer import peak_force_ratio
    from cargoride.presets.paper_damper import paper_geometry, paper_prototype_damper

    geometry = paper_geometry()
    identified = peak_force_ratio(
        paper_prototype_damper(),
        list(currents),
        frequency=TABLE2_FREQUENCY,
        amplitude=TABLE2_AMPLITUDE,
    )
    design = peak_forces(geometry, [0.0, *currents], frequency=TABLE2_FREQUENCY)
    design_currents = (0.0, geometry.max_current)
    return {
        "damping_ratio": paper_damping_ratio(),
        "currents": currents,
        "frequency": TABLE2_FREQUENCY,
        "amplitude": TABLE2_AMPLITUDE,
        "identified": dict(zip(currents, map(float, identified), strict=True)),
        "design": dict(zip(currents, map(float, design[1:] / design[0]), strict=True)),
        "design_peaks": dict(
            zip(
                design_currents,
                map(float, peak_forces(geometry, list(design_currents))),
                strict=True,
            )
        ),
        "design_test": design_test(geometry),
    }


CARGO_FEEL_COLUMNS = ("peak_g_z", "grms_z", "srs_peak_z", "peak_g_x", "peak_g_y")
"""The item metrics of :func:`cargo_feel`, in g."""


def cargo_feel(options: PaperStudyOptions, geometry: str) -> list[dict[str, Any]]:
    """What each cargo item feels in the cases of Tables 4 and 5, in one geometry mode.

    Parameters
    ----------
    options : the study's roads' duration, output rate and currents.
    geometry : the geometry mode (``paper-table3`` or ``layout``).

    Returns
    -------
    list of dict
        One row per case and item: ``table`` (``"4"``: layout A at each Table 4 current;
        ``"5"``: each layout at the Table 5 current), ``road``, ``current`` [A], ``layout``,
        ``item`` and :data:`CARGO_FEEL_COLUMNS` [g]: the vertical peak, Grms (1-200 Hz, Welch,
        2 s segments) and largest maximax SRS value (Q = 10) and the longitudinal and lateral
        peaks (:meth:`cargoride.results.Result.cargo_metrics`).

    Notes
    -----
    The study keeps the pallet's displacements only, so these cases run again with their
    histories (:func:`cargoride.simulation.simulate`), the cases of the study's own scenarios.
    """
    from cargoride.presets.paper import PAPER_ROADS, paper_configuration
    from cargoride.simulation import simulate

    cases = [("4", road, current, "A") for road in PAPER_ROADS for current in
             options.table4_currents]  # fmt: skip
    cases += [("5", road, options.table5_current, layout) for road in PAPER_ROADS
              for layout in LAYOUTS]  # fmt: skip
    rows = []
    for table, road, current, layout in cases:
        result = simulate(
            paper_configuration(layout, geometry), PAPER_ROADS[road], current,
            duration=options.duration, sample_rate=options.sample_rate,
        )  # fmt: skip
        felt = result.cargo_metrics()
        for item in felt["cargo_item"].values:
            one = felt.sel(cargo_item=item)
            values = {
                f"{name}_{axis}": float(one[name].sel(axis=axis))
                for name, axis in (("peak_g", "z"), ("grms", "z"), ("srs_peak", "z"),
                                   ("peak_g", "x"), ("peak_g", "y"))
            }  # fmt: skip
            rows.append({"table": table, "road": road, "current": float(current),
                         "layout": layout, "item": str(item), **values})  # fmt: skip
    return rows


@dataclass(frozen=True)
class ModelFacts:
    """Masses, centre of mass, first modes and static sag of one layout in one geometry mode.

    Attributes
    ----------
    geometry, layout : the geometry mode and the cargo layout.
    cargo_mass : mass of the cargo items. [kg]
    pallet_mass : the loaded pallet's mass on the secondary springs. [kg]
    centre_of_mass : its plan position in the chassis frame. [m]
    modes_removed, modes_locked : the first three undamped frequencies with the MR dampers
        removed and locked. [Hz]
    secondary_sag, primary_sag : the largest static compression of a secondary and a primary
        spring. [m]
    """

    geometry: str
    layout: str
    cargo_mass: float
    pallet_mass: float
    centre_of_mass: tuple[float, float]
    modes_removed: list[float]
    modes_locked: list[float]
    secondary_sag: float
    primary_sag: float


def model_facts(geometries: tuple[str, ...] = GEOMETRIES) -> list[ModelFacts]:
    """The :class:`ModelFacts` of every layout in every geometry mode.

    Parameters
    ----------
    geometries : the geometry modes.

    Returns
    -------
    list of ModelFacts
    """
    from cargoride.presets.paper import paper_configuration
    from cargoride.vehicle.assembly import build_model

    out = []
    for geometry in geometries:
        for layout, cargo in LAYOUT_CARGO_MASS.items():
            model = build_model(paper_configuration(layout, geometry))
            sag = model.static_sag()
            out.append(
                ModelFacts(
                    geometry=geometry,
                    layout=layout,
                    cargo_mass=cargo,
                    pallet_mass=float(model.pallet_mass.mass),
                    centre_of_mass=model.pallet_centre_of_mass,
                    modes_removed=[float(f) for f in model.modes("removed").frequencies[:3]],
                    modes_locked=[float(f) for f in model.modes("locked").frequencies[:3]],
                    secondary_sag=max(v for k, v in sag.items() if k.startswith("secondary")),
                    primary_sag=max(v for k, v in sag.items() if k.startswith("primary")),
                )
            )
    return out


def paper_damping_ratio(layout: str = "A") -> dict[str, float]:
    """The heave damping ratio the paper's damper gives the loaded pallet at 0 A: the one
    definition of :func:`cargoride.vehicle.locking.locking_at_zero_current`,
    ``zeta = c_eq / (2 sqrt(k m))`` with ``c_eq`` the damper's energy-equivalent viscous damping
    at 0 A on a +-15 mm stroke at the pallet's heave frequency (dampers removed), ``k`` one
    secondary spring and ``m`` a quarter of the loaded pallet.

    Parameters
    ----------
    layout : cargo layout (the pallet mass). [-]

    Returns
    -------
    ``dashpot`` (``c_eq``) [N s/m], ``pallet_mass`` [kg], ``spring_stiffness`` (one spring)
    [N/m], the stroke's ``frequency`` [Hz] and ``amplitude`` [m] and ``damping_ratio`` [-].
    """
    from cargoride.presets.paper import paper_configuration
    from cargoride.vehicle.assembly import build_model
    from cargoride.vehicle.locking import locking_at_zero_current

    model = build_model(paper_configuration(layout))
    verdict = locking_at_zero_current(model)
    return {"dashpot": verdict.equivalent_damping, "pallet_mass": float(model.pallet_mass.mass),
            "spring_stiffness": float(np.mean(model.config.secondary.spring_stiffness)),
            "frequency": verdict.frequency, "amplitude": verdict.amplitude,
            "damping_ratio": verdict.damping_ratio}  # fmt: skip


@dataclass
class PaperStudy:
    """Everything the paper study computed (input of :mod:`cargoride.report.paper_report`)."""

    options: PaperStudyOptions
    datasets: dict[str, xr.Dataset]
    comparison: list[dict[str, Any]]
    claims: list[dict[str, Any]]
    damper: dict[str, Any]
    linear: dict[str, dict[str, np.ndarray]]
    facts: list[ModelFacts]
    stats: RunStats
    discussion: Discussion
    timings: dict[str, float] = field(default_factory=dict)
    cargo: list[dict[str, Any]] = field(default_factory=list)
    """:func:`cargo_feel` in the first geometry mode (empty without Tables 4 and 5)."""
    inverse: pd.DataFrame | None = None
    """:func:`cargoride.studies.paper_inverse.inverse_table` of the ``inverse`` study."""
    sizing: pd.DataFrame | None = None
    """:func:`cargoride.studies.paper_inverse.sized_force_scale`'s table (None when the
    scale was given)."""
    sized_scale: float = math.nan
    """The damper force scale of the ``sized_table4`` and ``sized_table5`` studies. [-]"""
    sized_claims: list[dict[str, Any]] = field(default_factory=list)
    """:func:`cargoride.studies.paper_claims.check_claims` of the sized studies."""


def run_paper_study(
    out: str | Path,
    executor: Executor | None = None,
    resume: bool = False,
    progress: bool = True,
    options: PaperStudyOptions | None = None,
    values: list[dict[str, Any]] | None = None,
    phase: Callable[[str], None] | None = None,
) -> PaperStudy:
    """Run the paper study, write its netCDF results and return what the report needs.

    Every case is written to ``out/cases/`` as it finishes (``resume`` skips those there);
    each study's Dataset goes to ``out/<study>.nc``. ``phase`` is called with the name of each
    phase as it starts (the cases, the datasets, the comparison with the paper).
    """
    import time

    from cargoride.results import save_dataset

    options = options or PaperStudyOptions()
    out = Path(out)
    phase = phase or (lambda name: None)
    studies = paper_studies(options)
    datasets, stats, simulated = run_grids(
        studies, out, executor, resume, progress, phase, "paper study"
    )
    values = paper_values() if values is None else values
    sized = _sized_studies(
        options, datasets, out, executor, progress, phase, _case_ids(studies), values
    )
    datasets.update(sized.datasets)
    stats = stats.plus(sized.stats)
    simulated += sized.stats.wall_time
    started = time.perf_counter()
    for name in ("table5", "sized_table5"):
        if name in datasets:
            cargo = [LAYOUT_CARGO_MASS[str(k)] for k in datasets[name].layout.values]
            datasets[name] = datasets[name].assign_coords(
                cargo_mass=("layout", cargo, {"units": "kg", "long_name": "cargo mass"})
            )
    for name, data in datasets.items():
        save_dataset(data, out / f"{name}.nc")
    phase("comparing with the paper")
    damper = damper_table2()
    comparison = compare_with_paper(datasets, values, damper["identified"])
    claims = check_claims(datasets, values)
    linear: dict[str, dict[str, np.ndarray]] = {}
    if "fig11" in datasets:
        f = np.logspace(np.log10(min(options.frequencies)), np.log10(max(options.frequencies)), 200)
        for geometry in options.geometries:
            linear[geometry] = {"frequency": f, **linear_transmissibility(f, geometry)}
    facts = model_facts(options.geometries)
    discussion = discuss(datasets, comparison, claims, linear)
    phase("what the cargo feels (Tables 4 and 5 again, with the items' histories)")
    both = {"table4", "table5"} <= set(studies)
    felt = cargo_feel(options, options.geometries[0]) if both else []
    finished = time.perf_counter()
    return PaperStudy(
        options=options,
        datasets=datasets,
        comparison=comparison,
        claims=claims,
        damper=damper,
        linear=linear,
        facts=facts,
        stats=stats,
        discussion=discussion,
        timings={"simulation": simulated, "analysis": finished - started},
        cargo=felt,
        inverse=sized.inverse,
        sizing=sized.sizing,
        sized_scale=sized.scale,
        sized_claims=check_claims(
            {k.removeprefix("sized_"): v for k, v in datasets.items() if k.startswith("sized_")},
            values,
        ),
    )


@dataclass
class _Sized:
    """The inverse table, the sized damper's scale and the sized studies' Datasets."""

    datasets: dict[str, xr.Dataset]
    stats: RunStats
    inverse: pd.DataFrame | None = None
    sizing: pd.DataFrame | None = None
    scale: float = math.nan


def _sized_studies(
    options: PaperStudyOptions,
    datasets: dict[str, xr.Dataset],
    out: Path,
    executor: Executor | None,
    progress: bool,
    phase: Callable[[str], None],
    before: set[str],
    values: list[dict[str, Any]],
) -> _Sized:
    """The inverse table from the ``inverse`` study, the force scale sized for the pallet and
    the Table 4 and 5 grids run again with it (their cases in ``out/cases/``; a case already
    there, run before by this study or by the run it resumes, is loaded, not run again);
    ``before`` holds the ids of the cases the first grids ran, counted once; ``values`` are the
    paper's."""
    if "inverse" not in datasets or "table4" not in datasets:
        return _Sized({}, RunStats())
    reference = datasets["table4"].sel(geometry=options.geometries[0])
    inverse = inverse_table(datasets["inverse"], reference, values)
    sizing = None
    scale = options.sized_scale
    if scale is None:
        lowest = min(options.table4_currents)
        scale, sizing = sized_force_scale(datasets["inverse"], reference, lowest)
    if not math.isfinite(scale):
        return _Sized({}, RunStats(), inverse, sizing, scale)
    grids = road_grids(options, scale, prefix="sized_")
    # The sized grids' cases in the inverse grid's geometry at its current (those of a scale
    # of that grid) ran already: they are loaded from the case folder, not run again, and
    # counted once.
    shared = len(_case_ids(grids) & before)
    sized, stats, _ = run_grids(
        grids, out, executor, True, progress, phase, f"Tables 4 and 5, damper x {scale:.3g}"
    )
    stats.resumed -= shared
    stats.cases -= shared
    return _Sized(sized, stats, inverse, sizing, scale)


def _case_ids(studies: dict[str, Study]) -> set[str]:
    return {case["id"] for study in studies.values() for case in study.cases()}


__all__ = [
    "CARGO_FEEL_COLUMNS",
    "ModelFacts",
    "PaperStudy",
    "PaperStudyOptions",
    "cargo_feel",
    "compare_with_paper",
    "damper_table2",
    "linear_transmissibility",
    "model_facts",
    "paper_damping_ratio",
    "paper_studies",
    "paper_values",
    "road_grids",
    "run_paper_study",
]
