"""What the inverse question and the sized re-run add to the paper study, measured in one
process: every grid of the paper study runs on the serial executor (no folder, nothing
resumed), its wall and CPU time timed, and the added grids' share printed. The CPU time is the
figure to trust on a shared machine; the wall time is printed beside it.

    .venv/bin/python benchmarks/bench_paper_inverse.py
"""

from __future__ import annotations

import os
import time

from cargoride.studies.cases import warm_up
from cargoride.studies.executors import SerialExecutor
from cargoride.studies.paper import PaperStudyOptions, paper_studies, road_grids
from cargoride.studies.paper_inverse import sized_force_scale
from cargoride.studies.runner import run_study


def main() -> None:
    options = PaperStudyOptions()
    grids = paper_studies(options)
    warm_up()
    times, data = {}, {}
    for name, study in grids.items():
        wall, cpu = time.perf_counter(), time.process_time()
        data[name] = run_study(study, SerialExecutor(), progress=False).data
        times[name] = (len(study.cases()), time.perf_counter() - wall, time.process_time() - cpu)
    reference = data["table4"].sel(geometry=options.geometries[0])
    scale, _ = sized_force_scale(data["inverse"], reference)
    print(f"sized force scale {scale:.3g}")
    for name, study in road_grids(options, scale, prefix="sized_").items():
        wall, cpu = time.perf_counter(), time.process_time()
        run_study(study, SerialExecutor(), progress=False)
        times[name] = (len(study.cases()), time.perf_counter() - wall, time.process_time() - cpu)
    print(f"load average {os.getloadavg()[0]:.2f}")
    print("| grid | cases | wall [s] | CPU [s] |")
    print("|---|---|---|---|")
    for name, (cases, wall, cpu) in times.items():
        print(f"| {name} | {cases} | {wall:.2f} | {cpu:.2f} |")
    added = ("inverse", "sized_table4", "sized_table5")
    new = sum(times[n][2] for n in added)
    old = sum(v[2] for n, v in times.items() if n not in added)
    print(f"CPU of the added grids over the others: {new:.2f} / {old:.2f} = {new / old:.2f}")
    print("(the study runs 9 of sized_table4's cases once: they are inverse cases)")


if __name__ == "__main__":
    main()
