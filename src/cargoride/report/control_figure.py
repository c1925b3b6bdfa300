"""The control study's figure: each law's change against passive-off, per road, one damper."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cargoride.report.text import plain
from cargoride.studies.control import COMPARED, SEEDS_ROAD

LABELS = {
    "rms_z_p": "RMS pallet heave",
    "rms_theta_p": "RMS pallet pitch",
    "rms_phi_p": "RMS pallet roll",
    "worst_rms_acc": "RMS vertical acceleration, worst item",
    "worst_peak_acc": "peak vertical acceleration, worst item",
    "peak_damper_stroke": "peak damper stroke",
}
"""Panel titles of the :data:`cargoride.studies.control.COMPARED` quantities."""


def plot_control(comparison: xr.Dataset, force_scale: float) -> Figure:
    """Every quantity of every law over passive-off's, grouped by law, one bar per road.

    Parameters
    ----------
    comparison : :func:`cargoride.studies.control.compare_laws` of a control study.
    force_scale : the damper force scale drawn (a value of its ``force_scale``). [-]

    Returns
    -------
    A figure with one panel per quantity: the change against passive-off [%] of each law (x) on
    each road (bars; below zero: the law lowers it); the seed mean with a whisker from the
    smallest to the largest change over the seeds.
    """
    data = comparison.sel(force_scale=force_scale)
    laws = [str(v) for v in data.law.values]
    roads = [str(v) for v in data.road.values]
    figure = Figure(figsize=(13.0, 7.5), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(2, 3, sharex=True).ravel()
    width = 0.8 / len(roads)
    x = np.arange(len(laws))
    for ax, name in zip(axes, COMPARED, strict=True):
        for k, road in enumerate(roads):
            change = 100.0 * (data[f"{name}_vs_off"].sel(road=road).to_numpy() - 1.0)
            position = x - 0.4 + (k + 0.5) * width
            ax.bar(position, change, width, color=f"C{k}", label=plain(road))
            if road == SEEDS_ROAD:
                low = 100.0 * (data[f"{name}_vs_off_min"].sel(road=road).to_numpy() - 1.0)
                high = 100.0 * (data[f"{name}_vs_off_max"].sel(road=road).to_numpy() - 1.0)
                ax.errorbar(position, change, yerr=[change - low, high - change], fmt="none",
                            ecolor="black", capsize=2, linewidth=0.8)  # fmt: skip
        ax.axhline(0.0, color="black", linewidth=0.8)
        ax.set_title(LABELS[name], fontsize="medium")
        ax.set_ylabel("change against passive-off [%]")
        ax.set_xticks(x, laws, rotation=40, ha="right")
        ax.grid(True, axis="y", alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside lower center", ncols=len(roads))
    figure.suptitle(
        f"Change against passive-off, damper force scale {force_scale:g} "
        "(whiskers: smallest to largest over the seeds)"
    )
    return figure


__all__ = ["LABELS", "plot_control"]
