"""Reading the TOML files a user writes (scenarios, dampers, sweeps): one reader for all.

Every problem with a file becomes an :class:`~cargoride.errors.InputError` naming it: missing or
unreadable, not UTF-8 text, not valid TOML, or nested deeper than :data:`MAX_DEPTH` tables and
arrays. The depth limit matters because ``tomllib`` parses nested arrays and inline tables by
recursion: 5000 levels raise ``RecursionError``, and a few hundred levels, which parse, would
raise it later in the code that copies, merges or hashes the data.
"""

from __future__ import annotations

import tomllib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, get_args

from pydantic import BaseModel, ValidationError

from cargoride.csv_files import read_text
from cargoride.errors import InputError, UnknownKeyError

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
    """For :func:`schema_error`: the keys of the table of ``model`` at a location
    (``("objectives", 0)`` -> the keys of an objective table), following nested models through
    lists and dicts; a location part that is not a key (a list index, a user's name) is passed
    over."""

    def nested(annotation: Any) -> type[BaseModel] | None:
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            return annotation
        for argument in get_args(annotation):
            found = nested(argument)
            if found is not None:
                return found
        return None

    def keys(location: Sequence[object]) -> list[str]:
        current = model
        for part in location:
            field = current.model_fields.get(str(part))
            inner = nested(field.annotation) if field is not None else None
            if inner is not None:
                current = inner
        return list(current.model_fields)

    return keys


def schema_error(
    error: ValidationError,
    source: str,
    what: str,
    table_keys: Callable[[Sequence[object]], list[str]] | None = None,
) -> InputError:
    """The :class:`InputError` of the first problem pydantic found in a file's tables.

    Parameters
    ----------
    error : pydantic's error.
    source : the file, for the message.
    what : the name shown when the problem is with the whole file (``"sweep"``).
    table_keys : the valid keys of the table at a location (``("axis", 0)``), for an unknown
        key's "did you mean" hint; ``None``: no hint.

    Returns
    -------
    InputError
        Naming the dotted field, the value and pydantic's reason ("a value is required" for
        a missing key).
    """
    first = error.errors()[0]
    where = ".".join(str(p) for p in first["loc"])
    if first["type"] == "missing":
        return InputError(where, None, "a value is required", source)
    if first["type"] == "extra_forbidden" and table_keys is not None:
        table = ".".join(str(p) for p in first["loc"][:-1])
        valid = table_keys(first["loc"][:-1])
        return UnknownKeyError(table, str(first["loc"][-1]), valid, source)
    return InputError(where or what, first.get("input"), first["msg"], source)
