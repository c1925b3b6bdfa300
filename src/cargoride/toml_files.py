"""Reading the TOML files a user writes (scenarios, dampers, sweeps): one reader for all.

Every problem with a file becomes an :class:`~cargoride.errors.InputError` naming it: missing or
unreadable, not UTF-8 text, not valid TOML, or nested deeper than :data:`MAX_DEPTH` tables and
arrays. The depth limit matters because ``tomllib`` parses nested arrays and inline tables by
recursion: 5000 levels raise ``RecursionError``, and a few hundred levels, which parse, would
raise it later in the code that copies, merges or hashes the data.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Callable, Sequence
from pathlib import Path
from types import UnionType
from typing import Annotated, Any, Union, get_args, get_origin

from pydantic import BaseModel, ValidationError
from pydantic.fields import FieldInfo

from cargoride.csv_files import read_text
from cargoride.errors import InputError, UnknownKeyError, UnknownNameError

MAX_DEPTH = 32
"""Most levels of nested tables and arrays in a file. A scenario needs 4 (``vehicle.cargo``
items), a sweep 6 (a choice patching ``vehicle.cargo`` items); 32 leaves room for any real
file and stays far below the interpreter's recursion limit (1000 frames). [-]"""


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """The data of the TOML file ``path``; ``what`` names it in errors (``"scenario file"``).

    Raises :class:`InputError` naming the file for a missing or unreadable file, bytes that are
    not UTF-8, invalid TOML, and nesting deeper than :data:`MAX_DEPTH`.
    """
    text = read_text(Path(path), what, "TOML")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise InputError(what, str(path), f"valid TOML ({error})") from None
    except RecursionError:
        data = None
    if data is None or depth(data) > MAX_DEPTH:
        raise InputError(
            what, str(path), f"TOML nested at most {MAX_DEPTH} tables or arrays deep"
        ) from None
    return data


def depth(data: object) -> int:
    """Levels of nested dicts and lists in ``data`` (a number or string: 0), without recursion.

    >>> depth({"a": [1, {"b": 2}]}), depth(3)
    (3, 0)
    """
    deepest = 0
    stack = [(data, 1)]
    while stack:
        value, level = stack.pop()
        if isinstance(value, dict):
            children = list(value.values())
        elif isinstance(value, list):
            children = value
        else:
            continue
        deepest = max(deepest, level)
        stack.extend((child, level + 1) for child in children)
    return deepest


def model_keys(model: type[BaseModel]) -> Callable[[Sequence[object]], list[str]]:
    """The valid keys of the table of ``model`` at a pydantic error location, for the "did you
    mean" hint of :func:`schema_error` and every file's unknown-key error.

    The walk follows the field annotations: a nested model, a list or tuple of them (the next
    location part is the index), a dict of them (the part is the user's name), and a union of
    models, where the part is pydantic's tag: the value of the discriminator field
    (``("road", "bump")`` -> the keys of the ``type = "bump"`` road) or the model's class name.
    Keys are shown by their alias (``class``, not ``road_class``); fields excluded from dumps
    (``exclude=True``: internal) are left out.

    Parameters
    ----------
    model : the pydantic model of the whole file.

    Returns
    -------
    Callable[[Sequence[object]], list[str]]
        The sorted keys at a location (``("objectives", 0)`` -> the keys of an objective
        table); an empty list where the location is not a table.
    """

    def keys(location: Sequence[object]) -> list[str]:
        table = _table_at(model, list(location))
        if table is None:
            return []
        fields = table.model_fields.items()
        return sorted(f.alias or name for name, f in fields if not f.exclude)

    return keys


def _table_at(model: type[BaseModel], parts: list[object]) -> type[BaseModel] | None:
    """The model of the table the location ``parts`` leads to from ``model``, if any."""
    if not parts:
        return model
    field = model.model_fields.get(str(parts[0]))
    if field is None:
        return None
    return _inside(field.annotation, field.discriminator, parts[1:])


def _inside(annotation: Any, discriminator: object, parts: list[object]) -> type[BaseModel] | None:
    """The table ``parts`` leads to inside a field of type ``annotation``."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return _table_at(annotation, parts)
    origin, arguments = get_origin(annotation), get_args(annotation)
    if origin is Annotated:
        tags = [m.discriminator for m in arguments[1:] if isinstance(m, FieldInfo)]
        return _inside(arguments[0], next(iter(tags), discriminator), parts)
    if origin in (list, tuple, dict) and parts:  # parts[0]: an index or a user's name
        return _inside(arguments[-1] if origin is not tuple else arguments[0], None, parts[1:])
    if origin in (Union, UnionType):
        members = [a for a in arguments if a is not type(None)]
        if len(members) == 1:
            return _inside(members[0], discriminator, parts)
        tagged = {tag: m for m in members for tag in _tags(m, discriminator)}
        if parts and str(parts[0]) in tagged:
            return _table_at(tagged[str(parts[0])], parts[1:])
    return None


def _tags(member: Any, discriminator: object) -> list[str]:
    """pydantic's location tags of a union member: its class name and, for a discriminated
    union, the values of its discriminator field."""
    if not (isinstance(member, type) and issubclass(member, BaseModel)):
        return []
    field = member.model_fields.get(discriminator) if isinstance(discriminator, str) else None
    values = get_args(field.annotation) if field is not None else ()
    return [member.__name__, *(str(v) for v in values)]


def schema_error(
    error: ValidationError,
    source: str,
    what: str,
    table_keys: Callable[[Sequence[object]], list[str]] | None = None,
    shown: Callable[[list[object]], list[object]] | None = None,
) -> InputError:
    """The :class:`InputError` of the first problem pydantic found in a file's tables.

    Parameters
    ----------
    error : pydantic's error.
    source : the file, for the message.
    what : the name shown when the problem is with the whole file (``"sweep"``).
    table_keys : the valid keys of the table at a location (``("axis", 0)``), for an unknown
        key's "did you mean" hint; ``None``: no hint.
    shown : the location as the user wrote it, from pydantic's (the scenario drops the road
        kind from ``road.bump.height``); pydantic's union member tags (``float``,
        ``list[float]``) are dropped in any case.

    Returns
    -------
    InputError
        Naming the dotted field, the value and the reason: "a value is required" for a missing
        key, the allowed names for a misspelt one, a hint for a number written with its unit,
        pydantic's message otherwise.
    """
    first = error.errors()[0]
    location: list[object] = list(first["loc"])
    parts = [p for p in (shown(location) if shown else location) if not _is_type_tag(p)]
    where = ".".join(str(p) for p in parts)
    value = first.get("input")
    if first["type"] == "missing":
        return InputError(where, None, "a value is required", source)
    if first["type"] == "extra_forbidden" and table_keys is not None:
        table = ".".join(str(p) for p in parts[:-1])
        return UnknownKeyError(table, str(location[-1]), table_keys(location[:-1]), source)
    if first["type"] == "literal_error" and isinstance(value, str):
        allowed = re.findall(r"'([^']*)'", str(first.get("ctx", {}).get("expected", "")))
        return UnknownNameError(where, value, allowed, source)
    if first["type"] == "float_type" and isinstance(value, str):  # "15 cm", "1 kHz"
        return InputError(where, value, NUMBER_NOT_TEXT, source)
    return InputError(where or what, value, first["msg"], source)


NUMBER_NOT_TEXT = (
    "a valid number, without a unit: the value in the field's SI unit, as "
    "docs/reference/scenario.md lists them (0.15 for a 15 cm bump)"
)
"""What a number field written as text (a value with its unit) is told."""


def _is_type_tag(part: object) -> bool:
    """Whether a pydantic error location part names a member of a union (``float``,
    ``list[float]``, ``function-before[...]``) rather than a key."""
    return isinstance(part, str) and (part in ("float", "int", "str", "bool") or "[" in part)
