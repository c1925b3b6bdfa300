"""Every command with bad options and bad files (issue 6): exit code 2, one message on stderr
naming what is wrong, no traceback; ``--debug`` shows the traceback instead."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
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
    assert "Traceback" in debug.stderr and "InputError" in debug.stderr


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
