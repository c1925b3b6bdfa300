"""End to end: ``cargoride dashboard`` in a real headless Chromium driven by Playwright.

One server (a ``cargoride dashboard`` process) and one page serve the whole module; each test
sets the controls it needs. The numbers the page shows are compared with ``simulate()`` on the
same scenario built from the library's own classes, and the page's error message with the one
``cargoride run`` prints for a file holding the same value. Playwright cannot download its own
browser here: Debian's ``chromium`` is launched through ``executable_path``.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("panel", reason="the dashboard extra (panel) is not installed")
pytest.importorskip("playwright", reason="playwright is not installed (the test extra)")

from playwright.sync_api import expect  # noqa: E402

from cargoride.batch import simulate_batch  # noqa: E402
from cargoride.dashboard.design import DEFAULT_SCENARIO  # noqa: E402
from cargoride.dashboard.serve import launch  # noqa: E402
from cargoride.errors import InputError  # noqa: E402
from cargoride.item_metrics import CargoOptions  # noqa: E402
from cargoride.presets.paper import paper_configuration  # noqa: E402
from cargoride.road import BumpRoad, ISO8608Road  # noqa: E402
from cargoride.scenario import (
    load_scenario,  # noqa: E402
    scenario_toml,  # noqa: E402
)
from cargoride.simulation import simulate  # noqa: E402

CHROMIUM = os.environ.get("CARGORIDE_CHROMIUM") or shutil.which("chromium")
# CI installs chromium (.ci/run), so there a missing browser fails the tests instead of skipping
# A browser session takes about two minutes: these run with `make test-slow` (CI runs both)
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        CHROMIUM is None and os.environ.get("CI") != "true",
        reason="no chromium executable (apt-get install chromium; .ci/run does)",
    ),
]
PROFILE = "astm_d4169_truck_level_1"
EXAMPLES = Path(__file__).parents[1] / "examples"
LOAD_TIMEOUT = 120_000  # [ms] the server's first page loads the compiled solver
UPDATE_TIMEOUT = 30_000  # [ms]


@pytest.fixture(scope="session")
def browser_type_launch_args(browser_type_launch_args):
    """pytest-playwright's launch arguments with Debian's chromium."""
    return {**browser_type_launch_args, "executable_path": CHROMIUM, "args": ["--no-sandbox"]}


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """A ``cargoride dashboard`` process on the paper's bump; yields (address, scenario file)."""
    folder = tmp_path_factory.mktemp("dashboard")
    scenario = folder / "scenario.toml"
    scenario.write_text(scenario_toml(DEFAULT_SCENARIO, str(folder)))
    process, address = launch(scenario)
    try:
        yield address, scenario
    finally:
        process.terminate()
        process.wait(timeout=30)
        process.stdout.close()


@pytest.fixture(scope="module")
def page(server, browser):
    """The dashboard's page; ``page.outside`` lists every request to another host."""
    context = browser.new_context(accept_downloads=True, viewport={"width": 1500, "height": 1800})
    page = context.new_page()
    page.outside = []
    local = re.compile(r"^(https?|wss?)://(localhost|127\.0\.0\.1)[:/]|^(data|blob):")
    page.on("request", lambda r: None if local.match(r.url) else page.outside.append(r.url))
    page.goto(server[0])
    page.wait_for_selector(".cr-status span[data-run]", timeout=LOAD_TIMEOUT)
    yield page
    context.close()


def run_number(page) -> int:
    return int(page.locator(".cr-status span[data-run]").get_attribute("data-run"))


def set_value(page, key: str, value: str) -> None:
    """Type ``value`` into the control of ``key`` and press Enter; wait for the page to show
    the next run."""
    before = run_number(page)
    box = page.locator(f".cr-{key} input")
    box.fill(value)
    box.press("Enter")
    expect(page.locator(".cr-status span[data-run]")).to_have_attribute(
        "data-run", str(before + 1), timeout=UPDATE_TIMEOUT
    )


def cell(page, variable: str, item: str = "m5", axis: str = "z", table: str = "cr-table") -> float:
    locator = page.locator(
        f'.{table} td[data-item="{item}"][data-axis="{axis}"][data-var="{variable}"]'
    )
    return float(locator.text_content())


def expected_cargo(speed: float, current: float = 0.5):
    """simulate() on the paper bump (paper §4.1.1: 0.15 m high, 1.2 m long), layout A."""
    road = BumpRoad(height=0.15, length=1.2, speed=speed)
    result = simulate(paper_configuration("A", "paper-table3"), road, current, duration=10.0)
    return result.cargo_metrics(CargoOptions(profile=PROFILE))


def assert_page_shows(page, cargo, table: str = "cr-table") -> None:
    """Every item's peak g, Grms and profile margin as the page prints them (4 and 3 digits)."""
    for item in cargo["cargo_item"].values:
        for axis in ("x", "z"):
            for variable, digits in (("peak_g", 5e-4), ("grms", 5e-4)):
                value = float(cargo[variable].sel(cargo_item=item, axis=axis))
                shown = cell(page, variable, str(item), axis, table)
                assert shown == pytest.approx(value, rel=digits), (item, axis, variable)
        margin = float(cargo["profile_margin"].sel(cargo_item=item, axis="z"))
        assert cell(page, "profile_margin", str(item), "z", table) == pytest.approx(
            margin, abs=0.05
        )


def test_a_changed_control_shows_simulate_numbers(page):
    set_value(page, "road-speed", "2.0")
    assert_page_shows(page, expected_cargo(2.0))


def test_pin_and_compare(page):
    set_value(page, "road-speed", "1.5")
    page.locator(".cr-pin button").click()
    expect(page.locator(".cr-pinned-table table")).to_be_visible(timeout=UPDATE_TIMEOUT)
    set_value(page, "road-speed", "3.0")
    assert_page_shows(page, expected_cargo(1.5), table="cr-pinned-table")
    assert_page_shows(page, expected_cargo(3.0), table="cr-table")
    assert cell(page, "peak_g") != cell(page, "peak_g", table="cr-pinned-table")
    page.locator(".cr-unpin button").click()
    expect(page.locator(".cr-pinned-table table")).to_have_count(0, timeout=UPDATE_TIMEOUT)


def test_exported_toml_loads_back(page, tmp_path):
    set_value(page, "road-speed", "2.5")
    with page.expect_download(timeout=UPDATE_TIMEOUT) as download:
        page.locator(".cr-export-toml button").click()
    path = tmp_path / "exported.toml"
    download.value.save_as(path)
    scenario = load_scenario(path)
    assert scenario.road_model() == BumpRoad(height=0.15, length=1.2, speed=2.5)
    cargo = scenario.run().cargo_metrics(scenario.cargo_options())
    assert_page_shows(page, cargo)
    with page.expect_download(timeout=UPDATE_TIMEOUT) as download:
        page.locator(".cr-export-csv button").click()
    csv = tmp_path / "cargo.csv"
    download.value.save_as(csv)
    header, *rows = csv.read_text().splitlines()
    assert header.startswith("item,axis,peak_g [g]") and len(rows) == 9


def test_bad_value_shows_the_cli_message_and_keeps_the_result(page, server, tmp_path):
    set_value(page, "road-speed", "2.0")
    before, peak = run_number(page), cell(page, "peak_g")
    box = page.locator(".cr-road-speed input")
    box.fill("-1")
    box.press("Enter")
    message = page.locator(".cr-road-speed-error .cr-message")
    expect(message).to_be_visible(timeout=UPDATE_TIMEOUT)
    # the same value in the server's scenario file (read once at start): what `cargoride run`
    # prints for it is what the page shows
    scenario = server[1]
    bad = (
        scenario.read_text()
        .replace("speed = 2.0", "speed = -1.0")
        .replace("speed = 1.5", "speed = -1.0")
    )
    scenario.write_text(bad)
    done = subprocess.run(
        [sys.executable, "-m", "cargoride.cli", "run", str(scenario), "-o", str(tmp_path / "o")],
        capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 2
    assert message.text_content() == done.stderr.strip()
    assert run_number(page) == before and cell(page, "peak_g") == peak
    set_value(page, "road-speed", "2.0")
    expect(message).to_have_count(0)


def test_monte_carlo_in_the_background_matches_simulate_batch(page):
    before = run_number(page)
    page.locator(".cr-road-type select").select_option("iso8608")
    expect(page.locator(".cr-status span[data-run]")).to_have_attribute(
        "data-run", str(before + 1), timeout=UPDATE_TIMEOUT
    )
    speed = float(page.locator(".cr-road-speed input").input_value())  # the page's, as it is
    page.locator(".cr-mc-seeds input").fill("20")
    page.locator(".cr-mc-seeds input").press("Enter")
    page.locator(".cr-mc-start button").click()
    expect(page.locator('.cr-mc-result p[data-cases="20"]')).to_be_visible(timeout=60_000)
    shown = float(
        page.locator('.cr-mc-result td[data-metric="rms_z_p"][data-stat="mean"]').text_content()
    )
    roads = [ISO8608Road(speed=speed, seed=seed) for seed in range(20)]
    direct = simulate_batch(
        paper_configuration("A", "paper-table3"), roads, 0.5, duration=10.0, channels="metrics"
    )
    assert shown == pytest.approx(float(np.mean(direct.data["rms_z_p"].values)), rel=5e-4)


def test_monte_carlo_cancels_and_the_page_stays_live(page):
    page.locator(".cr-mc-seeds input").fill("100000")
    page.locator(".cr-mc-seeds input").press("Enter")
    page.locator(".cr-mc-start button").click()
    expect(page.locator(".cr-mc-cancel button")).to_be_enabled(timeout=UPDATE_TIMEOUT)
    set_value(page, "road-seed", "3")  # re-simulates while the Monte Carlo runs
    page.locator(".cr-mc-cancel button").click()
    done = page.locator(".cr-mc-result p[data-cases]")
    expect(done).to_contain_text("cancelled", timeout=60_000)
    assert 0 < int(done.get_attribute("data-cases")) < 100_000


def test_design_search_in_the_background_and_apply_the_best(page):
    """The design search runs while the page stays live; its best is shown next to the page's
    design, and "apply the best" re-runs the page with the best force scale."""
    page.locator(".cr-duration input").fill("2")
    page.locator(".cr-duration input").press("Enter")
    page.locator(".cr-ds-generations input").fill("2")
    page.locator(".cr-ds-generations input").press("Enter")
    page.locator(".cr-ds-start button").click()
    result = page.locator(".cr-ds-result p")
    expect(result).to_contain_text("2 generation(s)", timeout=180_000)
    best = float(page.locator('.cr-ds-result [data-value="best"]').text_content())
    start = float(page.locator('.cr-ds-result [data-value="start"]').text_content())
    assert best > 0 and start > 0
    scale = page.locator('.cr-ds-result tr:has-text("damper.force_scale") td[data-design="best"]')
    chosen = float(scale.text_content())
    if best < start:
        before = run_number(page)
        page.locator(".cr-ds-apply button").click()
        expect(page.locator(".cr-status span[data-run]")).not_to_have_attribute(
            "data-run", str(before), timeout=UPDATE_TIMEOUT
        )
        shown = float(page.locator(".cr-damper-force-scale input").input_value())
        assert shown == pytest.approx(chosen, rel=1e-3)
    else:
        expect(page.locator(".cr-ds-apply button")).to_be_disabled()


def test_a_scenario_file_loads_into_every_control(page, tmp_path):
    missing = tmp_path / "missing.toml"
    box = page.locator(".cr-scenario-file input")
    box.fill(str(missing))
    box.press("Enter")
    with pytest.raises(InputError) as refused:
        load_scenario(missing)
    message = page.locator(".cr-scenario-file-error .cr-message")
    expect(message).to_have_text(f"error: {refused.value}", timeout=UPDATE_TIMEOUT)
    path = tmp_path / "harmonic.toml"
    text = (EXAMPLES / "harmonic.toml").read_text()
    path.write_text(text + '\n[cargo]\nprofile = "astm_d4169_truck_level_1"\n')
    before = run_number(page)
    box.fill(str(path))
    box.press("Enter")
    expect(page.locator(".cr-status span[data-run]")).to_have_attribute(
        "data-run", str(before + 1), timeout=UPDATE_TIMEOUT
    )
    scenario = load_scenario(path)
    expect(page.locator(".cr-road-type select")).to_have_value("harmonic")
    assert float(page.locator(".cr-road-speed input").input_value()) == scenario.road.speed
    assert_page_shows(page, scenario.run().cargo_metrics(scenario.cargo_options()))


def test_no_request_leaves_the_machine(page):
    assert page.outside == []
