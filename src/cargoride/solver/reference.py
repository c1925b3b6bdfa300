"""The readable reference: the same model as a numpy right-hand side, and scipy's solvers.

:func:`numpy_rhs` is written independently of the compiled kernel, straight from the model's
equations of docs/model.md (element rows, Spencer's equations, the road functions), so that the
two check each other. Both can be handed to ``scipy.integrate.solve_ivp`` by :func:`solve_scipy`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.integrate

from cargoride.damper.spencer import CURRENT_PARAMETERS, HEADER, LAW_ROW
from cargoride.solver.kernel import N_STATE, new_work, rhs
from cargoride.solver.system import unpack_system

SCIPY_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")


def _law(p: np.ndarray, index: int, u: float) -> float:
    row = p[HEADER + index * LAW_ROW : HEADER + (index + 1) * LAW_ROW]
    if row[0] == 0:
        return float(np.polynomial.polynomial.polyval(u, row[1:]))
    if row[0] == 2:  # clamped: max(0, polynomial)
        return max(float(np.polynomial.polynomial.polyval(u, row[1:])), 0.0)
    return float(row[1] + row[2] * (1.0 - np.exp(-row[3] * u)))


def _spencer(p: np.ndarray, x: float, x_dot: float, y: float, z: float, u: float):
    """The Spencer damper (docs/model.md), written out again, not compiled."""
    params = {name: _law(p, i, u) for i, name in enumerate(CURRENT_PARAMETERS)}
    n, k1, x0 = p[1], p[2], p[3]
    if p[0] == 1:
        return params["c0"] * x_dot + k1 * (x - x0), x_dot, 0.0
    alpha, c0, c1, k0 = params["alpha"], params["c0"], params["c1"], params["k0"]
    y_dot = (alpha * z + c0 * x_dot + k0 * (x - y)) / (c0 + c1)
    v = x_dot - y_dot
    z_dot = (
        -params["gamma"] * abs(v) * z * abs(z) ** (n - 1)
        - params["beta"] * v * abs(z) ** n
        + params["A"] * v
    )
    return c1 * y_dot + k1 * (x - x0), y_dot, z_dot


def _road(t: float, m: dict) -> tuple[np.ndarray, np.ndarray]:
    """Road heights (docs/model.md, "Roads"): heights and rates under fl, fr, rl, rr."""
    params, speed = m["params"], m["speed"]
    s = m["start"] + speed * t + m["offsets"]
    if m["kind"] == 0:
        w = 2 * np.pi / params[1]
        return params[0] * np.sin(w * s + params[2]), params[0] * w * np.cos(
            w * s + params[2]
        ) * speed
    if m["kind"] == 1:
        inside = (s > params[2]) & (s < params[2] + params[1])
        w = np.pi / params[1]
        h = np.where(inside, params[0] * np.sin(w * (s - params[2])), 0.0)
        return h, np.where(inside, params[0] * w * np.cos(w * (s - params[2])), 0.0) * speed
    table = m["table"]
    seg = np.clip(np.floor((s - params[0]) / params[1]).astype(int), 0, table.shape[1] - 1)
    d = s - (params[0] + seg * params[1])
    c = table[m["tracks"], seg]
    h = ((c[:, 0] * d + c[:, 1]) * d + c[:, 2]) * d + c[:, 3]
    slope = (3 * c[:, 0] * d + 2 * c[:, 1]) * d + c[:, 2]
    return h, slope * speed


def numpy_rhs(t: float, x: np.ndarray, model: dict) -> np.ndarray:
    """dx/dt of the full model with numpy; ``model`` is ``unpack_system(system)``."""
    dampers, command = model["dampers"], model["command"]
    q, v = x[:10], x[10:20]
    y, z, u = x[20:24], x[24:28], x[28:32]
    h, hd = _road(t, model)
    stroke, rate = model["jd"] @ q, model["jd"] @ v
    force = np.empty(4)
    y_dot = np.empty(4)
    z_dot = np.empty(4)
    for k in range(4):
        u_eff = min(max(u[k], 0.0), dampers[k, 5])
        force[k], y_dot[k], z_dot[k] = _spencer(dampers[k], stroke[k], rate[k], y[k], z[k], u_eff)
    eta = dampers[:, 4]
    u_dot = np.where(eta > 0, -eta * (u - command), 0.0)
    lin, minv_jdt = model["lin"][:, :28], model["lin"][:, 28:]
    acc = lin @ np.concatenate([q, v, h, hd]) - minv_jdt @ force
    return np.concatenate([v, acc, y_dot, z_dot, u_dot])


def compiled_rhs(system: np.ndarray) -> Callable[[float, np.ndarray], np.ndarray]:
    """The compiled right-hand side wrapped as ``f(t, x) -> dx/dt`` for scipy."""
    work = new_work(system)

    def f(t: float, x: np.ndarray) -> np.ndarray:
        dx = np.empty(N_STATE)
        rhs(t, np.ascontiguousarray(x), dx, system, work)
        return dx

    return f


def solve_scipy(
    system: np.ndarray,
    x0: np.ndarray,
    t_out: np.ndarray,
    t_end: float,
    method: str = "Radau",
    rtol: float = 1e-6,
    atol: np.ndarray | float = 1e-9,
    max_step: float = np.inf,
    breakpoints: np.ndarray | None = None,
    rhs_kind: str = "compiled",
    abort: np.ndarray | None = None,
) -> scipy.integrate._ivp.ivp.OdeResult:
    """Integrate with ``scipy.integrate.solve_ivp``, piecewise between the road's breakpoints.

    ``rhs_kind`` is ``"compiled"`` (the numba kernel) or ``"numpy"`` (:func:`numpy_rhs`).
    Returns an object with ``t``, ``y`` (n_state, n_out), ``nfev``, ``status``, ``message``.

    Parameters
    ----------
    system : the packed system vector (:func:`~cargoride.solver.system.pack_system`).
    x0 : the initial state. [SI]
    t_out : the output times, ascending, within ``0 .. t_end``. [s]
    t_end : end time of the integration. [s]
    method : the ``solve_ivp`` method (``"Radau"``, ``"BDF"``, ``"LSODA"``, ``"RK45"`` ...).
    rtol : relative tolerance. [-]
    atol : absolute tolerance, one value or one per state. [SI]
    max_step : largest step. [s]
    breakpoints : times of the road's kinks, where the integration restarts; ``None`` for
        none. [s]
    rhs_kind : the right-hand side: ``"compiled"`` (the numba kernel) or ``"numpy"``.
    abort : the abort flag (:data:`cargoride.solver.interrupt.ABORT`), or None: once non-zero,
        the integration stops after its current step, as the compiled one does (a terminal
        ``solve_ivp`` event that changes sign when the flag is set).

    Returns
    -------
    scipy.integrate._ivp.ivp.OdeResult
        ``t`` and ``y`` up to the last output time reached; ``status`` and ``message`` of the
        first failing piece, if any; ``interrupted`` (the flag stopped it) and ``t_stop``, the
        time reached [s].
    """
    f: Callable[[float, np.ndarray], np.ndarray]
    if rhs_kind == "numpy":
        model = unpack_system(system)

        def f(t: float, x: np.ndarray) -> np.ndarray:
            return numpy_rhs(t, x, model)
    else:
        f = compiled_rhs(system)
    inside = {float(b) for b in (breakpoints if breakpoints is not None else []) if 0 < b < t_end}
    edges = [0.0, *sorted(inside), t_end]  # ascending, each once: no empty piece
    x = np.asarray(x0, dtype=float)
    pieces = []
    nfev = 0
    status, message = 0, "The solver successfully reached the end of the integration interval."
    events = [] if abort is None else [_abort_event(abort)]
    interrupted, t_stop = False, 0.0
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        mask = (t_out >= a) & ((t_out < b) if b < t_end else (t_out <= b))
        t_eval = t_out[mask]
        if not t_eval.size or t_eval[-1] < b:
            t_eval = np.append(t_eval, b)
        sol = scipy.integrate.solve_ivp(
            f, (a, b), x, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
            max_step=max_step, events=events,
        )  # fmt: skip
        nfev += sol.nfev
        pieces.append(sol.y[:, : int(mask.sum())])
        t_stop = float(sol.t[-1]) if sol.t.size else a
        if abort is not None and abort[0]:
            interrupted, t_stop = True, float(sol.t_events[0][0]) if sol.status == 1 else t_stop
            break
        if sol.status != 0:
            status, message = sol.status, sol.message
            break
        x = sol.y[:, -1]
    y = np.hstack(pieces)
    return scipy.integrate._ivp.ivp.OdeResult(
        t=t_out[: y.shape[1]], y=y, nfev=nfev, status=status, message=message,
        interrupted=interrupted, t_stop=t_stop,
    )  # fmt: skip


def _abort_event(abort: np.ndarray) -> Callable[[float, np.ndarray], float]:
    """A terminal ``solve_ivp`` event: 1 while ``abort`` is 0, then 0 (a sign change that
    ``solve_ivp`` finds at the step's start: the root finder meets a zero there)."""

    def event(t: float, x: np.ndarray) -> float:
        return 0.0 if abort[0] else 1.0

    event.terminal = True  # type: ignore[attr-defined]
    return event
