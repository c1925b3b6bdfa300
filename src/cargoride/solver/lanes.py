"""Lockstep SIMD integration of L scenarios at once: the model and DP5(4) across lanes.

:func:`cargoride.solver.dopri5.integrate_metrics` integrates one case; its cost is the
right-hand side, and the explicit method's steps are set by stability and the tolerance. Here L
cases (*lanes*) share one step size, and every array holds the lane index innermost
(``X[i * L + l]`` is state ``i`` of lane ``l``) so that each arithmetic operation of the
right-hand side and of the Runge-Kutta stages works on L cases at once.

How the lane loops become vector instructions: numba leaves LLVM's SLP vectoriser off, and
without it LLVM unrolls a loop of a constant L lanes into scalar code. Every kernel here is
therefore compiled by :class:`cargoride.solver.compiler.VectorisingCompiler` (the vectoriser on),
the step arithmetic with ``noalias`` array arguments
(:class:`~cargoride.solver.compiler.NoAliasVectorisingCompiler`) so that LLVM may reorder the
loads and stores of different arrays, and the hot ones without reference counting
(``_nrt=False``). Indices are unsigned (no negative-index wraparound, see
:func:`cargoride.solver.kernel.rhs`).

Per lane the right-hand side is that of :func:`cargoride.solver.kernel.rhs`, in the same order
of operations. The integrator is :func:`cargoride.solver.dopri5._integrate` (coefficients,
error norm, PI controller, dense output) with one step for all active lanes: the scaled error
of a step is the largest of the lanes' RMS norms, the steps stop at the breakpoints of every
lane, and a lane that fails is frozen with its status while the others go on. A case's result
is therefore within tolerance of, not bit-identical to, its scalar run, and depends on its
lane mates; the stage sums are dopri5's fused multiply-adds in dopri5's order, so L copies of
one case reproduce its scalar run bit for bit. The metrics are
:func:`cargoride.solver.kernel.accumulate_metrics`'s, sample by sample.

Every lane kernel takes :func:`lane_tag` first: the lane count as the length of a tuple, a
compile-time constant, so that the lane loops are unrolled and vectorised, and each lane count
compiles (and is cached) once.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numba import njit

from cargoride.damper.spencer import PACK_SIZE, law_value, spencer_core
from cargoride.solver.compiler import NoAliasVectorisingCompiler, VectorisingCompiler
from cargoride.solver.dopri5 import (
    A21,
    A31,
    A32,
    A41,
    A42,
    A43,
    A51,
    A52,
    A53,
    A54,
    A61,
    A62,
    A63,
    A64,
    A65,
    B1,
    B3,
    B4,
    B5,
    B6,
    BETA,
    C2,
    C3,
    C4,
    C5,
    DENSE,
    DIVERGED,
    E1,
    E3,
    E4,
    E5,
    E6,
    E7,
    FAC_MAX,
    FAC_MIN,
    N_STATS,
    NON_FINITE,
    SAFETY,
    SET_DIVERGENCE,
    SET_FIXED,
    SET_H_FIRST,
    SET_H_MAX,
    SET_MAX_STEPS,
    SET_RTOL,
    SET_T_END,
    STEP_UNDERFLOW,
    TOO_MANY_STEPS,
)
from cargoride.solver.fma import fma
from cargoride.solver.kernel import (
    HALF,
    M_DAMPER_STROKE,
    M_LIFT_OFF,
    M_PEAK_FORCE,
    M_PEAK_STROKE,
    M_TYRE_EXTENSION,
    N_COLUMNS,
    N_DAMPER,
    N_DOF,
    N_METRICS_FIXED,
    N_STATE,
    PALLET_COORDINATES,
    S_COMMAND,
    S_DAMPERS,
    S_JD,
    S_LIN,
    S_N_SEGMENTS,
    S_OFFSETS,
    S_ROAD_KIND,
    S_ROAD_PARAMS,
    S_SPEED,
    S_START,
    S_TABLE,
    S_TRACKS,
    S_TYRES,
    U0,
    U1,
    U2,
    U3,
    Y0,
    Z0,
)

N_LAWS = 7
# Layout of the lane coefficients (rows of L values, lane innermost).
C_LIN = 0  # [lin, M^-1 J_d^T] transposed: row j * N_DOF + i, (N_COLUMNS * N_DOF) rows
C_JD = C_LIN + N_COLUMNS * N_DOF  # J_d: row k * N_DOF + j
C_DAMPER = C_JD + N_DAMPER * N_DOF  # per damper k: row 5 k + (k1, x0, eta, max_input, command)
C_ROAD = C_DAMPER + 5 * N_DAMPER  # start, speed, first knot, knot spacing, 4 wheel offsets
C_FLAGS = C_ROAD + 8  # 1.0 if every damper is Spencer with n = 2; 1.0 if every road a spline
C_LAWS = C_FLAGS + 2  # cache per damper k: row 8 k = current, then 7 evaluated parameters
C_ROWS = C_LAWS + N_DAMPER * (1 + N_LAWS)
# Layout of the lane work space (rows of L values).
W_INPUT = 0  # heights, rates, then -F: the inputs of the last 12 columns
W_MOTION = W_INPUT + 3 * N_DAMPER  # damper extensions, then extension rates
W_SPLINE = W_MOTION + 2 * N_DAMPER  # per wheel: s, then d, then c0..c3 (4 rows each)
W_SUMS = W_SPLINE + 6 * 4  # the product's second-half sums (N_DOF rows)
assert HALF <= 2 * N_DOF  # rhs_lanes: the first half of the columns are states only
W_ROWS = W_SUMS + N_DOF


@njit(cache=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def spencer_n2_everywhere(systems):
    """Are all dampers of all lanes (``systems`` (L, n)) Spencer dampers with ``n = 2``, the
    form :func:`rhs_lanes` runs vectorised?"""
    for l in range(systems.shape[0]):
        start = int(systems[l, S_DAMPERS])
        for k in range(N_DAMPER):
            p = start + k * PACK_SIZE
            if systems[l, p] != 0.0 or systems[l, p + 1] != 2.0:
                return False
    return True


@njit(cache=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def splines_everywhere(systems):
    """Do all lanes drive on spline roads (ISO, measured), the form :func:`rhs_lanes` runs
    vectorised?"""
    for l in range(systems.shape[0]):
        if systems[l, S_ROAD_KIND] == 0.0 or systems[l, S_ROAD_KIND] == 1.0:
            return False
    return True


@njit(cache=True, inline="always", error_model="numpy")
def track_height_lane(systems, lane, track, s):
    """:func:`kernel.track_height` of ``systems[lane]``, read in place: a row view would cost
    two atomic reference-count updates per call, more than the lookup itself."""
    kind = systems[lane, S_ROAD_KIND]
    p0 = systems[lane, S_ROAD_PARAMS]
    p1 = systems[lane, S_ROAD_PARAMS + 1]
    p2 = systems[lane, S_ROAD_PARAMS + 2]
    if kind == 0.0:  # sine: H sin(2 pi s / lambda + phase)
        w = 2.0 * math.pi / p1
        return p0 * math.sin(w * s + p2), p0 * w * math.cos(w * s + p2)
    if kind == 1.0:  # half-sine bump: H, L, leading edge
        if s <= p2 or s >= p2 + p1:
            return 0.0, 0.0
        w = math.pi / p1
        return p0 * math.sin(w * (s - p2)), p0 * w * math.cos(w * (s - p2))
    # cubic spline on a uniform grid: first knot p0, spacing p1
    n_seg = int(systems[lane, S_N_SEGMENTS])
    i = int(math.floor((s - p0) / p1))
    if i < 0:
        i = 0
    elif i > n_seg - 1:
        i = n_seg - 1
    d = s - (p0 + i * p1)
    o = np.uint64(systems[lane, S_TABLE]) + np.uint64((track * n_seg + i) * 4)
    c0 = systems[lane, o]
    c1 = systems[lane, o + U1]
    c2 = systems[lane, o + U2]
    height = fma(fma(fma(c0, d, c1), d, c2), d, systems[lane, o + U3])
    return height, fma(fma(3.0 * c0, d, 2.0 * c1), d, c2)


# The vector arithmetic of a step, each in a function of its own: its array arguments are then
# known to be distinct (noalias), and it needs no reference counting (_nrt=False). The sums are
# dopri5._integrate's, fused multiply-add for fused multiply-add, so that a lane's step
# arithmetic is bit-identical to the scalar integrator's.
VECTOR_OPTIONS: dict[str, Any] = {
    "cache": True,
    "error_model": "numpy",
    "pipeline_class": NoAliasVectorisingCompiler,
    "_nrt": False,
}
_vector = njit(**VECTOR_OPTIONS)


@_vector
def _stage2(x, h, k1, out):
    for m in range(x.shape[0]):
        out[m] = fma(h * A21, k1[m], x[m])


@_vector
def _stage3(x, h, k1, k2, out):
    for m in range(x.shape[0]):
        out[m] = fma(h, fma(A32, k2[m], A31 * k1[m]), x[m])


@_vector
def _stage4(x, h, k1, k2, k3, out):
    for m in range(x.shape[0]):
        out[m] = fma(h, fma(A43, k3[m], fma(A42, k2[m], A41 * k1[m])), x[m])


@_vector
def _stage5(x, h, k1, k2, k3, k4, out):
    for m in range(x.shape[0]):
        s = fma(A54, k4[m], fma(A53, k3[m], fma(A52, k2[m], A51 * k1[m])))
        out[m] = fma(h, s, x[m])


@_vector
def _stage6(x, h, k1, k2, k3, k4, k5, out):
    for m in range(x.shape[0]):
        s = fma(A65, k5[m], fma(A64, k4[m], fma(A63, k3[m], fma(A62, k2[m], A61 * k1[m]))))
        out[m] = fma(h, s, x[m])


@_vector
def _stage7(x, h, k1, k3, k4, k5, k6, out):
    for m in range(x.shape[0]):
        s = fma(B6, k6[m], fma(B5, k5[m], fma(B4, k4[m], fma(B3, k3[m], B1 * k1[m]))))
        out[m] = fma(h, s, x[m])


@_vector
def _squared_errors(h, k1, k3, k4, k5, k6, k7, x, x_new, atol_lanes, rtol, out):
    """``dopri5._scaled_error`` of every state of every lane."""
    for m in range(x.shape[0]):
        s = fma(E6, k6[m], fma(E5, k5[m], fma(E4, k4[m], fma(E3, k3[m], E1 * k1[m]))))
        e = h * fma(E7, k7[m], s)
        r = e / (atol_lanes[m] + rtol * max(abs(x[m]), abs(x_new[m])))
        out[m] = r * r


@_vector
def _dense_coefficients(k1, k3, k4, k5, k6, k7, dq):
    """The quartic interpolant's coefficients (``dopri5._integrate``), (4, n)."""
    for c in range(4):
        for m in range(k1.shape[0]):
            s = fma(k5[m], DENSE[4, c], fma(k4[m], DENSE[3, c], k3[m] * DENSE[2, c]))
            s = fma(k7[m], DENSE[6, c], fma(k6[m], DENSE[5, c], s))
            dq[c, m] = fma(k1[m], DENSE[0, c], s)


@_vector
def _dense_sample(x, h, theta, dq, out):
    for m in range(x.shape[0]):
        poly = fma(theta, fma(theta, fma(theta, dq[3, m], dq[2, m]), dq[1, m]), dq[0, m])
        out[m] = fma(h * theta, poly, x[m])


def lane_tag(lanes: int) -> tuple[int, ...]:
    """The first argument of every lane kernel: a tuple of ``lanes`` zeros, whose length numba
    knows at compile time, so the lane loops have a constant trip count (and LLVM vectorises
    them); one compiled, cacheable version per lane count."""
    return (0,) * lanes


@njit(cache=True, error_model="numpy", pipeline_class=NoAliasVectorisingCompiler)
def lane_coefficients(lanes, systems, out):
    """Fill ``out`` (C_ROWS * L) with the lanes' linear block, J_d, damper and road constants,
    the flags of the vectorised paths and an empty cache of evaluated current laws, lane
    innermost, from ``systems`` (L, n) packed as ``pack_system``."""
    L = len(lanes)
    for l in range(L):
        system = systems[l]
        lin = int(system[S_LIN])
        for r in range(N_COLUMNS * N_DOF):
            out[(C_LIN + r) * L + l] = system[lin + r]
        jd = int(system[S_JD])
        for r in range(N_DAMPER * N_DOF):
            out[(C_JD + r) * L + l] = system[jd + r]
        dampers = int(system[S_DAMPERS])
        command = int(system[S_COMMAND])
        for k in range(N_DAMPER):
            p = dampers + k * PACK_SIZE
            row = C_DAMPER + 5 * k
            out[row * L + l] = system[p + 2]
            out[(row + 1) * L + l] = system[p + 3]
            out[(row + 2) * L + l] = system[p + 4]
            out[(row + 3) * L + l] = system[p + 5]
            out[(row + 4) * L + l] = system[command + k]
        out[C_ROAD * L + l] = system[S_START]
        out[(C_ROAD + 1) * L + l] = system[S_SPEED]
        out[(C_ROAD + 2) * L + l] = system[S_ROAD_PARAMS]
        out[(C_ROAD + 3) * L + l] = system[S_ROAD_PARAMS + 1]
        for w in range(4):
            out[(C_ROAD + 4 + w) * L + l] = system[S_OFFSETS + w]
    for r in range(N_DAMPER * (1 + N_LAWS)):
        for l in range(L):
            out[(C_LAWS + r) * L + l] = np.nan
    n2_only = 1.0 if spencer_n2_everywhere(systems) else 0.0
    splines_only = 1.0 if splines_everywhere(systems) else 0.0
    for l in range(L):
        out[C_FLAGS * L + l] = n2_only
        out[(C_FLAGS + 1) * L + l] = splines_only


@njit(**VECTOR_OPTIONS)
def rhs_lanes(lanes, t, X, DX, systems, coef, work):
    """dX/dt of every lane into ``DX`` (N_STATE * L); per lane :func:`kernel.rhs`.

    ``systems`` (L, n) are the lanes' packed systems, ``coef`` their lane-innermost copy
    (``lane_coefficients``; it holds the cache of evaluated current laws, kept apart from
    ``work`` so that LLVM sees that the damper loop's loads and stores never overlap),
    ``work`` scratch of W_ROWS * L. Spline roads and Spencer dampers with n = 2 run
    vectorised when every lane has them (the flags in ``coef``), anything else lane by
    lane. Afterwards work rows 0-11 hold the road input and minus the damper forces, rows
    12-19 the damper extensions and rates.
    """
    L = len(lanes)
    UL = np.uint64(L)
    # Helpers that take arrays are written out here: numba brackets every inlined call
    # with reference-count updates of its array arguments (atomic, ~40 % of the time).
    # kernel.road_inputs per lane into work rows 0-7
    if coef[np.uint64(C_FLAGS + 1) * UL] == 1.0:
        # track_height's spline in three passes: knot interval (vector), coefficients
        # (gathered lane by lane), polynomial (vector)
        road = np.uint64(C_ROAD) * UL
        spline = np.uint64(W_SPLINE) * UL
        for w in range(4):
            uw = np.uint64(w) * UL
            for l in range(L):
                ul = np.uint64(l)
                s0 = coef[road + ul] + coef[road + UL + ul] * t
                s = s0 + coef[road + np.uint64(4) * UL + uw + ul]
                work[spline + uw + ul] = s
                p0 = coef[road + np.uint64(2) * UL + ul]
                p1 = coef[road + np.uint64(3) * UL + ul]
                work[spline + np.uint64(4) * UL + uw + ul] = math.floor((s - p0) / p1)
        for w in range(4):
            uw = np.uint64(w) * UL
            for l in range(L):
                ul = np.uint64(l)
                n_seg = int(systems[l, S_N_SEGMENTS])
                i = int(work[spline + np.uint64(4) * UL + uw + ul])
                if i < 0:
                    i = 0
                elif i > n_seg - 1:
                    i = n_seg - 1
                p0 = coef[road + np.uint64(2) * UL + ul]
                p1 = coef[road + np.uint64(3) * UL + ul]
                work[spline + np.uint64(4) * UL + uw + ul] = work[spline + uw + ul] - (p0 + i * p1)
                track = int(systems[l, S_TRACKS + w])
                o = np.uint64(systems[l, S_TABLE]) + np.uint64((track * n_seg + i) * 4)
                for power in range(4):
                    work[spline + np.uint64(8 + 4 * power) * UL + uw + ul] = systems[
                        l, o + np.uint64(power)
                    ]
        for w in range(4):
            uw = np.uint64(w) * UL
            for l in range(L):
                ul = np.uint64(l)
                d = work[spline + np.uint64(4) * UL + uw + ul]
                c0 = work[spline + np.uint64(8) * UL + uw + ul]
                c1 = work[spline + np.uint64(12) * UL + uw + ul]
                c2 = work[spline + np.uint64(16) * UL + uw + ul]
                c3 = work[spline + np.uint64(20) * UL + uw + ul]
                work[np.uint64(W_INPUT) * UL + uw + ul] = fma(fma(fma(c0, d, c1), d, c2), d, c3)
                slope = fma(fma(3.0 * c0, d, 2.0 * c1), d, c2)
                work[np.uint64(W_INPUT + 4) * UL + uw + ul] = slope * coef[road + UL + ul]
    else:
        for l in range(L):
            speed = systems[l, S_SPEED]
            s0 = systems[l, S_START] + speed * t
            for w in range(4):
                height, slope = track_height_lane(
                    systems, l, int(systems[l, S_TRACKS + w]), s0 + systems[l, S_OFFSETS + w]
                )
                work[np.uint64(W_INPUT + w) * UL + np.uint64(l)] = height
                work[np.uint64(W_INPUT + 4 + w) * UL + np.uint64(l)] = slope * speed
    for m in range(2 * N_DAMPER * L):
        work[np.uint64(W_MOTION * L + m)] = 0.0
    for j in range(N_DOF):
        uj = np.uint64(j)
        for k in range(N_DAMPER):
            jd = np.uint64(C_JD + k * N_DOF + j) * UL
            d_row = np.uint64(W_MOTION + k) * UL
            v_row = np.uint64(W_MOTION + N_DAMPER + k) * UL
            for l in range(L):
                ul = np.uint64(l)
                r = coef[jd + ul]
                work[d_row + ul] = fma(r, X[uj * UL + ul], work[d_row + ul])
                work[v_row + ul] = fma(r, X[(uj + np.uint64(N_DOF)) * UL + ul], work[v_row + ul])
    for k in range(N_DAMPER):
        laws = np.uint64(C_LAWS + 8 * k) * UL
        max_row = np.uint64(C_DAMPER + 5 * k + 3) * UL
        for l in range(L):  # spencer.evaluate_laws where a lane's current changed
            ul = np.uint64(l)
            u_eff = min(max(X[np.uint64(U0 + k) * UL + ul], 0.0), coef[max_row + ul])
            if coef[laws + ul] != u_eff:
                p = int(systems[l, S_DAMPERS]) + k * PACK_SIZE
                packed = systems[l, p : p + PACK_SIZE]
                coef[laws + ul] = u_eff
                for r in range(N_LAWS):
                    coef[laws + np.uint64(1 + r) * UL + ul] = law_value(packed, r, u_eff)
        const = np.uint64(C_DAMPER + 5 * k) * UL
        d_row = np.uint64(W_MOTION + k) * UL
        v_row = np.uint64(W_MOTION + N_DAMPER + k) * UL
        f_row = np.uint64(W_INPUT + 8 + k) * UL
        y_row = np.uint64(Y0 + k) * UL
        z_row = np.uint64(Z0 + k) * UL
        u_row = np.uint64(U0 + k) * UL
        if coef[np.uint64(C_FLAGS) * UL] == 1.0:
            for l in range(L):
                ul = np.uint64(l)
                alpha = coef[laws + UL + ul]
                c0 = coef[laws + np.uint64(2) * UL + ul]
                c1 = coef[laws + np.uint64(3) * UL + ul]
                k0 = coef[laws + np.uint64(4) * UL + ul]
                gamma = coef[laws + np.uint64(5) * UL + ul]
                beta = coef[laws + np.uint64(6) * UL + ul]
                a = coef[laws + np.uint64(7) * UL + ul]
                x = work[d_row + ul]
                x_dot = work[v_row + ul]
                z = X[z_row + ul]
                # spencer_core for n = 2, operation for operation
                y_dot = (alpha * z + c0 * x_dot + k0 * (x - X[y_row + ul])) / (c0 + c1)
                v = x_dot - y_dot
                az = abs(z)
                z_dot = -gamma * abs(v) * z * az - beta * v * (az * az) + a * v
                k1 = coef[const + ul]
                x0 = coef[const + UL + ul]
                work[f_row + ul] = -(c1 * y_dot + k1 * (x - x0))
                DX[y_row + ul] = y_dot
                DX[z_row + ul] = z_dot
        else:
            for l in range(L):
                ul = np.uint64(l)
                p = int(systems[l, S_DAMPERS]) + k * PACK_SIZE
                f, y_dot, z_dot = spencer_core(
                    systems[l, p],
                    systems[l, p + 1],
                    systems[l, p + 2],
                    systems[l, p + 3],
                    coef[laws + UL + ul],
                    coef[laws + np.uint64(2) * UL + ul],
                    coef[laws + np.uint64(3) * UL + ul],
                    coef[laws + np.uint64(4) * UL + ul],
                    coef[laws + np.uint64(5) * UL + ul],
                    coef[laws + np.uint64(6) * UL + ul],
                    coef[laws + np.uint64(7) * UL + ul],
                    work[d_row + ul],
                    work[v_row + ul],
                    X[y_row + ul],
                    X[z_row + ul],
                )
                work[f_row + ul] = -f
                DX[y_row + ul] = y_dot
                DX[z_row + ul] = z_dot
        for l in range(L):
            ul = np.uint64(l)
            eta = coef[const + np.uint64(2) * UL + ul]
            u = X[u_row + ul]
            command = coef[const + np.uint64(4) * UL + ul]
            DX[u_row + ul] = -eta * (u - command) if eta > 0.0 else 0.0
    # accelerations: the sums of kernel.rhs in the same order, ten rows of L lanes at once:
    # columns 0 .. HALF - 1 (state columns only) into DX, the rest into work, then added
    acc = np.uint64(N_DOF) * UL
    sums = np.uint64(W_SUMS) * UL
    for m in range(N_DOF * L):
        DX[acc + np.uint64(m)] = 0.0
        work[sums + np.uint64(m)] = 0.0
    for j in range(HALF):
        x_row = np.uint64(j) * UL
        column = np.uint64(C_LIN + j * N_DOF) * UL
        for i in range(N_DOF):
            ui = np.uint64(i) * UL
            for l in range(L):
                ul = np.uint64(l)
                DX[acc + ui + ul] = fma(coef[column + ui + ul], X[x_row + ul], DX[acc + ui + ul])
    for j in range(HALF, 2 * N_DOF):
        x_row = np.uint64(j) * UL
        column = np.uint64(C_LIN + j * N_DOF) * UL
        for i in range(N_DOF):
            ui = np.uint64(i) * UL
            for l in range(L):
                ul = np.uint64(l)
                work[sums + ui + ul] = fma(
                    coef[column + ui + ul], X[x_row + ul], work[sums + ui + ul]
                )
    for j in range(N_COLUMNS - 2 * N_DOF):
        in_row = np.uint64(W_INPUT + j) * UL
        column = np.uint64(C_LIN + (2 * N_DOF + j) * N_DOF) * UL
        for i in range(N_DOF):
            ui = np.uint64(i) * UL
            for l in range(L):
                ul = np.uint64(l)
                work[sums + ui + ul] = fma(
                    coef[column + ui + ul], work[in_row + ul], work[sums + ui + ul]
                )
    for m in range(N_DOF * L):
        DX[acc + np.uint64(m)] += work[sums + np.uint64(m)]
    for m in range(N_DOF * L):
        DX[np.uint64(m)] = X[acc + np.uint64(m)]


@njit(**VECTOR_OPTIONS)
def lane_sums(lanes, values, out):
    """Per lane, the sum over rows of ``values`` (rows of L)."""
    L = len(lanes)
    for l in range(L):
        out[l] = 0.0
    for i in range(values.shape[0] // L):
        for l in range(L):
            out[l] += values[i * L + l]


@njit(**VECTOR_OPTIONS)
def lane_max_abs(lanes, values, rows, out):
    """Per lane, the largest magnitude in the first ``rows`` rows of ``values``."""
    L = len(lanes)
    for l in range(L):
        out[l] = 0.0
    for i in range(rows):
        for l in range(L):
            out[l] = max(out[l], abs(values[i * L + l]))


@njit(**VECTOR_OPTIONS)
def accumulate_sample(lanes, sample, X, DX, work, systems, item_rows, n_items, metrics, active):
    """Output sample number ``sample`` into each active lane's metrics, as
    :func:`kernel.accumulate_metrics` (``X``, ``DX``, ``work`` after :func:`rhs_lanes`)."""
    L = len(lanes)
    for l in range(L):
        if not active[l]:
            continue
        m = metrics[l]
        for c in range(3):
            value = X[PALLET_COORDINATES[c] * L + l]
            m[2 * c] = max(m[2 * c], abs(value))
            m[2 * c + 1] += value * value
        for k in range(N_DAMPER):
            stroke = abs(work[(W_MOTION + k) * L + l])
            m[M_PEAK_STROKE] = max(m[M_PEAK_STROKE], stroke)
            m[M_PEAK_FORCE] = max(m[M_PEAK_FORCE], abs(work[(W_INPUT + 8 + k) * L + l]))
            m[M_DAMPER_STROKE + k] = max(m[M_DAMPER_STROKE + k], stroke)
        tyres = int(systems[l, S_TYRES])
        kt = systems[l, tyres + 4]
        for w in range(4):  # wheel heave z_fl .. z_rr are states 0..3, h is in work rows 0..3
            extension = X[w * L + l] - work[(W_INPUT + w) * L + l]
            m[M_TYRE_EXTENSION + w] = max(m[M_TYRE_EXTENSION + w], extension)
            if systems[l, tyres + w] - kt * extension < 0.0:
                m[M_LIFT_OFF + w] = min(m[M_LIFT_OFF + w], sample)
        for i in range(n_items[l]):
            a = 0.0
            for j in range(N_DOF):
                a += item_rows[l, i, j] * DX[(N_DOF + j) * L + l]
            o = N_METRICS_FIXED + 2 * i
            m[o] = max(m[o], abs(a))
            m[o + 1] += a * a


@njit(cache=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def worst_state(lanes, lane, squares):
    """The state to blame for a failed step of ``lane``, as ``dopri5._integrate`` picks it: the
    largest squared scaled error (``squares``, rows of L), or the first NaN."""
    L = len(lanes)
    worst = 0
    worst_value = -1.0
    for i in range(squares.shape[0] // L):
        r = squares[i * L + lane]
        if worst_value == worst_value and not r <= worst_value:  # stops at a NaN
            worst = i
            worst_value = r
    return worst


@njit(cache=True, error_model="numpy", pipeline_class=NoAliasVectorisingCompiler)
def integrate_lanes_metrics(
    lanes,
    systems,
    x0,
    t_out,
    settings,
    atol,
    breakpoints,
    item_rows,
    n_items,
    metrics,
    stats,
    filled,
):
    """Integrate L lanes in lockstep from t = 0 to the end time [s], keeping metrics only.

    Per lane: ``systems[l]``, ``x0[l]`` (N_STATE), ``settings[l]`` (``dopri5.solver_settings``),
    ``breakpoints[l]`` (padded with inf), ``item_rows[l]``, ``n_items[l]``; ``metrics[l]`` a row
    of :func:`kernel.new_metrics` (updated in place), ``stats[l]`` as
    :func:`dopri5._integrate`'s, ``filled[l]`` the samples that reached the metrics. The lanes
    share one step, at most the smallest of their maximum steps; end time, rtol, first step,
    fixed-step switch, divergence limit and step budget are lane 0's (the same for every lane of
    a batch). ``atol`` (N_STATE) as in ``dopri5``.
    """
    L = len(lanes)
    n = N_STATE
    nl = n * L
    n_out = t_out.shape[0]
    t_end = settings[0, SET_T_END]
    rtol = settings[0, SET_RTOL]
    h_first = settings[0, SET_H_FIRST]
    fixed_step = settings[0, SET_FIXED] != 0.0
    divergence_limit = settings[0, SET_DIVERGENCE]
    max_steps = settings[0, SET_MAX_STEPS]
    h_cap = settings[0, SET_H_MAX]
    for l in range(L):
        h_cap = min(h_cap, settings[l, SET_H_MAX])
    coef = np.empty(C_ROWS * L)
    lane_coefficients(lanes, systems, coef)
    work = np.full(W_ROWS * L, np.nan)
    k1 = np.empty(nl)
    k2 = np.empty(nl)
    k3 = np.empty(nl)
    k4 = np.empty(nl)
    k5 = np.empty(nl)
    k6 = np.empty(nl)
    k7 = np.empty(nl)
    xs = np.empty(nl)
    x = np.empty(nl)
    x_new = np.empty(nl)
    sample = np.empty(nl)
    sample_dx = np.empty(nl)
    dq = np.empty((4, nl))
    scale = np.empty(nl)
    squares = np.empty(nl)
    lane_err = np.empty(L)
    largest = np.empty(L)
    for i in range(n):
        for l in range(L):
            x[i * L + l] = x0[l, i]
            scale[i * L + l] = atol[i]
    active = np.ones(L, dtype=np.bool_)
    i_bp = np.zeros(L, dtype=np.int64)
    for l in range(L):
        stats[l, :] = 0.0
        stats[l, 4] = np.inf
        stats[l, 7] = -1.0
        filled[l] = 0
        while i_bp[l] < breakpoints.shape[1] and breakpoints[l, i_bp[l]] <= 0.0:
            i_bp[l] += 1
    t = 0.0
    i_out = 0
    while i_out < n_out and t_out[i_out] <= 0.0:
        rhs_lanes(lanes, t_out[i_out], x, sample_dx, systems, coef, work)
        accumulate_sample(
            lanes, i_out, x, sample_dx, work, systems, item_rows, n_items, metrics, active
        )
        i_out += 1
    for l in range(L):
        filled[l] = i_out
    rhs_lanes(lanes, t, x, k1, systems, coef, work)
    n_rhs = 1
    h = min(h_first, h_cap)
    err_old = 1e-4
    steps = 0
    rejected = 0
    h_min_allowed = 1e-14 * max(1.0, t_end)
    n_active = L
    while t < t_end and n_active > 0:
        t_stop = t_end
        for l in range(L):
            if active[l] and i_bp[l] < breakpoints.shape[1]:
                t_stop = min(t_stop, breakpoints[l, i_bp[l]])
        if steps >= max_steps:
            for l in range(L):
                if active[l]:
                    stats[l, 0] = TOO_MANY_STEPS
            break
        last = False
        if t + h >= t_stop - 1e-12 * max(1.0, abs(t_stop)):
            h = t_stop - t
            last = True
        _stage2(x, h, k1, xs)
        rhs_lanes(lanes, t + C2 * h, xs, k2, systems, coef, work)
        _stage3(x, h, k1, k2, xs)
        rhs_lanes(lanes, t + C3 * h, xs, k3, systems, coef, work)
        _stage4(x, h, k1, k2, k3, xs)
        rhs_lanes(lanes, t + C4 * h, xs, k4, systems, coef, work)
        _stage5(x, h, k1, k2, k3, k4, xs)
        rhs_lanes(lanes, t + C5 * h, xs, k5, systems, coef, work)
        _stage6(x, h, k1, k2, k3, k4, k5, xs)
        rhs_lanes(lanes, t + h, xs, k6, systems, coef, work)
        _stage7(x, h, k1, k3, k4, k5, k6, x_new)
        rhs_lanes(lanes, t + h, x_new, k7, systems, coef, work)
        n_rhs += 6
        # scaled error per lane (dopri5._scaled_error), the step's error their maximum
        _squared_errors(h, k1, k3, k4, k5, k6, k7, x, x_new, scale, rtol, squares)
        lane_sums(lanes, squares, lane_err)
        err = 0.0
        for l in range(L):
            lane_err[l] = math.sqrt(lane_err[l] / n)
            if active[l] and (lane_err[l] > err or lane_err[l] != lane_err[l]):  # NaN wins
                err = lane_err[l]
        finite = err < np.inf
        if fixed_step and finite:
            err = 0.0
        if not err <= 1.0:
            rejected += 1
            h = h * (max(FAC_MIN, SAFETY * err**-0.2) if finite else FAC_MIN)
            if fixed_step or h < h_min_allowed:
                # the lanes that cannot take a step stop here; the others start afresh
                for l in range(L):
                    lane_finite = lane_err[l] < np.inf
                    fails = not lane_finite if fixed_step else not lane_err[l] <= 1.0
                    if active[l] and fails:
                        stats[l, 0] = STEP_UNDERFLOW if lane_finite else NON_FINITE
                        stats[l, 6] = t
                        stats[l, 7] = worst_state(lanes, l, squares)
                        active[l] = False
                        n_active -= 1
                h = h_cap if fixed_step else min(h_first, h_cap)
            continue
        t_new = t_stop if last else t + h
        if i_out < n_out and t_out[i_out] <= t_new:
            _dense_coefficients(k1, k3, k4, k5, k6, k7, dq)
        while i_out < n_out and t_out[i_out] <= t_new:
            _dense_sample(x, h, (t_out[i_out] - t) / h, dq, sample)
            rhs_lanes(lanes, t_out[i_out], sample, sample_dx, systems, coef, work)
            accumulate_sample(
                lanes, i_out, sample, sample_dx, work, systems, item_rows, n_items, metrics, active
            )
            i_out += 1
        steps += 1
        t = t_new
        lane_max_abs(lanes, x_new, U0, largest)  # currents are bounded by their commands
        for l in range(L):
            if not active[l]:  # a frozen lane keeps its last state
                for i in range(n):
                    x_new[i * L + l] = x[i * L + l]
                continue
            stats[l, 1] = steps
            stats[l, 2] = rejected
            stats[l, 3] = n_rhs
            stats[l, 4] = min(stats[l, 4], h)
            stats[l, 5] = max(stats[l, 5], h)
            filled[l] = i_out
            if not largest[l] <= divergence_limit:
                for i in range(U0):
                    if abs(x_new[i * L + l]) > divergence_limit:
                        stats[l, 0] = DIVERGED
                        stats[l, 6] = t
                        stats[l, 7] = i
                        active[l] = False
                        n_active -= 1
                        break
        x, x_new = x_new, x
        if last and t < t_end:
            for l in range(L):
                if i_bp[l] < breakpoints.shape[1] and breakpoints[l, i_bp[l]] <= t:
                    i_bp[l] += 1
            rhs_lanes(lanes, t, x, k1, systems, coef, work)  # a kink: no FSAL across it
            n_rhs += 1
        else:
            k1, k7 = k7, k1
        if fixed_step:
            h = h_cap
            continue
        fac = err ** (0.2 - BETA * 0.75) / err_old**BETA / SAFETY
        fac = max(1.0 / FAC_MAX, min(1.0 / FAC_MIN, fac))
        h_next = h / fac
        err_old = max(err, 1e-4)
        if last:
            h_next = max(h_next, h)
        h = min(h_next, h_cap)
    for l in range(L):
        if active[l]:
            stats[l, 1] = steps
            stats[l, 2] = rejected
            stats[l, 3] = n_rhs
            stats[l, 6] = t
            filled[l] = i_out


@njit(cache=True, nogil=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def integrate_group(
    lanes,
    first,
    systems,
    x0,
    t_out,
    settings,
    atol,
    breakpoints,
    rows,
    counts,
    metrics,
    stats,
    filled,
):
    """Cases ``first`` .. ``first + L - 1`` of a chunk (the arrays of ``batch._metrics_serial``)
    as one lockstep group; past the last case the group is padded with copies of it, whose
    results are dropped."""
    L = len(lanes)
    n_cases = systems.shape[0]
    members = np.empty(L, dtype=np.int64)
    for l in range(L):
        members[l] = min(first + l, n_cases - 1)
    group_metrics = metrics[members]
    group_stats = np.zeros((L, N_STATS))
    group_filled = np.zeros(L, dtype=np.int64)
    integrate_lanes_metrics(
        lanes,
        np.ascontiguousarray(systems[members]),
        np.ascontiguousarray(x0[members]),
        t_out,
        np.ascontiguousarray(settings[members]),
        atol,
        np.ascontiguousarray(breakpoints[members]),
        np.ascontiguousarray(rows[members]),
        counts[members],
        group_metrics,
        group_stats,
        group_filled,
    )
    for l in range(min(L, n_cases - first)):
        metrics[first + l] = group_metrics[l]
        stats[first + l] = group_stats[l]
        filled[first + l] = group_filled[l]


@njit(cache=True, nogil=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def metrics_serial(
    lanes, systems, x0, t_out, settings, atol, breakpoints, rows, counts, metrics, stats, filled
):
    """``batch._metrics_serial`` (the same arrays) in lockstep groups of L consecutive cases,
    group after group in this thread (:func:`integrate_group`)."""
    L = len(lanes)
    for g in range((systems.shape[0] + L - 1) // L):
        integrate_group(
            lanes,
            g * L,
            systems,
            x0,
            t_out,
            settings,
            atol,
            breakpoints,
            rows,
            counts,
            metrics,
            stats,
            filled,
        )


def new_lane_work(lanes: int) -> np.ndarray:
    """Scratch space for ``rhs_lanes``."""
    return np.full(W_ROWS * lanes, np.nan)


def to_lanes(rows: np.ndarray) -> np.ndarray:
    """(L, n) per-lane vectors as the flat lane-innermost layout (n * L)."""
    return np.ascontiguousarray(np.asarray(rows, dtype=float).T).ravel()


def from_lanes(flat: np.ndarray, lanes: int) -> np.ndarray:
    """The flat lane-innermost layout (n * L) back as (L, n)."""
    return np.ascontiguousarray(flat.reshape(-1, lanes).T)


def metrics_lanes(lanes: int) -> Callable[..., None]:
    """``batch._metrics_serial`` in lockstep groups of ``lanes``: call with the same arguments."""
    tag = lane_tag(lanes)

    def run(*args: Any) -> None:
        metrics_serial(tag, *args)

    return run


__all__ = [
    "from_lanes",
    "integrate_group",
    "integrate_lanes_metrics",
    "lane_coefficients",
    "lane_tag",
    "metrics_lanes",
    "metrics_serial",
    "new_lane_work",
    "rhs_lanes",
    "spencer_n2_everywhere",
    "splines_everywhere",
    "to_lanes",
    "worst_state",
]
