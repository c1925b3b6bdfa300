"""The equivalent mutants of tools/mutation_equivalent.toml (docs/reliability.md §9) name
lines that exist: an entry whose line changed would match nothing, and a survivor there would
then be reported (or, worse, a stale reason would stand beside a changed line)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ENTRIES = tomllib.loads((ROOT / "tools" / "mutation_equivalent.toml").read_text())["mutant"]


@pytest.mark.parametrize("entry", ENTRIES, ids=lambda e: f"{e['module']}:{e['source'][:40]}")
def test_each_equivalent_names_a_line_of_its_module(entry):
    lines = {line.strip() for line in (ROOT / entry["module"]).read_text().splitlines()}
    assert entry["source"] in lines
    assert entry["operator"].startswith("core/") and entry["reason"].strip()


def test_no_equivalent_is_listed_twice():
    keys = [(e["module"], e["operator"], e["source"], e.get("column")) for e in ENTRIES]
    assert len(keys) == len(set(keys))
