"""Benchmark: the full 10-record identification (2 frequencies x 5 currents, paper §2).

Times ``fit_records`` on one worker, then on two threads (the compiled kernel runs without the
Python lock) and on two processes, in this process, and prints the ratios to the one-worker run.
Target: the two-worker fit under 60 s on the 2-core development machine.

Run: ``.venv/bin/python benchmarks/bench_identification.py``
"""

from __future__ import annotations

import time

from cargoride.damper.identify import FitOptions, fit_records
from cargoride.damper.rig import run_programme
from cargoride.presets.paper_damper import PROTOTYPE_RECORDS, paper_reference_damper


def main() -> None:
    records = run_programme(paper_reference_damper(), **PROTOTYPE_RECORDS)  # type: ignore[arg-type]
    fit_records(records[:2], FitOptions(workers=1, maxiter=2, joint=False))  # compile / warm up
    timings = {}
    for label, options in (
        ("1 worker", FitOptions(workers=1)),
        ("2 threads", FitOptions(workers=2, parallel="threads")),
        ("2 processes", FitOptions(workers=2, parallel="processes")),
    ):
        start = time.perf_counter()
        result = fit_records(records, options)
        timings[label] = time.perf_counter() - start
        print(
            f"{label:12s} {timings[label]:6.1f} s   mean NRMSE {100 * result.nrmse.mean():.3f} %"
            f"   {result.evaluations} record simulations"
        )
    base = timings["1 worker"]
    for label in ("2 threads", "2 processes"):
        print(f"ratio {label} / 1 worker: {timings[label] / base:.3f}")


if __name__ == "__main__":
    main()
