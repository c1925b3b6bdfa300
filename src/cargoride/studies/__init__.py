"""Studies: grids of scenarios run as one batch (runner), where they run (executors), the
paper study (paper), user-defined sweeps (sweep) and Monte Carlo over road seeds
(monte_carlo)."""

from cargoride.studies.executors import DaskExecutor, ProcessExecutor, SerialExecutor, make_executor
from cargoride.studies.grid import Axis, Study
from cargoride.studies.monte_carlo import (
    MonteCarloResult,
    road_seed_monte_carlo,
    road_seed_psd_monte_carlo,
    seed_statistics,
)
from cargoride.studies.runner import StudyResult, run_cases, run_study

__all__ = [
    "Axis",
    "DaskExecutor",
    "MonteCarloResult",
    "ProcessExecutor",
    "SerialExecutor",
    "Study",
    "StudyResult",
    "make_executor",
    "road_seed_monte_carlo",
    "road_seed_psd_monte_carlo",
    "run_cases",
    "run_study",
    "seed_statistics",
]
