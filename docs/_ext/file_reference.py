"""The file-format reference, generated from the code so that it cannot drift.

Every key of a scenario, sweep and damper file is read from the schema itself (the pydantic
models of :mod:`cargoride.scenario` and :mod:`cargoride.studies.sweep`, the key tuples of
:mod:`cargoride.damper.io`); its type, default and bounds come from the field, its meaning and
unit from the numpydoc ``Parameters`` section of the class the table feeds or, where the code
has none, from :data:`key_notes.KEY_NOTES`. The netCDF reference is the Dataset of a tiny
:func:`cargoride.simulation.simulate` run.

:func:`write_reference` is called by ``conf.py`` at build time; ``tests/test_docs_reference.py``
checks that every schema key has a row with a description and a unit, and that no note names a
key the schema does not have.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import json
import re
import types
import typing
from collections.abc import Iterator
from pathlib import Path
from typing import Any, Literal

import annotated_types
from key_notes import KEY_NOTES, Note
from pydantic import BaseModel
from pydantic.fields import FieldInfo
from pydantic_core import PydanticUndefined

_UNIT = re.compile(r"\s*\[([^\]]+)\]\.?\s*$")
_ROLE = re.compile(r":\w+:`~?([^`]+)`")


@dataclasses.dataclass(frozen=True)
class Row:
    """One key of one file format."""

    key: str
    type: str
    default: str
    allowed: str
    units: str
    description: str


def _type_name(annotation: Any) -> str:
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if annotation is type(None):
        return "none"
    if origin is Literal:
        return "string"
    if origin in (typing.Union, types.UnionType):
        names = [_type_name(a) for a in args if a is not type(None)]
        return " or ".join(dict.fromkeys(names))
    if origin is typing.Annotated:
        return _type_name(args[0])
    if origin in (list, tuple):
        inner = [a for a in args if a is not Ellipsis]
        inner_names = " or ".join(dict.fromkeys(_type_name(a) for a in inner)) or "any"
        return (
            f"list of {len(inner)} {inner_names}" if origin is tuple else f"list of {inner_names}"
        )
    if origin is dict:
        return "table"
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return "table"
    return {float: "number", int: "integer", str: "string", bool: "boolean"}.get(annotation, "any")


def _literal_choices(annotation: Any) -> list[str]:
    if typing.get_origin(annotation) is Literal:
        return [str(a) for a in typing.get_args(annotation)]
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        return [c for a in typing.get_args(annotation) for c in _literal_choices(a)]
    return []


def _bounds(field: FieldInfo) -> str:
    words = {
        annotated_types.Ge: (">=", "ge"),
        annotated_types.Gt: (">", "gt"),
        annotated_types.Le: ("<=", "le"),
        annotated_types.Lt: ("<", "lt"),
    }
    parts = []
    for item in field.metadata:
        for kind, (symbol, name) in words.items():
            if isinstance(item, kind):
                parts.append(f"{symbol} {getattr(item, name)}")
    if getattr(field, "allow_inf_nan", None) is False or any(
        getattr(m, "allow_inf_nan", None) is False for m in field.metadata
    ):
        parts.append("finite")
    return ", ".join(parts)


def _toml(value: Any) -> str:
    if value is None:
        return "(none)"
    if isinstance(value, BaseModel):
        return "(table)"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple):
        value = list(value)
    return json.dumps(value)


def _docstring_parameters(cls: type | None) -> dict[str, str]:
    """``name -> description`` from the numpydoc ``Parameters`` section of ``cls``, written as
    cargoride writes it: ``name : description [unit]``, continued on more indented lines."""
    if cls is None or not cls.__doc__:
        return {}
    lines = inspect.cleandoc(cls.__doc__).splitlines()
    try:
        start = next(i for i, line in enumerate(lines[:-1]) if line.strip() == "Parameters") + 2
    except StopIteration:
        return {}
    entries: list[tuple[str, list[str]]] = []
    for line in lines[start:]:
        if not line.strip() or (entries and line.startswith(" ")):
            if entries and line.strip():
                entries[-1][1].append(line.strip())
            if not line.strip() and entries:
                break
            continue
        names, _, text = line.partition(" : ")
        entries.append((names, [text.strip()]))
    out: dict[str, str] = {}
    for names, texts in entries:
        text = _ROLE.sub(r"`\1`", " ".join(" ".join(texts).split()))
        for name in names.split(","):
            out[name.strip()] = text
    return out


def _split_unit(text: str) -> tuple[str, str]:
    match = _UNIT.search(text)
    if match is None:
        return text, ""
    return text[: match.start()].rstrip(" .") + ".", match.group(1)


def _row(
    key: str, field: FieldInfo | None, documented: dict[str, str], name: str, namespace: str
) -> Row:
    note = KEY_NOTES.get(namespace + key, Note())
    text = field.description if field is not None and field.description else ""
    text = text or documented.get(name, "") or note.description
    description, unit = _split_unit(text)
    if field is None:
        type_name, default, allowed = note.type, note.default, note.allowed
    else:
        type_name = _type_name(field.annotation)
        if field.default is not PydanticUndefined:
            default = _toml(field.default)
        elif field.default_factory is not None:
            default = _toml(field.default_factory())  # type: ignore[call-arg]
        else:
            default = "required"
        choices = _literal_choices(field.annotation)
        allowed = ", ".join(f"``{c}``" for c in choices) or _bounds(field)
    return Row(
        key,
        type_name,
        default,
        note.allowed or allowed,
        note.units or unit,
        note.description or description,
    )


def model_rows(
    model: type[BaseModel],
    prefix: str,
    feeds: type | None = None,
    skip: tuple[str, ...] = (),
    namespace: str = "",
) -> list[Row]:
    """A row for every key of ``model``, under the dotted ``prefix``; ``feeds`` is the class
    whose ``Parameters`` section documents the keys, ``namespace`` the prefix of their notes
    (``""`` scenario, ``"sweep:"``, ``"damper:"``)."""
    documented = _docstring_parameters(feeds)
    rows = []
    for name, field in model.model_fields.items():
        if name in skip or field.exclude:
            continue
        key = f"{prefix}{field.alias or name}"
        rows.append(_row(key, field, documented, name, namespace))
    return rows


def dataclass_rows(cls: type, prefix: str, skip: tuple[str, ...] = ()) -> list[Row]:
    """A row for every field of the dataclass ``cls`` (keys of an override table)."""
    documented = _docstring_parameters(cls)
    rows = []
    for field in dataclasses.fields(cls):
        if field.name in skip:
            continue
        key = f"{prefix}{field.name}"
        note = KEY_NOTES.get(key, Note())
        description, unit = _split_unit(documented.get(field.name, "") or note.description)
        default = _toml(field.default)
        rows.append(
            Row(
                key,
                _type_name(typing.get_type_hints(cls)[field.name]),
                f"preset, {default}",
                note.allowed,
                note.units or unit,
                note.description or description,
            )
        )
    return rows


def scenario_sections() -> Iterator[tuple[str, list[Row]]]:
    """``(table name, rows)`` of a scenario file, top level first."""
    from cargoride.control import ControlLaw, Sensor
    from cargoride.item_metrics import CargoOptions
    from cargoride.scenario import (
        ROAD_SPECS,
        CargoItemSpec,
        CargoSpec,
        ControlSpec,
        DamperSpec,
        Scenario,
        SensorSpec,
        SolverSpec,
        VehicleSpec,
    )
    from cargoride.vehicle.parameters import (
        CargoItem,
        Pallet,
        SecondarySuspension,
        Truck,
        TruckConfiguration,
    )

    nested = tuple(
        n
        for n, f in Scenario.model_fields.items()
        if _type_name(f.annotation) == "table" and n != "current"
    )
    from cargoride.presets.paper import LAYOUTS
    from cargoride.presets.registry import DAMPER_PRESETS, VEHICLE_PRESETS

    yield "top level", model_rows(Scenario, "", skip=nested)
    vehicle = model_rows(VehicleSpec, "vehicle.", TruckConfiguration)
    yield (
        "[vehicle]",
        _choices(_choices(vehicle, "vehicle.preset", VEHICLE_PRESETS), "vehicle.layout", LAYOUTS),
    )
    yield "[[vehicle.cargo]]", model_rows(CargoItemSpec, "vehicle.cargo.", CargoItem)
    yield "vehicle.truck = {...}", dataclass_rows(Truck, "vehicle.truck.")
    yield "vehicle.pallet = {...}", dataclass_rows(Pallet, "vehicle.pallet.")
    yield (
        "vehicle.secondary = {...}",
        dataclass_rows(SecondarySuspension, "vehicle.secondary.", skip=("dampers",)),
    )
    yield "[damper]", _choices(model_rows(DamperSpec, "damper."), "damper.preset", DAMPER_PRESETS)
    for kind, spec in ROAD_SPECS.items():
        yield f'[road] type = "{kind}"', model_rows(spec, f"road({kind}).")
    yield "[solver]", model_rows(SolverSpec, "solver.", _solver_options())
    yield "[control]", model_rows(ControlSpec, "control.", ControlLaw)
    yield "[control.sensors.NAME]", model_rows(SensorSpec, "control.sensors.", Sensor)
    yield "[cargo]", model_rows(CargoSpec, "cargo.", CargoOptions)


def _choices(rows: list[Row], key: str, names: Any) -> list[Row]:
    """``rows`` with the names a registry accepts as the ``allowed`` text of ``key``."""
    allowed = ", ".join(f"``{n}``" for n in names)
    return [dataclasses.replace(r, allowed=allowed) if r.key == key else r for r in rows]


def _solver_options() -> type:
    """The solver settings class the ``[solver]`` table feeds, wherever it lives."""
    for module in ("cargoride.solver.options", "cargoride.simulation"):
        try:
            return importlib.import_module(module).SolverOptions  # type: ignore[no-any-return]
        except (ImportError, AttributeError):
            continue
    raise ImportError("no SolverOptions in cargoride.solver.options or cargoride.simulation")


def sweep_sections() -> Iterator[tuple[str, list[Row]]]:
    """``(table name, rows)`` of a sweep file."""
    from cargoride.studies.sweep import AxisSpec, SweepSpec, _Range, _Span

    sweep = "sweep:"
    yield "top level", model_rows(SweepSpec, "", skip=("axis",), namespace=sweep)
    yield "[[axis]]", model_rows(AxisSpec, "axis.", namespace=sweep)
    yield "axis.range = {...}", model_rows(_Range, "axis.range.", namespace=sweep)
    yield (
        "axis.linspace / axis.logspace = {...}",
        model_rows(_Span, "axis.linspace.", namespace=sweep),
    )


def damper_sections() -> Iterator[tuple[str, list[Row]]]:
    """``(table name, rows)`` of a damper file (the key tuples of :mod:`cargoride.damper.io`,
    types and defaults from :class:`~cargoride.damper.spencer.SpencerDamper`)."""
    from cargoride.damper import io, spencer

    documented = _docstring_parameters(spencer.SpencerDamper)
    fields = {f.name: f for f in dataclasses.fields(spencer.SpencerDamper)}
    hints = typing.get_type_hints(spencer.SpencerDamper)
    top = []
    for key in io.TOP_KEYS:
        if key == "laws":
            continue
        row = _row(key, None, documented, key, "damper:")
        if key in fields:
            choices = ", ".join(f"``{c}``" for c in _literal_choices(hints[key]))
            kind = "number" if key in io.SCALARS else "string"
            row = dataclasses.replace(
                row, type=kind, default=_toml(fields[key].default), allowed=row.allowed or choices
            )
        top.append(row)
    yield "top level", top
    laws = [_row(f"laws.{p}", None, documented, p, "damper:") for p in spencer.CURRENT_PARAMETERS]
    law_type = "number (a constant) or law table"
    yield "[laws]", [dataclasses.replace(r, type=law_type, default="required") for r in laws]
    yield (
        "laws.<parameter> = {...}",
        [_row(f"law.{k}", None, {}, k, "damper:") for k in io.LAW_KEYS],
    )


SECTIONS = {"scenario": scenario_sections, "sweep": sweep_sections, "damper": damper_sections}


def all_rows(kind: str) -> list[Row]:
    """Every row of one file format (``"scenario"``, ``"sweep"`` or ``"damper"``)."""
    return [row for _, rows in SECTIONS[kind]() for row in rows]


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def markdown_table(rows: list[Row]) -> str:
    """The rows as a MyST Markdown table."""
    lines = [
        "| key | type | default | allowed | unit | meaning |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        shown = re.sub(r"^road\([^)]*\)", "road", row.key)
        cells = [f"`{shown}`", row.type, f"`{row.default}`" if row.default else "", row.allowed]
        cells += [row.units, row.description]
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(lines)


def format_reference(kind: str) -> str:
    """The Markdown reference of one file format, one table per TOML table."""
    parts = []
    for title, rows in SECTIONS[kind]():
        parts.append(f"### `{title}`\n\n{markdown_table(rows)}\n")
    return "\n".join(parts)


def netcdf_reference() -> str:
    """The variables, coordinates and attributes of a result file, from a 0.2 s run."""
    from cargoride.presets.paper import paper_configuration
    from cargoride.road import BumpRoad
    from cargoride.simulation import simulate

    data = simulate(paper_configuration("A"), BumpRoad(), 0.5, duration=0.2, sample_rate=50.0).data
    lines = ["### Coordinates\n", "| name | dimension | unit | meaning |", "|---|---|---|---|"]
    for name, coordinate in data.coords.items():
        lines.append(_variable_line(str(name), coordinate))
    lines += ["", "### Variables\n", "| name | dimensions | unit | meaning |", "|---|---|---|---|"]
    for name, variable in data.data_vars.items():
        lines.append(_variable_line(str(name), variable))
    lines += ["", "### Attributes\n", "| attribute | example |", "|---|---|"]
    for name, value in data.attrs.items():
        text = str(value)
        shown = text if len(text) <= 70 else text[:67] + "..."
        lines.append(f"| `{name}` | `{_cell(shown)}` |")
    return "\n".join(lines) + "\n"


_DIMENSIONS = {
    "damper": "the MR damper at each pallet corner: fl, fr, rl, rr",
    "wheel": "each wheel: fl, fr, rl, rr",
    "item": "each cargo item, by name",
    "cargo_item": "each cargo item, by name",
}
"""What the label dimensions of a result are (their coordinates carry no ``long_name``)."""


def _variable_line(name: str, variable: Any) -> str:
    dims = ", ".join(str(d) for d in variable.dims)
    units = variable.attrs.get("units", "-")
    meaning = variable.attrs.get("long_name", variable.attrs.get("description", ""))
    meaning = meaning or _DIMENSIONS.get(name, "")
    return f"| `{name}` | {dims} | {_cell(str(units))} | {_cell(str(meaning))} |"


def write_reference(folder: str | Path) -> list[Path]:
    """Write ``scenario.md``, ``sweep.md``, ``damper.md`` and ``netcdf.md`` into ``folder``,
    each only if its text changed (so that Sphinx rebuilds only what changed)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    texts = {kind: format_reference(kind) for kind in SECTIONS}
    texts["netcdf"] = netcdf_reference()
    written = []
    for kind, text in texts.items():
        path = folder / f"{kind}.md"
        if not path.is_file() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")
        written.append(path)
    return written
