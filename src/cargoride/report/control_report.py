"""The control study's report: ``report.md``, a self-contained ``report.html``, CSV, PNGs.

It renders :class:`cargoride.studies.control.ControlStudy` with the document builder of
:mod:`cargoride.report.document`; every number comes from the study or from the settings that
defined it.
"""

from __future__ import annotations

from pathlib import Path

from cargoride.control import ControlLaw
from cargoride.report.control_figure import LABELS, plot_control
from cargoride.report.document import (
    Document,
    pct,
    run_statistics,
    warnings_paragraph,
    write_csv,
)
from cargoride.studies.control import (
    COIL_POWER,
    COMPARED,
    PASSIVE,
    SAME,
    SEEDS_ROAD,
    ControlStudy,
    Finding,
    findings,
    passive_on_current,
    same_as_passive,
)

SECTIONS = (
    ("setup", "What was run"),
    ("results", "Results"),
    ("findings", "What the numbers say"),
    ("reproduce", "How this report was made"),
)
"""Section ids and titles, in order (the HTML anchors)."""
HELPS = 0.99
"""A law "helps" a quantity when it is below this fraction of the better passive setting's."""


def write_control_report(study: ControlStudy, folder: str | Path) -> dict[str, Path]:
    """Write the control study's ``report.md``, ``report.html``, tables and figures.

    Parameters
    ----------
    study : what :func:`cargoride.studies.control.run_control_study` computed.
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
    comparison = study.comparison
    power = COIL_POWER in comparison
    found = findings(comparison)
    _setup_section(report, study)
    report.section("results")
    for scale in comparison.force_scale.values:
        scale = float(scale)
        report.figure(
            plot_control(comparison, scale),
            f"control_scale_{scale:g}",
            f"Each law's pallet and cargo quantities: change against passive-off, damper force "
            f"scale {scale:g}; the seed mean with the smallest and largest change over the seeds.",
        )
        report.heading(f"Damper force scale {scale:g}: ratio to the better passive setting")
        rows = []
        for road in comparison.road.values:
            for law in comparison.law.values:
                where = {"force_scale": scale, "road": road, "law": law}
                rows.append(
                    [str(road), str(law)]
                    + [float(comparison[f"{q}_vs_passive"].sel(where)) for q in COMPARED]
                    + ([float(comparison[COIL_POWER].sel(where))] if power else [])
                )
        report.table(["road", "law", *COMPARED, *(["coil power [W]"] if power else [])], rows)
    _write_table(study, tables / "control.csv")
    report.paragraph(
        "Every value and ratio: `tables/control.csv`; the grids: `control_roads.nc`, "
        "`control_seeds.nc`; the comparison: `control_comparison.nc`."
    )
    _findings_section(report, found, same_as_passive(comparison))
    _reproduce_section(report, study)
    return report.write("cargoride: semi-active control laws against passive damping")


def _setup_section(report: Document, study: ControlStudy) -> None:
    options = study.options
    report.section("setup")
    law = ControlLaw()
    report.paragraph(
        f"The paper truck, layout {options.layout}, with the paper's identified damper at "
        f"force scales {', '.join(f'{s:g}' for s in options.force_scales)} "
        "(`[damper] force_scale`; 0.1 lets the pallet move on its springs instead of riding "
        f"locked to the chassis). Roads: the paper's {', '.join(options.roads)} and the random "
        f"road over seeds {', '.join(map(str, options.seeds)) or '(none)'}; "
        f"{options.duration:g} s each, metrics over {options.sample_rate:g} Hz samples."
    )
    report.items(
        [
            "`passive-off`: constant 0 A; `passive-on`: constant "
            f"{passive_on_current():g} A (the damper's largest command).",
            f"Switching laws ({', '.join(options.laws)}) at their default settings "
            f"(`c_sky = {law.c_sky:g}` N s/m, `f_ref = {law.f_ref:g}` N, `alpha = "
            f"{law.alpha:g}`, `crossover = {law.crossover:.3g}` rad/s; the LQR of "
            f"clipped-optimal and force tracking weighs the pallet's heave, pitch and roll by "
            f"`1 / {law.lqr_displacement:g}^2`, their rates by `1 / {law.lqr_velocity:g}^2`), "
            "ideal sensors, no slew limit, sampled and held at "
            f"{options.rate:g} Hz, between 0 A and the damper's largest command "
            "(docs/control.md gives each law's rule and source).",
            "Cargo quantities: the pallet's vertical acceleration at each cargo item's plan "
            "position (`peak_acc`, `rms_acc`), the largest over the items. The study Datasets "
            "also hold each item's peak and broadband RMS in g along x, y and z (`peak_g_*`, "
            "`rms_g_*`); the 1-200 Hz Grms needs time histories, which a study does not keep.",
        ]
    )
    report.paragraph(warnings_paragraph(study.datasets, "force_scale", "force scale"))


def _findings_section(report: Document, found: list[Finding], same: dict[str, str]) -> None:
    report.section("findings")
    for law, passive in same.items():
        why = ""
        if law == "hybrid" and ControlLaw().alpha == 0.5:
            why = (
                " With `alpha = 0.5`, `sigma = alpha v_s - (1 - alpha) v_u = 0.5 v_rel`, so "
                "`sigma v_rel >= 0` at every sample: the hybrid rule as defined (Goncalves, "
                "Ahmadian 2003) switches only for other weights."
            )
        report.paragraph(
            f"`{law}` gave {passive}'s values (to {100 * SAME:g} %) on every road with both "
            f"dampers: its command stayed at {passive}'s.{why}"
        )
    scales = sorted({f.force_scale for f in found}, reverse=True)
    for scale in scales:
        mine = [f for f in found if f.force_scale == scale]
        report.heading(f"Damper force scale {scale:g}")
        pallet_cargo = [f for f in mine if f.quantity != "peak_damper_stroke"]
        top = min(pallet_cargo, key=lambda f: f.best_vs_passive)
        report.paragraph(
            f"The largest reduction of a pallet or cargo quantity by any law against the better "
            f"passive setting: {pct(top.best_vs_passive - 1.0)} ({LABELS[top.quantity]}, "
            f"{top.best_law}, {top.road}, against {top.better_passive})."
        )
        points = []
        for name in COMPARED:
            rows = [f for f in mine if f.quantity == name]
            helped = [f for f in rows if f.best_vs_passive < HELPS]
            spread = ", ".join(f"{f.road} {pct(f.on_vs_off - 1.0)}" for f in rows)
            head = f"{LABELS[name]}: passive-on against passive-off {spread}."
            if not helped:
                points.append(
                    f"{head} No law lowers it by {pct(HELPS - 1.0).lstrip('-')} or more below "
                    "the better passive setting on any road."
                )
                continue
            best = ", ".join(
                f"{f.road}: {f.best_law} {pct(f.best_vs_passive - 1.0)} against {f.better_passive}"
                for f in helped
            )
            points.append(f"{head} The best law lowers it on {best}.")
        report.items(points)
    report.paragraph(
        f"A law counts as helping when its value is below {HELPS:g} times the better of "
        f"{' and '.join(PASSIVE)} on that road (the road '{SEEDS_ROAD}' is the mean over the "
        "seeds)."
    )


def _write_table(study: ControlStudy, path: Path) -> None:
    comparison = study.comparison
    names = [str(v) for v in comparison.data_vars]
    rows = []
    for scale in comparison.force_scale.values:
        for road in comparison.road.values:
            for law in comparison.law.values:
                where = {"force_scale": scale, "road": road, "law": law}
                rows.append(
                    [float(scale), str(road), str(law)]
                    + [float(comparison[v].sel(where)) for v in names]
                )
    write_csv(path, ["force_scale", "road", "law", *names], rows)


def _reproduce_section(report: Document, study: ControlStudy) -> None:
    report.section("reproduce")
    report.paragraph(
        run_statistics("cargoride study control -o OUT/", study.stats)
        + "; the cases of a chunk run as one metrics-only batch, each with its own law."
    )


__all__ = ["SECTIONS", "write_control_report"]
