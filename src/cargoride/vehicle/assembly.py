"""Model assembly from geometry: element rows J, symmetric M, K, C, static sag and modes.

Every element connects a point of body A to a point of body B (or the road) at one plan position.
Its deflection is ``d = w_B - w_A = J q`` with ``w = z - x theta + y phi`` for a point at
(x, y) relative to the body's centre of mass; its tension ``f`` adds ``-J^T f`` to the
generalised forces. Linear elements therefore give ``K = sum k J^T J`` and ``C = sum c J^T J``,
and a tyre (deflection ``z_wheel - h``) gives the road input matrix ``B`` with
``M q'' + C q' + K q = B_k h + B_c h'`` for the linear part.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import scipy.linalg

from cargoride.errors import InputError, UnknownNameError
from cargoride.vehicle.layout import MassProperties, mass_properties
from cargoride.vehicle.parameters import CORNERS, TruckConfiguration

GRAVITY = 9.80665  # [m/s^2]

COORDINATES = (
    "z_fl",
    "z_fr",
    "z_rl",
    "z_rr",
    "z_c",
    "theta_c",
    "phi_c",
    "z_p",
    "theta_p",
    "phi_p",
)
COORDINATE_UNITS = ("m",) * 5 + ("rad", "rad", "m", "rad", "rad")
N_DOF = len(COORDINATES)
WHEEL = {c: i for i, c in enumerate(CORNERS)}
CHASSIS, PALLET = 4, 7  # index of each rigid body's heave; pitch and roll follow


def point_row(body: int, x: float, y: float) -> np.ndarray:
    """Row mapping q to the vertical displacement of a point of a rigid body.

    Axes: x forward, y left; pitch positive nose-down, roll positive left side up.

    ``body`` is the index of the body's heave coordinate; (x, y) is the point relative to the
    body's centre of mass. [m]
    """
    row = np.zeros(N_DOF)
    row[body] = 1.0
    row[body + 1] = -x
    row[body + 2] = y
    return row


def wheel_row(corner: str) -> np.ndarray:
    row = np.zeros(N_DOF)
    row[WHEEL[corner]] = 1.0
    return row


@dataclass(frozen=True)
class Element:
    """One linear or nonlinear element between two points.

    ``kind`` is tyre, primary, secondary_spring or damper; ``row`` the J row; ``stiffness`` and
    ``damping`` its linear coefficients (the MR damper's are 0: its force is computed by the
    Spencer model).
    """

    name: str
    kind: str
    corner: str
    row: np.ndarray
    stiffness: float
    damping: float


@dataclass
class VehicleModel:
    """The assembled 10-DOF truck + pallet model (linear matrices and MR damper rows).

    Attributes
    ----------
    config : the configuration it was built from.
    M, K, C : mass, stiffness and damping of the linear elements (MR dampers excluded). [SI]
    B_k, B_c : road input matrices for heights and height rates under fl, fr, rl, rr.
    damper_rows : (4, 10) J rows of the MR dampers in corner order.
    pallet_centre_of_mass : (x, y) of the loaded pallet's centre of mass in the chassis frame. [m]
    items : name -> (x, y) of each cargo item relative to the pallet centre of mass. [m]
    """

    config: TruckConfiguration
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    B_k: np.ndarray
    B_c: np.ndarray
    elements: list[Element]
    damper_rows: np.ndarray
    pallet_mass: MassProperties
    pallet_centre_of_mass: tuple[float, float]
    items: dict[str, tuple[float, float]]
    notes: list[str] = field(default_factory=list)

    @property
    def wheelbase(self) -> float:
        return self.config.truck.wheelbase

    @property
    def dampers(self):  # type: ignore[no-untyped-def]
        return self.config.secondary.dampers

    @property
    def tyre_stiffness(self) -> float:
        """Vertical stiffness of each tyre. [N/m]"""
        return self.config.truck.tyre_stiffness

    def item_rows(self) -> np.ndarray:
        """(n_items, 10) rows giving the vertical displacement at each cargo item."""
        return np.array([point_row(PALLET, x, y) for x, y in self.items.values()]).reshape(
            -1, N_DOF
        )

    def gravity_load(self) -> np.ndarray:
        """Generalised gravity forces (each body's weight acts at its own centre of mass). [N]"""
        g = np.zeros(N_DOF)
        g[:4] = -self.config.truck.wheel_mass * GRAVITY
        g[CHASSIS] = -self.config.truck.chassis_mass * GRAVITY
        g[PALLET] = -self.pallet_mass.mass * GRAVITY
        return g

    def static_deflection(self) -> np.ndarray:
        """Static equilibrium under gravity [m, rad]; MR dampers carry no load but k1 x0."""
        k = self.K.copy()
        load = self.gravity_load()
        for row, damper in zip(self.damper_rows, self.dampers, strict=True):
            k += damper.k1 * np.outer(row, row)
            load += row * damper.k1 * damper.x0  # -J^T (-k1 x0): the accumulator pushes out
        return np.linalg.solve(k, load)

    def static_sag(self) -> dict[str, float]:
        """Static compression of every spring (tyres, primary, secondary) under gravity. [m]

        Positive means compressed. The paper's soft springs sag a lot (docs/model.md).
        """
        q = self.static_deflection()
        return {e.name: -float(e.row @ q) for e in self.elements if e.stiffness > 0}

    def static_tyre_load(self) -> np.ndarray:
        """Static compressive force of each tyre, corner order. [N]"""
        q = self.static_deflection()
        tyres = [e for e in self.elements if e.kind == "tyre"]
        return np.array([-e.stiffness * float(e.row @ q) for e in tyres])

    def modes(self, dampers: Literal["locked", "removed"] = "removed") -> Modes:
        """Undamped eigenfrequencies [Hz] and mass-normalised mode shapes of the linear part.

        ``dampers="removed"`` leaves the MR dampers out (the secondary springs carry the
        pallet); ``"locked"`` makes them rigid, so that the pallet moves with the chassis.
        """
        if dampers == "removed":
            transform = np.eye(N_DOF)
        elif dampers == "locked":
            transform = self._locked_transform()
        else:
            raise UnknownNameError("dampers", dampers, ("locked", "removed"))
        m = transform.T @ self.M @ transform
        k = transform.T @ self.K @ transform
        eigenvalues, vectors = scipy.linalg.eigh(k, m)
        frequencies = np.sqrt(np.clip(eigenvalues, 0.0, None)) / (2.0 * np.pi)
        return Modes(frequencies, transform @ vectors, dampers)

    def _locked_transform(self) -> np.ndarray:
        """q = T q_r with the pallet rigidly fixed to the chassis (10 x 7)."""
        xp, yp = self.pallet_centre_of_mass
        t = np.zeros((N_DOF, 7))
        t[:7, :7] = np.eye(7)
        t[PALLET, :] = point_row(CHASSIS, xp, yp)[:7]
        t[PALLET + 1, CHASSIS + 1] = 1.0
        t[PALLET + 2, CHASSIS + 2] = 1.0
        return t

    def frequency_response(
        self, frequencies: np.ndarray, damper_damping: float = 0.0
    ) -> np.ndarray:
        """Steady-state response to a unit four-post input, ``(K - w^2 M + i w C)^-1 B``.

        The closed form of the linear limit (the input enters through the tyres as
        ``B = B_k + i w B_c``). The MR dampers are replaced by linear dashpots of
        ``damper_damping`` [N s/m]. Returns complex amplitudes of shape (n_frequencies, 10).
        """
        c = self.C + damper_damping * self.damper_rows.T @ self.damper_rows
        out = []
        for f in np.atleast_1d(frequencies):
            w = 2.0 * np.pi * f
            b = (self.B_k + 1j * w * self.B_c) @ np.ones(4)
            out.append(np.linalg.solve(self.K - w**2 * self.M + 1j * w * c, b))
        return np.array(out)


@dataclass(frozen=True)
class Modes:
    """Eigenfrequencies [Hz] and mode shapes (columns, over the 10 coordinates)."""

    frequencies: np.ndarray
    shapes: np.ndarray
    dampers: str

    def dominant_coordinate(self) -> list[str]:
        """For each mode, the coordinate with the largest entry of its mass-normalised shape."""
        return [COORDINATES[int(np.argmax(np.abs(s)))] for s in self.shapes.T]


INERTIA_NAMES = (
    "truck.wheel_mass",
    "truck.wheel_mass",
    "truck.wheel_mass",
    "truck.wheel_mass",
    "truck.chassis_mass",
    "chassis pitch inertia (truck.chassis_pitch_inertia or the axles)",
    "chassis roll inertia (truck.chassis_roll_inertia or half_track)",
    "pallet mass",
    "pallet pitch inertia",
    "pallet roll inertia",
)


def _check_inertias(m: np.ndarray) -> None:
    """Every body needs mass and inertia: a (near) singular M cannot be integrated."""
    diagonal = np.diag(m)
    for i, value in enumerate(diagonal):
        if not value > 1e-9 * diagonal.max():
            raise InputError(
                INERTIA_NAMES[i], float(value), "a mass or inertia > 1e-9 of the largest one"
            )
    if np.linalg.eigvalsh(m).min() <= 1e-12 * diagonal.max():
        raise InputError(
            "pallet inertia",
            float(m[PALLET + 1, PALLET + 2]),
            "a product of inertia that keeps M positive definite",
        )


def _check_stiffness(k: np.ndarray) -> None:
    """The springs must hold every coordinate: a singular K is a mechanism."""
    eigenvalues, vectors = np.linalg.eigh(k)
    if eigenvalues.min() <= 1e-12 * eigenvalues.max():
        free = COORDINATES[int(np.argmax(np.abs(vectors[:, 0])))]
        raise InputError(
            "geometry",
            f"{free} is held by no spring",
            "positions and stiffnesses that hold every coordinate (check half_track, axle and "
            "corner positions)",
        )


def build_model(config: TruckConfiguration) -> VehicleModel:
    """Assemble the 10-DOF model of ``config`` from its geometry (docs/model.md).

    Parameters
    ----------
    config : the truck configuration: truck, secondary suspension, pallet, cargo, dampers.

    Returns
    -------
    VehicleModel
        Mass, stiffness, damping and road-input matrices, elements and cargo positions.
    """
    truck, secondary = config.truck, config.secondary
    props = mass_properties(config.pallet, config.cargo)
    centre = secondary.pallet_centre
    if config.geometry == "layout":
        cm = (centre[0] + props.centre[0], centre[1] + props.centre[1])
    else:
        cm = config.fixed_centre_of_mass
    given = config.pallet_pitch_inertia, config.pallet_roll_inertia  # None: from the layout
    pitch = props.pitch_inertia if given[0] is None else given[0]
    roll = props.roll_inertia if given[1] is None else given[1]

    m = np.zeros((N_DOF, N_DOF))
    m[:4, :4] = np.eye(4) * truck.wheel_mass
    m[CHASSIS, CHASSIS] = truck.chassis_mass
    m[CHASSIS + 1, CHASSIS + 1] = truck.pitch_inertia
    m[CHASSIS + 2, CHASSIS + 2] = truck.roll_inertia
    m[PALLET, PALLET] = props.mass
    m[PALLET + 1, PALLET + 1] = pitch
    m[PALLET + 2, PALLET + 2] = roll
    # Kinetic energy of vertical motion: 1/2 m (y phi' - x theta')^2 -> -I_xy coupling.
    m[PALLET + 1, PALLET + 2] = m[PALLET + 2, PALLET + 1] = -props.product_xy

    elements: list[Element] = []
    for corner, (x, y) in truck.wheel_positions().items():
        elements.append(
            Element(
                f"tyre_{corner}",
                "tyre",
                corner,
                wheel_row(corner),
                truck.tyre_stiffness,
                truck.tyre_damping,
            )
        )
        elements.append(
            Element(
                f"primary_{corner}",
                "primary",
                corner,
                point_row(CHASSIS, x, y) - wheel_row(corner),
                truck.primary_stiffness,
                truck.primary_damping,
            )
        )
    damper_rows = []
    for (corner, (x, y)), k in zip(
        secondary.corner_positions().items(), secondary.spring_stiffness, strict=True
    ):
        row = point_row(PALLET, x - cm[0], y - cm[1]) - point_row(CHASSIS, x, y)
        elements.append(Element(f"secondary_{corner}", "secondary_spring", corner, row, k, 0.0))
        elements.append(Element(f"damper_{corner}", "damper", corner, row, 0.0, 0.0))
        damper_rows.append(row)

    _check_inertias(m)
    k_mat = sum(e.stiffness * np.outer(e.row, e.row) for e in elements)
    _check_stiffness(np.asarray(k_mat))
    c_mat = sum(e.damping * np.outer(e.row, e.row) for e in elements)
    b_k = np.zeros((N_DOF, 4))
    b_c = np.zeros((N_DOF, 4))
    for e in elements:
        if e.kind == "tyre":
            b_k[:, WHEEL[e.corner]] = e.stiffness * e.row
            b_c[:, WHEEL[e.corner]] = e.damping * e.row
    items = {
        item.name: (centre[0] + item.x - cm[0], centre[1] + item.y - cm[1]) for item in config.cargo
    }
    notes = list(config.notes)
    if config.geometry == "paper-table3":
        notes.append(
            "geometry 'paper-table3': pallet centre of mass fixed at "
            f"({cm[0]:+.3f}, {cm[1]:+.3f}) m instead of the layout's "
            f"({centre[0] + props.centre[0]:+.3f}, {centre[1] + props.centre[1]:+.3f}) m"
        )
    return VehicleModel(
        config=config,
        M=m,
        K=np.asarray(k_mat),
        C=np.asarray(c_mat),
        B_k=b_k,
        B_c=b_c,
        elements=elements,
        damper_rows=np.array(damper_rows),
        pallet_mass=props,
        pallet_centre_of_mass=(float(cm[0]), float(cm[1])),
        items=items,
        notes=notes,
    )
