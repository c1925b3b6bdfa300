"""No finished work lost (issue 6): a study killed at any point resumes to the same results.

``cargoride study sweep`` runs in a subprocess and is interrupted (SIGINT, as Ctrl-C) or killed
(SIGKILL, as the OOM killer or a lost session) once some cases are written; ``--resume`` then
finishes the study, and its Dataset is compared bit for bit with an uninterrupted run (on
another executor, so the comparison is also one across executors and worker counts). A Dask
worker killed in the middle of a study loses and duplicates no case.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from cargoride.solver.status import Status

SWEEP = """\
name = "kill test"
history = ["z_p"]

[base]
duration = 60.0  # long enough that a signal sent after 4 cases lands well before the 24th
sample_rate = 200.0
road = { type = "bump", distance = 0.2 }

[[axis]]
name = "current"
field = "current"
values = [0.0, 0.4, 0.8, 1.2, 1.6, 2.0]
units = "A"

[[axis]]
name = "geometry"
field = "vehicle.geometry"
values = ["paper-table3", "layout"]

[[axis]]
name = "layout"
field = "vehicle.layout"
values = ["A", "B"]
"""
CASES = 24
RESULT = "kill_test.nc"


# ``python -m cargoride.cli`` with Ctrl-C's usual meaning: a job started in the background by a
# non-interactive shell (as CI may start this suite) inherits SIGINT ignored, and Python then
# installs no KeyboardInterrupt handler, so the interrupted run would simply go on.
CLI_WITH_SIGINT = (
    "import runpy, signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
    "runpy.run_module('cargoride.cli', run_name='__main__', alter_sys=True)"
)


def cargoride(*arguments: str, cwd: Path, **options: object) -> subprocess.Popen:
    """Start ``cargoride`` in its own session (so that a signal reaches only this run)."""
    command = [sys.executable, "-c", CLI_WITH_SIGINT, *arguments, "--no-progress"]
    return subprocess.Popen(command, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True, **options)  # type: ignore[call-overload]  # fmt: skip


def finish(process: subprocess.Popen, timeout: float = 600.0) -> tuple[int, str, str]:
    out, err = process.communicate(timeout=timeout)
    return process.returncode, out, err


def finished_cases(folder: Path) -> list[Path]:
    return sorted((folder / "cases").glob("*.json"))


def wait_for_cases(process: subprocess.Popen, folder: Path, count: int) -> int:
    """Wait until ``count`` cases are written (or the run ends); return how many are."""
    deadline = time.monotonic() + 600.0
    while time.monotonic() < deadline and process.poll() is None:
        if len(finished_cases(folder)) >= count:
            break
        time.sleep(0.02)
    return len(finished_cases(folder))


def report(test: str, **figures: object) -> None:
    """Append the figures of one test to ``$CARGORIDE_RELIABILITY_COUNTS`` if it is set."""
    target = os.environ.get("CARGORIDE_RELIABILITY_COUNTS")
    if target:
        with open(target, "a", encoding="utf-8") as handle:
            handle.write(json.dumps({"test": test, **figures}, default=str) + "\n")


def load(path: Path) -> xr.Dataset:
    with xr.open_dataset(path, engine="h5netcdf") as data:
        return data.load()


def assert_bit_identical(a: xr.Dataset, b: xr.Dataset) -> None:
    """Same variables, coordinates and attributes; every number the same bits."""
    xr.testing.assert_identical(a, b)
    for name in a.data_vars:
        if a[name].dtype.kind == "f":
            np.testing.assert_array_equal(a[name].values.view(np.int64),
                                          b[name].values.view(np.int64), err_msg=name)  # fmt: skip


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> tuple[Path, xr.Dataset]:
    """The sweep file and the Dataset of an uninterrupted serial run."""
    folder = tmp_path_factory.mktemp("study")
    (folder / "sweep.toml").write_text(SWEEP)
    code, out, err = finish(cargoride("study", "sweep", "sweep.toml", "-o", "reference",
                                      "--serial", cwd=folder))  # fmt: skip
    assert code == 0, err
    assert f"{CASES} cases ({CASES} run, 0 resumed, 0 failed)" in out
    reference = load(folder / "reference" / RESULT)
    assert set(np.unique(reference["status"].values)) == {Status.SUCCESS}
    return folder / "sweep.toml", reference


def interrupt_and_resume(sweep: Path, name: str, how: signal.Signals, executor: list[str]):
    """Start the study, stop it with ``how`` after a few cases, resume it; return the outputs."""
    out_folder = sweep.parent / name
    process = cargoride("study", "sweep", sweep.name, "-o", name, *executor, cwd=sweep.parent)
    written = wait_for_cases(process, out_folder, 4)
    if process.poll() is None and how == signal.SIGKILL:
        os.killpg(process.pid, how)  # the run's own session: this run and its workers only
    elif process.poll() is None:
        os.kill(process.pid, how)  # the main process only (see test_sigint_...)
    code, _, err = finish(process)
    kept = finished_cases(out_folder)
    for case in kept:  # every case file that is there is whole
        json.loads(case.read_text())
    assert not (out_folder / RESULT).exists(), (written, code, err[-3000:])
    refused = finish(cargoride("study", "sweep", sweep.name, "-o", name, "--serial",
                               cwd=sweep.parent))  # fmt: skip
    assert refused[0] == 2 and "--overwrite" in refused[2]
    resumed = finish(cargoride("study", "sweep", sweep.name, "-o", name, "--resume", *executor,
                               cwd=sweep.parent))  # fmt: skip
    return {"written": written, "code": code, "stderr": err, "kept": len(kept),
            "resumed": resumed, "data": load(out_folder / RESULT)}  # fmt: skip


@pytest.mark.slow
def test_sigint_then_resume_gives_identical_results(study):
    """SIGINT to the main process during a run on two worker processes: no traceback.

    (A terminal's Ctrl-C also reaches the pool's workers, which then print their own
    KeyboardInterrupt tracebacks now and then: reported to the studies developer.)"""
    sweep, reference = study
    run = interrupt_and_resume(sweep, "interrupted", signal.SIGINT, ["--workers", "2"])
    assert 0 < run["kept"] < CASES, run
    assert run["code"] != 0 and "Traceback" not in run["stderr"], run["stderr"]
    code, out, err = run["resumed"]
    assert code == 0, err
    assert f"{CASES - run['kept']} run, {run['kept']} resumed, 0 failed" in out
    assert_bit_identical(run["data"], reference)
    report("SIGINT, 2 worker processes", cases=CASES, kept=run["kept"], exit_code=run["code"],
           stderr=run["stderr"].strip()[-200:], identical=True)  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("executor", [["--serial"], ["--workers", "2"]], ids=["serial", "pool"])
def test_sigkill_then_resume_gives_identical_results(study, executor):
    sweep, reference = study
    name = f"killed-{executor[0].strip('-')}"
    run = interrupt_and_resume(sweep, name, signal.SIGKILL, executor)
    assert run["code"] == -signal.SIGKILL
    assert 0 < run["kept"] < CASES, run
    code, out, err = run["resumed"]
    assert code == 0, err
    assert f"{CASES - run['kept']} run, {run['kept']} resumed, 0 failed" in out
    assert_bit_identical(run["data"], reference)
    report(f"SIGKILL, {' '.join(executor)}", cases=CASES, kept=run["kept"],
           exit_code=run["code"], identical=True)  # fmt: skip


@pytest.mark.slow
def test_dask_worker_killed_mid_study_loses_and_duplicates_no_case(study, tmp_path):
    """One of two Dask workers is SIGKILLed after the first case: its chunk is run again
    elsewhere, every case is written exactly once and the Dataset equals the serial run's."""
    from distributed import Client, LocalCluster

    from cargoride.studies.executors import DaskExecutor
    from cargoride.studies.runner import run_study
    from cargoride.studies.sweep import load_sweep

    sweep, reference = study
    spec = load_sweep(sweep)
    seen: list[str] = []
    killed: list[int] = []
    in_flight: list[str] = []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0", silence_logs=50) as cluster, \
            Client(cluster) as client:  # fmt: skip
        pids = client.run(os.getpid)

        def kill_one_worker(output: dict) -> None:
            seen.append(output["id"])
            if not killed:
                running = client.processing()
                busy = [a for a, keys in running.items() if keys and a in pids]
                in_flight.extend(running[busy[0]] if busy else [])
                victim = (busy or list(pids))[0]
                killed.append(pids[victim])
                os.kill(pids[victim], signal.SIGKILL)

        with DaskExecutor(scheduler=cluster.scheduler_address) as executor:
            result = run_study(spec, executor, tmp_path / "cases", progress=False,
                               on_case=kill_one_worker)  # fmt: skip
    assert killed and in_flight, "the killed worker had no chunk in flight"
    assert len(seen) == len(set(seen)) == CASES
    assert len(list((tmp_path / "cases").glob("*.json"))) == CASES
    assert result.stats.ran == CASES and result.stats.failed == 0
    assert_bit_identical(result.data, reference)
    report("Dask worker SIGKILL", cases=CASES, outputs=len(seen), unique=len(set(seen)),
           killed_after=1, in_flight=len(in_flight), identical=True)  # fmt: skip


@pytest.mark.slow
def test_killed_again_and_again_then_resumed_gives_identical_results(study):
    """SIGKILL at start-up (no case yet), after a few cases, on a resumed run, and after the
    last case (while the report is written); each run resumes the one before."""
    sweep, reference = study
    name = "killed-repeatedly"
    out_folder = sweep.parent / name
    kept = []
    for threshold in (0, 3, 10, CASES):
        options = ["--serial"] + (["--resume"] if kept else [])
        process = cargoride("study", "sweep", sweep.name, "-o", name, *options, cwd=sweep.parent)
        if threshold == 0:
            time.sleep(0.5)
        else:
            wait_for_cases(process, out_folder, threshold)
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
        finish(process)
        kept.append(len(finished_cases(out_folder)))
    code, out, err = finish(cargoride("study", "sweep", sweep.name, "-o", name, "--serial",
                                      "--resume", cwd=sweep.parent))  # fmt: skip
    assert code == 0, err
    assert kept == sorted(kept) and kept[-1] == CASES, kept
    assert f"{CASES} resumed" in out or f"{CASES - kept[-1]} run" in out
    assert_bit_identical(load(out_folder / RESULT), reference)
    report("SIGKILL at 0, 3, 10 and all cases, each resumed", cases=CASES,
           kept_after_each_kill=kept, identical=True)  # fmt: skip


def test_study_result_records_the_resolved_scenario_and_solver_settings(study):
    """The study file must hold what re-runs it exactly: every default and the solver."""
    _, reference = study
    base = json.loads(reference.attrs["base_scenario"])
    assert base["solver"]["rtol"] == 1e-6 and base["damper"]["preset"] == "paper-prototype"


def test_result_of_a_scenario_with_a_damper_file_reruns_from_its_record(tmp_path, monkeypatch):
    """The stored scenario names ``damper.file`` relative to a folder it does not record, and
    not the damper's parameters: re-running it from elsewhere fails or uses another damper."""
    from cargoride.damper.io import save_damper
    from cargoride.presets.spencer1997 import spencer1997
    from cargoride.scenario import load_scenario, scenario_from_dict

    folder = tmp_path / "project"
    folder.mkdir()
    save_damper(spencer1997(), folder / "lab_damper.toml")
    (folder / "s.toml").write_text('duration = 0.3\n[damper]\nfile = "lab_damper.toml"\n'
                                   '[road]\ntype = "bump"\n')  # fmt: skip
    result = load_scenario(folder / "s.toml").run()
    monkeypatch.chdir(tmp_path)
    again = scenario_from_dict(json.loads(result.data.attrs["scenario"])).run()
    np.testing.assert_array_equal(again.data.z_p.values, result.data.z_p.values)


def test_study_files_get_the_usual_permissions(tmp_path):
    """Atomic writes must not leave results owner-only (tempfile.mkstemp's 0600)."""
    from cargoride.files import atomic_output

    old = os.umask(0o022)
    try:
        with atomic_output(tmp_path / "r.nc") as tmp:
            tmp.write_bytes(b"x")
    finally:
        os.umask(old)
    assert (tmp_path / "r.nc").stat().st_mode & 0o777 == 0o644
    assert not list(tmp_path.glob(".*.tmp"))


def test_too_many_cases_refused_at_once():
    from cargoride.errors import InputError
    from cargoride.studies.grid import Axis, Study

    axes = tuple(Axis.over(f"a{i}", "current", [j / 1e5 for j in range(1000)]) for i in range(3))
    with pytest.raises(InputError, match="cases"):
        Study("huge", {}, axes)
