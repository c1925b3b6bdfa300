"""Diagnosis: which state limits the steps of on-off skyhook, and how the steps behave after a
switch (docs/control.md, "Where a switch's cost goes").

The integrator keeps no per-step record, so this script compiles a copy of
``cargoride.solver.dopri5`` with a log written after every step's error norm (time, step,
scaled error, the state with the largest scaled error) and after every accepted step (whether a
sample ended it, the length taken). The copy differs from the module in nothing else, so it
takes the same steps (the step counts are printed against the module's). It then prints, for
the bench case of ``bench_control.py``: the states that limit the accepted and rejected steps
at 0 A, 2 A and under skyhook; the spacing of the switches; the accepted steps by time since
the last switch; the steps around isolated switches; and the largest eigenvalue of the
right-hand side's Jacobian (finite differences) at the states just after the switches.

Run: ``.venv/bin/python benchmarks/diagnose_switches.py`` (about a minute, most of it the
copy's compilation).
"""

from __future__ import annotations

import importlib.util
import inspect
import sys
import tempfile
from pathlib import Path

import numpy as np

import cargoride.solver.dopri5 as dopri5
from cargoride.control import ControlLaw
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.solver.case import output_times, prepare_case
from cargoride.solver.kernel import N_STATE, U0, new_work, rhs
from cargoride.solver.system import STATE_NAMES, default_atol

DURATION = 10.0
ROAD = ISO8608Road(seed=1)
LOG_ROWS = 400_000
# (text of dopri5's source, what replaces it): the log argument and the log rows of the copy
PATCHES = (
    ("cache=True", "cache=False"),
    ("    abort,\n):\n", "    abort,\n    log,\n):\n"),
    (
        "def integrate(system, x0, t_out, settings, atol, breakpoints, abort=None):",
        "def integrate(system, x0, t_out, settings, atol, breakpoints, log, abort=None):",
    ),
    (
        "        _flag(abort),\n    )\n    return x_out",
        "        _flag(abort),\n        log,\n    )\n    return x_out",
    ),
    (
        "        finite = err < np.inf\n",
        "        finite = err < np.inf\n"
        "        row = int(log[0, 0]) + 1\n"
        "        if row < log.shape[0]:\n"
        "            log[row, 0] = t\n"
        "            log[row, 1] = h\n"
        "            log[row, 2] = err\n"
        "            log[row, 3] = np.argmax(squares)\n"
        "            log[0, 0] = row\n",
    ),
    (
        "        h_taken = t_new - t if switched else h\n",
        "        h_taken = t_new - t if switched else h\n"
        "        log[int(log[0, 0]), 4] = 2.0 if switched else 1.0\n"
        "        log[int(log[0, 0]), 5] = h_taken\n",
    ),
)


def instrumented():
    """The copy of dopri5 whose ``integrate`` takes a ``log`` array after ``breakpoints``."""
    source = inspect.getsource(dopri5)
    for old, new in PATCHES:
        if old != "cache=True" and source.count(old) != 1:
            raise SystemExit(f"dopri5 changed: {old!r} is not in it once; update PATCHES")
        source = source.replace(old, new)
    path = Path(tempfile.mkdtemp()) / "dopri5_logged.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location("dopri5_logged", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["dopri5_logged"] = module
    spec.loader.exec_module(module)
    return module


def run(logged, case):
    """Stats and the log rows (t, h, err, limiting state, 0 rejected / 1 accepted / 2 cut,
    length taken)."""
    log = np.zeros((LOG_ROWS, 6))
    t_out = output_times(DURATION, 1000.0)
    _, stats, _ = logged.integrate(
        case.system, case.x0, t_out, case.settings, default_atol(1.0), case.breakpoints, log
    )
    _, plain, _ = dopri5.integrate(
        case.system, case.x0, t_out, case.settings, default_atol(1.0), case.breakpoints
    )
    assert np.array_equal(stats[1:4], plain[1:4]), "the copy took other steps"
    return stats, log[1 : int(log[0, 0]) + 1]


def limiting(name, stats, log):
    """Print which states limit the accepted and the rejected steps."""
    print(f"\n{name}: steps {int(stats[1])}, rejected {int(stats[2])}, rhs {int(stats[3])}")
    for label, mask in (("accepted", log[:, 4] > 0), ("rejected", log[:, 4] == 0)):
        counts = np.bincount(log[mask, 3].astype(int), minlength=N_STATE)
        top = [f"{STATE_NAMES[i]} {counts[i]}" for i in np.argsort(counts)[::-1][:5] if counts[i]]
        print(f"  largest scaled error, {label}: {', '.join(top)}")
    print(f"  median accepted step {np.median(log[log[:, 4] > 0, 1]) * 1e3:.3f} ms")


def after_switches(log):
    """Print the switches' spacing, the steps by time since a switch, and around isolated ones;
    return the times of the switches."""
    accepted = log[log[:, 4] > 0]
    cut = np.flatnonzero(accepted[:, 4] == 2)
    t_switch = accepted[cut, 0] + accepted[cut, 5]
    gaps = np.diff(t_switch)
    low, high = np.percentile(gaps, [25, 75]) * 1e3
    print(f"\n{cut.size} switches, time between them: median {np.median(gaps) * 1e3:.2f} ms, "
          f"quartiles {low:.2f}-{high:.2f} ms")  # fmt: skip
    previous = np.searchsorted(t_switch, accepted[:, 0], side="right") - 1
    since = np.where(previous >= 0, accepted[:, 0] - t_switch[np.maximum(previous, 0)], np.inf)
    rows = np.flatnonzero(log[:, 4] > 0)
    rejections = np.diff(np.r_[-1, rows]) - 1  # rejected attempts before each accepted step
    print("accepted steps (not cut) by time since the last switch:")
    edges = (0.0, 2.5e-4, 5e-4, 1e-3, 2e-3, 4e-3, 8e-3, 16e-3, np.inf)
    for low, high in zip(edges[:-1], edges[1:], strict=True):
        m = (since >= low) & (since < high) & (accepted[:, 4] == 1)
        print(f"  {low * 1e3:5.2f}-{high * 1e3:5.2f} ms: {m.sum():5d} steps, median "
              f"{np.median(accepted[m, 1]) * 1e3:.3f} ms, error {np.median(accepted[m, 2]):.2f}, "
              f"{rejections[m].sum()} rejections before them")  # fmt: skip
    apart = np.r_[np.inf, gaps]
    isolated = cut[(apart > 5e-3) & (np.r_[gaps, np.inf] > 5e-3)]
    print(f"around the {isolated.size} switches 5 ms or more from any other (m = 0: the cut step):")
    for m in range(-3, 8):
        p = isolated + m
        p = p[(p >= 0) & (p < len(accepted))]
        print(f"  m = {m:+d}: step {np.median(accepted[p, 1]) * 1e3:.3f} ms, taken "
              f"{np.median(accepted[p, 5]) * 1e3:.3f} ms, error {np.median(accepted[p, 2]):.2f}, "
              f"rejections before it {rejections[p].mean():.2f}")  # fmt: skip
    return t_switch


def largest_eigenvalues(case, times, most=300):
    """The eigenvalue of largest modulus of the mechanical and damper states' Jacobian just
    after each of the first ``most`` switches (finite differences of the right-hand side)."""
    t_out = np.sort(times[:most]) + 1e-9
    x_out, _, _ = dopri5.integrate(
        case.system, case.x0, t_out, case.settings, default_atol(1.0), case.breakpoints
    )
    work = new_work(case.system)
    f0, f1 = np.empty(N_STATE), np.empty(N_STATE)
    values = []
    for t, x in zip(t_out, x_out[:, :N_STATE], strict=True):
        rhs(t, x, f0, case.system, work)
        jacobian = np.empty((U0, U0))
        for j in range(U0):
            d = 1e-7 * max(abs(x[j]), 1e-4)
            moved = x.copy()
            moved[j] += d
            rhs(t, moved, f1, case.system, work)
            jacobian[:, j] = (f1[:U0] - f0[:U0]) / d
        eigenvalues = np.linalg.eigvals(jacobian)
        values.append(eigenvalues[np.argmax(np.abs(eigenvalues))])
    values = np.array(values)
    print(f"\nlargest eigenvalue just after a switch (first {len(values)}): median modulus "
          f"{np.median(np.abs(values)):.0f} 1/s, real {np.median(values.real):.0f}, imaginary "
          f"{np.median(np.abs(values.imag)):.0f} 1/s")  # fmt: skip


def main() -> None:
    logged = instrumented()
    configuration = paper_configuration("A")
    for current in (0.0, 2.0):
        case = prepare_case(configuration, ROAD, current, duration=DURATION)
        limiting(f"constant {current:g} A", *run(logged, case))
    case = prepare_case(configuration, ROAD, duration=DURATION, control=ControlLaw("skyhook"))
    stats, log = run(logged, case)
    limiting("skyhook", stats, log)
    largest_eigenvalues(case, after_switches(log))


if __name__ == "__main__":
    main()
