"""Hostile inputs of issue 12 outside the output folders: each gets a clean error naming the
file (exit 2), or is honoured as documented. Each test of a fault failed before its fix; the
controls (valid inputs that must still work: ``..._still_...``, ``..._within_the_bounds``)
passed before and after."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import tomli_w
from typer.testing import CliRunner

from cargoride.cli import app
from cargoride.damper.io import damper_to_dict, load_damper
from cargoride.damper.rig import PAPER_AMPLITUDE, run_test, stable_substeps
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
    with pytest.raises(InputError, match=r"loop.toml: road.file = 'a.csv'.*Symlink loop"):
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
        record = run_test(damper, 0.5, PAPER_AMPLITUDE, 1.0)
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
    from cargoride.studies.grid import Axis, Study
    from cargoride.studies.runner import run_study
    from cargoride.studies.store import CaseFileWarning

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

    def counting(data, source, base_dir):
        seen.append(source)
        return original(data, source, base_dir)

    monkeypatch.setattr(cargoride.scenario, "scenario_from_dict", counting)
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


# --- 14: input accepted that should not be -------------------------------------------------------


@pytest.mark.parametrize(
    "line", ["current = true", "duration = false", "sample_rate = true", 'duration = "0.2"']
)
def test_booleans_and_strings_are_not_numbers(tmp_path, line):
    """current = true ran at 1.0 A (pydantic read true as 1.0)."""
    path = tmp_path / "s.toml"
    key = line.split()[0]
    text = "\n".join(row for row in BUMP.splitlines() if not row.startswith(key))
    path.write_text(f"{line}\n{text}\n")
    with pytest.raises(InputError, match=rf"s.toml: {key}.*valid number"):
        load_scenario(path)


def test_boolean_seed_and_override_are_refused(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(BUMP.replace('type = "bump"', 'type = "iso8608"\nseed = true'))
    with pytest.raises(InputError, match=r"road.seed.*not true or false"):
        load_scenario(path)
    path.write_text(BUMP + "[vehicle]\ntruck = { primary_damping = true }\n")
    with pytest.raises(InputError, match=r"vehicle.truck.primary_damping"):
        load_scenario(path)


def test_integer_numbers_still_read_as_floats(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(BUMP.replace("duration = 0.2", "duration = 1\ncurrent = [0, 1, 1, 2]"))
    scenario = load_scenario(path)
    assert scenario.duration == 1.0 and scenario.current == [0.0, 1.0, 1.0, 2.0]


def test_iso_road_with_both_k_and_class_is_refused(tmp_path):
    """k = 5 with class = "C" silently ran class C."""
    path = tmp_path / "s.toml"
    path.write_text(BUMP.replace('type = "bump"', 'type = "iso8608"\nk = 5\nclass = "C"'))
    with pytest.raises(InputError, match=r"s.toml: road .*road.k or road.class, not both"):
        load_scenario(path)


def _road_scenario(tmp_path: Path, header: str, scale: float) -> Path:
    rows = "\n".join(f"{d * scale},{0.01 * d * scale},{0.0}" for d in np.arange(0.0, 60.0, 0.5))
    (tmp_path / "road.csv").write_text(f"{header}\n{rows}\n")
    path = tmp_path / "s.toml"
    path.write_text(BUMP.replace('type = "bump"', 'type = "measured"\nfile = "road.csv"'))
    return path


def test_road_file_in_millimetres_is_read_as_millimetres(tmp_path):
    """A header 'distance [mm],left [mm],right [mm]' was read as metres (1000x the road)."""
    metres = load_scenario(_road_scenario(tmp_path, "distance,left,right", 1.0)).road_model()
    mm = "distance [mm],left [mm],right [mm]"
    millimetres = load_scenario(_road_scenario(tmp_path, mm, 1000.0)).road_model()
    np.testing.assert_allclose(millimetres.distance, metres.distance, rtol=1e-15)
    np.testing.assert_allclose(millimetres.left, metres.left, rtol=1e-15)


def test_road_file_with_another_unit_is_refused_naming_the_column(tmp_path):
    path = _road_scenario(tmp_path, "distance [m],left [in],right [m]", 1.0)
    with pytest.raises(InputError, match=r"road.csv: line 1: column 2 \('left \[in\]'\) unit"):
        load_scenario(path).road_model()


@pytest.mark.parametrize(
    ("option", "value"), [("--popsize", "-3"), ("--maxiter", "0"), ("--popsize", "0")]
)
def test_fit_settings_out_of_range_exit_two(tmp_path, option, value):
    """--popsize -3 was accepted."""
    records = tmp_path / "records"
    made = runner.invoke(app, ["damper", "test", "-o", str(records), "--frequencies", "0.5",
                               "--currents", "0,1", "--sample-rate", "50",
                               "--cycles", "2"])  # fmt: skip
    assert made.exit_code == 0, made.output
    result = runner.invoke(app, ["damper", "fit", str(records), "-o", str(tmp_path / "d.toml"),
                                 option, value])  # fmt: skip
    assert result.exit_code == 2 and option.strip("-") in result.output, result.output


@pytest.mark.parametrize("options", [["--delay", "1e9"], ["--delay", "0.6"], ["--cycles", "1"]])
def test_damper_test_writes_no_record_its_reader_refuses(tmp_path, options):
    """--delay 1e9 wrote records that read_csv refused (the loop no longer dissipates)."""
    out = tmp_path / "out"
    result = runner.invoke(app, ["damper", "test", "-o", str(out), "--frequencies", "0.5",
                                 "--currents", "0", *options])  # fmt: skip
    assert result.exit_code == 2, result.output
    assert not list(tmp_path.rglob("*.csv"))


def test_delay_below_a_quarter_period_still_writes_a_readable_record(tmp_path):
    from cargoride.damper.record_files import read_records

    out = tmp_path / "out"
    result = runner.invoke(app, ["damper", "test", "-o", str(out), "--frequencies", "0.5",
                                 "--currents", "0", "--delay", "0.05"])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert len(read_records([out])) == 1


# --- 15: solver settings -------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("settings", "allowed"),
    [("max_steps = 0", ">= 1"), ("max_steps = -5", ">= 1"),
     ('method = "scipy-RK45"\nmax_steps = 100', "dopri5")],
)  # fmt: skip
def test_bad_step_budget_is_input_error_not_a_failed_run(tmp_path, settings, allowed):
    """max_steps = 0 ran and exited 1 ("maximum number of steps reached at t = 0"); scipy
    methods ignored max_steps silently."""
    path = tmp_path / "s.toml"
    path.write_text(BUMP + f"[solver]\n{settings}\n")
    with pytest.raises(InputError, match=rf"s.toml: solver.max_steps = .*{allowed}"):
        load_scenario(path).solver_options()
    result = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "out")])
    assert result.exit_code == 2, result.output


# --- 16: messages that name the file ------------------------------------------------------------


def test_inline_damper_parameters_errors_name_the_scenario_file(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(BUMP + '[damper]\nparameters = { laws = "x" }\n')
    with pytest.raises(InputError, match=r"^.*s.toml: damper.parameters.laws = 'x'"):
        load_scenario(path).damper_model()


def test_modes_of_a_model_held_by_no_spring_names_the_file(tmp_path):
    """A subnormal spring stiffness: 'phi_p is held by no spring' without the file (modes)."""
    path = tmp_path / "s.toml"
    path.write_text(BUMP + "[vehicle]\nsecondary = { spring_stiffness = 1e-310 }\n")
    with pytest.raises(InputError, match=r"s.toml: geometry .*held by no spring"):
        load_scenario(path).model()
    result = runner.invoke(app, ["modes", str(path)])
    assert result.exit_code == 2 and "s.toml" in result.output, result.output


# --- 17: every output path stays inside the output folder ----------------------------------------


@pytest.mark.parametrize("prefix", ["../../escaped", "sub/x", "..", "", "/abs"])
def test_record_prefix_cannot_leave_the_output_folder(tmp_path, prefix):
    """--prefix ../../escaped wrote outside -o and said it wrote into it."""
    out = tmp_path / "a" / "b" / "out"
    result = runner.invoke(app, ["damper", "test", "-o", str(out), "--prefix", prefix,
                                 "--frequencies", "0.5", "--currents", "0"])  # fmt: skip
    assert result.exit_code == 2 and "prefix" in result.output, result.output
    assert not list(tmp_path.rglob("*.csv"))


@pytest.mark.parametrize(
    "source", ["range = { start = true, stop = 3 }", "linspace = { start = 0, stop = true }"]
)
def test_sweep_spans_refuse_booleans(tmp_path, source):
    """range.start = true was range(1, 3)."""
    path = tmp_path / "sweep.toml"
    path.write_text(f'[[axis]]\nname = "c"\nfield = "current"\n{source}\n')
    with pytest.raises(InputError, match=r"sweep.toml: axis.0.(range.start|linspace.stop)"):
        load_sweep(path)
