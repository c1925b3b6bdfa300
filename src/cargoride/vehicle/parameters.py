"""Parameter objects of the truck, the pallet and its cargo (docs/model.md).

Plain frozen dataclasses in SI units that validate themselves: a value out of range raises
:class:`cargoride.errors.InputError` naming the field, the value and what is allowed.
Positions are plan positions (x forward, y left) in metres; the chassis frame has its origin at
the chassis centre of mass.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from typing import Literal

from cargoride.damper.spencer import SpencerDamper
from cargoride.errors import (
    InputError,
    UnknownNameError,
    check_finite,
    check_non_negative,
    check_range,
)

CORNERS = ("fl", "fr", "rl", "rr")
# Upper bounds far beyond any road vehicle; they keep sums and squares finite.
MAX_MASS = 1e6  # [kg]
MAX_LENGTH = 50.0  # [m]
MAX_STIFFNESS = 1e13  # [N/m]
MAX_DAMPING = 1e8  # [N s/m]
MAX_INERTIA = 1e9  # [kg m^2]
GEOMETRY_MODES = ("layout", "paper-table3")


def check_up_to(field: str, value: float, high: float, unit: str) -> float:
    """Return ``value`` if it is a finite number from 0 to ``high``, else raise InputError.

    Parameters
    ----------
    field : the parameter's name, for the message.
    value : the value given.
    high : the largest value allowed.
    unit : the unit of ``value`` and ``high``.

    Returns
    -------
    float
        ``value``.
    """
    check_non_negative(field, value)
    if value > high:
        raise InputError(field, value, f"a number from 0 to {high:g} {unit}")
    return float(value)


class _Validated:
    """Mixin: ``with_(**changes)`` that names a misspelt field."""

    def with_(self, **changes: object):  # type: ignore[no-untyped-def]
        names = {f.name for f in fields(self)}  # type: ignore[arg-type]
        for key in changes:
            if key not in names:
                raise UnknownNameError(f"{type(self).__name__} field", key, names)
        return replace(self, **changes)  # type: ignore[type-var]


@dataclass(frozen=True)
class Truck(_Validated):
    """The light truck: four wheels on tyres, primary suspension, rigid chassis.

    Parameters
    ----------
    wheel_mass : unsprung mass of one wheel. [kg]
    tyre_stiffness : vertical stiffness of one tyre. [N/m]
    tyre_damping : vertical damping of one tyre. [N s/m]
    primary_stiffness : one primary spring. [N/m]
    primary_damping : one primary damper. [N s/m]
    chassis_mass : primary sprung mass (paper "fs"). [kg]
    front_axle : distance of the front axle ahead of the chassis centre of mass (paper a2). [m]
    rear_axle : distance of the rear axle behind it (paper a1). [m]
    half_track : lateral distance of the wheels from it (paper b1 = b2). [m]
    chassis_pitch_inertia, chassis_roll_inertia : about the centre of mass; ``None`` takes a
        uniform plate over wheelbase x track (an assumption: the paper gives none). [kg m^2]
    """

    wheel_mass: float = 225.0
    tyre_stiffness: float = 75_000.0
    tyre_damping: float = 0.0
    primary_stiffness: float = 25_000.0
    primary_damping: float = 1224.745
    chassis_mass: float = 1800.0
    front_axle: float = 1.52
    rear_axle: float = 2.28
    half_track: float = 0.82
    chassis_pitch_inertia: float | None = None
    chassis_roll_inertia: float | None = None

    def __post_init__(self) -> None:
        for name in ("wheel_mass", "chassis_mass"):
            check_range(f"truck.{name}", getattr(self, name), 0.0, MAX_MASS, "kg")
        for name in ("tyre_stiffness", "primary_stiffness"):
            check_range(f"truck.{name}", getattr(self, name), 0.0, MAX_STIFFNESS, "N/m")
        for name in ("tyre_damping", "primary_damping"):
            check_up_to(f"truck.{name}", getattr(self, name), MAX_DAMPING, "N s/m")
        for name in ("front_axle", "rear_axle", "half_track"):
            check_range(f"truck.{name}", getattr(self, name), 0.0, MAX_LENGTH, "m")
        for name in ("chassis_pitch_inertia", "chassis_roll_inertia"):
            if getattr(self, name) is not None:
                check_range(f"truck.{name}", getattr(self, name), 0.0, MAX_INERTIA, "kg m^2")

    @property
    def wheelbase(self) -> float:
        """Distance between the axles. [m]"""
        return self.front_axle + self.rear_axle

    @property
    def pitch_inertia(self) -> float:
        """Chassis pitch inertia (default: uniform plate, ``m (a1 + a2)^2 / 12``). [kg m^2]"""
        if self.chassis_pitch_inertia is not None:
            return self.chassis_pitch_inertia
        return self.chassis_mass * self.wheelbase**2 / 12.0

    @property
    def roll_inertia(self) -> float:
        """Chassis roll inertia (default: uniform plate, ``m (2 b1)^2 / 12``). [kg m^2]"""
        if self.chassis_roll_inertia is not None:
            return self.chassis_roll_inertia
        return self.chassis_mass * (2.0 * self.half_track) ** 2 / 12.0

    def wheel_positions(self) -> dict[str, tuple[float, float]]:
        """Plan position of each wheel in the chassis frame. [m]"""
        a2, a1, b1 = self.front_axle, self.rear_axle, self.half_track
        return {"fl": (a2, b1), "fr": (a2, -b1), "rl": (-a1, b1), "rr": (-a1, -b1)}


@dataclass(frozen=True)
class CargoItem(_Validated):
    """One cargo item: a uniform box standing on the pallet deck.

    Parameters
    ----------
    name : label used in results (acceleration at the item's position).
    mass : [kg]
    x, y : plan position of the box centre relative to the pallet centre. [m]
    length, width, height : box size along x, y, z; the box centre, where the item's
        acceleration is taken, is ``height / 2`` above the deck. [m]
    fragility : the product's critical acceleration (ASTM D3332), or None. [g]
    cushion_frequency : natural frequency of the product on its cushion
        (:class:`cargoride.cargo.packaging.Cushion`); give ``cushion_damping`` too, or
        neither. [Hz]
    cushion_damping : damping ratio of the cushion, in (0, 1); with ``cushion_frequency``. [-]
    """

    name: str
    mass: float
    x: float = 0.0
    y: float = 0.0
    length: float = 0.5
    width: float = 0.5
    height: float = 0.5
    fragility: float | None = None
    cushion_frequency: float | None = None
    cushion_damping: float | None = None

    def __post_init__(self) -> None:
        if not self.name or not str(self.name).replace("_", "").replace("-", "").isalnum():
            raise InputError("cargo item name", self.name, "a non-empty name of letters, digits, _")
        check_range(f"cargo item {self.name!r} mass", self.mass, 0.0, MAX_MASS, "kg")
        check_finite(f"cargo item {self.name!r} x", self.x)
        check_finite(f"cargo item {self.name!r} y", self.y)
        for name in ("length", "width", "height"):
            check_range(f"cargo item {self.name!r} {name}", getattr(self, name), 0.0, MAX_LENGTH)
        if self.fragility is not None:
            check_range(f"cargo item {self.name!r} fragility", self.fragility, 0.0, 1e4, "g")
        if (self.cushion_frequency is None) != (self.cushion_damping is None):
            raise InputError(
                f"cargo item {self.name!r} cushion",
                f"cushion_frequency={self.cushion_frequency}, "
                f"cushion_damping={self.cushion_damping}",
                "both cushion_frequency [Hz] and cushion_damping [-], or neither",
            )
        if self.cushion_frequency is not None and self.cushion_damping is not None:
            check_range(
                f"cargo item {self.name!r} cushion_frequency", self.cushion_frequency, 0.0, 1e4,
                "Hz",
            )  # fmt: skip
            if not 0.0 < self.cushion_damping < 1.0:
                raise InputError(
                    f"cargo item {self.name!r} cushion_damping",
                    self.cushion_damping,
                    "a damping ratio in (0, 1)",
                )


@dataclass(frozen=True)
class Pallet(_Validated):
    """The pallet frame: a rigid uniform plate carried by the secondary suspension.

    Parameters
    ----------
    mass : frame mass (paper m_ss). [kg]
    length, width : plate size (3.04 m x 1.22 m, the corner spacing of Table 3). [m]
    """

    mass: float = 321.0
    length: float = 3.04
    width: float = 1.22

    def __post_init__(self) -> None:
        check_range("pallet.mass", self.mass, 0.0, MAX_MASS, "kg")
        for name in ("length", "width"):
            check_range(f"pallet.{name}", getattr(self, name), 0.0, MAX_LENGTH, "m")


@dataclass(frozen=True)
class SecondarySuspension(_Validated):
    """Springs and MR dampers between chassis and pallet, one of each at every pallet corner.

    Parameters
    ----------
    corner_front, corner_rear : x of the front/rear corners ahead of/behind the chassis
        centre of mass (paper a4, a3). [m]
    corner_left, corner_right : y of the left/right corners (paper b4, b3). [m]
    spring_stiffness : one secondary spring per corner, in corner order fl, fr, rl, rr. [N/m]
    dampers : the four MR dampers, in corner order.
    """

    dampers: tuple[SpencerDamper, SpencerDamper, SpencerDamper, SpencerDamper]
    corner_front: float = 1.52
    corner_rear: float = 1.52
    corner_left: float = 0.61
    corner_right: float = 0.61
    spring_stiffness: tuple[float, float, float, float] = (25_000.0,) * 4

    def __post_init__(self) -> None:
        for name in ("corner_front", "corner_rear", "corner_left", "corner_right"):
            check_range(f"secondary.{name}", getattr(self, name), 0.0, MAX_LENGTH, "m")
        if len(self.spring_stiffness) != 4:
            raise InputError("secondary.spring_stiffness", self.spring_stiffness, "4 values")
        for corner, k in zip(CORNERS, self.spring_stiffness, strict=True):
            check_range(f"secondary.spring_stiffness[{corner}]", k, 0.0, MAX_STIFFNESS, "N/m")
        if len(self.dampers) != 4 or not all(isinstance(d, SpencerDamper) for d in self.dampers):
            raise InputError("secondary.dampers", self.dampers, "4 SpencerDamper objects")

    def corner_positions(self) -> dict[str, tuple[float, float]]:
        """Plan position of each pallet corner in the chassis frame. [m]"""
        f, r = self.corner_front, -self.corner_rear
        left, right = self.corner_left, -self.corner_right
        return {"fl": (f, left), "fr": (f, right), "rl": (r, left), "rr": (r, right)}

    @property
    def pallet_centre(self) -> tuple[float, float]:
        """Centre of the corner rectangle in the chassis frame. [m]"""
        return (
            0.5 * (self.corner_front - self.corner_rear),
            0.5 * (self.corner_left - self.corner_right),
        )


@dataclass(frozen=True)
class TruckConfiguration(_Validated):
    """Everything the 10-DOF model is assembled from.

    Parameters
    ----------
    truck, pallet, secondary : see their classes.
    cargo : the cargo layout: items on the pallet.
    geometry : ``"layout"`` (pallet centre of mass from the items) or ``"paper-table3"``
        (centre of mass fixed at ``fixed_centre_of_mass``, masses and inertias from the layout:
        no placement of the paper's items reaches its Table 3 centre of mass; docs/model.md).
    fixed_centre_of_mass : plan position in the chassis frame used by ``"paper-table3"``. [m]
    pallet_pitch_inertia, pallet_roll_inertia : overrides of the loaded pallet's inertias about
        its centre of mass; ``None`` computes them from the layout. [kg m^2]
    name : a label.
    """

    truck: Truck
    pallet: Pallet
    secondary: SecondarySuspension
    cargo: tuple[CargoItem, ...] = ()
    geometry: Literal["layout", "paper-table3"] = "layout"
    fixed_centre_of_mass: tuple[float, float] = (-0.76, 0.305)
    pallet_pitch_inertia: float | None = None
    pallet_roll_inertia: float | None = None
    name: str = "custom"
    notes: tuple[str, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        if self.geometry not in GEOMETRY_MODES:
            raise UnknownNameError("geometry", self.geometry, GEOMETRY_MODES)
        names = [item.name for item in self.cargo]
        duplicated = sorted({n for n in names if names.count(n) > 1})
        if duplicated:
            raise InputError("cargo item name", duplicated[0], "unique names within a layout")
        half_l, half_w = 0.5 * self.pallet.length, 0.5 * self.pallet.width
        tol = 1e-9
        for item in self.cargo:
            if (
                abs(item.x) + 0.5 * item.length > half_l + tol
                or abs(item.y) + 0.5 * item.width > half_w + tol
            ):
                raise InputError(
                    f"cargo item {item.name!r} position",
                    (item.x, item.y),
                    f"a box inside the {self.pallet.length} m x {self.pallet.width} m pallet: "
                    f"|x| + length/2 <= {half_l:g} and |y| + width/2 <= {half_w:g}",
                )
        for name in ("pallet_pitch_inertia", "pallet_roll_inertia"):
            if getattr(self, name) is not None:
                check_range(name, getattr(self, name), 0.0, MAX_INERTIA, "kg m^2")
        for v in self.fixed_centre_of_mass:
            check_finite("fixed_centre_of_mass", v)
            if abs(v) > MAX_LENGTH:
                raise InputError(
                    "fixed_centre_of_mass", v, f"a number from -{MAX_LENGTH:g} to {MAX_LENGTH:g} m"
                )

    def with_damper_force_scale(self, scale: float) -> TruckConfiguration:
        """This configuration with every damper's force scaled by ``scale`` for a given motion
        (:meth:`cargoride.damper.spencer.SpencerDamper.force_scaled`): a damper sized for
        another load, with the same current laws' shape.

        Parameters
        ----------
        scale : the force factor, ``0 < scale <= 1000``. [-]

        Returns
        -------
        TruckConfiguration
            The same truck, pallet, springs and cargo with the scaled dampers.
        """
        dampers = tuple(d.force_scaled(scale) for d in self.secondary.dampers)
        return replace(self, secondary=replace(self.secondary, dampers=dampers))  # type: ignore[arg-type]
