"""The figure of a user-defined sweep: metrics against the first axis, one line per
combination of the other axes; Monte Carlo axes (seeds) are averaged with a min-max band."""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
import xarray as xr
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cargoride.report.colours import current_colour
from cargoride.report.text import plain

DEFAULT_METRICS = ("peak_z_p", "rms_z_p", "rms_theta_p", "rms_phi_p", "transmissibility",
                   "peak_damper_stroke")  # fmt: skip
MAX_LINES = 10
MARKERS = ("o", "s", "^", "D", "v")
HATCHES = ("//", "\\\\", "..", "xx", "--")


def grid_axes(data: xr.Dataset) -> tuple[list[str], list[str]]:
    """The study's grid dimensions split into (ordinary, Monte Carlo) ones."""
    dims = [str(d) for d in data["status"].dims]
    carlo = [d for d in dims if data[d].attrs.get("monte_carlo") == "true"]
    return [d for d in dims if d not in carlo], carlo


def _geometric(values: np.ndarray) -> bool:
    """True for three or more positive values in a geometric progression spanning at least a
    decade (a ``logspace`` axis), drawn on a logarithmic axis."""
    v = np.asarray(values, dtype=float)
    if v.size < 3 or not (v > 0).all() or v.max() < 10.0 * v.min():
        return False
    ratios = v[1:] / v[:-1]
    return bool(np.allclose(ratios, ratios[0], rtol=1e-6))


def plot_sweep(data: xr.Dataset, metrics: Sequence[str] = DEFAULT_METRICS) -> Figure:
    """Each metric against the sweep's first ordinary axis (or its first axis).

    Parameters
    ----------
    data : a study Dataset (:func:`cargoride.studies.runner.run_study`).
    metrics : metric variables to draw, one panel each (missing ones are skipped).

    Returns
    -------
    A figure with one panel per metric (units on the axes from the variables' attributes), the
    legend (one line per combination of the other axes; none without other axes) in the spare
    panel or below; each Monte Carlo band hatched, its edges dotted.
    """
    ordinary, carlo = grid_axes(data)
    x_dim = (ordinary or carlo)[0]
    others = [d for d in ordinary if d != x_dim]
    metrics = [m for m in metrics if m in data]
    figure = Figure(figsize=(11.0, 3.0 * max(1, (len(metrics) + 1) // 2) + 0.6),
                    layout="constrained")  # fmt: skip
    FigureCanvasAgg(figure)
    axes = np.atleast_1d(figure.subplots(max(1, (len(metrics) + 1) // 2), 2, squeeze=False))
    x_values = data[x_dim].to_numpy()
    numeric = np.issubdtype(x_values.dtype, np.number)
    x = x_values if numeric else np.arange(x_values.size)
    logarithmic = numeric and _geometric(x_values)
    combinations = list(itertools.product(*(data[d].to_numpy() for d in others)))[:MAX_LINES]
    for ax, metric in zip(axes.ravel(), metrics, strict=False):
        for k, combination in enumerate(combinations):
            where = dict(zip(others, combination, strict=True))
            series = data[metric].sel(where)
            reduce = [d for d in carlo if d != x_dim]
            mean = series.mean(reduce) if reduce else series
            label = ", ".join(
                f"{d} = {v:g} {data[d].attrs.get('units', '')}".rstrip()
                if isinstance(v, int | float | np.number) else f"{d} = {v}"
                for d, v in where.items()
            ) or metric  # fmt: skip
            colour = (current_colour(float(where["current"])) if "current" in where
                      else f"C{k % 10}")  # fmt: skip
            marker = MARKERS[k % len(MARKERS)]
            ax.plot(
                x, mean.to_numpy(), marker=marker, color=colour, markersize=4, label=plain(label)
            )
            if reduce:
                low, high = series.min(reduce).to_numpy(), series.max(reduce).to_numpy()
                ax.fill_between(x, low, high, facecolor=colour, alpha=0.12,
                                edgecolor=colour, hatch=HATCHES[k % len(HATCHES)])  # fmt: skip
                for edge in (low, high):
                    ax.plot(x, edge, ":", color=colour, linewidth=0.8)
        units = data[metric].attrs.get("units", "")
        ax.set_ylabel(plain(f"{data[metric].attrs.get('long_name', metric)} [{units}]"))
        x_units = data[x_dim].attrs.get("units")
        ax.set_xlabel(plain(f"{x_dim} [{x_units}]" if x_units else x_dim))
        if not numeric:
            ax.set_xticks(x, [plain(v) for v in x_values])
        if logarithmic:  # a logspace axis: its points evenly spaced, as they were chosen
            ax.set_xscale("log")
        ax.grid(True, alpha=0.3)
    handles, labels = axes.ravel()[0].get_legend_handles_labels()
    title = f"mean, band min to max over {', '.join(carlo)}" if carlo else None
    spare = axes.ravel()[len(metrics) :]
    for ax in spare:
        ax.set_axis_off()
    if not others:  # one line per panel, named by the panel's own axis label: no legend
        pass
    elif spare.size:
        spare[0].legend(handles, labels, loc="center", fontsize="medium", title=title)
    else:
        figure.legend(handles, labels, loc="outside lower center", fontsize="medium",
                      ncols=min(3, len(labels)), title=title)  # fmt: skip
    band = f"; mean over {', '.join(carlo)} with min-max band" if carlo else ""
    figure.suptitle(plain(f"{data.attrs.get('study', 'sweep')}: metrics against {x_dim}{band}"))
    return figure


__all__ = ["grid_axes", "plot_sweep"]
