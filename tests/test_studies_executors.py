"""Serial, local-process and Dask executors give bit-identical study results."""

from __future__ import annotations

import dataclasses

import pytest
import xarray as xr

from cargoride.errors import InputError
from cargoride.studies.executors import (
    DaskExecutor,
    ProcessExecutor,
    SerialExecutor,
    make_executor,
)
from cargoride.studies.grid import Axis, Study
from cargoride.studies.runner import run_study


def study() -> Study:
    return Study(
        "executors",
        {"duration": 2.0, "sample_rate": 100.0,
         "road": {"type": "iso8608", "k": 6.0, "speed": 12.0, "seed": 0}},
        (
            Axis.over("seed", "road.seed", [1, 2, 3]),
            Axis.over("current", "current", [0.0, 0.8, 1.6], "A"),
        ),
        history=("z_p",),
    )  # fmt: skip


@pytest.fixture(scope="module")
def serial():
    return run_study(study(), SerialExecutor(), progress=False).data


def test_process_pool_is_identical_to_serial_also_after_an_interruption(serial, tmp_path):
    folder = tmp_path / "cases"
    with ProcessExecutor(workers=2) as executor:
        result = run_study(study(), executor, folder, progress=False, chunk_size=2)
    assert result.stats.workers == 2
    xr.testing.assert_identical(result.data, serial)

    def interrupt(output):
        raise KeyboardInterrupt

    interrupted = tmp_path / "interrupted"
    with ProcessExecutor(workers=2) as executor, pytest.raises(KeyboardInterrupt):
        run_study(study(), executor, interrupted, progress=False, chunk_size=2, on_case=interrupt)
    with ProcessExecutor(workers=2) as executor:
        resumed = run_study(study(), executor, interrupted, resume=True, progress=False)
    assert resumed.stats.resumed >= 1
    xr.testing.assert_identical(resumed.data, serial)


def test_metrics_only_study_is_identical_on_any_executor_chunk_size_and_resume(tmp_path):
    """Metrics-only cases run in batches: no result depends on the cases sharing its batch."""
    metrics_only = dataclasses.replace(study(), history=())
    reference = run_study(metrics_only, SerialExecutor(), progress=False, chunk_size=1).data
    with ProcessExecutor(workers=2) as executor:
        pooled = run_study(metrics_only, executor, progress=False, chunk_size=4).data
    xr.testing.assert_identical(pooled, reference)
    finished = []

    def interrupt(output):
        finished.append(output)
        if len(finished) == 4:
            raise KeyboardInterrupt

    folder = tmp_path / "cases"
    with pytest.raises(KeyboardInterrupt):
        run_study(metrics_only, SerialExecutor(), folder, progress=False, chunk_size=3,
                  on_case=interrupt)  # fmt: skip
    resumed = run_study(metrics_only, SerialExecutor(), folder, resume=True, progress=False)
    assert resumed.stats.resumed == 4
    xr.testing.assert_identical(resumed.data, reference)


def test_dask_local_cluster_is_identical_to_serial(serial):
    with DaskExecutor(workers=2) as executor:
        assert executor.workers == 2
        result = run_study(study(), executor, progress=False, chunk_size=1)
    xr.testing.assert_identical(result.data, serial)


def test_make_executor_names():
    assert isinstance(make_executor("serial"), SerialExecutor)
    with pytest.raises(InputError, match="serial, processes, dask"):
        make_executor("threads")
    with pytest.raises(InputError, match="workers"):
        ProcessExecutor(workers=0)


@pytest.mark.slow
def test_dask_existing_scheduler_is_identical_to_serial(serial):
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0") as cluster:
        with make_executor("processes", scheduler=cluster.scheduler_address) as executor:
            assert executor.name == "dask"
            result = run_study(study(), executor, progress=False)
    xr.testing.assert_identical(result.data, serial)
