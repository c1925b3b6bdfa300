"""The exceptions cargoride raises on purpose.

Every error a user can cause is a :class:`CargorideError`; the CLI turns it into a message on
stderr and an exit code (2 for bad input, 1 for a run that failed) instead of a traceback.
"""

from __future__ import annotations

import copy
import difflib
from collections.abc import Iterable


class CargorideError(Exception):
    """Base class of every error cargoride raises on purpose.

    Errors copy and pickle with their fields (so that one raised in a worker process reaches
    the parent whole), although their constructors take more than the message.
    """

    def __reduce__(self) -> tuple[object, ...]:
        return _rebuild, (type(self), self.args, dict(self.__dict__))


def _rebuild(cls: type[CargorideError], args: tuple, state: dict) -> CargorideError:
    error = cls.__new__(cls)
    error.args = args
    error.__dict__.update(state)
    return error


class InputError(CargorideError, ValueError):
    """A value given by the user is not allowed: the message names the field, value and range."""

    def __init__(self, field: str, value: object, allowed: str, source: str | None = None):
        self.field = field
        self.value = value
        self.allowed = allowed
        self.source = source
        where = f"{source}: " if source else ""
        super().__init__(f"{where}{self.describe()}")

    def describe(self) -> str:
        """The message without the file: field, value, what is allowed."""
        return f"{self.field} = {self.value!r} is not allowed: {self.allowed}"


def closest(name: str, valid: Iterable[str], n: int) -> list[str]:
    """The ``n`` valid names closest to ``name`` (:func:`difflib.get_close_matches`, cutoff
    0.5), compared without case and with ``-`` and spaces as ``_``: ``c`` finds ``C``,
    ``astm-trck`` finds ``astm_d4169_truck_level_1``."""

    def plain(text: str) -> str:
        return text.lower().replace("-", "_").replace(" ", "_")

    by_plain: dict[str, str] = {}
    for candidate in valid:
        by_plain.setdefault(plain(candidate), candidate)
    found = difflib.get_close_matches(plain(name), list(by_plain), n=n, cutoff=0.5)
    return [by_plain[f] for f in found]


class UnknownNameError(InputError, KeyError):
    """A name (preset, key, channel) that does not exist; suggests the closest valid ones."""

    def __init__(self, field: str, value: str, valid: Iterable[str], source: str | None = None):
        valid = sorted(valid)
        close = closest(str(value), valid, 3)
        hint = f"did you mean {' or '.join(repr(c) for c in close)}? " if close else ""
        super().__init__(field, value, f"{hint}valid names: {', '.join(valid)}", source)

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return Exception.__str__(self)


class UnknownKeyError(UnknownNameError):
    """A key of a file's table that the table does not have; suggests the closest valid key.

    ``field`` is the table (``""`` at the top of the file), ``value`` the key.

    >>> str(UnknownKeyError("", "duraton", ["current", "duration", "name"], "s.toml"))
    "s.toml: unknown key 'duraton'; did you mean 'duration'? valid keys: current, duration, name"
    """

    def __init__(self, table: str, key: str, valid: Iterable[str], source: str | None = None):
        valid = sorted(valid)
        close = closest(str(key), valid, 1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        listed = f"valid keys: {', '.join(valid)}" if valid else "the table takes no such key"
        InputError.__init__(self, table, key, f"{hint}{listed}", source)

    def describe(self) -> str:
        """The message without the file: the key, its table, the closest and valid keys."""
        table = f" in [{self.field}]" if self.field else ""
        return f"unknown key {self.value!r}{table}; {self.allowed}"


class SimulationError(CargorideError, RuntimeError):
    """The integration failed (non-finite or diverging state, step size underflow).

    ``partial`` holds what was computed up to the failure (a :class:`cargoride.results.Result`
    or None), ``time`` the simulated time of the failure [s] and ``state`` the name of the
    state that failed.
    """

    def __init__(self, message: str, time: float, state: str, partial: object = None):
        self.time = time
        self.state = state
        self.partial = partial
        super().__init__(message)


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped a compiled integration (:mod:`cargoride.solver.interrupt`).

    A ``KeyboardInterrupt``, so that a script stops as on any Ctrl-C, that carries what was
    computed: ``partial`` is the :class:`cargoride.results.Result` up to ``time`` [s] (status
    ``INTERRUPTED``) of :func:`cargoride.simulation.simulate`, or the
    :class:`cargoride.batch.BatchResult` of the cases that ran of
    :func:`cargoride.batch.simulate_batch`.
    """

    def __init__(self, message: str, time: float, partial: object = None):
        self.time = time
        self.partial = partial
        super().__init__(message)


class OutputError(CargorideError, RuntimeError):
    """A file could not be written (a full disk, a file size limit): ``path`` and ``reason``.

    The file's previous version, if any, is kept (:func:`cargoride.files.atomic_output`).
    """

    def __init__(self, path: str, reason: str):
        self.path = path
        self.reason = reason
        super().__init__(f"{path}: could not be written ({reason}); any previous file is kept")


def with_source(error: InputError, source: str) -> InputError:
    """``error`` (same type, field, value) with ``source`` named, unless it already names one.

    For errors raised deep in the model, far from the file the value came from::

        try:
            build(data)
        except InputError as error:
            raise with_source(error, str(path)) from None

    >>> error = with_source(UnknownNameError("damper.preset", "spencr", ["spencer1997"]), "s.toml")
    >>> isinstance(error, UnknownNameError), error.source, str(error)[:39]
    (True, 's.toml', "s.toml: damper.preset = 'spencr' is not")
    """
    if error.source:
        return error
    named = copy.copy(error)
    named.source = source
    named.args = (f"{source}: {error.args[0]}", *error.args[1:])
    return named


def within(error: InputError, prefix: str) -> InputError:
    """``error`` (same type, value, source) with its field under ``prefix``.

    For an error raised while reading a table that came from inside a bigger file::

        >>> error = within(InputError("laws", "x", "a table"), "damper.parameters")
        >>> error.field, str(error)
        ('damper.parameters.laws', "damper.parameters.laws = 'x' is not allowed: a table")
    """
    named = copy.copy(error)
    named.field = f"{prefix}.{error.field}" if error.field else prefix
    where = f"{error.source}: " if error.source else ""
    named.args = (f"{where}{named.describe()}",)
    return named


def check_positive(field: str, value: float, source: str | None = None) -> float:
    """Return ``value`` if it is a finite number > 0, else raise :class:`InputError`."""
    if not _finite(value) or value <= 0:
        raise InputError(field, value, "a finite number > 0", source)
    return float(value)


def check_range(
    field: str, value: float, low: float, high: float, unit: str = "", source: str | None = None
) -> float:
    """Return ``value`` if it is finite and ``low < value <= high``, else raise InputError."""
    if not _finite(value) or not low < value <= high:
        raise InputError(field, value, f"a number in ({low:g}, {high:g}] {unit}".rstrip(), source)
    return float(value)


def check_non_negative(field: str, value: float, source: str | None = None) -> float:
    """Return ``value`` if it is a finite number >= 0, else raise :class:`InputError`."""
    if not _finite(value) or value < 0:
        raise InputError(field, value, "a finite number >= 0", source)
    return float(value)


def check_finite(field: str, value: float, source: str | None = None) -> float:
    """Return ``value`` if it is a finite number, else raise :class:`InputError`."""
    if not _finite(value):
        raise InputError(field, value, "a finite number", source)
    return float(value)


def _finite(value: object) -> bool:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return False
    return v == v and abs(v) != float("inf")
