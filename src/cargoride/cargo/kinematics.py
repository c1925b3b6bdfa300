"""Acceleration of a point on the pallet from the pallet's heave, pitch and roll
(docs/cargo_metrics.md).

Axes are ISO 8855: x forward, y left, z up; pitch theta about +y (nose down positive), roll phi
about +x (left side up positive). For a point at (x, y, h) relative to the loaded pallet's
centre of mass, small angles, the rigid-body acceleration is

    a_x = h theta''            (longitudinal; the chassis' own surge is zero in this model)
    a_y = -h phi''             (lateral)
    a_z = z'' - x theta'' + y phi''   (vertical, docs/model.md: w = z - x theta + y phi).

With ``include_tilt`` the longitudinal and lateral channels are the specific force in the
pallet's axes, what an accelerometer fixed to the item reads and what its restraints carry:
a tilted deck adds the component of gravity along it, ``a_x - g theta`` and ``a_y + g phi``
(gravity in the body frame is (g sin theta, -g sin phi, -g) to first order). The default is
the inertial acceleration at the point; the tilt term matters for pallet pitch and
roll modes near 1 Hz, where g theta is of the order of h theta'' (their ratio is
g / (h w^2)). The vertical channel is about static equilibrium: the static 1 g is not in it.
"""

from __future__ import annotations

import numpy as np

from cargoride.errors import InputError
from cargoride.vehicle.assembly import GRAVITY, N_DOF, PALLET, VehicleModel

AXES = ("longitudinal", "lateral", "vertical")


def item_positions(model: VehicleModel) -> np.ndarray:
    """Positions of the cargo items' centres relative to the loaded pallet's centre of mass.

    Parameters
    ----------
    model : the assembled model (its items, cargo boxes and pallet mass properties).

    Returns
    -------
    (n_items, 3) positions (x, y, h), in the order of ``model.items``. [m]

    Notes
    -----
    (x, y) are the plan positions the model uses for the item rows; h is the box centre's
    height above the deck (half its height, boxes stand on the deck) less the
    height of the loaded pallet's centre of mass above the deck (the frame's plate in the deck
    plane, the items' boxes above it: :func:`cargoride.vehicle.layout.mass_properties`).

    Examples
    --------
    >>> from cargoride.presets.paper import paper_configuration
    >>> from cargoride.vehicle.assembly import build_model
    >>> model = build_model(paper_configuration("C", geometry="layout"))
    >>> item_positions(model).round(3).tolist()  # m5 alone: the frame lowers the CM below it
    [[0.0, 0.0, 0.106]]
    """
    heights = {item.name: item.height for item in model.config.cargo}
    centre_height = model.pallet_mass.centre[2]
    return np.array(
        [(x, y, 0.5 * heights[name] - centre_height) for name, (x, y) in model.items.items()],
        dtype=float,
    ).reshape(-1, 3)


def axis_rows(model: VehicleModel) -> np.ndarray:
    """Rows mapping the generalised accelerations to each item's acceleration along x, y, z.

    Parameters
    ----------
    model : the assembled model (its items, cargo boxes and pallet mass properties).

    Returns
    -------
    (n_items, 3, 10) rows: item i's acceleration along axis a (:data:`AXES`) is
    ``rows[i, a] @ q''``. [m/s^2 per unit of q'']

    Notes
    -----
    The inertial kinematics of :func:`point_acceleration` (no tilt term): x = h theta_p'',
    y = -h phi_p'' and z the model's own vertical row at the item's plan position
    (:meth:`~cargoride.vehicle.assembly.VehicleModel.item_rows`), so that the compiled metrics
    pass gives what the ``acc`` channel of a run holds.

    Examples
    --------
    >>> from cargoride.presets.paper import paper_configuration
    >>> from cargoride.vehicle.assembly import build_model
    >>> rows = axis_rows(build_model(paper_configuration("C", geometry="layout")))
    >>> rows.shape, round(float(rows[0, 0, 8]), 3), round(float(rows[0, 1, 9]), 3)
    ((1, 3, 10), 0.106, -0.106)
    """
    height = item_positions(model)[:, 2]
    rows = np.zeros((height.size, 3, N_DOF))
    rows[:, 0, PALLET + 1] = height
    rows[:, 1, PALLET + 2] = -height
    rows[:, 2] = model.item_rows()
    return rows


def point_acceleration(
    positions: np.ndarray,
    heave_acceleration: np.ndarray,
    pitch_acceleration: np.ndarray,
    roll_acceleration: np.ndarray,
    *,
    pitch: np.ndarray | None = None,
    roll: np.ndarray | None = None,
    include_tilt: bool = False,
) -> np.ndarray:
    """Acceleration of points of the pallet along its three axes, small angles.

    Parameters
    ----------
    positions : (n_points, 3) positions (x, y, h) relative to the pallet's centre of mass. [m]
    heave_acceleration : z_p'' over time, shape (n_time,). [m/s^2]
    pitch_acceleration : theta_p'' (nose down positive). [rad/s^2]
    roll_acceleration : phi_p'' (left side up positive). [rad/s^2]
    pitch, roll : theta_p and phi_p [rad]; needed only with ``include_tilt``.
    include_tilt : add the gravity component along the tilted deck (-g theta, +g phi) to the
        longitudinal and lateral channels (the specific force; see the module notes).

    Returns
    -------
    (n_points, 3, n_time) accelerations along :data:`AXES` (longitudinal, lateral,
    vertical). [m/s^2]

    Examples
    --------
    >>> one = np.ones(1)
    >>> a = point_acceleration(np.array([[1.0, 0.5, 0.4]]), 0 * one, one, 2 * one)
    >>> a[0, :, 0].tolist()  # h theta'', -h phi'', -x theta'' + y phi''
    [0.4, -0.8, 0.0]
    """
    p = np.asarray(positions, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise InputError("positions", p.shape, "an array of shape (n_points, 3): x, y, h [m]")
    z_dd, theta_dd, phi_dd = (
        np.asarray(v, dtype=float).reshape(-1)
        for v in (heave_acceleration, pitch_acceleration, roll_acceleration)
    )
    x, y, h = (p[:, i : i + 1] for i in range(3))
    longitudinal = h * theta_dd
    lateral = -h * phi_dd
    if include_tilt:
        if pitch is None or roll is None:
            raise InputError("pitch, roll", None, "the pallet's pitch and roll [rad] with tilt")
        longitudinal = longitudinal - GRAVITY * np.asarray(pitch, dtype=float).reshape(-1)
        lateral = lateral + GRAVITY * np.asarray(roll, dtype=float).reshape(-1)
    vertical = z_dd - x * theta_dd + y * phi_dd
    return np.stack(np.broadcast_arrays(longitudinal, lateral, vertical), axis=1)


def in_g(acceleration: np.ndarray) -> np.ndarray:
    """Acceleration in units of standard gravity.

    Parameters
    ----------
    acceleration : [m/s^2]

    Returns
    -------
    The acceleration over g = 9.80665 m/s^2. [g]

    Examples
    --------
    >>> float(in_g(np.array(9.80665)))
    1.0
    """
    return np.asarray(acceleration, dtype=float) / GRAVITY
