"""Scenario files: validation with named keys and suggestions, the examples run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cargoride.errors import InputError
from cargoride.scenario import load_scenario, scenario_from_dict

EXAMPLES = Path(__file__).parent.parent / "examples"


@pytest.mark.parametrize("name", ["bump.toml", "harmonic.toml", "iso8608.toml"])
def test_examples_load_and_run(name):
    scenario = load_scenario(EXAMPLES / name)
    short = scenario.model_copy(update={"duration": 1.0, "sample_rate": 200.0})
    result = short.run()
    assert result.ok
    assert np.all(np.isfinite(result.data.z_p.values))
    assert result.scenario["road"]["type"] == scenario.road.type


@pytest.mark.parametrize(
    "data, where, hint",
    [
        ({"durration": 3}, "durration", "did you mean 'duration'"),
        ({"road": {"type": "bump", "heigth": 0.1}}, "road.heigth", "did you mean 'height'"),
        ({"road": {"type": "bumpy"}}, "road.type", "harmonic"),
        ({"vehicle": {"truck": {"wheel_mas": 3}}}, "wheel_mas", "did you mean 'wheel_mass'"),
        ({"duration": "long"}, "duration", "valid number"),
        ({"vehicle": {"layout": "D"}}, "vehicle.layout", "A, B, C"),
        ({"damper": {"preset": "spencer"}}, "damper.preset", "spencer1997"),
        ({"current": 5.0}, "current", "0 .. 2"),
        ({"road": {"type": "iso8608", "class": "Q"}}, "road.class", "valid names"),
    ],
)
def test_bad_scenarios_named(data, where, hint):
    with pytest.raises(InputError) as caught:
        scenario = scenario_from_dict(data, "bad.toml")
        scenario.model_copy(update={"duration": 0.1}).run()
    message = str(caught.value)
    assert where in message and hint in message


def test_scenario_file_errors(tmp_path):
    with pytest.raises(InputError, match="existing TOML"):
        load_scenario(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("duration = = 3")
    with pytest.raises(InputError, match="valid TOML"):
        load_scenario(bad)


def test_paths_relative_to_the_scenario_file(tmp_path):
    profile = tmp_path / "roads" / "p.csv"
    profile.parent.mkdir()
    s = np.linspace(0, 40, 401)
    profile.write_text("\n".join(f"{x},{0.01 * np.sin(x)},{0.0}" for x in s))
    scenario = tmp_path / "s.toml"
    scenario.write_text(
        'duration = 1.0\nsample_rate = 100.0\n[road]\ntype = "measured"\n'
        'file = "roads/p.csv"\nspeed = 10.0\n'
    )
    result = load_scenario(scenario).run()
    assert result.ok
    assert np.max(np.abs(result.data.road_height.values)) > 0.005


def test_overrides_reach_the_model():
    scenario = scenario_from_dict(
        {
            "vehicle": {
                "truck": {"chassis_mass": 2000.0},
                "secondary": {"spring_stiffness": 3e4},
                "cargo": [{"name": "box", "mass": 500.0}],
            }
        }
    )
    config = scenario.configuration()
    assert config.truck.chassis_mass == 2000.0
    assert config.secondary.spring_stiffness == (3e4,) * 4
    assert [i.name for i in config.cargo] == ["box"]


def test_recorded_measured_road_refuses_a_changed_file(tmp_path):
    """The resolved scenario records the road file's SHA-256; a changed file is refused."""
    import json

    profile = tmp_path / "p.csv"
    s = np.linspace(0, 40, 401)
    profile.write_text("\n".join(f"{x},{0.01 * np.sin(x)},0.0" for x in s))
    scenario = tmp_path / "s.toml"
    scenario.write_text('duration = 0.5\n[road]\ntype = "measured"\nfile = "p.csv"\n')
    result = load_scenario(scenario).run()
    recorded = json.loads(result.data.attrs["scenario"])
    assert len(recorded["road"]["sha256"]) == 64
    again = scenario_from_dict(recorded).run()
    np.testing.assert_array_equal(again.data.z_p.values, result.data.z_p.values)
    profile.write_text("\n".join(f"{x},{0.02 * np.sin(x)},0.0" for x in s))
    with pytest.raises(InputError, match="it changed"):
        scenario_from_dict(recorded).run()
