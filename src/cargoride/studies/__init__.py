"""Studies: grids of scenarios run as one batch (runner), where they run (executors), the
paper study (paper) and user-defined sweeps (sweep)."""

from cargoride.studies.executors import DaskExecutor, ProcessExecutor, SerialExecutor, make_executor
from cargoride.studies.grid import Axis, Study
from cargoride.studies.runner import StudyResult, run_cases, run_study

__all__ = [
    "Axis",
    "DaskExecutor",
    "ProcessExecutor",
    "SerialExecutor",
    "Study",
    "StudyResult",
    "make_executor",
    "run_cases",
    "run_study",
]
