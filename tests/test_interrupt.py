"""Ctrl-C during a long compiled integration (issue 12, item 5).

Before the abort flag (``cargoride.solver.interrupt``) a SIGINT was seen only when the compiled
call returned: ``cargoride run`` of a long scenario went on to its end time (or crashed), and a
batch or study ran its chunk to the end. Each test here sends SIGINT while the integration
runs and checks the stop (within a second in the library), what is kept and the exit code.
"""

from __future__ import annotations

import contextlib
import os
import select
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from cargoride.batch import simulate_batch
from cargoride.errors import RunInterrupted
from cargoride.presets.paper import paper_configuration
from cargoride.road import HarmonicRoad
from cargoride.simulation import simulate
from cargoride.solver.options import SolverOptions
from cargoride.solver.status import Status

# A road the integrator must follow all the way (a bump would let it take long steps), at an
# output rate that keeps the samples few: 20 m/s over 1 m waves, 10 Hz.
ROAD = HarmonicRoad(height=0.01, wavelength=1.0, speed=20.0)
LONG = """\
name = "long"
duration = {duration}
sample_rate = 10.0
current = 0.5
road = {{ type = "harmonic", height = 0.01, wavelength = 1.0, speed = 20.0 }}
"""
SWEEP = """\
name = "long sweep"

[base]
duration = 1500.0
sample_rate = 10.0
road = { type = "harmonic", height = 0.01, wavelength = 1.0, speed = 20.0 }

[[axis]]
name = "current"
field = "current"
values = [0.0, 0.4, 0.8, 1.2, 1.6, 2.0]
units = "A"
"""
# ``python -m cargoride.cli`` with Ctrl-C's usual meaning (a background job of a
# non-interactive shell inherits SIGINT ignored).
CLI_WITH_SIGINT = (
    "import runpy, signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
    "runpy.run_module('cargoride.cli', run_name='__main__', alter_sys=True)"
)


@contextlib.contextmanager
def sigint_after(seconds: float) -> Iterator[list[float]]:
    """Send this process SIGINT after ``seconds``; yields a list that receives the send time."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    sent: list[float] = []

    def send() -> None:
        time.sleep(seconds)
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    thread = threading.Thread(target=send, daemon=True)
    thread.start()
    try:
        yield sent
    finally:
        thread.join()
        signal.signal(signal.SIGINT, previous)


@pytest.fixture(scope="module")
def configuration():  # type: ignore[no-untyped-def]
    config = paper_configuration("A")
    simulate(config, ROAD, 0.5, duration=0.1, sample_rate=10.0)  # compiled before the clock
    simulate_batch(config, ROAD, [0.5, 1.0], duration=0.1, sample_rate=10.0, channels="metrics")
    simulate_batch(config, ROAD, [0.5, 1.0], duration=0.1, sample_rate=10.0, workers=1)
    return config


@pytest.fixture(scope="module")
def speed(configuration):  # type: ignore[no-untyped-def]
    """Simulated seconds per wall-clock second on this machine now (the slower of two runs), so
    that the runs below last long enough wall-clock time on a fast or a loaded machine."""
    rates = []
    for _ in range(2):
        start = time.perf_counter()
        simulate(configuration, ROAD, 0.5, duration=100.0, sample_rate=10.0)
        rates.append(100.0 / (time.perf_counter() - start))
    return min(rates)


def test_simulate_stops_within_a_second_and_keeps_the_samples(configuration, speed):
    """A run of about 30 s wall-clock time stopped after 2 s: RunInterrupted, a
    KeyboardInterrupt, within a second, with the samples up to the stop."""
    duration = round(30.0 * speed)
    with sigint_after(2.0) as sent, pytest.raises(RunInterrupted) as caught:
        simulate(configuration, ROAD, 0.5, duration=duration, sample_rate=10.0)
    latency = time.perf_counter() - sent[0]
    assert latency < 1.0, latency
    interrupt = caught.value
    assert isinstance(interrupt, KeyboardInterrupt)
    data = interrupt.partial.data
    assert int(data["status"]) == Status.INTERRUPTED
    assert 0.0 < interrupt.time < duration
    # the samples are those up to the stop, finite, on the 10 Hz grid
    assert data.sizes["time"] == int(np.floor(interrupt.time * 10.0 + 1e-9)) + 1
    assert np.isfinite(data["z_p"].values).all()
    assert "interrupted" in str(interrupt)


def test_an_interrupted_run_gives_the_samples_of_an_uninterrupted_one(configuration, speed):
    """The stop cuts the history; it does not change it (the same steps up to the stop, so
    the same samples as a run that goes on one second longer)."""
    with sigint_after(1.5), pytest.raises(RunInterrupted) as caught:
        simulate(configuration, ROAD, 0.5, duration=round(30.0 * speed), sample_rate=10.0)
    cut = caught.value.partial.data
    n = cut.sizes["time"]
    whole = simulate(configuration, ROAD, 0.5, duration=(n - 1) / 10.0 + 1.0, sample_rate=10.0).data
    np.testing.assert_array_equal(cut["z_p"].values, whole["z_p"].values[:n])


def test_a_scipy_method_stops_like_the_compiled_path_and_keeps_the_samples(configuration):
    """Before: a plain KeyboardInterrupt out of ``solve_ivp``, no partial result. Now the flag
    stops it after its current step: RunInterrupted with the samples up to the stop, the same
    as those of a run that goes on (the same steps: the event only watches the flag)."""
    solver = SolverOptions(method="scipy-RK45")
    with sigint_after(2.0) as sent, pytest.raises(RunInterrupted) as caught:
        simulate(configuration, ROAD, 0.5, duration=5000.0, sample_rate=10.0, solver=solver)
    latency = time.perf_counter() - sent[0]
    assert latency < 1.0, latency
    data = caught.value.partial.data
    assert int(data["status"]) == Status.INTERRUPTED
    assert 0.0 < caught.value.time < 5000.0
    assert data.sizes["time"] == int(np.floor(caught.value.time * 10.0 + 1e-9)) + 1
    n = data.sizes["time"]
    whole = simulate(configuration, ROAD, 0.5, duration=(n - 1) / 10.0 + 1.0, sample_rate=10.0,
                     solver=solver).data  # fmt: skip
    np.testing.assert_array_equal(data["z_p"].values, whole["z_p"].values[:n])


def test_the_quarter_car_stops_within_a_second_and_keeps_the_samples():
    """Before: its compiled call did not poll the flag, so Ctrl-C was seen only when the call
    returned (the whole run later), as a plain KeyboardInterrupt."""
    from cargoride.presets.baig import baig_quarter_car
    from cargoride.quarter_car import simulate_quarter_car

    car = baig_quarter_car()
    simulate_quarter_car(car, ROAD, 0.5, duration=0.1, sample_rate=10.0)  # compiled
    start = time.perf_counter()
    simulate_quarter_car(car, ROAD, 0.5, duration=200.0, sample_rate=10.0)
    duration = round(30.0 * 200.0 / (time.perf_counter() - start))
    with sigint_after(2.0) as sent, pytest.raises(RunInterrupted) as caught:
        simulate_quarter_car(car, ROAD, 0.5, duration=duration, sample_rate=10.0)
    latency = time.perf_counter() - sent[0]
    assert latency < 1.0, latency
    data = caught.value.partial
    assert int(data["status"]) == Status.INTERRUPTED
    assert data.sizes["time"] == int(np.floor(caught.value.time * 10.0 + 1e-9)) + 1
    assert np.isfinite(data["z_s"].values).all()


@pytest.mark.parametrize(
    ("channels", "workers"),
    [("metrics", 1), ("metrics", 2), (None, 2)],
    ids=["metrics-1-thread", "metrics-2-threads", "histories-2-threads"],
)
def test_batch_keeps_its_finished_cases(configuration, speed, channels, workers):
    """Twelve cases of about 1 s wall-clock time each; SIGINT after 2.5 s: the cases that
    finished are kept whole (their metrics equal a single run's to rounding), the ones running
    are INTERRUPTED, and no case starts after the signal."""
    roads = [ROAD] * 12
    duration = round(1.0 * speed)
    with sigint_after(2.5) as sent, pytest.raises(RunInterrupted) as caught:
        simulate_batch(configuration, roads, [0.5] * 12, duration=duration, sample_rate=10.0,
                       channels=channels, workers=workers)  # fmt: skip
    assert time.perf_counter() - sent[0] < 5.0
    data = caught.value.partial.data
    status = data["status"].values
    assert set(np.unique(status)) <= {Status.SUCCESS, Status.INTERRUPTED}
    finished = np.flatnonzero(status == Status.SUCCESS)
    assert 0 < finished.size < 12, status
    assert (status == Status.INTERRUPTED).any()
    assert f"{finished.size} of 12 cases finished" in str(caught.value)
    single = simulate(configuration, ROAD, 0.5, duration=duration, sample_rate=10.0).metrics()
    for case in finished:
        assert float(data["peak_z_p"].values[case]) == pytest.approx(
            float(single["peak_z_p"]), rel=1e-12
        )


def cargoride(*arguments: str, cwd: Path) -> subprocess.Popen:
    """``cargoride ...`` in its own session, with SIGINT as Ctrl-C gives it."""
    command = [sys.executable, "-c", CLI_WITH_SIGINT, *arguments]
    return subprocess.Popen(command, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)  # fmt: skip


def wait_for(path_glob: str, folder: Path, process: subprocess.Popen) -> None:
    deadline = time.monotonic() + 300.0
    while not list(folder.glob(path_glob)) and process.poll() is None:
        assert time.monotonic() < deadline, "never started"
        time.sleep(0.05)
    assert process.poll() is None, process.communicate()


def interrupt(process: subprocess.Popen) -> tuple[int, str, float]:
    """SIGINT to ``process``; (exit code, stderr, seconds until it exited)."""
    process.send_signal(signal.SIGINT)
    sent = time.perf_counter()
    _, err = process.communicate(timeout=120)
    return process.returncode, err, time.perf_counter() - sent


@pytest.mark.slow
@pytest.mark.parametrize("method", ["dopri5", "scipy-RK45"])
def test_cargoride_run_interrupted_exits_130_with_the_partial_result(
    tmp_path, configuration, method
):
    """``cargoride run`` of a 20 000-s scenario (minutes), SIGINT once it integrates: exit 130
    within seconds (the partial result is written first), the message, results.partial.nc.
    Before, a scipy method ended with a plain KeyboardInterrupt: exit 130, no partial result."""
    solver = f'\n[solver]\nmethod = "{method}"\n'
    (tmp_path / "long.toml").write_text(LONG.format(duration=20000.0) + solver)
    process = cargoride("run", "long.toml", "-o", "out", "--no-plots", cwd=tmp_path)
    wait_for("out/.cargoride-output.json", tmp_path, process)  # inputs checked, folder made
    time.sleep(4.0)  # loading the compiled solver, then integrating
    code, err, seconds = interrupt(process)
    assert code == 130, err
    assert seconds < 15.0, seconds  # stops within a second; writing and exiting take longer
    assert "interrupted (Ctrl-C):" in err and "results.partial.nc" in err and "Traceback" not in err
    assert "--resume" not in err  # run has no --resume to offer
    with xr.open_dataset(tmp_path / "out" / "results.partial.nc", engine="h5netcdf") as data:
        assert int(data["status"]) == Status.INTERRUPTED
        assert 1 < data.sizes["time"] < 200_001
    assert not (tmp_path / "out" / "results.nc").exists()


@pytest.mark.slow
@pytest.mark.parametrize("executor", [["--serial"], ["--workers", "2"]], ids=["serial", "pool"])
def test_study_interrupted_in_a_long_case_keeps_finished_cases_and_resumes(tmp_path, executor):
    """Six 1500-s cases; SIGINT once the first is written, while the next integrate: exit 130
    within seconds (before: when the chunks in flight finished), the finished cases kept,
    and ``--resume`` runs only the others."""
    (tmp_path / "sweep.toml").write_text(SWEEP)
    process = cargoride("study", "sweep", "sweep.toml", "-o", "out", *executor, "--no-progress",
                        cwd=tmp_path)  # fmt: skip
    wait_for("out/cases/*.json", tmp_path, process)
    time.sleep(0.5)
    code, err, seconds = interrupt(process)
    assert code == 130, err
    assert seconds < 15.0, seconds
    assert "interrupted (Ctrl-C):" in err and "--resume" in err and "Traceback" not in err
    kept = len(list((tmp_path / "out" / "cases").glob("*.json")))
    assert 0 < kept < 6
    resumed = subprocess.run(
        [sys.executable, "-m", "cargoride.cli", "study", "sweep", "sweep.toml", "-o", "out",
         "--resume", "--serial", "--no-progress"],
        cwd=tmp_path, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert resumed.returncode == 0, resumed.stderr
    assert f"({6 - kept} run, {kept} resumed, 0 failed)" in resumed.stdout


def test_a_forked_child_runs_compiled_calls_without_the_parents_helper_thread():
    """A fork copies only the calling thread: the child must not wait on the parent's helper
    thread, which it does not have (a ``fork``-started pool, a forked reader)."""
    from cargoride.solver import interrupt

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with interrupt.interruptible() as abort:
            assert interrupt.run_compiled(lambda flag: int(flag[0]) + 1, abort) == 1
        read, write = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: answer through the pipe, then leave at once
            with interrupt.interruptible() as abort:
                os.write(write, bytes([interrupt.run_compiled(lambda f: int(f[0]) + 2, abort)]))
            os._exit(0)
        os.close(write)
        ready, _, _ = select.select([read], [], [], 60.0)
        if not ready:  # before: the child waited for ever on a thread it does not have
            os.kill(pid, signal.SIGKILL)
        _, status = os.waitpid(pid, 0)
        assert ready and os.read(read, 1) == b"\x02" and status == 0
    finally:
        signal.signal(signal.SIGINT, previous)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_a_ctrl_c_that_python_swallows_still_ends_the_command_with_130(capsys):
    """A SIGINT whose KeyboardInterrupt is raised inside a weak-reference callback is only
    printed by Python ("Exception ignored in ..."), and the command would go on and exit 0
    (seen after `cargoride run` had finished integrating): the CLI counts the signal and ends
    the command with exit code 130 all the same."""
    import weakref

    import typer

    from cargoride.cli.common import handle_errors

    def command() -> str:
        class Box:
            pass

        box = Box()
        keep = weakref.ref(box, lambda _: os.kill(os.getpid(), signal.SIGINT))
        del box  # the callbacks run here, and their KeyboardInterrupt is swallowed
        assert keep() is None
        return "went on"

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(typer.Exit) as caught:
            handle_errors(command)()
    finally:
        signal.signal(signal.SIGINT, previous)
    assert caught.value.exit_code == 130
    assert "interrupted (Ctrl-C)" in capsys.readouterr().err


def test_one_handler_counts_raises_outside_and_sets_the_flag_inside():
    """The CLI's counting handler and the abort-flag handler are one (``on_sigint``): outside
    ``interruptible`` a SIGINT is counted and raises at once, as Python's own handler does;
    inside it with a compiled call in flight (``deferred``) it is counted and only sets the
    flag; ``interruptible`` keeps the CLI's handler installed instead of stacking another."""
    from cargoride.solver import interrupt

    previous = signal.signal(signal.SIGINT, interrupt.on_sigint)
    try:
        start = interrupt.received()
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)  # the handler runs at the next bytecode
        assert interrupt.received() == start + 1
        with interrupt.interruptible(deferred=True) as abort:
            assert signal.getsignal(signal.SIGINT) is interrupt.on_sigint
            assert abort[0] == 0
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.1)
            assert interrupt.requested() and abort[0] == 1
        assert interrupt.received() == start + 2
        assert signal.getsignal(signal.SIGINT) is interrupt.on_sigint
    finally:
        signal.signal(signal.SIGINT, previous)


FORKSERVER_CTRL_C = """\
import multiprocessing, os, signal, sys, time
from multiprocessing import forkserver
from cargoride.studies.executors import FORKSERVER_PRELOAD
# a background job of a shell without job control starts with Ctrl-C ignored, and so would
# the server (an ignored signal stays ignored across exec): give it Python's default
signal.signal(signal.SIGINT, signal.default_int_handler)
context = multiprocessing.get_context("forkserver")
preload = FORKSERVER_PRELOAD if sys.argv[1] == "ours" else sys.argv[1:2]
context.set_forkserver_preload([*preload, "slow_import"])
forkserver.ensure_running()
time.sleep(1.5)  # the server is importing its preload: slow_import sleeps 6 s in it
os.kill(forkserver._forkserver._forkserver_pid, signal.SIGINT)
with context.Pool(1) as pool:
    print(pool.apply(os.getpid) > 0)
"""


def test_ctrl_c_while_the_forkserver_imports_cargoride_prints_no_traceback(tmp_path):
    """A Ctrl-C reaches every process of the terminal's group, the study's forkserver too: with
    the runner alone as its preload, one landing during that import printed a KeyboardInterrupt
    traceback (a new user's trial of ``cargoride study sweep``); the study's preload first makes
    the server ignore it. A module that takes 6 s to import, preloaded last, makes sure that the
    Ctrl-C lands during the preload; the first run shows that it then prints the traceback."""
    (tmp_path / "slow_import.py").write_text("import time\ntime.sleep(6.0)\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(tmp_path), *filter(None, [os.environ.get("PYTHONPATH")])])}  # fmt: skip
    script = [sys.executable, "-c", FORKSERVER_CTRL_C]
    bare = subprocess.run([*script, "cargoride.studies.runner"], capture_output=True, text=True,
                          timeout=120, env=env)  # fmt: skip
    assert "KeyboardInterrupt" in bare.stderr
    ours = subprocess.run([*script, "ours"], capture_output=True, text=True, timeout=120, env=env)
    assert ours.returncode == 0 and ours.stdout.strip() == "True", ours.stderr
    assert "Traceback" not in ours.stderr
