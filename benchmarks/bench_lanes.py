"""Benchmark: lockstep lanes (:mod:`cargoride.solver.lanes`) against the scalar batch loop.

``n`` ten-second ISO-road scenarios (seeds 0..n-1, k = 7, 12 m/s, 1 A), metrics only, packed
once in Python (timed separately), then integrated in this process on one thread pinned to
core 0 by the scalar ``batch._metrics_serial`` and by lockstep groups of L = 2, 4 and 8 lanes:
the compiled part alone (``bench_batch.py`` measures the batch API on 1 and 2 cores). Each
configuration runs ``repeat`` times and the best wall time counts (other jobs may share the
cores; the load average is printed). Printed: scenarios/s,
CPU ms per scenario, steps per scenario (a lockstep group takes the steps its hardest case
needs, at the union of the breakpoints: the ratio to the scalar steps), and the largest
relative difference of any metric from the scalar run.

Run: ``PYTHONPATH=src .venv/bin/python benchmarks/bench_lanes.py [n_cases] [repeat]``
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable

import numpy as np
from _common import CURRENT, DURATION, SAMPLE_RATE, machine, pin_threads, process_cpu_time

from cargoride import batch
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.simulate import SolverOptions
from cargoride.solver.dopri5 import N_STATS
from cargoride.solver.kernel import new_metrics
from cargoride.solver.lanes import metrics_lanes
from cargoride.solver.system import default_atol

LANES = (2, 4, 8)


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 256
    repeat = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    solver = SolverOptions()
    config = paper_configuration("A")
    roads = [ISO8608Road(k=7.0, speed=12.0, seed=s) for s in range(n)]
    start = time.perf_counter()
    models: dict = {}
    cases = [batch._prepare(config, r, CURRENT, DURATION, solver, models) for r in roads]
    n_items = max(len(c.model.items) for c in cases)
    packed = batch._stack(cases, n_items, solver, DURATION)
    pack_time = time.perf_counter() - start
    systems, x0, settings, breakpoints, rows, counts = packed
    t_out = np.arange(int(np.floor(DURATION * SAMPLE_RATE + 1e-9)) + 1) / SAMPLE_RATE
    atol = default_atol(solver.atol_scale)

    def run(kernel: Callable[..., None], size: int) -> tuple:
        metrics = new_metrics(size, n_items)
        stats = np.zeros((size, N_STATS))
        filled = np.zeros(size, dtype=np.int64)
        head = (systems[:size], x0[:size], t_out, settings[:size], atol, breakpoints[:size])
        kernel(*head, rows[:size], counts[:size], metrics, stats, filled)
        batch._finish_metrics(metrics, filled)
        return metrics, stats

    methods: dict[str, Callable[..., None]] = {"scalar": batch._metrics_serial}
    for lanes in LANES:
        methods[f"lanes L={lanes}"] = metrics_lanes(lanes)
    for kernel in methods.values():
        run(kernel, 16)  # compile or load from the cache
    print(f"machine: {machine()}")
    print(f"{n} ISO k=7 12 m/s scenarios, {DURATION:g} s at {SAMPLE_RATE:g} Hz, metrics only")
    print(f"packing (Python, serial, not in the timings): {1e3 * pack_time / n:.2f} ms per case")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    pin_threads({0})
    best: dict[str, tuple[float, float]] = {}
    outputs: dict[str, tuple] = {}
    for _ in range(repeat):
        for name, kernel in methods.items():
            cpu = process_cpu_time()
            start = time.perf_counter()
            outputs[name] = run(kernel, n)
            wall = time.perf_counter() - start
            cpu = process_cpu_time() - cpu
            if name not in best or wall < best[name][0]:
                best[name] = (wall, cpu)
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}\n")
    reference, reference_stats = outputs["scalar"]
    scalar_steps = reference_stats[:, 1].mean()
    print(
        f"{'method':>11s} {'scen./s':>8s} {'CPU ms/case':>11s} "
        f"{'steps/case':>10s} {'x scalar':>8s} {'max rel diff':>12s}"
    )
    for name, (wall, cpu) in best.items():
        metrics, stats = outputs[name]
        assert np.all(stats[:, 0] == 0), f"{name}: failed cases"
        finite = np.isfinite(reference)  # lift-off slots hold inf when a tyre stays down
        with np.errstate(invalid="ignore", divide="ignore"):
            diff = np.nanmax(
                np.abs(metrics[finite] - reference[finite]) / np.abs(reference[finite])
            )
        steps = stats[:, 1].mean()
        print(
            f"{name:>11s} {n / wall:8.0f} {1e3 * cpu / n:11.2f} "
            f"{steps:10.0f} {steps / scalar_steps:8.2f} {diff:12.2e}"
        )


if __name__ == "__main__":
    main()
