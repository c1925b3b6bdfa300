"""Benchmark: cold and warm start. Each command runs in a fresh Python process; "cold" points
numba at an empty cache directory (``NUMBA_CACHE_DIR``), so every kernel compiles; "warm" runs
the same command again with that cache filled. The package's own cache is left alone.

Commands: ``cargoride --help`` and ``cargoride run --help``; import only; import + one 10 s ISO
``simulate()``; ``cargoride run`` on ``examples/iso8608.toml`` (``--no-plots`` and with plots);
import + a 4-case metrics batch. Targets: ``cargoride --help`` under 1 s warm (the command line
imports the numerics only inside its commands); import plus cached compile (the warm
``simulate()`` line) under 2 s.

Run: ``.venv/bin/python benchmarks/bench_startup.py``
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SIMULATE = (
    "from cargoride.simulation import simulate; from cargoride.presets.paper import "
    "paper_configuration; from cargoride.road import ISO8608Road; "
    "simulate(paper_configuration('A'), ISO8608Road(), 1.0, duration=10.0)"
)
BATCH = (
    "from cargoride.batch import simulate_batch; from cargoride.presets.paper import "
    "paper_configuration; from cargoride.road import ISO8608Road; "
    "simulate_batch(paper_configuration('A'), [ISO8608Road(seed=s) for s in range(4)], 1.0, "
    "duration=10.0, channels='metrics')"
)


INSIDE = (
    "import time; t0 = time.perf_counter(); import cargoride.simulation as s; "
    "from cargoride.presets.paper import paper_configuration; "
    "from cargoride.road import ISO8608Road; t1 = time.perf_counter(); "
    "s.simulate(paper_configuration('A'), ISO8608Road(), 1.0, duration=10.0); "
    "t2 = time.perf_counter(); "
    "s.simulate(paper_configuration('A'), ISO8608Road(), 1.0, duration=10.0); "
    "t3 = time.perf_counter(); "
    "print(t1 - t0, t2 - t1, t3 - t2)"
)


def timed(command: list[str], cache: str) -> float:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    start = time.perf_counter()
    subprocess.run(command, check=True, env=env, cwd=ROOT, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    python = sys.executable
    cli = str(Path(python).with_name("cargoride"))
    out = tempfile.mkdtemp(prefix="cargoride-startup-")
    commands = {
        "cargoride --help": [cli, "--help"],
        "cargoride run --help": [cli, "run", "--help"],
        "import cargoride.simulation": [python, "-c", "import cargoride.simulation"],
        "import + simulate() ISO 10 s": [python, "-c", SIMULATE],
        "import + simulate_batch() 4 cases": [python, "-c", BATCH],
        "cargoride run iso8608.toml --no-plots": [
            cli,
            "run",
            "examples/iso8608.toml",
            "-o",
            out,
            "--overwrite",
            "--no-plots",
        ],
        "cargoride run iso8608.toml (with plots)": [
            cli,
            "run",
            "examples/iso8608.toml",
            "-o",
            out,
            "--overwrite",
        ],
    }
    print(f"{'command':42s} {'cold':>8s} {'warm':>8s}")
    warm_times = {}
    for label, command in commands.items():
        if command[0] == cli and not Path(cli).exists():
            print(f"{label:42s} (no cargoride CLI installed)")
            continue
        with tempfile.TemporaryDirectory(prefix="numba-cache-") as cache:
            cold = timed(command, cache)
            warm_times[label] = warm = min(timed(command, cache) for _ in range(3))
        print(f"{label:42s} {cold:7.2f}s {warm:7.2f}s")
    if "cargoride --help" in warm_times:
        bare = min(timed([python, "-c", "pass"], tempfile.gettempdir()) for _ in range(3))
        help_time = warm_times["cargoride --help"]
        print(
            f"\ncargoride --help warm: {help_time:.2f} s (target < 1 s), {help_time / bare:.1f}x "
            f"a bare interpreter start ({bare:.2f} s)"
        )
    print("\nin one process (interpreter start-up excluded):")
    with tempfile.TemporaryDirectory(prefix="numba-cache-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ("cold", "warm"):
            line = subprocess.run(
                [python, "-c", INSIDE],
                check=True,
                env=env,
                cwd=ROOT,
                capture_output=True,
                text=True,
            ).stdout.split()
            imp, first, second = (float(v) for v in line)
            print(
                f"  {label}: import {imp:.2f} s, first simulate() (compile or cache load) "
                f"{first:.2f} s, import + first = {imp + first:.2f} s, second simulate() "
                f"{1e3 * second:.0f} ms"
            )


if __name__ == "__main__":
    main()
