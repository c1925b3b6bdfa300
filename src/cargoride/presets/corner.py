"""One corner of the paper's truck as a three-mass car: wheel, a quarter of the chassis, a
quarter of the loaded pallet, with the paper's tyre, primary suspension, secondary spring and
damper (:func:`cargoride.presets.paper.paper_configuration`).

Trust: every number is the paper truck's, shared out by corner; the corner model itself
neglects the chassis' and the pallet's pitch and roll, so its heave modes only approximate the
truck's. A design bench, not the truck (docs/quarter_car.md).
"""

from cargoride.presets.paper import paper_configuration
from cargoride.vehicle.layout import mass_properties
from cargoride.vehicle.quarter_car import ThreeMassCar


def paper_corner(layout: str = "A", force_scale: float = 1.0) -> ThreeMassCar:
    """The front-left corner of the paper truck with cargo layout ``layout``.

    Parameters
    ----------
    layout : the cargo layout, ``A``, ``B`` or ``C``; the pallet's share is a quarter of the
        frame and cargo mass. [-]
    force_scale : factor on the damper's force for a given motion
        (:meth:`~cargoride.damper.spencer.SpencerDamper.force_scaled`). [-]

    Returns
    -------
    ThreeMassCar
    """
    config = paper_configuration(layout).with_damper_force_scale(force_scale)
    truck = config.truck
    pallet = mass_properties(config.pallet, config.cargo).mass
    return ThreeMassCar(
        damper=config.secondary.dampers[0],
        wheel_mass=truck.wheel_mass,
        chassis_mass=truck.chassis_mass / 4.0,
        pallet_mass=pallet / 4.0,
        tyre_stiffness=truck.tyre_stiffness,
        tyre_damping=truck.tyre_damping,
        primary_stiffness=truck.primary_stiffness,
        primary_damping=truck.primary_damping,
        secondary_stiffness=config.secondary.spring_stiffness[0],
        name=f"paper truck corner, layout {layout}",
    )
