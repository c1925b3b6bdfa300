"""The units of a class's fields, read from its numpy-style docstring: one home for them.

A ``Parameters`` entry ``name : text. [unit]`` (or ``a, b : text. [unit]``, continued on more
deeply indented lines) gives each name its text and the unit in the last brackets, so that
``cargoride presets show``, the damper file and the fit summary state the units the classes
document.
"""

from __future__ import annotations

import inspect
import re
from dataclasses import dataclass

_ENTRY = re.compile(r"^(?P<names>[A-Za-z_][\w, ]*?)\s+:\s*(?P<text>.*)$")
_UNIT = re.compile(r"\[([^\[\]]+)\]\s*\.?\s*$")


@dataclass(frozen=True)
class FieldDoc:
    """What a docstring says about one field: its text and its unit (``""`` if none)."""

    text: str
    unit: str


def field_docs(cls: type) -> dict[str, FieldDoc]:
    """The ``Parameters`` entries of ``cls``'s docstring, by field name.

    >>> class Box:
    ...     '''A box.
    ...
    ...     Parameters
    ...     ----------
    ...     mass : its mass. [kg]
    ...     length, width : its size,
    ...         in plan. [m]
    ...     '''
    >>> field_docs(Box)["width"]
    FieldDoc(text='its size, in plan.', unit='m')
    """
    lines = inspect.cleandoc(cls.__doc__ or "").splitlines()
    try:
        start = lines.index("Parameters") + 2
    except ValueError:
        return {}
    entries: list[tuple[list[str], list[str]]] = []
    for line in lines[start:]:
        if not line.strip():
            break
        match = _ENTRY.match(line)
        if match and not line.startswith(" "):
            names = [n.strip() for n in match["names"].split(",")]
            entries.append((names, [match["text"].strip()]))
        elif entries:
            entries[-1][1].append(line.strip())
    out = {}
    for names, parts in entries:
        text = " ".join(parts).replace("``", "")
        unit = _UNIT.search(text)
        doc = FieldDoc(_UNIT.sub("", text).strip() if unit else text, unit[1] if unit else "")
        out.update(dict.fromkeys(names, doc))
    return out


__all__ = ["FieldDoc", "field_docs"]
