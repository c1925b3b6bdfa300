"""Pack an assembled model, a compiled road and the damper commands for the compiled kernel."""

from __future__ import annotations

import numpy as np

from cargoride.damper.spencer import pack
from cargoride.road import WHEEL_TRACKS, CompiledRoad
from cargoride.solver.kernel import N_STATE, U0
from cargoride.vehicle.assembly import VehicleModel

STATE_NAMES = (
    [f"q:{c}" for c in ("z_fl", "z_fr", "z_rl", "z_rr", "z_c", "theta_c", "phi_c", "z_p",
                        "theta_p", "phi_p")]
    + [f"v:{c}" for c in ("z_fl", "z_fr", "z_rl", "z_rr", "z_c", "theta_c", "phi_c", "z_p",
                          "theta_p", "phi_p")]
    + [f"damper_y:{c}" for c in ("fl", "fr", "rl", "rr")]
    + [f"damper_z:{c}" for c in ("fl", "fr", "rl", "rr")]
    + [f"damper_current:{c}" for c in ("fl", "fr", "rl", "rr")]
)  # fmt: skip


def linear_matrix(model: VehicleModel) -> np.ndarray:
    """``M^-1 [-K, -C, B_k, B_c]`` (10 x 28)."""
    minv = np.linalg.inv(model.M)
    return np.ascontiguousarray(minv @ np.hstack([-model.K, -model.C, model.B_k, model.B_c]))


def pack_system(model: VehicleModel, road: CompiledRoad, command: np.ndarray) -> tuple:
    """The ``system`` tuple every compiled function takes (see :mod:`cargoride.solver.kernel`).

    ``command`` holds the commanded current of each damper, corner order. [A]
    """
    minv = np.linalg.inv(model.M)
    return (
        np.ascontiguousarray(linear_matrix(model).T),
        np.ascontiguousarray(model.damper_rows),
        np.ascontiguousarray((minv @ model.damper_rows.T).T),
        pack(list(model.dampers)),
        np.ascontiguousarray(command, dtype=float),
        np.int64(road.kind),
        np.ascontiguousarray(road.params, dtype=float),
        np.ascontiguousarray(road.table, dtype=float),
        float(road.speed),
        float(road.start),
        np.ascontiguousarray(road.offsets, dtype=float),
        WHEEL_TRACKS,
    )


def initial_state(command: np.ndarray) -> np.ndarray:
    """Static equilibrium at rest, dampers' internal states zero, currents at their commands."""
    x0 = np.zeros(N_STATE)
    x0[U0 : U0 + 4] = command
    return x0


def default_atol(scale: float = 1.0) -> np.ndarray:
    """Absolute tolerance of each state (scaled by ``scale``): [m, rad], rates, y, z, current."""
    atol = np.empty(N_STATE)
    atol[0:10] = 1e-9
    atol[10:20] = 1e-8
    atol[20:28] = 1e-9
    atol[28:32] = 1e-9
    return atol * scale
