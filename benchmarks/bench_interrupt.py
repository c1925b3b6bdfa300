"""Benchmark: the cost of the Ctrl-C abort flag (one load per step) and of the helper thread.

Two measurements:

1. In this process: the paper scenarios (bump; ISO k = 7; 10 s, 1 kHz) through
   :func:`cargoride.simulation.simulate` (the call on the helper thread, the SIGINT handler
   installed) against the bare compiled :func:`~cargoride.solver.dopri5.integrate` (no
   thread, no handler) of the same case, and a 64-case metrics-only batch on one thread; both
   poll the flag, so this is the cost of the thread hop and the handler.
2. With ``--baseline SRC`` (the ``src`` folder of a checkout before the flag, e.g. a ``git
   worktree``): the bare ``integrate`` of each scenario timed in child processes, this
   checkout's and the baseline's alternating (``--rounds``), best time of each; the ratio is
   the flag's polling cost.

Run: ``.venv/bin/python benchmarks/bench_interrupt.py [--baseline ../before/src]``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

CHILD = """
import sys, time
sys.path.insert(0, {bench!r})
from _common import SCENARIOS, best_time, problem, run_cargoride
for name, road in SCENARIOS.items():
    p = problem(name, road)
    run_cargoride(p)
    print(name, best_time(lambda: run_cargoride(p), 5)[0])
"""


def in_process() -> None:
    from _common import SCENARIOS, best_time, problem, run_cargoride

    from cargoride.batch import simulate_batch
    from cargoride.presets.paper import paper_configuration
    from cargoride.road import ISO8608Road
    from cargoride.simulation import simulate

    config = paper_configuration("A")
    for name, road in SCENARIOS.items():
        p = problem(name, road)
        run_cargoride(p)
        bare, _ = best_time(lambda: run_cargoride(p), 5)  # noqa: B023
        simulate(config, road, 1.0, duration=10.0, sample_rate=1000.0)
        full, _ = best_time(
            lambda: simulate(config, road, 1.0, duration=10.0, sample_rate=1000.0),  # noqa: B023
            5,
        )
        print(f"{name}: integrate {bare * 1e3:.1f} ms, simulate (thread, handler) "
              f"{full * 1e3:.1f} ms")  # fmt: skip
    roads = [ISO8608Road(k=7.0, speed=12.0, seed=s) for s in range(64)]
    simulate_batch(config, roads[:2], 1.0, duration=1.0, channels="metrics", workers=1)
    batch, _ = best_time(
        lambda: simulate_batch(config, roads, 1.0, duration=2.0, channels="metrics", workers=1),
        3,
    )
    print(f"64-case metrics batch, 2 s each, 1 thread: {batch:.2f} s")


def against(baseline: Path, rounds: int) -> None:
    bench = str(Path(__file__).resolve().parent)
    here = str(Path(__file__).resolve().parents[1] / "src")
    best: dict[str, dict[str, float]] = {"this": {}, "baseline": {}}
    for _ in range(rounds):
        for label, src in (("this", here), ("baseline", str(baseline))):
            env = dict(os.environ, PYTHONPATH=src)
            out = subprocess.run([sys.executable, "-c", CHILD.format(bench=bench)], env=env,
                                 capture_output=True, text=True, check=True).stdout  # fmt: skip
            for line in out.splitlines():
                name, seconds = line.rsplit(" ", 1)
                best[label][name] = min(best[label].get(name, float("inf")), float(seconds))
    for name, seconds in best["this"].items():
        before = best["baseline"][name]
        print(f"{name}: with the flag {seconds * 1e3:.1f} ms, before {before * 1e3:.1f} ms, "
              f"ratio {seconds / before:.3f}")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, help="src folder of a checkout before")
    parser.add_argument("--rounds", type=int, default=4)
    options = parser.parse_args()
    in_process()
    if options.baseline is not None:
        against(options.baseline, options.rounds)


if __name__ == "__main__":
    main()
