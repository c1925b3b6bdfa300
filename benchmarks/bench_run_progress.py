"""Benchmark: the cost of ``cargoride run``'s status line while it writes its files.

One long run (300 s at 1 kHz on an ISO 8608 road, layout A's three items) is simulated once;
then :func:`cargoride.cli.run.write_outputs` (results.nc, summary.csv, cargo metrics, the five
plots) is timed with the status line (a rich ``Console.status`` on a console forced to be a
terminal, its spinner thread refreshing, each step updating it) and with a no-op step,
``--rounds`` times each, the two alternating which goes first; the best time of each and their
ratio are printed, in CPU time of the process (all threads, the spinner's included) and in
wall-clock time.

Run: ``.venv/bin/python benchmarks/bench_run_progress.py [--duration 300] [--rounds 3]``.
"""

from __future__ import annotations

import argparse
import io
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.text import Text

from cargoride.cli.run import write_outputs
from cargoride.scenario import scenario_from_dict


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=300.0, help="simulated time [s]")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    spec = scenario_from_dict(
        {
            "duration": args.duration,
            "sample_rate": 1000.0,
            "current": 0.5,
            "road": {"type": "iso8608", "class": "C", "speed": 20.0},
        }
    )
    result = spec.run()
    times: dict[str, list[tuple[float, float]]] = {"status line": [], "no output": []}
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder)
        for round_ in range(args.rounds):
            for name in list(times)[:: 1 if round_ % 2 else -1]:  # alternate: no order bias
                start = (time.process_time(), time.perf_counter())
                if name == "status line":
                    console = Console(file=io.StringIO(), force_terminal=True, width=80)
                    with console.status(Text("writing results.nc ...")) as status:
                        write_outputs(
                            spec, result, out, True, lambda w: status.update(Text(f"{w} ..."))
                        )
                else:
                    write_outputs(spec, result, out, True, lambda w: None)
                end = (time.process_time(), time.perf_counter())
                times[name].append((end[0] - start[0], end[1] - start[1]))
    for name, runs in times.items():
        print(f"{name}, each round (CPU, wall-clock) [s]: "
              + ", ".join(f"({c:.2f}, {w:.2f})" for c, w in runs))  # fmt: skip
    for clock, which in (("CPU", 0), ("wall-clock", 1)):
        best = {name: min(t[which] for t in runs) for name, runs in times.items()}
        print(
            f"{clock}: "
            + ", ".join(f"{n} {s:.2f} s" for n, s in best.items())
            + f" (best of {args.rounds}); ratio {best['status line'] / best['no output']:.3f}"
        )


if __name__ == "__main__":
    main()
