"""Benchmark: one 10 s paper scenario against scipy, SUNDIALS CVODE and numbalsoda, same process.

For each scenario (bump at 1.5 m/s; ISO 8608 k = 7 at 12 m/s; 1 kHz output; 1 A) every solver
integrates the same packed model to the same output grid. Each baseline runs at the loosest
tolerance of a sweep whose error (see ``_common.error``) is no larger than cargoride's at its
default ``rtol = 1e-6``: "equal or better accuracy". The sweep picks the tolerance with the
compiled right-hand side; a numpy-RHS solver then runs once at that tolerance (its error is
printed: the two right-hand sides agree to rounding). Times are the best of a few runs.

An extra, untimed run counts numbalsoda DOP853's right-hand sides, so that its time ratio splits
into calls and cost per call. Then the cost model: nanoseconds per right-hand-side call, for
independent calls and chained as the stages chain them (each on the last one's output), the
stiffness bound of DP5's stability region along the reference trajectory (eigenvalues of a
finite-difference Jacobian every 20 ms), and the lower bound on time it implies for this CPU.

Run: ``.venv/bin/python benchmarks/bench_single.py [--quick]``; ``--quick`` skips the numpy-RHS
Radau and LSODA runs (tens of seconds each).
"""

from __future__ import annotations

import sys
import time

import numpy as np
from _common import (
    SCENARIOS,
    TOLERANCES,
    Problem,
    best_time,
    cargoride_stats,
    error,
    machine,
    numbalsoda_available,
    numbalsoda_calls,
    problem,
    reference,
    run_cargoride,
    run_cvode,
    run_numbalsoda,
    run_scipy,
)
from numba import njit

from cargoride.simulation import simulate
from cargoride.solver.compiler import VectorisingCompiler
from cargoride.solver.kernel import N_DOF, N_STATE, new_work, rhs

# DOPRI5's stability function, R(z) = sum z^k / k! (k <= 5) + z^6 / 600 (Hairer & Wanner IV.2).
STABILITY = np.array([1 / 600, 1 / 120, 1 / 24, 1 / 6, 1 / 2, 1.0, 1.0])


def compiled_baselines(p: Problem):  # type: ignore[no-untyped-def]
    """(label, run(rtol)) of the solvers with a compiled right-hand side."""
    out = [
        ("solve_ivp RK45, numba RHS", lambda r: run_scipy(p, "RK45", "compiled", r)),
        ("solve_ivp LSODA, numba RHS", lambda r: run_scipy(p, "LSODA", "compiled", r)),
        ("solve_ivp Radau, numba RHS", lambda r: run_scipy(p, "Radau", "compiled", r)),
        ("CVODE BDF (scikit-sundae), numba RHS", lambda r: run_cvode(p, r)),
    ]
    if numbalsoda_available():
        out += [
            ("numbalsoda LSODA, cfunc RHS", lambda r: run_numbalsoda(p, "LSODA", r)),
            ("numbalsoda DOP853, cfunc RHS", lambda r: run_numbalsoda(p, "DOP853", r)),
        ]
    return out


def loosest_tolerance(run, ref: np.ndarray, target: float) -> tuple[float, float] | None:  # type: ignore[no-untyped-def]
    """The loosest tolerance of TOLERANCES (tried loose to tight) whose error <= target."""
    for rtol in TOLERANCES:
        try:
            x = run(rtol)
        except Exception:  # a failed run at a loose tolerance: try a tighter one
            continue
        if x.shape == ref.shape and error(x, ref) <= target:
            return rtol, error(x, ref)
    return None


@njit(pipeline_class=VectorisingCompiler)  # not cached: a cached copy could keep an old kernel
def _rhs_loop(states, times, system, repeat):
    work = new_work(system)
    dx = np.empty(N_STATE)
    total = 0.0
    for _ in range(repeat):
        for i in range(states.shape[0]):
            rhs(times[i], states[i], dx, system, work)
            total += dx[N_DOF]
    return total


@njit(pipeline_class=VectorisingCompiler)
def _rhs_chain_loop(states, times, system, repeat):
    """Six calls per state, each on the last one's output (``xs = x + 1e-6 dx``, a stage's
    vector update): the dependent chain the integrator's stages form."""
    work = new_work(system)
    dx = np.empty(N_STATE)
    xs = np.empty(N_STATE)
    total = 0.0
    for _ in range(repeat):
        for i in range(states.shape[0]):
            x = states[i]
            xs[:] = x
            for _stage in range(6):
                rhs(times[i], xs, dx, system, work)
                for m in range(N_STATE):
                    xs[m] = x[m] + 1e-6 * dx[m]
            total += xs[N_DOF]
    return total


def ns_per_rhs(p: Problem, x: np.ndarray, chained: bool = False) -> float:
    """ns per right-hand side on states along ``x``: independent calls (throughput), or
    ``chained`` (latency plus a stage update, as inside the integrator)."""
    states = np.ascontiguousarray(x[::10])
    times = p.t_out[::10].copy()
    loop, calls = (_rhs_chain_loop, 6) if chained else (_rhs_loop, 1)
    loop(states, times, p.system, 1)
    repeat = 50
    best, _ = best_time(lambda: loop(states, times, p.system, repeat), 5)
    return best / (repeat * calls * states.shape[0]) * 1e9


def stability_radius(angle: float) -> float:
    """Largest r with |R(r e^{i angle})| <= 1 along a ray from the origin (DOPRI5)."""
    direction = np.exp(1j * angle)
    r_grid = np.linspace(1e-3, 6.0, 6000)
    inside = np.abs(np.polyval(STABILITY, r_grid * direction)) <= 1.0 + 1e-12
    outside = np.flatnonzero(~inside)
    return float(r_grid[outside[0] - 1]) if outside.size else 6.0


def stiffness_bound(p: Problem, x: np.ndarray, every: int = 20) -> tuple[float, float, float]:
    """(steps per simulated second, median spectral radius [1/s], median stable step [s])."""
    work = new_work(p.system)
    h_stable = []
    radii = []
    f0 = np.empty(N_STATE)
    f1 = np.empty(N_STATE)
    for n in range(0, p.t_out.size, every):
        t, xn = p.t_out[n], x[n].copy()
        rhs(t, xn, f0, p.system, work)
        jac = np.empty((N_STATE, N_STATE))
        for j in range(N_STATE):
            step = 1e-7 * max(1e-3, abs(xn[j]))
            xp = xn.copy()
            xp[j] += step
            rhs(t, xp, f1, p.system, work)
            jac[:, j] = (f1 - f0) / step
        eig = np.linalg.eigvals(jac)
        eig = eig[np.abs(eig) > 1e-6]
        limits = [stability_radius(np.angle(e)) / abs(e) for e in eig if e.real < 0 or True]
        h_stable.append(min(min(limits), p.h_max))
        radii.append(float(np.max(np.abs(eig))))
    h_stable_arr = np.array(h_stable)
    return float(np.mean(1.0 / h_stable_arr)), float(np.median(radii)), float(np.median(h_stable))


def main() -> None:
    quick = "--quick" in sys.argv
    print(f"machine: {machine()}\n")
    for name, road in SCENARIOS.items():
        p = problem(name, road)
        ref = reference(p)
        run_cargoride(p)
        t_ours, x_ours = best_time(lambda p=p: run_cargoride(p), 20)
        target = error(x_ours, ref)
        stats = cargoride_stats(p)
        simulate(p.model, road, 1.0, duration=p.duration)
        t_simulate, _ = best_time(
            lambda road=road, p=p: simulate(p.model, road, 1.0, duration=p.duration), 10
        )
        radau = run_scipy(p, "Radau", "compiled", 1e-10)
        print(f"== {name}, 10 s, 1 kHz output, 1 A ==")
        print(f"reference DP5 rtol 1e-11 vs scipy Radau rtol 1e-10: {error(radau, ref):.1e}")
        print(
            f"cargoride DP5 rtol 1e-6: {1e3 * t_ours:.2f} ms (states at 1 kHz), simulate() "
            f"{1e3 * t_simulate:.2f} ms (all channels, Dataset); error {target:.2e}; "
            f"{int(stats[1])} steps, {int(stats[2])} rejected, {int(stats[3])} RHS calls"
        )
        rows = []
        numpy_solvers = ["RK45"] if quick else ["RK45", "LSODA", "Radau"]
        for method in numpy_solvers:
            found = loosest_tolerance(
                lambda r, m=method, p=p: run_scipy(p, m, "compiled", r), ref, target
            )
            if found is None:
                rows.append((f"solve_ivp {method}, numpy RHS", None, None, None))
                continue
            # the numpy RHS rounds differently: go tighter until its own run is accurate enough
            for rtol in TOLERANCES[TOLERANCES.index(found[0]) :]:
                t, x = best_time(lambda m=method, r=rtol, p=p: run_scipy(p, m, "numpy", r), 1)
                if error(x, ref) <= target:
                    break
            rows.append((f"solve_ivp {method}, numpy RHS", rtol, error(x, ref), t))
        for label, run in compiled_baselines(p):
            found = loosest_tolerance(run, ref, target)
            if found is None:
                rows.append((label, None, None, None))
                continue
            rtol, err = found
            t, _ = best_time(lambda run=run, r=rtol: run(r), 5)
            rows.append((label, rtol, err, t))
        print(f"{'solver':40s} {'rtol':>7s} {'error':>9s} {'time':>10s} {'cargoride x':>12s}")
        print(
            f"{'cargoride dopri5 (compiled loop)':40s} {1e-6:7.0e} {target:9.2e} "
            f"{1e3 * t_ours:8.2f}ms {1.0:12.1f}"
        )
        for label, rtol, err, t in rows:
            if t is None:
                print(f"{label:40s} no tolerance in the sweep reached the accuracy")
                continue
            print(f"{label:40s} {rtol:7.0e} {err:9.2e} {1e3 * t:8.1f}ms {t / t_ours:12.1f}")
        compiled = [r for r in rows if r[3] is not None and "numpy" not in r[0]]
        fastest = min(compiled, key=lambda r: r[3])
        numpy_rk45 = next(r for r in rows if r[0] == "solve_ivp RK45, numpy RHS")
        print(
            f"ratio to solve_ivp RK45 numpy RHS: {numpy_rk45[3] / t_ours:.0f}x (integration), "
            f"{numpy_rk45[3] / t_simulate:.0f}x (simulate() end to end)"
        )
        print(
            f"ratio to the fastest other compiled solver ({fastest[0]}): {fastest[3] / t_ours:.2f}x"
        )
        dop853 = next((r for r in rows if r[0].startswith("numbalsoda DOP853")), None)
        if dop853 is not None and dop853[1] is not None:
            calls = numbalsoda_calls(p, "DOP853", dop853[1])
            print(
                f"numbalsoda DOP853 makes {calls} RHS calls ({calls / stats[3]:.2f}x cargoride's), "
                f"{1e9 * dop853[3] / calls:.0f} ns per call all in (cargoride "
                f"{1e9 * t_ours / stats[3]:.0f} ns)"
            )
        ns = ns_per_rhs(p, x_ours)
        ns_chained = ns_per_rhs(p, x_ours, chained=True)
        steps_per_s, radius, h_stable = stiffness_bound(p, ref)
        min_steps = steps_per_s * p.duration
        bound = min_steps * 6 * ns * 1e-9
        overhead = (t_ours - stats[3] * ns * 1e-9) / stats[1] * 1e9
        print("cost model:")
        print(
            f"  right-hand side: {ns:.0f} ns per call ({int(stats[3])} calls = "
            f"{stats[3] * ns * 1e-6:.2f} ms of {1e3 * t_ours:.2f} ms); "
            f"{overhead:.0f} ns per step outside it"
        )
        print(
            f"  chained as the stages chain it (each call on the last one's output, with a "
            f"stage's vector update): {ns_chained:.0f} ns per call"
        )
        print(
            f"  spectral radius of the Jacobian (median): {radius:.0f} 1/s; stable DP5 step "
            f"(median, capped at h_max {1e3 * p.h_max:.2f} ms): {1e3 * h_stable:.2f} ms"
        )
        print(
            f"  steps: {stats[1] / p.duration:.0f} per simulated s taken, {steps_per_s:.0f} "
            f"per s needed by the stability bound ({stats[1] / min_steps:.2f}x)"
        )
        print(
            f"  lower bound (stable steps x 6 RHS x {ns:.0f} ns): {1e3 * bound:.2f} ms; "
            f"cargoride is {t_ours / bound:.2f}x the bound\n"
        )


if __name__ == "__main__":
    start = time.perf_counter()
    main()
    print(f"(benchmark ran {time.perf_counter() - start:.0f} s)")
