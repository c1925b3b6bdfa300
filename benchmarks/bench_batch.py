"""Benchmark: 1000 ten-second ISO-road scenarios (seeds 0..999, k = 7, 12 m/s, 1 A), metrics
only, on 1 and on 2 cores, in this process, with the per-case integrator (``lanes=1``) and in
lockstep pairs (``lanes=2``). Prints scenarios per second, CPU time per scenario, the 2-core
speed-up, the lockstep runs' largest relative metric difference from the per-case run, and how
the time splits between packing the cases (Python: road generation, model packing) and the
compiled parallel integration.

"1 core" pins every thread of the process (numba's workers and the packing thread) to one
CPU and runs one worker; "2 cores" allows both CPUs and runs two workers. (Without the pin,
a one-worker run would still pack the next chunk on the second core.)

Target: >= 500 scenarios/s on 2 cores and a 2-core speed-up >= 1.8.

Run: ``.venv/bin/python benchmarks/bench_batch.py [n_cases]``
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
from _common import CURRENT, DURATION, machine, pin_threads, process_cpu_time

from cargoride import batch
from cargoride.batch import simulate_batch
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road

LANES = (1, 2, 4)
METRICS = (
    *(f"{kind}_{channel}" for kind in ("peak", "rms") for channel in ("z_p", "theta_p", "phi_p")),
    "peak_damper_stroke",
    "peak_damper_force",
    "peak_acc",
    "rms_acc",
    "peak_stroke",
    "peak_tyre_extension",
)


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
    config = paper_configuration("A")
    roads = [ISO8608Road(k=7.0, speed=12.0, seed=s) for s in range(n)]
    for lanes in LANES:  # compile / load, serial and parallel
        for workers in (1, 2):
            simulate_batch(
                config, roads[:4], CURRENT, 1.0, channels="metrics", workers=workers, lanes=lanes
            )
    print(f"machine: {machine()}")
    print(f"{n} ISO k=7 scenarios, {DURATION:g} s each at 1 kHz, metrics only\n")
    start = time.perf_counter()
    for road in roads:
        road.compile(3.8, DURATION)
    pack_time = time.perf_counter() - start
    load = os.getloadavg()
    runs = [(workers, lanes) for lanes in LANES for workers in (1, 2)]
    results: dict[tuple[int, int], list[tuple[float, float]]] = {run: [] for run in runs}
    outputs: dict[tuple[int, int], batch.BatchResult] = {}
    for run in runs * 2:
        workers, lanes = run
        pin_threads(set(range(workers)))
        cpu = process_cpu_time()
        start = time.perf_counter()
        out = simulate_batch(
            config, roads, CURRENT, DURATION, channels="metrics", workers=workers, lanes=lanes
        )
        results[run].append((time.perf_counter() - start, process_cpu_time() - cpu))
        assert out.ok.all()
        outputs[run] = out
    pin_threads(set(range(os.cpu_count() or 1)))
    best = {run: min(t) for run, t in results.items()}
    print(
        f"load average before: {' '.join(f'{x:.2f}' for x in load)}, after: "
        f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} (other jobs share these 2 cores)"
    )
    print(
        f"{'lanes':>5s} {'cores':>5s} {'time':>8s} {'scenarios/s':>12s} {'CPU time':>9s} "
        f"{'CPU/scenario':>13s} {'steps/scen.':>11s} {'max rel diff':>12s}"
    )
    for (workers, lanes), (t, c) in best.items():
        out = outputs[workers, lanes]
        diff = _max_relative_difference(out, outputs[workers, 1])
        print(
            f"{lanes:5d} {workers:5d} {t:7.2f}s {n / t:12.0f} {c:8.2f}s {1e3 * c / n:11.2f}ms "
            f"{out.data['steps'].values.mean():11.0f} {diff:12.2e}"
        )
    for lanes in LANES:
        one, two = best[1, lanes], best[2, lanes]
        print(
            f"lanes={lanes}: 2-core speed-up {one[0] / two[0]:.2f}; CPU time / wall time on 2 "
            f"cores {two[1] / two[0]:.2f} (2.0 = both cores fully ours)"
        )
    for workers in (1, 2):
        gain = best[workers, 1][0] / best[workers, 2][0]
        print(f"lanes=2 over lanes=1 on {workers} core(s): {gain:.2f}x the scenarios/s")
    print(
        f"road generation alone (serial, Python): {pack_time:.2f} s = "
        f"{1e3 * pack_time / n:.2f} ms per scenario; it overlaps the integration "
        f"(chunks of up to {batch.CASES_PER_CHUNK} cases, packed in a background thread)"
    )
    steps = outputs[2, 1].data["steps"].values
    rhs_calls = outputs[2, 1].data["rhs_calls"].values
    print(
        f"steps per scenario (lanes=1): mean {steps.mean():.0f}, min {steps.min()}, max "
        f"{steps.max()}; RHS calls per scenario {rhs_calls.mean():.0f}"
    )


def _max_relative_difference(out: batch.BatchResult, reference: batch.BatchResult) -> float:
    """The largest relative difference of any finite metric of ``out`` from ``reference``."""
    largest = 0.0
    for name in METRICS:
        a, b = out.data[name].values, reference.data[name].values
        finite = np.isfinite(b) & (b != 0.0)
        largest = max(largest, float(np.max(np.abs(a[finite] - b[finite]) / np.abs(b[finite]))))
    return largest


if __name__ == "__main__":
    main()
