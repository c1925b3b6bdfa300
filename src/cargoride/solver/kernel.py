"""The compiled right-hand side of the 10-DOF truck + pallet model with four Spencer dampers.

State vector (``N_STATE = 32``), in this order::

    q[10]  generalised coordinates (MODEL.md §1)            [m, rad]
    v[10]  their rates                                       [m/s, rad/s]
    y[4]   Spencer internal displacement of each damper      [m]
    z[4]   Bouc-Wen evolutionary variable of each damper     [m]
    u[4]   coil current of each damper                       [A]

The linear part is one matrix ``lin = M^-1 [-K, -C, B_k, B_c]`` acting on ``[q, v, h, h']``
(stored transposed, ``lin_t``); each MR damper adds ``-M^-1 J_d^T F`` (MODEL.md §2), with
``M^-1 J_d^T`` also stored transposed. All functions take the model as one tuple
``system`` (see :func:`cargoride.solver.system.pack_system`) so that they have one signature,
``(t, x, system)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cargoride.damper.spencer import evaluate_laws, spencer_core

N_DOF = 10
N_DAMPER = 4
N_STATE = 2 * N_DOF + 3 * N_DAMPER
Y0, Z0, U0 = 2 * N_DOF, 2 * N_DOF + N_DAMPER, 2 * N_DOF + 2 * N_DAMPER
N_LAWS = 7
CACHE = 12  # work[CACHE + 8 k] = current of damper k, then its 7 evaluated parameters
WORK_SIZE = CACHE + N_DAMPER * (1 + N_LAWS)


@njit(cache=True)
def new_work():
    """Scratch space for :func:`rhs` with an empty parameter cache."""
    work = np.zeros(WORK_SIZE)
    for k in range(N_DAMPER):
        work[CACHE + 8 * k] = np.nan
    return work


@njit(cache=True, inline="always")
def track_height(kind, params, table, track, s):
    """Height [m] and slope dh/ds [-] of one track at distance ``s`` [m]."""
    if kind == 0:  # sine
        w = 2.0 * math.pi / params[1]
        return params[0] * math.sin(w * s + params[2]), params[0] * w * math.cos(w * s + params[2])
    if kind == 1:  # half-sine bump
        if s <= params[2] or s >= params[2] + params[1]:
            return 0.0, 0.0
        w = math.pi / params[1]
        return params[0] * math.sin(w * (s - params[2])), params[0] * w * math.cos(
            w * (s - params[2])
        )
    # cubic spline on a uniform grid
    n_seg = table.shape[1]
    r = (s - params[0]) / params[1]
    i = int(math.floor(r))
    if i < 0:
        i = 0
    elif i > n_seg - 1:
        i = n_seg - 1
    d = s - (params[0] + i * params[1])
    c0 = table[track, i, 0]
    c1 = table[track, i, 1]
    c2 = table[track, i, 2]
    return ((c0 * d + c1) * d + c2) * d + table[track, i, 3], (3.0 * c0 * d + 2.0 * c1) * d + c2


@njit(cache=True, inline="always")
def road_inputs(t, kind, params, table, speed, start, offsets, tracks, out, offset):
    """Write heights [m] then rates [m/s] under fl, fr, rl, rr at ``t`` [s] to out[offset:]."""
    for w in range(4):
        height, slope = track_height(kind, params, table, tracks[w], start + speed * t + offsets[w])
        out[offset + w] = height
        out[offset + 4 + w] = slope * speed


@njit(cache=True, inline="always")
def rhs(t, x, dx, system, work):
    """Write dx/dt of the full model into ``dx``; ``work`` is scratch space of WORK_SIZE."""
    (lin_t, jd, minv_jdt_t, dampers, command, kind, params, table, speed, start, offsets,
     tracks) = system  # fmt: skip
    road_inputs(t, kind, params, table, speed, start, offsets, tracks, work, 0)
    for k in range(N_DAMPER):
        d = 0.0
        dd = 0.0
        for j in range(N_DOF):
            d += jd[k, j] * x[j]
            dd += jd[k, j] * x[N_DOF + j]
        u = x[U0 + k]
        u_eff = min(max(u, 0.0), dampers[k, 5])
        o = CACHE + 8 * k
        if work[o] != u_eff:
            evaluate_laws(dampers[k], u_eff, work, o)
        f, y_dot, z_dot = spencer_core(
            dampers[k, 0], dampers[k, 1], dampers[k, 2], dampers[k, 3], work[o + 1], work[o + 2],
            work[o + 3], work[o + 4], work[o + 5], work[o + 6], work[o + 7], d, dd, x[Y0 + k],
            x[Z0 + k],
        )  # fmt: skip
        work[8 + k] = f
        dx[Y0 + k] = y_dot
        dx[Z0 + k] = z_dot
        eta = dampers[k, 4]
        dx[U0 + k] = -eta * (u - command[k]) if eta > 0.0 else 0.0
    # Column-wise products keep ten independent sums (a row-wise dot product is one long
    # chain of dependent additions, several times slower).
    for i in range(N_DOF):
        dx[i] = x[N_DOF + i]
        dx[N_DOF + i] = 0.0
    for j in range(2 * N_DOF):
        xj = x[j]
        for i in range(N_DOF):
            dx[N_DOF + i] += lin_t[j, i] * xj
    for w in range(8):
        rw = work[w]
        for i in range(N_DOF):
            dx[N_DOF + i] += lin_t[2 * N_DOF + w, i] * rw
    for k in range(N_DAMPER):
        fk = work[8 + k]
        for i in range(N_DOF):
            dx[N_DOF + i] -= minv_jdt_t[k, i] * fk


@njit(cache=True)
def outputs(t_out, x_out, system, acc, force, stroke, velocity, h_out, hd_out):
    """Derived channels at every output sample: accelerations, damper force, stroke, velocity.

    Fills ``acc`` (n, 10) [m/s^2, rad/s^2], ``force`` (n, 4) [N] (tension positive),
    ``stroke`` (n, 4) [m] (extension positive), ``velocity`` (n, 4) [m/s] and the road
    ``h_out``, ``hd_out`` (n, 4).
    """
    (lin_t, jd, minv_jdt_t, dampers, command, kind, params, table, speed, start, offsets,
     tracks) = system  # fmt: skip
    dx = np.empty(N_STATE)
    work = new_work()
    road = np.empty(8)
    for n in range(t_out.shape[0]):
        x = x_out[n]
        rhs(t_out[n], x, dx, system, work)
        road_inputs(t_out[n], kind, params, table, speed, start, offsets, tracks, road, 0)
        for i in range(N_DOF):
            acc[n, i] = dx[N_DOF + i]
        for w in range(4):
            h_out[n, w] = road[w]
            hd_out[n, w] = road[4 + w]
        for k in range(N_DAMPER):
            d = 0.0
            dd = 0.0
            for j in range(N_DOF):
                d += jd[k, j] * x[j]
                dd += jd[k, j] * x[N_DOF + j]
            force[n, k] = work[8 + k]
            stroke[n, k] = d
            velocity[n, k] = dd
