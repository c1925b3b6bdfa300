"""``cargoride design optimise``: outputs, a resumed run equal to an uninterrupted one, errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from typer.testing import CliRunner

from cargoride.cli import app
from cargoride.design.engine import DesignResult
from cargoride.design.search import active_constraints, recommend
from cargoride.design.space import Continuous, DesignSpace

runner = CliRunner()

DESIGN = """
name = "cli design"
generations = {generations}
population = 4
seed = 3
[base]
duration = 0.5
sample_rate = 200.0
[variables]
spring_stiffness = {{ low = 20000.0, high = 60000.0 }}
force_scale = {{ low = 0.05, high = 1.0 }}
[[roads]]
name = "iso"
type = "iso8608"
seeds = 2
[[roads]]
type = "bump"
height = 0.05
[[objectives]]
metric = "worst_item_rms_acc"
roads = "iso"
[[objectives]]
metric = "worst_item_peak_acc"
roads = "bump"
[constraints]
stroke_limit = 0.05
static_sag = 0.2
"""


def design_file(tmp_path: Path, generations: int = 2) -> Path:
    path = tmp_path / "design.toml"
    path.write_text(DESIGN.format(generations=generations))
    return path


def test_optimise_writes_front_report_and_resumes(tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(
        app, ["design", "optimise", str(design_file(tmp_path, 3)), "-o", str(out)]
    )
    assert result.exit_code == 0, result.output
    for name in (
        "designs.nc",
        "designs.csv",
        "front.csv",
        "comparison.csv",
        "report.md",
        "figures/front.png",
        "checkpoint.npz",
    ):
        assert (out / name).is_file(), name
    comparison = pd.read_csv(out / "comparison.csv", index_col=0)
    assert list(comparison.index) == ["recommended", "paper 0 A", "paper 1.6 A"]
    # the paper's 3 kN damper locks the 2621 kg pallet even at 0 A (the paper study's finding)
    assert comparison.loc["paper 0 A", "limit at 0 A"] == "locked"
    assert "locks the pallet" in (out / "report.md").read_text()
    # the objectives' units in the text and the comparison's header (g and m/s^2 side by side)
    assert "| worst_item_rms_acc:iso [m/s^2] |" in (out / "report.md").read_text()
    # an infeasible row names the limits it breaks, with its value, from the comparison table
    for label in comparison.index[~comparison["feasible"].astype(bool)]:
        assert f"{label} breaks " in (out / "report.md").read_text()
    assert (
        "Active constraint" in (out / "report.md").read_text()
        or "No constraint" in (out / "report.md").read_text()
    )
    whole = xr.load_dataset(out / "designs.nc", engine="h5netcdf")
    _recommended_runs_as_the_search_ran_it(out, tmp_path)
    # two generations, then resumed to three: the same designs as the uninterrupted run
    part = tmp_path / "part"
    first = runner.invoke(
        app, ["design", "optimise", str(design_file(tmp_path, 2)), "-o", str(part)]
    )
    assert first.exit_code == 0, first.output
    resumed = runner.invoke(
        app, ["design", "optimise", str(design_file(tmp_path, 3)), "-o", str(part), "--resume"]
    )
    assert resumed.exit_code == 0, resumed.output
    assert "2 of 3 generations came from the checkpoint, 1 ran" in resumed.output
    again = xr.load_dataset(part / "designs.nc", engine="h5netcdf")
    for name in ("spring_stiffness", "force_scale", "objective_0", "objective_1", "on_front"):
        np.testing.assert_array_equal(whole[name].values, again[name].values)


def test_resume_without_a_checkpoint_says_it_starts_afresh(tmp_path):
    """--resume into a folder with no checkpoint (a new one, or a mistyped name) says so at
    the start, so that a user who meant another folder can stop before the search runs."""
    out = tmp_path / "new"
    result = runner.invoke(
        app, ["design", "optimise", str(design_file(tmp_path, 1)), "-o", str(out), "--resume"]
    )
    assert result.exit_code == 0, result.output
    assert "no checkpoint (checkpoint.npz) in" in " ".join(result.output.split())
    assert "the search starts at generation 1" in " ".join(result.output.split())
    assert "0 of 1 generation came from the checkpoint, 1 ran" in result.output
    assert (out / "checkpoint.npz").is_file()


def test_bad_design_file_exit_code_two(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(DESIGN.format(generations=2).replace("force_scale", "force_scal"))
    result = runner.invoke(app, ["design", "optimise", str(path), "-o", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert "force_scal" in result.output and "Traceback" not in result.output
    assert not (tmp_path / "o").exists()


def test_recommended_and_active_constraint():
    """f1 = x^2 and f2 = (1 - x)^2 trade along x: scaled to 0 .. 1 over the front
    {0, 0.25, 0.5, 0.75}, x = 0.5 is nearest the ideal point (distance 0.487 against 0.545
    for x = 0.25 and 1 for x = 0 and 0.75). With both objectives falling
    in x (f = (x - 1)^2, (x - 1.2)^2) and x <= 0.5, the best feasible design sits on the
    limit and the infeasible x = 0.75 beats it in both: the limit is active; x <= 2 is not."""
    space = DesignSpace((Continuous("x", 0.0, 1.0),))
    X = np.array([[0.0], [0.25], [0.5], [0.75]])
    x = X[:, 0]

    def result(F, G, front):
        return DesignResult(
            space, ("f1", "f2"), ("x",), X, F, G, np.ones(4, int), np.array(front), np.ones(2)
        )

    trade = result(np.column_stack([x**2, (1 - x) ** 2]), X - 1.0, [0, 1, 2, 3])
    assert recommend(trade) == 2
    falling = np.column_stack([(x - 1) ** 2, (x - 1.2) ** 2])
    assert active_constraints(result(falling, X - 0.5, [2]), 2, [0.5]) == ["x"]
    assert active_constraints(result(falling, X - 2.0, [3]), 3, [2.0]) == []


def test_screen_writes_sobol_table(tmp_path):
    out = tmp_path / "screen"
    command = ["design", "screen", str(design_file(tmp_path)), "-o", str(out), "--samples", "2"]
    result = runner.invoke(app, command)
    assert result.exit_code == 0, result.output
    table = pd.read_csv(out / "sobol.csv")
    assert set(table["variable"]) == {"spring_stiffness", "force_scale"}
    assert {"S1", "ST", "S1_conf", "ST_conf"} <= set(table.columns)
    assert "static_sag" in set(table["output"])
    # 2 samples cannot screen: the warning gives SALib's own widest interval from sobol.csv
    widest = table.loc[table[["S1_conf", "ST_conf"]].max(axis=1).idxmax()]
    text = " ".join(result.output.split())
    assert "Sobol indices have a 95 % interval wider than +-0.1" in text
    assert f"+- {max(widest['S1_conf'], widest['ST_conf']):.2f}" in text
    bad = runner.invoke(app, [*command[:-1], "3", "--overwrite"])
    assert bad.exit_code == 2 and "power of 2" in bad.output


@pytest.mark.slow
def test_optimise_on_dask_writes_the_same_front(tmp_path, dask_scheduler):
    """``--scheduler`` (the session's cluster of two workers, conftest; ``--dask`` starts the
    same through the same executor) runs every generation in chunks on the cluster, and
    writes its files while the client exists (xarray would take a cluster lock for them):
    the designs are those of the run without it, to the last digit."""
    path = design_file(tmp_path, 2)
    here, dask = tmp_path / "here", tmp_path / "dask"
    plain = runner.invoke(app, ["design", "optimise", str(path), "-o", str(here), "--workers", "1"])
    assert plain.exit_code == 0, plain.output
    args = ["design", "optimise", str(path), "-o", str(dask), "--scheduler", dask_scheduler]
    on_dask = runner.invoke(app, args)
    assert on_dask.exit_code == 0, on_dask.output
    assert (here / "designs.csv").read_bytes() == (dask / "designs.csv").read_bytes()
    assert (dask / "designs.nc").is_file() and (dask / "report.md").is_file()


def _recommended_runs_as_the_search_ran_it(out: Path, tmp_path: Path) -> None:
    """recommended.toml is a scenario `cargoride run` simulates: on the search's first road
    (the ISO road, seed 0) its metrics are the recommended design's in designs.nc, which the
    search computed in a metrics-only batch (the same run to rounding)."""
    from cargoride.design.truck import load_design
    from cargoride.scenario import load_scenario

    path = out / "recommended.toml"
    assert "`cargoride run recommended.toml -o OUT/`" in (out / "report.md").read_text()
    result = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "run"), "--no-plots"])
    assert result.exit_code == 0, result.output
    scenario = load_scenario(path)
    assert scenario.road.type == "iso8608" and scenario.road.seed == 0  # type: ignore[union-attr]
    comparison = pd.read_csv(out / "comparison.csv", index_col=0)
    design = json.loads(comparison.loc["recommended", "variables"])
    assert scenario.damper.force_scale == pytest.approx(design["force_scale"], rel=1e-15)
    assert scenario.configuration().secondary.spring_stiffness == (design["spring_stiffness"],) * 4
    problem = load_design(tmp_path / "design.toml")
    (evaluation,) = problem.evaluate([design], workers=1)
    ran = scenario.run().metrics()
    heave = evaluation.values["rms_pallet_heave"][0]
    assert float(ran["rms_z_p"]) == pytest.approx(heave, rel=1e-9)
    assert float(ran["peak_damper_stroke"].max()) == pytest.approx(
        evaluation.values["peak_damper_stroke"][0], rel=1e-9
    )
    assert float(ran["rms_acc"].max()) == pytest.approx(
        evaluation.values["worst_item_rms_acc"][0], rel=1e-9
    )
    # and the objective the search stored for it is the same runs' mean over the ISO seeds
    front = pd.read_csv(out / "front.csv", index_col=0)
    same = (front["spring_stiffness"] == design["spring_stiffness"]) & (
        front["force_scale"] == design["force_scale"]
    )
    assert same.sum() == 1
    assert float(front.loc[same, "worst_item_rms_acc:iso"].iloc[0]) == pytest.approx(
        float(np.mean(evaluation.values["worst_item_rms_acc"][:2])), rel=1e-12
    )


def test_the_progress_line_fits_80_columns_and_says_what_it_shows():
    """The optimise progress line (text, bar, generations, time) at 80 columns: the text is
    not cut by the table (it used to be: every objective's name and value), three objectives
    with units fit, and a fourth is ellipsised by the text itself."""
    import io

    from rich.console import Console

    from cargoride.cli import design

    best = {"worst_item_rms_g_z:iso+1std": 0.0123456, "worst_item_peak_acc:bump": 12.3456,
            "worst_item_rms_acc": float("nan")}  # fmt: skip
    units = ["g", "m/s^2", "m/s^2"]
    text = design.best_so_far(best, units)
    assert text == "best each: 0.0123 g | 12.3 m/s^2 | - m/s^2"
    longer = design.best_so_far({**best, "peak_g": 1.5}, [*units, "g"])
    assert len(longer) == design.DESCRIPTION_WIDTH and longer.endswith("…")
    bar, screen = design.progress_bar(), Console(width=80, file=io.StringIO(), record=True)
    for description in (text, longer):
        task = bar.add_task(description, total=120, completed=117)
        screen.print(bar.make_tasks_table([t for t in bar.tasks if t.id == task]))
    lines = screen.export_text().splitlines()
    assert len(lines) == 2 and all(len(line) <= 80 for line in lines), lines
    assert lines[0].startswith(text) and "117/120" in lines[0]
    assert lines[1].startswith(longer)


def test_optimise_says_what_its_progress_bar_shows(tmp_path):
    out = tmp_path / "out"
    args = ["design", "optimise", str(design_file(tmp_path, 1)), "-o", str(out)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "the best feasible value of each objective so far" in result.output
    assert "worst_item_rms_acc:iso [m/s^2]" in result.output
