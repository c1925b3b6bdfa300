"""The dashboard's designs without a browser: controls -> scenario dict -> TOML -> scenario."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from cargoride.batch import simulate_batch
from cargoride.dashboard.design import (
    DEFAULT_SCENARIO,
    FRAGILITY,
    apply,
    evaluate,
    get_value,
    monte_carlo,
    read_design,
)
from cargoride.errors import InputError
from cargoride.item_metrics import CargoOptions
from cargoride.presets.paper import LAYOUTS, paper_configuration
from cargoride.road import BumpRoad, ISO8608Road
from cargoride.scenario import load_scenario, scenario_toml
from cargoride.simulation import simulate

EXAMPLES = Path(__file__).parents[1] / "examples"


def test_default_design_is_the_paper_bump():
    """The start values are the paper's speed bump (paper §4.1.1: 0.15 m, 1.2 m, 1.5 m/s)."""
    assert get_value(DEFAULT_SCENARIO, "road.speed") == 1.5
    assert get_value(DEFAULT_SCENARIO, "road.height") == 0.15
    assert get_value(DEFAULT_SCENARIO, "control.law") == "constant"
    assert get_value(DEFAULT_SCENARIO, "vehicle.secondary.spring_stiffness") == 25_000.0
    assert get_value(DEFAULT_SCENARIO, FRAGILITY) is None


def test_evaluation_is_simulate_on_the_same_scenario():
    """The dashboard's numbers are simulate()'s: the same road, layout and current, built
    here from the library's own classes."""
    data = apply(DEFAULT_SCENARIO, {"road.speed": 2.0, "current": 1.0, "duration": 4.0})
    evaluation = evaluate(data, "<test>", ".")
    direct = simulate(
        paper_configuration("A", "paper-table3"),
        BumpRoad(height=0.15, length=1.2, speed=2.0),
        1.0,
        duration=4.0,
    )
    options = CargoOptions(profile="astm_d4169_truck_level_1")
    expected = direct.cargo_metrics(options)
    np.testing.assert_array_equal(evaluation.cargo["peak_g"], expected["peak_g"])
    np.testing.assert_array_equal(evaluation.cargo["profile_margin"], expected["profile_margin"])
    margins = evaluation.margins()
    worst = expected["profile_margin"].sel(cargo_item="m5").min()
    assert margins["m5"] == pytest.approx(float(worst))


def test_road_type_keeps_only_its_keys_and_class_excludes_k():
    data = apply(DEFAULT_SCENARIO, {"road.type": "iso8608", "road.class": "C", "road.seed": 3})
    assert data["road"] == {"type": "iso8608", "class": "C", "seed": 3}
    assert load_scenario_dict(data).road_model() == ISO8608Road(road_class="C", k=None, seed=3)


def test_fragility_reaches_every_item_and_the_verdict():
    data = apply(DEFAULT_SCENARIO, {FRAGILITY: 0.3, "duration": 4.0})
    assert [item["name"] for item in data["vehicle"]["cargo"]] == [c.name for c in LAYOUTS["A"]]
    cargo = evaluate(data, "<test>", ".").cargo
    peak = cargo["peak_g"].sel(axis="z").values
    assert list(cargo["fragility_verdict"].sel(axis="z").values) == [
        "exceeded" if p > 0.3 else "within" for p in peak
    ]


def test_toml_export_loads_back(tmp_path):
    data = apply(
        DEFAULT_SCENARIO,
        {
            "control.law": "skyhook",
            "road.speed": 3.0,
            "vehicle.secondary.spring_stiffness": 3e4,
            "damper.force_scale": 0.1,
        },
    )
    path = tmp_path / "exported.toml"
    path.write_text(scenario_toml(data, "."))
    scenario = load_scenario(path)
    assert scenario.control_law().law == "skyhook"
    assert scenario.road_model() == BumpRoad(height=0.15, length=1.2, speed=3.0)
    assert scenario.configuration().secondary.spring_stiffness == (3e4,) * 4
    assert scenario.damper.force_scale == 0.1


def test_bad_value_is_the_scenario_readers_error():
    data = apply(DEFAULT_SCENARIO, {"road.speed": -1.0})
    with pytest.raises(InputError) as caught:
        evaluate(data, "<test>", ".")
    assert caught.value.field == "road.speed"


def test_read_design_refuses_a_bad_file(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[road]\ntype = "bump"\nspeeed = 1.0\n')
    with pytest.raises(InputError, match="did you mean 'speed'"):
        read_design(path)
    data, source, _ = read_design(EXAMPLES / "bump.toml")
    assert source.endswith("bump.toml") and data["current"] == 0.5


def test_monte_carlo_is_simulate_batch_per_seed_and_cancels():
    data = apply(DEFAULT_SCENARIO, {"road.type": "iso8608", "duration": 2.0})
    scenario = load_scenario_dict(data)
    seen = []
    metrics = monte_carlo(scenario, range(6), progress=lambda d, t: seen.append((d, t)), chunk=4)
    assert seen == [(4, 6), (6, 6)]
    road = scenario.road_model()
    direct = simulate_batch(
        scenario.configuration(), [dataclasses.replace(road, seed=s) for s in range(6)], 0.5,
        duration=2.0, channels="metrics", workers=1,
    )  # fmt: skip
    np.testing.assert_array_equal(metrics["rms_z_p"].values, direct.data["rms_z_p"].values)
    assert monte_carlo(scenario, range(6), cancelled=lambda: True) is None
    with pytest.raises(InputError, match="iso8608"):
        monte_carlo(load_scenario_dict(DEFAULT_SCENARIO), range(2))


def load_scenario_dict(data):
    from cargoride.scenario import scenario_from_dict

    return scenario_from_dict(dict(data))


def test_command_refuses_a_missing_file_before_serving(tmp_path):
    """``cargoride dashboard`` checks its scenario file first: exit 2 and the reader's message."""
    from typer.testing import CliRunner

    from cargoride.cli import app

    missing = tmp_path / "missing.toml"
    done = CliRunner().invoke(app, ["dashboard", str(missing), "--no-browser", "--port", "0"])
    assert done.exit_code == 2
    assert f"scenario file = '{missing}' is not allowed: an existing TOML file" in done.output


def test_a_port_in_use_is_bad_input_naming_the_port():
    """``cargoride dashboard --port N`` on a port another program holds: exit 2 and a message
    naming the option and the way out, not a bare "Address already in use"."""
    import socket
    import subprocess
    import sys

    with socket.socket() as holder:
        holder.bind(("127.0.0.1", 0))
        holder.listen()
        port = holder.getsockname()[1]
        command = ["dashboard", "--no-browser", "--port", str(port)]
        done = subprocess.run(
            [sys.executable, "-m", "cargoride.cli", *command],
            capture_output=True, text=True, timeout=300,
        )  # fmt: skip
    assert done.returncode == 2, done.stderr
    assert f"--port = {port} is not allowed: a free local port" in done.stderr
    assert "Traceback" not in done.stderr


# Panel 1.9 announces renames for 2.0 (``name`` -> ``label``, ``button_type`` -> ``color``); the
# page keeps the names Panel 1.4 knows.
@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_psd_title_says_when_the_profile_has_no_curve_for_the_axis():
    """ASTM D4169 truck profiles are vertical only (ASTM D4169-09, schedule E): on the x axis
    the page must say that the profile has no curve there instead of a legend without a
    line."""
    import time

    from cargoride.dashboard.app import Dashboard

    page = Dashboard({}, "<dashboard>", ".")
    assert page.plots["psd"].title.text.endswith("(no test profile chosen)")
    page.controls["cargo.profile"].value = "astm_d4169_truck_level_1"
    for _ in range(200):
        if page.last is not None and page.last.profile is not None:
            break
        time.sleep(0.05)
    page.render()
    assert page.plots["psd"].title.text == "item PSD [g^2/Hz] and test profile"
    assert len(page.profile_source.data["x"]) > 0
    page.axis.value = "x"
    assert page.plots["psd"].title.text.endswith("the profile has no longitudinal axis")
    assert len(page.profile_source.data["x"]) == 0


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_every_control_is_on_the_page():
    """Each control (the damper force scale was once built but left off the sidebar) is in
    the page's layout."""
    from cargoride.dashboard.app import Dashboard

    page = Dashboard({}, "<dashboard>", ".")
    layout = page._layout()
    on_page = {id(o) for o in layout.select()}
    missing = [key for key, widget in page.controls.items() if id(widget) not in on_page]
    assert not missing


def test_design_search_finds_what_direct_runs_confirm_and_cancels():
    """The page's design search: its best value is the worst item's vertical RMS acceleration
    (mean + 1 std over 4 ISO 8608 seeds) of the best design run directly; a design it calls
    better than the page's is better in those direct runs; cancelling before the first
    generation keeps nothing."""
    from cargoride.dashboard.design import SEARCH_SEEDS, design_search

    data = apply(
        read_design(None)[0],
        {"road.type": "iso8608", "road.k": 7.0, "road.speed": 12.0, "duration": 2.0},
    )
    out = design_search(data, "<page>", ".", generations=2, population=6)
    assert out.generations == 2 and not out.cancelled and out.best is not None
    assert out.objective == "worst_item_rms_g_z+1std"

    def direct(scale: float, rate: float) -> float:
        base = paper_configuration("A")
        config = base.with_damper_force_scale(scale)
        config = config.with_(secondary=config.secondary.with_(spring_stiffness=(rate,) * 4))
        roads = [ISO8608Road(k=7.0, speed=12.0, seed=s) for s in range(SEARCH_SEEDS)]
        batch = simulate_batch(
            config, roads, 0.5, duration=2.0, sample_rate=1000.0, channels="metrics", workers=1
        )
        worst = batch.data["rms_g_z"].max("cargo_item").values
        return float(worst.mean() + worst.std())

    best = direct(out.best["damper.force_scale"], out.best["vehicle.secondary.spring_stiffness"])
    assert out.best_value == pytest.approx(best, rel=1e-9)
    assert out.start_value == pytest.approx(direct(1.0, 25_000.0), rel=1e-9)
    assert out.best_value <= out.start_value
    stopped = design_search(
        data, "<page>", ".", generations=2, population=6, cancelled=lambda: True
    )
    assert stopped.cancelled and stopped.generations == 0 and stopped.best is None


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_page_design_search_runs_in_the_background_and_applies_the_best():
    """The page's search runs in a thread, shows its best next to the page's design, and
    "apply the best" sets the force scale and spring rate controls to it."""
    import time

    from cargoride.dashboard.app import Dashboard

    page = Dashboard({}, "<dashboard>", ".")
    page.controls["duration"].value = 2.0
    for _ in range(400):
        if page.last is not None and page.last.data.get("duration") == 2.0:
            break
        time.sleep(0.05)
    page.ds_generations.value = 2
    page.start_search()
    assert page.ds.worker is not None
    page.ds.worker.join(timeout=300)
    assert "generation(s)" in page.ds.result.object
    best = page._ds_best
    assert best is not None and set(best) == {
        "damper.force_scale",
        "vehicle.secondary.spring_stiffness",
    }
    page.apply_best()
    for key, value in best.items():
        assert page.controls[key].value == pytest.approx(value, rel=1e-3)


def test_the_dashboard_prints_one_address():
    """Before: Panel's "Launching server at http://127.0.0.1:PORT" and then the CLI's
    "cargoride dashboard at http://localhost:PORT/" (``pn.serve`` took ``print=False`` as a
    server option; its switch is ``verbose``)."""
    pytest.importorskip("panel")
    from cargoride.dashboard.serve import launch

    printed: list[str] = []
    process, address = launch(printed=printed)
    process.terminate()
    process.wait(timeout=60)
    assert process.stdout is not None
    process.stdout.close()
    assert [line for line in printed if "http" in line] == [
        f"cargoride dashboard at {address} (Ctrl-C stops it)\n"
    ]
