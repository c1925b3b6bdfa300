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
    # dashboard_address=None still binds the scheduler's HTTP server to 8787, and a second
    # cluster of a test beside this one then warns (an error here) that the port is taken
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0", silence_logs=40) as cluster:  # fmt: skip
        yield cluster.scheduler_address


@pytest.fixture(scope="session")
def tiny_paper_run(tmp_path_factory):
    """``cargoride study paper --serial`` once for the session with the tiny options of
    ``tests/paper_tiny.py`` (the study, its report and its figures take the longest of the
    default tests); the study object is the one the command wrote the report from."""
    from typer.testing import CliRunner

    from cargoride.cli import app
    from cargoride.report import paper_report
    from tests.paper_tiny import TINY, TinyPaperRun

    out = tmp_path_factory.mktemp("tiny_paper") / "p"
    studies = []
    write = paper_report.write_paper_report

    def keep(study, folder):  # type: ignore[no-untyped-def]
        studies.append(study)
        return write(study, folder)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("cargoride.studies.paper.PaperStudyOptions", lambda: TINY)
        patch.setattr(paper_report, "write_paper_report", keep)
        result = CliRunner().invoke(app, ["study", "paper", "-o", str(out), "--serial"],
                                    env={"COLUMNS": "200"})  # fmt: skip
    assert result.exit_code == 0, result.output
    return TinyPaperRun(out, studies[0], result.output)
