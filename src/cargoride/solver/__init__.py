"""The solver layer: a case prepared and packed (:mod:`~cargoride.solver.case`), integrated by
the compiled DP5(4) (:mod:`~cargoride.solver.dopri5`) or a scipy method
(:mod:`~cargoride.solver.reference`), one case or a batch of them
(:mod:`~cargoride.solver.batch_loops`), with its settings (:mod:`~cargoride.solver.options`)
and its outcome (:mod:`~cargoride.solver.status`).

The public names below load on first use, so that importing a light module of this package
(the status, the metrics layout) does not load the compiler.
"""

from __future__ import annotations

from cargoride.exports import lazy_exports

# Public name -> its module in this package (cargoride.exports).
_HOMES = {
    "METHODS": "options",
    "SolverOptions": "options",
    "Status": "status",
    "status_attrs": "status",
    "MAX_SAMPLES": "case",
    "PreparedCase": "case",
    "damper_commands": "case",
    "output_times": "case",
    "prepare_case": "case",
    "integrate": "dopri5",
    "integrate_metrics": "dopri5",
    "solver_settings": "dopri5",
    "StackedCases": "batch_loops",
    "Histories": "batch_loops",
    "stack_cases": "batch_loops",
    "run_metrics_serial": "batch_loops",
    "run_channels_parallel": "batch_loops",
    "solve_scipy": "reference",
    "pack_system": "system",
    "pack_model": "system",
    "initial_state": "system",
    "default_atol": "system",
    "STATE_NAMES": "system",
}

__all__, __getattr__, __dir__ = lazy_exports(
    __name__, {name: f"{__name__}.{module}" for name, module in _HOMES.items()}
)
