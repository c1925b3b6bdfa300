"""Benchmark: the quarter car of Baig's bump benchmark (tests/test_quarter_car.py), runs/s.

The four cases of the peer table (passive-off, passive-on, on-off and continuous skyhook at a
20 kHz sample-and-hold, 2.5 s, 5 kHz output) through :func:`simulate_quarter_car`, then the
cost of one right-hand-side call of the lumped car against the truck's in the same process:
the car runs on the truck's kernel (docs/quarter_car.md), so a call costs the same. Times are
the best of a few runs; on a loaded machine only the ratios and step counts mean anything.
Writes ``docs/figures/quarter_car_bump.png``: the four peer cases over time.

Run: ``.venv/bin/python benchmarks/bench_quarter_car.py``.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from _common import best_time, machine  # noqa: E402
from numba import njit  # noqa: E402

from cargoride.control import ControlLaw  # noqa: E402
from cargoride.presets.baig import baig_quarter_car  # noqa: E402
from cargoride.presets.paper import paper_configuration  # noqa: E402
from cargoride.quarter_car import simulate_quarter_car  # noqa: E402
from cargoride.road import HaversineBumpRoad, ISO8608Road  # noqa: E402
from cargoride.simulation import simulate  # noqa: E402
from cargoride.solver.case import prepare_case  # noqa: E402
from cargoride.solver.kernel import N_STATE, new_work, rhs  # noqa: E402

FIGURE = Path(__file__).resolve().parents[1] / "docs" / "figures" / "quarter_car_bump.png"
ROAD = HaversineBumpRoad(height=0.05, length=1.0, speed=12.5, distance=6.25)
CASES = {
    "passive-off": (0.0, None),
    "passive-on": (2.0, None),
    "on-off skyhook 20 kHz": (0.0, ControlLaw("skyhook", rate=20_000.0)),
    "continuous skyhook 20 kHz": (0.0, ControlLaw("skyhook_continuous", 2.0, rate=20_000.0)),
    "on-off skyhook 1 kHz": (0.0, ControlLaw("skyhook", rate=1000.0)),
}


@njit(cache=True)
def _rhs_loop(system: np.ndarray, calls: int) -> float:
    """``calls`` right-hand sides in a compiled loop, each on the last one's rates."""
    x = np.zeros(N_STATE)
    dx = np.zeros(N_STATE)
    work = new_work(system)
    for i in range(calls):
        x[1 + i % 7] = 1e-9 * dx[10 + i % 7]  # a dependency: no call is hoisted
        rhs(0.1 + 1e-6 * i, x, dx, system, work)
    return dx[10]


def rhs_time(system: np.ndarray, calls: int = 2_000_000) -> float:
    """Seconds per right-hand-side call (best of 5 compiled loops of ``calls``)."""
    _rhs_loop(system, 10)
    return best_time(lambda: _rhs_loop(system, calls), repeat=5)[0] / calls


def main() -> None:
    print(machine())
    print(f"load average {os.getloadavg()[0]:.2f} (1 min)")
    car = baig_quarter_car()
    runs = {}
    header = ("case", "time [s]", "runs/s", "steps", "rejected", "rhs calls")
    print("\n{:28s} {:>9s} {:>7s} {:>7s} {:>9s} {:>10s}".format(*header))
    for name, (voltage, law) in CASES.items():

        def run(voltage: float = voltage, law: ControlLaw | None = law):  # type: ignore[no-untyped-def]
            return simulate_quarter_car(
                car, ROAD, voltage, control=law, duration=2.5, sample_rate=5000.0,
                initial_current=0.0,
            )  # fmt: skip

        run()  # compile, warm up
        elapsed, data = best_time(run, repeat=10)
        runs[name] = data
        a = data.attrs
        print(
            f"{name:28s} {elapsed:9.4f} {1 / elapsed:7.1f} {a['steps']:7d} "
            f"{a['rejected_steps']:9d} {a['rhs_calls']:10d}"
        )
    quarter = prepare_case(car.assemble(), ROAD, 0.0, duration=2.5).system
    truck = prepare_case(paper_configuration("A"), ISO8608Road(seed=1), 1.0, duration=2.5).system
    simulate(paper_configuration("A"), ISO8608Road(seed=1), 1.0, duration=0.1)  # compile
    t_quarter, t_truck = rhs_time(quarter), rhs_time(truck)
    print(
        f"\nright-hand side: quarter car {1e9 * t_quarter:.0f} ns, truck {1e9 * t_truck:.0f} ns "
        f"per call (ratio {t_quarter / t_truck:.2f})"
    )
    plot(runs)
    print(f"figure written to {FIGURE}")


def plot(runs: dict) -> None:  # type: ignore[type-arg]
    """Sprung heave and acceleration, damper stroke and force of the four peer cases."""
    panels = (
        ("z_s", 1e3, "heave z_s [mm]"),
        ("a_s", 1.0, "accel. a_s [m/s$^2$]"),
        ("stroke", 1e3, "stroke z_s - z_u [mm]"),
        ("force", 1.0, "damper force [N]"),
    )
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 9), sharex=True)
    for ax, (name, scale, label) in zip(axes, panels, strict=True):
        for case in list(CASES)[:4]:
            data = runs[case]
            ax.plot(data.time, scale * data[name], lw=1.0, label=case.removesuffix(" 20 kHz"))
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].plot(runs["passive-off"].time, 1e3 * runs["passive-off"].road, "k--", lw=0.8,
                 label="road")  # fmt: skip
    axes[0].legend(fontsize=8, ncol=3)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title("Baig's quarter car over a haversine bump 0.05 m x 1.0 m at 45 km/h")
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
