"""Benchmark: peak resident memory of a 10 000-run metrics-only Monte Carlo (ISO k = 7 roads,
seeds 0..9999, 10 s each, 1 A, both cores). Runs the batch in a fresh child process and reads
its peak RSS (``ru_maxrss``) before and after. Target: < 1 GB peak.

Run: ``.venv/bin/python benchmarks/bench_memory.py [n_cases]``
"""

from __future__ import annotations

import resource
import subprocess
import sys
import time


def child(n: int) -> None:
    from cargoride.batch import simulate_batch
    from cargoride.presets.paper import paper_configuration
    from cargoride.road import ISO8608Road

    config = paper_configuration("A")
    simulate_batch(config, [ISO8608Road(seed=0)], 1.0, duration=1.0, channels="metrics")
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    roads = [ISO8608Road(k=7.0, speed=12.0, seed=s) for s in range(n)]
    start = time.perf_counter()
    out = simulate_batch(config, roads, 1.0, duration=10.0, channels="metrics")
    elapsed = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"{n} cases in {elapsed:.1f} s ({n / elapsed:.0f}/s), all ok: {bool(out.ok.all())}")
    print(
        f"peak RSS after import and compile: {before:.0f} MB; after the Monte Carlo: "
        f"{peak:.0f} MB; result Dataset {out.data.nbytes / 1e6:.1f} MB"
    )


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10_000
    if "--child" in sys.argv:
        child(n)
        return
    subprocess.run([sys.executable, __file__, str(n), "--child"], check=True)


if __name__ == "__main__":
    main()
