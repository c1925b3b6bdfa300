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
        ({"road": {"type": "bump", "heigth": 0.1}}, "'heigth' in [road]", "did you mean 'height'"),
        ({"road": {"type": "bumpy"}}, "road.type", "harmonic"),
        ({"vehicle": {"truck": {"wheel_mas": 3}}}, "wheel_mas", "did you mean 'wheel_mass'"),
        ({"duration": "long"}, "duration", "valid number"),
        ({"road": {"type": "bump", "height": "15 cm"}}, "road.height", "number, without a unit"),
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


def _keys_and_defaults(spec):  # type: ignore[no-untyped-def]
    return {
        name: (None if field.is_required() else field.get_default(call_default_factory=True))
        for name, field in spec.model_fields.items()
    }


def _fields_and_defaults(cls):  # type: ignore[no-untyped-def]
    import dataclasses

    return {
        f.name: (
            None
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
            else (f.default if f.default is not dataclasses.MISSING else f.default_factory())
        )
        for f in dataclasses.fields(cls)
    }


# What a scenario file says differently from the dataclass it feeds, and why; everything else
# must match key for key and default for default (the schema reads its defaults from them).
SCHEMA_EXCEPTIONS = {
    "ISO8608Road": {
        "type": "the file's road tag",
        "k": "k and class are alternatives: no k means the class, or the class default k",
    },
    "MeasuredRoad": {
        "type": "the file's road tag",
        "file": "the file holds distance, left and right",
        "sha256": "the file's recorded hash",
        "distance": "read from the file",
        "left": "read from the file",
        "right": "read from the file",
        "source": "the file's path",
    },
    "ControlLaw": {
        "type": "the file's road tag",
        "schedule_file": "read into the law's schedule (cargoride.control.read_schedule)",
    },
}


@pytest.mark.parametrize(
    "spec_name, cls_path",
    [
        ("SolverSpec", "cargoride.simulation:SolverOptions"),
        ("ControlSpec", "cargoride.control:ControlLaw"),
        ("CargoItemSpec", "cargoride.vehicle.parameters:CargoItem"),
        ("CargoSpec", "cargoride.item_metrics:CargoOptions"),
        ("HarmonicSpec", "cargoride.road:HarmonicRoad"),
        ("BumpSpec", "cargoride.road:BumpRoad"),
        ("HaversineSpec", "cargoride.road:HaversineBumpRoad"),
        ("ISOSpec", "cargoride.road:ISO8608Road"),
        ("MeasuredSpec", "cargoride.road:MeasuredRoad"),
        ("FourPostSpec", "cargoride.road:FourPostRig"),
    ],
)
def test_schema_keys_and_defaults_are_the_dataclasses(spec_name, cls_path):
    """Every dataclass field is a scenario key with the same default, and the reverse."""
    import importlib

    from cargoride import scenario

    module, name = cls_path.split(":")
    cls = getattr(importlib.import_module(module), name)
    keys = _keys_and_defaults(getattr(scenario, spec_name))
    fields = _fields_and_defaults(cls)
    exceptions = SCHEMA_EXCEPTIONS.get(name, {"type": "the file's road tag"})
    assert set(keys) - set(fields) <= set(exceptions), f"keys the {name} does not have"
    assert set(fields) - set(keys) <= set(exceptions), f"{name} fields the schema lacks"
    for key in (set(keys) & set(fields)) - set(exceptions):
        assert keys[key] == fields[key], key


def test_vehicle_overrides_accept_every_parameter_field():
    """``[vehicle.truck]``, ``[vehicle.pallet]`` and ``[vehicle.secondary]`` take any field of
    Truck, Pallet and SecondarySuspension (its dampers come from ``[damper]``)."""
    import dataclasses

    from cargoride.presets.paper import paper_configuration

    base = paper_configuration("A")
    for table in ("truck", "pallet", "secondary"):
        for field in dataclasses.fields(getattr(base, table)):
            value = getattr(getattr(base, table), field.name)
            if field.name == "dampers" or value is None:
                continue
            given = list(value) if isinstance(value, tuple) else value
            config = scenario_from_dict({"vehicle": {table: {field.name: given}}}).configuration()
            assert getattr(getattr(config, table), field.name) == value


def test_fixed_step_solver_is_accepted():
    """``[solver] fixed_step = true`` was rejected ("did you mean 'first_step'?")."""
    options = scenario_from_dict(
        {"solver": {"fixed_step": True, "max_step": 1e-3}}
    ).solver_options()
    assert options.fixed_step and options.max_step == 1e-3


def test_an_iso_road_without_duration_runs_long_enough_for_twenty_psd_averages():
    # Welch (1967): a PSD at resolution df = 1 / T_seg averages the record's segments; 20
    # disjoint 2 s segments (0.5 Hz, below the pallet's first modes) and one more for the start
    # from rest are 42 s, and half-overlapping segments then number 41.
    from cargoride.cargo.spectra import acceleration_psd

    iso = scenario_from_dict({"road": {"type": "iso8608"}})
    assert iso.duration == 42.0 and iso.resolved()["duration"] == 42.0
    fs = 100.0
    psd = acceleration_psd(np.zeros(int(iso.duration * fs) + 1), fs)
    assert psd.resolution == 0.5 and psd.averages == 41
    longer = scenario_from_dict({"road": {"type": "iso8608"}, "cargo": {"segment_duration": 4.0}})
    assert longer.duration == 84.0
    assert scenario_from_dict({"road": {"type": "iso8608"}, "duration": 5.0}).duration == 5.0
    assert scenario_from_dict({"road": {"type": "bump"}}).duration == 10.0
    bad = scenario_from_dict({"road": {"type": "iso8608"}, "cargo": {"segment_duration": -1.0}})
    with pytest.raises(InputError, match="segment_duration"):  # in its own field, not here
        bad.cargo_options()
