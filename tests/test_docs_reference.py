"""The generated file-format reference (docs/_ext/file_reference.py) and the schema agree.

The keys are walked here independently of the generator, from the pydantic models of
:mod:`cargoride.scenario` and :mod:`cargoride.studies.sweep`, the override dataclasses the
``[vehicle]`` tables feed and the key tuples of :mod:`cargoride.damper.io`; the reference's
keys are read back from the Markdown the documentation includes. A key added to the schema
without a row, or a row (or a note) left behind by a removed key, fails here.
"""

from __future__ import annotations

import dataclasses
import re
import sys
import tomllib
import typing
from pathlib import Path

import pytest
from pydantic import BaseModel

DOCS = Path(__file__).resolve().parent.parent / "docs"
sys.path.insert(0, str(DOCS / "_ext"))

import file_reference  # noqa: E402
from key_notes import KEY_NOTES  # noqa: E402

from cargoride.damper import io, spencer  # noqa: E402
from cargoride.scenario import ROAD_SPECS, Scenario, scenario_from_dict  # noqa: E402
from cargoride.studies.sweep import SweepSpec  # noqa: E402
from cargoride.vehicle.parameters import Pallet, SecondarySuspension, Truck  # noqa: E402

OVERRIDE_TABLES = {
    "vehicle.truck": Truck,
    "vehicle.pallet": Pallet,
    "vehicle.secondary": SecondarySuspension,
}
NOT_FILE_KEYS = {"vehicle.secondary.dampers"}  # the damper comes from the [damper] table


def _models(annotation: object) -> list[type[BaseModel]]:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in typing.get_args(annotation) for m in _models(arg)]


def schema_keys(model: type[BaseModel], prefix: str = "") -> set[str]:
    """Every dotted key of ``model``, nested tables included (road tables as ``road(type).``);
    a nested table below the top level (``vehicle.cargo``, ``axis.range``) is a key itself."""
    keys = set()
    for name, field in model.model_fields.items():
        if field.exclude:
            continue
        key = f"{prefix}{field.alias or name}"
        if model is Scenario and name == "road":
            for kind, spec in ROAD_SPECS.items():
                keys |= schema_keys(spec, f"road({kind}).")
            continue
        nested = _models(field.annotation)
        for sub in nested:
            keys |= schema_keys(sub, f"{key}.")
        if nested and not prefix:
            continue  # a table of the file's top level is a section of the reference, not a row
        keys.add(key)
        for table, cls in OVERRIDE_TABLES.items():
            if key == table:
                keys |= {f"{table}.{f.name}" for f in dataclasses.fields(cls)} - NOT_FILE_KEYS
    return keys


def scenario_schema_keys() -> set[str]:
    return schema_keys(Scenario)


def sweep_schema_keys() -> set[str]:
    keys = schema_keys(SweepSpec)
    # linspace and logspace share one table layout; the reference lists it once
    return {k for k in keys if not k.startswith("axis.logspace.")}


def damper_schema_keys() -> set[str]:
    keys = {k for k in io.TOP_KEYS if k != "laws"}
    keys |= {f"laws.{p}" for p in spencer.CURRENT_PARAMETERS}
    return keys | {f"law.{k}" for k in io.LAW_KEYS}


SCHEMAS = {
    "scenario": scenario_schema_keys,
    "sweep": sweep_schema_keys,
    "damper": damper_schema_keys,
}


def reference_keys(markdown: str) -> list[str]:
    """The keys of the generated Markdown tables, road keys qualified by their road type."""
    keys, road = [], None
    for line in markdown.splitlines():
        header = re.match(r'### `\[road\] type = "([^"]+)"`', line)
        if line.startswith("### "):
            road = header.group(1) if header else None
        row = re.match(r"\| `([^`]+)` \|", line)
        if row:
            key = row.group(1)
            keys.append(f"road({road}).{key[5:]}" if road and key.startswith("road.") else key)
    return keys


@pytest.mark.parametrize("kind", sorted(SCHEMAS))
def test_every_schema_key_is_in_the_reference_and_the_reverse(kind):
    listed = reference_keys(file_reference.format_reference(kind))
    assert len(listed) == len(set(listed)), "a key listed twice"
    schema = SCHEMAS[kind]()
    assert schema - set(listed) == set(), "schema keys missing from the reference"
    assert set(listed) - schema == set(), "reference keys the schema does not have"


def test_the_schema_walk_finds_the_keys_the_error_messages_name():
    # a change to the walk itself must not hide keys: spot-check against the known schema
    keys = scenario_schema_keys()
    expected = {"road(iso8608).coherence", "road(iso8608).fade_in", "road(iso8608).class"}
    assert expected | {"vehicle.truck.primary_damping", "solver.fixed_step"} <= keys
    assert {"axis.linspace.num", "axis.choices", "axis.monte_carlo"} <= sweep_schema_keys()


@pytest.mark.parametrize("kind", sorted(SCHEMAS))
def test_every_row_has_a_meaning_and_a_unit(kind):
    for row in file_reference.all_rows(kind):
        assert row.description.strip(" ."), f"{kind} key {row.key} has no description"
        assert row.units, f"{kind} key {row.key} has no unit (give '-' for none)"
        assert row.type and row.default, f"{kind} key {row.key} lacks a type or default"


def test_every_note_names_a_schema_key():
    namespaces = {"sweep:": "sweep", "damper:": "damper"}
    for note in KEY_NOTES:
        prefix, kind = next(
            ((p, k) for p, k in namespaces.items() if note.startswith(p)), ("", "scenario")
        )
        assert note[len(prefix) :] in SCHEMAS[kind](), (
            f"note for a key the {kind} schema lacks: {note}"
        )


@pytest.mark.parametrize("page", ["reference/scenario.md", "getting_started.md"])
def test_scenario_examples_of_the_docs_are_valid(page):
    text = (DOCS / page).read_text(encoding="utf-8")
    blocks = re.findall(r"```toml\n(.*?)```", text, re.S)
    examples = DOCS.parent / "examples"
    other = ("sweep", "design")  # sweep and design files, not scenarios
    files = sorted(examples.glob("*.toml"))
    blocks += [p.read_text() for p in files if not p.stem.startswith(other)]
    for block in blocks:
        scenario = scenario_from_dict(tomllib.loads(block), source=page)
        scenario.configuration()
        scenario.road_model()


def test_damper_example_of_the_docs_is_valid():
    text = (DOCS / "reference" / "damper.md").read_text(encoding="utf-8")
    (block,) = re.findall(r"```toml\n(.*?)```", text, re.S)
    damper = io.damper_from_dict(tomllib.loads(block))
    assert damper.stroke == 0.15


@pytest.mark.slow
def test_getting_started_python_runs_as_printed(tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    text = (DOCS / "getting_started.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 3
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {}
    for block in blocks:
        exec(compile(block, "getting_started.md", "exec"), namespace)
    assert (tmp_path / "bump.nc").is_file()
    assert namespace["again"].ok  # type: ignore[attr-defined]
