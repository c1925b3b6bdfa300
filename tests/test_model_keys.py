"""One walker over the pydantic schemas for the "did you mean" keys of every file
(:func:`cargoride.toml_files.model_keys`), used by scenarios, sweeps and design files.

Before it, three walkers disagreed: the scenario's gave no hint inside ``[control.sensors.X]``
(a dict of tables), the sweep's kept a hand-written map of its nested tables, and the design
files' listed the Python names of aliased fields."""

from __future__ import annotations

from typing import Annotated, Literal

import pytest
from pydantic import BaseModel, ConfigDict, Field

from cargoride.design.truck import DesignSpec
from cargoride.errors import InputError, UnknownKeyError
from cargoride.scenario import Scenario, scenario_from_dict
from cargoride.studies.sweep import SweepSpec, sweep_from_dict
from cargoride.toml_files import model_keys


class _A(BaseModel):
    model_config = ConfigDict(extra="forbid")
    kind: Literal["a"]
    width: float = 1.0


class _B(BaseModel):
    model_config = ConfigDict(extra="forbid")
    kind: Literal["b", "bee"]
    depth: float = 1.0
    road_class: str = Field(default="A", alias="class")


class _File(BaseModel):
    model_config = ConfigDict(extra="forbid")
    shape: Annotated[_A | _B, Field(discriminator="kind")]
    shapes: list[Annotated[_A | _B, Field(discriminator="kind")]] = []
    named: dict[str, _A] = {}
    either: _A | _B | None = None
    plain: dict[str, float] = {}
    internal: str = Field(default="", exclude=True)


@pytest.mark.parametrize(
    ("location", "keys"),
    [
        ((), ["either", "named", "plain", "shape", "shapes"]),  # excluded field left out
        (("shape", "a"), ["kind", "width"]),  # the discriminator's value picks the table
        (("shape", "bee"), ["class", "depth", "kind"]),  # any of its values; the alias shown
        (("shapes", 3, "b"), ["class", "depth", "kind"]),  # a list of discriminated tables
        (("named", "low"), ["kind", "width"]),  # a user's name that is also a key of _A
        (("either", "_B"), ["class", "depth", "kind"]),  # a plain union: the class name
        (("plain",), []),  # a dict of numbers is not a table of known keys
        (("shape",), []),  # which road? no tag, no keys
        (("nowhere",), []),
    ],
)
def test_keys_at_a_location_follow_the_schema(location, keys):
    assert model_keys(_File)(location) == keys


def test_the_three_file_kinds_list_the_keys_of_their_tables():
    assert "class" in model_keys(Scenario)(("road", "iso8608"))
    assert "base_dir" not in model_keys(Scenario)(())
    assert model_keys(SweepSpec)(("axis", 0, "range")) == ["start", "step", "stop"]
    assert model_keys(DesignSpec)(("variables", "low")) == ["high", "low", "options", "type"]


def test_a_misspelt_sensor_key_gets_the_closest_key():
    """Failed before: ``unknown key 'noize' ...; the table takes no such key``."""
    data = {"control": {"law": "skyhook", "sensors": {"body_velocity": {"noize": 0.1}}}}
    with pytest.raises(UnknownKeyError, match="did you mean 'noise'"):
        scenario_from_dict(data, "s.toml")


def test_a_sweep_number_written_with_its_unit_gets_the_scenario_hint():
    """One error helper for every file kind (``toml_files.schema_error``): a sweep's number
    given with its unit gets the scenario's hint, at the dotted location without pydantic's
    union tags."""
    data = {"axis": [{"name": "h", "field": "road.height",
                      "linspace": {"start": "1 cm", "stop": 0.1, "num": 3}}]}  # fmt: skip
    with pytest.raises(InputError, match="number, without a unit") as raised:
        sweep_from_dict(data, "s.toml")
    assert raised.value.field == "axis.0.linspace.start"
    assert raised.value.value == "1 cm"
