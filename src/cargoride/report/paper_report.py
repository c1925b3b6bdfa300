"""The paper study's report: ``report.md``, a self-contained ``report.html``, CSV tables, PNGs.

The report is a list of blocks (headings, paragraphs, tables, figures) rendered twice, to
Markdown (figures referenced as ``figures/*.png``) and to HTML (figures embedded as base64
PNG). Every number in it comes from :class:`cargoride.studies.paper.PaperStudy`.
"""

from __future__ import annotations

import base64
import csv
import html
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr
from matplotlib.figure import Figure

from cargoride.metrics import flatten
from cargoride.report.design_figure import plot_design_loops
from cargoride.report.paper_figure import (
    plot_comparison,
    plot_current_histories,
    plot_layout_histories,
    plot_seed_spread,
    plot_transmissibility,
)
from cargoride.solver.status import Status
from cargoride.studies.paper import ROADS, PaperStudy, seed_trend
from cargoride.studies.runner import StudyResult
from cargoride.vehicle.parameters import Truck

WHEELBASE = Truck().wheelbase  # [m]

SECTIONS = (
    ("model", "Model and assumptions"),
    ("damper", "The MR damper (paper §2: Fig. 2, Table 2)"),
    ("table4", "Currents on three roads (paper Table 4, Figs. 7-9)"),
    ("table5", "Cargo layouts (paper Table 5, Fig. 10)"),
    ("fig11", "Transmissibility (paper Fig. 11)"),
    ("seeds", "Random road: how much one realisation explains"),
    ("comparison", "Comparison with the paper"),
    ("trends", "The paper's trends"),
    ("discussion", "Discussion of the differences"),
    ("reproduce", "How this report was made"),
)
"""Section ids and titles, in order (the HTML anchors; a test checks them all)."""


@dataclass
class _Block:
    kind: str  # heading | paragraph | table | figure | list
    content: Any


def _fmt(value: Any, digits: int = 3) -> str:
    if isinstance(value, float | np.floating):
        if not math.isfinite(float(value)):
            return "n/a"
        if abs(float(value)) >= 10**digits:
            return f"{float(value):.0f}"
        return f"{float(value):.{digits}g}"
    if value is None:
        return "n/a"
    return str(value)


def _pct(value: float) -> str:
    return "n/a" if not math.isfinite(value) else f"{100.0 * value:+.1f} %"


def _yes(value: bool | None) -> str:
    return "n/a" if value is None else ("yes" if value else "no")


SWEEP_SECTIONS = (
    ("grid", "The grid"),
    ("results", "Results"),
    ("failures", "Failed cases"),
    ("reproduce", "How this report was made"),
)
"""Section ids and titles of a sweep's report."""


class _Report:
    def __init__(self, folder: Path, sections: tuple[tuple[str, str], ...] = SECTIONS):
        self.folder = folder
        self.sections = sections
        self.blocks: list[_Block] = []
        (folder / "figures").mkdir(parents=True, exist_ok=True)

    def section(self, key: str) -> None:
        title = dict(self.sections)[key]
        self.blocks.append(_Block("heading", (2, title, key)))

    def heading(self, text: str, level: int = 3) -> None:
        self.blocks.append(_Block("heading", (level, text, None)))

    def paragraph(self, text: str) -> None:
        self.blocks.append(_Block("paragraph", text))

    def items(self, items: list[str]) -> None:
        self.blocks.append(_Block("list", items))

    def table(self, headers: list[str], rows: list[list[Any]]) -> None:
        self.blocks.append(_Block("table", (headers, [[_fmt(v) for v in r] for r in rows])))

    def figure(self, figure: Figure, name: str, caption: str) -> None:
        path = self.folder / "figures" / f"{name}.png"
        figure.savefig(path, dpi=100)
        self.blocks.append(_Block("figure", (f"figures/{name}.png", caption)))

    def markdown(self, title: str) -> str:
        out = [f"# {title}", ""]
        for block in self.blocks:
            if block.kind == "heading":
                level, text, key = block.content
                anchor = f' <a id="{key}"></a>' if key else ""
                out += [f"{'#' * level} {text}{anchor}", ""]
            elif block.kind == "paragraph":
                out += [block.content, ""]
            elif block.kind == "list":
                out += [f"- {item}" for item in block.content] + [""]
            elif block.kind == "table":
                headers, rows = block.content
                out.append("| " + " | ".join(headers) + " |")
                out.append("|" + "|".join("---" for _ in headers) + "|")
                out += ["| " + " | ".join(r) + " |" for r in rows]
                out.append("")
            elif block.kind == "figure":
                src, caption = block.content
                out += [f"![{caption}]({src})", "", f"*{caption}*", ""]
        return "\n".join(out)

    def html(self, title: str) -> str:
        body = [f"<h1>{html.escape(title)}</h1>", "<nav><ol>"]
        body += [f'<li><a href="#{k}">{html.escape(t)}</a></li>' for k, t in self.sections]
        body.append("</ol></nav>")
        open_section = False
        for block in self.blocks:
            if block.kind == "heading":
                level, text, key = block.content
                if key:
                    if open_section:
                        body.append("</section>")
                    body.append(f'<section id="{key}">')
                    open_section = True
                body.append(f"<h{level}>{html.escape(text)}</h{level}>")
            elif block.kind == "paragraph":
                body.append(f"<p>{_inline(block.content)}</p>")
            elif block.kind == "list":
                body.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in block.content))
                body.append("</ul>")
            elif block.kind == "table":
                headers, rows = block.content
                head = "".join(f"<th>{html.escape(h)}</th>" for h in headers)
                lines = "".join(
                    "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
                    for r in rows
                )
                body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{lines}</tbody></table>")
            elif block.kind == "figure":
                src, caption = block.content
                data = base64.b64encode((self.folder / src).read_bytes()).decode()
                body.append(
                    f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(caption)}">'
                    f"<figcaption>{html.escape(caption)}</figcaption></figure>"
                )
        if open_section:
            body.append("</section>")
        return (
            "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
            f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>"
            + "\n".join(body)
            + "</body></html>\n"
        )


_CSS = (
    "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;line-height:1.45}"
    "table{border-collapse:collapse;margin:1em 0;font-size:0.85em}"
    "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#eee}"
    "figure{margin:1.5em 0}img{max-width:100%}figcaption{font-style:italic;font-size:0.9em}"
    "code{background:#f4f4f4;padding:0 3px}"
)


def _inline(text: str) -> str:
    """Escape text and render `code` spans."""
    parts = html.escape(text).split("`")
    return "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))


def _write_csv(path: Path, headers: list[str], rows: list[list[Any]]) -> None:
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(headers)
        for row in rows:
            writer.writerow([repr(v) if isinstance(v, float) else v for v in row])


METRICS = ("peak_z_p", "peak_theta_p", "peak_phi_p", "rms_z_p", "rms_theta_p", "rms_phi_p")
METRIC_LABELS = ("peak z [m]", "peak theta [rad]", "peak phi [rad]", "RMS z [m]",
                 "RMS theta [rad]", "RMS phi [rad]")  # fmt: skip


def write_paper_report(study: PaperStudy, folder: str | Path) -> dict[str, Path]:
    """Write ``report.md``, ``report.html``, the CSV tables and the figures into ``folder``.

    Returns the paths written, by name.
    """
    folder = Path(folder)
    report = _Report(folder)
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
    if "fig11" in data:
        _fig11_section(report, study, tables)
    if "seeds" in data:
        _seeds_section(report, study, tables)
    _comparison_section(report, study, tables)
    _trends_section(report, study, tables)
    _discussion_section(report, study)
    _reproduce_section(report, study)

    title = "cargoride: the seed paper's study (Tables 2, 4, 5; Figs. 2, 7-11)"
    paths = {"markdown": folder / "report.md", "html": folder / "report.html"}
    paths["markdown"].write_text(report.markdown(title))
    paths["html"].write_text(report.html(title))
    return paths


def _model_section(report: _Report, study: PaperStudy) -> None:
    report.section("model")
    report.paragraph(
        "A 10-DOF truck (four wheels, chassis heave/pitch/roll, pallet heave/pitch/roll) "
        "assembled from geometry (MODEL.md §2): every spring, tyre and damper connects a point "
        "of one body to a point of another, so stiffness and damping matrices are symmetric by "
        "construction. The four MR dampers between chassis and pallet follow Spencer's "
        "modified Bouc-Wen model with the paper-prototype parameter set (identified from "
        "synthetic test records; the paper gives no Spencer parameters, MODEL.md E16). The "
        "integrator is an adaptive Dormand-Prince 5(4) scheme (rtol 1e-6)."
    )
    report.paragraph(
        "Two geometry modes (MODEL.md §2): `paper-table3` fixes the loaded pallet's centre of "
        "mass at Table 3's point (-0.76, +0.305) m for every layout, as the paper's Tables 4 "
        "and 5 do; `layout` puts it where the cargo items put it. The item positions and box "
        "sizes are our assumption (the paper gives none), so are all inertias (E9)."
    )
    rows = []
    for f in study.facts:
        x, y = f["centre_of_mass"]
        rows.append([
            f["geometry"], f["layout"], f["cargo_mass"], f["pallet_mass"], f"({x:+.3f}, {y:+.3f})",
            ", ".join(f"{v:.2f}" for v in f["modes_removed"]),
            ", ".join(f"{v:.2f}" for v in f["modes_locked"]),
            f["secondary_sag"], f["primary_sag"],
        ])  # fmt: skip
    report.table(
        ["geometry", "layout", "cargo [kg]", "on springs [kg]", "centre of mass (x, y) [m]",
         "first modes, dampers removed [Hz]", "first modes, dampers locked [Hz]",
         "max secondary sag [m]", "max primary sag [m]"],
        rows,
    )  # fmt: skip
    report.paragraph("The errata of the paper (MODEL.md §8) that matter for these results:")
    report.items([
        "E4: eqs. 34-37 use inconsistent lever arms for the secondary elements; cargoride uses "
        "one geometry, so its linear part conserves energy (symmetric K and C).",
        "E8: Table 3 swaps m3 and m4; §4.2 is used (m3 = 400 kg front right, m4 = 700 kg rear "
        "left). No placement of the items on the 3.04 m pallet reaches Table 3's centre of "
        "mass, hence the two geometry modes.",
        "E9, E12, E16: inertias, item positions, damper dimensions and the Spencer parameters "
        "are not in the paper; ours are stated assumptions or identified values.",
        "E10, E11: two RMS values of Tables 4 and 5 exceed their own peaks (typos); they are "
        "compared like the others and flagged in the comparison table.",
        "E14: the paper's soft springs sag far more than its text says (table above); "
        "the equations are written about static equilibrium, so the sag does not change the "
        "dynamics, but a real pallet would need much stiffer springs or a levelling system.",
        "E15: eq. 29 divides by zero at i = 0; the random road sums from i = 1 with band "
        "amplitudes, so its variance equals the ISO 8608 integral.",
    ])  # fmt: skip


def _damper_section(report: _Report, study: PaperStudy, tables: Path) -> None:
    report.section("damper")
    damper = study.damper
    peaks = damper["design_peaks"]
    report.paragraph(
        f"The design model (paper eqs. 1-13, with the missing dimensions sized to the paper's "
        f"targets) gives {peaks[0.0]:.0f} N at 0 A and {peaks[2.0]:.0f} N at 2 A in the "
        "1 Hz, +-15 mm design test (targets 3000 N and 6500 N). Fig. 2's loops:"
    )
    report.figure(
        plot_design_loops(damper["design_test"]),
        "fig2_design_loops",
        "Paper Fig. 2: design-model damper force against displacement, velocity and time, "
        "1 Hz, +-15 mm, 0..2 A.",
    )
    values = {float(r["current"]): r["paper"] for r in _table(study, "2")}
    rows = []
    for current in damper["currents"]:
        paper = values.get(float(current), math.nan)
        ours = damper["identified"][current]
        rows.append([current, paper, ours, _pct((ours - paper) / paper), damper["design"][current]])
    report.paragraph(
        "Table 2's dynamic range (peak force at a current over the peak force at 0 A, 0.5 Hz, "
        "+-15 mm): the paper's test, the identified Spencer damper used in every simulation "
        "below, and the quasi-static design model."
    )
    headers = ["current [A]", "paper", "identified damper", "difference", "design model"]
    report.table(headers, rows)
    flat = [c for c in damper["currents"] if damper["design"][c] <= 1.0 + 1e-9]
    if flat:
        report.paragraph(
            "The design model's yield stress (eq. 4 with a3 = -1 kPa, clamped at 0: E13) is zero "
            f"up to {max(flat):g} A with the assumed coil, so its dynamic range is 1 there and "
            "grows faster than the measured one above; the simulations use the identified "
            "damper, which follows Table 2."
        )
    _write_csv(tables / "table2.csv", headers, rows)


def _table(study: PaperStudy, table: str) -> list[dict[str, Any]]:
    return [r for r in study.comparison if str(r["table"]) == table]


def _table4_section(report: _Report, study: PaperStudy, tables: Path, primary: str) -> None:
    data = study.datasets["table4"]
    report.section("table4")
    report.paragraph(
        f"Layout A, {study.options.duration:g} s on each road at "
        + ", ".join(f"{c:g}" for c in data.current.to_numpy())
        + " A: the harmonic road (0.10 m, 5 m wavelength, 4 m/s), the speed bump (0.15 m, "
        "1.2 m, 1.5 m/s) and the ISO 8608 road (k = 7, 12 m/s, seed "
        f"{ROADS['random']['seed']}; the rear axle crosses "
        f"{study.options.duration * ROADS['random']['speed'] + WHEELBASE:.1f} m of road "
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
    _write_csv(tables / "table4.csv", headers, rows)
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


def _table5_section(report: _Report, study: PaperStudy, tables: Path, primary: str) -> None:
    data = study.datasets["table5"]
    current = study.options.table5_current
    report.section("table5")
    report.paragraph(
        f"Layouts A (2300 kg of cargo), B (1600 kg) and C (1200 kg) at {current:g} A on the "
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
    _write_csv(tables / "table5.csv", headers, rows)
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


def _fig11_section(report: _Report, study: PaperStudy, tables: Path) -> None:
    data = study.datasets["fig11"]
    options = study.options
    report.section("fig11")
    report.paragraph(
        f"A four-post rig moves all four tyres with the same sine of "
        f"{1e3 * options.rig_amplitude:g} mm amplitude at {data.frequency.size} frequencies "
        f"from {min(options.frequencies):g} to {max(options.frequencies):g} Hz. Each run lasts "
        f"{options.settle_time:g} s + 20 periods; a sine at the drive frequency (with a "
        "constant and a linear trend that take up what is left of the transient) is fitted to "
        "the pallet heave over the last 10 whole periods; its amplitude over the input "
        "amplitude is the transmissibility. The same fit over the 10 periods before checks the "
        "steady state: the largest relative change between the two is "
        f"{_pct(float(data['steady_change'].max()))}. The MR dampers are nonlinear, so the "
        "result depends on the amplitude. Dashed and dotted lines: the linear model with the "
        "dampers removed and locked (MODEL.md R3, `frequency_response`)."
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


def _seeds_section(report: _Report, study: PaperStudy, tables: Path) -> None:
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
        "RMS pallet heave on the ISO 8608 road (k = 7, 12 m/s) for every seed, by current "
        "(colour) and geometry (marker).",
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
            f"{_pct(t['median_change'])}"
            for g, t in trend.items()
        )
        + "."
    )
    data[list(METRICS)].to_dataframe().to_csv(tables / "seeds.csv")


def _comparison_section(report: _Report, study: PaperStudy, tables: Path) -> None:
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
             _pct(r["relative_difference"]), r["note"]] for r in rows]  # fmt: skip
    report.table(headers, body)
    full = [[r["table"], r["row"], r["column"], r["geometry"], r["metric"], r["unit"],
             r["paper"], r["ours"], r["relative_difference"], r["note"]]
            for r in study.comparison]  # fmt: skip
    _write_csv(tables / "comparison.csv",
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


def _trends_section(report: _Report, study: PaperStudy, tables: Path) -> None:
    report.section("trends")
    report.paragraph(
        "Each trend the paper's §4 text states, with the relative change in the paper's own "
        "table and in ours; a trend holds when the change goes the stated way by more than "
        "1 %."
    )
    headers = ["claim", "paper §", "geometry", "paper's change", "holds in the paper's table",
               "our change", "holds for us"]  # fmt: skip
    rows = [[c["claim"], c["source"], c["geometry"], _pct(c["paper_change"]),
             _yes(c["paper_holds"]), _pct(c["our_change"]), _yes(c["holds"])]
            for c in study.claims]  # fmt: skip
    report.table(headers, rows)
    _write_csv(tables / "claims.csv", headers, rows)


def _discussion_section(report: _Report, study: PaperStudy) -> None:
    report.section("discussion")
    data = study.datasets
    damper = study.damper
    points = []
    if "table4" in data:
        t4 = data["table4"]
        change = (t4[list(METRICS)].sel(current=t4.current.max())
                  - t4[list(METRICS)].sel(current=t4.current.min()))  # fmt: skip
        base = t4[list(METRICS)].sel(current=t4.current.min())
        largest = max(float(np.nanmax(np.abs((change[m] / base[m]).to_numpy()))) for m in METRICS)
        stroke = 1e3 * float(t4["peak_damper_stroke"].max())
        force = float(t4["peak_damper_force"].max())
        points.append(
            "The damper current hardly changes our results: from "
            f"{float(t4.current.min()):g} to {float(t4.current.max()):g} A no peak or RMS of "
            f"Table 4 moves by more than {100 * largest:.1f} %, where the paper reports "
            "-43 % to -59 % in heave. The identified damper is too strong for this pallet: "
            f"sized for {study.damper['design_peaks'][0.0]:.0f} N at 0 A in the 1 Hz, +-15 mm "
            "test, it already keeps the strokes "
            f"below {stroke:.1f} mm (largest damper force {force:.0f} N), so the pallet moves "
            "almost rigidly with the chassis at every current and the current has little left "
            "to change. "
            f"As a dashpot, {damper['damping_ratio']['dashpot'] / 1e3:.1f} kN s/m per corner "
            f"(its 0 A design force over the test's peak speed) gives the "
            f"{damper['damping_ratio']['pallet_mass']:.0f} kg pallet on its four "
            f"{damper['damping_ratio']['spring_stiffness'] / 1e3:.0f} kN/m springs a heave "
            f"damping ratio of {damper['damping_ratio']['damping_ratio']:.1f}: far past "
            "critical, so it locks the pallet before any current is applied."
        )
    if "fig11" in data and study.linear:
        f11 = data["fig11"]
        geometry = str(f11.geometry.values[0])
        ref = study.linear.get(geometry)
        if ref is not None:
            locked = np.interp(f11.frequency, ref["frequency"], ref["locked"])
            tr0 = f11["transmissibility"].sel(geometry=geometry, current=f11.current.min())
            gap = float(np.median(np.abs(tr0.to_numpy() / locked - 1.0)))
            points.append(
                "The transmissibility confirms it: at 0 A it follows the linear model with "
                f"locked dampers (median difference {100 * gap:.1f} %, geometry {geometry}), "
                "peaking at the chassis modes, not the pallet's; the paper's Fig. 11 shows a "
                "pallet resonance that falls with current, which needs a damper that lets the "
                "pallet move at 0 A."
            )
    points += _claim_points(study)
    points.append(
        "Unknown inputs we had to assume (inertias, item positions, the damper's Spencer "
        "parameters, the random-road realisation) and the paper's own inconsistencies (E4, E10, "
        "E11) limit how closely any model can reproduce its tables; nothing here is tuned to "
        "match them."
    )
    report.items(points)


def _claim_points(study: PaperStudy) -> list[str]:
    """Discussion points computed from the trend checks and the tables."""
    points = []
    by_geometry: dict[str, list[dict[str, Any]]] = {}
    for claim in study.claims:
        by_geometry.setdefault(claim["geometry"], []).append(claim)
    counts = ", ".join(
        f"{sum(1 for c in claims if c['holds'])} of {len(claims)} in `{g}` mode"
        for g, claims in by_geometry.items()
    )
    points.append(f"Of the paper's trends, ours reproduce {counts}.")
    differ: dict[str, set[bool | None]] = {}
    for claim in study.claims:
        differ.setdefault(claim["claim"], set()).add(claim["holds"])
    split = [name for name, outcomes in differ.items() if len(outcomes) > 1]
    if split:
        points.append(
            "The geometry mode decides these trends (they hold in one mode only): "
            + "; ".join(split)
            + ". The `paper-table3` centre of mass (0.76 m behind and 0.3 m left of the pallet "
            "centre) couples heave into pitch and roll much more than the item layout does."
        )
    data = study.datasets
    if "table4" in data and "random" in data["table4"].road and "harmonic" in data["table4"].road:
        t4 = data["table4"]
        ratio = float((t4.rms_theta_p.sel(road="harmonic") / t4.rms_theta_p.sel(road="random"))
                      .median())  # fmt: skip
        paper = {
            (r["road"], r["current"]): r["paper"]
            for r in study.comparison
            if str(r["table"]) == "4" and r["metric"] == "rms_theta_p"
        }
        paper_ratio = float(np.median([paper[("harmonic", c)] / paper[("random", c)]
                                       for (road, c) in paper if road == "random"
                                       and ("harmonic", c) in paper]))  # fmt: skip
        points.append(
            f"The paper's random-road RMS pitch is {paper_ratio:.0f} times smaller (median over "
            "the currents) than its harmonic-road pitch, which it does not explain; ours "
            f"differ by a factor {ratio:.1f}, as expected of a rear axle that sees the front "
            "axle's input 3.8 m later on both roads, with independent left and right tracks on "
            "the random road."
        )
    if "table5" in data:
        t5 = data["table5"]
        changes = t5.peak_z_p.sel(layout="C") / t5.peak_z_p.sel(layout="A") - 1.0
        rises = [f"{r} ({_pct(float(changes.sel(road=r, geometry=g)))}, {g})"
                 for r in t5.road.to_numpy() for g in t5.geometry.to_numpy()
                 if float(changes.sel(road=r, geometry=g)) > 0]  # fmt: skip
        if rises:
            points.append(
                "In Table 5 the paper's peak heave falls as the cargo mass falls (2300 -> "
                "1200 kg); ours rises on " + ", ".join(rises) + ": a lighter pallet on the same "
                "springs and (nearly locked) dampers has higher modes (table in the model "
                "section), closer to the harmonic road's "
                f"{ROADS['harmonic']['speed'] / ROADS['harmonic']['wavelength']:g} Hz input."
            )
    return points


def _reproduce_section(report: _Report, study: PaperStudy) -> None:
    report.section("reproduce")
    stats = study.stats
    report.paragraph(
        f"`cargoride study paper -o OUT/` ran {stats.cases} cases ({stats.ran} simulated, "
        f"{stats.resumed} resumed from `cases/`, {stats.failed} failed) on the "
        f"{stats.executor} executor with {stats.workers} worker(s) in {stats.wall_time:.1f} s "
        f"({stats.case_time:.1f} s of case wall time, {stats.case_cpu_time:.1f} s of case CPU "
        "time). Results: `table4.nc`, `table5.nc`, "
        "`fig11.nc`, `seeds.nc` (xarray, one dimension per grid axis), CSV tables in "
        "`tables/`, figures in `figures/`."
    )


def write_sweep_report(result: StudyResult, folder: str | Path) -> dict[str, Path]:
    """Write a sweep's ``report.md``, ``report.html``, ``tables/results.csv`` and figure."""
    from cargoride.report.sweep_figure import grid_axes, plot_sweep

    folder = Path(folder)
    data = result.data
    report = _Report(folder, SWEEP_SECTIONS)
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
    report.paragraph(f"Base scenario: `{data.attrs.get('base_scenario', '{}')}`")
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
    if failed.empty:
        report.paragraph("Every case succeeded.")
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
    title = f"cargoride sweep: {data.attrs.get('study', 'sweep')}"
    paths = {"markdown": folder / "report.md", "html": folder / "report.html"}
    paths["markdown"].write_text(report.markdown(title))
    paths["html"].write_text(report.html(title))
    return paths


def _table_frame(data: xr.Dataset) -> pd.DataFrame:
    """``data`` as a table; a dimensionless one (a sweep whose only axes are averaged over)
    becomes a single row."""
    return data.to_dataframe() if data.dims else data.expand_dims("row").to_dataframe()


__all__ = ["SECTIONS", "SWEEP_SECTIONS", "write_paper_report", "write_sweep_report"]
