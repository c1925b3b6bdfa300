"""Dormand-Prince 5(4) with error control and dense output, compiled with the right-hand side.

Coefficients: Dormand and Prince (1980); the quartic dense output is Shampine's (1986), the
one scipy's ``RK45`` uses. Step-size control is Hairer's PI controller (``beta = 0.04``) of
DOPRI5 (Hairer, Norsett, Wanner, *Solving ODEs I*, §II.4): the scaled error is the RMS of
``err_i / (atol_i + rtol max(|x_i|, |x_new_i|))``. The integration stops at every breakpoint
(a kink of the road input) and never takes a step longer than ``h_max``.

A control law's sample-and-hold (period ``S_PERIOD``) is discontinuous in time, but only where
the held command changes, so a step may span the controller's samples: after each accepted
step the samples inside it are taken in order on the state there, from the dense output
(:func:`~cargoride.solver.kernel.sample_laws`; the sensors advance one sample each); at the
first sample whose command differs from the held one, the step ends there, on the dense
output, the new command is held (:func:`~cargoride.solver.kernel.hold_commands`) and the
integration restarts from that state (no FSAL across it). A law that does not switch costs no
step, an on-off law one truncated step per switch (docs/control.md). The step proposed after a
switch was sized for the solution before it, while each jump of a damper's force excites much
the same fast ringing: the first step after a switch is at most the step that the last
switch's first accepted step proposes by its own error (``0.9 err^(-1/5)``, at most
``RESTART_GROWTH`` times it), which saves 1-5 % of the right-hand sides of the switching laws.
The state at a sample inside a step is the interpolant's (4th order), not a step's end: at
``rtol = 1e-6`` the runs agree with stopping at every sample to a few 1e-6 of each state's peak
(tests/test_control_sampling.py).

It reads an abort flag (``abort[0]``, set by Ctrl-C through :mod:`cargoride.solver.interrupt`)
before every step and stops there as ``INTERRUPTED``, keeping the samples computed: one load
per step of six right-hand sides.

The whole loop runs compiled: no Python call per step. The stage sums, error estimate and
dense output are written with explicit fused multiply-adds (:func:`cargoride.solver.fma.fma`,
one rounding instead of two), which makes the integration about 20 % faster
(benchmarks/bench_single.py). Explicit, because letting the compiler fuse (``fastmath``
"contract") fuses differently where the loop is inlined, and the metrics-only and full-history
runs would then no longer give bit-identical samples.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cargoride.solver.compiler import VectorisingCompiler
from cargoride.solver.fma import fma
from cargoride.solver.kernel import (
    N_DAMPER,
    N_DOF,
    N_RECORD,
    N_STATE,
    S_PERIOD,
    SAMPLE,
    U0,
    accumulate_metrics,
    hold_commands,
    laws_need_rates,
    new_work,
    record_command,
    rhs,
    sample_laws,
)
from cargoride.solver.status import Status

C2, C3, C4, C5 = 1 / 5, 3 / 10, 4 / 5, 8 / 9
A21 = 1 / 5
A31, A32 = 3 / 40, 9 / 40
A41, A42, A43 = 44 / 45, -56 / 15, 32 / 9
A51, A52, A53, A54 = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
A61, A62, A63, A64, A65 = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
B1, B3, B4, B5, B6 = 35 / 384, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
E1, E3, E4, E5, E6, E7 = (
    -71 / 57600,
    71 / 16695,
    -71 / 1920,
    17253 / 339200,
    -22 / 525,
    1 / 40,
)
DENSE = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)

SUCCESS, NON_FINITE, DIVERGED, STEP_UNDERFLOW, TOO_MANY_STEPS, INTERRUPTED = (
    int(Status.SUCCESS),
    int(Status.NON_FINITE),
    int(Status.DIVERGED),
    int(Status.STEP_UNDERFLOW),
    int(Status.TOO_MANY_STEPS),
    int(Status.INTERRUPTED),
)  # stats[0] (plain ints for the compiled loop)
# stats vector: status, steps, rejected, rhs calls, min step, max step, fail time, fail state
N_STATS = 8

SAFETY, FAC_MIN, FAC_MAX, BETA = 0.9, 0.2, 10.0, 0.04
RESTART_GROWTH = 2.0  # cap on the growth the first step after a switch may take over the last
# settings vector: end time [s], rtol, maximum step [s], first step [s], fixed step (0 or 1),
# divergence limit [SI], step budget
SET_T_END, SET_RTOL, SET_H_MAX, SET_H_FIRST, SET_FIXED, SET_DIVERGENCE, SET_MAX_STEPS = range(7)
N_SETTINGS = 7


def solver_settings(
    t_end: float,
    rtol: float,
    h_max: float,
    h_first: float = 1e-4,
    fixed_step: bool = False,
    divergence_limit: float = 1e3,
    max_steps: int = 50_000_000,
) -> np.ndarray:
    """The integrator's scalar settings as the vector :func:`integrate` takes (``SET_*``).

    Parameters
    ----------
    t_end : end time of the integration. [s]
    rtol : relative tolerance. [-]
    h_max : largest step. [s]
    h_first : first trial step (capped at ``h_max``). [s]
    fixed_step : take every step at ``h_max`` (the first at ``min(h_first, h_max)``)
        without error control.
    divergence_limit : a state (other than the coil currents) beyond this magnitude stops the
        run as diverged. [SI]
    max_steps : step budget; more steps stop the run. [-]

    Returns
    -------
    numpy.ndarray
        The ``N_SETTINGS`` settings, as floats, in ``SET_*`` order.
    """
    values = (t_end, rtol, h_max, h_first, float(fixed_step), divergence_limit, max_steps)
    return np.array(values, dtype=float)


@njit(cache=True, nogil=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def integrate(system, x0, t_out, settings, atol, breakpoints, abort=None):
    """Integrate from t = 0 to the end time; return (samples at ``t_out``, stats, last filled
    row). Each sample is a row of ``N_RECORD``: the state, then the dampers' commands
    (:func:`~cargoride.solver.kernel.record_command`). ``settings`` is
    :func:`solver_settings`'s vector; ``atol`` the absolute tolerance of each state;
    ``breakpoints`` the times of the road's kinks [s]; ``abort`` a 1-element int array
    (:data:`cargoride.solver.interrupt.ABORT`) whose non-zero value stops the run as
    interrupted, or ``None``.

    ``x_out`` rows after the last filled one are NaN if the integration stopped early. A fixed
    step takes every step at the maximum step without error control (convergence studies).
    """
    x_out = np.full((t_out.shape[0], N_RECORD), np.nan)
    stats, filled = _integrate(
        system,
        x0,
        t_out,
        settings,
        atol,
        breakpoints,
        x_out,
        False,
        np.zeros((0, N_DOF)),
        0,
        np.zeros(0),
        _flag(abort),
    )
    return x_out, stats, filled


@njit(cache=True, nogil=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def integrate_metrics(
    system,
    x0,
    t_out,
    settings,
    atol,
    breakpoints,
    item_rows,
    n_items,
    metrics,
    block,
    abort=None,
):
    """As :func:`integrate`, but keep no history: the samples pass ``block`` at a time through
    :func:`cargoride.solver.kernel.accumulate_metrics` into ``metrics`` (a row of
    :func:`~cargoride.solver.metrics_layout.new_metrics`); return (stats, filled).

    The steps, and so the samples, are exactly those of :func:`integrate`: memory stays at
    ``block`` samples however long the run.
    """
    buffer = np.full((min(block, t_out.shape[0]), N_RECORD), np.nan)
    return _integrate(
        system,
        x0,
        t_out,
        settings,
        atol,
        breakpoints,
        buffer,
        True,
        item_rows,
        n_items,
        metrics,
        _flag(abort),
    )


@njit(cache=True, error_model="numpy")
def _flag(abort):
    """``abort``, or a flag of its own that nothing sets when it is ``None``."""
    if abort is None:
        return np.zeros(1, dtype=np.int64)
    return abort


@njit(cache=True, inline="always", error_model="numpy")
def _dense_coefficients(k1, k3, k4, k5, k6, k7, dq):
    """The quartic interpolant's coefficients ``dq`` (4, n) of an accepted step, once per step
    (Shampine 1986)."""
    for c in range(4):  # state index innermost: vectorised
        for i in range(k1.shape[0]):
            s = fma(k5[i], DENSE[4, c], fma(k4[i], DENSE[3, c], k3[i] * DENSE[2, c]))
            s = fma(k7[i], DENSE[6, c], fma(k6[i], DENSE[5, c], s))
            dq[c, i] = fma(k1[i], DENSE[0, c], s)


@njit(cache=True, inline="always", error_model="numpy")
def _dense_state(theta, h, x, dq, out):
    """The state at ``t + theta h`` of the step of length ``h`` [s] from ``x`` into ``out``."""
    for i in range(x.shape[0]):
        poly = fma(theta, fma(theta, fma(theta, dq[3, i], dq[2, i]), dq[1, i]), dq[0, i])
        out[i] = fma(h * theta, poly, x[i])


@njit(cache=True, inline="always", error_model="numpy")
def _scaled_error(i, h, k1, k3, k4, k5, k6, k7, x, x_new, atol, rtol):
    """Squared error estimate of state ``i`` over its tolerance."""
    s = fma(E6, k6[i], fma(E5, k5[i], fma(E4, k4[i], fma(E3, k3[i], E1 * k1[i]))))
    e = h * fma(E7, k7[i], s)
    return (e / (atol[i] + rtol * max(abs(x[i]), abs(x_new[i])))) ** 2


@njit(cache=True, inline="always", error_model="numpy")
def restart_step(h, err):
    """The cap [s] on the first step after the next switch, from the first accepted step
    after this one, of length ``h`` [s] and scaled error ``err``: the elementary controller's
    proposal ``0.9 err^(-1/5) h`` (Hairer, Norsett & Wanner, *Solving ODEs I*, §II.4, eq.
    4.13, for the order-4 error estimate), within ``[FAC_MIN h, RESTART_GROWTH h]``."""
    return h * min(RESTART_GROWTH, max(FAC_MIN, SAFETY * max(err, 1e-10) ** -0.2))


@njit(cache=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def _integrate(
    system,
    x0,
    t_out,
    settings,
    atol,
    breakpoints,
    x_buffer,
    reduce,
    item_rows,
    n_items,
    metrics,
    abort,
):
    """The DP5(4) loop. Samples go to ``x_buffer`` rows ``i_out - base``; with ``reduce`` a full
    buffer is handed to :func:`accumulate_metrics` and refilled from its first row."""
    t_end = settings[SET_T_END]
    rtol = settings[SET_RTOL]
    h_max = settings[SET_H_MAX]
    h_first = settings[SET_H_FIRST]
    fixed_step = settings[SET_FIXED] != 0.0
    divergence_limit = settings[SET_DIVERGENCE]
    max_steps = settings[SET_MAX_STEPS]
    n = N_STATE
    n_out = t_out.shape[0]
    block = x_buffer.shape[0]
    base = 0
    stats = np.zeros(N_STATS)
    stats[4] = np.inf
    stats[7] = -1.0
    work = new_work(system)
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    k5 = np.empty(n)
    k6 = np.empty(n)
    k7 = np.empty(n)
    xs = np.empty(n)
    x_new = np.empty(n)
    squares = np.empty(n)
    dq = np.empty((4, n))
    x_k = np.empty(n)  # the state at a controller sample inside a step, and its rates
    dx_k = np.zeros(n)
    commands = np.empty(2 * N_DAMPER)  # the held commands, then the laws' unlimited outputs
    x = x0.copy()
    t = 0.0
    i_out = 0
    while i_out < n_out and t_out[i_out] <= 0.0:
        x_buffer[i_out - base, :n] = x
        record_command(x_buffer[i_out - base], work)
        i_out += 1
        if reduce and i_out - base == block:
            accumulate_metrics(
                t_out[base:i_out], x_buffer, block, base, system, item_rows, n_items, metrics
            )
            base = i_out
    rhs(t, x, k1, system, work)
    n_rhs = 1
    period = system[S_PERIOD]
    n_samples = 0  # controller samples k period in [0, t_end)
    needs_rates = False
    if period > 0.0:
        n_samples = int(math.floor(t_end / period - 1e-9)) + 1
        needs_rates = laws_need_rates(system)
        if sample_laws(x, k1, system, work, commands):  # the controller's first sample
            hold_commands(x, system, work, commands)
            rhs(t, x, k1, system, work)
            n_rhs += 1
    h = min(h_first, h_max)
    err_old = 1e-4
    i_bp = 0
    while i_bp < breakpoints.shape[0] and breakpoints[i_bp] <= 0.0:
        i_bp += 1
    steps = 0
    rejected = 0
    h_restart = 0.0  # the first step after a switch (0: no switch yet), see below
    restarting = False  # the step being taken is the first after a switch
    status = SUCCESS
    h_min_allowed = 1e-14 * max(1.0, t_end)
    while t < t_end:
        t_stop = t_end
        if i_bp < breakpoints.shape[0] and breakpoints[i_bp] < t_end:
            t_stop = breakpoints[i_bp]
        if steps >= max_steps:
            status = TOO_MANY_STEPS
            break
        if abort[0] != 0:  # Ctrl-C (cargoride.solver.interrupt)
            status = INTERRUPTED
            break
        last = False
        if t + h >= t_stop - 1e-12 * max(1.0, abs(t_stop)):
            h = t_stop - t
            last = True
        for i in range(n):
            xs[i] = fma(h * A21, k1[i], x[i])
        rhs(t + C2 * h, xs, k2, system, work)
        for i in range(n):
            xs[i] = fma(h, fma(A32, k2[i], A31 * k1[i]), x[i])
        rhs(t + C3 * h, xs, k3, system, work)
        for i in range(n):
            xs[i] = fma(h, fma(A43, k3[i], fma(A42, k2[i], A41 * k1[i])), x[i])
        rhs(t + C4 * h, xs, k4, system, work)
        for i in range(n):
            s = fma(A54, k4[i], fma(A53, k3[i], fma(A52, k2[i], A51 * k1[i])))
            xs[i] = fma(h, s, x[i])
        rhs(t + C5 * h, xs, k5, system, work)
        for i in range(n):
            s = fma(A65, k5[i], fma(A64, k4[i], fma(A63, k3[i], fma(A62, k2[i], A61 * k1[i]))))
            xs[i] = fma(h, s, x[i])
        rhs(t + h, xs, k6, system, work)
        for i in range(n):
            s = fma(B6, k6[i], fma(B5, k5[i], fma(B4, k4[i], fma(B3, k3[i], B1 * k1[i]))))
            x_new[i] = fma(h, s, x[i])
        rhs(t + h, x_new, k7, system, work)
        n_rhs += 6
        for i in range(n):  # vectorised; the sum below stays in order
            squares[i] = _scaled_error(i, h, k1, k3, k4, k5, k6, k7, x, x_new, atol, rtol)
        err = 0.0
        for i in range(n):
            err += squares[i]
        err = math.sqrt(err / n)
        finite = err < np.inf
        if fixed_step and finite:
            err = 0.0
        if not err <= 1.0:  # rejected (also when err is NaN)
            rejected += 1
            h_tried = h
            h = h * (max(FAC_MIN, SAFETY * err**-0.2) if finite else FAC_MIN)
            if fixed_step or h < h_min_allowed:
                status = STEP_UNDERFLOW if finite else NON_FINITE
                # the state to blame: the largest (or first NaN) scaled error
                worst = 0
                worst_value = -1.0
                for i in range(n):
                    r = _scaled_error(i, h_tried, k1, k3, k4, k5, k6, k7, x, x_new, atol, rtol)
                    if worst_value == worst_value and not r <= worst_value:  # stops at a NaN
                        worst = i
                        worst_value = r
                stats[7] = worst
                break
            continue
        # accepted: the controller's samples inside (t, t + h], then the output samples
        t_new = t_stop if last else t + h
        dense = False
        switched = False
        while work[SAMPLE] < n_samples:
            t_k = work[SAMPLE] * period
            if t_k > t_new + 1e-12 * max(1.0, t_new):
                break
            if t_k >= t_new - 1e-12 * max(1.0, t_new):  # at the step's end
                t_k = t_new
                for i in range(n):
                    x_k[i] = x_new[i]
            else:
                if not dense:
                    _dense_coefficients(k1, k3, k4, k5, k6, k7, dq)
                    dense = True
                _dense_state((t_k - t) / h, h, x, dq, x_k)
            if needs_rates:
                rhs(t_k, x_k, dx_k, system, work)
                n_rhs += 1
            if sample_laws(x_k, dx_k, system, work, commands):
                # the held command changes at t_k: the step ends there, on the dense output
                switched = True
                last = last and t_k == t_new
                t_new = t_k
                for i in range(n):
                    x_new[i] = x_k[i]
                break
        if not dense and i_out < n_out and t_out[i_out] <= t_new:
            _dense_coefficients(k1, k3, k4, k5, k6, k7, dq)
        while i_out < n_out and t_out[i_out] <= t_new:
            _dense_state((t_out[i_out] - t) / h, h, x, dq, x_buffer[i_out - base])
            record_command(x_buffer[i_out - base], work)
            i_out += 1
            if reduce and i_out - base == block:
                accumulate_metrics(
                    t_out[base:i_out], x_buffer, block, base, system, item_rows, n_items, metrics
                )
                base = i_out
        if restarting:
            h_restart = restart_step(h, err)
            restarting = False
        steps += 1
        h_taken = t_new - t if switched else h
        stats[4] = min(stats[4], h_taken)
        stats[5] = max(stats[5], h_taken)
        t = t_new
        x, x_new = x_new, x  # x_new is overwritten by the next step
        over = False
        for i in range(U0):  # the coil currents are bounded by their commands, not checked
            over |= abs(x[i]) > divergence_limit
        if over:
            status = DIVERGED
            for i in range(U0):
                if abs(x[i]) > divergence_limit:
                    stats[7] = i
                    break
            break
        if switched:
            hold_commands(x, system, work, commands)
        if last and t < t_end:
            i_bp += 1
        if (last or switched) and t < t_end:
            rhs(t, x, k1, system, work)  # the input has a kink here: no FSAL across it
            n_rhs += 1
        else:
            k1, k7 = k7, k1  # first same as last; k7 is overwritten by the next step
        if not fixed_step:
            fac = err ** (0.2 - BETA * 0.75) / err_old**BETA / SAFETY
            fac = max(1.0 / FAC_MAX, min(1.0 / FAC_MIN, fac))
            h_next = h / fac
            err_old = max(err, 1e-4)
            if last:
                h_next = max(h_next, h)
            h = min(h_next, h_max)
            if switched:
                restarting = True
                if h_restart > 0.0:
                    h = min(h, h_restart)
        else:
            h = h_max
    stats[0] = status
    stats[1] = steps
    stats[2] = rejected
    stats[3] = n_rhs
    stats[6] = t
    if reduce and i_out > base:
        accumulate_metrics(
            t_out[base:i_out], x_buffer, i_out - base, base, system, item_rows, n_items, metrics
        )
    return stats, i_out
