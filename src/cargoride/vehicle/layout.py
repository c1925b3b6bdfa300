"""Cargo layout -> mass, centre of mass and inertia of the loaded pallet (docs/model.md).

The pallet frame is a uniform thin plate in the deck plane (z = 0); every cargo item is a
uniform box standing on the deck (its centre at z = height / 2). Inertias are taken about the
common centre of mass with the parallel-axis theorem. Positions are relative to the pallet
centre.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cargoride.vehicle.parameters import CargoItem, Pallet


@dataclass(frozen=True)
class MassProperties:
    """Mass properties of a loaded pallet about its own centre of mass.

    Attributes
    ----------
    mass : total mass (frame and cargo). [kg]
    centre : (x, y, z) of the centre of mass relative to the pallet centre on the deck. [m]
    roll_inertia : I_xx. [kg m^2]
    pitch_inertia : I_yy. [kg m^2]
    product_xy : I_xy = sum m (x - x_cm)(y - y_cm). [kg m^2]
    """

    mass: float
    centre: tuple[float, float, float]
    roll_inertia: float
    pitch_inertia: float
    product_xy: float


def mass_properties(
    pallet: Pallet, cargo: tuple[CargoItem, ...] | list[CargoItem]
) -> MassProperties:
    """Mass, centre of mass and inertias of ``pallet`` loaded with ``cargo``.

    Parameters
    ----------
    pallet : the pallet, a thin plate at height 0.
    cargo : the cargo items, boxes standing on the pallet.

    Returns
    -------
    MassProperties
        Total mass [kg], centre of mass [m] relative to the pallet centre, roll and pitch
        inertias and the ``xy`` product of inertia about it [kg m^2].

    Examples
    --------
    >>> p = mass_properties(Pallet(mass=321.0, length=3.04, width=1.22), [])
    >>> round(p.pitch_inertia, 1)  # 321 * 3.04**2 / 12
    247.2
    """
    # Each body: mass, centre (x, y, z), own inertias (Ixx, Iyy) about its centre.
    bodies = [
        (
            pallet.mass,
            (0.0, 0.0, 0.0),
            pallet.mass * pallet.width**2 / 12.0,
            pallet.mass * pallet.length**2 / 12.0,
        )
    ]
    for item in cargo:
        m = item.mass
        bodies.append(
            (
                m,
                (item.x, item.y, 0.5 * item.height),
                m * (item.width**2 + item.height**2) / 12.0,
                m * (item.length**2 + item.height**2) / 12.0,
            )
        )
    masses = np.array([b[0] for b in bodies])
    centres = np.array([b[1] for b in bodies])
    total = float(masses.sum())
    cm = masses @ centres / total
    d = centres - cm
    roll = sum(b[2] for b in bodies) + float(masses @ (d[:, 1] ** 2 + d[:, 2] ** 2))
    pitch = sum(b[3] for b in bodies) + float(masses @ (d[:, 0] ** 2 + d[:, 2] ** 2))
    product = float(masses @ (d[:, 0] * d[:, 1]))
    return MassProperties(total, (float(cm[0]), float(cm[1]), float(cm[2])), roll, pitch, product)
