"""Figures of what the cargo feels: each item's acceleration PSD over a test profile, and its
shock response spectrum, per axis (x, y, z)."""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from cargoride.cargo.kinematics import AXES  # noqa: E402
from cargoride.cargo.profiles import Profile  # noqa: E402

AXIS_LABELS = dict(zip(("x", "y", "z"), AXES, strict=True))


def _per_axis(title: str) -> tuple[Figure, np.ndarray]:
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.8), sharey=True, layout="constrained")
    if title:
        fig.suptitle(title)
    return fig, axes


def _legend(fig: Figure, axes: np.ndarray) -> None:
    """One legend under the panels (every line of the panels, each label once)."""
    seen: dict[str, Any] = {}
    for ax in axes:
        for line, label in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(label, line)
    fig.legend(list(seen.values()), list(seen), loc="outside lower center", ncols=len(seen),
               fontsize=8, frameon=False)  # fmt: skip


def plot_item_psd(
    psd: xr.Dataset,
    profile: Profile | None = None,
    band: tuple[float, float] = (1.0, 200.0),
    title: str = "",
) -> Figure:
    """Each item's acceleration PSD [g^2/Hz] on log-log axes, one panel per axis, with the test
    profile's breakpoints where it covers the axis (straight lines on log-log axes).

    Parameters
    ----------
    psd : :func:`cargoride.item_metrics.item_psd` of a result.
    profile : the test profile to draw over the PSDs, or None.
    band : the frequency range shown. [Hz]
    title : the figure's title.
    """
    fig, axes = _per_axis(title)
    f = psd["frequency"].values
    keep = (f >= band[0]) & (f <= band[1]) & (f > 0)
    top = float(np.nanmax(psd["psd"].values[..., keep], initial=0.0))
    for ax, axis in zip(axes, psd["axis"].values, strict=True):
        for item in psd["cargo_item"].values:
            density = psd["psd"].sel(cargo_item=item, axis=axis).values[keep]
            ax.loglog(f[keep], np.where(density > 0, density, np.nan), lw=1.0,
                      label=f"item {item}")  # fmt: skip
        if profile is not None:
            name = AXIS_LABELS[str(axis)]
            if name in profile.axes or "envelope" in profile.axes:
                test = profile.for_axis(name)
                ax.loglog(test.frequency, test.density, "k--", lw=1.6,
                          label=f"{profile.name} (its axis, else envelope)")  # fmt: skip
                top = max(top, float(test.density.max()))
        ax.set_title(f"{axis}: {AXIS_LABELS[str(axis)]}")
        ax.set_xlabel("frequency [Hz]")
        ax.grid(True, which="both", alpha=0.3)
    if top > 0:  # eight decades below the largest level: the road's band edge stays readable
        axes[0].set_ylim(top * 1e-8, top * 3.0)
    _legend(fig, axes)
    axes[0].set_ylabel(f"acceleration PSD [g^2/Hz], resolution {psd.attrs['resolution']:g} Hz")
    return fig


def plot_item_srs(srs: xr.Dataset, title: str = "") -> Figure:
    """Each item's maximax shock response spectrum [g] on log-log axes, one panel per axis.

    Parameters
    ----------
    srs : :func:`cargoride.item_metrics.item_srs` of a result.
    title : the figure's title.
    """
    fig, axes = _per_axis(title)
    f = srs["frequency"].values
    for ax, axis in zip(axes, srs["axis"].values, strict=True):
        for item in srs["cargo_item"].values:
            peak = srs["maximax"].sel(cargo_item=item, axis=axis).values
            ax.loglog(f, np.maximum(peak, 1e-9), lw=1.0, label=f"item {item}")
        ax.set_title(f"{axis}: {AXIS_LABELS[str(axis)]}")
        ax.set_xlabel("natural frequency [Hz]")
        ax.grid(True, which="both", alpha=0.3)
    _legend(fig, axes)
    axes[0].set_ylabel(f"maximax SRS [g], Q = {srs.attrs['q']:g}")
    return fig
