"""Benchmark: 1000 ten-second ISO-road scenarios (seeds 0..999, k = 7, 12 m/s, 1 A), metrics
only, on 1 and on 2 cores, in this process. Prints scenarios per second, CPU time per scenario,
the 2-core speed-up (each of the two runs the best of two), and how the time splits between
packing the cases (Python: road generation, model packing) and the compiled integration.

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

from _common import CURRENT, DURATION, machine, pin_threads, process_cpu_time

from cargoride import batch
from cargoride.batch import simulate_batch
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road

WORKERS = (1, 2)


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
    config = paper_configuration("A")
    roads = [ISO8608Road(k=7.0, speed=12.0, seed=s) for s in range(n)]
    for workers in WORKERS:  # compile / load, serial and threaded
        simulate_batch(
            config, roads[:4], CURRENT, duration=1.0, channels="metrics", workers=workers
        )
    print(f"machine: {machine()}")
    print(f"{n} ISO k=7 scenarios, {DURATION:g} s each at 1 kHz, metrics only\n")
    start = time.perf_counter()
    for road in roads:
        road.compile(3.8, DURATION)
    pack_time = time.perf_counter() - start
    load = os.getloadavg()
    results: dict[int, list[tuple[float, float]]] = {workers: [] for workers in WORKERS}
    outputs: dict[int, batch.BatchResult] = {}
    for workers in WORKERS * 2:
        pin_threads(set(range(workers)))
        cpu = process_cpu_time()
        start = time.perf_counter()
        out = simulate_batch(
            config, roads, CURRENT, duration=DURATION, channels="metrics", workers=workers
        )
        results[workers].append((time.perf_counter() - start, process_cpu_time() - cpu))
        assert out.ok.all()
        outputs[workers] = out
    pin_threads(set(range(os.cpu_count() or 1)))
    best = {workers: min(t) for workers, t in results.items()}
    print(
        f"load average before: {' '.join(f'{x:.2f}' for x in load)}, after: "
        f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} (other jobs share these 2 cores)"
    )
    print(f"{'cores':>5s} {'time':>8s} {'scenarios/s':>12s} {'CPU time':>9s} {'CPU/scenario':>13s}")
    for workers, (t, c) in best.items():
        print(f"{workers:5d} {t:7.2f}s {n / t:12.0f} {c:8.2f}s {1e3 * c / n:11.2f}ms")
    one, two = best[1], best[2]
    print(
        f"2-core speed-up {one[0] / two[0]:.2f}; CPU time / wall time on 2 cores "
        f"{two[1] / two[0]:.2f} (2.0 = both cores fully ours)"
    )
    print(
        f"road generation alone (serial, Python): {pack_time:.2f} s = "
        f"{1e3 * pack_time / n:.2f} ms per scenario; it overlaps the integration "
        f"(chunks of up to {batch.CASES_PER_CHUNK} cases, packed in a background thread)"
    )
    steps = outputs[2].data["steps"].values
    rhs_calls = outputs[2].data["rhs_calls"].values
    print(
        f"steps per scenario: mean {steps.mean():.0f}, min {steps.min()}, max "
        f"{steps.max()}; RHS calls per scenario {rhs_calls.mean():.0f}"
    )


if __name__ == "__main__":
    main()
