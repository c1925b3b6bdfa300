"""Benchmark: how time grows with simulated duration, batch size and the number of channels kept.

- duration: one ISO k = 7 scenario of 10 .. 1000 s, metrics only, one core (road generation
  included, and shown apart);
- batch size: 1 .. 4096 ten-second ISO scenarios (seeds 0..n-1), metrics only, on one core
  and on two (threads pinned, as in ``bench_batch.py``);
- channels: 64 ten-second ISO scenarios keeping metrics only, 1, 8 or every channel.

Prints the tables and the log-log slopes (target: 1 +- 0.1 for duration and batch size) and
writes ``docs/figures/performance_duration.png`` and ``docs/figures/performance_batch.png``.

Run: ``.venv/bin/python benchmarks/bench_growth.py [--quick]``
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from _common import CURRENT, best_time, machine, pin_threads  # noqa: E402

from cargoride.batch import simulate_batch  # noqa: E402
from cargoride.presets.paper import paper_configuration  # noqa: E402
from cargoride.road import ISO8608Road  # noqa: E402

FIGURES = Path(__file__).resolve().parents[1] / "docs" / "figures"
WHEELBASE = 3.8


def slope(x: list[float], y: list[float]) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def duration_growth(config, durations):  # type: ignore[no-untyped-def]
    rows = []
    for duration in durations:
        road = ISO8608Road(seed=1)
        # best of more runs where a run is short and the shared machine's noise is largest
        repeat = 9 if duration <= 30 else 3 if duration <= 300 else 1
        t_road, _ = best_time(lambda d=duration, r=road: r.compile(WHEELBASE, d), repeat)
        t_all, _ = best_time(
            lambda d=duration, r=road: simulate_batch(
                config, r, CURRENT, duration=d, channels="metrics", workers=1
            ),
            repeat,
        )
        rows.append((duration, t_all, t_road))
        print(f"{duration:8.0f} s {t_all:9.3f} s {t_road:9.3f} s {t_all / duration * 1e3:9.2f} ms")
    return rows


def batch_growth(config, sizes, cores: int):  # type: ignore[no-untyped-def]
    """Time of metrics-only batches of each size on ``cores`` cores (threads pinned)."""
    pin_threads(set(range(cores)))
    rows = []
    for n in sizes:
        roads = [ISO8608Road(seed=s) for s in range(n)]
        # best of more runs where a run is short and the shared machine's noise is largest
        repeat = 9 if n <= 16 else 3 if n <= 256 else 1
        t, _ = best_time(
            lambda r=roads: simulate_batch(
                config, r, CURRENT, duration=10.0, channels="metrics", workers=cores
            ),
            repeat,
        )
        rows.append((n, t))
        print(f"{cores:6d} {n:8d} {t:9.3f} s {n / t:9.1f} /s")
    pin_threads(set(range(os.cpu_count() or 1)))
    return rows


def channel_growth(config, n: int):  # type: ignore[no-untyped-def]
    roads = [ISO8608Road(seed=s) for s in range(n)]
    # the first time-history batch loads its compiled loop and starts numba's thread pool
    simulate_batch(config, roads[:2], CURRENT, duration=0.1, channels=["z_p"])
    rows = []
    for label, channels in (
        ("metrics only", "metrics"),
        ("1 channel (z_p)", ["z_p"]),
        (
            "8 channels",
            [
                "z_p",
                "theta_p",
                "phi_p",
                "z_c",
                "damper_force",
                "damper_stroke",
                "item_acceleration",
                "tyre_force",
            ],
        ),
        ("all channels", None),
    ):
        # best of two: the first run with histories also pays the first touch of its arrays
        # (about 320 MB for all channels of 64 cases)
        t, out = best_time(
            lambda c=channels: simulate_batch(config, roads, CURRENT, duration=10.0, channels=c), 2
        )
        histories = sum(1 for v in out.data.data_vars.values() if "time" in v.dims)
        rows.append((label, histories, t, out.data.nbytes / 1e6))
        print(f"{label:18s} {histories:9d} {t:9.2f} s {out.data.nbytes / 1e6:10.1f} MB")
        del out
    return rows


def plot(rows, x_label, y_label, path, reference_slope_from=0, extra=None, label="measured"):  # type: ignore[no-untyped-def]
    x = np.array([r[0] for r in rows], dtype=float)
    y = np.array([r[1] for r in rows], dtype=float)
    fig, ax = plt.subplots(figsize=(5.5, 4.0), constrained_layout=True)
    ax.loglog(x, y, "o-", color="#1f77b4", label=f"{label} (slope {slope(list(x), list(y)):.2f})")
    if extra is not None:
        label, values = extra
        ax.loglog(x, values, "s:", color="#ff7f0e", label=label)
    i = reference_slope_from
    ax.loglog(x, y[i] * x / x[i], "--", color="grey", label="slope 1 (linear)")
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    quick = "--quick" in sys.argv
    config = paper_configuration("A")
    simulate_batch(config, [ISO8608Road(seed=0)] * 2, CURRENT, duration=1.0, channels="metrics")
    simulate_batch(config, [ISO8608Road(seed=0)] * 2, CURRENT, duration=1.0, channels=["z_p"])
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.1f}\n")
    durations = [10.0, 30.0, 100.0, 300.0] if quick else [10.0, 30.0, 100.0, 300.0, 1000.0]
    print(f"{'duration':>10s} {'time':>11s} {'road':>11s} {'per sim. s':>12s}")
    d_rows = duration_growth(config, durations)
    print(f"log-log slope, time vs duration: {slope(durations, [r[1] for r in d_rows]):.3f}\n")
    sizes = [1, 4, 16, 64, 256, 1024] if quick else [1, 4, 16, 64, 256, 1024, 4096]
    print(f"{'cores':>6s} {'cases':>8s} {'time':>11s} {'rate':>11s}")
    one_core = batch_growth(config, sizes, 1)
    b_rows = batch_growth(config, sizes, 2)
    for label, rows in (("one core", one_core), ("two cores", b_rows)):
        all_slope = slope(sizes, [r[1] for r in rows])
        big = [r for r in rows if r[0] >= 16]
        big_slope = slope([r[0] for r in big], [r[1] for r in big])
        print(
            f"log-log slope, time vs batch size, {label}: {all_slope:.3f} (1 ..), "
            f"{big_slope:.3f} (16 ..)"
        )
    print("(on two cores a batch of one case leaves the second core idle)\n")
    print(f"{'kept':18s} {'histories':>9s} {'time':>11s} {'result':>10s}")
    channel_growth(config, 16 if quick else 64)
    FIGURES.mkdir(parents=True, exist_ok=True)
    plot(
        d_rows,
        "simulated duration [s]",
        "wall time, one core [s]",
        FIGURES / "performance_duration.png",
        extra=("of which road generation (Python)", [r[2] for r in d_rows]),
    )
    two_cores = [r[1] for r in b_rows]
    plot(
        one_core,
        "batch size [scenarios of 10 s]",
        "wall time [s]",
        FIGURES / "performance_batch.png",
        reference_slope_from=len(one_core) - 1,
        extra=(f"two cores (slope {slope(sizes, two_cores):.2f})", two_cores),
        label="one core",
    )
    print(f"\nfigures written to {FIGURES}/performance_duration.png, performance_batch.png")


if __name__ == "__main__":
    main()
