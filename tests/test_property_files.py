"""Property-based tests (hypothesis) of the other files users write (issue 6).

Damper TOML files, measured road CSV files and sweep TOML files, generated broken in many ways:
loading each either gives a usable object (a damper with finite parameters and finite rig
forces, a road that simulates to finite outputs, a sweep whose every case validates and whose
Dataset can be assembled) or raises a :class:`~cargoride.errors.CargorideError`; never another
exception. ``CARGORIDE_HYPOTHESIS_EXAMPLES`` and ``CARGORIDE_RELIABILITY_COUNTS`` as in
``tests/test_property_records.py``.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cargoride.damper.io import damper_to_dict, load_damper
from cargoride.damper.rig import run_test
from cargoride.damper.spencer import CURRENT_PARAMETERS
from cargoride.errors import CargorideError, SimulationError
from cargoride.presets.paper_damper import paper_prototype_damper
from cargoride.road import MeasuredRoad
from cargoride.scenario import load_scenario
from cargoride.studies.sweep import load_sweep
from tests.outcome_counts import OutcomeCounts

EXAMPLES = int(os.environ.get("CARGORIDE_HYPOTHESIS_EXAMPLES", "300"))
SETTINGS = settings(
    max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
OUTCOMES = OutcomeCounts()
record_outcome = OUTCOMES.record

ODD_NUMBERS = st.sampled_from([0.0, -1.0, 1e-300, 1e300, math.nan, math.inf, -math.inf, -0.0])
NUMBER = st.one_of(st.floats(-1e4, 1e6, allow_nan=False), ODD_NUMBERS, st.integers(-3, 10))
ANYTHING = st.one_of(
    NUMBER,
    st.text(max_size=6),
    st.booleans(),
    st.lists(NUMBER, max_size=4),
    st.dictionaries(st.sampled_from(["kind", "coefficients", "x"]), NUMBER, max_size=2),
)


def teardown_module() -> None:
    OUTCOMES.write()


def rejected(error: CargorideError, name: str, test: str) -> None:
    """A clean error: it has a message and names the file."""
    message = str(error)
    assert message and name in message, message
    record_outcome(test, True)


# --- damper files -------------------------------------------------------------------------

VALID_DAMPER = damper_to_dict(paper_prototype_damper())
LAW = st.one_of(
    NUMBER,
    st.fixed_dictionaries(
        {
            "kind": st.sampled_from(["polynomial", "exponential", "exponental", "linear", ""]),
            "coefficients": st.one_of(
                st.lists(NUMBER, max_size=8), st.text(max_size=3), st.lists(st.text(), max_size=2)
            ),
        },
        optional={"extra": NUMBER},
    ),
)


@st.composite
def damper_documents(draw):
    """A damper TOML document: the prototype's file with keys dropped, changed or added."""
    data = json.loads(json.dumps(VALID_DAMPER))
    for _ in range(draw(st.integers(0, 3))):
        action = draw(st.sampled_from(["drop", "scalar", "law", "key", "laws", "string"]))
        if action == "drop":
            key = draw(st.sampled_from(sorted(data)))
            data.pop(key)
        elif action == "scalar":
            key = draw(st.sampled_from(["n", "k1", "x0", "eta", "max_input", "stroke", "version"]))
            data[key] = draw(ANYTHING)
        elif action == "law" and isinstance(data.get("laws"), dict):
            name = draw(st.sampled_from([*CURRENT_PARAMETERS, "alfa", "C0"]))
            data["laws"][name] = draw(LAW)
        elif action == "key":
            data[draw(st.sampled_from(["stroek", "laws2", "Kind", "formt", "provenance"]))] = 1.0
        elif action == "laws":
            data["laws"] = draw(ANYTHING)
        else:
            key = draw(st.sampled_from(["kind", "input_name", "format"]))
            data[key] = draw(st.sampled_from(["spencer", "dashpot", "bingham", "voltage", "", 3]))
    return data


def _toml(data: dict) -> str | None:
    try:
        return tomli_w.dumps(data)
    except (TypeError, ValueError):
        return None


@SETTINGS
@given(damper_documents(), st.integers(0, 9))
def test_any_damper_file_loads_or_gets_a_clean_error(data, damage):
    text = _toml(data)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "my_damper.toml"
        if text is None or damage == 0:
            path.write_bytes(
                b"\xff\xfe[laws]\x00 = 3" if text is None else text[: len(text) // 2].encode()
            )
        else:
            path.write_text(text, encoding="utf-8")
        try:
            damper = load_damper(path)
        except CargorideError as error:
            rejected(error, path.name, "damper files")
            return
    record_outcome("damper files", False)
    currents = np.linspace(0.0, damper.max_input, 9)
    for values in damper.at(currents).values():
        assert np.all(np.isfinite(values))
    frequency = 2.0
    try:
        record = run_test(damper, frequency, min(0.01, damper.stroke), damper.max_input,
                          cycles=1.0, sample_rate=20 * frequency)  # fmt: skip
    except SimulationError as error:  # absurd but finite parameters: the run fails, cleanly
        assert "not finite" in str(error)
        record_outcome("damper files: rig run failed cleanly", True)
        return
    assert np.all(np.isfinite(record.force))


# --- measured road files --------------------------------------------------------------------


@st.composite
def road_texts(draw):
    """A measured road CSV: distance, left, right (header, comments, damaged rows)."""
    n = draw(st.integers(0, 120))
    spacing = draw(st.sampled_from([0.05, 0.25, 1.0, 1e-6]))
    d = np.arange(n) * spacing + draw(st.sampled_from([0.0, -5.0, 1e6]))
    left = 0.01 * np.sin(d)
    right = 0.01 * np.cos(d)
    damage = draw(st.sampled_from(["none", "none", "nan", "swap", "repeat", "uneven", "huge",
                                   "two columns", "four columns", "text", "inf"]))  # fmt: skip
    rows = [[repr(float(a)), repr(float(b)), repr(float(c))]
            for a, b, c in zip(d, left, right, strict=True)]  # fmt: skip
    if rows:
        i = draw(st.integers(0, len(rows) - 1))
        if damage == "nan":
            rows[i][draw(st.integers(0, 2))] = "nan"
        elif damage == "inf":
            rows[i][draw(st.integers(0, 2))] = "-inf"
        elif damage == "swap" and i + 1 < len(rows):
            rows[i], rows[i + 1] = rows[i + 1], rows[i]
        elif damage == "repeat" and i > 0:
            rows[i][0] = rows[i - 1][0]
        elif damage == "uneven" and i > 0:
            rows[i][0] = repr(float(rows[i - 1][0]) + 1e-9)
        elif damage == "huge":
            rows[i][draw(st.integers(1, 2))] = "1e300"
        elif damage == "two columns":
            rows[i] = rows[i][:2]
        elif damage == "four columns":
            rows[i] = [*rows[i], "0"]
        elif damage == "text":
            rows[i][draw(st.integers(0, 2))] = draw(st.sampled_from(["abc", "", "1,5", "0x10"]))
    lines = []
    if draw(st.booleans()):
        lines.append(draw(st.sampled_from(["distance,left,right", "d [m];l;r", "# measured"])))
    lines += [",".join(r) for r in rows]
    return "\n".join(lines) + "\n"


@SETTINGS
@given(road_texts(), st.sampled_from([1.0, 10.0, 0.0, -2.0, 1e9]), st.booleans())
def test_any_measured_road_file_runs_or_gets_a_clean_error(text, speed, junk):
    """Read through a scenario file that names the road file relative to itself."""
    with tempfile.TemporaryDirectory() as folder:
        road = Path(folder) / "data" / "road profile.csv"
        road.parent.mkdir()
        if junk:
            road.write_bytes(b"\x00\xff" + text.encode()[:20])
        else:
            road.write_text(text, encoding="utf-8")
        scenario = Path(folder) / "s.toml"
        scenario.write_text(
            'duration = 0.2\nsample_rate = 100.0\n[road]\ntype = "measured"\n'
            f'file = "data/road profile.csv"\nspeed = {speed!r}\n'
        )
        try:
            result = load_scenario(scenario).run(throw=False)
        except CargorideError as error:
            message = str(error)
            assert message and ("road profile.csv" in message or "road.speed" in message), message
            record_outcome("measured roads", True)
            return
    record_outcome("measured roads", False)
    if result.ok:
        for name in ("z_p", "theta_p", "phi_p", "road_height", "damper_force"):
            assert np.all(np.isfinite(result.data[name].values)), name
    else:
        assert "at t =" in result.message


def test_measured_road_of_uneven_tiny_steps_is_refused_not_resampled_forever(tmp_path):
    """Half the steps 1 um, half 1 m: resampling at the median step once built a 2.9e7-point
    grid (1.9 GB) for a 29 m profile."""
    d = np.concatenate([np.arange(31) * 1e-6, np.arange(1.0, 30.0)])
    path = tmp_path / "road.csv"
    path.write_text("\n".join(f"{float(x)!r},0.0,0.0" for x in d) + "\n")
    with pytest.raises(CargorideError, match="road.csv.*distance steps"):
        MeasuredRoad.from_csv(path, 1.0).compile(3.6, 2.0)


def test_binary_road_file_gets_a_clean_error(tmp_path):
    path = tmp_path / "road.csv"
    path.write_bytes(b"\xff\xfe\x00\x01distance,left,right\n")
    with pytest.raises(CargorideError, match="road.csv"):
        MeasuredRoad.from_csv(path)


# --- sweep files ------------------------------------------------------------------------------

FIELDS = st.sampled_from(
    ["current", "road.seed", "road.height", "duration", "vehicle.layout",
     "vehicle.truck.primary_damping", "curent", "road.heigth", "", "."]
)  # fmt: skip
AXIS_NAMES = st.sampled_from(["current", "seed", "height", "layout", "x", "status", "time", "c"])


@st.composite
def axis_tables(draw):
    """One [[axis]] table, with one or several (or no) value sources."""
    axis: dict = {"name": draw(AXIS_NAMES)}
    if draw(st.integers(0, 9)):
        axis["field"] = draw(FIELDS)
    for source in draw(st.lists(st.sampled_from(["values", "range", "linspace", "logspace",
                                                 "choices"]), min_size=0, max_size=2)):  # fmt: skip
        if source == "values":
            axis["values"] = draw(
                st.lists(st.one_of(NUMBER, st.sampled_from(["A", "B", "Q"])), max_size=3)
            )
        elif source == "range":
            axis["range"] = {"start": draw(st.integers(-2, 3)), "stop": draw(st.integers(-2, 4)),
                             "step": draw(st.integers(-1, 2))}  # fmt: skip
        elif source in ("linspace", "logspace"):
            axis[source] = {"start": draw(NUMBER), "stop": draw(NUMBER),
                            "num": draw(st.integers(-2, 3))}  # fmt: skip
        else:
            axis["choices"] = draw(
                st.dictionaries(
                    st.sampled_from(["smooth", "rough", "bump"]),
                    st.sampled_from([{"road": {"type": "iso8608", "class": "B"}},
                                     {"road": {"type": "bump"}}, {"current": 9.0},
                                     {"road": {"type": "cobbles"}}, {"duratoin": 1.0}]),
                    max_size=2,
                )
            )  # fmt: skip
    if draw(st.integers(0, 4)) == 0:
        axis[draw(st.sampled_from(["unit", "monte_carlo", "labels"]))] = draw(ANYTHING)
    return axis


@st.composite
def sweep_documents(draw):
    data: dict = {"name": draw(st.sampled_from(["s", "my sweep", "../x", ""])),
                  "base": {"duration": 0.05, "sample_rate": 100.0}}  # fmt: skip
    if draw(st.booleans()):
        data["scenario"] = draw(st.sampled_from(["base.toml", "missing.toml", "sub/../base.toml"]))
    if draw(st.integers(0, 3)) == 0:
        data["history"] = draw(st.lists(st.sampled_from(["z_p", "theta_p", "zp"]), max_size=2))
    if draw(st.integers(0, 5)) == 0:
        data["base"][draw(st.sampled_from(["duration", "road", "durration"]))] = draw(ANYTHING)
    data["axis"] = draw(st.lists(axis_tables(), max_size=3))
    if draw(st.integers(0, 9)) == 0:
        data[draw(st.sampled_from(["axes", "histroy"]))] = []
    return data


RESERVED_NAMES = {"status", "message", "warnings", "time", "peak_z_p"}


@SETTINGS
@given(sweep_documents())
def test_any_sweep_file_validates_or_gets_a_clean_error(data):
    text = _toml(data)
    with tempfile.TemporaryDirectory() as folder:
        (Path(folder) / "base.toml").write_text('[road]\ntype = "bump"\n')
        path = Path(folder) / "my_sweep.toml"
        path.write_text(text if text is not None else "axis = [", encoding="utf-8")
        try:
            study = load_sweep(path)
            dataset = study.assemble({})
        except CargorideError as error:
            assert str(error)
            record_outcome("sweep files", True)
            return
    record_outcome("sweep files", False)
    assert dataset.sizes == dict(zip(study.dims, study.shape, strict=True))


def _sweep(tmp_path: Path, axis: dict, **top: object) -> Path:
    path = tmp_path / "my_sweep.toml"
    data = {"base": {"duration": 0.05}, **top, "axis": [axis]}
    path.write_text(tomli_w.dumps(data))
    return path


CRASHING_AXES = {
    "range step 0": {"name": "seed", "field": "road.seed", "range": {"start": 0, "stop": 3,
                                                                      "step": 0}},
    "linspace num < 0": {"name": "c", "field": "current",
                         "linspace": {"start": 0.0, "stop": 1.0, "num": -1}},
    "logspace from 0": {"name": "c", "field": "current",
                        "logspace": {"start": 0.0, "stop": 1.0, "num": 3}},
    "linspace to inf": {"name": "c", "field": "current",
                        "linspace": {"start": 0.0, "stop": math.inf, "num": 2}},
    "logspace from nan": {"name": "c", "field": "current",
                          "logspace": {"start": math.nan, "stop": 1.0, "num": 2}},
}  # fmt: skip


@pytest.mark.parametrize("case", list(CRASHING_AXES))
def test_sweep_axis_sources_out_of_range_get_a_clean_error(tmp_path, case):
    with pytest.raises(CargorideError, match="my_sweep.toml"):
        load_sweep(_sweep(tmp_path, CRASHING_AXES[case]))


@pytest.mark.parametrize("name", sorted(RESERVED_NAMES))
def test_sweep_axis_named_like_a_result_variable_is_refused_before_the_run(tmp_path, name):
    """An axis called ``status`` (or a metric's name) passes validation, runs every case, then
    crashes in ``Study.assemble`` (xarray: found in both data_vars and coords)."""
    from cargoride.studies.cases import run_case

    path = _sweep(tmp_path, {"name": name, "field": "current", "values": [0.0]},
                  history=["z_p"])  # fmt: skip
    try:
        study = load_sweep(path)
    except CargorideError as error:
        assert "my_sweep.toml" in str(error)
        return
    outputs = {case["id"]: run_case(case) for case in study.cases()}
    study.assemble(outputs)


@pytest.mark.parametrize(
    "axis",
    [{"name": "c", "field": "current", "values": []},
     {"name": "c", "field": "current", "values": [0.5, 0.5]},
     {"name": "c", "field": ".", "values": [0.5]}],
)  # fmt: skip
def test_sweep_axis_errors_name_the_sweep_file(tmp_path, axis):
    with pytest.raises(CargorideError, match="my_sweep.toml"):
        load_sweep(_sweep(tmp_path, axis))


@pytest.mark.parametrize(
    ("change", "field"),
    [({"n": 0.5}, "n"), ({"laws": {"alpha": {"kind": "polynomial",
                                             "coefficients": [0.0, 1e308, 1e308]}}}, "alpha"),
     ({"laws": {"k0": math.nan}}, "laws.k0")],
)  # fmt: skip
def test_damper_files_that_once_gave_nan_forces_get_a_clean_error(tmp_path, change, field):
    """n < 1 (z |z|^(n-1) at z = 0), a law that overflows, a NaN law: once loaded, then NaN."""
    data = json.loads(json.dumps(VALID_DAMPER))
    for key, value in change.items():
        data[key] = {**data[key], **value} if isinstance(value, dict) else value
    path = tmp_path / "my_damper.toml"
    path.write_text(tomli_w.dumps(data))
    with pytest.raises(CargorideError, match=f"my_damper.toml.*{field}"):
        load_damper(path)


# --- safe loading -----------------------------------------------------------------------------


def test_files_are_data_only_code_in_them_is_never_run(tmp_path, monkeypatch):
    """Strings that look like code stay strings (no eval); nothing is imported or executed."""
    monkeypatch.chdir(tmp_path)
    payload = "__import__('pathlib').Path('pwned').touch()"
    scenario = tmp_path / "s.toml"
    scenario.write_text(f'name = "{payload}"\nduration = 0.1\n[road]\ntype = "bump"\n')
    assert load_scenario(scenario).name == payload
    damper = tmp_path / "d.toml"
    damper.write_text(tomli_w.dumps({**VALID_DAMPER, "provenance": payload}))
    assert load_damper(damper).provenance == payload
    for text in (f'duration = "{payload}"\n', f"n = {payload}\n"):
        scenario.write_text(text)
        with pytest.raises(CargorideError, match="s.toml"):
            load_scenario(scenario)
    assert not (tmp_path / "pwned").exists()


def test_no_eval_exec_or_unpickling_of_user_files_in_the_package():
    """A scan of the source: no eval/exec, no pickle or yaml loading, no allow_pickle."""
    import re

    import cargoride

    banned = re.compile(r"\b(eval|exec)\(|pickle\.loads?\(|yaml\.load\(|allow_pickle\s*=\s*True"
                        r"|marshal\.loads?\(|shelve\.open\(")  # fmt: skip
    source = Path(cargoride.__file__).parent
    found = []
    for path in sorted(source.rglob("*.py")):
        for number, line in enumerate(path.read_text().splitlines(), start=1):
            if banned.search(line):
                found.append(f"{path.relative_to(source)}:{number}")
    assert found == []


def test_paths_in_a_scenario_resolve_relative_to_the_scenario_file(tmp_path, monkeypatch):
    """A damper file and a road file named relative to the scenario, read from another cwd;
    a sweep's base scenario relative to the sweep file."""
    from cargoride.damper.io import save_damper
    from cargoride.presets.spencer1997 import spencer1997

    project = tmp_path / "project"
    (project / "lab").mkdir(parents=True)
    save_damper(spencer1997(), project / "lab" / "damper.toml")
    d = np.arange(0.0, 40.0, 0.1)
    rows = "\n".join(f"{float(x)!r},{0.01 * math.sin(x)!r},0.0" for x in d)
    (project / "lab" / "road.csv").write_text("distance,left,right\n" + rows + "\n")
    (project / "s.toml").write_text(
        'duration = 0.5\nsample_rate = 100.0\n[damper]\nfile = "lab/damper.toml"\n'
        '[road]\ntype = "measured"\nfile = "lab/road.csv"\nspeed = 10.0\n'
    )
    (project / "sweeps").mkdir()
    (project / "sweeps" / "sw.toml").write_text(
        'scenario = "../s.toml"\n[[axis]]\nname = "current"\nfield = "current"\n'
        "values = [0.0, 1.0]\n"
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    scenario = load_scenario(Path("..") / "project" / "s.toml")
    assert scenario.configuration().secondary.dampers[0].provenance == spencer1997().provenance
    result = scenario.run()
    assert np.all(np.isfinite(result.data.z_p.values)) and result.data.road_height.max() > 0
    assert load_sweep(Path("..") / "project" / "sweeps" / "sw.toml").shape == (2,)


# --- the errors themselves --------------------------------------------------------------------


def test_errors_pickle_and_copy_whole():
    """An InputError raised in a worker process once failed to unpickle in the parent
    (TypeError: missing arguments), hiding the message behind another exception."""
    import copy
    import pickle

    from cargoride.errors import InputError, UnknownNameError, with_source

    errors = [
        InputError("road.speed", -1.0, "a number in (0, 100] m/s", "s.toml"),
        UnknownNameError("damper.preset", "spencr", ["spencer1997", "paper-reference"]),
        SimulationError("diverged at t = 1 s", 1.0, "z_p"),
    ]
    for error in errors:
        for again in (pickle.loads(pickle.dumps(error)), copy.copy(error)):
            assert type(again) is type(error) and str(again) == str(error)
            assert again.__dict__ == error.__dict__
    named = with_source(errors[1], "s.toml")
    assert isinstance(named, UnknownNameError) and named.source == "s.toml"
    assert str(named).startswith("s.toml: damper.preset = 'spencr'") and "spencer1997" in str(named)
    assert errors[1].source is None and with_source(errors[0], "other.toml") is errors[0]


def test_sweep_missing_key_is_named(tmp_path):
    path = tmp_path / "my_sweep.toml"
    path.write_text("[[axis]]\nfield = 'current'\nvalues = [0.0]\n")
    with pytest.raises(CargorideError, match=r"my_sweep.toml: axis.0.name = None .*required"):
        load_sweep(path)
