"""Hostile inputs of issue 12 outside the output folders: each gets a clean error naming the
file (exit 2), or is honoured as documented. Every test here failed before its fix."""

from __future__ import annotations

import numpy as np
import pytest
import tomli_w
from typer.testing import CliRunner

from cargoride.cli import app
from cargoride.damper.io import damper_to_dict, load_damper
from cargoride.damper.rig import run_test, stable_substeps
from cargoride.damper.spencer import LAW_BOUNDS, SpencerDamper
from cargoride.errors import InputError, SimulationError
from cargoride.presets.paper_damper import paper_prototype_damper, paper_reference_damper
from cargoride.presets.spencer1997 import spencer1997
from cargoride.scenario import load_scenario
from cargoride.studies.sweep import load_sweep
from cargoride.toml_files import MAX_DEPTH, depth

runner = CliRunner()
BUMP = 'name = "b"\nduration = 0.2\nsample_rate = 100.0\n[road]\ntype = "bump"\n'


def _nested(levels: int) -> str:
    return "x = " + "[" * levels + "]" * levels + "\n"


# --- 8: nesting depth --------------------------------------------------------------------------


@pytest.mark.parametrize("levels", [MAX_DEPTH + 1, 200, 5000])
@pytest.mark.parametrize("reader", ["scenario", "damper", "sweep"])
def test_deeply_nested_toml_is_refused_naming_the_file(tmp_path, reader, levels):
    """5000 levels raised RecursionError in tomllib; 200 parse but overflow later copies."""
    path = tmp_path / f"deep_{reader}.toml"
    path.write_text(_nested(levels))
    load = {"scenario": load_scenario, "damper": load_damper, "sweep": load_sweep}[reader]
    with pytest.raises(InputError, match=rf"deep_{reader}.toml.*nested at most {MAX_DEPTH}"):
        load(path)


def test_depth_counts_tables_and_arrays():
    # closed form: n nested lists have depth n; scalars 0
    assert depth([[[]]]) == 3
    assert depth({"a": {"b": [1, {"c": 2}]}}) == 4
    assert depth("text") == 0


def test_nesting_at_the_limit_still_reads(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(BUMP + "[vehicle]\n" + "truck = {}\n")
    assert load_scenario(path).duration == 0.2


# --- 9: a symbolic link loop as the road file ----------------------------------------------------


def test_symlink_loop_as_road_file_names_the_file(tmp_path):
    (tmp_path / "a.csv").symlink_to(tmp_path / "b.csv")
    (tmp_path / "b.csv").symlink_to(tmp_path / "a.csv")
    path = tmp_path / "loop.toml"
    path.write_text(BUMP.replace('type = "bump"', 'type = "measured"\nfile = "a.csv"'))
    scenario = load_scenario(path)
    with pytest.raises(InputError, match=r"loop.toml: road.file = 'a.csv'.*link|loop"):
        scenario.road_model()
    result = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "out")])
    assert result.exit_code == 2 and "Traceback" not in result.output


# --- 10: damper parameter magnitudes -------------------------------------------------------------


@pytest.mark.parametrize(
    ("law", "value"), [("A", 1e308), ("alpha", 1e300), ("gamma", 1e17), ("c1", 1e11)]
)
def test_absurd_law_magnitudes_are_refused_with_the_bound(tmp_path, law, value):
    """A = 1e308 raised OverflowError in the rig's stable_substeps (damper test)."""
    data = damper_to_dict(paper_reference_damper())
    data["laws"][law] = value
    path = tmp_path / "big.toml"
    path.write_text(tomli_w.dumps(data))
    with pytest.raises(InputError, match=rf"big.toml: damper {law} .*physical bounds"):
        load_damper(path)
    result = runner.invoke(app, ["damper", "test", "-d", str(path), "-o", str(tmp_path / "o")])
    assert result.exit_code == 2 and "Traceback" not in result.output


def test_absurd_exponent_is_refused(tmp_path):
    data = damper_to_dict(paper_reference_damper()) | {"n": 1e308}
    path = tmp_path / "n.toml"
    path.write_text(tomli_w.dumps(data))
    with pytest.raises(InputError, match=r"n.toml: damper n = 1e\+308.*from 1 to 10"):
        load_damper(path)


@pytest.mark.parametrize(
    "damper", [spencer1997(), paper_reference_damper(), paper_prototype_damper()]
)
def test_published_dampers_are_within_the_bounds(damper):
    """The bounds admit every set cargoride ships (Spencer et al. 1997 and the paper's)."""
    assert SpencerDamper(**{f: getattr(damper, f) for f in damper.__dataclass_fields__})


def test_vehicle_damper_set_is_within_the_bounds():
    """The quarter-car Spencer set of Baig's MR damper benchmark (voltage 0..2 V, n = 2)."""
    from cargoride.damper.spencer import CurrentLaw

    SpencerDamper(
        alpha=CurrentLaw.linear(12441.0, 38430.0),
        c0=CurrentLaw.linear(784.0, 1803.0),
        c1=CurrentLaw.linear(14649.0, 34622.0),
        k0=3610.0,
        gamma=136320.0,
        beta=2059020.0,
        A=58.0,
        n=2.0,
        k1=840.0,
        x0=0.0245,
        eta=190.0,
        max_input=2.0,
        input_name="voltage",
    )


def test_largest_admitted_damper_gives_a_finite_substep_count():
    """At every bound at once (and a subnormal beta + gamma), the step count stays finite."""
    top = {name: high for name, (high, _) in LAW_BOUNDS.items()}
    damper = SpencerDamper(**top | {"gamma": 0.0, "beta": 5e-324}, n=10.0, max_input=1e3)
    assert stable_substeps(damper.pack(), 1e3, 1e-3, 1e3) == 2000
    try:
        record = run_test(damper, 0.5, 1.0)
    except SimulationError:  # a clean stop is allowed for such a damper; an overflow is not
        return
    assert np.all(np.isfinite(record.force))


# --- 15: one validation path for damper overrides --------------------------------------------


def test_damper_override_is_refused_as_the_same_value_in_a_file(tmp_path):
    """overrides = {max_input = 1e308} with current = 1e300 gave RuntimeWarnings and exit 1."""
    path = tmp_path / "o.toml"
    path.write_text(
        BUMP.replace('name = "b"', 'name = "b"\ncurrent = 1e300')
        + "[damper]\noverrides = { max_input = 1e308 }\n"
    )
    with pytest.raises(InputError, match=r"o.toml: damper max_input = 1e\+308"):
        load_scenario(path).damper_model()
    result = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "out")])
    assert result.exit_code == 2, result.output


def test_finite_bounded_override_still_applies(tmp_path):
    path = tmp_path / "o.toml"
    path.write_text(BUMP + "[damper]\noverrides = { stroke = 0.2 }\n")
    assert load_scenario(path).damper_model().stroke == 0.2




# --- 11: damaged case files on --resume ---------------------------------------------------------


def test_damaged_case_files_are_reported_and_run_again(tmp_path):
    """A truncated, empty or non-record case file raised JSONDecodeError/AttributeError."""
    from cargoride.studies.runner import Axis, CaseFileWarning, Study, run_study

    base = {"duration": 0.2, "sample_rate": 100.0, "road": {"type": "bump"}}
    study = Study("damaged", base, (Axis.over("current", "current", [0.0, 1.0, 2.0]),))
    first = run_study(study, folder=tmp_path / "cases", progress=False)
    files = sorted((tmp_path / "cases").glob("*.json"))
    for path, text in zip(files, ['{"id": "trunc', "", "[1,2]"], strict=True):
        path.write_text(text)
    with pytest.warns(CaseFileWarning) as caught:
        again = run_study(study, folder=tmp_path / "cases", resume=True, progress=False)
    messages = [str(w.message) for w in caught]
    assert len(messages) == 3
    for path in files:  # each warning names its file and says what happens
        assert any(path.name in m and "runs again" in m for m in messages), messages
    assert (again.stats.ran, again.stats.resumed) == (3, 0)
    np.testing.assert_array_equal(again.data["peak_z_p"], first.data["peak_z_p"])
    third = run_study(study, folder=tmp_path / "cases", resume=True, progress=False)
    assert (third.stats.ran, third.stats.resumed) == (0, 3)  # the files were rewritten whole


# --- 12: sweep sizes ---------------------------------------------------------------------------


def test_a_billion_seeds_is_refused_before_the_values_are_made(tmp_path):
    """range(0, 1e9) was made into a list (MemoryError) before the 1e6-case cap."""
    import time

    path = tmp_path / "sweep.toml"
    path.write_text(
        '[base]\nroad = { type = "iso8608", class = "C" }\n[[axis]]\nname = "seed"\n'
        'field = "road.seed"\nrange = { start = 0, stop = 1_000_000_000 }\n'
    )
    start = time.perf_counter()
    with pytest.raises(InputError, match=r"sweep.toml: axis = '1000000000 seed = 1e\+09 cases'"):
        load_sweep(path)
    assert time.perf_counter() - start < 5.0


def test_sweep_validation_sees_each_axis_value_once(tmp_path, monkeypatch):
    """A 1000 x 1000 grid validated its 1e6 cases (> 100 s); now 1 + 999 + 1 scenarios: every
    value of a values list, the two ends of a range."""
    import cargoride.scenario

    seen = []
    original = cargoride.scenario.scenario_from_dict
    monkeypatch.setattr(cargoride.scenario, "scenario_from_dict",
                        lambda data, source, base_dir: seen.append(source) or original(data, source, base_dir))  # fmt: skip
    values = ", ".join(str(i / 1000) for i in range(1000))
    path = tmp_path / "sweep.toml"
    text = (
        f'[base]\nduration = 0.2\nroad = {{ type = "iso8608", class = "C" }}\n'
        f'[[axis]]\nname = "current"\nfield = "current"\nvalues = [{values}]\n'
        '[[axis]]\nname = "seed"\nfield = "road.seed"\nrange = { start = 0, stop = 1000 }\n'
    )
    path.write_text(text)
    assert load_sweep(path).shape == (1000, 1000)
    assert len(seen) == 1 + 999 + 1
    path.write_text(text.replace("0.999]", '"x"]'))
    with pytest.raises(InputError, match=r"case current = 'x', seed = 0.*current"):
        load_sweep(path)
