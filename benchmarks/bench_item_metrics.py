"""Benchmark: a metrics-only Monte Carlo with the items' peak and RMS g along x, y, z against
the same Monte Carlo with the vertical item rows only (the compiled metrics pass before the
items' three axes had slots), in this process, one worker.

The batch is ``n`` ten-second ISO 8608 roads (k = 7, 12 m/s, seeds 0..n-1, layout A: three
items, 1 A, 1 kHz output). The baseline replaces the stacking of a chunk
(``cargoride.batch._stacked``) by one that hands the compiled pass each item's vertical row
only: n_items rows instead of 3 n_items, the pass's cost before this change (its metrics are
then mislabelled; only its time counts). The two alternate, best of ``repeats`` each. The
issue's floor: the three-axis pass within 1.5x of the baseline.

Run: ``.venv/bin/python benchmarks/bench_item_metrics.py [n_cases] [repeats]``
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
from _common import CURRENT, DURATION, machine, pin_threads

from cargoride import batch
from cargoride.batch import simulate_batch
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.solver.batch_loops import stack_cases
from cargoride.solver.metrics_layout import new_metrics


def vertical_only(cases):  # type: ignore[no-untyped-def]
    """The baseline's stacking: each item's vertical row only."""
    rows = [c.model.item_rows() for c in cases]
    n_items = max(len(c.model.items) for c in cases)
    return stack_cases(cases, rows), new_metrics(len(cases), n_items)


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    config = paper_configuration("A", geometry="layout")
    roads = [ISO8608Road(k=7.0, speed=12.0, seed=s) for s in range(n)]
    options = {"duration": DURATION, "channels": "metrics", "workers": 1}
    simulate_batch(config, roads[:2], CURRENT, **{**options, "duration": 1.0})  # compile
    for road in roads:
        road.compile(3.8, DURATION)
    pin_threads({0})
    three_axis = batch._stacked
    variants = (("vertical rows only", vertical_only), ("x, y, z rows", three_axis))
    times: dict[str, list[float]] = {label: [] for label, _ in variants}
    for _ in range(repeats):
        for label, stacking in variants:
            batch._stacked = stacking
            start = time.perf_counter()
            out = simulate_batch(config, roads, CURRENT, **options)
            times[label].append(time.perf_counter() - start)
            assert out.ok.all()
    batch._stacked = three_axis
    pin_threads(set(range(os.cpu_count() or 1)))
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.1f}")
    print(f"{n} ISO k=7 cases, {DURATION:g} s at 1 kHz, layout A (3 items), metrics only, 1 core")
    best = {label: min(t) for label, t in times.items()}
    for label, t in best.items():
        print(f"{label:>20}: {n / t:7.1f} cases/s (best of {repeats}: {t:.2f} s)")
    ratio = best["x, y, z rows"] / best["vertical rows only"]
    print(f"time ratio x, y, z / vertical only: {ratio:.3f} (floor 1.5)")
    rms = out.data["rms_g_z"].values
    print(f"worst item rms_g_z over the cases: {np.nanmax(rms):.4f} g")


if __name__ == "__main__":
    main()
