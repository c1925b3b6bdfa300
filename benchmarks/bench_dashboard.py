"""Benchmark: the dashboard's latency, from a slider change to the updated plots in Chromium.

Starts ``cargoride dashboard`` (the paper's 10 s speed-bump scenario, 1 kHz output), opens it in
headless Chromium (Playwright, Debian's ``chromium``), and moves the damper-current slider one
step (0.05 A, the arrow key) at a time. Each change re-simulates the 10 s scenario, computes the
cargo metrics, PSD and SRS, and sends the new data of every figure and table; the time is taken
from the key press until the page shows the run's number (its status line, sent in the same
message as the figures' data) and the browser has drawn a frame after it. Then the same on the
ISO 8608 road (k = 7) at 12 m/s. Prints the median and 90th percentile over the changes, and the
server's share (simulation and analysis, as the page reports it), and the latency of a change
that sends new figure data without simulating (the item axis). Saves a screenshot.

Run: ``.venv/bin/python benchmarks/bench_dashboard.py [--changes 25] [--screenshot PNG]``.
"""

from __future__ import annotations

import argparse
import re
import shutil
import statistics
import time
from pathlib import Path

from _common import machine
from playwright.sync_api import sync_playwright

from cargoride.dashboard.serve import launch

FLOOR = 0.300  # [s] the target: a median under 300 ms on 2 cores
RUN_IS = """([selector, run, name = "data-run"]) => {
    // the status pane's element is found once (a deep search through the shadow roots of
    // Bokeh's layout), then only its own small subtree is searched on each frame
    const find = (root, wanted) => {
        const hit = root.querySelector(wanted);
        if (hit) return hit;
        for (const element of root.querySelectorAll("*")) {
            if (element.shadowRoot) {
                const deep = find(element.shadowRoot, wanted);
                if (deep) return deep;
            }
        }
        return null;
    };
    if (!window.crStatus || !window.crStatus.isConnected) {
        window.crStatus = find(document, ".cr-status");
    }
    const host = window.crStatus;
    const span = host && find(host.shadowRoot || host, selector);
    return span !== null && span !== undefined && span.getAttribute(name) === String(run);
}"""


LISTEN = """() => {
    // the time the browser last applied a change from the server to its document [ms]
    if (!window.crListening) {
        for (const doc of Bokeh.documents) {
            doc.on_change(() => { window.crChanged = performance.now(); });
        }
        window.crListening = true;
    }
    return performance.now();
}"""


def changes(page, count: int) -> tuple[list[float], list[float], list[float]]:
    """Move the current slider ``count`` steps; each change's latency, server time and time
    until the browser had the new data [s]."""
    status = page.locator(".cr-status span[data-run]")
    handle = page.locator(".cr-current .noUi-handle")
    latencies, server, arrived = [], [], []
    for k in range(count):
        run = int(status.get_attribute("data-run"))
        key = "ArrowRight" if (k // 10) % 2 == 0 else "ArrowLeft"  # stay inside 0 .. 2 A
        handle.focus()  # outside the timing: Playwright's actionability checks take frames
        pressed = page.evaluate(LISTEN)
        started = time.perf_counter()
        page.keyboard.press(key)
        page.wait_for_function(RUN_IS, arg=["span[data-run]", run + 1], polling="raf")
        page.evaluate("() => new Promise(requestAnimationFrame)")  # the frame that shows it
        latencies.append(time.perf_counter() - started)
        arrived.append((page.evaluate("() => window.crChanged") - pressed) / 1e3)
        found = re.search(r"in (\d+) ms", status.text_content())
        server.append(float(found.group(1)) / 1e3 if found else float("nan"))
    return latencies, server, arrived


def redraws(page, count: int) -> list[float]:
    """Switch the item axis (x <-> z) ``count`` times: the figures get new data without a new
    simulation; each change's latency [s] (the page's cost of one update without the solver)."""
    status = page.locator(".cr-status span[data-run]")
    latencies = []
    buttons = page.locator(".cr-axis button")
    centres = []
    for n in (0, 2):
        box = buttons.nth(n).bounding_box()
        centres.append((box["x"] + box["width"] / 2, box["y"] + box["height"] / 2))
    for k in range(count):
        render = int(status.get_attribute("data-render"))
        started = time.perf_counter()
        page.mouse.click(*centres[k % 2])
        arg = ["span[data-run]", render + 1, "data-render"]
        page.wait_for_function(RUN_IS, arg=arg, polling="raf")
        page.evaluate("() => new Promise(requestAnimationFrame)")
        latencies.append(time.perf_counter() - started)
    return latencies


def report(name: str, latencies: list[float], server: list[float], arrived: list[float]) -> None:
    median = statistics.median(latencies)
    p90 = statistics.quantiles(latencies, n=10)[-1]
    verdict = "under" if median < FLOOR else "OVER"
    print(
        f"{name}: {len(latencies)} changes, median {1e3 * median:.0f} ms, 90th pct "
        f"{1e3 * p90:.0f} ms ({verdict} the {1e3 * FLOOR:.0f} ms floor); server (simulate and "
        f"analyse) median {1e3 * statistics.median(server):.0f} ms; the browser had the new "
        f"data after {1e3 * statistics.median(arrived):.0f} ms (median)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--changes", type=int, default=25)
    parser.add_argument("--screenshot", type=Path, default=Path("out/dashboard.png"))
    args = parser.parse_args()
    chromium = shutil.which("chromium")
    if chromium is None:
        raise SystemExit("needs Debian's chromium (apt-get install chromium)")
    print(machine())
    process, address = launch()
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
            page = browser.new_page(viewport={"width": 1500, "height": 1800})
            page.goto(address)
            page.wait_for_selector(".cr-status span[data-run]", timeout=180_000)
            changes(page, 3)  # warm-up
            report("bump 1.5 m/s", *changes(page, args.changes))
            run = int(page.locator(".cr-status span[data-run]").get_attribute("data-run"))
            page.locator(".cr-road-type select").select_option("iso8608")
            page.wait_for_function(RUN_IS, arg=["span[data-run]", run + 1])
            speed = page.locator(".cr-road-speed input")
            speed.fill("12")
            speed.press("Enter")
            page.wait_for_function(RUN_IS, arg=["span[data-run]", run + 2])
            report("ISO 8608 k = 7, 12 m/s", *changes(page, args.changes))
            redrawn = redraws(page, args.changes)
            print(
                f"axis switch (new figure data, no simulation): median "
                f"{1e3 * statistics.median(redrawn):.0f} ms over {len(redrawn)} changes"
            )
            args.screenshot.parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(args.screenshot), full_page=True)
            print(f"screenshot: {args.screenshot}")
            browser.close()
    finally:
        process.terminate()
        process.wait(timeout=30)


if __name__ == "__main__":
    main()
