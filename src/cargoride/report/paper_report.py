"""The paper study's report: ``report.md``, a self-contained ``report.html``, CSV tables, PNGs.

The report renders :class:`cargoride.studies.paper.PaperStudy` with the document builder of
:mod:`cargoride.report.document`. Every number in it comes from the study, or from the preset,
solver option or study setting that defines it; none is typed into the text.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from cargoride.damper.sizing import (
    DESIGN_AMPLITUDE,
    DESIGN_FREQUENCY,
    OFF_STATE_TARGET,
    ON_STATE_TARGET,
)
from cargoride.presets.paper import (
    LAYOUT_CARGO_MASS,
    M3,
    M4,
    PAPER_BUMP,
    PAPER_HARMONIC,
    PAPER_RANDOM,
    TABLE_METRICS,
    paper_configuration,
)
from cargoride.presets.paper_damper import paper_geometry
from cargoride.report.design_figure import plot_design_loops
from cargoride.report.document import (
    Document,
    pct,
    run_statistics,
    sci,
    warnings_paragraph,
    write_csv,
    yes,
)
from cargoride.report.paper_figure import (
    plot_comparison,
    plot_current_histories,
    plot_layout_histories,
    plot_seed_spread,
    plot_sized,
    plot_transmissibility,
)
from cargoride.simulation import SolverOptions
from cargoride.studies.cases import STEADY_PERIODS
from cargoride.studies.paper import PaperStudy
from cargoride.studies.paper_claims import TOLERANCE, seed_trend
from cargoride.studies.paper_inverse import implied_force_range, sized_findings

SECTIONS = (
    ("model", "Model and assumptions"),
    ("damper", "The MR damper (paper §2: Fig. 2, Table 2)"),
    ("table4", "Currents on three roads (paper Table 4, Figs. 7-9)"),
    ("table5", "Cargo layouts (paper Table 5, Fig. 10)"),
    ("cargo", "What the cargo feels (Tables 4 and 5 in g)"),
    ("fig11", "Transmissibility (paper Fig. 11)"),
    ("seeds", "Random road: how much one realisation explains"),
    ("comparison", "Comparison with the paper"),
    ("trends", "The paper's trends"),
    ("inverse", "Which damper force gives the paper's heave"),
    ("sized", "The study again with a damper sized for the pallet"),
    ("discussion", "Discussion of the differences"),
    ("reproduce", "How this report was made"),
)
"""Section ids and titles, in order (the HTML anchors; a test checks them all)."""

HARMONIC, BUMP, RANDOM = PAPER_HARMONIC, PAPER_BUMP, PAPER_RANDOM
PAPER_CONFIGURATION = paper_configuration("A")
WHEELBASE = PAPER_CONFIGURATION.truck.wheelbase  # [m]


def _mm(metres: float) -> str:
    return f"{1e3 * metres:g} mm"


def _roads_text() -> str:
    """The paper's three roads as the report describes them."""
    return (
        f"the harmonic road ({HARMONIC.height:g} m, {HARMONIC.wavelength:g} m wavelength, "
        f"{HARMONIC.speed:g} m/s), the speed bump ({BUMP.height:g} m, {BUMP.length:g} m, "
        f"{BUMP.speed:g} m/s) and the ISO 8608 road (k = {RANDOM.k:g}, {RANDOM.speed:g} m/s, "
        f"seed {RANDOM.seed}"
    )


METRICS = TABLE_METRICS
METRIC_LABELS = ("peak z [m]", "peak theta [rad]", "peak phi [rad]", "RMS z [m]",
                 "RMS theta [rad]", "RMS phi [rad]")  # fmt: skip


def write_paper_report(study: PaperStudy, folder: str | Path) -> dict[str, Path]:
    """Write ``report.md``, ``report.html``, the CSV tables and the figures into ``folder``.

    Parameters
    ----------
    study : what :func:`cargoride.studies.paper.run_paper_study` computed.
    folder : the output folder.

    Returns
    -------
    dict[str, Path]
        The report files written, by name (``markdown``, ``html``).
    """
    folder = Path(folder)
    report = Document(folder, SECTIONS)
    tables = folder / "tables"
    tables.mkdir(parents=True, exist_ok=True)
    data = study.datasets
    options = study.options
    primary = options.geometries[0]

    _model_section(report, study)
    _damper_section(report, study, tables)
    if "table4" in data:
        _table4_section(report, study, tables, primary)
    if "table5" in data:
        _table5_section(report, study, tables, primary)
    _cargo_section(report, study, tables, primary)
    if "fig11" in data:
        _fig11_section(report, study, tables)
    if "seeds" in data:
        _seeds_section(report, study, tables)
    _comparison_section(report, study, tables)
    _trends_section(report, study, tables)
    _inverse_section(report, study, tables)
    _sized_section(report, study, tables)
    _discussion_section(report, study)
    _reproduce_section(report, study)

    return report.write("cargoride: the seed paper's study (Tables 2, 4, 5; Figs. 2, 7-11)")


def _model_section(report: Document, study: PaperStudy) -> None:
    report.section("model")
    report.paragraph(
        "A 10-DOF truck (four wheels, chassis heave/pitch/roll, pallet heave/pitch/roll) "
        "assembled from geometry (docs/model.md): every spring, tyre and damper connects a point "
        "of one body to a point of another, so stiffness and damping matrices are symmetric by "
        "construction. The four MR dampers between chassis and pallet follow Spencer's "
        "modified Bouc-Wen model with the paper-prototype parameter set (identified from "
        "synthetic test records; the paper gives no Spencer parameters). The integrator is an "
        f"adaptive Dormand-Prince 5(4) scheme (rtol {sci(SolverOptions().rtol)})."
    )
    x, y = PAPER_CONFIGURATION.fixed_centre_of_mass
    report.paragraph(
        "Two geometry modes: `paper-table3` fixes the loaded pallet's centre of mass at Table "
        f"3's point ({x:+g}, {y:+g}) m for every layout, as the paper's Tables 4 and 5 do; "
        "`layout` puts it where the cargo items put it. The item positions and box sizes are "
        "our assumption (the paper gives none), so are all inertias."
    )
    rows = []
    for f in study.facts:
        x, y = f.centre_of_mass
        rows.append([
            f.geometry, f.layout, f.cargo_mass, f.pallet_mass, f"({x:+.3f}, {y:+.3f})",
            ", ".join(f"{v:.2f}" for v in f.modes_removed),
            ", ".join(f"{v:.2f}" for v in f.modes_locked),
            f.secondary_sag, f.primary_sag,
        ])  # fmt: skip
    report.table(
        ["geometry", "layout", "cargo [kg]", "on springs [kg]", "centre of mass (x, y) [m]",
         "first modes, dampers removed [Hz]", "first modes, dampers locked [Hz]",
         "max secondary sag [m]", "max primary sag [m]"],
        rows,
    )  # fmt: skip
    pallet_length = PAPER_CONFIGURATION.pallet.length
    report.paragraph("Where the paper is inconsistent or silent, and what cargoride does:")
    report.items([
        "The paper's eqs. 34-37 use inconsistent lever arms for the secondary elements; "
        "cargoride uses one geometry, so its linear part conserves energy (symmetric K and C).",
        f"Table 3 swaps the cargo masses m3 and m4; §4.2 is used (m3 = {M3.mass:g} kg front "
        f"right, m4 = {M4.mass:g} kg rear left). No placement of the items on the "
        f"{pallet_length:g} m pallet reaches Table 3's centre of mass, hence the two geometry "
        "modes.",
        "Inertias, item positions, damper dimensions and the Spencer parameters are not in the "
        "paper; ours are stated assumptions or identified values.",
        "Two RMS values of Tables 4 and 5 exceed their own peaks (typos in the paper); they are "
        "compared like the others and flagged in the comparison table.",
        "The paper's soft springs sag far more than its text says (table above); the equations "
        "are written about static equilibrium, so the sag does not change the dynamics, but a "
        "real pallet would need much stiffer springs or a levelling system.",
        "The paper's eq. 29 divides by zero at i = 0; the random road sums from i = 1 with band "
        "amplitudes, so its variance equals the ISO 8608 integral.",
    ])  # fmt: skip


def _damper_section(report: Document, study: PaperStudy, tables: Path) -> None:
    report.section("damper")
    damper = study.damper
    peaks = damper["design_peaks"]
    (off, off_force), (on, on_force) = peaks.items()
    design_test = f"{DESIGN_FREQUENCY:g} Hz, +-{_mm(DESIGN_AMPLITUDE)}"
    report.paragraph(
        f"The design model (paper eqs. 1-13, with the missing dimensions sized to the paper's "
        f"targets) gives {off_force:.0f} N at {off:g} A and {on_force:.0f} N at {on:g} A in the "
        f"{design_test} design test (targets {OFF_STATE_TARGET:g} N and {ON_STATE_TARGET:g} N). "
        "Fig. 2's loops:"
    )
    loops = damper["design_test"]
    currents = loops.current.to_numpy()
    report.figure(
        plot_design_loops(loops),
        "fig2_design_loops",
        "Paper Fig. 2: design-model damper force against displacement, velocity and time, "
        f"{loops.attrs['frequency']:g} Hz, +-{_mm(loops.attrs['amplitude'])}, "
        f"{currents.min():g}..{currents.max():g} A.",
    )
    values = {float(r["current"]): r["paper"] for r in _table(study, "2")}
    rows = []
    for current in damper["currents"]:
        paper = values.get(float(current), math.nan)
        ours = damper["identified"][current]
        rows.append([current, paper, ours, pct((ours - paper) / paper), damper["design"][current]])
    report.paragraph(
        "Table 2's dynamic range (peak force at a current over the peak force at 0 A, "
        f"{damper['frequency']:g} Hz, +-{_mm(damper['amplitude'])}): the paper's test, the "
        "identified Spencer damper used in every simulation below, and the quasi-static design "
        "model."
    )
    headers = ["current [A]", "paper", "identified damper", "difference", "design model"]
    report.table(headers, rows)
    flat = [c for c in damper["currents"] if damper["design"][c] <= 1.0 + 1e-9]
    if flat:
        report.paragraph(
            "The design model's yield stress (eq. 4 with a3 = "
            f"{paper_geometry().yield_coefficients[2]:g} kPa, clamped at 0: a fluid has no "
            f"negative yield stress) is zero up to {max(flat):g} A with the assumed coil, so its "
            "dynamic range is 1 there and "
            "grows faster than the measured one above; the simulations use the identified "
            "damper, which follows Table 2."
        )
    write_csv(tables / "table2.csv", headers, rows)


def _table(study: PaperStudy, table: str) -> list[dict[str, Any]]:
    return [r for r in study.comparison if str(r["table"]) == table]


def _table4_section(report: Document, study: PaperStudy, tables: Path, primary: str) -> None:
    data = study.datasets["table4"]
    report.section("table4")
    report.paragraph(
        f"Layout A, {study.options.duration:g} s on each road at "
        + ", ".join(f"{c:g}" for c in data.current.to_numpy())
        + f" A: {_roads_text()}; the rear axle crosses "
        f"{study.options.duration * RANDOM.speed + WHEELBASE:.1f} m of road "
        "where the paper takes 125 m). Peak and RMS of the pallet's centre-of-mass motion, "
        "with the largest damper stroke and force:"
    )
    headers = ["road", "current [A]", "geometry", *METRIC_LABELS, "peak stroke [mm]",
               "peak damper force [N]"]  # fmt: skip
    rows = []
    for road in data.road.to_numpy():
        for current in data.current.to_numpy():
            for geometry in data.geometry.to_numpy():
                case = data.sel(road=road, current=current, geometry=geometry)
                rows.append([str(road), float(current), str(geometry),
                             *[float(case[m]) for m in METRICS],
                             1e3 * float(case["peak_damper_stroke"]),
                             float(case["peak_damper_force"])])  # fmt: skip
    report.table(headers, rows)
    write_csv(tables / "table4.csv", headers, rows)
    report.heading("Time histories and spectra (paper Figs. 7-9)")
    figures = (("bump", "fig7", "Fig. 7"), ("harmonic", "fig8", "Fig. 8"),
               ("random", "fig9", "Fig. 9"))  # fmt: skip
    for geometry in [str(g) for g in data.geometry.to_numpy()]:
        for road, name, label in figures:
            title = f"{label}: {road} road, layout A, geometry {geometry}"
            report.figure(
                plot_current_histories(data, road, geometry, title),
                f"{name}_{road}_{geometry}",
                f"Paper {label}: pallet heave, pitch and roll on the {road} road against time "
                f"and their amplitude spectra (log axes), layout A, geometry {geometry}.",
            )


def _table5_section(report: Document, study: PaperStudy, tables: Path, primary: str) -> None:
    data = study.datasets["table5"]
    current = study.options.table5_current
    report.section("table5")
    masses = [f"{layout} ({LAYOUT_CARGO_MASS[str(layout)]:g} kg)" for layout in data.layout.values]
    report.paragraph(
        f"Layouts {', '.join(masses[:-1])} and {masses[-1]} of cargo at {current:g} A on the "
        "three roads:"
    )
    headers = ["road", "layout", "cargo [kg]", "geometry", *METRIC_LABELS, "peak stroke [mm]"]
    rows = []
    for road in data.road.to_numpy():
        for layout in data.layout.to_numpy():
            for geometry in data.geometry.to_numpy():
                case = data.sel(road=road, layout=layout, geometry=geometry)
                rows.append([str(road), str(layout), float(case["cargo_mass"]), str(geometry),
                             *[float(case[m]) for m in METRICS],
                             1e3 * float(case["peak_damper_stroke"])])  # fmt: skip
    report.table(headers, rows)
    write_csv(tables / "table5.csv", headers, rows)
    for geometry in [str(g) for g in data.geometry.to_numpy()]:
        report.figure(
            plot_layout_histories(
                data, "harmonic", geometry, current,
                f"Fig. 10: harmonic road, layouts A, B, C at {current:g} A, geometry {geometry}",
            ),
            f"fig10_harmonic_{geometry}",
            f"Paper Fig. 10: pallet motion on the harmonic road for the three layouts at "
            f"{current:g} A (line style: layout), geometry {geometry}.",
        )  # fmt: skip


def _largest_change(rows: list[dict[str, Any]], metric: str) -> tuple[float, str]:
    """The largest relative spread (max / min - 1) of ``metric`` among the rows of one road and
    item (over the currents or layouts the rows hold), and where it is (road, item)."""
    groups: dict[tuple[str, str], list[float]] = {}
    for row in rows:
        groups.setdefault((row["road"], row["item"]), []).append(float(row[metric]))
    spread = {key: max(v) / min(v) - 1.0 for key, v in groups.items() if len(v) > 1 and min(v) > 0}
    if not spread:
        return math.nan, ""
    worst = max(spread, key=lambda key: spread[key])
    return spread[worst], f"the {worst[0]} road, item {worst[1]}"


def _cargo_section(report: Document, study: PaperStudy, tables: Path, primary: str) -> None:
    report.section("cargo")
    rows = study.cargo
    if not rows:
        report.paragraph("Not computed: this run had neither Table 4 nor Table 5.")
        return
    options = study.options
    report.paragraph(
        f"Tables 4 and 5 again, in what damages cargo: each item's acceleration at its box "
        f"centre in g (geometry {primary}, {options.duration:g} s at {options.sample_rate:g} Hz; "
        "the cases ran again with their histories). Vertical peak, Grms over 1-200 Hz (Welch, "
        "2 s Hann segments) and the largest maximax shock response spectrum value (Q = 10, "
        "1-200 Hz), and the longitudinal and lateral peaks:"
    )
    headers = ["table", "road", "current [A]", "layout", "item", "peak z [g]", "Grms z [g]",
               "SRS peak z [g]", "peak x [g]", "peak y [g]"]  # fmt: skip
    columns = ("peak_g_z", "grms_z", "srs_peak_z", "peak_g_x", "peak_g_y")
    body = [[r["table"], r["road"], r["current"], r["layout"], r["item"],
             *(float(r[c]) for c in columns)] for r in rows]  # fmt: skip
    report.table(headers, body)
    write_csv(tables / "cargo.csv", headers, body)
    points = []
    currents = [r for r in rows if r["table"] == "4"]
    change, where = _largest_change(currents, "grms_z")
    if where:
        peak, at = _largest_change(currents, "peak_g_z")
        points.append(
            f"The current ({', '.join(f'{c:g}' for c in options.table4_currents)} A) changes an "
            f"item's vertical Grms by at most {100 * change:.1f} % ({where}) and its vertical "
            f"peak by at most {100 * peak:.1f} % ({at}). "
            + ("The cargo barely notices the current, as expected if the dampers lock the "
               "pallet to the chassis at every current (their yield force above what the road "
               "asks of them; compare the removed and locked modes of the model section): "
               "what reaches the cargo is then the chassis' motion." if change < 0.1 else
               "The current matters to the cargo here.")
        )  # fmt: skip
    layouts = [r for r in rows if r["table"] == "5"]
    change, where = _largest_change(layouts, "grms_z")
    if where:
        road, item = where.removeprefix("the ").split(" road, item ")
        same = sorted((float(r["grms_z"]), r["layout"]) for r in layouts
                      if r["road"] == road and r["item"] == item)  # fmt: skip
        masses = {layout: LAYOUT_CARGO_MASS[layout] for _, layout in same}
        points.append(
            f"Across the layouts (at {options.table5_current:g} A) the same item's vertical "
            f"Grms changes by at most {100 * change:.1f} % ({where}): {same[0][0]:.3g} g in "
            f"layout {same[0][1]} ({masses[same[0][1]]:g} kg of cargo) to {same[-1][0]:.3g} g "
            f"in layout {same[-1][1]} ({masses[same[-1][1]]:g} kg). The cargo mass and the "
            "items' places on the pallet (pitch and roll add to the heave away from the "
            "centre) both enter."
        )
    worst = max(rows, key=lambda r: float(r["peak_g_z"]))
    points.append(
        f"The largest vertical peak is {float(worst['peak_g_z']):.3g} g (item {worst['item']}, "
        f"{worst['road']} road, layout {worst['layout']}, {float(worst['current']):g} A); its "
        f"SRS peak, {float(worst['srs_peak_z']):.3g} g, is what a product resonating between "
        "1 and 200 Hz with Q = 10 would see."
    )
    report.items(points)


def _fig11_section(report: Document, study: PaperStudy, tables: Path) -> None:
    data = study.datasets["fig11"]
    options = study.options
    report.section("fig11")
    report.paragraph(
        f"A four-post rig moves all four tyres with the same sine of "
        f"{1e3 * options.rig_amplitude:g} mm amplitude at {data.frequency.size} frequencies "
        f"from {min(options.frequencies):g} to {max(options.frequencies):g} Hz. Each run lasts "
        f"{options.settle_time:g} s + {2 * STEADY_PERIODS} periods; a sine at the drive "
        "frequency (with a constant and a linear trend that take up what is left of the "
        f"transient) is fitted to the pallet heave over the last {STEADY_PERIODS} whole periods; "
        "its amplitude over the input amplitude is the transmissibility. The same fit over the "
        f"{STEADY_PERIODS} periods before checks the steady state: the largest relative change "
        "between the two is "
        f"{pct(float(data['steady_change'].max()))}. The MR dampers are nonlinear, so the "
        "result depends on the amplitude. Dashed and dotted lines: the linear model with the "
        "dampers removed and locked (`VehicleModel.frequency_response`)."
    )
    report.figure(
        plot_transmissibility(data, study.linear, options.rig_amplitude),
        "fig11_transmissibility",
        "Paper Fig. 11: pallet-heave transmissibility (log axes) at "
        + ", ".join(f"{c:g}" for c in data.current.to_numpy())
        + " A with the linear references.",
    )
    headers = ["geometry", "current [A]", "peak TR [-]", "at [Hz]", "TR at highest f [-]"]
    rows = []
    for geometry in data.geometry.to_numpy():
        for current in data.current.to_numpy():
            tr = data["transmissibility"].sel(geometry=geometry, current=current)
            rows.append([str(geometry), float(current), float(tr.max()),
                         float(tr.idxmax("frequency")), float(tr.isel(frequency=-1))])  # fmt: skip
    report.table(headers, rows)
    long = data[["transmissibility", "heave_amplitude", "steady_change"]].to_dataframe()
    long.to_csv(tables / "fig11.csv")


def _seeds_section(report: Document, study: PaperStudy, tables: Path) -> None:
    data = study.datasets["seeds"]
    report.section("seeds")
    report.paragraph(
        f"The paper's random-road realisation is unknown. The Table 4 random case is repeated "
        f"over {data.seed.size} road seeds; the spread shows how far one realisation is from "
        "another, and whether the current's effect is larger than that spread."
    )
    report.figure(
        plot_seed_spread(data),
        "seeds_rms_heave",
        f"RMS pallet heave on the ISO 8608 road (k = {RANDOM.k:g}, {RANDOM.speed:g} m/s) for "
        "every seed, by current (colour) and geometry (marker).",
    )
    headers = ["geometry", "current [A]", "mean RMS z [m]", "std RMS z [m]",
               "mean RMS theta [rad]", "mean RMS phi [rad]"]  # fmt: skip
    rows = []
    for geometry in data.geometry.to_numpy():
        for current in data.current.to_numpy():
            case = data.sel(geometry=geometry, current=current)
            rows.append([str(geometry), float(current), float(case.rms_z_p.mean()),
                         float(case.rms_z_p.std()), float(case.rms_theta_p.mean()),
                         float(case.rms_phi_p.mean())])  # fmt: skip
    report.table(headers, rows)
    currents = [float(c) for c in data.current.to_numpy()]
    trend = seed_trend(data, "rms_z_p", min(currents), max(currents))
    report.paragraph(
        f'The paper\'s "RMS heave falls as current rises" on the random road '
        f"({min(currents):g} -> {max(currents):g} A), seed by seed: "
        + "; ".join(
            f"`{g}`: falls in {t['falls']:.0f} of {t['seeds']:.0f} seeds, median change "
            f"{pct(t['median_change'])}"
            for g, t in trend.items()
        )
        + "."
    )
    data[list(METRICS)].to_dataframe().to_csv(tables / "seeds.csv")


def _comparison_section(report: Document, study: PaperStudy, tables: Path) -> None:
    report.section("comparison")
    report.paragraph(
        "Every value of the paper's Tables 4 and 5 next to ours, in both geometry modes; the "
        "relative difference is (ours - paper) / paper. The paper's values are read from "
        "`cargoride/data/paper_values.csv` (table, row, column); nothing here is typed in."
    )
    rows = [r for r in study.comparison if str(r["table"]) in ("4", "5")]
    report.figure(
        plot_comparison(rows),
        "comparison",
        "cargoride against the paper, Tables 4 (filled, colour = current) and 5 (open "
        "squares); the grey band is a factor of 2.",
    )
    headers = ["table", "row", "column", "geometry", "paper", "ours", "difference", "note"]
    body = [[r["table"], r["row"], r["column"], r["geometry"], r["paper"], r["ours"],
             pct(r["relative_difference"]), r["note"]] for r in rows]  # fmt: skip
    report.table(headers, body)
    full = [[r["table"], r["row"], r["column"], r["geometry"], r["metric"], r["unit"],
             r["paper"], r["ours"], r["relative_difference"], r["note"]]
            for r in study.comparison]  # fmt: skip
    write_csv(tables / "comparison.csv",
               ["table", "row", "column", "geometry", "metric", "unit", "paper", "ours",
                "relative_difference", "note"], full)  # fmt: skip
    summary = []
    for geometry in sorted({r["geometry"] for r in rows}, reverse=True):
        diffs = np.array([abs(r["relative_difference"]) for r in rows
                          if r["geometry"] == geometry and math.isfinite(r["ours"])])  # fmt: skip
        if diffs.size:
            summary.append([geometry, diffs.size, float(np.median(diffs)),
                            int(np.sum(diffs <= 0.25)), int(np.sum(diffs > 1.0))])  # fmt: skip
    report.paragraph("In short:")
    report.table(["geometry", "values", "median abs. difference", "within 25 %", "off by > 100 %"],
                 summary)  # fmt: skip


def _trends_section(report: Document, study: PaperStudy, tables: Path) -> None:
    report.section("trends")
    report.paragraph(
        "Each trend the paper's §4 text states, with the relative change in the paper's own "
        "table and in ours; a trend holds when the change goes the stated way by more than "
        f"{100 * TOLERANCE:g} %."
    )
    headers = ["claim", "paper §", "geometry", "paper's change", "holds in the paper's table",
               "our change", "holds for us"]  # fmt: skip
    rows = [[c["claim"], c["source"], c["geometry"], pct(c["paper_change"]),
             yes(c["paper_holds"]), pct(c["our_change"]), yes(c["holds"])]
            for c in study.claims]  # fmt: skip
    report.table(headers, rows)
    write_csv(tables / "claims.csv", headers, rows)


METRIC_WORDS = {"peak_z_p": "peak heave [m]", "rms_z_p": "RMS heave [m]"}


def _inverse_section(report: Document, study: PaperStudy, tables: Path) -> None:
    report.section("inverse")
    table = study.inverse
    if table is None or "inverse" not in study.datasets:
        report.paragraph("Not computed: this run had no damper force scales (`inverse_scales`).")
        return
    scales = [float(s) for s in study.datasets["inverse"].force_scale.values]
    step = (scales[-1] / scales[0]) ** (1.0 / (len(scales) - 1)) if len(scales) > 1 else math.nan
    report.paragraph(
        "The paper's truck (layout A, geometry "
        f"{study.options.geometries[0]}) on Table 4's roads and currents, with every damper's "
        f"force scaled by s (`[damper] force_scale`) over {len(scales)} values from "
        f"{scales[0]:g} to {scales[-1]:g} (evenly spaced in log s, a factor {step:.3g} apart). "
        "For each heave value of the paper's Table 4 the table gives what cargoride gives with "
        "the paper's damper (s = 1), the range it covers over the scales, and the scale at which "
        "it equals the paper's value (interpolated linearly in log s between the two scales "
        "around it; the one nearest s = 1 if there are several, all of them in "
        '`tables/inverse.csv`). "none" means no scale of the paper\'s damper gives that value.'
    )
    headers = ["road", "quantity", "current [A]", "paper", "cargoride, s = 1",
               "cargoride over s", "s giving the paper's value"]  # fmt: skip
    rows = [[r["road"], METRIC_WORDS[r["metric"]], r["current"], r["paper"], r["at_scale_1"],
             f"{r['lowest']:.3g} - {r['highest']:.3g}",
             f"{r['force_scale']:.3g}" if math.isfinite(r["force_scale"]) else "none"]
            for r in table.to_dict("records")]  # fmt: skip
    report.table(headers, rows)
    write_csv(tables / "inverse.csv", [*table.columns], table.values.tolist())
    found = int(np.isfinite(table["force_scale"]).sum())
    points = [
        f"{found} of the {len(table)} heave values of Table 4 can be reproduced by some force "
        f"scale of the paper's damper; {len(table) - found} lie outside anything it gives."
    ]
    implied = implied_force_range(table)
    table2 = {float(r["current"]): r["paper"] for r in _table(study, "2")}
    complete = implied[np.isfinite(implied["implied_range"])]
    for r in complete.to_dict("records"):
        top = float(r["top_current"])
        below = max((c for c in table2 if c <= top), default=math.nan)
        above = min((c for c in table2 if c >= top), default=math.nan)
        bracket = [f"{table2[c]:.3g} at {c:g} A" for c in dict.fromkeys((below, above))
                   if math.isfinite(c)]  # fmt: skip
        points.append(
            f"The {r['road']} road's {METRIC_WORDS[r['metric']].split(' [')[0]} is reproduced "
            f"at both 0 A (s = {r['scale_at_0A']:.3g}) and {top:g} A (s = "
            f"{r['scale_at_top']:.3g}): the paper's numbers imply a damper whose force at "
            f"{top:g} A is {r['implied_range']:.3g} times its force at 0 A, where the paper's "
            f"own damper test (Table 2) gives {' and '.join(bracket)} over 0 A, and a damper of "
            f"{100 * r['scale_at_0A']:.2g} % to {100 * r['scale_at_top']:.2g} % of the paper's "
            "force level"
            + (
                ": a far lighter damper than its own design."
                if max(r["scale_at_0A"], r["scale_at_top"]) < 0.5
                else "."
            )
        )
    if complete.empty:
        points.append(
            "No road and quantity is reproduced at both the lowest and the highest current, so "
            "the paper's numbers imply no dynamic range that can be set against Table 2's."
        )
    report.items(points)


def _sized_section(report: Document, study: PaperStudy, tables: Path) -> None:
    report.section("sized")
    data = study.datasets
    if "sized_table4" not in data or "table4" not in data:
        report.paragraph("Not computed: this run had no damper force scales to size from.")
        return
    scale = study.sized_scale
    geometry = study.options.geometries[0]
    off = min(study.options.table4_currents)
    ratio = study.damper["damping_ratio"]["damping_ratio"]
    if study.sizing is not None:
        sizing = study.sizing
        roads = [c for c in sizing.columns if c != "score"]
        report.paragraph(
            "The force scale is the one of the scales above whose runs at "
            f"{off:g} A give the cargo the least vertical RMS acceleration: for each scale, the "
            "worst item's broadband RMS g on each road over the same with the paper's damper, "
            "and the geometric mean of these ratios over the roads (each road counts alike):"
        )
        body = [[float(s), *(float(sizing.loc[s, r]) for r in roads), float(sizing.loc[s, "score"])]
                for s in sizing.index]  # fmt: skip
        report.table(["force scale", *(f"{r} road" for r in roads), "geometric mean"], body)
        write_csv(tables / "sizing.csv", ["force_scale", *roads, "score"], body)
        chosen = sizing.loc[scale]
        report.paragraph(
            f"The best is s = {scale:.3g} (geometric mean {chosen['score']:.3g}: "
            + ", ".join(f"{r} road {pct(float(chosen[r]) - 1.0)}" for r in roads)
            + " against the paper's damper). At 0 A it gives the loaded pallet a heave damping "
            f"ratio of {ratio * scale:.2g} (the paper's damper: {ratio:.3g}; the ratio scales "
            "with the force)."
        )
    else:
        report.paragraph(f"The force scale was given: s = {scale:.3g}.")
    paper4, sized4 = data["table4"], data["sized_table4"]
    report.paragraph(
        f"Tables 4 and 5 ran again with the damper's force scaled by {scale:.3g} "
        f"(`sized_table4.nc`, `sized_table5.nc`). Geometry {geometry}, the paper's damper next "
        "to the sized one:"
    )
    headers = ["road", "current [A]", "RMS heave, paper [m]", "RMS heave, s = 1 [m]",
               f"RMS heave, s = {scale:.3g} [m]", "worst item RMS g, s = 1",
               f"worst item RMS g, s = {scale:.3g}", "peak stroke, s = 1 [mm]",
               f"peak stroke, s = {scale:.3g} [mm]"]  # fmt: skip
    published = {(r["road"], float(r["current"])): r["paper"] for r in _table(study, "4")
                 if r["metric"] == "rms_z_p" and r["geometry"] == geometry}  # fmt: skip
    rows = []
    for road in paper4.road.to_numpy():
        for current in paper4.current.to_numpy():
            where = {"road": road, "current": current, "geometry": geometry}
            a, b = paper4.sel(where), sized4.sel(where)
            rows.append([str(road), float(current),
                         published.get((str(road), float(current)), math.nan),
                         float(a["rms_z_p"]), float(b["rms_z_p"]),
                         float(a["rms_g_z"].max()), float(b["rms_g_z"].max()),
                         1e3 * float(a["peak_damper_stroke"]),
                         1e3 * float(b["peak_damper_stroke"])])  # fmt: skip
    report.table(headers, rows)
    write_csv(tables / "sized_table4.csv", headers, rows)
    report.figure(
        plot_sized(paper4, sized4, _published(study), geometry, scale),
        "sized_table4",
        f"Table 4 against the current with the paper's damper and the damper x {scale:.3g}: RMS "
        "pallet heave (with the paper's values) and the worst cargo item's broadband RMS g.",
    )
    report.heading("The paper's trends with each damper")
    paired = {(c["claim"], c["geometry"]): c for c in study.sized_claims}
    trends: list[list[Any]] = []
    for c in study.claims:
        other = paired.get((c["claim"], c["geometry"]))
        if other is None:
            continue
        trends.append([c["claim"], c["geometry"], pct(c["paper_change"]), pct(c["our_change"]),
                     yes(c["holds"]), pct(other["our_change"]), yes(other["holds"])])  # fmt: skip
    headers = ["claim", "geometry", "paper's change", "change, s = 1", "holds, s = 1",
               f"change, s = {scale:.3g}", f"holds, s = {scale:.3g}"]  # fmt: skip
    report.paragraph(
        f"Geometry {geometry} (both modes: `tables/sized_claims.csv`); a trend holds when the "
        f"change goes the stated way by more than {100 * TOLERANCE:g} %:"
    )
    report.table(headers, [row for row in trends if row[1] == geometry])
    write_csv(tables / "sized_claims.csv", headers, trends)
    report.items(_sized_points(study, scale, geometry))


def _published(study: PaperStudy) -> list[dict[str, Any]]:
    """The paper's Table 4 rows as the comparison holds them (``value`` = the paper's)."""
    return [{**r, "value": r["paper"]} for r in _table(study, "4")]


def _sized_points(study: PaperStudy, scale: float, geometry: str) -> list[str]:
    """What the sized re-run shows, each statement computed from the two studies' numbers."""
    data = study.datasets
    found = sized_findings(
        data["table4"], data["sized_table4"], study.comparison, study.claims,
        study.sized_claims, geometry,
    )  # fmt: skip
    points = []
    for f in found["heave"]:
        points.append(
            f"{f['road'].capitalize()} road, RMS heave from {f['low']:g} to {f['high']:g} A: "
            f"{pct(f['paper'])} in the paper, {pct(f['at_1'])} with the paper's damper, "
            f"{pct(f['sized'])} with the damper x {scale:.3g}."
        )
    for f in found["cargo"]:
        points.append(
            f"{f['road'].capitalize()} road, worst item's RMS g from {f['low']:g} to "
            f"{f['high']:g} A: {pct(f['at_1'])} with the paper's damper, {pct(f['sized'])} "
            f"with the damper x {scale:.3g} (at 0 A the sized damper gives "
            f"{pct(f['sized_vs_paper'])} against the paper's)."
        )
    held = found["held"]
    points.append(
        f"Of the paper's {held['checked']} trends (geometry {geometry}), {held['at_1']} hold "
        f"with the paper's damper and {held['sized']} with the damper x {scale:.3g}"
        + (f"; with the sized damper these hold too: {'; '.join(held['gained'])}"
           if held["gained"] else "")
        + (f"; these no longer hold: {'; '.join(held['lost'])}" if held["lost"] else "")
        + "."
    )  # fmt: skip
    return points


def _discussion_section(report: Document, study: PaperStudy) -> None:
    report.section("discussion")
    found = study.discussion
    ratio = study.damper["damping_ratio"]
    points = []
    effect = found.current_effect
    if effect is not None:
        low, high = found.paper_heave_changes
        off, off_force = next(iter(study.damper["design_peaks"].items()))
        points.append(
            "The damper current hardly changes our results: from "
            f"{effect.lowest_current:g} to {effect.highest_current:g} A no peak or RMS of "
            f"Table 4 moves by more than {100 * effect.largest_change:.1f} %, where the paper's "
            f"own Table 4 changes heave by {pct(high)} to {pct(low)}. The identified damper is "
            f"too strong for this pallet: sized for {off_force:.0f} N at {off:g} A in the "
            f"{DESIGN_FREQUENCY:g} Hz, +-{_mm(DESIGN_AMPLITUDE)} test, it already keeps the "
            f"strokes below {1e3 * effect.peak_stroke:.1f} mm (largest damper force "
            f"{effect.peak_force:.0f} N), so the pallet moves almost rigidly with the chassis at "
            "every current and the current has little left to change. "
            f"As a dashpot, {ratio['dashpot'] / 1e3:.1f} kN s/m per corner (the viscous "
            f"damping that dissipates what the damper does at {off:g} A on a "
            f"+-{_mm(ratio['amplitude'])} stroke at the pallet's {ratio['frequency']:.2f} Hz "
            f"heave, dampers removed) gives the {ratio['pallet_mass']:.0f} kg pallet on its four "
            f"{ratio['spring_stiffness'] / 1e3:.0f} kN/m springs a heave damping ratio "
            f"c / (2 sqrt(k m/4)) of {ratio['damping_ratio']:.2f}: far past "
            "critical, so it locks the pallet before any current is applied."
        )
    if found.locked is not None:
        points.append(
            "The transmissibility confirms it: at 0 A it follows the linear model with locked "
            f"dampers (median difference {100 * found.locked.median_gap:.1f} %, geometry "
            f"{found.locked.geometry}), peaking at the chassis modes, not the pallet's; the "
            "paper's Fig. 11 shows a pallet resonance that falls with current, which needs a "
            "damper that lets the pallet move at 0 A."
        )
    points += _claim_points(study)
    points.append(
        "Unknown inputs we had to assume (inertias, item positions, the damper's Spencer "
        "parameters, the random-road realisation) and the paper's own inconsistencies (its "
        "secondary lever arms, two RMS values above their peaks) limit how closely any model "
        "can reproduce its tables; nothing here is tuned to match them."
    )
    report.items(points)


def _claim_points(study: PaperStudy) -> list[str]:
    """Discussion points on the trend checks and the tables (computed in the study)."""
    found = study.discussion
    counts = ", ".join(
        f"{held} of {checked} in `{g}` mode" for g, (held, checked) in found.claims_held.items()
    )
    points = [f"Of the paper's trends, ours reproduce {counts}."]
    if found.geometry_dependent:
        x, y = PAPER_CONFIGURATION.fixed_centre_of_mass
        cx, cy = PAPER_CONFIGURATION.secondary.pallet_centre
        along = f"{abs(x - cx):g} m {'behind' if x < cx else 'ahead of'}"
        across = f"{abs(y - cy):g} m {'left' if y > cy else 'right'} of"
        points.append(
            "The geometry mode decides these trends (they hold in one mode only): "
            + "; ".join(found.geometry_dependent)
            + f". The `paper-table3` centre of mass ({along} and {across} the pallet "
            "centre) couples heave into pitch and roll much more than the item layout does."
        )
    if math.isfinite(found.our_pitch_ratio):
        points.append(
            f"The paper's random-road RMS pitch is {found.paper_pitch_ratio:.0f} times smaller "
            "(median over the currents) than its harmonic-road pitch, which it does not "
            f"explain; ours differ by a factor {found.our_pitch_ratio:.1f}, as expected of a "
            f"rear axle that sees the front axle's input {WHEELBASE:.1f} m later on both roads, "
            "with independent left and right tracks on the random road."
        )
    if found.layout_rises:
        rises = [f"{r.road} ({pct(r.change)}, {r.geometry})" for r in found.layout_rises]
        points.append(
            "In Table 5 the paper's peak heave falls as the cargo mass falls "
            f"({LAYOUT_CARGO_MASS['A']:g} -> {LAYOUT_CARGO_MASS['C']:g} kg); ours rises on "
            + ", ".join(rises)
            + ": a lighter pallet on the same springs and (nearly locked) dampers has higher "
            "modes (table in the model section), closer to the harmonic road's "
            f"{found.harmonic_frequency:g} Hz input."
        )
    return points


def _reproduce_section(report: Document, study: PaperStudy) -> None:
    report.section("reproduce")
    report.paragraph(
        run_statistics("cargoride study paper -o OUT/", study.stats)
        + ". Results: "
        + ", ".join(f"`{name}.nc`" for name in study.datasets)
        + " (xarray, one dimension per grid axis), CSV tables in `tables/`, figures in "
        "`figures/`."
    )
    report.paragraph(warnings_paragraph(study.datasets))


__all__ = ["SECTIONS", "write_paper_report"]
