"""Benchmark: a design search generation of 48 designs x 8 roads (384 ten-second runs) on the
paper's truck, through the engine and as the plain batch it is, in this process; prints runs
per second, the engine's overhead over the batch, the steps per run against the force scale,
and the time 40 generations (15 360 runs) would take at the measured rate.

The space is the one of ``examples/design.toml`` (spring rate, damper force scale, current);
the roads are six ISO class C seeds at 15 m/s, a 0.1 m bump at 3 m/s and a harmonic road;
output at 200 Hz (metrics only).

Target: 40 generations x 48 designs x 8 roads in under 2 minutes on 2 cores (128 runs/s).

Run: ``.venv/bin/python benchmarks/bench_design.py [generations]``
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
from _common import machine, process_cpu_time

from cargoride.batch import simulate_batch
from cargoride.design import optimise
from cargoride.design.truck import design_from_dict

PROBLEM = {
    "base": {"duration": 10.0, "sample_rate": 200.0},
    "variables": {
        "spring_stiffness": {"low": 15000.0, "high": 80000.0},
        "force_scale": {"low": 0.02, "high": 1.0},
        "current": {"low": 0.0, "high": 1.6},
    },
    "roads": [
        {"name": "iso", "type": "iso8608", "class": "C", "speed": 15.0, "seeds": 6},
        {"name": "bump", "type": "bump", "height": 0.1, "speed": 3.0},
        {"name": "harmonic", "type": "harmonic", "height": 0.02, "wavelength": 5.0, "speed": 8.0},
    ],
    "objectives": [
        {"metric": "worst_item_rms_acc", "roads": "iso", "k": 1.0},
        {"metric": "worst_item_peak_acc", "roads": "bump"},
    ],
    "constraints": {"stroke_limit": 0.08, "tyre_lift_off": False, "static_sag": 0.15},
}
POPULATION = 48


def main() -> None:
    generations = int(sys.argv[1]) if len(sys.argv) > 1 else 1
    problem = design_from_dict(PROBLEM)
    n_roads = len(problem.roads.roads)
    problem.evaluate([{"force_scale": 0.5}], workers=1)  # compile / load the cache
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.1f}")
    print(f"{POPULATION} designs x {n_roads} roads = {POPULATION * n_roads} runs a generation")

    rng = np.random.default_rng(0)
    low, high = problem.space.bounds()
    designs = problem.space.decode_all(rng.uniform(low, high, (POPULATION, len(low))))
    configs = [problem.configuration(d) for d in designs]
    started, cpu = time.perf_counter(), process_cpu_time()
    out = simulate_batch(
        [c for c in configs for _ in range(n_roads)],
        list(problem.roads.roads) * POPULATION,
        [problem.current(d) for d in designs for _ in range(n_roads)],
        duration=10.0,
        sample_rate=200.0,
        channels="metrics",
        throw=False,
    )
    plain = time.perf_counter() - started
    cpu = process_cpu_time() - cpu
    runs = POPULATION * n_roads
    print(
        f"plain batch: {runs / plain:.1f} runs/s ({plain:.1f} s); CPU {1e3 * cpu / runs:.1f} ms "
        f"a run: on 2 free cores {2 * runs / cpu:.0f} runs/s"
    )
    steps = out.data["steps"].values.reshape(POPULATION, n_roads).mean(axis=1)
    scale = np.array([d["force_scale"] for d in designs])
    for lo, hi in ((0.0, 0.1), (0.1, 0.3), (0.3, 0.6), (0.6, 1.01)):
        pick = (scale >= lo) & (scale < hi)
        if pick.any():
            print(f"  force scale {lo:.1f}-{hi:.1f}: {steps[pick].mean():.0f} steps per run")

    evaluating = [0.0, 0.0]

    def timed(batch):  # type: ignore[no-untyped-def]
        t, c = time.perf_counter(), process_cpu_time()
        evaluations = problem.evaluate(batch)
        evaluating[0] += time.perf_counter() - t
        evaluating[1] += process_cpu_time() - c
        return evaluations

    started, cpu = time.perf_counter(), process_cpu_time()
    optimise(
        problem.space,
        timed,
        problem.objectives,
        problem.constraints,
        generations=generations,
        population=POPULATION,
        seed=1,
    )
    engine = (time.perf_counter() - started) / generations
    cpu = (process_cpu_time() - cpu) / generations
    overhead = engine - evaluating[0] / generations
    print(
        f"engine: {runs / engine:.1f} runs/s ({engine:.1f} s a generation, of which "
        f"{overhead:.2f} s outside the batch); CPU {1e3 * cpu / runs:.1f} ms a run"
    )
    print(f"40 generations at this rate: {40 * engine:.0f} s (target 120 s)")
    idle = 40 * (cpu / 2 + overhead)
    print(f"40 generations on 2 free cores (CPU time / 2 + the engine's own time): {idle:.0f} s")


if __name__ == "__main__":
    main()
