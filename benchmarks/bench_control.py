"""Benchmark: what a semi-active control law costs, in the same process.

One 10 s paper scenario (ISO 8608 k = 7 at 12 m/s, 1 kHz output, the paper damper of
configuration A) integrated at a constant current and under each control law of
:mod:`cargoride.control` (controller at 1 kHz, sample-and-hold as integrator breakpoints), then a
batch of 8 ISO seeds at constant current and under on-off skyhook, then one chunk of control-study
cases (every law of ``cargoride study control`` on one ISO seed, both damper force scales) run
as a study runs them (one metrics batch, each case with its own law) and one by one (each case
alone, as studies ran controlled cases before). Prints each law's time, steps and
right-hand-side calls, and their ratios to the constant current. Times are the best of a few
runs; on a loaded machine only the ratios (and the step counts) mean anything.

Run: ``.venv/bin/python benchmarks/bench_control.py``.
"""

from __future__ import annotations

import os

from _common import best_time, machine

from cargoride.batch import simulate_batch
from cargoride.control import FEEDBACK_LAWS, ControlLaw
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.simulation import simulate
from cargoride.studies.cases import run_case, run_chunk
from cargoride.studies.control import ControlStudyOptions, control_studies

DURATION = 10.0
ROAD = ISO8608Road(seed=1)
BATCH_ROADS = [ISO8608Road(seed=s) for s in range(8)]


def main() -> None:
    print(machine())
    print(f"load average {os.getloadavg()[0]:.2f} (1 min)")
    configuration = paper_configuration("A")
    runs = {}
    for law in ("constant", *FEEDBACK_LAWS):
        control = ControlLaw(law)
        simulate(configuration, ROAD, duration=1.0, control=control)  # compile, warm up
        runs[law] = best_time(
            lambda control=control: simulate(
                configuration, ROAD, duration=DURATION, control=control
            ),
            repeat=5,
        )
    base_time, base = runs["constant"]
    header = ("law", "time [s]", "ratio", "steps", "rhs calls", "ratio")
    print("\n{:20s} {:>9s} {:>6s} {:>7s} {:>10s} {:>6s}".format(*header))
    for law, (elapsed, result) in runs.items():
        calls = result.data.attrs["rhs_calls"]
        print(
            f"{law:20s} {elapsed:9.4f} {elapsed / base_time:6.2f} {result.data.attrs['steps']:7d} "
            f"{calls:10d} {calls / base.data.attrs['rhs_calls']:6.2f}"
        )
    for rate in (500.0, 200.0):
        control = ControlLaw("skyhook", rate=rate)
        elapsed, result = best_time(
            lambda control=control: simulate(
                configuration, ROAD, duration=DURATION, control=control
            ),
            repeat=5,
        )
        print(
            f"{'skyhook ' + f'{rate:g} Hz':20s} {elapsed:9.4f} {elapsed / base_time:6.2f} "
            f"{result.data.attrs['steps']:7d}"
        )
    batch = {}
    for law in ("constant", "skyhook"):
        control = ControlLaw(law)
        batch[law], _ = best_time(
            lambda control=control: simulate_batch(
                configuration, BATCH_ROADS, duration=DURATION, control=control, channels="metrics"
            ),
            repeat=3,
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
