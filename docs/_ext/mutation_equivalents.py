"""The table of equivalent mutants for docs/reliability.md, from tools/mutation_equivalent.toml
(the file tools/mutation.py matches survivors against), so that the page lists every one."""

from __future__ import annotations

import tomllib
from pathlib import Path


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def write_table(equivalents: Path, out: Path) -> None:
    """``out``: a markdown table, one row per equivalent mutant, by module."""
    entries = tomllib.loads(equivalents.read_text())["mutant"]
    lines = [
        "| module | operator | source line | why no input tells it from the original |",
        "|---|---|---|---|",
    ]
    for entry in sorted(entries, key=lambda e: e["module"]):
        module = entry["module"].removeprefix("src/cargoride/")
        operator = entry["operator"].removeprefix("core/")
        column = f" (column {entry['column']})" if "column" in entry else ""
        lines.append(
            f"| `{module}` | {operator}{column} | `{_cell(entry['source'])}` | "
            f"{_cell(entry['reason'])} |"
        )
    out.parent.mkdir(parents=True, exist_ok=True)
    text = "\n".join(lines) + "\n"
    if not out.is_file() or out.read_text() != text:
        out.write_text(text)
