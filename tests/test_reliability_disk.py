"""A full disk while a result is written (issue 12, item 4): one clean error naming the file,
exit 1, no h5py traceback storm or segmentation fault, the previous file intact and no
temporary file left. The machine's tests run as root, so a read-only folder cannot stand in for
a full disk: a child process gets a file size limit (RLIMIT_FSIZE, SIGXFSZ ignored so that
writes fail with EFBIG), or the error is injected."""

from __future__ import annotations

import errno
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import cargoride
from cargoride.errors import OutputError
from cargoride.results import save_dataset

ENV = os.environ | {"PYTHONPATH": str(Path(cargoride.__file__).resolve().parents[1])}
LIMITED = """\
import resource, signal, sys
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (50 * 1024, 50 * 1024))
from cargoride.cli import app
sys.argv = ["cargoride", *sys.argv[1:]]
app()
"""


def dataset(samples: int) -> xr.Dataset:
    return xr.Dataset({"z": ("time", np.linspace(0.0, 1.0, samples))})


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_FSIZE and SIGXFSZ (Linux)")
def test_file_size_limit_while_a_run_writes_gives_one_message_and_exit_one(tmp_path):
    """Before the fix: 49 h5py tracebacks, then SIGSEGV (exit 139)."""
    (tmp_path / "b.toml").write_text(
        'duration = 2.0\nsample_rate = 1000.0\n[road]\ntype = "bump"\n'
    )
    (tmp_path / "limited.py").write_text(LIMITED)
    run = subprocess.run(
        [sys.executable, "limited.py", "run", "b.toml", "-o", "out"],
        cwd=tmp_path, capture_output=True, text=True, env=ENV, timeout=300,
    )  # fmt: skip
    assert run.returncode == 1, run.stderr[-2000:]
    assert "Traceback" not in run.stderr and "Exception ignored" not in run.stderr
    assert "results.nc: could not be written (File too large)" in " ".join(run.stderr.split())
    # the new output folder holds nothing finished, so it is removed (output_folder), and no
    # temporary file is left anywhere
    assert not [p for p in tmp_path.rglob("*") if p.name.endswith(".tmp")]


@pytest.mark.parametrize("failing", ["fsync", "replace"])
def test_a_failed_write_keeps_the_previous_file_and_removes_the_temporary(
    tmp_path, monkeypatch, failing
):
    path = tmp_path / "results.nc"
    save_dataset(dataset(10), path)
    before = path.read_bytes()

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, failing, full)
    with pytest.raises(OutputError, match=r"results.nc: could not be written \(No space left"):
        save_dataset(dataset(1000), path)
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.nc"]


def test_saved_dataset_reads_back_bit_identical(tmp_path):
    data = dataset(1001).assign_attrs(status="success")
    path = save_dataset(data, tmp_path / "r.nc")
    with xr.open_dataset(path, engine="h5netcdf") as back:
        back = back.load()
    xr.testing.assert_equal(back, data)
    assert back["z"].to_numpy().tobytes() == data["z"].to_numpy().tobytes()
    assert back.attrs["status"] == "success"  # the Dataset's own attributes are kept
