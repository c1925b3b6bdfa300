"""The outcome of a run: one status type for single runs, batches and study cases.

The compiled integrator writes the value of its :class:`Status` into its statistics vector
(``stats[0]``, a float); Datasets hold it as an ``int`` variable ``status`` with the CF
attributes of :func:`status_attrs` (``flag_values``, ``flag_meanings``), so that a netCDF
reader sees the meaning of every value.

>>> Status(0).ok, Status.DIVERGED.message
(True, 'a state exceeded the divergence limit')
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np


class Status(IntEnum):
    """How a run ended. The values 0-4 and 7 are the compiled integrator's (``stats[0]``)."""

    SUCCESS = 0
    NON_FINITE = 1
    DIVERGED = 2
    STEP_UNDERFLOW = 3
    TOO_MANY_STEPS = 4
    ERROR = 5
    """A study case that could not be simulated (an input error, a road that does not
    compile); its message says why."""
    NOT_RUN = 6
    """A study case that has not run yet (missing from the case folder)."""
    INTERRUPTED = 7
    """The run was stopped by Ctrl-C (:mod:`cargoride.solver.interrupt`); the compiled
    integrator writes it too."""

    @property
    def ok(self) -> bool:
        """Did the run reach its end time?"""
        return self is Status.SUCCESS

    @property
    def message(self) -> str:
        """What the status means, one line."""
        return _MESSAGES[self]


_MESSAGES = {
    Status.SUCCESS: "the integration reached the end time",
    Status.NON_FINITE: "a state became non-finite (NaN or inf)",
    Status.DIVERGED: "a state exceeded the divergence limit",
    Status.STEP_UNDERFLOW: "the step size fell below the minimum step",
    Status.TOO_MANY_STEPS: "the maximum number of steps was reached",
    Status.ERROR: "the case could not be simulated",
    Status.NOT_RUN: "the case has not run",
    Status.INTERRUPTED: "the run was interrupted (Ctrl-C)",
}


def status_attrs() -> dict[str, object]:
    """CF flag attributes of a ``status`` variable (CF 1.10 §3.5)."""
    return {
        "long_name": "run status",
        "flag_values": np.array([int(s) for s in Status], dtype=np.int64),
        "flag_meanings": " ".join(s.name.lower() for s in Status),
    }


__all__ = ["Status", "status_attrs"]
