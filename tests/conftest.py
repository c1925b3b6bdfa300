"""Shared fixtures: the paper configurations and a linear-dashpot variant for closed forms."""

from __future__ import annotations

import numba
import pytest

from cargoride.damper.spencer import CurrentLaw, SpencerDamper
from cargoride.presets.paper import paper_configuration
from cargoride.solver import fma

if numba.config.DISABLE_JIT:
    # NUMBA_DISABLE_JIT=1 (tools/mutation.py) runs the kernels as Python, where the FMA
    # intrinsic has no body: a product and a sum stand in (rounded twice). Set before the
    # kernels import it.
    fma.fma = lambda a, b, c: a * b + c


def dashpot(c: float) -> SpencerDamper:
    """A linear dashpot of ``c`` [N s/m] in the damper's place (closed-form tests)."""
    return SpencerDamper(kind="dashpot", c0=CurrentLaw.constant(c), provenance="test dashpot")


@pytest.fixture(scope="session")
def paper_a():
    return paper_configuration("A", "paper-table3")


@pytest.fixture(scope="session")
def paper_a_layout():
    return paper_configuration("A", "layout")


@pytest.fixture(scope="session")
def dask_scheduler():
    """The address of one Dask LocalCluster of two single-threaded worker processes, shared by
    the tests that only run chunks on a cluster (starting one takes about 30 s). Tests that
    kill workers or test the local-cluster start itself make their own."""
    pytest.importorskip("distributed", reason="the dask extra is not installed")
    from distributed import LocalCluster

    from cargoride.studies.cases import warm_up

    warm_up()  # compile once here (cold cache) so that the workers only load it
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=40) as cluster:  # fmt: skip
        yield cluster.scheduler_address
