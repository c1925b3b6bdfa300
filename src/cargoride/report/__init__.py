"""Figures and reports; they plot results and compute nothing of their own."""

from __future__ import annotations

import importlib
from typing import Any

# Public name -> the module that defines it; imported on first use (PEP 562), so that
# importing one submodule does not import them all.
_EXPORTS = {
    "Document": "cargoride.report.document",
    "write_paper_report": "cargoride.report.paper_report",
    "write_sweep_report": "cargoride.report.sweep_report",
    "plot_design_loops": "cargoride.report.design_figure",
    "plot_hysteresis": "cargoride.report.hysteresis_figure",
    "plot_spectra": "cargoride.report.result_figures",
    "plot_time_histories": "cargoride.report.result_figures",
    "plot_sweep": "cargoride.report.sweep_figure",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(_EXPORTS[name]), name)


def __dir__() -> list[str]:
    return __all__
