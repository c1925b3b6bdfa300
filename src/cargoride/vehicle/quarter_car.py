"""Lumped validation cars: the quarter car and the three-mass car, embedded in the 10-DOF layout.

A :class:`QuarterCar` is a sprung mass on a spring and one MR damper over an unsprung mass on
a tyre; a :class:`ThreeMassCar` adds the pallet's secondary suspension (wheel, chassis and
pallet: primary spring and damper, secondary spring and one MR damper), the smallest model of
a secondary suspension. Both assemble into a :class:`LumpedModel` whose matrices have the
shape of the truck's (10 coordinates, 4 damper rows, 4 road inputs): the wheel is coordinate
``z_fl``, the chassis ``z_c`` and the sprung mass or pallet ``z_p``. The other coordinates get
a unit mass and no element and the three other dampers an idle dashpot on a zero row, so they
stay at rest. The compiled kernel, the road, the control laws and the integrator of the truck
then run the lumped car unchanged (docs/quarter_car.md).

Equations (sprung ``s``, unsprung ``u``, extension ``x = z_s - z_u``, damper tension ``F``)::

    m_s z_s'' = -k_s x - c_s x' - F
    m_u z_u'' =  k_s x + c_s x' + F - k_t (z_u - h) - c_t (z_u' - h')
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Literal

import numpy as np

from cargoride.damper.spencer import CurrentLaw, SpencerDamper
from cargoride.errors import InputError, check_range
from cargoride.vehicle.assembly import CHASSIS, GRAVITY, N_DOF, PALLET, VehicleModel
from cargoride.vehicle.parameters import (
    MAX_DAMPING,
    MAX_MASS,
    MAX_STIFFNESS,
    _Validated,
    check_up_to,
)

WHEEL_INDEX = 0  # z_fl
IDLE_MASS = 1.0  # [kg] of each coordinate a lumped car does not use


def idle_damper(damper: SpencerDamper) -> SpencerDamper:
    """A dashpot of no force with ``damper``'s input range and coil lag: the three dampers a
    lumped car does not use (their rows are zero)."""
    return SpencerDamper(
        kind="dashpot",
        c0=CurrentLaw.constant(0.0),
        max_input=damper.max_input,
        eta=damper.eta,
        input_name=damper.input_name,
        provenance="idle (a lumped car has one damper)",
    )


@dataclass(frozen=True)
class QuarterCar(_Validated):
    """A quarter car: sprung mass, suspension spring and one MR damper, unsprung mass, tyre.

    Parameters
    ----------
    damper : the MR damper between the sprung and the unsprung mass.
    sprung_mass : the body's share carried by this wheel. [kg]
    unsprung_mass : wheel, hub and axle share. [kg]
    spring_stiffness : suspension spring. [N/m]
    spring_damping : passive viscous damping parallel to the MR damper. [N s/m]
    tyre_stiffness : vertical tyre stiffness. [N/m]
    tyre_damping : vertical tyre damping. [N s/m]
    damper_mount : ``"suspension"`` (between the masses), or ``"sky"``: between the sprung
        mass and the inertial frame, Karnopp's ideal skyhook, a device no car has (for tests of
        the control plumbing against the closed form of an active skyhook).
    name : a label.
    """

    damper: SpencerDamper
    sprung_mass: float = 320.0
    unsprung_mass: float = 40.0
    spring_stiffness: float = 22_000.0
    spring_damping: float = 0.0
    tyre_stiffness: float = 190_000.0
    tyre_damping: float = 0.0
    damper_mount: Literal["suspension", "sky"] = "suspension"
    name: str = "quarter car"

    coordinates = ("z_u", "z_s")

    def __post_init__(self) -> None:
        _check_car(self, "quarter_car")
        if self.damper_mount not in ("suspension", "sky"):
            raise InputError("quarter_car.damper_mount", self.damper_mount, "suspension or sky")

    def assemble(self) -> LumpedModel:
        """The car in the 10-DOF layout (module docstring).

        Returns
        -------
        LumpedModel
            Its matrices, damper rows and dampers.
        """
        u, s = WHEEL_INDEX, PALLET
        row = _row(s) - (_row(u) if self.damper_mount == "suspension" else 0.0)
        return _lumped(
            self.name,
            {"z_u": u, "z_s": s},
            {u: self.unsprung_mass, s: self.sprung_mass},
            [(_row(s) - _row(u), self.spring_stiffness, self.spring_damping)],
            (self.tyre_stiffness, self.tyre_damping),
            row,
            self.damper,
        )


@dataclass(frozen=True)
class ThreeMassCar(_Validated):
    """Wheel, chassis and pallet in a column: the smallest model of a secondary suspension.

    Parameters
    ----------
    damper : the MR damper between chassis and pallet.
    wheel_mass : unsprung mass. [kg]
    chassis_mass : the chassis' share carried by this wheel. [kg]
    pallet_mass : the loaded pallet's share. [kg]
    tyre_stiffness : vertical tyre stiffness. [N/m]
    tyre_damping : vertical tyre damping. [N s/m]
    primary_stiffness : the primary spring, wheel to chassis. [N/m]
    primary_damping : the primary damper, wheel to chassis. [N s/m]
    secondary_stiffness : the secondary spring, chassis to pallet, parallel to the damper. [N/m]
    name : a label.
    """

    damper: SpencerDamper
    wheel_mass: float = 225.0
    chassis_mass: float = 450.0
    pallet_mass: float = 200.0
    tyre_stiffness: float = 75_000.0
    tyre_damping: float = 0.0
    primary_stiffness: float = 25_000.0
    primary_damping: float = 1224.745
    secondary_stiffness: float = 25_000.0
    name: str = "three-mass car"

    coordinates = ("z_w", "z_c", "z_p")

    def __post_init__(self) -> None:
        _check_car(self, "three_mass_car")

    def assemble(self) -> LumpedModel:
        """The car in the 10-DOF layout (module docstring).

        Returns
        -------
        LumpedModel
            Its matrices, damper rows and dampers.
        """
        w, c, p = WHEEL_INDEX, CHASSIS, PALLET
        return _lumped(
            self.name,
            {"z_w": w, "z_c": c, "z_p": p},
            {w: self.wheel_mass, c: self.chassis_mass, p: self.pallet_mass},
            [
                (_row(c) - _row(w), self.primary_stiffness, self.primary_damping),
                (_row(p) - _row(c), self.secondary_stiffness, 0.0),
            ],
            (self.tyre_stiffness, self.tyre_damping),
            _row(p) - _row(c),
            self.damper,
        )


LumpedCar = QuarterCar | ThreeMassCar


@dataclass
class LumpedModel:
    """A lumped car assembled in the truck's 10-DOF layout: what the solver packs.

    Attributes
    ----------
    name : the car's label.
    coordinates : the car's coordinate names -> their index among the 10. [-]
    M, K, C : mass, stiffness and damping of the linear elements (10 x 10). [SI]
    B_k, B_c : road input matrices (10 x 4); only the first road input (fl) is used.
    damper_rows : (4, 10) J rows of the dampers; rows 1..3 are zero.
    dampers : the car's damper, then three idle ones.
    tyre_stiffness : the tyre's vertical stiffness. [N/m]
    notes : remarks carried into a result.
    """

    name: str
    coordinates: dict[str, int]
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    B_k: np.ndarray
    B_c: np.ndarray
    damper_rows: np.ndarray
    dampers: tuple[SpencerDamper, SpencerDamper, SpencerDamper, SpencerDamper]
    tyre_stiffness: float
    notes: list[str] = field(default_factory=list)

    wheelbase = 0.0  # one wheel: the idle ones see the road where it does

    def static_tyre_load(self) -> np.ndarray:
        """Static compressive force of each tyre: the car's weight on the first. [N]"""
        load = np.zeros(4)
        load[0] = float(np.sum([self.M[i, i] for i in self.coordinates.values()])) * GRAVITY
        return load

    def reduced(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The car's own matrices over its coordinates (the idle ones dropped). [SI]

        Returns
        -------
        tuple of numpy.ndarray
            ``(M, K, C, b, j)``: n x n matrices, ``b`` (2, n) the tyre's input columns
            (stiffness, damping) and ``j`` the damper row over the car's coordinates.
        """
        idx = list(self.coordinates.values())
        grid = np.ix_(idx, idx)
        b = np.stack([self.B_k[idx, 0], self.B_c[idx, 0]])
        return self.M[grid], self.K[grid], self.C[grid], b, self.damper_rows[0, idx]

    def transmissibility(self, frequencies: np.ndarray, damper_damping: float = 0.0) -> np.ndarray:
        """Steady-state complex amplitude of each coordinate per unit road amplitude, the MR
        damper replaced by a linear dashpot ``damper_damping`` [N s/m]:
        ``(K - w^2 M + i w (C + c j^T j))^-1 (b_k + i w b_c)``.

        Parameters
        ----------
        frequencies : the road's frequencies. [Hz]
        damper_damping : the damper's linear damping. [N s/m]

        Returns
        -------
        numpy.ndarray
            Complex amplitudes, (n_frequencies, n_coordinates) in :attr:`coordinates` order.
        """
        m, k, c, b, j = self.reduced()
        c = c + damper_damping * np.outer(j, j)
        out = []
        for f in np.atleast_1d(frequencies):
            w = 2.0 * np.pi * f
            out.append(np.linalg.solve(k - w**2 * m + 1j * w * c, b[0] + 1j * w * b[1]))
        return np.array(out)


def _check_car(car: QuarterCar | ThreeMassCar, prefix: str) -> None:
    """Masses and stiffnesses in ``(0, max]``, dampings in ``[0, max]`` (the truck's bounds,
    :mod:`cargoride.vehicle.parameters`), and a :class:`SpencerDamper`."""
    for name in (f.name for f in fields(car)):
        value, field = getattr(car, name), f"{prefix}.{name}"
        if name.endswith("_mass"):
            check_range(field, value, 0.0, MAX_MASS, "kg")
        elif name.endswith("_stiffness"):
            check_range(field, value, 0.0, MAX_STIFFNESS, "N/m")
        elif name.endswith("_damping"):
            check_up_to(field, value, MAX_DAMPING, "N s/m")
    if not isinstance(car.damper, SpencerDamper):
        raise InputError(f"{prefix}.damper", car.damper, "a SpencerDamper")


AssembledModel = VehicleModel | LumpedModel
"""What the solver packs: the truck's model or a lumped car's."""


def _row(index: int) -> np.ndarray:
    row = np.zeros(N_DOF)
    row[index] = 1.0
    return row


def _lumped(
    name: str,
    coordinates: dict[str, int],
    masses: dict[int, float],
    elements: list[tuple[np.ndarray, float, float]],
    tyre: tuple[float, float],
    damper_row: np.ndarray,
    damper: SpencerDamper,
) -> LumpedModel:
    """Assemble ``K = sum k J^T J``, ``C = sum c J^T J`` and the tyre's input on the wheel."""
    m = np.eye(N_DOF) * IDLE_MASS
    for i, mass in masses.items():
        m[i, i] = mass
    k = np.zeros((N_DOF, N_DOF))
    c = np.zeros((N_DOF, N_DOF))
    tyre_row = _row(WHEEL_INDEX)
    for row, stiffness, damping in [*elements, (tyre_row, *tyre)]:
        k += stiffness * np.outer(row, row)
        c += damping * np.outer(row, row)
    b_k = np.zeros((N_DOF, 4))
    b_c = np.zeros((N_DOF, 4))
    b_k[:, 0] = tyre[0] * tyre_row
    b_c[:, 0] = tyre[1] * tyre_row
    rows = np.zeros((4, N_DOF))
    rows[0] = damper_row
    idle = idle_damper(damper)
    return LumpedModel(
        name=name,
        coordinates=coordinates,
        M=m,
        K=k,
        C=c,
        B_k=b_k,
        B_c=b_c,
        damper_rows=rows,
        dampers=(damper, idle, idle, idle),
        tyre_stiffness=tyre[0],
        notes=[f"{name}: a lumped car in the 10-DOF layout (docs/quarter_car.md)"],
    )


__all__ = [
    "AssembledModel",
    "LumpedCar",
    "LumpedModel",
    "QuarterCar",
    "ThreeMassCar",
    "idle_damper",
]
