"""The paper's design condition and the sizing of its damper (seed paper §2, Fig. 2).

The design model (:mod:`cargoride.damper.design`) in the paper's design test: a sinusoid
``x = amplitude sin(2 pi f t)`` of 1 Hz and +-15 mm, in which the damper must give 3000 N at 0 A
and 6500 N at 2 A. :func:`peak_forces` gives the peak force of such a test, :func:`design_test`
its loops (Fig. 2), and :func:`size_to_targets` solves the two dimensions the paper does not give
for the two targets.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from cargoride.damper.design import (
    DamperGeometry,
    FloatArray,
    check_current,
    damper_force,
    viscous_force,
)
from cargoride.errors import InputError, check_positive

# The paper's design condition (§2, Fig. 2): a 1 Hz, +-15 mm sinusoid, and its force targets.
DESIGN_FREQUENCY = 1.0  # [Hz]
DESIGN_AMPLITUDE = 0.015  # [m]
OFF_STATE_TARGET = 3000.0  # [N] at 0 A
ON_STATE_TARGET = 6500.0  # [N] at 2 A
LONGEST_VALVE = 10.0  # the longest active length (and path width) the sizing tries [m]


def peak_forces(
    geometry: DamperGeometry,
    currents: ArrayLike,
    frequency: float = DESIGN_FREQUENCY,
    amplitude: float = DESIGN_AMPLITUDE,
) -> FloatArray:
    """Peak force of a sinusoidal test ``x = amplitude sin(2 pi f t)`` at each current.

    The design force grows with speed, so the peak is the force at the peak speed
    ``2 pi f amplitude``.

    Parameters
    ----------
    geometry : the damper.
    currents : coil currents. [A]
    frequency : test frequency. [Hz]
    amplitude : displacement amplitude. [m]

    Returns
    -------
    Peak force at each current. [N]
    """
    speed = 2.0 * math.pi * check_positive("frequency", frequency)
    speed *= check_positive("amplitude", amplitude)
    return damper_force(speed, np.asarray(currents, dtype=float), geometry)


def design_test(
    geometry: DamperGeometry,
    frequency: float = DESIGN_FREQUENCY,
    amplitude: float = DESIGN_AMPLITUDE,
    currents: ArrayLike = (0.0, 0.5, 1.0, 1.5, 2.0),
    *,
    cycles: float = 2.0,
    sample_rate: float = 1000.0,
) -> xr.Dataset:
    """Simulate the paper's design test (Fig. 2): a sinusoid at several constant currents.

    Parameters
    ----------
    geometry : the damper.
    frequency : test frequency. [Hz]
    amplitude : displacement amplitude. [m]
    currents : coil currents, one loop each. [A]
    cycles : number of cycles. [-]
    sample_rate : samples per second. [1/s]

    Returns
    -------
    Dataset with coordinates ``current`` [A] and ``time`` [s] and variables ``displacement``
    (time) [m], ``velocity`` (time) [m/s] and ``force`` (current, time) [N].
    """
    check_positive("frequency", frequency)
    check_positive("amplitude", amplitude)
    check_positive("cycles", cycles)
    check_positive("sample_rate", sample_rate)
    current = np.atleast_1d(check_current(currents, geometry))
    if current.ndim != 1:
        raise InputError("currents", currents, "a number or a 1-D sequence of currents")
    samples = round(cycles * sample_rate / frequency) + 1
    time = np.arange(samples) / sample_rate
    omega = 2.0 * math.pi * frequency
    displacement = amplitude * np.sin(omega * time)
    velocity = amplitude * omega * np.cos(omega * time)
    force = damper_force(velocity[np.newaxis, :], current[:, np.newaxis], geometry)
    return xr.Dataset(
        {
            "displacement": ("time", displacement, {"units": "m", "long_name": "displacement"}),
            "velocity": ("time", velocity, {"units": "m/s", "long_name": "piston velocity"}),
            "force": (("current", "time"), force, {"units": "N", "long_name": "damper force"}),
        },
        coords={
            "current": ("current", current, {"units": "A", "long_name": "coil current"}),
            "time": ("time", time, {"units": "s", "long_name": "time"}),
        },
        attrs={
            "model": "MR damper design model, seed paper eqs. (1)-(13)",
            "frequency": frequency,
            "amplitude": amplitude,
        },
    )


def size_to_targets(
    geometry: DamperGeometry,
    off_state_force: float = OFF_STATE_TARGET,
    on_state_force: float = ON_STATE_TARGET,
    frequency: float = DESIGN_FREQUENCY,
    amplitude: float = DESIGN_AMPLITUDE,
) -> DamperGeometry:
    """Solve the active length and the magnetic path width for two peak-force targets.

    ``active_length`` is solved for ``off_state_force`` at 0 A (where only the passive force
    acts), then ``magnetic_path_width`` for ``on_state_force`` at ``geometry.max_current``;
    the other fields are kept.

    Parameters
    ----------
    geometry : the damper; its ``active_length`` and ``magnetic_path_width`` are replaced.
    off_state_force : peak force of the sinusoidal test at 0 A. [N]
    on_state_force : peak force at ``geometry.max_current``. [N]
    frequency : test frequency. [Hz]
    amplitude : test amplitude. [m]

    Returns
    -------
    The sized geometry.
    """
    check_positive("off_state_force", off_state_force)
    if not on_state_force > off_state_force:
        raise InputError("on_state_force", on_state_force, f"> off_state_force = {off_state_force}")
    speed = 2.0 * math.pi * check_positive("frequency", frequency)
    speed *= check_positive("amplitude", amplitude)

    def off_state_excess(active_length: float) -> float:
        sized = replace(geometry, active_length=active_length)
        return float(viscous_force(speed, sized)) - off_state_force

    shortest = 1e-3 * geometry.gap
    if off_state_excess(shortest) >= 0.0:
        raise InputError(
            "off_state_force",
            off_state_force,
            f"> {off_state_excess(shortest) + off_state_force:.0f} N, the minor losses alone",
        )
    if off_state_excess(LONGEST_VALVE) < 0.0:
        raise InputError(
            "off_state_force",
            off_state_force,
            f"< {off_state_excess(LONGEST_VALVE) + off_state_force:.0f} N, the force of a "
            f"{LONGEST_VALVE:g} m valve",
        )
    active_length = brentq(off_state_excess, shortest, LONGEST_VALVE, xtol=1e-12)
    geometry = replace(geometry, active_length=active_length)

    def on_state_excess(path_width: float) -> float:
        sized = replace(geometry, magnetic_path_width=path_width)
        return float(damper_force(speed, sized.max_current, sized)) - on_state_force

    narrowest = 1e-3 * geometry.gap
    if on_state_excess(narrowest) < 0.0:
        raise InputError(
            "on_state_force",
            on_state_force,
            f"< {on_state_excess(narrowest) + on_state_force:.0f} N, the force of the "
            "strongest field this coil gives",
        )
    path_width = brentq(on_state_excess, narrowest, LONGEST_VALVE, xtol=1e-12)
    return replace(geometry, magnetic_path_width=path_width)


def size_for_forces(
    geometry: DamperGeometry,
    off_state_force: float,
    on_state_force: float,
    frequency: float = DESIGN_FREQUENCY,
    amplitude: float = DESIGN_AMPLITUDE,
    gap_step: float = 1e-4,
    min_active_length: float = 0.0,
) -> DamperGeometry:
    """The geometry for two peak-force targets, widening the valve gap when it must.

    :func:`size_to_targets` solves the active length and the magnetic path width; a target
    below what the minor losses of ``geometry``'s valve give alone (a damper sized for a much
    lighter load) cannot be met by a shorter valve, so the radial gap ``d`` is widened in steps
    of ``gap_step`` (the bore kept: the piston shrinks to ``D_in - 2 d``, the coil stays the
    same depth below the pole, ``d_c - d`` kept) until it can, and until the solved active
    length is at least ``min_active_length`` (a valve a few millimetres long, not a knife edge).

    Parameters
    ----------
    geometry : the starting damper (its bore, rod, coils, turns and fluid are kept).
    off_state_force : peak force of the sinusoidal test at 0 A. [N]
    on_state_force : peak force at ``geometry.max_current``. [N]
    frequency : test frequency. [Hz]
    amplitude : test amplitude. [m]
    gap_step : the step the gap is widened by. [m]
    min_active_length : the shortest active length accepted. [m]

    Returns
    -------
    DamperGeometry
        The sized geometry.
    """
    check_positive("gap_step", gap_step)
    recess = geometry.coil_gap - geometry.gap
    room = 0.5 * (geometry.bore_diameter - geometry.rod_diameter)
    gap, steps = geometry.gap, 0
    last: InputError | None = None
    while gap + recess < room:
        try:
            trial = replace(
                geometry,
                gap=gap,
                piston_diameter=geometry.bore_diameter - 2.0 * gap,
                coil_gap=gap + recess,
            )
            sized = size_to_targets(trial, off_state_force, on_state_force, frequency, amplitude)
            if sized.active_length >= min_active_length:
                return sized
        except InputError as error:
            if error.field == "turns":  # the coil no longer fits below the wider gap
                break
            if error.field != "off_state_force":
                raise
            last = error
        steps += 1
        gap = round(geometry.gap + steps * gap_step, 12)
    raise InputError(
        "off_state_force",
        off_state_force,
        f"a force this bore reaches with a valve gap up to {room - recess:.4g} m and an active "
        f"length of at least {min_active_length:g} m ({last.allowed if last else 'too long'})",
    )
