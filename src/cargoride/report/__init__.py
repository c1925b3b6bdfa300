"""Figures and reports; they plot results and compute nothing of their own."""

from __future__ import annotations

from cargoride.exports import lazy_exports

# Public name -> the module that defines it, imported on first use (cargoride.exports).
_EXPORTS = {
    "Document": "cargoride.report.document",
    "write_paper_report": "cargoride.report.paper_report",
    "write_sweep_report": "cargoride.report.sweep_report",
    "plot_design_loops": "cargoride.report.design_figure",
    "plot_hysteresis": "cargoride.report.hysteresis_figure",
    "plot_item_psd": "cargoride.report.cargo_figures",
    "plot_item_srs": "cargoride.report.cargo_figures",
    "plot_time_histories": "cargoride.report.result_figures",
    "plot_sweep": "cargoride.report.sweep_figure",
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
