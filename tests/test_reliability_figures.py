"""User strings in figures (issue 12, item 7): a ``$...$`` in a scenario, sweep, axis or choice
name, a value or a unit is drawn as typed; matplotlib's mathtext once stopped the plot step."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from cargoride.cli import app
from cargoride.report.text import plain

runner = CliRunner()
NAMES = ["$x^$", r"$\frac{$", "cost $5 and $6", "$$", r"a\$b$"]


@pytest.mark.parametrize("name", NAMES)
def test_run_with_mathtext_in_the_name_writes_its_figures(tmp_path, name):
    path = tmp_path / "s.toml"
    escaped = name.replace("\\", "\\\\")
    path.write_text(
        f'name = "{escaped}"\nduration = 0.2\nsample_rate = 100.0\n[road]\ntype = "bump"\n'
    )
    result = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "out")])
    assert result.exit_code == 0, result.output
    for figure in ("time_history.png", "psd.png", "srs.png", "fds.png", "cargo_lights.png"):
        assert (tmp_path / "out" / figure).stat().st_size > 1000


def test_sweep_with_mathtext_in_names_values_and_units_writes_its_report(tmp_path):
    (tmp_path / "sweep.toml").write_text(
        'name = "$x^$ sweep"\n[base]\nduration = 0.2\nsample_rate = 100.0\n'
        'road = { type = "bump" }\n'
        '[[axis]]\nname = "road$"\nunits = "$m^$"\n'
        'choices = { "$a^$" = { current = 0.0 }, "$b_$" = { current = 1.0 } }\n'
    )
    result = runner.invoke(
        app, ["study", "sweep", str(tmp_path / "sweep.toml"), "-o", str(tmp_path / "out"),
              "--serial", "--no-progress"],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    assert list((tmp_path / "out").rglob("*.png"))


def test_plain_escapes_every_dollar():
    # matplotlib draws an escaped \$ as $ and reads no mathtext without an unescaped pair
    assert plain("cost $5 and $6") == r"cost \$5 and \$6"
    assert plain(3.5) == "3.5"
