"""Which linear limit describes the MR-damped secondary suspension: dampers removed or locked.

The damper is replaced by the viscous damper that dissipates the same energy per cycle of a
harmonic stroke, ``c_eq = E / (pi omega X^2)`` (equivalent viscous damping, e.g. Chopra, *Dynamics
of Structures*, ch. 3), and compared with the critical damping of one corner,
``2 sqrt(k m)`` (``k`` one secondary spring, ``m`` a quarter of the loaded pallet). A damping
ratio above 1 means the damper resists the stroke more than the spring does, so that the pallet
moves with the chassis: "dampers locked" is the closer limit. Below :data:`LIGHT` the pallet
rides on its springs: "dampers removed". In between neither limit describes it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cargoride.damper.spencer import harmonic_force, loop_energy
from cargoride.vehicle.assembly import VehicleModel

LIGHT = 0.3
"""Damping ratio below which the "dampers removed" modes describe the suspension. [-]"""


@dataclass(frozen=True)
class Locking:
    """The equivalent damping ratio of one secondary corner and the limit it points to.

    Parameters
    ----------
    damping_ratio : ``c_eq / (2 sqrt(k m))``. [-]
    equivalent_damping : ``c_eq`` of the damper. [N s/m]
    critical_damping : ``2 sqrt(k m)`` of one corner. [N s/m]
    frequency, amplitude, current : the harmonic stroke it was measured with. [Hz, m, A]
    limit : ``"locked"``, ``"removed"`` or ``"neither"``.
    """

    damping_ratio: float
    equivalent_damping: float
    critical_damping: float
    frequency: float
    amplitude: float
    current: float
    limit: str


def locking(model: VehicleModel, current: float, frequency: float, amplitude: float) -> Locking:
    """The equivalent damping ratio of the first secondary damper at ``current`` [A] on a stroke
    of ``amplitude`` [m] at ``frequency`` [Hz] (e.g. the pallet's heave mode, dampers removed)."""
    damper = model.dampers[0]
    t, x, _, force = harmonic_force(damper, frequency, amplitude, current, cycles=3.0)
    last = t >= t[-1] - 1.0 / frequency
    energy = loop_energy(x[last], force[last])
    omega = 2.0 * math.pi * frequency
    equivalent = energy / (math.pi * omega * amplitude**2)
    stiffness = float(np.mean(model.config.secondary.spring_stiffness))
    critical = 2.0 * math.sqrt(stiffness * model.pallet_mass.mass / 4.0)
    ratio = equivalent / critical
    limit = "locked" if ratio >= 1.0 else ("removed" if ratio <= LIGHT else "neither")
    return Locking(ratio, equivalent, critical, frequency, amplitude, current, limit)


def locking_at_zero_current(model: VehicleModel, amplitude: float = 0.015) -> Locking:
    """:func:`locking` at 0 A on a stroke of ``amplitude`` [m] (default +-15 mm, the paper's
    damper test) at the pallet's heave frequency with the dampers removed: whether the damper
    holds the pallet to the chassis even with the coil off.

    Parameters
    ----------
    model : the assembled model.
    amplitude : the stroke amplitude. [m]

    Returns
    -------
    Locking
        ``limit == "locked"`` when the pallet moves with the chassis at 0 A.
    """
    heave = float(model.modes("removed").frequencies[0])
    return locking(model, 0.0, heave, amplitude)


def locking_warning(verdict: Locking, force_scale: float = 1.0) -> str | None:
    """The warning for a damper that locks the pallet at 0 A (None if it does not).

    Parameters
    ----------
    verdict : the verdict of :func:`locking_at_zero_current`.
    force_scale : the force scale the verdict's dampers already have (``[damper]
        force_scale``): the damping ratio is proportional to it, so the scale suggested for
        a ratio of 0.5 is ``force_scale * 0.5 / ratio``. [-]

    Returns
    -------
    str or None
    """
    if verdict.limit != "locked":
        return None
    return (
        f"the dampers lock the pallet to the chassis even at 0 A: equivalent damping "
        f"{verdict.equivalent_damping:.3g} N s/m on a +-{1e3 * verdict.amplitude:g} mm stroke at "
        f"{verdict.frequency:.2f} Hz is {verdict.damping_ratio:.2f} times the critical damping "
        f"of a corner; the suspension cannot isolate at any current ([damper] force_scale "
        f"= {force_scale * 0.5 / verdict.damping_ratio:.2g} instead of {force_scale:.4g} gives "
        f"a damping ratio of 0.5)"
    )


__all__ = ["LIGHT", "Locking", "locking", "locking_at_zero_current", "locking_warning"]
