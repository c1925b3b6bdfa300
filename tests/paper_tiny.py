"""The tiny paper study of the report and first-hour tests: one run of ``cargoride study
paper`` for the session (the ``tiny_paper_run`` fixture in conftest), its options here."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cargoride.studies.paper import PaperStudyOptions

TINY = PaperStudyOptions(
    duration=1.5, sample_rate=100.0, frequencies=(0.8, 3.0), settle_time=2.0, seeds=(1, 2),
    inverse_scales=(0.01, 0.05, 0.25, 1.0),
)  # fmt: skip


@dataclass(frozen=True)
class TinyPaperRun:
    """The output folder, the study the report was written from and the command's output."""

    folder: Path
    study: Any
    output: str
