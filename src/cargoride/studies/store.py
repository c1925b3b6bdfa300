"""The folder of a study's finished cases: one ``<id>.json`` per case (its time histories in
``<id>.npz``), both written atomically, the JSON last, so that a case is either done or not
there; a resumed study loads them instead of running them again."""

from __future__ import annotations

import json
import warnings
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from cargoride.errors import InputError
from cargoride.files import atomic_output
from cargoride.solver.status import Status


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
        """Read one finished case back; a damaged file is an :class:`InputError` naming it."""
        path = self.folder / f"{case_id}.json"
        try:
            stored = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as error:  # JSONDecodeError and UnicodeDecodeError
            raise InputError(
                "case file", str(path), f"a whole JSON case record ({error})"
            ) from None
        if not _is_case_record(stored, case_id):
            raise InputError("case file", str(path), f"the JSON record of case {case_id}")
        channels = stored["history"]
        stored["history"] = {}
        if channels:
            arrays_path = self.folder / f"{case_id}.npz"
            try:
                with np.load(arrays_path) as arrays:
                    stored["history"] = {c: arrays[c] for c in channels}
            except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as error:
                raise InputError(
                    "case file", str(arrays_path), f"the time histories {channels} ({error})"
                ) from None
        return stored

    def resume(self, case_ids: set[str]) -> dict[str, dict[str, Any]]:
        """The finished cases among ``case_ids``, by id. A damaged case file (truncated, empty,
        not a case record) is reported with a :class:`CaseFileWarning` and left out, so that the
        case runs again and its file is rewritten."""
        outputs = {}
        for case_id in sorted(self.done() & case_ids):
            try:
                outputs[case_id] = self.load(case_id)
            except InputError as error:
                message = f"{error.value}: not {error.allowed}; the case runs again"
                warnings.warn(message, CaseFileWarning, stacklevel=2)
        return outputs


class CaseFileWarning(UserWarning):
    """A case file of a resumed study was damaged; its case runs again."""


def _is_case_record(record: object, case_id: str) -> bool:
    """Whether ``record`` has the fields and types :meth:`CaseStore.save` writes."""
    statuses = {int(status) for status in Status}
    return (
        isinstance(record, dict)
        and record.get("id") == case_id
        and isinstance(record.get("status"), int)
        and not isinstance(record.get("status"), bool)
        and record.get("status") in statuses
        and isinstance(record.get("message"), str)
        and isinstance(record.get("warnings"), list)
        and isinstance(record.get("metrics"), dict)
        and isinstance(record.get("history", []), list)
        and all(isinstance(c, str) for c in record.get("history", []))
    )


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def _atomic(path: Path, write: Callable[[Any], Any]) -> None:
    with atomic_output(path) as tmp, tmp.open("wb") as handle:
        write(handle)


__all__ = ["CaseFileWarning", "CaseStore"]
