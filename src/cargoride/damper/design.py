"""The MR damper design model: seed paper §2, eqs. (1)-(13).

The paper sizes its double-ended damper with a quasi-static model: the force is the sum of a
field-dependent yield force ``F_MR`` (a Bingham plastic in the annular valve between piston and
bore) and a passive force ``F_V`` from the pressure drops of the carrier fluid flowing through
the valve, past the coils and in and out of the valve::

    F_D  = (F_MR + F_V) sgn(v_p)                                  eq. (1)
    F_MR = n A_p dP_MR,   dP_MR = 2 L_a tau_y / d                 eqs. (2), (3)
    tau_y = a1 B^2 + a2 B + a3   (kPa, B in gauss; >= 0)          eq. (4), clamped at 0
    B = mu N I / (2 h)                                            eq. (6)
    F_V = A_p [n (dp_eta + dp_ml + dp_coil) + dp_E]               eqs. (7)-(13)

The force depends on the piston velocity only, so its force-velocity curve has no hysteresis:
the loops it draws (paper Fig. 2) are those of an ideal Bingham damper.

:class:`DamperGeometry` holds what the paper's Table 1 gives; the dimensions it does not give
(rod diameter, active length, turns, the fluid's permeability) are assumptions, made and
documented in
:func:`cargoride.presets.paper_damper.paper_geometry`.
Everything is SI inside; the paper's units (kPa, gauss) appear only inside :func:`yield_stress`.
The paper's design test and the sizing to its force targets: :mod:`cargoride.damper.sizing`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cargoride.errors import InputError, check_finite, check_positive

VACUUM_PERMEABILITY = 4e-7 * math.pi  # [H/m]
GAUSS_PER_TESLA = 1e4
PASCAL_PER_KILOPASCAL = 1e3

LAMINAR_REYNOLDS = 2300.0
TURBULENT_REYNOLDS = 4000.0

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, kw_only=True)
class DamperGeometry:
    """Dimensions and fluid of a double-ended MR damper with an annular valve (SI units).

    Defaults are the paper's Table 1 and eq. (4); the other fields have no default because the
    paper does not give them:
    :func:`cargoride.presets.paper_damper.paper_geometry` supplies them.

    Parameters
    ----------
    bore_diameter : inner diameter of the hydraulic cylinder, ``D_in``. [m]
    piston_diameter : piston diameter, ``D_p``. [m]
    gap : radial width of the annular valve between piston and bore, ``d``; must equal
        ``(bore_diameter - piston_diameter) / 2``. [m]
    coils : number of electromagnetic coils (valve stages), ``n``. [-]
    coil_length : axial length of one coil, ``L_c``. [m]
    wire_diameter : diameter of the copper winding wire. [m]
    rod_diameter : piston rod diameter; the rod passes through both chambers. [m]
    active_length : axial length of the valve under one magnetic pole, ``L_a``. [m]
    turns : number of turns of one coil, ``N``. [-]
    relative_permeability : relative magnetic permeability of the MR fluid, ``mu / mu_0``. [-]
    magnetic_path_width : width ``h`` of the magnetic path in eqs. (5)-(6). [m]
    coil_gap : radial distance between the coil surface and the cylinder, ``d_c``; the coil
        sits in a groove, so ``coil_gap >= gap``. [m]
    fluid_density : density of the MR fluid, ``rho``. [kg/m^3]
    fluid_viscosity : dynamic (off-state) viscosity of the MR fluid. [Pa s]
    yield_coefficients : ``(a1, a2, a3)`` of eq. (4), in the paper's units: tau_y in kPa with
        B in gauss, i.e. [kPa/G^2], [kPa/G], [kPa].
    max_current : largest coil current the damper tolerates (paper §2: 2 A). [A]
    """

    bore_diameter: float = 0.095
    piston_diameter: float = 0.093
    gap: float = 0.001
    coils: int = 3
    coil_length: float = 0.022
    wire_diameter: float = 0.0008
    rod_diameter: float
    active_length: float
    turns: float
    relative_permeability: float
    magnetic_path_width: float
    coil_gap: float
    fluid_density: float
    fluid_viscosity: float
    yield_coefficients: tuple[float, float, float] = (1.43e-6, 4.74e-4, -1.0)
    max_current: float = 2.0

    def __post_init__(self) -> None:
        for name in (
            "bore_diameter",
            "piston_diameter",
            "gap",
            "coil_length",
            "wire_diameter",
            "rod_diameter",
            "active_length",
            "turns",
            "magnetic_path_width",
            "coil_gap",
            "fluid_density",
            "fluid_viscosity",
            "max_current",
        ):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        if not isinstance(self.coils, int | np.integer) or self.coils < 1:
            raise InputError("coils", self.coils, "a whole number >= 1")
        check_finite("relative_permeability", self.relative_permeability)
        if self.relative_permeability < 1.0:
            raise InputError(
                "relative_permeability", self.relative_permeability, ">= 1 (MR fluid is magnetic)"
            )
        if self.piston_diameter >= self.bore_diameter:
            raise InputError(
                "piston_diameter",
                self.piston_diameter,
                f"< bore_diameter = {self.bore_diameter} m",
            )
        radial_gap = 0.5 * (self.bore_diameter - self.piston_diameter)
        if not math.isclose(self.gap, radial_gap, rel_tol=1e-6):
            raise InputError(
                "gap",
                self.gap,
                f"(bore_diameter - piston_diameter) / 2 = {radial_gap:.6g} m: the annular valve "
                "lies between piston and bore",
            )
        if self.rod_diameter >= self.piston_diameter:
            raise InputError(
                "rod_diameter", self.rod_diameter, f"< piston_diameter = {self.piston_diameter} m"
            )
        coil_room = 0.5 * (self.bore_diameter - self.rod_diameter)
        if not self.gap <= self.coil_gap < coil_room:
            raise InputError(
                "coil_gap",
                self.coil_gap,
                f"gap = {self.gap} m to (bore_diameter - rod_diameter) / 2 = {coil_room:.6g} m",
            )
        winding_room = 0.5 * (self.bore_diameter - self.rod_diameter) - self.coil_gap
        if self.winding_depth >= winding_room:
            raise InputError(
                "turns",
                self.turns,
                f"a winding of {self.wire_diameter} m wire over coil_length = {self.coil_length} m "
                f"that fits between rod and coil surface: at most "
                f"{winding_room * self.coil_length / self.wire_diameter**2:.0f} turns",
            )
        coefficients = tuple(float(a) for a in self.yield_coefficients)
        if len(coefficients) != 3:
            raise InputError("yield_coefficients", self.yield_coefficients, "three numbers")
        for a in coefficients:
            check_finite("yield_coefficients", a)
        object.__setattr__(self, "yield_coefficients", coefficients)

    @property
    def piston_area(self) -> float:
        """Effective piston area ``A_p``: the annulus between piston and rod. [m^2]"""
        return 0.25 * math.pi * (self.piston_diameter**2 - self.rod_diameter**2)

    @property
    def valve_diameter(self) -> float:
        """Mean diameter of the annular valve, ``D_b`` of eq. (11). [m]"""
        return 0.5 * (self.bore_diameter + self.piston_diameter)

    @property
    def valve_area(self) -> float:
        """Flow area of the annular valve, ``A_d = pi D_b d`` (eq. 11). [m^2]"""
        return math.pi * self.valve_diameter * self.gap

    @property
    def coil_gap_area(self) -> float:
        """Flow area of the annulus over a coil, ``A_c``, from ``d_c`` and the bore. [m^2]

        Derived, not a field, so that it cannot disagree with ``coil_gap``.
        """
        return math.pi * (self.bore_diameter - self.coil_gap) * self.coil_gap

    @property
    def permeability(self) -> float:
        """Magnetic permeability of the MR fluid, ``mu``. [H/m]"""
        return self.relative_permeability * VACUUM_PERMEABILITY

    @property
    def winding_depth(self) -> float:
        """Radial depth of one coil's winding (square packing of round wire). [m]"""
        return self.turns * self.wire_diameter**2 / self.coil_length

    @property
    def mean_turn_diameter(self) -> float:
        """Diameter of a coil's mean turn: the winding fills ``winding_depth`` inwards from
        the coil surface at ``bore_diameter / 2 - coil_gap``. [m]"""
        return self.bore_diameter - 2.0 * self.coil_gap - self.winding_depth

    @property
    def wire_length(self) -> float:
        """Length of the winding wire of every coil, ``n N pi D_mean``. [m]"""
        return self.coils * self.turns * math.pi * self.mean_turn_diameter


COPPER_RESISTIVITY = 1.0 / 58e6
"""Resistivity of annealed copper at 20 degC, 1/58 ohm mm^2/m = 1.72e-8 ohm m (IEC 60028,
the International Annealed Copper Standard). [ohm m]"""


def coil_resistance(geometry: DamperGeometry, resistivity: float = COPPER_RESISTIVITY) -> float:
    """DC resistance of the damper's coils in series (one current through all of them),
    ``R = rho L_wire / (pi d_w^2 / 4)``, from the winding's geometry: derived, not measured.

    Parameters
    ----------
    geometry : the damper (coils, turns, wire diameter, bore, coil gap, coil length).
    resistivity : the wire's resistivity; default copper at 20 degC. [ohm m]

    Returns
    -------
    float
        The resistance. [ohm]

    Examples
    --------
    >>> from cargoride.presets.paper_damper import paper_geometry
    >>> round(coil_resistance(paper_geometry()), 2)
    6.77
    """
    check_positive("resistivity", resistivity)
    wire_area = 0.25 * math.pi * geometry.wire_diameter**2
    return resistivity * geometry.wire_length / wire_area


class MinorLossCoefficients(NamedTuple):
    """The experimental loss coefficients of eq. (12). [-]"""

    sudden_expansion: float
    sudden_contraction: float
    entry: float
    exit: float


def magnetic_induction(current: ArrayLike, geometry: DamperGeometry) -> FloatArray:
    """Magnetic flux density in the valve, eq. (6).

    Parameters
    ----------
    current : coil current, ``I``. [A]
    geometry : the damper.

    Returns
    -------
    Flux density ``B``. [T]

    Examples
    --------
    >>> from cargoride.presets.paper_damper import paper_geometry
    >>> round(float(magnetic_induction(2.0, paper_geometry())), 4)
    0.1533
    """
    i = check_current(current, geometry)
    g = geometry
    return g.permeability * g.turns * i / (2.0 * g.magnetic_path_width)  # eq. (6)


def yield_stress(flux_density: ArrayLike, geometry: DamperGeometry) -> FloatArray:
    """Field-dependent yield stress of the MR fluid, eq. (4), clamped at 0.

    With the paper's ``a3 = -1 kPa`` the quadratic is negative below about 0.069 T; a fluid
    has no negative yield stress, so it is taken as 0 there. The fluid does
    not know the sign of the field: the quadratic is evaluated at ``|B|``.

    Parameters
    ----------
    flux_density : magnetic flux density, ``B``. [T]
    geometry : the damper (for the coefficients ``a1, a2, a3``).

    Returns
    -------
    Yield stress ``tau_y``. [Pa]

    Examples
    --------
    >>> from cargoride.presets.paper_damper import paper_geometry
    >>> round(float(yield_stress(0.2, paper_geometry())), 1)
    5668.0
    """
    b = np.abs(np.asarray(flux_density, dtype=float)) * GAUSS_PER_TESLA
    a1, a2, a3 = geometry.yield_coefficients
    tau_kpa = a1 * b**2 + a2 * b + a3  # eq. (4), kPa with B in gauss
    return np.maximum(tau_kpa, 0.0) * PASCAL_PER_KILOPASCAL


def mr_pressure_drop(current: ArrayLike, geometry: DamperGeometry) -> FloatArray:
    """Field-induced pressure drop over one valve stage, eq. (3).

    Parameters
    ----------
    current : coil current. [A]
    geometry : the damper.

    Returns
    -------
    ``dP_MR = 2 L_a tau_y / d``. [Pa]
    """
    tau_y = yield_stress(magnetic_induction(current, geometry), geometry)
    return 2.0 * geometry.active_length * tau_y / geometry.gap  # eq. (3)


def mr_force(current: ArrayLike, geometry: DamperGeometry) -> FloatArray:
    """Field-induced (yield) force of the damper, eq. (2); it does not depend on speed.

    Parameters
    ----------
    current : coil current. [A]
    geometry : the damper.

    Returns
    -------
    ``F_MR = n A_p dP_MR``, a magnitude. [N]
    """
    return geometry.coils * geometry.piston_area * mr_pressure_drop(current, geometry)  # eq. (2)


def valve_velocity(piston_velocity: ArrayLike, geometry: DamperGeometry) -> FloatArray:
    """Mean fluid velocity in the annular valve, eq. (11).

    Parameters
    ----------
    piston_velocity : piston velocity relative to the cylinder, ``V_p``. [m/s]
    geometry : the damper.

    Returns
    -------
    ``V_d = A_p V_p / (pi D_b d)``. [m/s]
    """
    v = _check_velocity(piston_velocity)
    return geometry.piston_area * v / geometry.valve_area  # eq. (11)


def coil_gap_velocity(piston_velocity: ArrayLike, geometry: DamperGeometry) -> FloatArray:
    """Mean fluid velocity in the annulus over a coil, eq. (11).

    Parameters
    ----------
    piston_velocity : piston velocity relative to the cylinder, ``V_p``. [m/s]
    geometry : the damper.

    Returns
    -------
    ``V_c = A_p V_p / A_c``. [m/s]
    """
    v = _check_velocity(piston_velocity)
    return geometry.piston_area * v / geometry.coil_gap_area  # eq. (11)


def reynolds_number(
    velocity: ArrayLike, hydraulic_diameter: float, geometry: DamperGeometry
) -> FloatArray:
    """Reynolds number of the MR fluid in a passage.

    Parameters
    ----------
    velocity : mean fluid velocity in the passage (its sign is ignored). [m/s]
    hydraulic_diameter : hydraulic diameter of the passage; ``2 d`` for an annular gap. [m]
    geometry : the damper (for the fluid).

    Returns
    -------
    ``Re = rho |V| D_h / mu``. [-]
    """
    v = np.abs(np.asarray(velocity, dtype=float))
    return geometry.fluid_density * v * hydraulic_diameter / geometry.fluid_viscosity


def darcy_friction_factor(reynolds: ArrayLike) -> FloatArray:
    """Darcy friction factor of a smooth passage, continuous in the Reynolds number.

    Laminar ``64 / Re`` below Re = 2300, Blasius ``0.316 Re^-0.25`` (smooth wall) from
    Re = 4000, and linear in Re between the two, so that the factor and the pressure drop are
    continuous and increase with speed. ``64 / Re`` is the circular-duct value the paper's
    sources use with ``D_h = 2 d``; an ideal parallel-plate slit would give ``96 / Re``.

    Parameters
    ----------
    reynolds : Reynolds number on the hydraulic diameter, >= 0. [-]

    Returns
    -------
    Darcy friction factor ``f``; infinite at Re = 0. [-]

    Examples
    --------
    >>> float(darcy_friction_factor(64.0))
    1.0
    """
    re = np.asarray(reynolds, dtype=float)
    if not np.all(re >= 0.0):
        raise InputError("reynolds", float(re[~(re >= 0.0)].flat[0]), ">= 0")
    with np.errstate(divide="ignore"):
        laminar = 64.0 / re
    turbulent = 0.316 * re**-0.25
    f_low = 64.0 / LAMINAR_REYNOLDS
    f_high = 0.316 * TURBULENT_REYNOLDS**-0.25
    share = (re - LAMINAR_REYNOLDS) / (TURBULENT_REYNOLDS - LAMINAR_REYNOLDS)
    transition = f_low + share * (f_high - f_low)
    return np.where(
        re < LAMINAR_REYNOLDS, laminar, np.where(re < TURBULENT_REYNOLDS, transition, turbulent)
    )


def minor_loss_coefficients(geometry: DamperGeometry) -> MinorLossCoefficients:
    """Sudden-expansion, sudden-contraction, entry and exit loss coefficients, eq. (12).

    Parameters
    ----------
    geometry : the damper.

    Returns
    -------
    ``K_SE = K_exit = (1 - A_d/A_c)^2`` and ``K_SC = K_entry = 0.42 (1 - A_d/A_c)``. [-]
    """
    opening = 1.0 - geometry.valve_area / geometry.coil_gap_area
    expansion = opening**2  # eq. (12)
    contraction = 0.42 * opening  # eq. (12)
    return MinorLossCoefficients(expansion, contraction, contraction, expansion)


def channel_pressure_drop(piston_velocity: ArrayLike, geometry: DamperGeometry) -> FloatArray:
    """Friction pressure drop along one active length of the valve, eq. (7).

    Parameters
    ----------
    piston_velocity : piston velocity. [m/s]
    geometry : the damper.

    Returns
    -------
    ``dp_eta = rho/2 V_d^2 f L_a / (2 d)``, a magnitude. [Pa]
    """
    g = geometry
    v_d = valve_velocity(piston_velocity, g)
    return _friction_pressure_drop(v_d, 2.0 * g.gap, g.active_length, g)  # eq. (7)


def minor_pressure_drop(piston_velocity: ArrayLike, geometry: DamperGeometry) -> FloatArray:
    """Contraction and expansion loss of one valve stage, eq. (8).

    Parameters
    ----------
    piston_velocity : piston velocity. [m/s]
    geometry : the damper.

    Returns
    -------
    ``dp_ml = rho/2 V_d^2 (K_SC + K_SE)``, a magnitude. [Pa]
    """
    k = minor_loss_coefficients(geometry)
    v_d = valve_velocity(piston_velocity, geometry)
    return 0.5 * geometry.fluid_density * v_d**2 * (k.sudden_contraction + k.sudden_expansion)


def coil_pressure_drop(piston_velocity: ArrayLike, geometry: DamperGeometry) -> FloatArray:
    """Friction pressure drop along the annulus over one coil, eq. (9).

    Parameters
    ----------
    piston_velocity : piston velocity. [m/s]
    geometry : the damper.

    Returns
    -------
    ``dp_coil = rho/2 V_c^2 f_c L_c / (2 d_c)``, a magnitude. [Pa]
    """
    g = geometry
    v_c = coil_gap_velocity(piston_velocity, g)
    return _friction_pressure_drop(v_c, 2.0 * g.coil_gap, g.coil_length, g)  # eq. (9)


def entry_exit_pressure_drop(piston_velocity: ArrayLike, geometry: DamperGeometry) -> FloatArray:
    """Loss where the fluid enters and leaves the valve, eq. (10).

    Written as the paper prints it, ``rho V_d^2 (K_entry + K_exit)``, without the ``1/2`` of
    eqs. (7)-(9).

    Parameters
    ----------
    piston_velocity : piston velocity. [m/s]
    geometry : the damper.

    Returns
    -------
    ``dp_E``, a magnitude. [Pa]
    """
    k = minor_loss_coefficients(geometry)
    v_d = valve_velocity(piston_velocity, geometry)
    return geometry.fluid_density * v_d**2 * (k.entry + k.exit)  # eq. (10)


def viscous_force(piston_velocity: ArrayLike, geometry: DamperGeometry) -> FloatArray:
    """Passive (off-state) force of the damper, eq. (13).

    The paper writes eq. (13) for its three coils; ``n`` is ``geometry.coils`` here.

    Parameters
    ----------
    piston_velocity : piston velocity. [m/s]
    geometry : the damper.

    Returns
    -------
    ``F_V = A_p [n (dp_eta + dp_ml + dp_coil) + dp_E]``, a magnitude. [N]
    """
    g = geometry
    stage = (
        channel_pressure_drop(piston_velocity, g)
        + minor_pressure_drop(piston_velocity, g)
        + coil_pressure_drop(piston_velocity, g)
    )
    return g.piston_area * (g.coils * stage + entry_exit_pressure_drop(piston_velocity, g))


def damper_force(
    piston_velocity: ArrayLike, current: ArrayLike, geometry: DamperGeometry
) -> FloatArray:
    """Damper force of the design model, eq. (1).

    Parameters
    ----------
    piston_velocity : piston velocity relative to the cylinder (extension positive). [m/s]
    current : coil current; broadcast against ``piston_velocity``. [A]
    geometry : the damper.

    Returns
    -------
    ``F_D = (F_MR + F_V) sgn(v_p)``: it has the sign of the velocity and is 0 at rest. [N]

    Examples
    --------
    >>> from cargoride.presets.paper_damper import paper_geometry
    >>> g = paper_geometry()
    >>> [round(float(damper_force(2 * 3.141592653589793 * 0.015, i, g))) for i in (0, 2)]
    [3000, 6500]
    """
    v = _check_velocity(piston_velocity)
    return (mr_force(current, geometry) + viscous_force(v, geometry)) * np.sign(v)  # eq. (1)


def _friction_pressure_drop(
    velocity: FloatArray, hydraulic_diameter: float, length: float, geometry: DamperGeometry
) -> FloatArray:
    """Darcy-Weisbach ``rho/2 V^2 f L / D_h`` of eqs. (7) and (9); 0 at rest. [Pa]"""
    reynolds = reynolds_number(velocity, hydraulic_diameter, geometry)
    moving = reynolds > 0.0
    f = darcy_friction_factor(np.where(moving, reynolds, 1.0))
    drop = 0.5 * geometry.fluid_density * velocity**2 * f * length / hydraulic_diameter
    return np.where(moving, drop, 0.0)


def check_current(current: ArrayLike, geometry: DamperGeometry) -> FloatArray:
    i = np.asarray(current, dtype=float)
    if not np.all(np.isfinite(i)) or np.any(i < 0.0) or np.any(i > geometry.max_current):
        bad = i[~(np.isfinite(i) & (i >= 0.0) & (i <= geometry.max_current))]
        raise InputError("current", float(bad.flat[0]), f"0 to {geometry.max_current} A")
    return i


def _check_velocity(piston_velocity: ArrayLike) -> FloatArray:
    v = np.asarray(piston_velocity, dtype=float)
    if not np.all(np.isfinite(v)):
        raise InputError("piston_velocity", float(v[~np.isfinite(v)].flat[0]), "finite [m/s]")
    return v
