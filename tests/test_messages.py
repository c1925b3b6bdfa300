"""Messages from a new-user trial (issue 12): each failed before its fix.

- a misspelt key was shown as its own value (``duraton = 'duraton' is not allowed``);
- a misspelt control law, road type, geometry or road class got no closest-name hint;
- ``cargoride run`` printed ``nan s`` for a tyre that never lifts off;
- the command lists cut the help at the first ". " ("Tables 2, 4, 5 and Figs.");
- the control law's ``rate`` (and its other settings) were printed without units;
- custom cargo items with the default ``geometry = "paper-table3"`` kept the paper's centre of
  mass silently.
"""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from cargoride.cli import app
from cargoride.control import ControlLaw
from cargoride.errors import InputError, UnknownKeyError, UnknownNameError, within
from cargoride.scenario import scenario_from_dict
from cargoride.studies.sweep import sweep_from_dict


@pytest.mark.parametrize(
    ("data", "expected"),
    [
        ({"duraton": 1.0}, "s.toml: unknown key 'duraton'; did you mean 'duration'?"),
        (
            {"road": {"type": "bump", "lenght": 3}},
            "unknown key 'lenght' in [road]; did you mean 'length'?",
        ),  # fmt: skip
        (
            {"vehicle": {"cargo": [{"name": "a", "mass": 1.0, "z": 0.3}]}},
            "unknown key 'z' in [vehicle.cargo.0]; valid keys: cushion_damping",
        ),  # fmt: skip
        (
            {"vehicle": {"truck": {"wheel_mas": 3}}},
            "unknown key 'wheel_mas' in [vehicle.truck]; did you mean 'wheel_mass'?",
        ),  # fmt: skip
    ],
)
def test_misspelt_key_is_named_as_a_key_with_the_closest_one(data, expected):
    with pytest.raises(UnknownKeyError) as caught:
        scenario_from_dict(data, "s.toml").configuration()
    assert expected in str(caught.value)
    assert "= 'duraton'" not in str(caught.value)


def test_misspelt_sweep_key_is_named_as_a_key():
    data = {"base": {"duration": 1.0}, "axis": [{"name": "c", "field": "current", "valuse": [1]}]}
    with pytest.raises(UnknownKeyError, match=r"w.toml: unknown key 'valuse' in \[axis.0\]; "
                                              r"did you mean 'values'\?"):  # fmt: skip
        sweep_from_dict(data, "w.toml")


@pytest.mark.parametrize(
    ("data", "hint"),
    [
        ({"control": {"law": "skyhok"}}, "did you mean 'skyhook'"),
        ({"road": {"type": "bumpp"}}, "did you mean 'bump'"),
        ({"vehicle": {"geometry": "layot"}}, "did you mean 'layout'"),
        ({"road": {"type": "iso8608", "class": "c"}}, "did you mean 'C'"),
    ],
)
def test_misspelt_names_get_the_closest_name(data, hint):
    with pytest.raises(UnknownNameError, match=hint):
        spec = scenario_from_dict({"duration": 0.1, **data}, "s.toml")
        spec.control_law()
        spec.road_model()


def test_within_keeps_the_unknown_key_form():
    error = within(UnknownKeyError("", "lwas", ["laws"], "d.toml"), "damper.parameters")
    assert str(error) == (
        "d.toml: unknown key 'lwas' in [damper.parameters]; did you mean 'laws'? valid keys: laws"
    )
    assert isinstance(error, InputError)


def test_control_settings_are_printed_with_units():
    text = ControlLaw("skyhook_continuous", i_max=2.0).describe()
    assert "i_max = 2 A" in text and "c_sky = 2200 N s/m" in text
    assert "f_ref = 2000 N" in text and "rate = 1000 Hz" in text
    assert "crossover = 18.8496 rad/s" in ControlLaw("sh_add").describe()


def test_command_lists_show_the_whole_first_paragraph():
    runner = CliRunner()
    study = runner.invoke(app, ["study", "--help"]).output
    assert "Figs. 2, 7-11, compared" in " ".join(study.split())
    damper = runner.invoke(app, ["damper", "--help"]).output
    assert "(eqs. 1-13): peak forces" in " ".join(damper.split())


@pytest.fixture(scope="module")
def cargo_run(tmp_path_factory):  # type: ignore[no-untyped-def]
    folder = tmp_path_factory.mktemp("cargo")
    (folder / "s.toml").write_text(
        'duration = 0.5\nsample_rate = 200.0\n[road]\ntype = "bump"\n[vehicle]\n'
        'cargo = [{ name = "box", mass = 200.0, x = 0.3, y = 0.2 }]\n'
    )
    result = CliRunner().invoke(app, ["run", str(folder / "s.toml"), "-o", str(folder / "out"),
                                      "--no-plots"])  # fmt: skip
    assert result.exit_code == 0, result.output
    return result.output


def test_no_lift_off_is_printed_as_none(cargo_run):
    lines = [line for line in cargo_run.splitlines() if "lift_off_time_fl" in line]
    assert lines and "none" in lines[0] and "nan" not in lines[0]


def test_custom_cargo_with_the_default_geometry_gets_a_notice(cargo_run):
    text = " ".join(cargo_run.split())
    assert "notice: custom cargo items with the default vehicle.geometry = 'paper-table3'" in text
    assert "vehicle.geometry = 'layout'" in text
