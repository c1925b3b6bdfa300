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

import sys

import numpy as np
from _common import CURRENT, DURATION, alternate_on_one_core, print_rates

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
    three_axis = batch._stacked

    def stacked_by(stacking):  # type: ignore[no-untyped-def]
        def run():  # type: ignore[no-untyped-def]
            batch._stacked = stacking
            try:
                out = simulate_batch(config, roads, CURRENT, **options)
            finally:
                batch._stacked = three_axis
            assert out.ok.all()
            return out

        return run

    variants = {
        "vertical rows only": stacked_by(vertical_only),
        "x, y, z rows": stacked_by(three_axis),
    }
    best, outputs, _ = alternate_on_one_core(variants, repeats)
    print(f"{n} ISO k=7 cases, {DURATION:g} s at 1 kHz, layout A (3 items), metrics only, 1 core")
    print_rates(best, n, repeats)
    ratio = best["x, y, z rows"] / best["vertical rows only"]
    print(f"time ratio x, y, z / vertical only: {ratio:.3f} (floor 1.5)")
    rms = outputs["x, y, z rows"].data["rms_g_z"].values
    print(f"worst item rms_g_z over the cases: {np.nanmax(rms):.4f} g")


if __name__ == "__main__":
    main()
