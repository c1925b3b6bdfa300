"""``cargoride presets`` and ``presets show NAME``: the named parameter sets and the road types,
with every value, its unit and its source.

The units and descriptions come from the classes' docstrings (:mod:`cargoride.docfields`), the
defaults from the classes themselves, so that this listing cannot drift from the code.
"""

from __future__ import annotations

import dataclasses
from typing import Annotated, Any

import typer
from rich.table import Table
from typer.core import TyperGroup

from cargoride.cli.common import command, console
from cargoride.errors import UnknownNameError


class _PresetsGroup(TyperGroup):
    """``presets`` lists and ``presets show NAME`` shows one: any other word is an extra
    argument of ``presets``."""

    def resolve_command(self, ctx: Any, args: list[str]) -> Any:
        if args and args[0] not in self.commands:
            ctx.fail(f"Got unexpected extra argument ({args[0]}); 'presets show NAME' shows one")
        return super().resolve_command(ctx, args)


presets_app = typer.Typer(
    cls=_PresetsGroup,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    invoke_without_command=True,
)
VEHICLE_SOURCE = "the seed paper's light truck and pallet (Table 3)"


@presets_app.callback()
def presets(ctx: typer.Context) -> None:
    """List the named parameter sets (vehicles, layouts, dampers) and the road types;
    'presets show NAME' gives every value of one."""
    if ctx.invoked_subcommand is None:
        command_table()


def _road_models() -> dict[str, type]:
    from cargoride.road import (
        BumpRoad,
        FourPostRig,
        HarmonicRoad,
        HaversineBumpRoad,
        ISO8608Road,
        MeasuredRoad,
    )

    return {"harmonic": HarmonicRoad, "bump": BumpRoad, "haversine": HaversineBumpRoad,
            "iso8608": ISO8608Road, "measured": MeasuredRoad, "four-post": FourPostRig}  # fmt: skip


def _road_parameters(kind: str) -> list[tuple[str, str, str, str]]:
    """``(field, default, unit, description)`` of each field of a ``[road]`` table."""
    from cargoride.docfields import field_docs
    from cargoride.scenario import ROAD_SPECS

    model = _road_models()[kind]
    docs = field_docs(model)
    rows = []
    for name, info in ROAD_SPECS[kind].model_fields.items():
        if name == "type":
            continue
        key = info.alias or name
        doc = docs.get(name) or docs.get(key)
        default = "required" if info.is_required() else _shown(info.default)
        if info.default is None and getattr(model, name, None) is not None:
            default = f"{_shown(getattr(model, name))} (if no class)"
        file_doc = {"file": ("profile CSV file (distance, left, right)", "-"),
                    "sha256": ("SHA-256 of that file, checked on re-run", "-")}  # fmt: skip
        text, unit = (doc.text, doc.unit) if doc else file_doc.get(key, ("", ""))
        rows.append((key, default, unit, text))
    return rows


def _shown(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, tuple):
        return ", ".join(_shown(v) for v in value)
    return f"{value:g}" if isinstance(value, float) else str(value)


def command_table() -> None:
    """Print every preset and road type with its description."""
    from cargoride.presets.paper import LAYOUTS
    from cargoride.presets.registry import (
        DAMPER_PRESETS,
        QUARTER_CAR_PRESETS,
        VEHICLE_PRESETS,
        damper_preset,
        quarter_car_preset,
    )
    from cargoride.scenario import ROAD_SPECS

    table = Table(title="cargoride presets (details: cargoride presets show NAME)")
    table.add_column("kind")
    table.add_column("name")
    table.add_column("what it is")
    for name in VEHICLE_PRESETS:
        table.add_row("vehicle", name, VEHICLE_SOURCE)
    for name, items in LAYOUTS.items():
        mass = sum(i.mass for i in items)
        table.add_row("layout", name, f"{', '.join(i.name for i in items)}: {mass:g} kg cargo")
    for name in DAMPER_PRESETS:
        table.add_row("damper", name, damper_preset(name).provenance)
    for name in QUARTER_CAR_PRESETS:
        car = quarter_car_preset(name)
        table.add_row("lumped car", name, f"{car.name} (Python API: simulate_quarter_car)")
    for kind in ROAD_SPECS:
        fields = ", ".join(
            f"{key} = {default}" + (f" {unit}" if unit not in ("", "-") else "")
            for key, default, unit, _ in _road_parameters(kind)
        )
        table.add_row("road", kind, f"road.type = {kind!r}; {fields}")
    console.print(table)


@command(presets_app, "show")
def show(
    name: Annotated[str, typer.Argument(help="A vehicle, layout, damper or road type name.")],
) -> None:
    """Every value of one preset or road type, with its unit and source."""
    from cargoride.presets.paper import LAYOUTS
    from cargoride.presets.registry import DAMPER_PRESETS, QUARTER_CAR_PRESETS, VEHICLE_PRESETS
    from cargoride.scenario import ROAD_SPECS

    if name in DAMPER_PRESETS:
        _show_damper(name)
    elif name in QUARTER_CAR_PRESETS:
        _show_lumped_car(name)
    elif name in VEHICLE_PRESETS:
        _show_vehicle(name)
    elif name in LAYOUTS:
        _show_layout(name)
    elif name in ROAD_SPECS:
        table = _values_table(f"road type {name!r}: the [road] table's fields", "default")
        for row in _road_parameters(name):
            table.add_row(*row)
        console.print(table)
    else:
        names = [*VEHICLE_PRESETS, *LAYOUTS, *DAMPER_PRESETS, *QUARTER_CAR_PRESETS, *ROAD_SPECS]
        raise UnknownNameError("preset", name, names)


def _values_table(title: str, value: str = "value") -> Table:
    table = Table(title=title)
    table.add_column("field")
    table.add_column(value, justify="right")
    table.add_column("unit")
    table.add_column("what it is")
    return table


def _show_damper(name: str) -> None:
    from cargoride.damper.spencer import CURRENT_PARAMETERS, SpencerDamper
    from cargoride.docfields import field_docs
    from cargoride.presets.registry import DEFAULT_DAMPER, damper_preset

    damper = damper_preset(name)
    docs = field_docs(SpencerDamper)
    default = " (the default damper)" if name == DEFAULT_DAMPER else ""
    given = "coil current I [A]" if damper.input_name == "current" else "command voltage I [V]"
    table = _values_table(f"damper {name!r}{default}; laws in the {given}")
    for field in dataclasses.fields(SpencerDamper):
        if field.name == "provenance":
            continue
        value = getattr(damper, field.name)
        shown = value.formula() if field.name in CURRENT_PARAMETERS else _shown(value)
        doc = docs[field.name]
        table.add_row(field.name, shown, doc.unit, doc.text)
    console.print(table)
    console.print(f"source: {damper.provenance}", highlight=False)


def _show_lumped_car(name: str) -> None:
    from cargoride.docfields import field_docs
    from cargoride.presets.registry import quarter_car_preset

    car = quarter_car_preset(name)
    docs = field_docs(type(car))
    table = _values_table(f"{type(car).__name__} {name!r}: {car.name}")
    for field in dataclasses.fields(car):
        if field.name in ("damper", "name"):
            continue
        doc = docs[field.name]
        table.add_row(field.name, _shown(getattr(car, field.name)), doc.unit, doc.text)
    console.print(table)
    console.print(f"damper: {car.damper.provenance}", highlight=False)


def _show_vehicle(name: str) -> None:
    from cargoride.docfields import field_docs
    from cargoride.presets.registry import DEFAULT_DAMPER, vehicle_preset

    configuration = vehicle_preset(name)()
    table = _values_table(f"vehicle {name!r}")
    for part in ("truck", "pallet", "secondary"):
        value = getattr(configuration, part)
        docs = field_docs(type(value))
        for field in dataclasses.fields(value):
            if field.name == "dampers":
                continue
            doc = docs.get(field.name)
            table.add_row(
                f"{part}.{field.name}",
                _shown(getattr(value, field.name)),
                doc.unit if doc else "",
                doc.text if doc else "",
            )
    console.print(table)
    console.print(
        f"source: {VEHICLE_SOURCE}; dampers: {DEFAULT_DAMPER!r} unless the scenario names "
        "another; cargo: a layout (cargoride presets show A)",
        highlight=False,
    )


def _show_layout(name: str) -> None:
    from cargoride.docfields import field_docs
    from cargoride.presets.paper import LAYOUTS
    from cargoride.vehicle.parameters import CargoItem

    docs = field_docs(CargoItem)
    units = {key: doc.unit for key, doc in docs.items()}
    columns = [f.name for f in dataclasses.fields(CargoItem)]
    table = Table(title=f"cargo layout {name!r} (the seed paper's layouts)")
    for column in columns:
        unit = units.get(column, "")
        table.add_column(f"{column} [{unit}]" if unit else column, justify="right")
    for item in LAYOUTS[name]:
        table.add_row(*(_shown(getattr(item, column)) for column in columns))
    console.print(table)


__all__ = ["presets_app"]
