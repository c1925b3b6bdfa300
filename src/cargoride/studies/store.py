"""The folder of a study's finished cases: one ``<id>.json`` per case (its time histories in
``<id>.npz``), both written atomically, the JSON last, so that a case is either done or not
there; a resumed study loads them instead of running them again."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from cargoride.files import atomic_output


class CaseStore:
    """The folder of finished cases: ``<id>.json`` (+ ``<id>.npz`` histories), atomic writes."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)

    def done(self) -> set[str]:
        """Ids of the cases already written."""
        return {p.stem for p in self.folder.glob("*.json")}

    def save(self, output: dict[str, Any]) -> None:
        """Write one finished case: its histories first, then the JSON that marks it done."""
        history = output.get("history") or {}
        if history:
            _atomic(self.folder / f"{output['id']}.npz", lambda f: np.savez(f, **history))
        record = {k: v for k, v in output.items() if k != "history"}
        record["history"] = sorted(history)
        text = json.dumps(record, default=_jsonable)
        _atomic(self.folder / f"{output['id']}.json", lambda f: f.write(text.encode()))

    def load(self, case_id: str) -> dict[str, Any]:
        """Read one finished case back."""
        stored = json.loads((self.folder / f"{case_id}.json").read_text())
        channels = stored.get("history") or []
        stored["history"] = {}
        if channels:
            with np.load(self.folder / f"{case_id}.npz") as arrays:
                stored["history"] = {c: arrays[c] for c in channels}
        return stored


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def _atomic(path: Path, write: Callable[[Any], Any]) -> None:
    with atomic_output(path) as tmp, tmp.open("wb") as handle:
        write(handle)


__all__ = ["CaseStore"]
