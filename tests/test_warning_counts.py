"""Warnings counted per case in sweeps and the paper report (issue 12): a study whose cases
warned said "Every case succeeded." and nothing of the warnings."""

from __future__ import annotations

from cargoride.presets.paper import paper_configuration
from cargoride.simulation import count_warnings, simulation_warnings
from cargoride.vehicle.assembly import build_model


def test_cases_are_counted_per_kind_with_the_first_lift_off_time():
    model = build_model(paper_configuration("A"))
    quiet = simulation_warnings(model, [0.0] * 4, [None] * 4, {"phi_p": 0.01})
    lifted = simulation_warnings(model, [0.0] * 4, [None, 0.75, None, 0.5], {"phi_p": 0.01})
    later = simulation_warnings(model, [0.0] * 4, [1.25, None, None, None], {"phi_p": 0.2})
    stroke = simulation_warnings(model, [1.0, 0.0, 0.0, 0.0], [None] * 4)
    cases = [quiet, lifted, later, stroke, quiet]
    assert quiet == []
    assert count_warnings(cases) == [
        "2 of 5 cases: a wheel leaves the road (first at t = 0.5 s)",
        "1 of 5 cases: a damper's stroke exceeds its limit",
        "1 of 5 cases: the pallet angle is beyond the small-angle model",
    ]
    # a study Dataset holds each case's warnings joined with "; "
    assert count_warnings(["; ".join(c) for c in cases]) == count_warnings(cases)
    assert count_warnings([quiet, quiet]) == []


SWEEP = """\
name = "warn"
[base]
duration = 1.5
sample_rate = 200.0
road = { type = "bump" }
[[axis]]
name = "height"
field = "road.height"
values = [0.02, 0.3]
units = "m"
"""


def test_sweep_report_and_command_count_the_cases_that_warned(tmp_path):
    """A 0.3 m bump rolls the pallet past 0.1 rad (a 0.02 m bump does not): 1 of 2 cases."""
    from typer.testing import CliRunner

    from cargoride.cli import app

    (tmp_path / "w.toml").write_text(SWEEP)
    arguments = ["study", "sweep", str(tmp_path / "w.toml"), "-o", str(tmp_path / "out")]
    result = CliRunner().invoke(app, [*arguments, "--serial", "--no-progress"])
    assert result.exit_code == 0, result.output
    line = "1 of 2 cases: the pallet angle is beyond the small-angle model"
    assert line in " ".join(result.output.split())
    report = (tmp_path / "out" / "report.md").read_text()
    assert line in report and "Every case reached its end time." in report
    assert "Every case succeeded" not in report


def test_report_warnings_paragraph_counts_each_grid_and_split_value():
    """The one paragraph the paper and control reports share: per grid, and per value of a
    split dimension in the grids that have it (a grid without it is counted whole)."""
    import numpy as np
    import xarray as xr

    from cargoride.report.document import warnings_paragraph

    lift = "a wheel leaves the road (first at t = 0.5 s)"
    grid = xr.Dataset(
        {"warnings": (("force_scale", "road"), np.array([[lift, ""], ["", ""]], dtype=object))},
        coords={"force_scale": [1.0, 0.1], "road": ["bump", "random"]},
    )
    flat = xr.Dataset({"warnings": ("case", np.array(["", lift, lift], dtype=object))})
    text = warnings_paragraph({"roads": grid, "seeds": flat}, "force_scale", "force scale")
    assert "roads, force scale 1: 1 of 2 cases: a wheel leaves the road" in text
    assert "force scale 0.1" not in text
    assert "seeds: 2 of 3 cases: a wheel leaves the road" in text
    assert warnings_paragraph({"seeds": flat.isel(case=[0])}) == "No case gave a warning."
