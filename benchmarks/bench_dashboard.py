"""Benchmark: the dashboard's latency, from a slider change to the updated plots in Chromium.

Starts ``cargoride dashboard`` (the paper's 10 s speed-bump scenario, 1 kHz output), opens it in
headless Chromium (Playwright, Debian's ``chromium``), and moves the damper-current slider one
step (0.05 A, the arrow key) at a time. Each change re-simulates the 10 s scenario, computes the
cargo metrics, PSD and SRS, and sends the new data of every figure and table; the time is taken
from the key press until the page shows the run's number (its status line, sent in the same
message as the figures' data) and the browser has drawn a frame after it. Then the same on the
ISO 8608 road (k = 7) at 12 m/s. Prints the median and 90th percentile over the changes, and the
server's share (simulation and analysis, as the page reports it). Saves a screenshot.

Run: ``.venv/bin/python benchmarks/bench_dashboard.py [--changes 25] [--screenshot out/dashboard.png]``.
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
RUN_IS = """([selector, run]) => {
    const find = (root) => {
        const hit = root.querySelector(selector);
        if (hit) return hit;
        for (const element of root.querySelectorAll("*")) {
            if (element.shadowRoot) {
                const deep = find(element.shadowRoot);
                if (deep) return deep;
            }
        }
        return null;
    };
    const span = find(document);
    return span !== null && span.getAttribute("data-run") === String(run);
}"""


def changes(page, count: int) -> tuple[list[float], list[float]]:
    """Move the current slider ``count`` steps; each change's latency and server time [s]."""
    status = page.locator(".cr-status span[data-run]")
    handle = page.locator(".cr-current .noUi-handle")
    latencies, server = [], []
    for k in range(count):
        run = int(status.get_attribute("data-run"))
        key = "ArrowRight" if (k // 10) % 2 == 0 else "ArrowLeft"  # stay inside 0 .. 2 A
        started = time.perf_counter()
        handle.press(key)
        page.wait_for_function(RUN_IS, arg=["span[data-run]", run + 1], polling="raf")
        page.evaluate("() => new Promise(requestAnimationFrame)")  # the frame that shows it
        latencies.append(time.perf_counter() - started)
        found = re.search(r"in (\d+) ms", status.text_content())
        server.append(float(found.group(1)) / 1e3 if found else float("nan"))
    return latencies, server


def report(name: str, latencies: list[float], server: list[float]) -> None:
    median = statistics.median(latencies)
    p90 = statistics.quantiles(latencies, n=10)[-1]
    verdict = "under" if median < FLOOR else "OVER"
    print(
        f"{name}: {len(latencies)} changes, median {1e3 * median:.0f} ms, 90th pct "
        f"{1e3 * p90:.0f} ms ({verdict} the {1e3 * FLOOR:.0f} ms floor); server (simulate and "
        f"analyse) median {1e3 * statistics.median(server):.0f} ms"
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
            args.screenshot.parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(args.screenshot), full_page=True)
            print(f"screenshot: {args.screenshot}")
            browser.close()
    finally:
        process.terminate()
        process.wait(timeout=30)


if __name__ == "__main__":
    main()
