"""Reading the CSV tables of numbers a user writes (a measured road, a current schedule): one
reader for all.

Blank lines and lines starting with ``#`` are skipped; a row that is not numbers before the
first row of numbers is the header (the last such row). Every problem becomes an
:class:`~cargoride.errors.InputError` naming the file, and for a bad row its line: missing,
not UTF-8 text, NUL bytes, a row that is not numbers or has the wrong number of columns, a
row of numbers separated by another character than the comma (``;``, tabs), no rows.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import NamedTuple

import numpy as np

from cargoride.errors import InputError

_COUNTS = {1: "one", 2: "two", 3: "three", 4: "four"}


class CsvTable(NamedTuple):
    """The numbers of a CSV file: ``values`` (rows, columns), each row's ``lines`` (1-based line
    numbers in the file), the ``header`` cells (``None`` without one) and its ``header_line``."""

    values: np.ndarray
    lines: list[int]
    header: list[str] | None
    header_line: int


def read_text(path: Path, field: str, kind: str, encoding: str = "utf-8") -> str:
    """The text of a user's file; an :class:`InputError` naming it (``field``) if it is not
    readable or not UTF-8 text (``kind``: ``"CSV"``, ``"TOML"``, in the message)."""
    try:
        return path.read_text(encoding=encoding)
    except UnicodeDecodeError as error:
        raise InputError(
            field, str(path), f"a UTF-8 {kind} text file (byte {error.start} is not text)"
        ) from None
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise InputError(field, str(path), f"a readable file ({reason})") from None


def read_csv_table(path: str | Path, field: str, columns: tuple[str, ...]) -> CsvTable:
    """Read the CSV file ``path`` of rows of ``len(columns)`` numbers.

    Parameters
    ----------
    path : the CSV file.
    field : the input that names the file (``"road.file"``), in errors about the whole file.
    columns : the columns' names, in order (in the errors).

    Returns
    -------
    CsvTable
        The rows as floats, their line numbers and the header, if any.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(field, str(path), "an existing CSV file")
    text = read_text(path, field, "CSV", "utf-8-sig")
    if "\0" in text:
        raise InputError(field, str(path), "a CSV text file (it holds NUL bytes)")
    count = _COUNTS.get(len(columns), str(len(columns)))
    rows: list[list[float]] = []
    lines: list[int] = []
    header: list[str] | None = None
    header_line = 0
    for number, row in enumerate(csv.reader(text.splitlines()), start=1):
        if not row or row[0].lstrip().startswith("#"):
            continue
        try:
            values = [float(v) for v in row]
        except ValueError:
            _reject_other_separators(path, number, row)
            if not rows:
                header, header_line = row, number
                continue
            raise InputError(f"{path}: line {number}", row, f"{count} numbers") from None
        if len(values) != len(columns):
            raise InputError(
                f"{path}: line {number}", row, f"{count} columns: {', '.join(columns)}"
            )
        rows.append(values)
        lines.append(number)
    if not rows:
        raise InputError(
            field, str(path),
            f"a CSV with at least one row of numbers ({', '.join(columns)}); this one has none",
        )  # fmt: skip
    return CsvTable(np.array(rows), lines, header, header_line)


_SEPARATORS = {";": "';'", "\t": "tabs", "|": "'|'"}
"""Separators other than the comma that spreadsheets write, with their names in messages."""


def _reject_other_separators(path: Path, number: int, row: list[str]) -> None:
    """An :class:`InputError` naming the line if ``row`` is numbers split by another separator
    than the comma (a ``;`` CSV of a spreadsheet with a decimal-comma locale)."""
    for separator, name in _SEPARATORS.items():
        cells = [c for cell in row for c in cell.split(separator)]
        if len(cells) <= len(row):
            continue
        try:
            [float(c) for c in cells]
        except ValueError:
            continue
        raise InputError(
            f"{path}: line {number}", row,
            f"numbers separated by commas (this line uses {name})",
        )  # fmt: skip


__all__ = ["CsvTable", "read_csv_table", "read_text"]
