"""Layout of a metrics vector of the compiled metrics pass
(:func:`cargoride.solver.kernel.accumulate_metrics`), one row per case: a fixed block, then for
each cargo item a pair (peak, sum of squares) per axis x, y, z of its acceleration
(:data:`ITEM_SLOTS` slots: the pair of axis a at ``2 a``). Plain numpy, so that the metrics registry
(:mod:`cargoride.metrics`) can name the slots without loading the compiler."""

from __future__ import annotations

import numpy as np

PALLET_COORDINATES = (7, 8, 9)  # z_p, theta_p, phi_p
# Layout of the fixed block of a metrics vector (see accumulate_metrics).
M_PEAK_STROKE = 6  # peak |stroke| over every damper [m]
M_PEAK_FORCE = 7  # peak |force| over every damper [N]
M_DAMPER_STROKE = 8  # peak |stroke| of each damper (4) [m]
M_TYRE_EXTENSION = 12  # largest x_wheel - h of each tyre (4) [m]
M_LIFT_OFF = 16  # first sample at which each tyre's force would be tensile (4; inf: none)
M_CURRENT_SQUARES = 20  # sum of squares of each damper's actual input (4) [A^2 or V^2]
N_METRICS_FIXED = 24
SUM_OF_SQUARES_FIXED = (1, 3, 5)  # slots holding sums of squares in the fixed block (RMS)
MEAN_FIXED = tuple(range(M_CURRENT_SQUARES, M_CURRENT_SQUARES + 4))  # sums to means
ITEM_AXES = 3  # x, y, z: the rows of each item (cargoride.cargo.kinematics.axis_rows)
ITEM_SLOTS = 2 * ITEM_AXES  # (peak, sum of squares) per axis of each item


def new_metrics(n_cases: int, n_items: int) -> np.ndarray:
    """Empty metrics vectors for :func:`accumulate_metrics`, one row per case."""
    metrics = np.zeros((n_cases, N_METRICS_FIXED + ITEM_SLOTS * max(1, n_items)))
    metrics[:, M_TYRE_EXTENSION : M_TYRE_EXTENSION + 4] = -np.inf
    metrics[:, M_LIFT_OFF : M_LIFT_OFF + 4] = np.inf
    return metrics


__all__ = [
    "ITEM_AXES",
    "ITEM_SLOTS",
    "MEAN_FIXED",
    "M_CURRENT_SQUARES",
    "M_DAMPER_STROKE",
    "M_LIFT_OFF",
    "M_PEAK_FORCE",
    "M_PEAK_STROKE",
    "M_TYRE_EXTENSION",
    "N_METRICS_FIXED",
    "PALLET_COORDINATES",
    "SUM_OF_SQUARES_FIXED",
    "new_metrics",
]
