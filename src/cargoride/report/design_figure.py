"""The design model's hysteresis loops, in the layout of the seed paper's Fig. 2."""

from __future__ import annotations

import xarray as xr
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cargoride.errors import InputError
from cargoride.report.colours import current_colour

_NEEDED = ("displacement", "velocity", "force")


def plot_design_loops(dataset: xr.Dataset, max_current: float = 2.0) -> Figure:
    """Force against displacement, velocity and time, one line per current (paper Fig. 2).

    Parameters
    ----------
    dataset : the result of :func:`cargoride.damper.sizing.design_test`: ``displacement`` [m]
        and ``velocity`` [m/s] over ``time`` [s], ``force`` [N] over ``current`` [A] and time.
    max_current : the current at the light end of the colour scale. [A]

    Returns
    -------
    A figure with three axes (on the Agg canvas, so it renders without a screen).
    """
    missing = [name for name in _NEEDED if name not in dataset]
    if missing or "current" not in dataset.coords:
        raise InputError(
            "dataset", f"missing {', '.join(missing) or 'current'}", "a design_test() result"
        )
    figure = Figure(figsize=(13.0, 4.2), layout="constrained")
    FigureCanvasAgg(figure)
    by_displacement, by_velocity, by_time = figure.subplots(1, 3)
    displacement_mm = 1e3 * dataset["displacement"].to_numpy()
    velocity_mm_s = 1e3 * dataset["velocity"].to_numpy()
    time_s = dataset["time"].to_numpy()
    for current in dataset["current"].to_numpy():
        force_kn = 1e-3 * dataset["force"].sel(current=current).to_numpy()
        style = {"color": current_colour(float(current), max_current), "label": f"{current:g} A"}
        by_displacement.plot(displacement_mm, force_kn, **style)
        by_velocity.plot(velocity_mm_s, force_kn, **style)
        by_time.plot(time_s, force_kn, **style)
    labels = (
        (by_displacement, "displacement [mm]", "(a) force-displacement"),
        (by_velocity, "velocity [mm/s]", "(b) force-velocity"),
        (by_time, "time [s]", "(c) force-time"),
    )
    for axes, xlabel, title in labels:
        axes.set_xlabel(xlabel)
        axes.set_ylabel("damper force [kN]")
        axes.set_title(title)
        axes.grid(True, alpha=0.3)
        axes.axhline(0.0, color="0.5", linewidth=0.6)
        axes.legend(title="current", fontsize="small", loc="upper center",
                    bbox_to_anchor=(0.5, -0.18), ncols=dataset["current"].size)  # fmt: skip
    frequency = dataset.attrs.get("frequency")
    amplitude = dataset.attrs.get("amplitude")
    if frequency is not None and amplitude is not None:
        figure.suptitle(
            f"MR damper design model (eqs. 1-13): {frequency:g} Hz, +-{1e3 * amplitude:g} mm"
        )
    return figure
