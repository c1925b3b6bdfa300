"""The compiled right-hand side of the 10-DOF truck + pallet model with four Spencer dampers.

State vector (``N_STATE = 32``), in this order::

    q[10]  generalised coordinates (docs/model.md)            [m, rad]
    v[10]  their rates                                       [m/s, rad/s]
    y[4]   Spencer internal displacement of each damper      [m]
    z[4]   Bouc-Wen evolutionary variable of each damper     [m]
    u[4]   coil current of each damper                       [A]

A recorded sample (``N_RECORD`` values, the integrator's output rows) is the state followed by
each damper's command as its law set it (:func:`record_command`).

The coil follows its command ``u_dot = -eta (u - I_cmd)``. The command of each damper is held
in ``work[COMMAND:COMMAND + 4]``: the constant current of ``S_COMMAND``, or what the damper's
control law (:func:`law_command`, :mod:`cargoride.control`) gave at the last controller sample
on what its sensors measured (:func:`sense`: noise, low-pass, delay), slew-rate limited
(:func:`sample_laws` at each controller sample, :func:`hold_commands` where the command
changes; both called by the integrator). The sensors' filter states, the sample counter, the
laws' commands before the slew limit, which dampers have ideal sensors and the delay buffers
are kept in ``work`` too (``SAMPLE``, ``FILTERS``, ``LAW_OUTPUT``, ``IDEAL``, ``RING``).

The linear part is one matrix ``lin = M^-1 [-K, -C, B_k, B_c]`` acting on ``[q, v, h, h']``;
each MR damper adds ``-M^-1 J_d^T F`` (docs/model.md, "Elements and assembly").

The whole model travels as one flat float vector ``system`` (built by
:func:`cargoride.solver.system.pack_system`; layout in the ``S_*`` constants below), so that
every compiled function has the signature ``(t, x, dx, system, work)``. One array instead of a
dozen keeps the per-call cost low: each array argument costs reference counting in numba.

Every kernel compiles with ``error_model="numpy"``: a division by zero gives inf or NaN (which
the integrator reports as a non-finite state) instead of raising, so the compiled code carries
no exception paths, and numba can drop the reference counting they need. Results are
bit-identical; the right-hand side costs about 15 % less (benchmarks/bench_single.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cargoride.control import N_CONTROLLER_PARAMETERS, N_LAW_PARAMETERS, N_SENSOR_PARAMETERS
from cargoride.control import SENSORS as SENSOR_NAMES
from cargoride.damper.spencer import PACK_SIZE, evaluate_laws, spencer_core, spencer_rates
from cargoride.solver.compiler import VectorisingCompiler
from cargoride.solver.fma import fma
from cargoride.solver.metrics_layout import (
    M_CURRENT_SQUARES,
    M_DAMPER_STROKE,
    M_LIFT_OFF,
    M_PEAK_FORCE,
    M_PEAK_STROKE,
    M_TYRE_EXTENSION,
    N_METRICS_FIXED,
    PALLET_COORDINATES,
)
from cargoride.vehicle.assembly import N_DOF

N_DAMPER = 4
N_STATE = 2 * N_DOF + 3 * N_DAMPER
N_RECORD = N_STATE + N_DAMPER  # a recorded sample: the state, then each damper's held command
Y0, Z0, U0 = 2 * N_DOF, 2 * N_DOF + N_DAMPER, 2 * N_DOF + 2 * N_DAMPER
N_LIN = 2 * N_DOF + 8  # columns of lin: q, v, h (4), h' (4)
N_COLUMNS = N_LIN + N_DAMPER  # columns of [lin, M^-1 J_d^T]: q, v, h, h', -F
N_LAWS = 7
CACHE = 12  # work[CACHE + 8 k] = current of damper k, then its 7 evaluated parameters
COMMAND = CACHE + N_DAMPER * (1 + N_LAWS)  # work[COMMAND + k] = held command of damper k
N_SENSORS = len(SENSOR_NAMES)
SAMPLE = COMMAND + N_DAMPER  # work[SAMPLE] = controller samples taken so far
FILTERS = SAMPLE + 1  # work[FILTERS + N_SENSORS k + s] = low-pass state of sensor s, damper k
LAW_OUTPUT = FILTERS + N_DAMPER * N_SENSORS  # work[LAW_OUTPUT + k] = law's command, unlimited
IDEAL = LAW_OUTPUT + N_DAMPER  # work[IDEAL + k] = 1 if damper k's sensors are ideal
WORK_SIZE = IDEAL + N_DAMPER  # then the delay buffers (RING), if any
RING = WORK_SIZE  # work[RING + (N_SENSORS k + s) L + n % L]: sensor s of damper k at sample n
# Control laws by id (the order of cargoride.control.LAWS)
LAW_CONSTANT, LAW_SKYHOOK, LAW_SKYHOOK_CONTINUOUS, LAW_GROUNDHOOK = 0.0, 1.0, 2.0, 3.0
LAW_HYBRID, LAW_ADD, LAW_SH_ADD = 4.0, 5.0, 6.0
LAW_CLIPPED_OPTIMAL, LAW_FORCE_TRACKING, LAW_SCHEDULE = 7.0, 8.0, 9.0
C_SENSORS = N_LAW_PARAMETERS + 2 * N_DOF  # after the law, the pallet's and chassis' mount rows
C_SLEW = C_SENSORS + N_SENSORS * N_SENSOR_PARAMETERS  # largest command change per sample [A]
C_SEED = C_SLEW + 1  # the noise seed
C_RING = C_SLEW + 2  # length L of each sensor's delay buffer (0: no delay)
C_GAINS = C_SENSORS + N_CONTROLLER_PARAMETERS  # the LQR's gains on [q, v] (desired force)
N_CONTROL = C_GAINS + 2 * N_DOF
SENSOR_V_S, SENSOR_V_U, SENSOR_A_S, SENSOR_V_REL, SENSOR_STROKE, SENSOR_FORCE = range(6)
GOLDEN = np.uint64(0x9E3779B97F4A7C15)  # 2^64 / golden ratio, splitmix64's increment

# Layout of the flat system vector. Scalars first, then offsets of the blocks that follow.
S_ROAD_KIND, S_SPEED, S_START = 0, 1, 2
S_OFFSETS = 3  # 4 wheel distance offsets [m]
S_TRACKS = 7  # 4 track indices (0 left, 1 right)
S_ROAD_PARAMS = 11  # 3 road parameters (a spline's third: 1 / knot spacing)
S_N_SEGMENTS = 14  # spline segments per track
S_LIN = 15  # offset of [lin, M^-1 J_d^T] transposed, (N_LIN + 4, N_DOF)
S_JD = 16  # offset of the damper rows J_d, (4, N_DOF)
S_DAMPERS = 17  # offset of the packed dampers, (4, PACK_SIZE)
S_COMMAND = 18  # offset of the commanded currents, (4,)
S_TABLE = 19  # offset of the spline table, (2, n_segments, 4)
S_TYRES = 20  # offset of the static tyre loads [N] (4,), then the tyre stiffness [N/m]
S_CONTROL = 21  # offset of the control laws, (4, N_CONTROL)
S_PERIOD = 22  # controller sample period [s]; 0 when every law is constant
S_HEADER = 23
# Unsigned offsets for indexing the system vector in the hot loops (see rhs).
U1, U2, U3, U4, U5, U6, U7, U8, U9 = (np.uint64(i) for i in range(1, 10))
U_DOF = np.uint64(N_DOF)
U_PACK = np.uint64(PACK_SIZE)


@njit(cache=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def new_work(system):
    """Scratch space for :func:`rhs` with an empty parameter cache, the commands at their
    constant (or initial) values, no controller sample taken, the sensors' low-pass states
    unset (NaN), which dampers' sensors are all ideal (no noise, low-pass or delay: their
    samples skip :func:`sense`), and room for the delay buffers."""
    control = int(system[S_CONTROL])
    ring = int(system[control + C_RING])
    work = np.zeros(WORK_SIZE + N_DAMPER * N_SENSORS * ring)
    command = int(system[S_COMMAND])
    for k in range(N_DAMPER):
        work[CACHE + 8 * k] = np.nan
        work[COMMAND + k] = system[command + k]
        work[LAW_OUTPUT + k] = system[command + k]
        ideal = 1.0
        for sensor in range(N_SENSORS):
            p = control + k * N_CONTROL + C_SENSORS + N_SENSOR_PARAMETERS * sensor
            if system[p] < 1.0 or system[p + 1] > 0.0 or system[p + 2] > 0.0:
                ideal = 0.0
        work[IDEAL + k] = ideal
    for i in range(N_DAMPER * N_SENSORS):
        work[FILTERS + i] = np.nan
    return work


@njit(cache=True, inline="always", error_model="numpy")
def _mix(z):
    """splitmix64's finaliser (Steele, Lea, Flood 2014): a bijection of 64-bit words."""
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@njit(cache=True, error_model="numpy")
def noise_normal(seed, stream, sample):
    """A standard normal number for ``(seed, stream, sample)``, the same whatever ran before.

    Counter-based: two splitmix64 words of the key give two uniforms in (0, 1], turned into a
    normal by Box-Muller (``sqrt(-2 ln u1) cos(2 pi u2)``), so that a sensor's noise at a
    sample depends on nothing but its seed, stream (damper and sensor) and sample index:
    bit-identical across runs, threads, batches and single runs.
    """
    key = _mix(_mix(np.uint64(seed) + GOLDEN) + np.uint64(stream) * GOLDEN)
    z1 = _mix(key + np.uint64(2 * sample + 1) * GOLDEN)
    z2 = _mix(key + np.uint64(2 * sample + 2) * GOLDEN)
    u1 = (float(z1 >> np.uint64(11)) + 1.0) * 2.0**-53
    u2 = float(z2 >> np.uint64(11)) * 2.0**-53
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@njit(cache=True, error_model="numpy")
def sense(system, c, work, k, sensor, value, sample):
    """What sensor ``sensor`` (``SENSOR_*``) of damper ``k`` reports at controller sample
    ``sample`` for the true ``value``: plus seeded noise, through the first-order low-pass,
    then delayed by whole samples (the first sample's value before the delay has passed).
    ``c`` is the damper's row in the control block; the filter and the delay buffer live in
    ``work``. An ideal sensor returns ``value`` itself."""
    p = c + C_SENSORS + N_SENSOR_PARAMETERS * sensor
    a = system[p]
    delay = int(system[p + 1])
    std = system[p + 2]
    stream = N_SENSORS * k + sensor
    if std > 0.0:
        value += std * noise_normal(int(system[c + C_SEED]), stream, sample)
    if a < 1.0:
        f = FILTERS + stream
        if work[f] != work[f]:  # the first sample: the filter starts at rest on it
            work[f] = value
        else:
            work[f] += a * (value - work[f])
        value = work[f]
    if delay > 0:
        length = int(system[c + C_RING])
        base = RING + stream * length
        if sample == 0:
            for i in range(length):
                work[base + i] = value
        work[base + sample % length] = value
        value = work[base + (sample - delay) % length]
    return value


@njit(cache=True, inline="always", error_model="numpy")
def law_command(
    law, i_max, c_sky, f_ref, alpha, crossover, v_s, v_u, a_s, v_rel, stroke, force, desired,
    computed,
):  # fmt: skip
    """The command [A] of one control law (``LAW_*``) from what its sensors measure: the
    pallet's absolute velocity ``v_s`` [m/s] and acceleration ``a_s`` [m/s^2] at the mount,
    the chassis' velocity ``v_u`` [m/s] there, the extension rate ``v_rel`` [m/s] and
    extension ``stroke`` [m], and the damper force ``force`` [N] (tension positive); for the
    laws that follow a desired force, that force ``desired`` [N]; ``computed`` [A], the
    command a law takes from the model or a table: the current at which the damper model gives
    the desired force (``force_tracking``, :func:`track_force`) or the schedule's
    (``schedule``, :func:`scheduled`). Definitions and sources: :mod:`cargoride.control`.
    Adding a law is one branch here."""
    if law == LAW_SKYHOOK:
        return i_max if v_s * v_rel >= 0.0 else 0.0
    if law == LAW_SKYHOOK_CONTINUOUS:
        if v_s * v_rel >= 0.0:
            return min(max(c_sky * abs(v_s) / f_ref * i_max, 0.0), i_max)
        return 0.0
    if law == LAW_GROUNDHOOK:
        return i_max if -v_u * v_rel >= 0.0 else 0.0
    if law == LAW_HYBRID:
        sigma = alpha * v_s - (1.0 - alpha) * v_u
        return i_max if sigma * v_rel >= 0.0 else 0.0
    if law == LAW_ADD:
        return i_max if a_s * v_rel > 0.0 else 0.0
    if law == LAW_SH_ADD:
        if a_s * a_s - crossover * crossover * v_s * v_s <= 0.0:
            return i_max if v_s * v_rel >= 0.0 else 0.0
        return i_max if a_s * v_rel > 0.0 else 0.0
    if law == LAW_CLIPPED_OPTIMAL:
        return i_max if (desired - force) * force > 0.0 else 0.0
    if law == LAW_FORCE_TRACKING or law == LAW_SCHEDULE:
        return min(max(computed, 0.0), i_max)
    return 0.0


@njit(cache=True, error_model="numpy")
def scheduled(system, t):
    """The schedule's current [A] at ``t`` [s]: linear between its points, its first and last
    value before and after them (the table after the four control rows)."""
    s = int(system[S_CONTROL]) + N_DAMPER * N_CONTROL
    n = int(system[s])
    times = s + 1
    values = s + 1 + n
    if t <= system[times]:
        return system[values]
    if t >= system[times + n - 1]:
        return system[values + n - 1]
    low, high = 0, n - 1  # system[times + low] < t < system[times + high]
    while high - low > 1:
        mid = (low + high) // 2
        if system[times + mid] <= t:
            low = mid
        else:
            high = mid
    share = (t - system[times + low]) / (system[times + high] - system[times + low])
    return system[values + low] + share * (system[values + high] - system[values + low])


@njit(cache=True, error_model="numpy")
def track_force(p, desired, i_max, x, x_dot, y, z):
    """The input in ``[0, i_max]`` at which packed damper ``p`` gives the force ``desired``
    [N] at extension ``x`` [m], rate ``x_dot`` [m/s] and internal states ``y``, ``z`` held:
    bisection on a bracket (to 1e-9 of ``i_max``), else the bound whose force is nearer."""
    low, high = 0.0, i_max
    f_low = spencer_rates(p, x, x_dot, y, z, low)[0] - desired
    f_high = spencer_rates(p, x, x_dot, y, z, high)[0] - desired
    if f_low * f_high > 0.0 or f_low != f_low or f_high != f_high:
        return low if abs(f_low) <= abs(f_high) else high
    if f_low == 0.0:
        return low
    for _ in range(64):
        if high - low <= 1e-9 * i_max:
            break
        mid = 0.5 * (low + high)
        f_mid = spencer_rates(p, x, x_dot, y, z, mid)[0] - desired
        if f_mid == 0.0:
            return mid
        if (f_mid < 0.0) == (f_low < 0.0):
            low, f_low = mid, f_mid
        else:
            high = mid
    return 0.5 * (low + high)


@njit(cache=True, error_model="numpy")
def laws_need_rates(system):
    """Whether a damper's law reads the rates or the damper forces at a sample (``add`` and
    ``sh_add`` the pallet's acceleration, ``clipped_optimal`` the measured force): only then
    does a sample inside a step cost a right-hand side (:func:`sample_laws`)."""
    control = int(system[S_CONTROL])
    for k in range(N_DAMPER):
        law = system[control + k * N_CONTROL]
        if law == LAW_ADD or law == LAW_SH_ADD or law == LAW_CLIPPED_OPTIMAL:
            return True
    return False


@njit(cache=True, error_model="numpy")
def sample_laws(x, dx, system, work, commands):
    """Take the next controller sample at state ``x``: the control laws on what the sensors
    measure (:func:`sense`, whose filters and delay buffers advance by one sample), each
    command's change limited to the slew limit, into ``commands[:4]`` without holding them,
    and the laws' outputs before that limit into ``commands[4:8]``.
    ``dx`` holds the rates at ``x`` and ``work[8:12]`` minus the damper forces there, as the
    right-hand side leaves them; both are read only if :func:`laws_need_rates`. Return whether
    a command differs from the held one (:func:`hold_commands` then holds it)."""
    control = int(system[S_CONTROL])
    dampers = int(system[S_DAMPERS])
    motion = damper_motion(system, x)
    sample = int(work[SAMPLE])
    work[SAMPLE] = sample + 1
    changed = False
    for k in range(N_DAMPER):
        c = control + k * N_CONTROL
        law = system[c]
        held = work[COMMAND + k]
        commands[k] = held
        commands[N_DAMPER + k] = work[LAW_OUTPUT + k]
        if law == LAW_CONSTANT:
            continue
        desired = computed = 0.0
        if law == LAW_SCHEDULE:
            computed = scheduled(system, sample * system[S_PERIOD])
        if law == LAW_CLIPPED_OPTIMAL or law == LAW_FORCE_TRACKING:
            for j in range(2 * N_DOF):
                desired -= system[c + C_GAINS + j] * x[j]
        if law == LAW_FORCE_TRACKING:
            p = dampers + k * PACK_SIZE
            computed = track_force(
                system[p : p + PACK_SIZE],
                desired,
                system[c + 1],
                motion[k],
                motion[4 + k],
                x[Y0 + k],
                x[Z0 + k],
            )
        v_s = v_u = a_s = 0.0
        rows = np.uint64(c + N_LAW_PARAMETERS)  # unsigned offsets (see rhs)
        for j in range(N_DOF):
            i = np.uint64(j)
            pallet = system[rows + i]
            v_s += pallet * x[U_DOF + i]
            a_s += pallet * dx[U_DOF + i]
            v_u += system[rows + U_DOF + i] * x[U_DOF + i]
        v_rel, stroke, force = motion[4 + k], motion[k], -work[8 + k]
        if work[IDEAL + k] == 0.0:  # what the sensors report (an ideal one the value itself)
            v_s = sense(system, c, work, k, SENSOR_V_S, v_s, sample)
            v_u = sense(system, c, work, k, SENSOR_V_U, v_u, sample)
            a_s = sense(system, c, work, k, SENSOR_A_S, a_s, sample)
            v_rel = sense(system, c, work, k, SENSOR_V_REL, v_rel, sample)
            stroke = sense(system, c, work, k, SENSOR_STROKE, stroke, sample)
            force = sense(system, c, work, k, SENSOR_FORCE, force, sample)
        command = law_command(
            law,
            system[c + 1],
            system[c + 2],
            system[c + 3],
            system[c + 4],
            system[c + 5],
            v_s,
            v_u,
            a_s,
            v_rel,
            stroke,
            force,
            desired,
            computed,
        )
        commands[N_DAMPER + k] = command
        step = system[c + C_SLEW]
        commands[k] = min(max(command, held - step), held + step)
        changed |= commands[k] != held
    return changed


@njit(cache=True, error_model="numpy")
def hold_commands(x, system, work, commands):
    """Hold ``commands[:4]`` [A] until the next controller sample (and record the laws'
    unlimited outputs ``commands[4:8]`` for :func:`record_command`); with no coil lag
    (``eta = 0``) the current ``x[U0 + k]`` jumps to its command. The rates at ``x`` change
    with the commands: the caller evaluates the right-hand side again."""
    dampers = int(system[S_DAMPERS])
    for k in range(N_DAMPER):
        work[COMMAND + k] = commands[k]
        work[LAW_OUTPUT + k] = commands[N_DAMPER + k]
        if system[dampers + k * PACK_SIZE + 4] == 0.0:
            x[U0 + k] = commands[k]


@njit(cache=True, inline="always", error_model="numpy")
def record_command(row, work):
    """Write each damper's command [A or V] after the state in a recorded ``row``
    (``row[N_STATE:N_RECORD]``): what its law gave at the last controller sample before the
    row's time (at a sample's own time, the one before it), before the slew limit, or the
    constant command."""
    for k in range(N_DAMPER):
        row[N_STATE + k] = work[LAW_OUTPUT + k]


@njit(cache=True, inline="always", error_model="numpy")
def coil_rate(eta, u, command):
    """Rate of the coil current [A/s], ``-eta (u - I_cmd)``; none without a lag."""
    return -eta * (u - command) if eta > 0.0 else 0.0


@njit(cache=True, inline="always", error_model="numpy")
def track_height(system, track, s):
    """Height [m] and slope dh/ds [-] of one track at distance ``s`` [m]."""
    kind = system[S_ROAD_KIND]
    p0 = system[S_ROAD_PARAMS]
    p1 = system[S_ROAD_PARAMS + 1]
    p2 = system[S_ROAD_PARAMS + 2]
    if kind == 0.0:  # sine: H sin(2 pi s / lambda + phase)
        w = 2.0 * math.pi / p1
        return p0 * math.sin(w * s + p2), p0 * w * math.cos(w * s + p2)
    if kind == 1.0:  # half-sine bump: H, L, leading edge
        if s <= p2 or s >= p2 + p1:
            return 0.0, 0.0
        w = math.pi / p1
        return p0 * math.sin(w * (s - p2)), p0 * w * math.cos(w * (s - p2))
    # cubic spline on a uniform grid: first knot p0, spacing p1, p2 = 1 / p1 (a product, not
    # a division, on the right-hand side's critical path)
    n_seg = int(system[S_N_SEGMENTS])
    i = int(math.floor((s - p0) * p2))
    if i < 0:
        i = 0
    elif i > n_seg - 1:
        i = n_seg - 1
    d = s - (p0 + i * p1)
    o = np.uint64(system[S_TABLE]) + np.uint64((track * n_seg + i) * 4)
    c0 = system[o]
    c1 = system[o + U1]
    c2 = system[o + U2]
    height = fma(fma(fma(c0, d, c1), d, c2), d, system[o + U3])
    return height, fma(fma(3.0 * c0, d, 2.0 * c1), d, c2)


@njit(cache=True, inline="always", error_model="numpy")
def road_inputs(t, system, out):
    """Write heights [m] then rates [m/s] under fl, fr, rl, rr at ``t`` [s] into out[0:8]."""
    speed = system[S_SPEED]
    s0 = system[S_START] + speed * t
    for w in range(4):
        height, slope = track_height(system, int(system[S_TRACKS + w]), s0 + system[S_OFFSETS + w])
        out[w] = height
        out[4 + w] = slope * speed


@njit(cache=True, inline="always", error_model="numpy")
def damper_motion(system, x):
    """Extension [m] and extension rate [m/s] of the four dampers, ``J_d q`` and ``J_d v``."""
    jd = np.uint64(system[S_JD])
    d0 = d1 = d2 = d3 = 0.0
    v0 = v1 = v2 = v3 = 0.0
    # Eight independent sums in registers, unsigned offsets (see rhs).
    for j in range(N_DOF):
        q = x[j]
        v = x[N_DOF + j]
        c = jd + np.uint64(j)
        r0 = system[c]
        r1 = system[c + U_DOF]
        r2 = system[c + U_DOF + U_DOF]
        r3 = system[c + U_DOF + U_DOF + U_DOF]
        d0 = fma(r0, q, d0)
        d1 = fma(r1, q, d1)
        d2 = fma(r2, q, d2)
        d3 = fma(r3, q, d3)
        v0 = fma(r0, v, v0)
        v1 = fma(r1, v, v1)
        v2 = fma(r2, v, v2)
        v3 = fma(r3, v, v3)
    return d0, d1, d2, d3, v0, v1, v2, v3


@njit(cache=True, inline="always", error_model="numpy")
def _column_sums(x, system, work, lin, first, last):
    """Ten sums over the columns ``first .. last - 1`` of ``[lin, M^-1 J_d^T]``."""
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = a8 = a9 = 0.0
    for j in range(first, last):
        xj = x[j] if j < 2 * N_DOF else work[j - 2 * N_DOF]
        c = lin + np.uint64(j * N_DOF)
        a0 = fma(system[c], xj, a0)
        a1 = fma(system[c + U1], xj, a1)
        a2 = fma(system[c + U2], xj, a2)
        a3 = fma(system[c + U3], xj, a3)
        a4 = fma(system[c + U4], xj, a4)
        a5 = fma(system[c + U5], xj, a5)
        a6 = fma(system[c + U6], xj, a6)
        a7 = fma(system[c + U7], xj, a7)
        a8 = fma(system[c + U8], xj, a8)
        a9 = fma(system[c + U9], xj, a9)
    return a0, a1, a2, a3, a4, a5, a6, a7, a8, a9


@njit(cache=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def rhs(t, x, dx, system, work):
    """Write dx/dt of the full model into ``dx``; ``work`` is scratch space of WORK_SIZE.

    After the call ``work[0:8]`` holds the road input and ``work[8:12]`` minus the damper
    forces (the inputs of the last four columns of ``lin``).
    """
    damper_inputs(t, x, dx, system, work)
    # acceleration = lin [q, v, h, h'] + (M^-1 J_d^T) (-F): ten sums kept in registers, over
    # four groups of columns apart, then added: q, v, the road (h, h') and the damper forces.
    # With the SLP vectoriser's packed FMAs one 32-long chain per row is latency-bound, and
    # the integrator calls the right-hand side in a chain (each stage needs the last one's
    # output), so what counts is how soon the sums are done after the road and the forces are:
    # their columns are short chains of their own. Sums in memory (dx) or a row-wise dot
    # product are several times slower. The offsets are unsigned: numba then emits no
    # negative-index wraparound for them, and the right-hand side costs about half as much.
    lin = np.uint64(system[S_LIN])
    a0, a1, a2, a3, a4, a5, a6, a7, a8, a9 = _column_sums(x, system, work, lin, 0, N_DOF)
    b0, b1, b2, b3, b4, b5, b6, b7, b8, b9 = _column_sums(x, system, work, lin, N_DOF, 2 * N_DOF)
    c0, c1, c2, c3, c4, c5, c6, c7, c8, c9 = _column_sums(x, system, work, lin, 2 * N_DOF, N_LIN)
    e0, e1, e2, e3, e4, e5, e6, e7, e8, e9 = _column_sums(x, system, work, lin, N_LIN, N_COLUMNS)
    a0 = (a0 + b0) + (c0 + e0)
    a1 = (a1 + b1) + (c1 + e1)
    a2 = (a2 + b2) + (c2 + e2)
    a3 = (a3 + b3) + (c3 + e3)
    a4 = (a4 + b4) + (c4 + e4)
    a5 = (a5 + b5) + (c5 + e5)
    a6 = (a6 + b6) + (c6 + e6)
    a7 = (a7 + b7) + (c7 + e7)
    a8 = (a8 + b8) + (c8 + e8)
    a9 = (a9 + b9) + (c9 + e9)
    for i in range(N_DOF):
        dx[i] = x[N_DOF + i]
    dx[10] = a0
    dx[11] = a1
    dx[12] = a2
    dx[13] = a3
    dx[14] = a4
    dx[15] = a5
    dx[16] = a6
    dx[17] = a7
    dx[18] = a8
    dx[19] = a9


@njit(cache=True, inline="always", error_model="numpy")
def damper_inputs(t, x, dx, system, work):
    """The first half of :func:`rhs`: the road input into ``work[0:8]``, minus the damper
    forces into ``work[8:12]`` and the rates of the dampers' internal states and currents into
    ``dx[20:32]``."""
    road_inputs(t, system, work)
    dampers = int(system[S_DAMPERS])
    d0, d1, d2, d3, v0, v1, v2, v3 = damper_motion(system, x)
    for k in range(N_DAMPER):
        if k == 0:
            d, dd = d0, v0
        elif k == 1:
            d, dd = d1, v1
        elif k == 2:
            d, dd = d2, v2
        else:
            d, dd = d3, v3
        p = np.uint64(dampers + k * PACK_SIZE)
        u = x[U0 + k]
        u_eff = min(max(u, 0.0), system[p + U5])
        o = CACHE + 8 * k
        if work[o] != u_eff:
            evaluate_laws(system[p : p + U_PACK], u_eff, work, o)
        f, y_dot, z_dot = spencer_core(
            system[p],
            system[p + U1],
            system[p + U2],
            system[p + U3],
            work[o + 1],
            work[o + 2],
            work[o + 3],
            work[o + 4],
            work[o + 5],
            work[o + 6],
            work[o + 7],
            d,
            dd,
            x[Y0 + k],
            x[Z0 + k],
        )
        work[8 + k] = -f
        dx[Y0 + k] = y_dot
        dx[Z0 + k] = z_dot
        dx[U0 + k] = coil_rate(system[p + U4], u, work[COMMAND + k])


@njit(cache=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def outputs(t_out, x_out, system, acc, force, stroke, velocity, h_out, hd_out):
    """Derived channels at every output sample: accelerations, damper force, stroke, velocity.

    Fills ``acc`` (n, 10) [m/s^2, rad/s^2], ``force`` (n, 4) [N] (tension positive),
    ``stroke`` (n, 4) [m] (extension positive), ``velocity`` (n, 4) [m/s] and the road
    ``h_out``, ``hd_out`` (n, 4) [m, m/s].
    """
    dx = np.empty(N_STATE)
    work = new_work(system)
    for n in range(t_out.shape[0]):
        x = x_out[n]
        rhs(t_out[n], x, dx, system, work)
        for i in range(N_DOF):
            acc[n, i] = dx[N_DOF + i]
        for w in range(4):
            h_out[n, w] = work[w]
            hd_out[n, w] = work[4 + w]
        motion = damper_motion(system, x)
        for k in range(N_DAMPER):
            force[n, k] = -work[8 + k]
            stroke[n, k] = motion[k]
            velocity[n, k] = motion[4 + k]


@njit(cache=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def road_history(t_out, system, h_out, hd_out):
    """Road heights [m] and rates [m/s] under the four wheels at ``t_out`` [s]."""
    road = np.empty(8)
    for n in range(t_out.shape[0]):
        road_inputs(t_out[n], system, road)
        for w in range(4):
            h_out[n, w] = road[w]
            hd_out[n, w] = road[4 + w]


@njit(cache=True, error_model="numpy", pipeline_class=VectorisingCompiler)
def accumulate_metrics(
    t_block, x_block, n, first_sample, system, item_rows, n_items, metrics, accelerations=None
):
    """Add ``n`` samples to running peaks and sums of squares (``metrics``, updated in place).

    ``first_sample`` is the index of the block's first sample in the whole record. Layout of
    ``metrics`` (from :func:`new_metrics`): peak and sum of squares of pallet heave [m], pitch
    and roll [rad]; peak |damper stroke| [m]; peak |damper force| [N]; peak |stroke| of each
    damper [m]; the largest extension ``x_wheel - h`` of each tyre from its static compression
    [m]; the first sample at which each tyre's force ``static load - kt (x_wheel - h)`` would be
    tensile (inf if none); the sum of squares of each damper's input ``u`` [A^2 or V^2] (the
    coil power's ``I^2``); then for each of the ``n_items`` rows of ``item_rows`` (n_rows, 10)
    the peak and sum of squares of its product with the generalised accelerations: an item's
    acceleration along x, y, z [m/s^2] (:func:`cargoride.cargo.kinematics.axis_rows`). An RMS
    is ``sqrt(sum of squares / samples)``. With ``accelerations`` (n_samples, 10), row
    ``first_sample + s`` receives the generalised accelerations q'' of sample ``s`` [m/s^2,
    rad/s^2], the numbers of :func:`outputs`' ``acc`` (the same right-hand side call).
    """
    dx = np.empty(N_STATE)
    work = new_work(system)
    tyres = int(system[S_TYRES])
    kt = system[tyres + 4]
    for s in range(n):
        x = x_block[s]
        rhs(t_block[s], x, dx, system, work)  # accelerations, road input and damper forces
        for c in range(3):
            value = x[PALLET_COORDINATES[c]]
            metrics[2 * c] = max(metrics[2 * c], abs(value))
            metrics[2 * c + 1] += value * value
        motion = damper_motion(system, x)
        for k in range(N_DAMPER):
            metrics[M_PEAK_STROKE] = max(metrics[M_PEAK_STROKE], abs(motion[k]))
            metrics[M_PEAK_FORCE] = max(metrics[M_PEAK_FORCE], abs(work[8 + k]))
            metrics[M_DAMPER_STROKE + k] = max(metrics[M_DAMPER_STROKE + k], abs(motion[k]))
            metrics[M_CURRENT_SQUARES + k] += x[U0 + k] * x[U0 + k]
        for w in range(4):  # the wheels' heave z_fl .. z_rr are states 0..3, h is in work[0:4]
            extension = x[w] - work[w]
            metrics[M_TYRE_EXTENSION + w] = max(metrics[M_TYRE_EXTENSION + w], extension)
            if system[tyres + w] - kt * extension < 0.0:
                metrics[M_LIFT_OFF + w] = min(metrics[M_LIFT_OFF + w], first_sample + s)
        for i in range(n_items):
            a = 0.0
            for j in range(N_DOF):
                a += item_rows[i, j] * dx[N_DOF + j]
            o = N_METRICS_FIXED + 2 * i
            metrics[o] = max(metrics[o], abs(a))
            metrics[o + 1] += a * a
        if accelerations is not None:
            for j in range(N_DOF):
                accelerations[first_sample + s, j] = dx[N_DOF + j]
