"""Benchmark: the full 10-record identification (2 frequencies x 5 currents, paper §2).

Times ``fit_records`` on one worker, on two threads (the compiled kernel runs without the
Python lock) and on two processes, in this process, alternating the three ``--repeat`` times
and keeping the fastest of each (the machine may be shared); prints the ratios to the
one-worker run and the load average, so that a noisy measurement shows itself.
Target: the two-worker fit under 60 s on the 2-core development machine.

Run: ``.venv/bin/python benchmarks/bench_identification.py [--repeat N]``
"""

from __future__ import annotations

import argparse
import os
import time

from cargoride.damper.identify import FitOptions, fit_records
from cargoride.damper.rig import run_programme
from cargoride.presets.paper_damper import PROTOTYPE_RECORDS, paper_reference_damper

SETTINGS = {
    "1 worker": FitOptions(workers=1),
    "2 threads": FitOptions(workers=2, parallel="threads"),
    "2 processes": FitOptions(workers=2, parallel="processes"),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=2, help="runs of each setting")
    repeat = parser.parse_args().repeat
    records = run_programme(paper_reference_damper(), **PROTOTYPE_RECORDS)  # type: ignore[arg-type]
    fit_records(records[:2], FitOptions(workers=1, maxiter=2, joint=False))  # compile / warm up
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    best: dict[str, float] = {}
    for run in range(repeat):
        for label, options in SETTINGS.items():
            start, cpu = time.perf_counter(), time.process_time()
            result = fit_records(records, options)
            wall = time.perf_counter() - start
            cpu = time.process_time() - cpu
            best[label] = min(best.get(label, wall), wall)
            print(
                f"run {run + 1} {label:12s} {wall:6.1f} s wall, {cpu:6.1f} s CPU in this process"
                f"   mean NRMSE {100 * result.nrmse.mean():.3f} %"
                f"   {result.evaluations} record simulations"
            )
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    base = best["1 worker"]
    for label in ("2 threads", "2 processes"):
        print(f"ratio {label} / 1 worker (fastest runs): {best[label] / base:.3f}")


if __name__ == "__main__":
    main()
