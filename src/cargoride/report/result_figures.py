"""Figures of one or several results: time histories of the pallet and the cargo items."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from cargoride.report.colours import current_colour  # noqa: E402
from cargoride.report.text import plain

PALLET = (("z_p", "pallet heave", "m"), ("theta_p", "pallet pitch", "rad"),
          ("phi_p", "pallet roll", "rad"))  # fmt: skip


def _label(data: xr.Dataset, fallback: str) -> str:
    current = float(np.mean(data["damper_current"].values[0])) if data.time.size else 0.0
    return data.attrs.get("label", f"{current:g} A") or fallback


def _colour(data: xr.Dataset, index: int, n: int) -> tuple:
    if "colour_current" in data.attrs:
        return current_colour(float(data.attrs["colour_current"]))
    current = float(np.mean(data["damper_current"].values[0])) if data.time.size else 0.0
    return current_colour(current) if n > 1 or current > 0 else current_colour(0.0)


ITEM_STYLES = ("-", "--", ":", "-.")


def plot_time_histories(results: Sequence[xr.Dataset], title: str = "") -> Figure:
    """Pallet heave, pitch and roll and the cargo items' vertical accelerations against time.

    One colour per result (its current) and one line style per cargo item (one colour per item
    for a single result); the top panel's legend names the results when there are several, the
    bottom panel's the items.

    Parameters
    ----------
    results : the run results (:class:`~cargoride.results.Result` Datasets) to overlay.
    title : figure title; none if empty.

    Returns
    -------
    matplotlib.figure.Figure
        Four panels (heave, pitch, roll, item accelerations) over time.
    """
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True, layout="constrained")
    for i, data in enumerate(results):
        colour = _colour(data, i, len(results))
        label = plain(_label(data, f"case {i}"))
        for ax, (name, long, unit) in zip(axes, PALLET, strict=False):
            ax.plot(data.time, data[name], color=colour, lw=1.0, label=label)
            ax.set_ylabel(f"{long} [{unit}]")
        acceleration = data["item_acceleration"]
        (items,) = (dim for dim in acceleration.dims if dim != "time")
        for k, item in enumerate(acceleration[items].values):
            several = len(results) > 1
            axes[-1].plot(
                data.time, acceleration.sel({items: item}), lw=0.9,
                color=colour if several else f"C{k}", ls=ITEM_STYLES[k % len(ITEM_STYLES)],
                label=f"item {item}" + (f", {label}" if several else ""),
            )  # fmt: skip
    axes[-1].set_ylabel("item vertical acceleration [m/s$^2$]")
    axes[-1].set_xlabel("time [s]")
    if len(results) > 1:
        axes[0].legend(loc="best", fontsize=8)
    axes[-1].legend(loc="best", fontsize=8, ncols=min(3, len(axes[-1].get_lines())))
    for ax in axes:
        ax.grid(True, alpha=0.3)
    if title:
        fig.suptitle(plain(title))
    return fig
