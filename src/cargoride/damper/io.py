"""Damper files: a :class:`~cargoride.damper.spencer.SpencerDamper` as plain TOML data.

A damper file holds numbers and strings only (no code is run to read it), in SI units, with
each current-dependent parameter as a law ``{kind = "polynomial" | "exponential" |
"clamped", coefficients = [...]}`` (or a bare number for a constant)::

    # cargoride damper (SI units: N, m, s, A)
    format = "cargoride-damper"
    version = 1
    kind = "spencer"
    input_name = "current"
    n = 2.0
    k1 = 0.0
    x0 = 0.0
    eta = 0.0
    max_input = 2.0
    stroke = 0.15
    coil_resistance = 6.77   # optional [ohm]
    provenance = "Identified by ..."

    [laws]
    alpha = { kind = "exponential", coefficients = [214900.0, 252937.3, 1.913] }
    c0 = { kind = "polynomial", coefficients = [32235.0, 16117.5] }
    c1 = { kind = "polynomial", coefficients = [434405.0, 217202.5] }
    k0 = 71991.5
    gamma = 3630000.0
    beta = 3630000.0
    A = 301.0

Unknown keys are rejected with the closest valid name (:class:`cargoride.errors.UnknownNameError`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import tomli_w

from cargoride.damper.spencer import (
    CURRENT_PARAMETERS,
    LAW_KINDS,
    CurrentLaw,
    SpencerDamper,
    parameter_units,
)
from cargoride.errors import InputError, UnknownKeyError, UnknownNameError
from cargoride.files import atomic_write
from cargoride.toml_files import read_toml

FORMAT = "cargoride-damper"
VERSION = 1
SCALARS = ("n", "k1", "x0", "eta", "max_input", "stroke")
OPTIONAL_SCALARS = ("coil_resistance",)
"""Scalars a damper may not have (left out of the file when it has none)."""
STRINGS = ("kind", "input_name", "provenance")
TOP_KEYS = ("format", "version", *STRINGS, *SCALARS, *OPTIONAL_SCALARS, "laws")
LAW_KEYS = ("kind", "coefficients")
HEADER = "# cargoride damper (SI units: N, m, s, A)\n"


def damper_to_dict(damper: SpencerDamper) -> dict[str, Any]:
    """The damper as a TOML-ready dictionary (the file layout of this module).

    Parameters
    ----------
    damper : the damper to convert.

    Returns
    -------
    dict
        ``format``, ``version``, names, scalars, ``provenance`` and the ``laws`` table.
    """
    out: dict[str, Any] = {"format": FORMAT, "version": VERSION}
    for key in STRINGS[:2]:
        out[key] = getattr(damper, key)
    for key in SCALARS:
        out[key] = float(getattr(damper, key))
    for key in OPTIONAL_SCALARS:
        if getattr(damper, key) is not None:
            out[key] = float(getattr(damper, key))
    out["provenance"] = damper.provenance
    laws: dict[str, Any] = {}
    for name in CURRENT_PARAMETERS:
        law: CurrentLaw = getattr(damper, name)
        if law.kind == "polynomial" and len(law.coefficients) == 1:
            laws[name] = float(law.coefficients[0])
        else:
            laws[name] = {"kind": law.kind, "coefficients": [float(c) for c in law.coefficients]}
    out["laws"] = laws
    return out


def damper_from_dict(data: dict[str, Any], source: str = "<damper data>") -> SpencerDamper:
    """Build a damper from the dictionary :func:`damper_to_dict` makes (strictly checked).

    Parameters
    ----------
    data : the dictionary: ``format``, ``version``, names, scalars and a ``laws`` table with
        one law (a number, or ``{kind, coefficients}``) per current-dependent parameter.
    source : where the data came from, named in the error messages.

    Returns
    -------
    SpencerDamper
        The damper the data describe.
    """
    for key in data:
        if key not in TOP_KEYS:
            raise UnknownKeyError("", key, TOP_KEYS, source)
    if data.get("format", FORMAT) != FORMAT:
        raise InputError("format", data["format"], f"{FORMAT!r}", source)
    if data.get("version", VERSION) != VERSION:
        raise InputError("version", data["version"], f"{VERSION}", source)
    kwargs: dict[str, Any] = {}
    for key in STRINGS:
        if key in data:
            if not isinstance(data[key], str):
                raise InputError(key, data[key], "a string", source)
            kwargs[key] = data[key]
    for key in (*SCALARS, *OPTIONAL_SCALARS):
        if key in data:
            value = data[key]
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(key, value, "a number", source)
            kwargs[key] = float(value)
    laws = data.get("laws")
    if not isinstance(laws, dict):
        raise InputError("laws", laws, "a table [laws] with one law per parameter", source)
    for name in laws:
        if name not in CURRENT_PARAMETERS:
            raise UnknownNameError("law", name, CURRENT_PARAMETERS, source)
    required = ("c0",) if kwargs.get("kind") == "dashpot" else CURRENT_PARAMETERS
    for name in required:
        if name not in laws:
            raise InputError(
                f"laws.{name}", None, "a number or {kind = ..., coefficients = [...]}", source
            )
    for name, entry in laws.items():
        kwargs[name] = _law(name, entry, source)
    try:
        return SpencerDamper(**kwargs)
    except InputError as exc:
        if exc.source:
            raise
        raise InputError(exc.field, exc.value, exc.allowed, source) from None


def save_damper(damper: SpencerDamper, path: str | Path) -> Path:
    """Write ``damper`` to a TOML file ``path`` (laws as inline tables, atomically); return it.

    Parameters
    ----------
    damper : the damper to write.
    path : the TOML file to write (replaced if it exists).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(path)
    data = damper_to_dict(damper)
    laws = data.pop("laws")
    units = parameter_units()
    top = []
    for line in tomli_w.dumps(data).splitlines():
        key = line.split(" = ")[0]
        unit = units.get(key, "") if key in SCALARS + OPTIONAL_SCALARS else ""
        top.append(f"{line}  # [{unit}]" if unit else line)
    given = "coil current I [A]" if damper.input_name == "current" else "command voltage I [V]"
    lines = [HEADER + "\n".join(top) + "\n", f"[laws]  # each a function of the {given}"]
    for name, law in laws.items():
        formula = f"{getattr(damper, name).formula()} [{units[name]}]"
        if isinstance(law, dict):
            coefficients = ", ".join(repr(float(c)) for c in law["coefficients"])
            lines.append(
                f'{name} = {{ kind = "{law["kind"]}", coefficients = [{coefficients}] }}'
                f"  # {formula}"
            )
        else:
            lines.append(f"{name} = {float(law)!r}  # {formula}")
    return atomic_write(path, lambda handle: handle.write("\n".join(lines) + "\n"))


def load_damper(path: str | Path) -> SpencerDamper:
    """Read a damper TOML file written by :func:`save_damper` (or by hand).

    Parameters
    ----------
    path : the damper TOML file.

    Returns
    -------
    SpencerDamper
        The damper the file describes.
    """
    data = read_toml(path, "damper file")
    return damper_from_dict(data, str(path))


def _law(name: str, entry: object, source: str) -> CurrentLaw:
    if isinstance(entry, int | float) and not isinstance(entry, bool):
        try:
            return CurrentLaw.constant(float(entry))
        except InputError as exc:
            raise InputError(f"laws.{name}", entry, exc.allowed, source) from None
    if not isinstance(entry, dict):
        raise InputError(f"laws.{name}", entry, "a number or {kind, coefficients}", source)
    for key in entry:
        if key not in LAW_KEYS:
            raise UnknownKeyError(f"laws.{name}", key, LAW_KEYS, source)
    kind = entry.get("kind", "polynomial")
    if kind not in LAW_KINDS:
        raise UnknownNameError(f"laws.{name}.kind", str(kind), LAW_KINDS, source)
    coefficients = entry.get("coefficients")
    if not isinstance(coefficients, list) or not all(
        isinstance(c, int | float) and not isinstance(c, bool) for c in coefficients
    ):
        raise InputError(f"laws.{name}.coefficients", coefficients, "a list of numbers", source)
    try:
        return CurrentLaw(kind, tuple(float(c) for c in coefficients))
    except InputError as exc:
        raise InputError(f"laws.{name}: {exc.field}", exc.value, exc.allowed, source) from None
