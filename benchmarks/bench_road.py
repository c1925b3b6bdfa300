"""Benchmark: generation of a two-track ISO 8608 road (profile by inverse FFT, periodic cubic
spline tables) for 125 m (the paper's road) and 10 km. Target: < 5 ms for 125 m.

Run: ``.venv/bin/python benchmarks/bench_road.py``
"""

from __future__ import annotations

from _common import best_time, machine

from cargoride.road import ISO8608Road

WHEELBASE = 3.8


def main() -> None:
    print(f"machine: {machine()}\n")
    print(f"{'length':>8s} {'segments':>9s} {'profile':>10s} {'compile':>10s}")
    for length in (125.0, 10_000.0):
        road = ISO8608Road(k=7.0, speed=12.0, seed=1)
        duration = (length - WHEELBASE) / road.speed
        road.compile(WHEELBASE, duration)
        t_profile, _ = best_time(lambda r=road, L=length: r.profile(L), 20)
        t_compile, compiled = best_time(lambda r=road, d=duration: r.compile(WHEELBASE, d), 20)
        print(
            f"{length:7.0f}m {compiled.table.shape[1]:9d} {1e3 * t_profile:8.2f}ms "
            f"{1e3 * t_compile:8.2f}ms"
        )
    print("(compile = profile + fade-in + spline tables for both tracks, what simulate() uses)")


if __name__ == "__main__":
    main()
