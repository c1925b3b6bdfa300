"""``[control] law = "schedule"`` with ``schedule_file``: a CSV of (t [s], I [A]) points read
relative to the scenario file, equal to the same table given inline; bad files are refused
naming the file, the line and the value."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cargoride.control import MAX_SCHEDULE, ControlLaw, read_schedule
from cargoride.errors import InputError
from cargoride.scenario import load_scenario

TABLE = ((0.0, 0.0), (0.2, 2.0), (0.35, 0.5))
BASE = 'duration = 0.5\nsample_rate = 1000.0\n[road]\ntype = "bump"\n'


def scenario(tmp_path: Path, control: str, csv: str | None) -> Path:
    (tmp_path / "data").mkdir(parents=True, exist_ok=True)
    if csv is not None:
        (tmp_path / "data" / "profile.csv").write_text(csv)
    path = tmp_path / "data" / "run.toml"
    path.write_text(BASE + "[control]\n" + control)
    return path


def test_a_schedule_file_runs_as_the_inline_table(tmp_path):
    """The file (with a header, a comment and a blank line) gives the inline table's points
    and so the same run bit for bit; its path is relative to the scenario file; the command
    is the table interpolated at each controller sample (I = 2.0 A * t / 0.2 s on the ramp)."""
    csv = "t [s], I [A]\n# a ramp up and down\n0.0, 0.0\n\n0.2, 2.0\n0.35, 0.5\n"
    from_file = load_scenario(
        scenario(tmp_path, 'law = "schedule"\nschedule_file = "profile.csv"\n', csv)
    )
    inline = load_scenario(scenario(tmp_path / "b", 'law = "schedule"\nschedule = ' +
                                    str([list(p) for p in TABLE]) + "\n", None))  # fmt: skip
    assert from_file.control_law().schedule == TABLE
    assert from_file.control_law() == inline.control_law()
    a, b = from_file.run(), inline.run()
    command = a.data["damper_command"].values
    assert np.array_equal(command, b.data["damper_command"].values)
    assert np.array_equal(a.data["z_p"].values, b.data["z_p"].values)
    t = a.data["time"].values
    ramp = (t > 0.0) & (t <= 0.2)  # the command at t is the one of the sample at t - 1 ms
    np.testing.assert_allclose(command[ramp, 0], 2.0 * (t[ramp] - 0.001) / 0.2, atol=1e-12)
    assert a.scenario["control"]["schedule_file"] == str(tmp_path / "data" / "profile.csv")


@pytest.mark.parametrize(
    ("csv", "match"),
    [
        ("0.0, 0.0\n0.2, 1.0\n0.2, 1.5\n", r"profile\.csv: line 3: t = 0\.2 .*after 0\.2 s"),
        ("t, I\n0.0, 0.0\n0.1, -0.5\n", r"profile\.csv: line 3: I = -0\.5 .*>= 0 A"),
        ("0.0, 0.0\n0.1, 2.5\n", r"profile\.csv: line 2: I = 2\.5 .*<= 2 A"),
        ("-0.1, 0.0\n", r"profile\.csv: line 1: t = -0\.1 .*>= 0 s"),
        ("0.0, nan\n", r"profile\.csv: line 1 = \[0\.0, nan\].*finite"),
        ("0.0, 0.0\n0.1, 1.0, 3.0\n", r"profile\.csv: line 2 .*two columns: t \[s\], I \[A\]"),
        ("0.0, 0.0\n0.1, one\n", r"profile\.csv: line 2 .*two numbers"),
        ("t, I\n", r"profile\.csv.*one row of numbers \(t \[s\], I \[A\]\); this one has none"),
        # the separator of some locales' spreadsheets (RFC 4180 CSV separates with commas)
        (
            "t;I\n0.0;0.0\n0.1;1.0\n",
            r"profile\.csv: line 2 = \['0\.0;0\.0'\].*separated by "
            r"commas \(this line uses ';'\)",
        ),
        ("0.0\t0.0\n", r"profile\.csv: line 1 = \['0\.0\\t0\.0'\].*commas \(this line uses tabs\)"),
    ],
)
def test_bad_schedule_files_name_the_file_line_and_value(tmp_path, csv, match):
    path = scenario(tmp_path, 'law = "schedule"\nschedule_file = "profile.csv"\n', csv)
    with pytest.raises(InputError, match=match) as error:
        load_scenario(path).control_law()
    assert str(path) in str(error.value)  # the scenario file too


def test_too_many_points_and_a_missing_file(tmp_path):
    many = tmp_path / "many.csv"
    many.write_text("".join(f"{i * 1e-3}, 1.0\n" for i in range(MAX_SCHEDULE + 1)))
    with pytest.raises(InputError, match=rf"at most {MAX_SCHEDULE} points \(it has"):
        read_schedule(many)
    path = scenario(tmp_path, 'law = "schedule"\nschedule_file = "nowhere.csv"\n', None)
    with pytest.raises(InputError, match=r"schedule_file.*nowhere\.csv.*an existing CSV file"):
        load_scenario(path).control_law()


@pytest.mark.parametrize(
    "control", ['law = "skyhook"\n', 'law = "schedule"\nschedule = [[0.0, 1.0]]\n']
)
def test_a_schedule_file_needs_the_schedule_law_alone(tmp_path, control):
    path = scenario(tmp_path, control + 'schedule_file = "profile.csv"\n', "0.0, 1.0\n")
    with pytest.raises(InputError, match=r"schedule_file.*law = \"schedule\""):
        load_scenario(path).control_law()


def test_the_law_keeps_the_points_in_its_provenance(tmp_path):
    (tmp_path / "p.csv").write_text("0.0, 0.5\n1.0, 1.5\n")
    law = ControlLaw("schedule", schedule=read_schedule(tmp_path / "p.csv"))
    assert law.attrs()["schedule"] == ((0.0, 0.5), (1.0, 1.5))


def test_a_long_schedule_is_described_in_a_few_words():
    table = tuple((0.01 * i, 0.001 * i) for i in range(1000))
    text = ControlLaw("schedule", schedule=table).describe()
    assert "1000 points, 0 to 9.99 s, up to 0.999" in text and len(text) < 120
    assert "(0.0, 0.0), (0.2, 2.0)" in ControlLaw("schedule", schedule=TABLE[:2]).describe()
