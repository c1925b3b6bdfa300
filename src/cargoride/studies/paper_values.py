"""The seed paper's published values (Tables 2, 4, 5), read from
``cargoride/data/paper_values.csv`` (the paper's table, row and column of each), never typed in."""

from __future__ import annotations

import csv
import importlib.resources
import math
from pathlib import Path
from typing import Any


def paper_values(path: str | Path | None = None) -> list[dict[str, Any]]:
    """The paper's published values (Tables 2, 4, 5) from ``cargoride/data/paper_values.csv``.

    Each row: ``table``, ``row``, ``column`` (as the paper labels them), ``road``, ``layout``,
    ``current`` [A], ``metric`` (our name), ``value``, ``unit``, ``note``.
    """
    if path is None:
        text = importlib.resources.files("cargoride").joinpath("data/paper_values.csv").read_text()
    else:
        text = Path(path).read_text()
    rows = []
    for row in csv.DictReader(line for line in text.splitlines() if not line.startswith("#")):
        row = dict(row)
        row["value"] = float(row["value"])
        row["current"] = float(row["current"]) if row["current"] else math.nan
        rows.append(row)
    return rows


__all__ = ["paper_values"]
