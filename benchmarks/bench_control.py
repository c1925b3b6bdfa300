"""Benchmark: what a semi-active control law costs, in the same process.

One 10 s paper scenario (ISO 8608 k = 7 at 12 m/s, 1 kHz output, the paper damper of
configuration A) integrated at a constant current and under each control law of
:mod:`cargoride.control` (controller at 1 kHz: the steps span the samples and end at a sample
only where the held command changes), then on-off skyhook integrated as before (a breakpoint at
every sample), skyhook at slower controllers, then a batch of 8 ISO seeds at constant current
and under on-off skyhook, then one chunk of control-study cases (every law of ``cargoride
study control`` on one ISO seed, both damper force scales) run as a study runs them (one
metrics batch, each case with its own law) and one by one. Prints each law's time through
``simulate()`` and the ratio of the compiled integration alone, the steps,
rejected steps, right-hand-side calls and samples that changed a command, and the ratios to the
constant current. Times are the best of a few runs, in CPU time of the process (every thread)
but for the study chunk; on a loaded machine only the ratios (and the step counts) mean
anything.

Run: ``.venv/bin/python benchmarks/bench_control.py``.
"""

from __future__ import annotations

import os

import numpy as np
from _common import best_time, machine, process_cpu_time

from cargoride.batch import simulate_batch
from cargoride.control import FEEDBACK_LAWS, ControlLaw
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.simulation import simulate
from cargoride.solver.case import output_times, prepare_case
from cargoride.solver.dopri5 import integrate
from cargoride.solver.system import default_atol
from cargoride.studies.cases import run_case, run_chunk
from cargoride.studies.control import ControlStudyOptions, control_studies

DURATION = 10.0
ROAD = ISO8608Road(seed=1)
BATCH_ROADS = [ISO8608Road(seed=s) for s in range(8)]


def integration(configuration, control: ControlLaw, every_sample: bool = False):
    """Best CPU time [s] of the compiled integration alone, and its stats; ``every_sample``
    makes each controller sample a breakpoint (the integration before the samples moved
    inside the steps)."""
    case = prepare_case(configuration, ROAD, duration=DURATION, control=control)
    breakpoints = case.breakpoints
    if every_sample and control.switching:
        n = int(np.floor(DURATION * control.rate - 1e-9))
        breakpoints = np.union1d(breakpoints, np.arange(1, n + 1) / control.rate)
    t_out = output_times(DURATION, 1000.0)
    atol = default_atol(1.0)
    best, stats = np.inf, None
    for _ in range(7):
        start = process_cpu_time()
        _, stats, _ = integrate(case.system, case.x0, t_out, case.settings, atol, breakpoints)
        best = min(best, process_cpu_time() - start)
    return best, stats


def switching_samples(result) -> int:
    """Samples at which a command changed (the paper damper has no coil lag: its current jumps
    to the held command, so they are the changes of the 1 kHz output's current)."""
    current = result.data["damper_current"].values
    return int(np.count_nonzero(np.any(np.diff(current, axis=0) != 0.0, axis=1)))


def main() -> None:
    print(machine())
    print(f"load average {os.getloadavg()[0]:.2f} (1 min)")
    configuration = paper_configuration("A")
    rows = [(law, ControlLaw(law), False) for law in ("constant", *FEEDBACK_LAWS)]
    rows.append(("skyhook, every sample", ControlLaw("skyhook"), True))
    for rate in (500.0, 200.0):
        rows.append((f"skyhook {rate:g} Hz", ControlLaw("skyhook", rate=rate), False))
    header = ("law", "time [s]", "ratio", "integ.", "steps", "rejected", "rhs calls", "ratio",
              "switches")  # fmt: skip
    print("\n{:22s} {:>9s} {:>6s} {:>6s} {:>7s} {:>8s} {:>10s} {:>6s} {:>8s}".format(*header))
    base = None
    for name, control, every_sample in rows:
        integrated, stats = integration(configuration, control, every_sample)
        elapsed = np.nan
        switches = ""
        if not every_sample:
            simulate(configuration, ROAD, duration=1.0, control=control)  # compile, warm up
            elapsed, result = best_time(
                lambda control=control: simulate(
                    configuration, ROAD, duration=DURATION, control=control
                ),
                repeat=5,
                clock=process_cpu_time,
            )
            switches = f"{switching_samples(result):8d}"
        if base is None:
            base = (elapsed, integrated, stats[3])
        print(
            f"{name:22s} {elapsed:9.4f} {elapsed / base[0]:6.2f} {integrated / base[1]:6.2f} "
            f"{int(stats[1]):7d} {int(stats[2]):8d} {int(stats[3]):10d} "
            f"{stats[3] / base[2]:6.2f} {switches}"
        )
    batch = {}
    for law in ("constant", "skyhook"):
        control = ControlLaw(law)
        simulate_batch(
            configuration, BATCH_ROADS[:2], duration=1.0, control=control, channels="metrics"
        )
        batch[law], _ = best_time(
            lambda control=control: simulate_batch(
                configuration, BATCH_ROADS, duration=DURATION, control=control, channels="metrics"
            ),
            repeat=3,
            clock=process_cpu_time,
        )
    print(
        f"\nbatch of {len(BATCH_ROADS)} ISO cases, metrics only: "
        f"constant {batch['constant']:.3f} s, skyhook {batch['skyhook']:.3f} s, "
        f"ratio {batch['skyhook'] / batch['constant']:.2f}"
    )
    study_chunk()
    print(f"load average {os.getloadavg()[0]:.2f} (1 min)")


def study_chunk() -> None:
    """One chunk of control-study cases batched (as a study runs it) and one by one."""
    options = ControlStudyOptions(roads=("random",), seeds=())
    study = control_studies(options)["control_roads"]
    chunk = study.cases()
    laws, scales = study.shape[2], study.shape[0]
    run_chunk(chunk[:2])  # warm up both paths
    run_case(chunk[0])
    batched, _ = best_time(lambda: run_chunk(chunk), repeat=3)
    alone, _ = best_time(lambda: [run_case(case) for case in chunk], repeat=3)
    print(
        f"\ncontrol-study chunk of {len(chunk)} cases ({laws} laws x {scales} force scales, "
        "ISO seed 1): "
        f"batched {batched:.3f} s, one by one {alone:.3f} s, speed-up {alone / batched:.2f}"
    )


if __name__ == "__main__":
    main()
