"""Study throughput on 1 and 2 local worker processes, measured in one process.

Runs the paper's Table 4 and Fig. 11 grids (no folder, so nothing is resumed) with a
``ProcessExecutor`` of 1 and then 2 workers, alternately, and prints the wall time, the CPU
time of the cases and the 1-worker / 2-worker ratio. The machine's load average is printed too:
on a shared machine the second core may not be free, which the CPU column shows.

    .venv/bin/python benchmarks/bench_study.py [repeats]
"""

from __future__ import annotations

import os
import sys
import time

from cargoride.studies.executors import ProcessExecutor
from cargoride.studies.paper import paper_studies
from cargoride.studies.runner import run_study


def main(repeats: int = 2) -> None:
    studies = paper_studies()
    grids = [studies["table4"], studies["fig11"]]
    cases = sum(len(s.cases()) for s in grids)
    best: dict[int, float] = {}
    cpu: dict[int, float] = {}
    for _ in range(repeats):
        for workers in (1, 2):
            with ProcessExecutor(workers) as executor:
                start = time.perf_counter()
                results = [run_study(s, executor, progress=False) for s in grids]
                wall = time.perf_counter() - start
            if wall < best.get(workers, float("inf")):
                best[workers] = wall
                cpu[workers] = sum(r.stats.case_cpu_time for r in results)
    print(f"{cases} cases (paper Table 4 and Fig. 11), load average {os.getloadavg()[0]:.2f}")
    print("| workers | wall [s] | cases/s | case CPU [s] |")
    print("|---|---|---|---|")
    for workers in (1, 2):
        print(
            f"| {workers} | {best[workers]:.2f} | {cases / best[workers]:.1f} | "
            f"{cpu[workers]:.2f} |"
        )
    print(f"speed-up, 2 workers over 1: {best[1] / best[2]:.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2)
