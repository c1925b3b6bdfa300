"""``cargoride damper``: test rig to CSV, fit to a damper file, plot, design; error exits."""

import pytest
from typer.testing import CliRunner

from cargoride.cli.damper import damper_app
from cargoride.damper.io import load_damper

runner = CliRunner()


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    folder = tmp_path_factory.mktemp("records")
    result = runner.invoke(
        damper_app,
        ["test", "-o", str(folder), "--frequencies", "0.5", "--currents", "0,1,2",
         "--noise", "0.01", "--sample-rate", "100"],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "3 records written" in result.output
    return folder


def test_test_writes_csv_records(records):
    names = sorted(p.name for p in records.iterdir())
    assert names == ["record_0.5Hz_0A.csv", "record_0.5Hz_1A.csv", "record_0.5Hz_2A.csv"]
    text = (records / "record_0.5Hz_1A.csv").read_text()
    assert "# frequency = 0.5 Hz" in text and "# current = 1 A" in text
    assert "force_positive = tension" in text
    again = runner.invoke(damper_app, ["test", "-o", str(records), "--currents", "0"])
    assert again.exit_code == 2
    assert "overwrite" in again.output


def test_fit_writes_a_damper_file_and_plots(records, tmp_path):
    out = tmp_path / "fitted.toml"
    figure = tmp_path / "loops.png"
    result = runner.invoke(
        damper_app,
        ["fit", str(records), "-o", str(out), "--maxiter", "3", "--popsize", "4",
         "--plot", str(figure)],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "NRMSE" in result.output
    damper = load_damper(out)
    assert damper.max_input == 2.0
    assert figure.stat().st_size > 10_000
    plotted = tmp_path / "again.png"
    result = runner.invoke(damper_app, ["plot", str(records), "-o", str(plotted), "-d", str(out)])
    assert result.exit_code == 0, result.output
    assert plotted.exists()


def test_plot_measurements_only(records, tmp_path):
    result = runner.invoke(damper_app, ["plot", str(records), "-o", str(tmp_path / "m.png")])
    assert result.exit_code == 0, result.output


def test_bad_input_exits_with_2(records, tmp_path):
    bad = tmp_path / "bad_0.5Hz_1A.csv"
    bad.write_text("time,displacement\n0,0\n1,1\n")
    result = runner.invoke(damper_app, ["fit", str(bad), "-o", str(tmp_path / "d.toml")])
    assert result.exit_code == 2
    assert "missing column 'force'" in result.output
    result = runner.invoke(
        damper_app, ["test", "-o", str(tmp_path / "x"), "--preset", "paper-refrence"]
    )
    assert result.exit_code == 2
    assert "did you mean 'paper-reference'" in result.output
    result = runner.invoke(damper_app, ["test", "-o", str(tmp_path / "y"), "--currents", "a,b"])
    assert result.exit_code == 2


def test_design_command(tmp_path):
    figure = tmp_path / "design.png"
    result = runner.invoke(damper_app, ["design", "-o", str(figure)])
    assert result.exit_code == 0, result.output
    assert "peak force" in result.output
    assert figure.exists()


def test_design_model_on_the_rig(tmp_path):
    out = tmp_path / "design_records"
    result = runner.invoke(
        damper_app, ["test", "-o", str(out), "--design-model", "--currents", "0,2"]
    )
    assert result.exit_code == 0, result.output
    assert "eqs. (1)-(13)" in (out / "record_0.5Hz_2A.csv").read_text()


def test_plot_with_column_mapping_and_units(records, tmp_path):
    source = (records / "record_0.5Hz_1A.csv").read_text()
    renamed = tmp_path / "utm_0.5Hz_1A.csv"
    renamed.write_text(source.replace("force [N]", "Load").replace("displacement [mm]", "pos"))
    result = runner.invoke(
        damper_app,
        ["plot", str(renamed), "-o", str(tmp_path / "p.png"), "--column", "force=Load",
         "--column", "displacement=pos", "--unit", "displacement=mm", "--preset",
         "paper-reference"],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    nrmse = float(result.output.split("NRMSE")[1].split("%")[0])
    assert nrmse < 2.0
    result = runner.invoke(
        damper_app, ["plot", str(renamed), "-o", str(tmp_path / "q.png"), "--column", "force"]
    )
    assert result.exit_code == 2
    assert "CHANNEL=NAME" in result.output
