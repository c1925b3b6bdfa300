"""Shared set-up of the performance benchmarks: the paper scenarios, the reference solution,
the error measure and the baseline solvers (scipy, SUNDIALS CVODE, numbalsoda).

Every solver integrates the same packed model (:func:`cargoride.solver.system.pack_system`)
from the same initial state to the same 1 kHz output grid, piecewise between the road's
breakpoints. Accuracy is the largest error over time of the 20 mechanical states (coordinates
and rates), each divided by that state's peak in the reference solution: a tight compiled
DP5 run (``rtol = 1e-11``, absolute tolerances x 1e-4), itself checked against scipy Radau.
"""

from __future__ import annotations

import os
import platform
import resource
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from cargoride.presets.paper import paper_configuration
from cargoride.road import BumpRoad, ISO8608Road, Road
from cargoride.solver.case import output_times, prepare_case
from cargoride.solver.dopri5 import integrate, solver_settings
from cargoride.solver.kernel import N_STATE, WORK_SIZE, new_work, rhs
from cargoride.solver.reference import solve_scipy
from cargoride.solver.system import default_atol
from cargoride.vehicle.assembly import VehicleModel, build_model

DURATION = 10.0
SAMPLE_RATE = 1000.0
CURRENT = 1.0  # [A], the middle of the paper's 0..2 A range
SCENARIOS: dict[str, Road] = {
    "bump 1.5 m/s": BumpRoad(),
    "ISO k=7 12 m/s": ISO8608Road(k=7.0, speed=12.0, seed=0),
}
TOLERANCES = (1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 1e-9, 1e-10)


@dataclass
class Problem:
    """One packed scenario with everything a solver needs."""

    name: str
    model: VehicleModel
    system: np.ndarray
    x0: np.ndarray
    t_out: np.ndarray
    duration: float
    h_max: float
    breakpoints: np.ndarray


def problem(
    name: str,
    road: Road,
    duration: float = DURATION,
    current: float = CURRENT,
    model: VehicleModel | None = None,
) -> Problem:
    """The scenario ``road`` prepared as :func:`cargoride.simulation.simulate` prepares it."""
    case = prepare_case(
        model or build_model(paper_configuration("A")), road, current, duration=duration
    )
    return Problem(
        name,
        case.model,
        case.system,
        case.x0,
        output_times(duration, SAMPLE_RATE),
        duration,
        case.h_max,
        case.breakpoints,
    )


def run_cargoride(p: Problem, rtol: float = 1e-6, atol_scale: float = 1.0) -> np.ndarray:
    """cargoride's compiled DP5(4): the states at the output times."""
    x, stats, _ = integrate(
        p.system,
        p.x0,
        p.t_out,
        solver_settings(p.duration, rtol, p.h_max),
        default_atol(atol_scale),
        p.breakpoints,
    )
    if stats[0] != 0:
        raise RuntimeError(f"cargoride failed: status {stats[0]}")
    return x


def cargoride_stats(p: Problem, rtol: float = 1e-6) -> np.ndarray:
    return integrate(
        p.system,
        p.x0,
        p.t_out,
        solver_settings(p.duration, rtol, p.h_max),
        default_atol(rtol / 1e-6),
        p.breakpoints,
    )[1]


def reference(p: Problem) -> np.ndarray:
    """The tight reference solution (DP5, rtol 1e-11, absolute tolerances x 1e-4)."""
    return run_cargoride(p, 1e-11, 1e-4)


def error(x: np.ndarray, ref: np.ndarray) -> float:
    """Largest error of the 20 mechanical states, each relative to its peak in ``ref``."""
    scale = np.max(np.abs(ref[:, :20]), axis=0)
    scale = np.where(scale > 0, scale, 1.0)
    return float(np.max(np.abs(x[:, :20] - ref[:, :20]) / scale))


def pieces(p: Problem) -> list[tuple[float, float, np.ndarray]]:
    """(start, end, output times in [start, end)) between breakpoints; the last piece is closed."""
    edges = [0.0, *[float(b) for b in p.breakpoints if 0 < b < p.duration], p.duration]
    out = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        last = b >= p.duration
        mask = (p.t_out >= a) & ((p.t_out <= b) if last else (p.t_out < b))
        out.append((a, b, p.t_out[mask]))
    return out


def piece_times(a: float, b: float, t_eval: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Output times for a solver that starts at ``a`` and stops at ``b``, and where in them the
    requested ``t_eval`` are (an output within 1e-9 s of ``a`` is taken at ``a``)."""
    inner = t_eval[t_eval > a + 1e-9]
    times = np.concatenate([[a], inner])
    if times[-1] < b - 1e-9:
        times = np.append(times, b)
    at_start = np.zeros(t_eval.size - inner.size, dtype=int)  # outputs taken at a
    return times, np.concatenate([at_start, 1 + np.arange(inner.size)])


def run_scipy(p: Problem, method: str, rhs_kind: str, rtol: float) -> np.ndarray:
    sol = solve_scipy(
        p.system,
        p.x0,
        p.t_out,
        p.duration,
        method=method,
        rtol=rtol,
        atol=default_atol(rtol / 1e-6),
        max_step=p.h_max,
        breakpoints=p.breakpoints,
        rhs_kind=rhs_kind,
    )
    if sol.status != 0:
        raise RuntimeError(sol.message)
    return sol.y.T


def run_cvode(p: Problem, rtol: float) -> np.ndarray:
    """SUNDIALS CVODE (BDF, dense direct solver, finite-difference Jacobian), compiled RHS."""
    from sksundae.cvode import CVODE

    work = new_work(p.system)
    system = p.system

    def f(t: float, y: np.ndarray, yp: np.ndarray) -> None:
        rhs(t, y, yp, system, work)

    atol = default_atol(rtol / 1e-6)
    x = p.x0.copy()
    rows = []
    for a, b, t_eval in pieces(p):
        solver = CVODE(
            f, method="BDF", rtol=rtol, atol=atol, max_step=p.h_max, max_num_steps=1_000_000
        )
        times, where = piece_times(a, b, t_eval)
        sol = solver.solve(times, x)
        if not sol.success:
            raise RuntimeError(sol.message)
        y = np.asarray(sol.y)
        rows.append(y[where])
        x = y[-1].copy()
    return np.vstack(rows)


_NUMBALSODA: dict[tuple[int, bool], int] = {}


def _numbalsoda_rhs(n_system: int, counting: bool = False) -> int:
    """A C callback for numbalsoda: the compiled kernel on (system, work) packed in ``data``;
    ``counting`` adds one to the last element of ``data`` per call (for an untimed run)."""
    if (n_system, counting) not in _NUMBALSODA:
        from numba import carray, cfunc
        from numbalsoda import lsoda_sig

        n_work = WORK_SIZE
        n_total = n_system + n_work + (1 if counting else 0)

        @cfunc(lsoda_sig)
        def f(t, u, du, data):  # type: ignore[no-untyped-def]
            d = carray(data, (n_total,))
            work = d[n_system : n_system + n_work]
            rhs(t, carray(u, (N_STATE,)), carray(du, (N_STATE,)), d[:n_system], work)
            if counting:
                d[n_total - 1] += 1.0

        _NUMBALSODA[n_system, counting] = f
    return _NUMBALSODA[n_system, counting]


def numbalsoda_available() -> bool:
    try:
        import numbalsoda  # noqa: F401
    except ImportError:
        return False
    return True


def _numbalsoda(p: Problem, method: str, rtol: float, counting: bool) -> tuple[np.ndarray, int]:
    import numbalsoda

    f = _numbalsoda_rhs(p.system.size, counting)
    data = np.concatenate([p.system, new_work(p.system), [0.0] if counting else []])
    solve = numbalsoda.lsoda if method == "LSODA" else numbalsoda.dop853
    x = p.x0.copy()
    rows = []
    for a, b, t_eval in pieces(p):
        times, where = piece_times(a, b, t_eval)
        kwargs = {"rtol": rtol, "atol": 1e-9 * rtol / 1e-6}
        if method == "LSODA":
            kwargs["mxstep"] = 10_000_000
        usol, ok = solve(f.address, x, times, data=data, **kwargs)  # type: ignore[attr-defined]
        if not ok:
            raise RuntimeError(f"numbalsoda {method} failed")
        rows.append(usol[where])
        x = usol[-1].copy()
    return np.vstack(rows), int(data[-1]) if counting else 0


def run_numbalsoda(p: Problem, method: str, rtol: float) -> np.ndarray:
    """numbalsoda's LSODA or DOP853 (compiled Fortran/C++), the compiled kernel as C callback:
    the states at the output times."""
    return _numbalsoda(p, method, rtol, False)[0]


def numbalsoda_calls(p: Problem, method: str, rtol: float) -> int:
    """How many right-hand sides :func:`run_numbalsoda` evaluates (an untimed, counting run)."""
    return _numbalsoda(p, method, rtol, True)[1]


def best_time(
    fn: Callable[[], object],
    repeat: int,
    budget: float = 20.0,
    clock: Callable[[], float] = time.perf_counter,
) -> tuple[float, object]:
    """Shortest of ``repeat`` timed calls (fewer if the calls exceed ``budget`` seconds) on
    ``clock`` (wall time; :func:`process_cpu_time` on a loaded machine)."""
    best, out, spent = np.inf, None, 0.0
    for _ in range(repeat):
        start = clock()
        out = fn()
        elapsed = clock() - start
        best, spent = min(best, elapsed), spent + elapsed
        if spent > budget:
            break
    return best, out


def process_cpu_time() -> float:
    """User plus system CPU time of this process, every thread included. [s]"""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def pin_threads(cpus: set[int]) -> None:
    """Restrict every thread of this process (and the threads it starts later) to ``cpus``."""
    for task in os.listdir("/proc/self/task"):
        os.sched_setaffinity(int(task), cpus)


def alternate_on_one_core(
    variants: dict[str, Callable[[], Any]], repeats: int
) -> tuple[dict[str, float], dict[str, Any], dict[str, float]]:
    """Run the ``variants`` in turn ``repeats`` times with every thread pinned to CPU 0 (the
    load the other processes put on the machine then falls on all of them alike); the best
    wall time of each [s], each one's last output, and the best process CPU time of each [s]
    (less moved by the load). Prints the machine line."""
    pin_threads({0})
    times: dict[str, list[float]] = {label: [] for label in variants}
    cpu: dict[str, list[float]] = {label: [] for label in variants}
    outputs: dict[str, Any] = {}
    for _ in range(repeats):
        for label, run in variants.items():
            start, start_cpu = time.perf_counter(), time.process_time()
            outputs[label] = run()
            times[label].append(time.perf_counter() - start)
            cpu[label].append(time.process_time() - start_cpu)
    pin_threads(set(range(os.cpu_count() or 1)))
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.1f}")
    best = {label: min(t) for label, t in times.items()}
    return best, outputs, {label: min(t) for label, t in cpu.items()}


def print_rates(best: dict[str, float], cases: int, repeats: int) -> None:
    """One line a variant: ``cases`` per second of its best time."""
    width = max(len(label) for label in best)
    for label, t in best.items():
        print(f"{label:>{width}}: {cases / t:7.1f} cases/s (best of {repeats}: {t:.2f} s)")


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    import numba

    return (
        f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"numpy {np.__version__}, numba {numba.__version__}"
    )
