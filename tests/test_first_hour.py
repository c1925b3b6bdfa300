"""The first hour of a new user: help texts keep their units, titles describe the scenario's
values, every phase of a study shows on the console, presets and modes state units and sources."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from typer.testing import CliRunner

from cargoride.cli import app
from cargoride.cli.run import describe
from cargoride.damper.spencer import CurrentLaw, SpencerDamper, parameter_units
from cargoride.docfields import field_docs
from cargoride.report.sweep_report import _without
from cargoride.scenario import load_scenario
from cargoride.vehicle.assembly import build_model
from cargoride.vehicle.locking import locking
from tests.conftest import dashpot

runner = CliRunner()
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


# The paper report's test study (tests/test_paper_report.py), small enough for a CLI run.
def help_text(*command: str) -> str:
    result = runner.invoke(app, [*command, "--help"], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    return result.output


@pytest.mark.parametrize(
    ("command", "units"),
    [
        (("damper", "design"), ["[Hz]", "[mm]", "[A]"]),
        (("damper", "test"), ["[mm]", "[s]", "[Hz]", "[N]", "[-]", "[A]"]),
        (("damper", "fit"), ["[-]"]),
    ],
)
def test_help_keeps_lowercase_units(command, units):
    text = help_text(*command)
    for unit in units:
        assert unit in text, unit
    assert "amplitude ." not in text and "delay ." not in text


def test_flags_show_no_type_and_defaults_are_stated():
    text = help_text("damper", "test")
    assert "--overwrite <bool>" not in text and "--help <bool>" not in text
    assert "[default: paper-prototype]" in " ".join(text.split())  # however the help wraps
    assert "every core" in help_text("damper", "fit")


def scenario_copy(tmp_path: Path) -> Path:
    """examples/bump.toml copied and changed to 0.6 A and layout C, its name kept."""
    text = (EXAMPLES / "bump.toml").read_text()
    text = text.replace("current = 0.5", "current = 0.6").replace('layout = "A"', 'layout = "C"')
    text = text.replace("duration = 10.0", "duration = 1.0")
    path = tmp_path / "copy.toml"
    path.write_text(text)
    return path


def test_title_describes_the_scenario_values_not_its_name(tmp_path):
    spec = load_scenario(scenario_copy(tmp_path))
    assert spec.name == "paper speed bump, 0.5 A"
    title = describe(spec)
    assert "0.6 A" in title and "layout C" in title and "0.5 A" not in title
    assert "bump 0.15 m high, 1.2 m long at 1.5 m/s" in title


def test_run_prints_the_described_title_and_solver_counts_only_when_verbose(tmp_path):
    path = scenario_copy(tmp_path)
    quiet = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "a"), "--no-plots"],
                          env={"COLUMNS": "200"})  # fmt: skip
    assert quiet.exit_code == 0, quiet.output
    assert "layout C" in quiet.output and "0.6 A" in quiet.output
    assert "RHS calls" not in quiet.output
    verbose = runner.invoke(
        app, ["run", str(path), "-o", str(tmp_path / "b"), "--no-plots", "--verbose"],
        env={"COLUMNS": "200"},
    )  # fmt: skip
    assert verbose.exit_code == 0, verbose.output
    assert "RHS calls" in verbose.output


def test_study_paper_shows_every_phase(tiny_paper_run):
    """The session's tiny ``cargoride study paper`` (conftest), shared with the report tests."""
    result = tiny_paper_run
    phases = ["starting the paper study", "running the", "assembling and saving",
              "comparing with the paper", "writing the report"]  # fmt: skip
    positions = [result.output.index(f"{phase}") for phase in phases]
    assert positions == sorted(positions)
    for phase in ("starting the paper study", "comparing with the paper", "writing the report"):
        assert f"  {phase}" in result.output  # its time as it ends
    assert "the report's time" in result.output


def test_presets_list_full_descriptions_and_road_defaults():
    text = runner.invoke(app, ["presets"], env={"COLUMNS": "250"}).output
    assert "J. Eng. Mech. 123(3), Table 1" in text  # past "Spencer et al."
    assert "height = 0.15 m" in text and "wavelength = 5 m" in text


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("paper-prototype", ["N s/m", "1/m^n", "source:", "(1 - exp("]),
        ("paper", ["truck.tyre_stiffness", "75000", "N/m", "kg"]),
        ("A", ["mass [kg]", "1200"]),
        ("iso8608", ["cycles/m", "m/s", "7 (if no class)"]),
    ],
)
def test_presets_show_every_value_with_unit(name, expected):
    result = runner.invoke(app, ["presets", "show", name], env={"COLUMNS": "250"})
    assert result.exit_code == 0, result.output
    for text in expected:
        assert text in result.output, text


def test_presets_show_unknown_name_is_bad_input():
    result = runner.invoke(app, ["presets", "show", "paper-prototyp"])
    assert result.exit_code == 2 and "paper-prototype" in result.output


def test_field_docs_read_units_of_every_damper_field():
    docs = field_docs(SpencerDamper)
    assert docs["c0"].unit == "N s/m" and docs["gamma"].unit == docs["beta"].unit == "1/m^n"
    assert parameter_units()["alpha"] == "N/m"
    assert CurrentLaw.linear(2.0, 0.5).formula() == "2 + 0.5 I"


def test_equivalent_damping_of_a_dashpot_is_its_coefficient(paper_a):
    """A viscous dashpot c dissipates pi c omega X^2 per cycle (Chopra, Dynamics of Structures,
    ch. 3), so its equivalent damping is c exactly; the ratio is c / (2 sqrt(k m/4))."""
    from dataclasses import replace

    c = 4000.0
    secondary = replace(paper_a.secondary, dampers=(dashpot(c),) * 4)
    model = build_model(replace(paper_a, secondary=secondary))
    result = locking(model, 0.0, 0.5, 0.015)
    assert result.equivalent_damping == pytest.approx(c, rel=2e-3)
    critical = 2.0 * math.sqrt(25_000.0 * model.pallet_mass.mass / 4.0)
    assert result.damping_ratio == pytest.approx(c / critical, rel=2e-3)
    assert result.limit == ("locked" if c / critical >= 1 else "neither")


def test_modes_state_units_the_unloaded_corner_and_the_limit():
    result = runner.invoke(app, ["modes", str(EXAMPLES / "bump.toml")], env={"COLUMNS": "250"})
    assert result.exit_code == 0, result.output
    assert "mm" in result.output and "secondary_fr carries no static load" in result.output
    assert "'dampers locked' describes the real system" in result.output


def test_fitted_damper_file_states_units(tmp_path):
    from cargoride.damper.io import load_damper, save_damper
    from cargoride.presets.paper_damper import paper_prototype_damper

    damper = paper_prototype_damper()
    text = save_damper(damper, tmp_path / "d.toml").read_text()
    assert "# 3.228e+04 + 1.608e+04 I [N s/m]" in text and "stroke = 0.15  # [m]" in text
    assert load_damper(tmp_path / "d.toml") == damper


def test_sweep_base_scenario_leaves_the_swept_fields_out():
    base = {"current": 0.5, "road": {"type": "bump", "height": 0.15}, "duration": 10.0}
    assert _without(base, ["current", "road.height"]) == {
        "road": {"type": "bump"},
        "duration": 10.0,
    }
    assert base["current"] == 0.5  # the original is left as it was


def test_cache_is_cold_until_the_integrator_is_cached(tmp_path, monkeypatch):
    from cargoride.compiled_cache import cache_is_cold
    from tests.test_compiled_cache import fake_cache, make_package

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    package = tmp_path / "pkg"
    cache = make_package(package)
    assert cache_is_cold(package)
    (cache / "kernel.rhs-1.py311.nbi").write_bytes(b"compiled")  # not the integrator
    assert cache_is_cold(package)
    fake_cache(cache)  # dopri5.step's index
    assert not cache_is_cold(package)
