"""Counts of generated inputs that were accepted or cleanly rejected (docs/reliability.md)."""

from __future__ import annotations

import collections
import json
import os


class OutcomeCounts:
    """Counts per (test, outcome); appended to ``$CARGORIDE_RELIABILITY_COUNTS`` if set."""

    def __init__(self) -> None:
        self.counts: collections.Counter[tuple[str, str]] = collections.Counter()

    def record(self, test: str, clean_error: bool) -> None:
        """Count one generated input as accepted or cleanly rejected."""
        self.counts[(test, "clean error" if clean_error else "accepted")] += 1

    def write(self) -> None:
        """Append the counts as JSON lines to ``$CARGORIDE_RELIABILITY_COUNTS``, if it is set."""
        target = os.environ.get("CARGORIDE_RELIABILITY_COUNTS")
        if not target:
            return
        with open(target, "a", encoding="utf-8") as handle:
            for (test, outcome), count in sorted(self.counts.items()):
                handle.write(json.dumps({"test": test, "outcome": outcome, "count": count}) + "\n")
