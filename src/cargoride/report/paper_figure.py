"""Figures of the paper study: time histories and spectra (paper Figs. 7-10), transmissibility
(Fig. 11), and ours against the paper's Tables 4 and 5. They plot; they compute nothing.

Every current has the colour :func:`cargoride.report.colours.current_colour` gives it, in every
figure; layouts (Fig. 10) differ by line style at the colour of their current.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np
import xarray as xr
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cargoride.metrics import amplitude_spectrum
from cargoride.report.colours import current_colour
from cargoride.report.text import plain

CHANNELS = (
    ("z_p", "pallet heave", "m"),
    ("theta_p", "pallet pitch", "rad"),
    ("phi_p", "pallet roll", "rad"),
)
LAYOUT_STYLES = {"A": "-", "B": "--", "C": ":"}
_SPECTRUM_RANGE = (0.05, 30.0)  # [Hz]
METRIC_WORDS = {"rms_z_p": "RMS pallet heave", "peak_z_p": "peak pallet heave"}
"""Words for a metric whose variable has no ``long_name`` attribute."""


def _figure(width: float, height: float) -> Figure:
    figure = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _series(data: xr.DataArray) -> tuple[np.ndarray, np.ndarray]:
    """Time and values of one history with the NaN padding of shorter cases removed."""
    t = data["time"].to_numpy()
    x = data.to_numpy()
    keep = np.isfinite(x)
    return t[keep], x[keep]


def _history_axes(figure: Figure, title: str, difference: str | None = None) -> np.ndarray:
    """Time histories and spectra of the pallet (3 x 2 axes); with ``difference`` (the label of
    a reference case) a third column for each history minus the reference's."""
    axes = figure.subplots(len(CHANNELS), 3 if difference else 2, squeeze=False)
    for row, (_, long, unit) in enumerate(CHANNELS):
        axes[row, 0].set_ylabel(f"{long} [{unit}]")
        axes[row, 1].set_ylabel(f"{long} amplitude [{unit}]")
        if difference:
            axes[row, 2].set_ylabel(f"{long} minus {difference} [{unit}]")
        for ax in axes[row]:
            ax.grid(True, which="both", alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    axes[-1, 1].set_xlabel("frequency [Hz]")
    axes[0, 0].set_title("time history")
    axes[0, 1].set_title("single-sided amplitude spectrum")
    if difference:
        axes[-1, 2].set_xlabel("time [s]")
        axes[0, 2].set_title(f"difference from {difference}")
    figure.suptitle(plain(title))
    return axes


def _plot_case(axes: np.ndarray, case: xr.Dataset, style: dict[str, Any]) -> None:
    for row, (name, _, _) in enumerate(CHANNELS):
        t, x = _series(case[name])
        if t.size < 4:
            continue
        axes[row, 0].plot(t, x, linewidth=1.0, **style)
        frequency, amplitude = amplitude_spectrum(x, 1.0 / float(t[1] - t[0]))
        if not np.any(amplitude[1:] > 1e-12):
            continue  # a motion the case does not have (roll of a balanced pallet)
        keep = (frequency >= _SPECTRUM_RANGE[0]) & (frequency <= _SPECTRUM_RANGE[1])
        axes[row, 1].loglog(
            frequency[keep], np.maximum(amplitude[keep], 1e-12), linewidth=1.0, **style
        )


def _legend_below(figure: Figure, axes: np.ndarray, title: str) -> None:
    """One legend for the cases, below the axes, where it covers no data."""
    handles, labels = axes[0, 0].get_legend_handles_labels()
    figure.legend(handles, labels, title=title, loc="outside lower center",
                  ncols=len(labels), fontsize="small")  # fmt: skip


def _plot_difference(
    axes: np.ndarray, case: xr.Dataset, reference: xr.Dataset, style: dict[str, Any]
) -> None:
    """Each history of ``case`` minus that of ``reference`` in the third column, with the
    largest difference in the legend, so that "no effect" reads as a number."""
    for row, (name, _, unit) in enumerate(CHANNELS):
        difference = case[name] - reference[name]
        t, x = _series(difference)
        if t.size < 4:
            continue
        largest = float(np.max(np.abs(x)))
        axes[row, 2].plot(t, x, linewidth=1.0, **{**style, "label": f"{style['label']}: "
                          f"max |diff| {largest:.3g} {unit}"})  # fmt: skip
        axes[row, 2].legend(fontsize="x-small", loc="best")


def plot_current_histories(
    table4: xr.Dataset, road: str, geometry: str, title: str, max_current: float = 2.0
) -> Figure:
    """Pallet heave, pitch, roll against time, their spectra and their differences from the
    lowest current, one line per current.

    Parameters
    ----------
    table4 : the ``table4`` study Dataset (histories over road, current, geometry, time).
    road : road label (``harmonic``, ``bump``, ``random``).
    geometry : geometry mode.
    title : figure title.
    max_current : current at the light end of the colour scale. [A]

    Returns
    -------
    A figure of 3 x 3 axes (log axes for the spectra; the third column each history minus that
    of the lowest current).
    """
    currents = table4.current.to_numpy()
    lowest = float(np.min(currents))
    figure = _figure(16.0, 8.5)
    axes = _history_axes(figure, title, difference=f"{lowest:g} A")
    reference = table4.sel(road=road, geometry=geometry, current=lowest)
    for current in currents:
        case = table4.sel(road=road, geometry=geometry, current=current)
        style = {"color": current_colour(float(current), max_current), "label": f"{current:g} A"}
        _plot_case(axes, case, style)
        if float(current) != lowest:
            _plot_difference(axes, case, reference, style)
    _legend_below(figure, axes, "damper current")
    return figure


def plot_layout_histories(
    table5: xr.Dataset, road: str, geometry: str, current: float, title: str
) -> Figure:
    """As :func:`plot_current_histories`, one line per cargo layout at one current [A]."""
    figure = _figure(12.0, 8.5)
    axes = _history_axes(figure, title)
    colour = current_colour(float(current))
    for layout in table5.layout.to_numpy():
        case = table5.sel(road=road, geometry=geometry, layout=layout)
        mass = float(case["cargo_mass"]) if "cargo_mass" in case.coords else float("nan")
        label = f"layout {layout} ({mass:g} kg)"
        _plot_case(axes, case, {"color": colour, "linestyle": LAYOUT_STYLES.get(str(layout), "-"),
                                "label": label})  # fmt: skip
    _legend_below(figure, axes, f"cargo, {current:g} A")
    return figure


def plot_transmissibility(
    fig11: xr.Dataset,
    linear: dict[str, dict[str, np.ndarray]],
    amplitude: float,
    max_current: float = 2.0,
) -> Figure:
    """Steady-state pallet-heave transmissibility against frequency, one column per geometry,
    with its change from the lowest current [%] below.

    Parameters
    ----------
    fig11 : the ``fig11`` study Dataset (``transmissibility`` over current, frequency,
        geometry).
    linear : per geometry, ``frequency`` [Hz] and the linear model's ``removed`` and
        ``locked`` transmissibility [-].
    amplitude : four-post input amplitude. [m]
    max_current : current at the light end of the colour scale. [A]
    """
    geometries = [str(g) for g in fig11.geometry.to_numpy()]
    currents = fig11.current.to_numpy()
    lowest = float(np.min(currents))
    figure = _figure(6.0 * len(geometries), 7.5)
    axes = figure.subplots(2, len(geometries), sharex=True, squeeze=False,
                           height_ratios=(2.2, 1.0))  # fmt: skip
    for column, geometry in enumerate(geometries):
        ax, below = axes[0, column], axes[1, column]
        reference = fig11["transmissibility"].sel(geometry=geometry, current=lowest)
        for current in currents:
            tr = fig11["transmissibility"].sel(geometry=geometry, current=current)
            colour = current_colour(float(current), max_current)
            ax.loglog(tr.frequency, tr, "o-", markersize=3, linewidth=1.2, color=colour,
                      label=f"MR dampers, {current:g} A")  # fmt: skip
            if float(current) != lowest:
                change = 100.0 * (tr / reference - 1.0)
                below.semilogx(tr.frequency, change, "o-", markersize=3, linewidth=1.2,
                               color=colour, label=f"{current:g} A: largest "
                               f"{float(np.nanmax(np.abs(change))):.3g} %")  # fmt: skip
        if geometry in linear:
            ref = linear[geometry]
            ax.loglog(ref["frequency"], ref["removed"], "--", color="0.45", linewidth=1.0,
                      label="linear, dampers removed")  # fmt: skip
            ax.loglog(ref["frequency"], ref["locked"], ":", color="black", linewidth=1.2,
                      label="linear, dampers locked")  # fmt: skip
        ax.axhline(1.0, color="0.6", linewidth=0.8)
        below.axhline(0.0, color="0.6", linewidth=0.8)
        below.set_xlabel("frequency [Hz]")
        below.set_ylabel(f"change from {lowest:g} A [%]")
        below.legend(fontsize="x-small", loc="best")
        ax.set_title(f"geometry {geometry}")
        for a in (ax, below):
            a.grid(True, which="both", alpha=0.3)
    axes[0, 0].set_ylabel("pallet heave transmissibility |z_p| / |h| [-]")
    axes[0, 0].legend(fontsize="small", loc="lower left")
    figure.suptitle(
        f"Transmissibility (paper Fig. 11): four-post stepped sine, {1e3 * amplitude:g} mm, "
        "steady-state amplitude of the pallet heave"
    )
    return figure


def plot_comparison(rows: Sequence[dict[str, Any]], max_current: float = 2.0) -> Figure:
    """Our values against the paper's (Tables 4 and 5), log-log: one row per unit (heave in
    metres, angles in radians), one column per geometry.

    ``rows`` are those of :func:`cargoride.studies.paper.compare_with_paper`; Table 4 points
    take the colour of their current, Table 5 points (all at one current) are squares.
    """
    rows = [r for r in rows if str(r["table"]) in ("4", "5") and np.isfinite(r["ours"])]
    geometries = sorted({r["geometry"] for r in rows}, reverse=True) or [""]
    units = [u for u in ("m", "rad") if any(r["unit"] == u for r in rows)] or ["m"]
    figure = _figure(5.5 * len(geometries), 4.6 * len(units))
    axes = figure.subplots(len(units), len(geometries), squeeze=False)
    for (u, unit), (g, geometry) in itertools.product(enumerate(units), enumerate(geometries)):
        ax = axes[u, g]
        chosen = [r for r in rows if r["geometry"] == geometry and r["unit"] == unit]
        shown: set[str] = set()
        for r in chosen:
            current = _row_current(r)
            table5 = str(r["table"]) == "5"
            label = f"Table {r['table']}" + ("" if table5 else f", {current:g} A")
            ax.loglog(
                r["paper"], r["ours"], marker="s" if table5 else "o",
                linestyle="none", markersize=6, alpha=0.8,
                markerfacecolor="none" if table5 else current_colour(current, max_current),
                color=current_colour(current, max_current),
                label=None if label in shown else label,
            )  # fmt: skip
            shown.add(label)
        values = [v for r in chosen for v in (r["paper"], r["ours"]) if v > 0]
        if values:
            span = (min(values) / 2.0, max(values) * 2.0)
            ax.loglog(span, span, color="0.5", linewidth=0.8, label="ours = paper")
            ax.fill_between(span, [s / 2 for s in span], [s * 2 for s in span], color="0.9",
                            label="within a factor 2")  # fmt: skip
        quantity = "heave [m]" if unit == "m" else "pitch and roll [rad]"
        ax.set_xlabel(f"paper's {quantity}")
        ax.set_ylabel(f"cargoride's {quantity}")
        ax.set_title(f"geometry {geometry}: {quantity}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="x-small", loc="upper left")
    figure.suptitle("Peak and RMS of pallet heave, pitch, roll: cargoride against the paper")
    return figure


def _row_current(row: dict[str, Any]) -> float:
    current = float(row.get("current", float("nan")))
    return current if np.isfinite(current) else 0.0


def plot_seed_spread(
    seeds: xr.Dataset, metric: str = "rms_z_p", max_current: float = 2.0
) -> Figure:
    """``metric`` on the random road for every seed, per current and geometry (strip plot)."""
    geometries = [str(g) for g in seeds.geometry.to_numpy()]
    currents = seeds.current.to_numpy()
    figure = _figure(7.0, 4.2)
    ax = figure.subplots()
    width = 0.8 / max(1, len(geometries))
    markers = ("o", "s", "^")
    for g, geometry in enumerate(geometries):
        for c, current in enumerate(currents):
            values = seeds[metric].sel(geometry=geometry, current=current).to_numpy()
            x = c + (g - (len(geometries) - 1) / 2) * width + np.linspace(-0.1, 0.1, values.size)
            ax.plot(x, values, markers[g % 3], color=current_colour(float(current), max_current),
                    markersize=5, alpha=0.8,
                    label=f"{geometry}" if c == 0 else None)  # fmt: skip
    ax.set_xticks(range(len(currents)), [f"{c:g} A" for c in currents])
    ax.set_xlabel("damper current")
    units = seeds[metric].attrs.get("units", "")
    ax.set_ylabel(f"{seeds[metric].attrs.get('long_name', metric)} [{units}]")
    ax.grid(True, alpha=0.3)
    ax.legend(
        title="geometry (marker)", fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0)
    )
    name = seeds[metric].attrs.get("long_name") or METRIC_WORDS.get(metric, metric)
    ax.set_title(f"ISO 8608 random road, {seeds.seed.size} seeds: spread of the {name}")
    return figure


def plot_sized(
    paper: xr.Dataset,
    sized: xr.Dataset,
    published: Sequence[dict[str, Any]],
    geometry: str,
    scale: float,
) -> Figure:
    """Table 4 with the paper's damper and with the sized one, against the current: RMS
    pallet heave (with the paper's values) and the worst cargo item's RMS g, one column per road.

    ``paper`` and ``sized`` are Table 4 Datasets (road x current x geometry); ``published`` the
    paper's Table 4 rows (:func:`cargoride.studies.paper_values.paper_values`).
    """
    roads = [str(r) for r in paper.road.to_numpy()]
    figure = _figure(4.0 * len(roads), 6.4)
    axes = figure.subplots(2, len(roads), squeeze=False)
    quantities = (("rms_z_p", "RMS pallet heave [m]"), ("rms_g_z", "worst item's RMS g [g]"))
    for (q, (name, label)), (c, road) in itertools.product(enumerate(quantities),
                                                           enumerate(roads)):  # fmt: skip
        ax = axes[q, c]
        for data, style, what in ((paper, "o-", "paper's damper"),
                                  (sized, "s--", f"damper x {scale:.3g}")):  # fmt: skip
            values = data[name].sel(road=road, geometry=geometry)
            if "cargo_item" in values.dims:
                values = values.max("cargo_item")
            ax.plot(values.current, values, style, color="0.2" if style == "o-" else "tab:blue",
                    label=f"cargoride, {what}")  # fmt: skip
        rows = [r for r in published if str(r["table"]) == "4" and r["road"] == road
                and r["metric"] == name]  # fmt: skip
        if rows:
            ax.plot([r["current"] for r in rows], [r["value"] for r in rows], "x", color="tab:red",
                    markersize=8, label="the paper (Table 4)")  # fmt: skip
        ax.set_xlabel("damper current [A]")
        ax.set_ylabel(label)
        ax.set_title(f"{road} road")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small")
    figure.suptitle(f"Table 4 with the paper's damper and with a damper sized for the pallet "
                    f"(force x {scale:.3g}), layout A, geometry {geometry}")  # fmt: skip
    return figure


__all__ = [
    "plot_comparison",
    "plot_current_histories",
    "plot_layout_histories",
    "plot_seed_spread",
    "plot_sized",
    "plot_transmissibility",
]
