"""Property-based tests (hypothesis) of the classes of issue 12, so that each stays fixed:
nesting depth in every TOML reader, damper parameter magnitudes (in a damper file and as a
scenario's overrides), damaged case files of a resumed study. Each generated input either
works or raises a :class:`~cargoride.errors.CargorideError` naming the file; never another
exception. ``CARGORIDE_HYPOTHESIS_EXAMPLES`` and ``CARGORIDE_RELIABILITY_COUNTS`` as in
``tests/test_property_records.py``.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cargoride.damper.io import damper_to_dict, load_damper
from cargoride.damper.rig import run_test, stable_substeps
from cargoride.damper.spencer import CURRENT_PARAMETERS
from cargoride.errors import CargorideError, SimulationError
from cargoride.presets.paper_damper import paper_reference_damper
from cargoride.scenario import load_scenario
from cargoride.studies.grid import Axis, Study
from cargoride.studies.runner import run_cases
from cargoride.studies.store import CaseFileWarning
from cargoride.studies.sweep import load_sweep
from tests.outcome_counts import OutcomeCounts

EXAMPLES = int(os.environ.get("CARGORIDE_HYPOTHESIS_EXAMPLES", "300"))
SETTINGS = settings(
    max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
OUTCOMES = OutcomeCounts()


def teardown_module() -> None:
    OUTCOMES.write()


def rejected(error: CargorideError, name: str, test: str) -> None:
    """A clean error: it has a message and names the file."""
    assert str(error) and name in str(error), str(error)
    OUTCOMES.record(test, True)


# --- nesting depth ---------------------------------------------------------------------------

VALID = {
    "scenario": 'duration = 0.05\nsample_rate = 100.0\n[road]\ntype = "bump"\n',
    "damper": tomli_w.dumps(damper_to_dict(paper_reference_damper())),
    "sweep": '[base]\nduration = 0.05\n[[axis]]\nname = "c"\nfield = "current"\nvalues = [0.0]\n',
}
READERS = {"scenario": load_scenario, "damper": load_damper, "sweep": load_sweep}


@st.composite
def nested_values(draw):
    """TOML text of a value nested ``depth`` arrays or inline tables deep (mixed)."""
    depth = draw(st.one_of(st.integers(0, 40), st.sampled_from([200, 998, 1000, 5000, 20000])))
    kinds = draw(st.lists(st.sampled_from(["[", "{"]), min_size=1, max_size=3))
    opening, closing = [], []
    for level in range(depth):
        kind = kinds[level % len(kinds)]
        opening.append("[" if kind == "[" else "{ k = ")
        closing.append("]" if kind == "[" else " }")
    leaf = draw(st.sampled_from(["1", '"x"', "", "1.5"]))
    if not leaf and opening and opening[-1] != "[":
        leaf = "1"
    return "".join(opening) + leaf + "".join(reversed(closing))


@SETTINGS
@given(st.sampled_from(sorted(READERS)), nested_values(), st.sampled_from(["top", "table", "cut"]))
def test_any_nesting_reads_or_gets_a_clean_error(reader, value, where):
    key = {"scenario": "vehicle.truck.x", "damper": "laws.A", "sweep": "base.vehicle"}[reader]
    line = f"{key} = {value}\n"
    text = line + VALID[reader] if where == "top" else VALID[reader] + f"[extra]\nx = {value}\n"
    if where == "cut":
        text = text[: len(text) // 2]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"deep_{reader}.toml"
        path.write_text(text, encoding="utf-8")
        try:
            READERS[reader](path)
        except CargorideError as error:
            rejected(error, path.name, f"nesting: {reader} files")
            return
    OUTCOMES.record(f"nesting: {reader} files", False)


# --- damper parameter magnitudes -------------------------------------------------------------

MAGNITUDE = st.one_of(
    st.builds(lambda sign, exponent, mantissa: sign * mantissa * 10.0**exponent,
              st.sampled_from([1.0, -1.0]), st.integers(-320, 308), st.floats(1.0, 9.99)),
    st.sampled_from([0.0, 5e-324, 1.7976931348623157e308, math.inf, math.nan]),
)  # fmt: skip


@st.composite
def damper_magnitudes(draw):
    """The reference damper with some laws and scalars set to magnitudes from 1e-320 to 1e308."""
    data = damper_to_dict(paper_reference_damper())
    for _ in range(draw(st.integers(1, 4))):
        if draw(st.booleans()):
            name = draw(st.sampled_from(CURRENT_PARAMETERS))
            if draw(st.booleans()):
                data["laws"][name] = draw(MAGNITUDE)
            else:
                coefficients = [abs(draw(MAGNITUDE)), draw(MAGNITUDE)]
                data["laws"][name] = {"kind": "polynomial", "coefficients": coefficients}
        else:
            key = draw(st.sampled_from(["n", "k1", "x0", "eta", "max_input", "stroke"]))
            data[key] = draw(MAGNITUDE)
    return data


def _check_runs(damper) -> None:  # type: ignore[no-untyped-def]
    """An accepted damper: finite laws, a finite substep count, finite rig forces or a clean
    SimulationError."""
    for values in damper.at(np.linspace(0.0, damper.max_input, 9)).values():
        assert np.all(np.isfinite(values))
    substeps = stable_substeps(damper.pack(), damper.max_input, 0.01, 1.0)
    assert 1 <= substeps <= 2000  # stable_substeps' own cap (max_substeps = 2000)
    try:
        record = run_test(damper, 2.0, min(0.01, damper.stroke), damper.max_input,
                          cycles=1.0, sample_rate=40.0)  # fmt: skip
    except SimulationError as error:
        assert "not finite" in str(error)
        return
    assert np.all(np.isfinite(record.force))


@SETTINGS
@given(damper_magnitudes())
def test_any_damper_magnitude_loads_or_gets_a_clean_error(data):
    text = tomli_w.dumps(data)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "big_damper.toml"
        path.write_text(text, encoding="utf-8")
        try:
            damper = load_damper(path)
        except CargorideError as error:
            rejected(error, path.name, "damper magnitudes")
            return
    OUTCOMES.record("damper magnitudes", False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an overflow warning is a failure too
        _check_runs(damper)


@SETTINGS
@given(
    st.dictionaries(st.sampled_from(["n", "k1", "x0", "eta", "max_input", "stroke", "alpha",
                                     "c0", "A", "gamma"]), MAGNITUDE, min_size=1, max_size=3),
    MAGNITUDE,
)  # fmt: skip
def test_any_damper_override_builds_or_gets_a_clean_error(overrides, current):
    """Overrides go through the damper file's checks (one validation path)."""
    table = ", ".join(f"{k} = {v!r}" for k, v in overrides.items())
    text = (f"current = {current!r}\nduration = 0.05\n[road]\ntype = \"bump\"\n[damper]\n"
            f"overrides = {{ {table} }}\n")  # fmt: skip
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "override.toml"
        path.write_text(text, encoding="utf-8")
        try:
            scenario = load_scenario(path)
            damper = scenario.damper_model()
            with warnings.catch_warnings():
                warnings.simplefilter("error")  # once: RuntimeWarnings and exit 1
                result = scenario.run(throw=False)
        except CargorideError as error:
            rejected(error, path.name, "damper overrides")
            return
    OUTCOMES.record("damper overrides", False)
    assert result.ok or "t = " in result.message
    _check_runs(damper)


# --- damaged case files ----------------------------------------------------------------------

BASE = {"duration": 0.3, "sample_rate": 100.0, "road": {"type": "bump", "distance": 0.0}}
STUDY = Study("damaged", BASE, (Axis.over("current", "current", [0.0, 1.0, 2.0]),),
              history=("z_p",))  # fmt: skip


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished study's case folder and its outputs."""
    folder = tmp_path_factory.mktemp("cases")
    outputs, _ = run_cases(STUDY.cases(), folder=folder, progress=False)
    assert all(output["metrics"]["peak_z_p"] > 0 for output in outputs.values())
    return folder, outputs


DAMAGE = st.sampled_from(["truncate", "empty", "json", "flip", "wrong id", "no npz",
                          "truncate npz", "binary"])  # fmt: skip
JSON_VALUES = st.sampled_from(["[1,2]", "null", "3", '"x"', "{}", '{"id": 5}',
                               '{"id": "trunc', "{" * 5000])  # fmt: skip


@settings(
    max_examples=max(1, EXAMPLES // 5),  # each example re-runs up to 3 cases
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(st.lists(st.tuples(st.integers(0, 2), DAMAGE, st.integers(0, 10**6), JSON_VALUES),
                min_size=1, max_size=4))  # fmt: skip
def test_any_damaged_case_file_is_reported_and_run_again(finished, damages):
    folder, outputs = finished
    with tempfile.TemporaryDirectory() as scratch:
        cases = Path(scratch) / "cases"
        shutil.copytree(folder, cases)
        ids = sorted(outputs)
        damaged = set()
        for index, damage, position, value in damages:
            case_id = ids[index]
            record, arrays = cases / f"{case_id}.json", cases / f"{case_id}.npz"
            text = record.read_bytes() if record.exists() else b"{}"
            if damage == "truncate":
                record.write_bytes(text[: position % max(1, len(text) - 1)])
            elif damage == "empty":
                record.write_bytes(b"")
            elif damage == "json":
                record.write_text(value)
            elif damage == "flip":
                data = bytearray(text)
                if data:  # 0xFF is never UTF-8 (and a second flip at the same place keeps it)
                    data[position % len(data)] = 0xFF
                record.write_bytes(bytes(data))
            elif damage == "wrong id":
                other = {"id": "other", "status": "success", "message": "", "warnings": [],
                         "metrics": {}, "history": []}  # fmt: skip
                record.write_text(json.dumps(other))
            elif damage == "no npz":
                arrays.unlink(missing_ok=True)
            elif damage == "truncate npz" and arrays.exists():
                arrays.write_bytes(arrays.read_bytes()[: position % 200])
            else:
                record.write_bytes(bytes(range(256)) * 3)
            damaged.add(case_id)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            again, stats = run_cases(STUDY.cases(), folder=cases, resume=True, progress=False)
        reported = [w for w in caught if issubclass(w.category, CaseFileWarning)]
        assert stats.ran == len(reported) == len(damaged)
        assert stats.ran + stats.resumed == 3
        for message in map(str, (w.message for w in reported)):
            assert "cases" in message and "runs again" in message
        for case_id, output in outputs.items():
            assert again[case_id]["metrics"] == output["metrics"]
            np.testing.assert_array_equal(again[case_id]["history"]["z_p"],
                                          output["history"]["z_p"])  # fmt: skip
    OUTCOMES.record("damaged case files", bool(reported))
