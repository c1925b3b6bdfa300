"""Headless checks of the reports: every section, every image, the tables and the CLI."""

from __future__ import annotations

import base64
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from cargoride.cli import app
from cargoride.report.paper_report import SECTIONS
from cargoride.report.sweep_report import SWEEP_SECTIONS
from tests.paper_tiny import TINY

PNG = b"\x89PNG\r\n\x1a\n"


class _Collector(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.sections: list[str] = []
        self.images: list[str] = []

    def handle_starttag(self, tag, attrs):  # type: ignore[no-untyped-def]
        attributes = dict(attrs)
        if tag == "section":
            self.sections.append(str(attributes.get("id")))
        if tag == "img":
            self.images.append(str(attributes.get("src")))


def check_report(folder: Path, sections: tuple[tuple[str, str], ...]) -> _Collector:
    page = _Collector()
    page.feed((folder / "report.html").read_text())
    assert page.sections == [key for key, _ in sections]
    assert page.images, "the report has figures"
    for src in page.images:
        assert src.startswith("data:image/png;base64,"), "figures are embedded"
        assert base64.b64decode(src.split(",", 1)[1]).startswith(PNG)
    markdown = (folder / "report.md").read_text()
    references = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", markdown)
    assert len(references) == len(page.images)
    for reference in references:
        assert (folder / reference).read_bytes().startswith(PNG), reference
    for _, title in sections:
        assert title in markdown
    return page


@pytest.fixture(scope="module")
def paper_study(tiny_paper_run):
    """The session's tiny ``cargoride study paper`` (conftest): its folder and its study."""
    return tiny_paper_run.folder, tiny_paper_run.study


@pytest.fixture(scope="module")
def paper_report(paper_study):
    return paper_study[0]


def test_paper_report_has_every_section_and_image(paper_report):
    page = check_report(paper_report, SECTIONS)
    # Fig. 2, Figs. 7-9 and 10 in both geometry modes, Fig. 11, comparison, seeds, sized
    assert len(page.images) == 1 + 2 * 4 + 3 + 1


def test_paper_report_writes_tables_and_results(paper_report):
    for name in ("table2", "table4", "table5", "fig11", "seeds", "comparison", "claims",
                 "inverse", "sizing", "sized_table4", "sized_claims"):  # fmt: skip
        assert (paper_report / "tables" / f"{name}.csv").is_file(), name
    for name in ("table4", "table5", "fig11", "seeds", "inverse", "sized_table4", "sized_table5"):
        assert (paper_report / f"{name}.nc").is_file()
    comparison = (paper_report / "tables" / "comparison.csv").read_text()
    assert "Speed Bump / 0 A" in comparison and "paper-table3" in comparison
    html = (paper_report / "report.html").read_text()
    assert "10 mm" in html  # the stated four-post amplitude


def test_what_the_cargo_feels_matches_the_studys_compiled_item_peaks(paper_report):
    # Two implementations of each item's peak vertical g: the study's compiled metrics pass
    # (table4.nc, peak_g_z) and the report's rerun with histories (numpy on acc, cargo.csv).
    import csv

    import xarray as xr

    rows = list(csv.DictReader((paper_report / "tables" / "cargo.csv").read_text().splitlines()))
    assert {r["table"] for r in rows} == {"4", "5"}
    table4 = xr.load_dataset(paper_report / "table4.nc", engine="h5netcdf")
    checked = 0
    for row in (r for r in rows if r["table"] == "4"):
        study = table4["peak_g_z"].sel(
            road=row["road"], current=float(row["current [A]"]), geometry=TINY.geometries[0],
            cargo_item=row["item"],
        )  # fmt: skip
        assert float(row["peak z [g]"]) == pytest.approx(float(study), rel=1e-12), row
        assert float(row["SRS peak z [g]"]) >= float(row["Grms z [g]"]) > 0.0
        checked += 1
    assert checked == 3 * len(TINY.table4_currents) * 3  # roads x currents x layout A's items
    html = (paper_report / "report.html").read_text()
    assert "vertical Grms by at most" in html


SWEEP = """
name = "bump current x seed"
history = ["z_p"]

[base]
duration = 1.5
sample_rate = 100.0
road = { type = "iso8608", k = 6, speed = 12.0 }

[[axis]]
name = "current"
field = "current"
values = [0.0, 1.6]
units = "A"

[[axis]]
name = "seed"
field = "road.seed"
range = { start = 1, stop = 3 }
monte_carlo = true
"""


def test_sweep_cli_writes_report_and_resumes(tmp_path):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    out = tmp_path / "out"
    runner = CliRunner()
    args = ["study", "sweep", str(sweep), "-o", str(out), "--serial", "--no-progress"]
    first = runner.invoke(app, args)
    assert first.exit_code == 0, first.output
    check_report(out, SWEEP_SECTIONS)
    assert (out / "bump_current_x_seed.nc").is_file()
    assert (out / "tables" / "monte_carlo.csv").is_file()
    again = runner.invoke(app, [*args, "--resume"])
    assert again.exit_code == 0, again.output
    assert "4 resumed" in again.output


def test_sweep_of_seeds_only_reports_one_summary_row(tmp_path):
    """A sweep whose only axis is a Monte Carlo axis (metrics only: the batch path) reports
    the mean and spread over all its cases as one row (it used to crash on 0-d tables)."""
    sweep = tmp_path / "seeds.toml"
    text = SWEEP.split("[[axis]]")[0].replace('history = ["z_p"]', "")
    sweep.write_text(text + "[[axis]]" + SWEEP.split("[[axis]]")[2])
    out = tmp_path / "out"
    args = ["study", "sweep", str(sweep), "-o", str(out), "--serial", "--no-progress"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    check_report(out, SWEEP_SECTIONS)
    rows = (out / "tables" / "monte_carlo.csv").read_text().splitlines()
    assert len(rows) == 2  # header and the one summary row
    data = xr.open_dataset(out / "bump_current_x_seed.nc", engine="h5netcdf")
    header = rows[0].split(",")
    values = dict(zip(header, rows[1].split(","), strict=True))
    assert float(values["rms_z_p_mean"]) == pytest.approx(float(data["rms_z_p"].mean()), rel=1e-12)
    # numpy's percentile (linear between order statistics) of the cases' worst-item RMS g
    worst = data["rms_g_z"].max("cargo_item").values
    assert float(values["worst_rms_g_z_p50"]) == pytest.approx(np.percentile(worst, 50), rel=1e-12)
    assert float(values["worst_peak_g_z_p95"]) == pytest.approx(
        np.percentile(data["peak_g_z"].max("cargo_item").values, 95), rel=1e-12
    )
    data.close()
    report = (out / "report.md").read_text()
    assert "0 s of wall time" not in report and "0.0 s" not in report
    assert "percentiles" in report


def test_sweep_rejects_a_misspelt_field(tmp_path):
    sweep = tmp_path / "bad.toml"
    sweep.write_text(SWEEP.replace('field = "road.seed"', 'field = "road.sead"'))
    result = CliRunner().invoke(app, ["study", "sweep", str(sweep), "-o", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert "sead" in result.output


def test_example_sweeps_load():
    from cargoride.studies.sweep import load_sweep

    examples = sorted(Path(__file__).parents[1].joinpath("examples").glob("sweep_*.toml"))
    assert examples
    for path in examples:
        assert load_sweep(path).cases()


def test_paper_report_cites_nothing_a_reader_cannot_open(paper_report):
    """No erratum ids ("E8") or specification files outside the repository in the report."""
    for name in ("report.md", "tables/comparison.csv"):
        text = (paper_report / name).read_text()
        assert not re.search(r"\bE\d{1,2}\b", text), name
        assert "MODEL.md" not in text and "../shared" not in text, name


def test_report_inverse_table_is_inverse_force_scales_on_the_same_grid(paper_study):
    """Two paths to the inverse table: the paper study's resumable ``inverse`` grid (cases in
    chunks, the s = 1 values from Table 4's runs with histories) and ``inverse_force_scales``
    (one batch with its own s = 1 runs). Same scales, roads, currents, duration and rate."""
    import pandas as pd

    from cargoride.studies.paper_inverse import inverse_force_scales

    folder, _ = paper_study
    report = pd.read_csv(folder / "tables" / "inverse.csv")
    alone = inverse_force_scales(
        TINY.inverse_scales, duration=TINY.duration, sample_rate=TINY.sample_rate, workers=1
    )
    assert len(report) == len(alone) == 15  # Table 4's heave rows
    for column in ("paper", "at_scale_1", "lowest", "highest", "force_scale"):
        np.testing.assert_allclose(report[column], alone[column], rtol=1e-9, err_msg=column)
    markdown = (folder / "report.md").read_text()
    for scale in alone["force_scale"]:
        assert (f"| {scale:.3g} |" if np.isfinite(scale) else "| none |") in markdown


def test_sized_scale_and_its_statements_follow_from_the_saved_grids(paper_study):
    """The sized scale is the geometric-mean minimiser of the worst item's RMS g at 0 A over
    the roads (recomputed here with numpy from inverse.nc and table4.nc), the sized grids ran
    with it, and the report's heave statements are the saved grids' changes."""
    import json

    folder, study = paper_study
    inverse = xr.load_dataset(folder / "inverse.nc", engine="h5netcdf")
    table4 = xr.load_dataset(folder / "table4.nc", engine="h5netcdf")
    sized4 = xr.load_dataset(folder / "sized_table4.nc", engine="h5netcdf")
    roads = [str(r) for r in inverse.road.values]
    worst = inverse["rms_g_z"].max("cargo_item").sel(current=0.0)
    paper = table4["rms_g_z"].max("cargo_item").sel(current=0.0, geometry=TINY.geometries[0])
    scores = [
        np.prod([float(worst.sel(road=r, force_scale=s) / paper.sel(road=r)) for r in roads])
        ** (1 / len(roads))
        for s in inverse.force_scale.values
    ]
    chosen = float(inverse.force_scale.values[int(np.argmin(scores))])
    assert study.sized_scale == chosen
    assert json.loads(sized4.attrs["base_scenario"])["damper"]["force_scale"] == chosen
    markdown = (folder / "report.md").read_text()
    geometry = TINY.geometries[0]
    for road in roads:
        heave = sized4["rms_z_p"].sel(road=road, geometry=geometry)
        change = float(heave.sel(current=1.6) / heave.sel(current=0.0)) - 1.0
        assert f"with the damper x {chosen:.3g}" in markdown
        start = f"- {road.capitalize()} road, RMS heave"
        line = next(x for x in markdown.splitlines() if x.startswith(start))
        assert line.endswith(f"{100 * change:+.1f} % with the damper x {chosen:.3g}."), line
    held = sum(1 for c in study.sized_claims if c["geometry"] == geometry and c["holds"])
    assert f"and {held} with the damper x {chosen:.3g}" in markdown
