"""Benchmark: the statistics over the seeds of a metrics-only Monte Carlo against its batch.

``n`` ten-second ISO 8608 roads (k = 7, 12 m/s, seeds 0..n-1, layout A: three items, 1 A,
1 kHz output, one worker). The batch is :func:`cargoride.studies.monte_carlo.road_seed_monte_carlo`
(which ends with the statistics); the statistics are
:func:`cargoride.studies.monte_carlo.seed_statistics` of its per-seed metrics without the
solver's counters, as the Monte Carlo calls it. Best of ``repeats`` each, every thread of the
process pinned to one CPU; the ratio statistics / batch is measured in one process, so a
loaded machine moves both sides alike.

Run: ``.venv/bin/python benchmarks/bench_monte_carlo_statistics.py [n_cases] [repeats]``
"""

from __future__ import annotations

import os
import sys
import time

from _common import CURRENT, DURATION, machine, pin_threads

from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.studies.monte_carlo import road_seed_monte_carlo, seed_statistics

SOLVER_VARIABLES = ["status", "steps", "rejected_steps", "rhs_calls", "fail_time", "samples"]


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 48
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    config = paper_configuration("A", geometry="layout")
    road = ISO8608Road(k=7.0, speed=12.0)
    road_seed_monte_carlo(config, road, range(2), CURRENT, duration=1.0, workers=1)  # compile
    pin_threads({0})
    batch, statistics = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        mc = road_seed_monte_carlo(config, road, range(n), CURRENT, duration=DURATION, workers=1)
        batch.append(time.perf_counter() - start)
        metrics = mc.data.drop_vars(SOLVER_VARIABLES)
        start = time.perf_counter()
        seed_statistics(metrics, "seed")
        statistics.append(time.perf_counter() - start)
    pin_threads(set(range(os.cpu_count() or 1)))
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.1f}")
    print(f"{n} ISO k=7 cases, {DURATION:g} s at 1 kHz, layout A (3 items), 1 core")
    print(f"{len(metrics.data_vars)} metrics over {metrics.sizes['seed']} seeds")
    print(f"Monte Carlo (batch + statistics): best of {repeats}: {min(batch):.3f} s")
    print(f"seed_statistics: best of {repeats}: {min(statistics) * 1e3:.1f} ms")
    print(f"ratio statistics / Monte Carlo: {min(statistics) / min(batch):.4f}")


if __name__ == "__main__":
    main()
