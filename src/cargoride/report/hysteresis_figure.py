"""Measured against model hysteresis loops of damper test records, one column per current."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cargoride.damper.records import TestRecord
from cargoride.errors import InputError
from cargoride.report.colours import current_colour
from cargoride.report.text import plain

_LINESTYLES = ("-", "--", ":", "-.")


def plot_hysteresis(
    records: Sequence[TestRecord],
    model_forces: Sequence[np.ndarray] | None = None,
    max_current: float = 2.0,
    cycles: float = 1.0,
    title: str | None = None,
) -> Figure:
    """Force against displacement (top) and velocity (bottom), one column per current.

    Measured samples are dots, the model a line of the same colour (the current's, from
    :func:`cargoride.report.colours.current_colour`); frequencies differ by line style. Only
    the last ``cycles`` periods of each record are drawn.

    Parameters
    ----------
    records : test records (SI units inside; drawn in mm, mm/s and kN).
    model_forces : model force of each record, same length as the record [N]; e.g. from
        :func:`cargoride.damper.identify.simulate_record`. None draws the measurements only.
    max_current : current at the light end of the colour scale. [A]
    cycles : periods drawn from the end of each record. [-]
    title : figure title.

    Returns
    -------
    A figure on the Agg canvas (renders without a screen).
    """
    if not records:
        raise InputError("records", 0, "at least one record to plot")
    if model_forces is not None and len(model_forces) != len(records):
        raise InputError("model_forces", len(model_forces), f"one per record ({len(records)})")
    currents = sorted({round(r.current, 6) for r in records})
    frequencies = sorted({round(r.frequency, 6) for r in records})
    figure = Figure(figsize=(3.2 * len(currents) + 0.6, 6.4), layout="constrained")
    FigureCanvasAgg(figure)
    axes = np.atleast_2d(figure.subplots(2, len(currents), sharey="col", squeeze=False))
    for k, record in enumerate(records):
        column = currents.index(round(record.current, 6))
        style = _LINESTYLES[frequencies.index(round(record.frequency, 6)) % len(_LINESTYLES)]
        colour = current_colour(min(record.current, max_current), max_current)
        keep = record.last_cycles(cycles)
        x = 1e3 * record.displacement[keep]
        v = 1e3 * record.v[keep]
        f = 1e-3 * record.force[keep]
        label = f"{record.frequency:g} Hz"
        for row, abscissa in enumerate((x, v)):
            ax = axes[row, column]
            ax.plot(abscissa, f, ".", color=colour, markersize=2.0, alpha=0.35)
            if model_forces is not None:
                model = 1e-3 * np.asarray(model_forces[k])[keep]
                ax.plot(abscissa, model, style, color=colour, linewidth=1.2, label=label)
            else:
                ax.plot([], [], ".", color=colour, label=label)
    for column, current in enumerate(currents):
        axes[0, column].set_title(f"{current:g} A")
        axes[0, column].set_xlabel("displacement [mm]")
        axes[1, column].set_xlabel("velocity [mm/s]")
        for row in range(2):
            axes[row, column].grid(True, alpha=0.3)
            axes[row, column].axhline(0.0, color="0.6", linewidth=0.6)
        axes[1, column].legend(fontsize="small", loc="upper left")
    for row in range(2):
        axes[row, 0].set_ylabel("force [kN]")
    kind = "measured (dots) and model (lines)" if model_forces is not None else "measured"
    figure.suptitle(plain(title or f"Damper hysteresis loops, {kind}"))
    return figure
