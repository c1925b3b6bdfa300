"""Figures of one or several results: time histories of the pallet."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from cargoride.report.colours import current_colour  # noqa: E402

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


def plot_time_histories(results: Sequence[xr.Dataset], title: str = "") -> Figure:
    """Pallet heave, pitch and roll against time, one line per result."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True, layout="constrained")
    for i, data in enumerate(results):
        for ax, (name, long, unit) in zip(axes, PALLET, strict=True):
            ax.plot(data.time, data[name], color=_colour(data, i, len(results)), lw=1.0,
                    label=_label(data, f"case {i}"))  # fmt: skip
            ax.set_ylabel(f"{long} [{unit}]")
    axes[-1].set_xlabel("time [s]")
    axes[0].legend(loc="upper right", fontsize=8)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig
