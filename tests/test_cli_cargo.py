"""``cargoride run``'s per-item cargo table (in g), its CSV and the cargo figures."""

from __future__ import annotations

import csv
from pathlib import Path

from typer.testing import CliRunner

from cargoride.cli import app, common
from cargoride.results import load_result

runner = CliRunner()
SCENARIO = """name = "cargo cli"
duration = 2.0
sample_rate = 500.0
current = 0.5
[vehicle]
cargo = [{name = "tv", mass = 300.0, height = 0.8, fragility = 0.05},
         {name = "crate", mass = 500.0, x = 1.0, height = 1.2}]
[road]
type = "bump"
[cargo]
profile = "mil_std_810h_common_carrier"
"""


def test_run_prints_and_writes_the_cargo_table_in_g(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setattr(common.console, "width", 200)  # headings on one line each
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO, encoding="utf-8")
    out = tmp_path / "out"
    result = runner.invoke(app, ["run", str(path), "-o", str(out)])
    assert result.exit_code == 0, result.output
    for heading in (
        "peak [g]",
        "Grms [g]",
        "SRS peak [g]",
        "fragility",
        "worst profile margin [dB]",
    ):
        assert heading in result.output
    with (out / "cargo.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert [(r["item"], r["axis"]) for r in rows] == [
        (item, axis) for item in ("tv", "crate") for axis in "xyz"
    ]
    # The CSV holds the Result's own cargo metrics (6 significant digits).
    cargo = load_result(out / "results.nc").cargo_metrics()
    for row in rows:
        expected = float(cargo["peak_g"].sel(cargo_item=row["item"], axis=row["axis"]))
        assert float(row["peak_g [g]"]) == float(f"{expected:.6g}")
    tv = {r["axis"]: r for r in rows if r["item"] == "tv"}
    verdict = "exceeded" if float(tv["z"]["peak_g [g]"]) > 0.05 else "within"
    assert tv["z"]["fragility_verdict"] == verdict
    assert all(r["fragility_verdict"] == "" for r in rows if r["item"] == "crate")
    figures = {"psd.png", "srs.png", "fds.png", "cargo_lights.png", "time_history.png"}
    assert figures <= {p.name for p in out.iterdir()}
    assert not (out / "spectrum.png").exists()  # the PSD figure replaced the amplitude spectrum


def test_bad_cargo_table_exit_code_two(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO.replace("mil_std_810h_common_carrier", "mil_std_810"), "utf-8")
    result = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert "profile" in result.output and "Traceback" not in result.output
    assert not (tmp_path / "o").exists()  # refused before any output


def test_traffic_light_thresholds() -> None:
    # red below zero margin, amber below the "close" margin, green above, grey for NaN
    from cargoride.report.cargo_figures import CLOSE_PROFILE_DB, traffic_light

    assert traffic_light(-0.01, 0.2) == "exceeded"
    assert traffic_light(0.1, 0.2) == "close"
    assert traffic_light(0.3, 0.2) == "within"
    assert traffic_light(float("nan"), 0.2) == "none"
    assert traffic_light(2.9, CLOSE_PROFILE_DB) == "close"  # under 3 dB: within a factor 2
