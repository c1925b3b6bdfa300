"""The command line: outputs, exit codes (0 ok, 2 bad input, 1 failed run), no tracebacks."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from cargoride.cli import app

runner = CliRunner()


def scenario_file(tmp_path: Path, extra: str = "") -> Path:
    path = tmp_path / "s.toml"
    path.write_text(
        'name = "cli test"\nduration = 1.5\nsample_rate = 200.0\ncurrent = 0.5\n'
        + extra
        + '[road]\ntype = "bump"\n'
    )
    return path


def test_run_writes_outputs(tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(app, ["run", str(scenario_file(tmp_path)), "-o", str(out)])
    assert result.exit_code == 0, result.output
    for name in ("results.nc", "summary.csv", "time_history.png", "psd.png"):
        assert (out / name).is_file()
    assert "peak_z_p" in (out / "summary.csv").read_text()
    again = runner.invoke(app, ["run", str(scenario_file(tmp_path)), "-o", str(out)])
    assert again.exit_code == 2
    assert "--overwrite" in again.output
    (out / "time_history.png").unlink()
    forced = runner.invoke(
        app, ["run", str(scenario_file(tmp_path)), "-o", str(out), "--overwrite", "--no-plots"]
    )
    assert forced.exit_code == 0
    assert not (out / "time_history.png").exists()  # --no-plots
    rows = dict(line.split(",")[:2] for line in (out / "summary.csv").read_text().splitlines())
    data = xr.open_dataset(out / "results.nc")
    peak = float(np.abs(data["z_p"]).max())
    assert float(rows["peak_z_p"]) == pytest.approx(peak, rel=1e-5)  # 6 digits in the CSV
    data.close()


def test_bad_input_exit_code_two(tmp_path):
    path = scenario_file(tmp_path, "durration = 3\n")
    result = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert "durration" in result.output and "Traceback" not in result.output


def test_failed_run_exit_code_one_keeps_partial(tmp_path):
    path = scenario_file(tmp_path)
    path.write_text(path.read_text() + "[solver]\nmax_steps = 50\n")
    out = tmp_path / "o"
    result = runner.invoke(app, ["run", str(path), "-o", str(out)])
    assert result.exit_code == 1
    assert "maximum number of steps" in result.output and "Traceback" not in result.output
    assert (out / "results.partial.nc").is_file()


def test_presets_and_modes(tmp_path):
    result = runner.invoke(app, ["presets"])
    assert result.exit_code == 0
    assert "paper-prototype" in result.output and "spencer1997" in result.output
    assert "baig" in result.output and "paper-corner" in result.output
    shown = runner.invoke(app, ["presets", "show", "baig"])
    assert shown.exit_code == 0 and "22000" in shown.output and "sprung_mass" in shown.output
    modes = runner.invoke(app, ["modes", str(scenario_file(tmp_path))])
    assert modes.exit_code == 0
    assert "secondary_fl" in modes.output


NUMERICS = ("numpy", "xarray", "pandas", "numba", "matplotlib", "scipy", "h5py", "panel", "bokeh")
HELP = """
import sys
from cargoride.cli import app
HELPS = (["--help"], ["run", "--help"], ["study", "sweep", "--help"], ["dashboard", "--help"])
for arguments in HELPS:
    try:
        app(arguments)
    except SystemExit:
        pass
print(sorted(set(sys.modules) & set({numerics})))
"""


def test_help_imports_no_numerics():
    """Issue 11: ``cargoride --help`` took 3-4 s, importing xarray, pandas and numba first."""
    code = HELP.format(numerics=NUMERICS)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "Usage" in done.stdout and done.stdout.splitlines()[-1] == "[]"
