"""Pack an assembled model, a compiled road and the damper commands for the compiled kernel."""

from __future__ import annotations

import functools

import numpy as np

from cargoride.control import DESIRED_FORCE_LAWS, ControlLaw
from cargoride.damper.spencer import PACK_SIZE, pack
from cargoride.road import BUMP, SINE, WHEEL_TRACKS, CompiledRoad
from cargoride.solver import kernel as k
from cargoride.solver.kernel import N_STATE, U0
from cargoride.vehicle.assembly import COORDINATES, PALLET
from cargoride.vehicle.parameters import CORNERS
from cargoride.vehicle.quarter_car import AssembledModel

STATE_NAMES = (
    [f"q:{c}" for c in COORDINATES]
    + [f"v:{c}" for c in COORDINATES]
    + [f"damper_{kind}:{corner}" for kind in ("y", "z", "current") for corner in CORNERS]
)


def linear_matrix(model: AssembledModel) -> np.ndarray:
    """``M^-1 [-K, -C, B_k, B_c]`` (10 x 28)."""
    minv = np.linalg.inv(model.M)
    return np.ascontiguousarray(minv @ np.hstack([-model.K, -model.C, model.B_k, model.B_c]))


def pack_system(
    model: AssembledModel,
    road: CompiledRoad,
    command: np.ndarray,
    model_blocks: dict[int, np.ndarray] | None = None,
    control: ControlLaw | None = None,
) -> np.ndarray:
    """The flat ``system`` vector every compiled function takes (layout: ``kernel.S_*``).

    ``command`` holds the commanded current of each damper, corner order (with a control law,
    the initial one). [A]
    ``model_blocks`` is :func:`pack_model` of ``model``, to reuse across many cases of one
    model (a batch); computed here if not given.

    Parameters
    ----------
    model : the assembled vehicle model (or a lumped car's, :mod:`cargoride.vehicle.quarter_car`).
    road : the compiled road (its table and header).
    command : the commanded input of each damper, corner order. [A or V]
    model_blocks : :func:`pack_model` of ``model``, reused; ``None`` computes it.
    control : the dampers' control law (:class:`cargoride.control.ControlLaw`); ``None``: the
        constant ``command``.

    Returns
    -------
    numpy.ndarray
        The flat system vector: header, then the blocks at the offsets the header gives.
    """
    control = control or ControlLaw()
    blocks = dict(model_blocks if model_blocks is not None else pack_model(model))
    blocks[k.S_COMMAND] = np.asarray(command, dtype=float)
    blocks[k.S_TABLE] = np.asarray(road.table, dtype=float)
    blocks[k.S_CONTROL] = control_block(model, control)
    header = _road_header(road)
    header[k.S_PERIOD] = 1.0 / control.rate if control.switching else 0.0
    parts = [header]
    offset = k.S_HEADER
    for slot, block in blocks.items():
        header[slot] = offset
        parts.append(np.ascontiguousarray(block, dtype=float).ravel())
        offset += block.size
    return np.concatenate(parts)


def pack_model(model: AssembledModel) -> dict[int, np.ndarray]:
    """The blocks of the system vector that depend on the model only, by header slot.

    Parameters
    ----------
    model : the assembled vehicle model.

    Returns
    -------
    dict of int to numpy.ndarray
        The linear matrices, damper rows, packed dampers and tyre data, by ``kernel.S_*``
        slot.
    """
    minv = np.linalg.inv(model.M)
    return {
        k.S_LIN: np.hstack([linear_matrix(model), minv @ model.damper_rows.T]).T,
        k.S_JD: model.damper_rows.copy(),
        k.S_DAMPERS: pack(list(model.dampers)),
        k.S_TYRES: np.r_[model.static_tyre_load(), model.tyre_stiffness],
    }


def control_block(model: AssembledModel, control: ControlLaw) -> np.ndarray:
    """The control law of each damper packed with its sensors, ``(4, kernel.N_CONTROL)``
    flattened, then the schedule (:meth:`ControlLaw.pack_schedule`). A damper's row: the law's
    parameters (:meth:`ControlLaw.pack`), the rows mapping q to the vertical displacement of
    the damper's mount on the pallet and on the chassis, the sensors and the actuator
    (:meth:`ControlLaw.pack_controller`), the LQR's gains (:func:`lqr_gains`)."""
    pallet = model.damper_rows.copy()
    pallet[:, :PALLET] = 0.0  # a damper row is pallet point minus chassis point
    chassis = pallet - model.damper_rows
    max_inputs = np.array([d.max_input for d in model.dampers])
    controller = control.pack_controller(len(max_inputs))
    gains = np.zeros((len(max_inputs), 2 * k.N_DOF))
    if control.law in DESIRED_FORCE_LAWS:
        gains = lqr_gains(model, control)
    rows = np.hstack([control.pack(max_inputs), pallet, chassis, controller, gains])
    return np.r_[rows.ravel(), control.pack_schedule()]


def lqr_gains(model: AssembledModel, control: ControlLaw) -> np.ndarray:
    """Full-state feedback ``f_c = -K [q, v]`` of the four damper forces (tension positive).

    The linear model ``x' = A x + B f`` (``A = [[0, I], [-M^-1 K, -M^-1 C]]``, ``B = [[0],
    [-M^-1 J_d^T]]``, the road left out) and the cost ``integral x^T Q x + f^T R f dt`` with
    Bryson's rule: ``1 / lqr_displacement^2`` on the pallet's heave, pitch and roll,
    ``1 / lqr_velocity^2`` on their rates, ``R = I / f_ref^2`` (Dyke, Spencer, Sain, Carlson
    1996 design the primary controller of clipped-optimal control the same way, as an LQR).

    The Riccati solve (about 20 ms) is kept for the last 64 models and weights: a batch or a
    study of one truck solves it once.

    Parameters
    ----------
    model : the assembled vehicle model.
    control : the law (its ``lqr_displacement``, ``lqr_velocity`` and ``f_ref``).

    Returns
    -------
    numpy.ndarray
        ``K``, (4, 20), read-only: one row per damper over ``[q, v]``. [N/m, N s/m]
    """
    matrices = (model.M, model.K, model.C, model.damper_rows)
    return _lqr_gains(
        *(np.ascontiguousarray(m, dtype=float).tobytes() for m in matrices),
        float(control.lqr_displacement),
        float(control.lqr_velocity),
        float(control.f_ref),
    )


@functools.lru_cache(maxsize=64)
def _lqr_gains(
    m_bytes: bytes,
    k_bytes: bytes,
    c_bytes: bytes,
    rows_bytes: bytes,
    displacement: float,
    velocity: float,
    f_ref: float,
) -> np.ndarray:
    """:func:`lqr_gains` of the model's ``M``, ``K``, ``C`` and damper rows (their bytes, the
    cache's key) and the law's Bryson weights."""
    square = (k.N_DOF, k.N_DOF)
    m_full = np.frombuffer(m_bytes).reshape(square)
    k_full = np.frombuffer(k_bytes).reshape(square)
    c_full = np.frombuffer(c_bytes).reshape(square)
    damper_rows = np.frombuffer(rows_bytes).reshape(k.N_DAMPER, k.N_DOF)
    # Only the coordinates that something acts on: a lumped car's idle coordinates (free,
    # massive, unforced: uncontrollable double integrators) would leave the Riccati equation
    # without a stabilising solution; their gains are zero.
    coupled = (k_full != 0) | (c_full != 0)
    np.fill_diagonal(coupled, False)
    active = np.flatnonzero(
        coupled.any(axis=0) | coupled.any(axis=1) | (damper_rows != 0).any(axis=0)
    )
    n = active.size
    minv = np.linalg.inv(m_full)[np.ix_(active, active)]
    stiffness, damping = k_full[np.ix_(active, active)], c_full[np.ix_(active, active)]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ stiffness, -minv @ damping]])
    b = np.vstack([np.zeros((n, k.N_DAMPER)), -minv @ damper_rows[:, active].T])
    q = np.zeros(2 * n)
    for c in range(PALLET, PALLET + 3):  # heave, pitch, roll
        if c in active:
            i = int(np.flatnonzero(active == c)[0])
            q[i] = displacement**-2.0
            q[n + i] = velocity**-2.0
    r = np.eye(k.N_DAMPER) / f_ref**2
    gains = np.zeros((k.N_DAMPER, 2 * k.N_DOF))
    reduced = lqr_gain(a, b, np.diag(q), r)
    gains[:, active] = reduced[:, :n]
    gains[:, k.N_DOF + active] = reduced[:, n:]
    gains.flags.writeable = False
    return gains


def lqr_gain(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """The LQR gain ``K = R^-1 B^T P`` of ``x' = A x + B u``, ``u = -K x``, cost ``x^T Q x +
    u^T R u``; ``P`` from the continuous algebraic Riccati equation.

    scipy's ``solve_continuous_are`` is the solver python-control's ``lqr`` itself uses
    without slycot; calling it directly keeps one dependency fewer for one gain.

    Parameters
    ----------
    a, b : the state and input matrices.
    q, r : the state and input weights (``q`` symmetric >= 0, ``r`` symmetric > 0).

    Returns
    -------
    numpy.ndarray
        ``K``, one row per input.
    """
    from scipy.linalg import solve_continuous_are

    if not np.any(q):  # no weight on the state: no feedback (P = 0 for a stable A)
        return np.zeros((b.shape[1], a.shape[0]))
    p = solve_continuous_are(a, b, q, r)
    return np.asarray(np.linalg.solve(r, b.T @ p))


def _road_header(road: CompiledRoad) -> np.ndarray:
    header = np.zeros(k.S_HEADER)
    header[k.S_ROAD_KIND] = road.kind
    header[k.S_SPEED] = road.speed
    header[k.S_START] = road.start
    header[k.S_OFFSETS : k.S_OFFSETS + 4] = road.offsets
    header[k.S_TRACKS : k.S_TRACKS + 4] = WHEEL_TRACKS
    header[k.S_ROAD_PARAMS : k.S_ROAD_PARAMS + len(road.params)] = road.params
    if road.kind not in (SINE, BUMP):  # the kernel's spline branch multiplies by it
        header[k.S_ROAD_PARAMS + 2] = 1.0 / road.params[1]
    header[k.S_N_SEGMENTS] = road.table.shape[1]
    return header


def pack_road(road: CompiledRoad) -> np.ndarray:
    """A system vector holding only ``road`` (enough for the road functions of the kernel)."""
    header = _road_header(road)
    header[k.S_TABLE] = k.S_HEADER
    return np.concatenate([header, np.ascontiguousarray(road.table, dtype=float).ravel()])


def road_heights(road: CompiledRoad, time: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Heights [m] and height rates [m/s] under fl, fr, rl, rr at ``time`` [s]: (n, 4) each,
    as the compiled kernel sees ``road``."""
    t = np.ascontiguousarray(np.atleast_1d(time), dtype=float)
    h = np.empty((t.size, 4))
    hd = np.empty((t.size, 4))
    k.road_history(t, pack_road(road), h, hd)
    return h, hd


def unpack_system(system: np.ndarray) -> dict[str, np.ndarray | float]:
    """The blocks of a packed system vector as named arrays (for the numpy reference)."""
    n_seg = int(system[k.S_N_SEGMENTS])
    shapes = {
        k.S_LIN: ("lin", (k.N_LIN + k.N_DAMPER, k.N_DOF), True),
        k.S_JD: ("jd", (k.N_DAMPER, k.N_DOF), False),
        k.S_DAMPERS: ("dampers", (k.N_DAMPER, PACK_SIZE), False),
        k.S_COMMAND: ("command", (k.N_DAMPER,), False),
        k.S_TABLE: ("table", (2, n_seg, 4), False),
        k.S_TYRES: ("tyres", (5,), False),
        k.S_CONTROL: ("control", (k.N_DAMPER, k.N_CONTROL), False),
    }
    out: dict[str, np.ndarray | float] = {}
    for slot, (name, shape, transposed) in shapes.items():
        start = int(system[slot])
        block = system[start : start + int(np.prod(shape))].reshape(shape)
        out[name] = block.T if transposed else block
    out["kind"] = float(system[k.S_ROAD_KIND])
    out["speed"] = float(system[k.S_SPEED])
    out["start"] = float(system[k.S_START])
    out["offsets"] = system[k.S_OFFSETS : k.S_OFFSETS + 4]
    out["tracks"] = system[k.S_TRACKS : k.S_TRACKS + 4].astype(int)
    out["params"] = system[k.S_ROAD_PARAMS : k.S_ROAD_PARAMS + 3]
    return out


def initial_state(command: np.ndarray) -> np.ndarray:
    """Static equilibrium at rest, dampers' internal states zero, currents at their commands.

    Parameters
    ----------
    command : the commanded input of each damper, corner order. [A or V]

    Returns
    -------
    numpy.ndarray
        The initial state vector. [SI]
    """
    x0 = np.zeros(N_STATE)
    x0[U0 : U0 + 4] = command
    return x0


def default_atol(scale: float = 1.0) -> np.ndarray:
    """Absolute tolerance of each state (scaled by ``scale``): [m, rad], rates, y, z, current.

    Parameters
    ----------
    scale : factor on every default tolerance. [-]

    Returns
    -------
    numpy.ndarray
        One absolute tolerance per state. [SI]
    """
    atol = np.empty(N_STATE)
    atol[0:10] = 1e-9
    atol[10:20] = 1e-8
    atol[20:28] = 1e-9
    atol[28:32] = 1e-9
    return atol * scale
