"""Every command with bad options and bad files (issue 6): exit code 2, one message on stderr
naming what is wrong, no traceback; ``--debug`` shows the traceback instead."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from cargoride.cli import app
from cargoride.errors import InputError

runner = CliRunner()


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    """Good and bad input files, a folder of good records and a non-empty output folder."""
    folder = tmp_path_factory.mktemp("cli")
    paths = {
        "scenario": folder / "s.toml",
        "misspelt": folder / "misspelt.toml",
        "preset": folder / "preset.toml",
        "binary": folder / "binary.toml",
        "damper": folder / "half_damper.toml",
        "sweep": folder / "sweep.toml",
        "sweep_field": folder / "sweep_field.toml",
        "sweep_ok": folder / "sweep_ok.toml",
        "a_file": folder / "a_file",
        "bad_record": folder / "bad_0.5Hz_1A.csv",
        "full": folder / "full",
        "records": folder / "records",
    }
    paths["scenario"].write_text('duration = 0.2\nsample_rate = 100.0\n[road]\ntype = "bump"\n')
    paths["misspelt"].write_text('durration = 0.2\n[road]\ntype = "bump"\n')
    paths["preset"].write_text('duration = 0.2\n[damper]\npreset = "spencr1997"\n')
    paths["binary"].write_bytes(b"\xff\xfe\x00\x01 = 3")
    paths["damper"].write_text('format = "cargoride-damper"\nn = 2.0\n[laws]\nc0 = 1.0\n')
    paths["sweep"].write_text(
        f'scenario = "{paths["scenario"].name}"\n[[axis]]\nname = "current"\nfeild = "current"\n'
        "values = [0.0]\n"
    )
    paths["sweep_field"].write_text(
        f'scenario = "{paths["scenario"].name}"\n[[axis]]\nname = "c"\nfield = "curent"\n'
        "values = [0.0]\n"
    )
    paths["sweep_ok"].write_text(paths["sweep_field"].read_text().replace("curent", "current"))
    paths["a_file"].write_text("not a folder")
    paths["bad_record"].write_text("time,displacement,force\n0,0,0\n1,1,1\n")
    paths["full"].mkdir()
    (paths["full"] / "results.nc").write_text("finished work")
    made = runner.invoke(
        app,
        ["damper", "test", "-o", str(paths["records"]), "--frequencies", "0.5",
         "--currents", "0,1", "--sample-rate", "50", "--cycles", "2"],
    )  # fmt: skip
    assert made.exit_code == 0, made.output
    return paths


BAD_INPUTS = {
    "run: missing scenario": (["run", "{folder}/nope.toml"], "nope.toml"),
    "run: misspelt key": (["run", "{misspelt}"], "did you mean 'duration'"),
    "run: folder as scenario": (["run", "{folder}"], "an existing TOML file"),
    "run: output is a file": (["run", "{scenario}", "-o", "{a_file}"], "a_file"),
    "run: non-empty output": (["run", "{scenario}", "-o", "{full}"], "--overwrite"),
    "run: unknown option": (["run", "{scenario}", "--bogus"], "No such option"),
    "run: option without value": (["run", "{scenario}", "-o"], "requires an argument"),
    "presets: extra argument": (["presets", "extra"], "unexpected extra argument"),
    "modes: bad --dampers": (["modes", "{scenario}", "--dampers", "lockd"], "locked"),
    "modes: missing scenario": (["modes", "{folder}/nope.toml"], "nope.toml"),
    "damper design: negative frequency": (["damper", "design", "--frequency", "-1"],
                                          "frequency = -1.0"),
    "damper design: NaN amplitude": (["damper", "design", "--amplitude-mm", "nan"], "amplitude"),
    "damper design: bad currents": (["damper", "design", "--currents", "0,a"], "--currents"),
    "damper design: current above range": (["damper", "design", "--currents", "9"], "0 to 2"),
    "damper design: figure type": (["damper", "design", "-o", "{folder}/loops.xyz"], "loops.xyz"),
    "damper test: misspelt preset": (["damper", "test", "-o", "{folder}/t1", "--preset",
                                      "paper-referense"], "did you mean 'paper-reference'"),
    "damper test: missing damper file": (["damper", "test", "-o", "{folder}/t2", "-d",
                                          "{folder}/nope.toml"], "nope.toml"),
    "damper test: incomplete damper file": (["damper", "test", "-o", "{folder}/t3", "-d",
                                             "{damper}"], "half_damper.toml"),
    "damper test: binary damper file": (["damper", "test", "-o", "{folder}/t4", "-d",
                                         "{binary}"], "binary.toml"),
    "damper test: zero cycles": (["damper", "test", "-o", "{folder}/t5", "--cycles", "0"],
                                 "cycles"),
    "damper test: slow sampling": (["damper", "test", "-o", "{folder}/t6", "--sample-rate", "1"],
                                   "sample_rate"),
    "damper test: endless test": (["damper", "test", "-o", "{folder}/t7", "--cycles", "1e12"],
                                  "samples per record"),
    "damper test: output is a file": (["damper", "test", "-o", "{a_file}"], "a_file"),
    "damper test: unwritable output": (["damper", "test", "-o", "/proc/cargoride-test"],
                                       "/proc/cargoride-test"),
    "damper test: existing records": (["damper", "test", "-o", "{records}", "--frequencies",
                                       "0.5", "--currents", "0", "--sample-rate", "50"],
                                      "overwrite"),
    "damper fit: missing record": (["damper", "fit", "{folder}/nope.csv", "-o", "{folder}/f.toml"],
                                   "nope.csv"),
    "damper fit: short record": (["damper", "fit", "{bad_record}", "-o", "{folder}/f.toml"],
                                 "bad_0.5Hz_1A.csv"),
    "damper fit: zero workers": (["damper", "fit", "{records}", "-o", "{folder}/f.toml",
                                  "--workers", "0"], "workers"),
    "damper fit: misspelt parallel": (["damper", "fit", "{records}", "-o", "{folder}/f.toml",
                                       "--parallel", "thread"], "did you mean 'threads'"),
    "damper fit: unknown parameter": (["damper", "fit", "{records}", "-o", "{folder}/f.toml",
                                       "--current-dependent", "alfa"], "did you mean 'alpha'"),
    "damper fit: bad unit": (["damper", "fit", "{records}", "-o", "{folder}/f.toml", "--unit",
                              "force=kn"], "did you mean 'kN'"),
    "damper fit: bad column option": (["damper", "fit", "{records}", "-o", "{folder}/f.toml",
                                       "--column", "force"], "CHANNEL=NAME"),
    "damper fit: existing output": (["damper", "fit", "{records}", "-o", "{scenario}"],
                                    "--overwrite"),
    "damper plot: misspelt preset": (["damper", "plot", "{records}", "-o", "{folder}/p.png",
                                      "--preset", "spencer"], "did you mean 'spencer1997'"),
    "damper plot: record of no known type": (["damper", "plot", "{a_file}", "-o",
                                              "{folder}/p.png"], "a_file"),
    "study sweep: missing file": (["study", "sweep", "{folder}/nope.toml"], "nope.toml"),
    "study sweep: misspelt axis key": (["study", "sweep", "{sweep}", "-o", "{folder}/s1"],
                                       "sweep.toml"),
    "study sweep: misspelt scenario field": (["study", "sweep", "{sweep_field}", "-o",
                                              "{folder}/s2"], "curent"),
    "study sweep: zero workers": (["study", "sweep", "{sweep_field}", "--workers", "0"],
                                  "--workers"),
    "study sweep: serial and dask": (["study", "sweep", "{sweep_ok}", "--serial", "--dask",
                                      "-o", "{folder}/s3"], "--serial"),
    "study paper: output is a file": (["study", "paper", "-o", "{a_file}"], "a_file"),
    "study paper: non-empty output": (["study", "paper", "-o", "{full}"], "--overwrite"),
}  # fmt: skip


def _args(template: list[str], files: dict[str, Path]) -> list[str]:
    names = {**{k: str(v) for k, v in files.items()}, "folder": str(files["scenario"].parent)}
    return [part.format(**names) for part in template]


@pytest.mark.parametrize("case", list(BAD_INPUTS))
def test_bad_input_exits_two_with_a_message_and_no_traceback(files, case):
    template, expected = BAD_INPUTS[case]
    result = runner.invoke(app, _args(template, files))
    assert result.exit_code == 2, (result.output, result.exception)
    assert isinstance(result.exception, SystemExit), result.exception
    message = " ".join(result.stderr.split())
    assert expected in message, message
    assert "Traceback" not in result.output
    assert result.stdout.strip() == "" or "records written" not in result.stdout


DEBUG_CASES = ["run: misspelt key", "damper test: misspelt preset", "study sweep: missing file",
               "damper test: unwritable output"]  # fmt: skip


@pytest.mark.parametrize("case", DEBUG_CASES)
def test_debug_raises_the_error_itself(files, case):
    template, _ = BAD_INPUTS[case]
    result = runner.invoke(app, ["--debug", *_args(template, files)])
    assert result.exit_code == 1
    assert isinstance(result.exception, InputError | OSError), result.exception


def test_failed_run_exits_one_and_keeps_the_partial_result(files, tmp_path):
    scenario = tmp_path / "short.toml"
    scenario.write_text(files["scenario"].read_text() + "[solver]\nmax_steps = 20\n")
    result = runner.invoke(app, ["run", str(scenario), "-o", str(tmp_path / "out")])
    assert result.exit_code == 1
    assert "run failed" in result.stderr and "Traceback" not in result.output
    assert (tmp_path / "out" / "results.partial.nc").is_file()


def test_the_installed_command_prints_no_traceback_unless_debug(files):
    """The real process: stderr, exit codes and ``--debug`` as a user sees them."""
    command = [sys.executable, "-m", "cargoride.cli"]
    environment = {**os.environ, "COLUMNS": "200"}
    options = {"capture_output": True, "text": True, "env": environment, "timeout": 300}
    plain = subprocess.run([*command, "run", str(files["misspelt"])], **options)
    assert plain.returncode == 2
    assert "did you mean 'duration'" in plain.stderr and "Traceback" not in plain.stderr
    assert plain.stdout == ""
    debug = subprocess.run([*command, "--debug", "run", str(files["misspelt"])], **options)
    assert debug.returncode == 1
    assert "Traceback" in debug.stderr and "UnknownKeyError" in debug.stderr


def test_brackets_in_messages_are_printed_not_taken_for_markup(tmp_path):
    """rich took ``[laws]`` in a message for a markup tag and dropped it."""
    damper = tmp_path / "no_laws.toml"
    damper.write_text("n = 2.0\n")
    result = runner.invoke(app, ["damper", "test", "-o", str(tmp_path / "x"), "-d", str(damper)])
    assert result.exit_code == 2
    assert "[laws]" in " ".join(result.stderr.split())


@pytest.mark.parametrize(
    "template",
    [["run", "{binary}"], ["modes", "{binary}"], ["study", "sweep", "{binary}"],
     ["run", "{scenario}", "-o", "/proc/cargoride-run"]],
    ids=["run binary", "modes binary", "sweep binary", "run unwritable output"],
)  # fmt: skip
def test_main_cli_bad_files_exit_two(files, template):
    result = runner.invoke(app, _args(template, files))
    assert result.exit_code == 2, result.exception


def test_misspelt_preset_in_a_scenario_names_the_file(files):
    result = runner.invoke(app, ["run", str(files["preset"]), "-o", str(files["full"] / "p")])
    assert result.exit_code == 2
    message = " ".join(result.stderr.split())
    assert "did you mean 'spencer1997'" in message and "preset.toml" in message


@pytest.mark.slow
def test_unreachable_scheduler_exits_two(files, tmp_path):
    address = "tcp://127.0.0.1:9"
    arguments = ["study", "sweep", str(files["sweep_ok"]), "-o", str(tmp_path / "o")]
    result = runner.invoke(app, [*arguments, "--scheduler", address])
    assert result.exit_code == 2, result.exception


# Output folders, exit codes and user text (issue 12, items 1-3, 6, 13 and 15).


def bump(folder: Path, extra: str = "", name: str = "bump", duration: str = "1.0") -> Path:
    """``B`` of issue 12: a small valid bump scenario (1 s at 200 Hz)."""
    path = folder / f"{name}.toml"
    path.write_text(f'duration = {duration}\nsample_rate = 200.0\n{extra}[road]\ntype = "bump"\n')
    return path


def finished_run(folder: Path, scenario: Path) -> Path:
    result = runner.invoke(app, ["run", str(scenario), "-o", str(folder), "--no-plots"])
    assert result.exit_code == 0, result.output
    return folder


@pytest.mark.parametrize("output", ["", ".", "..", "{cwd}"])
@pytest.mark.parametrize("command", ["run", "study sweep"])
def test_overwrite_never_deletes_the_working_folder(tmp_path, monkeypatch, output, command):
    """Issue 12 item 1: ``-o "" --overwrite`` and ``-o .`` deleted everything in the folder."""
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    scenario = bump(work)
    (work / "sweep.toml").write_text(
        'scenario = "bump.toml"\n[[axis]]\nname = "c"\nfield = "current"\nvalues = [0.0]\n'
    )
    (work / "thesis.tex").write_text("years of work")
    arguments = {
        "run": ["run", str(scenario)],
        "study sweep": ["study", "sweep", "sweep.toml", "--serial"],
    }[command]
    result = runner.invoke(app, [*arguments, "-o", output.format(cwd=work), "--overwrite"])
    assert result.exit_code == 2, result.output
    assert "--output" in result.stderr and "Traceback" not in result.output
    assert (work / "thesis.tex").read_text() == "years of work" and scenario.is_file()


@pytest.mark.parametrize(
    ("extra", "duration"),
    [("current = 5.0\n", "1.0"), ("", "nan"), ("[solver]\nrtol = -1\n", "1.0")],
    ids=["current beyond the damper", "NaN duration", "negative rtol"],
)
def test_overwrite_with_a_bad_scenario_keeps_the_previous_result(tmp_path, extra, duration):
    """Issue 12 item 2: the old results were deleted before the scenario was fully checked."""
    out = finished_run(tmp_path / "out", bump(tmp_path))
    before = (out / "results.nc").read_bytes()
    bad = bump(tmp_path, extra, name="bad", duration=duration)
    result = runner.invoke(app, ["run", str(bad), "-o", str(out), "--overwrite"])
    assert result.exit_code == 2, result.output
    assert (out / "results.nc").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml", "bump.toml", "out"]


def test_the_folder_of_the_inputs_is_never_an_output(tmp_path):
    """Issue 12 item 2: ``-o`` the folder of the scenario and its road CSV deleted both."""
    rows = "".join(f"{10 * i},0,0\n" for i in range(20))
    (tmp_path / "road.csv").write_text("distance,left,right\n" + rows)
    scenario = tmp_path / "measured.toml"
    scenario.write_text('duration = 1.0\n[road]\ntype = "measured"\nfile = "road.csv"\n')
    for output in (tmp_path, tmp_path.parent):
        result = runner.invoke(app, ["run", str(scenario), "-o", str(output), "--overwrite"])
        assert result.exit_code == 2, result.output
        assert "the folder of the input" in " ".join(result.stderr.split())
    assert scenario.is_file() and (tmp_path / "road.csv").is_file()


def test_overwrite_refuses_a_folder_cargoride_did_not_write(files):
    result = runner.invoke(app, ["run", str(files["scenario"]), "-o", str(files["full"]),
                                 "--overwrite"])  # fmt: skip
    assert result.exit_code == 2
    assert "delete it yourself" in " ".join(result.stderr.split())
    assert (files["full"] / "results.nc").read_text() == "finished work"


@pytest.mark.parametrize(
    "fault",
    [KeyboardInterrupt(), OSError(28, "No space left on device", "results.nc"),
     ZeroDivisionError("a bug")],
    ids=["interrupted", "disk full", "unexpected error"],
)  # fmt: skip
def test_a_replacement_that_fails_keeps_the_previous_result(tmp_path, monkeypatch, fault):
    """Issue 12 item 4: with ``--overwrite`` onto a finished result a failed write left nothing;
    every class of exception gets its exit code and one message without a traceback."""
    from cargoride.results import Result

    out = finished_run(tmp_path / "out", bump(tmp_path))
    before = (out / "results.nc").read_bytes()

    def fail(self, path):  # noqa: ARG001
        path.write_bytes(b"half a file")
        raise fault

    monkeypatch.setattr(Result, "save", fail)
    result = runner.invoke(app, ["run", str(bump(tmp_path)), "-o", str(out), "--overwrite"])
    expected = {KeyboardInterrupt: 130, OSError: 1, ZeroDivisionError: 1}[type(fault)]
    assert result.exit_code == expected, result.output
    assert isinstance(result.exception, SystemExit) and "Traceback" not in result.output
    assert (out / "results.nc").read_bytes() == before
    assert "is unchanged" in result.stderr
    if isinstance(fault, ZeroDivisionError):
        assert "unexpected error: ZeroDivisionError: a bug" in result.stderr


def test_a_failed_run_onto_a_previous_result_keeps_both(tmp_path):
    out = finished_run(tmp_path / "out", bump(tmp_path))
    before = (out / "results.nc").read_bytes()
    failing = bump(tmp_path, "[solver]\nmax_steps = 20\n", name="failing")
    result = runner.invoke(app, ["run", str(failing), "-o", str(out), "--overwrite"])
    assert result.exit_code == 1
    assert (out / "results.nc").read_bytes() == before
    (kept,) = tmp_path.glob("out.incomplete-*")
    assert (kept / "results.partial.nc").is_file()
    assert str(kept) in " ".join(result.stderr.split())


HOLD_LOCK = (
    "import sys, time; from cargoride.output_folder import output_folder\n"
    "with output_folder(sys.argv[1], 'study sweep', resume=True):\n"
    "    print('locked', flush=True); time.sleep(60)\n"
)


@pytest.mark.parametrize("command", ["run", "study sweep"])
def test_a_second_writer_gets_exit_two_naming_the_folder_and_the_other_process(tmp_path, command):
    """Issue 12 item 3: two studies into one folder both wrote; there was no lock."""
    out = tmp_path / "out"
    holder = subprocess.Popen([sys.executable, "-c", HOLD_LOCK, str(out)], stdout=subprocess.PIPE,
                              text=True)  # fmt: skip
    try:
        assert holder.stdout is not None and holder.stdout.readline() == "locked\n"
        scenario = bump(tmp_path)
        sweep = tmp_path / "sweep.toml"
        sweep.write_text(
            'scenario = "bump.toml"\n[[axis]]\nname = "c"\nfield = "current"\nvalues = [0.0]\n'
        )
        arguments = {
            "run": ["run", str(scenario), "--overwrite"],
            "study sweep": ["study", "sweep", str(sweep), "--resume"],
        }[command]
        result = runner.invoke(app, [*arguments, "-o", str(out)])
        assert result.exit_code == 2, result.output
        message = " ".join(result.stderr.split())
        assert str(out) in message and f"process {holder.pid} (cargoride study sweep)" in message
        assert sorted(p.name for p in out.iterdir()) == [".cargoride-output.json"]
    finally:
        holder.kill()
        holder.communicate()


def test_markup_in_a_scenario_name_and_an_output_path_is_printed_as_written(tmp_path):
    """Issue 12 item 6: ``name = "[/bold] x"`` or ``-o 'out/[/b]res'`` raised MarkupError."""
    scenario = bump(tmp_path)
    scenario.write_text('name = "[/bold] x :thumbs_up:"\n' + scenario.read_text())
    out = tmp_path / "out" / "[/b]res"
    result = runner.invoke(app, ["run", str(scenario), "-o", str(out), "--no-plots"])
    assert result.exit_code == 0, result.output
    assert "[/bold] x :thumbs_up:" in result.stdout
    assert f"results written to {out}/" in " ".join(result.stdout.split())


MARKUP_PIECES = ["[", "]", "[/]", "/", "b", "bold", "red", ":", "smile", "$", "\\", " ", "é"]
USER_TEXT = st.lists(st.sampled_from(MARKUP_PIECES) | st.text(max_size=2), min_size=1).map("".join)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=USER_TEXT.filter(lambda s: s.isprintable() and s.strip() == s and 0 < len(s) < 24))
def test_any_scenario_name_reaches_the_console_as_written(name):
    """Property: user text (here the scenario name in the summary table) is never markup."""
    with tempfile.TemporaryDirectory() as folder:
        scenario = Path(folder, "s.toml")
        scenario.write_text(
            f"name = {json.dumps(name, ensure_ascii=False)}\nduration = 0.05\nsample_rate = 100.0\n"
            '[road]\ntype = "bump"\n'
        )
        out = Path(folder, "out")
        result = runner.invoke(app, ["run", str(scenario), "-o", str(out), "--no-plots"])
        assert result.exit_code == 0, result.output
        assert name in result.stdout


@settings(max_examples=200, deadline=None)
@given(text=USER_TEXT | st.text(max_size=40))
def test_any_message_reaches_stderr_as_written(text):
    """Property: an error message carrying user text prints that text, brackets and all."""
    from cargoride.cli.common import err_console, report_error

    with err_console.capture() as captured:
        code = report_error(InputError("name", text, "[bold]anything[/] :smile:"))
    assert code == 2
    assert captured.get() == f"error: name = {text!r} is not allowed: [bold]anything[/] :smile:\n"


def test_deeply_nested_toml_exits_two_without_a_traceback(tmp_path):
    """Issue 12 item 8 (the CLI's half): RecursionError is bad input, not a crash."""
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 5000 + "]" * 5000 + "\n")
    result = runner.invoke(app, ["run", str(deep), "-o", str(tmp_path / "o")])
    assert result.exit_code == 2, result.output
    assert "TOML nested at most 32 tables or arrays deep" in result.stderr  # toml_files
    assert "Traceback" not in result.output


def test_oserror_on_an_input_exits_two_in_every_command(files, tmp_path, monkeypatch):
    """Issue 11: an OSError exited 1 from ``run`` and 2 from ``damper``."""
    import cargoride.scenario

    def unreadable(path):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(cargoride.scenario, "load_scenario", unreadable)
    for arguments in (["run", str(files["scenario"])], ["modes", str(files["scenario"])]):
        result = runner.invoke(app, [*arguments])
        assert result.exit_code == 2, result.output
        assert "Permission denied" in result.stderr


def test_an_unwritable_output_is_refused_before_anything_is_simulated(files, monkeypatch):
    """Issue 12 item 15: an unwritable ``-o`` was found only after the simulation (exit 1)."""
    from cargoride.scenario import Scenario

    def must_not_run(self, throw=True):  # noqa: ARG001
        raise AssertionError("simulated before the output folder was checked")

    monkeypatch.setattr(Scenario, "run", must_not_run)
    result = runner.invoke(app, ["run", str(files["scenario"]), "-o", "/proc/cargoride-run"])
    assert result.exit_code == 2, result.output
    assert "/proc/cargoride-run" in result.stderr and "can be written" in result.stderr
