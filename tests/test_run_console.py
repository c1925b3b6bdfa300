"""``cargoride run`` on the console of a new user (an 80-column terminal).

Each failed before its fix: the scenario's description was the summary table's title and
wrapped into it, centred, on 80 columns; ``cargo_lights.png`` showed only "n/a" without a
fragility or a profile and said nowhere how to set them; the files written after the
integration (minutes for a long run: the rainflow counts of the FDS) showed no progress.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from rich.console import Console
from typer.testing import CliRunner

import cargoride.cli.run as run_module
from cargoride.cli import app
from cargoride.cli.run import describe, write_outputs
from cargoride.report.cargo_figures import FRAGILITY_HINT, PROFILE_HINT, plot_traffic_light
from cargoride.scenario import load_scenario, scenario_from_dict

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SHORT = (EXAMPLES / "bump.toml").read_text().replace("duration = 10.0", "duration = 0.5")
ITEMS = """
[[vehicle.cargo]]
name = "box"
mass = 20.0
fragility = 40.0
"""


@pytest.fixture(scope="module")
def short_run():  # type: ignore[no-untyped-def]
    spec = scenario_from_dict({"duration": 0.5, "sample_rate": 500.0})
    return spec, spec.run()


def test_the_header_is_a_paragraph_of_its_own_on_80_columns(tmp_path, monkeypatch):
    path = tmp_path / "bump.toml"
    path.write_text(SHORT)
    monkeypatch.setattr(run_module, "console", Console(markup=False, emoji=False, width=80))
    result = CliRunner().invoke(app, ["run", str(path), "-o", str(tmp_path / "o"), "--no-plots"])
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    top = next(i for i, line in enumerate(lines) if line.startswith("┏"))
    assert lines[top - 1].strip() == "metrics"  # before: "  layout A; paper-prototype ..."
    header = " ".join(line.strip() for line in lines[: top - 1])
    description = describe(load_scenario(path))
    assert f"scenario: paper speed bump, 0.5 A {description} damper control: constant" in header
    assert all(len(line) <= 80 for line in lines[:top])


def test_the_console_says_how_to_set_a_fragility_and_a_profile(tmp_path):
    path = tmp_path / "bump.toml"
    path.write_text(SHORT)
    bare = CliRunner().invoke(app, ["run", str(path), "-o", str(tmp_path / "a"), "--no-plots"])
    assert bare.exit_code == 0, bare.output
    assert FRAGILITY_HINT in bare.output and PROFILE_HINT in bare.output
    items = SHORT.replace('geometry = "paper-table3"', "")
    items = items.replace('layout = "A"', 'geometry = "layout"')
    path.write_text(items + '\n[cargo]\nprofile = "astm_d4169_truck_level_2"\n' + ITEMS)
    given = CliRunner().invoke(app, ["run", str(path), "-o", str(tmp_path / "b"), "--no-plots"])
    assert given.exit_code == 0, given.output
    assert FRAGILITY_HINT not in given.output and PROFILE_HINT not in given.output


def _texts(figure) -> str:  # type: ignore[no-untyped-def]
    return " ".join(" ".join(t.get_text().split()) for ax in figure.axes for t in
                    [ax.xaxis.label, *ax.texts])  # fmt: skip


def test_the_traffic_light_figure_names_the_keys_to_set(short_run):
    spec, result = short_run
    bare = _texts(plot_traffic_light(result.cargo_metrics(spec.cargo_options())))
    assert "[[vehicle.cargo]]" in bare and "fragility = 40.0" in bare
    assert '[cargo] profile = "astm_d4169_truck_level_2"' in bare
    assert bare.count("n/a") == 18  # 3 items x 3 axes x 2 panels: nothing to compare


def test_each_step_after_the_integration_is_announced(short_run, tmp_path):
    spec, result = short_run
    steps: list[str] = []
    metrics, cargo = write_outputs(spec, result, tmp_path, True, steps.append)
    assert steps == [
        "metrics, summary.csv",
        "cargo metrics (PSD, SRS), cargo.csv",
        "plotting time_history.png",
        "plotting psd.png",
        "computing the SRS, plotting srs.png",
        "computing the fatigue damage spectrum (rainflow), plotting fds.png",
        "plotting cargo_lights.png",
    ]
    names = {"results.nc", "summary.csv", "cargo.csv", "time_history.png", "psd.png", "srs.png",
             "fds.png", "cargo_lights.png"}  # fmt: skip
    assert names <= {p.name for p in tmp_path.iterdir()}
    assert cargo is not None and "peak_z_p" in metrics


def test_a_band_above_half_the_sample_rate_is_named(tmp_path):
    """At 200 samples/s the PSD ends at the Nyquist frequency, 100 Hz (Shannon): a 1-200 Hz
    Grms covers 1-100 Hz only, and the run says so with the sample rate that would cover it;
    at 1 kHz it says nothing."""
    from cargoride.item_metrics import band_warning

    assert band_warning((1.0, 200.0), 1000.0) is None
    assert band_warning((1.0, 200.0), 400.0) is None
    path = tmp_path / "bump.toml"
    path.write_text(SHORT.replace("sample_rate = 1000.0", "sample_rate = 200.0"))
    result = CliRunner().invoke(app, ["run", str(path), "-o", str(tmp_path / "o"), "--no-plots"])
    assert result.exit_code == 0, result.output
    flat = " ".join(result.output.split())
    assert "the Grms band 1-200 Hz reaches above half the sample rate (100 Hz)" in flat
    assert "give sample_rate >= 400 Hz" in flat
