"""Figures of what the cargo feels: each item's acceleration PSD over a test profile, its shock
response spectrum and its fatigue damage spectrum, per axis (x, y, z), and a per-item "traffic
light" of fragility and profile margins. Each item has its own colour and line style, so that
items whose curves overlap (m3 and m4 of layout A, placed symmetrically) stay apart."""

from __future__ import annotations

from textwrap import fill
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from cargoride.cargo.kinematics import AXES  # noqa: E402
from cargoride.cargo.profiles import Profile  # noqa: E402
from cargoride.report.text import plain  # noqa: E402

AXIS_LABELS = dict(zip(("x", "y", "z"), AXES, strict=True))
ITEM_STYLES = ("-", "--", ":", "-.")
"""Line style of the k-th item (then its colour ``Ck``)."""


def _item_style(k: int) -> dict[str, Any]:
    return {"color": f"C{k % 10}", "ls": ITEM_STYLES[k % len(ITEM_STYLES)],
            "lw": 1.6 if k % len(ITEM_STYLES) else 1.0}  # fmt: skip


def _per_axis(title: str) -> tuple[Figure, np.ndarray]:
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.8), sharey=True, layout="constrained")
    if title:
        fig.suptitle(plain(title))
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
        for k, item in enumerate(psd["cargo_item"].values):
            density = psd["psd"].sel(cargo_item=item, axis=axis).values[keep]
            ax.loglog(f[keep], np.where(density > 0, density, np.nan), **_item_style(k),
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
        for k, item in enumerate(srs["cargo_item"].values):
            peak = srs["maximax"].sel(cargo_item=item, axis=axis).values
            ax.loglog(f, np.maximum(peak, 1e-9), **_item_style(k), label=f"item {item}")
        ax.set_title(f"{axis}: {AXIS_LABELS[str(axis)]}")
        ax.set_xlabel("natural frequency [Hz]")
        ax.grid(True, which="both", alpha=0.3)
    _legend(fig, axes)
    axes[0].set_ylabel(f"maximax SRS [g], Q = {srs.attrs['q']:g}")
    return fig


MOSTLY_BELOW = 0.5
"""An FDS panel notes the items with more than this fraction of their acceleration variance
below the band's lowest natural frequency. [-]"""


def plot_item_fds(fds: xr.Dataset, title: str = "", below: np.ndarray | None = None) -> Figure:
    """Each item's fatigue damage spectrum (Lalanne) on log-log axes, one panel per axis.

    The band (1-200 Hz by default) is the product-fatigue convention; a pallet's heave near
    0.5 Hz lies below it, so on a bump the curves can be low and sparse. With ``below`` each
    panel says which items have most of their acceleration variance below the band, and how
    much (:func:`cargoride.cargo.fatigue.variance_below`).

    Parameters
    ----------
    fds : :func:`cargoride.item_metrics.item_fds` of a result.
    title : the figure's title.
    below : (n_items, 3) fraction of each item's acceleration variance on each axis below
        the lowest natural frequency of ``fds``; None for no note. [-]

    Returns
    -------
    matplotlib.figure.Figure
        Three panels (x, y, z): the Miner damage of a unit-constant S-N curve of exponent b
        against the oscillator's natural frequency, for the run's duration.
    """
    fig, axes = _per_axis(title)
    f = fds["frequency"].values
    top = float(np.nanmax(fds["fds"].values, initial=0.0))
    for ax, axis in zip(axes, fds["axis"].values, strict=True):
        for k, item in enumerate(fds["cargo_item"].values):
            damage = fds["fds"].sel(cargo_item=item, axis=axis).values
            ax.loglog(f, np.where(damage > 0, damage, np.nan), **_item_style(k),
                      label=f"item {item}")  # fmt: skip
        ax.set_title(f"{axis}: {AXIS_LABELS[str(axis)]}")
        ax.set_xlabel("natural frequency [Hz]")
        ax.grid(True, which="both", alpha=0.3)
        if below is not None:
            _note_below(ax, fds, below[:, list(fds["axis"].values).index(axis)])
    if top > 0:  # twelve decades: the lateral axis of a centred item is far below the rest
        axes[0].set_ylim(top * 1e-12, top * 3.0)
    _legend(fig, axes)
    axes[0].set_ylabel(
        f"fatigue damage [1], b = {fds.attrs['b']:g}, Q = {fds.attrs['q']:g}, "
        f"{fds.attrs['duration']:.4g} s"
    )
    return fig


def _note_below(ax: Any, fds: xr.Dataset, fractions: np.ndarray) -> None:
    """A note in the panel naming the items with most of their variance below the band."""
    names = [str(item) for item in fds["cargo_item"].values]
    items = [(n, float(s)) for n, s in zip(names, fractions, strict=True) if s > MOSTLY_BELOW]
    if not items:
        return
    low = float(fds["frequency"].values.min())
    # no-break spaces: the wrapped note keeps each item with its share
    shares = ", ".join(f"{name}\u00a0{100 * share:.0f}\u00a0%" for name, share in items)
    text = (
        f"share of the item's acceleration variance below {low:g} Hz, left of this plot and "
        f"not in its damage: {shares}"
    )
    ax.text(0.98, 0.98, fill(text, 40), transform=ax.transAxes, fontsize="small", ha="right",
            va="top",
            bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "0.6"})  # fmt: skip


TRAFFIC_COLOURS = {"exceeded": "#d62728", "close": "#ffbf00", "within": "#2ca02c",
                   "none": "#d9d9d9"}  # fmt: skip
"""Colours of the traffic light: red, amber, green, and grey where nothing is compared."""
CLOSE_FRAGILITY = 0.2
"""A fragility margin below this fraction of the fragility is amber. [-]"""
CLOSE_PROFILE_DB = 3.0
"""A profile margin below this many dB (a factor 2 in PSD) is amber. [dB]"""


def traffic_light(margin: float, close: float) -> str:
    """The light of one margin: ``exceeded`` below 0, ``close`` below ``close``, else
    ``within``; ``none`` for NaN (nothing compared).

    Parameters
    ----------
    margin : the margin (fragility less the peak [g], or the profile margin [dB]).
    close : the margin under which the light is amber (same units).

    Returns
    -------
    str
        A key of :data:`TRAFFIC_COLOURS`.
    """
    if not np.isfinite(margin):
        return "none"
    return "exceeded" if margin < 0 else "close" if margin < close else "within"


FRAGILITY_HINT = (
    "no item has a fragility: give each [[vehicle.cargo]] item its critical acceleration in g, "
    "e.g. fragility = 40.0"
)
PROFILE_HINT = (
    'no test profile: set [cargo] profile = "astm_d4169_truck_level_2" (or another shipped '
    "profile, or a profile TOML file)"
)


def comparison_hints(cargo: xr.Dataset) -> list[str]:
    """How to set what the cargo's traffic lights compare with, where nothing is set.

    Parameters
    ----------
    cargo : :func:`cargoride.item_metrics.cargo_metrics` of a result.

    Returns
    -------
    list[str]
        :data:`FRAGILITY_HINT` when no item has a fragility, :data:`PROFILE_HINT` when no
        profile is chosen; empty when both are set.
    """
    hints = [] if "fragility_margin" in cargo else [FRAGILITY_HINT]
    return hints if cargo.attrs.get("profile") else [*hints, PROFILE_HINT]


def plot_traffic_light(cargo: xr.Dataset, title: str = "") -> Figure:
    """Per item and axis: fragility margin and worst profile margin as traffic lights.

    Parameters
    ----------
    cargo : :func:`cargoride.item_metrics.cargo_metrics` of a result (``fragility_margin``
        [g] and ``profile_margin`` [dB] where the items have a fragility and a profile is
        chosen).
    title : the figure's title.

    Returns
    -------
    matplotlib.figure.Figure
        Two grids of cells (items x axes), each cell coloured by :func:`traffic_light` and
        labelled with its margin: red exceeded, amber close (fragility margin under
        :data:`CLOSE_FRAGILITY` of the fragility, profile margin under
        :data:`CLOSE_PROFILE_DB`), green within, grey nothing to compare.
    """
    items = [str(i) for i in cargo["cargo_item"].values]
    axes_labels = [str(a) for a in cargo["axis"].values]
    fig, panels = plt.subplots(1, 2, figsize=(12, 1.6 + 0.6 * len(items)), layout="constrained")
    peak = cargo["product_peak_g"] if "product_peak_g" in cargo else cargo["peak_g"]
    for panel, name, unit in zip(panels, ("fragility_margin", "profile_margin"), ("g", "dB"),
                                 strict=True):  # fmt: skip
        values = cargo[name].values if name in cargo else np.full((len(items), 3), np.nan)
        for i in range(len(items)):
            for j in range(len(axes_labels)):
                margin = float(values[i, j])
                if name == "fragility_margin":
                    felt = float(np.nan_to_num(peak.values[i, j]))
                    light = traffic_light(margin, CLOSE_FRAGILITY * (margin + felt))
                else:
                    light = traffic_light(margin, CLOSE_PROFILE_DB)
                panel.add_patch(plt.Rectangle((j, i), 0.96, 0.92,
                                              color=TRAFFIC_COLOURS[light]))  # fmt: skip
                text = "n/a" if light == "none" else f"{margin:+.3g} {unit}"
                panel.text(j + 0.48, i + 0.46, text, ha="center", va="center", fontsize=9)
        panel.set_xlim(0, len(axes_labels))
        panel.set_ylim(len(items), 0)
        panel.set_xticks(np.arange(len(axes_labels)) + 0.48,
                         [f"{a}: {AXIS_LABELS[a]}" for a in axes_labels])  # fmt: skip
        panel.set_yticks(np.arange(len(items)) + 0.46, [f"item {i}" for i in items])
        panel.tick_params(length=0)
        for spine in panel.spines.values():
            spine.set_visible(False)
    profile = str(cargo.attrs.get("profile", ""))
    panels[0].set_title("fragility margin: fragility less peak")
    panels[1].set_title("profile margin: worst one-third-octave band")
    if profile:
        panels[1].set_xlabel(f"below {profile}", fontsize=8)
    hints = comparison_hints(cargo)
    for panel, hint in ((panels[0], FRAGILITY_HINT), (panels[1], PROFILE_HINT)):
        if hint in hints:
            panel.set_xlabel(fill(hint, 70), fontsize=8, color="firebrick")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in TRAFFIC_COLOURS.values()]
    fig.legend(handles, ["exceeded", "close", "within", "not compared"], ncols=4,
               loc="outside lower center", frameon=False, fontsize=8)  # fmt: skip
    if title:
        fig.suptitle(plain(title))
    return fig
