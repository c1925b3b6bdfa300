"""Worker processes end with the main process (issue 12, item 13): a study whose main process
is killed with SIGKILL leaves no worker, forkserver or resource tracker behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import cargoride

# The package under test, for subprocesses started in another folder (a relative PYTHONPATH
# would not reach it there).
ENV = os.environ | {"PYTHONPATH": str(Path(cargoride.__file__).resolve().parents[1])}

SWEEP = """\
name = "orphans"
[base]
duration = 60.0
sample_rate = 200.0
road = { type = "bump", distance = 0.2 }
[[axis]]
name = "current"
field = "current"
values = [0.0, 0.4, 0.8, 1.2, 1.6, 2.0, 0.2, 0.6]
"""


def session_processes(session: int) -> list[int]:
    """Pids of the live (not zombie) processes of ``session``, from /proc (Linux)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()  # after "pid (name) "
        if fields[0] != "Z" and int(fields[3]) == session:
            pids.append(int(entry.name))
    return pids


def wait_until_gone(session: int, timeout: float) -> tuple[float, list[int]]:
    """Seconds until no process of ``session`` is left (or ``timeout``), and those left."""
    start = time.monotonic()
    while (left := session_processes(session)) and time.monotonic() - start < timeout:
        time.sleep(0.1)
    return time.monotonic() - start, left


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_exit_with_ends_the_process_when_its_parent_ends():
    """A process watching another (by pid) exits within a second of it."""
    parent = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    code = (
        "import time; from cargoride.studies.executors import exit_with; "
        f"exit_with({parent.pid}); print('watching', flush=True); time.sleep(60)"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", code], env=ENV, stdout=subprocess.PIPE, text=True
    )
    assert child.stdout is not None
    assert child.stdout.readline().strip() == "watching"  # imported cargoride, watching
    assert child.poll() is None
    parent.kill()
    parent.wait()
    start = time.monotonic()
    child.wait(timeout=10)
    assert time.monotonic() - start < 2.0
    assert child.returncode == 1
    child.stdout.close()


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_sigkill_of_the_main_process_leaves_no_worker_running(tmp_path):
    """Before the fix the two workers, the forkserver and the resource tracker ran on > 90 s."""
    (tmp_path / "sweep.toml").write_text(SWEEP)
    process = subprocess.Popen(
        [sys.executable, "-m", "cargoride.cli", "study", "sweep", "sweep.toml", "-o", "out",
         "--workers", "2", "--no-progress"],
        cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True, env=ENV,
    )  # fmt: skip
    deadline = time.monotonic() + 300
    while not list((tmp_path / "out" / "cases").glob("*.json")) and time.monotonic() < deadline:
        assert process.poll() is None, "the study ended before its first case"
        time.sleep(0.1)
    helpers = [p for p in session_processes(process.pid) if p != process.pid]
    assert len(helpers) >= 3  # 2 workers, the forkserver (and the resource tracker)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    seconds, left = wait_until_gone(process.pid, timeout=60)
    for pid in left:  # do not leave them to the next test
        os.kill(pid, signal.SIGKILL)
    assert not left, f"{len(left)} processes still running {seconds:.0f} s after the SIGKILL"
