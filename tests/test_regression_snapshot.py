"""Regression snapshot, not a physics check. Results stay bit-identical: every numeric array
(SHA-256 of its float64 bytes) and every metric value of a few paper-study cases, single
runs, batches and a study, equal those of ``tests/data/regression_snapshot_results.json``,
written before the case path, the status type and the metrics registry were refactored (see
``tests/regression_snapshot.py``), and written again when the ISO 8608 road was made level
under the whole truck at the start (only the random-road runs and the batches that hold them
changed)."""

from __future__ import annotations

import json

import pytest

from tests.regression_snapshot import SNAPSHOT, compute


@pytest.fixture(scope="module")
def now():
    return compute()


@pytest.fixture(scope="module")
def before():
    return json.loads(SNAPSHOT.read_text())


def test_same_runs(now, before):
    assert sorted(now) == sorted(before)


def contains(now: dict, before: dict, where: str) -> None:
    """Every entry of ``before`` is in ``now``, equal (a new entry may be added)."""
    for name, value in before.items():
        assert name in now, f"{where}: {name} missing"
        if isinstance(value, dict):
            contains(now[name], value, f"{where}/{name}")
        else:
            assert now[name] == value, f"{where}: {name}"


@pytest.mark.parametrize("kind", ["arrays", "metrics"])
def test_bit_identical(now, before, kind):
    for run, recorded in before.items():
        contains(now[run].get(kind, {}), recorded.get(kind, {}), f"{run} {kind}")
