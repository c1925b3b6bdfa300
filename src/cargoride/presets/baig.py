"""Baig's quarter-car benchmark (the MIT-licensed repository "Semi-Active-MR-Damper-Control" by
W. M. Baig, ``quarter_car/parameters.py``): a quarter car with a Spencer-form MR damper.

The damper is the modified Bouc-Wen model of Spencer et al. (1997) with a parameter set for a
vehicle damper (voltage input 0 to 2 V, linear laws ``p = p_a + p_b u``, coil lag
``eta = 190 1/s``). Trust: the numbers are the repository's; its bump benchmark (haversine
bump 0.05 m x 1.0 m at 45 km/h) is reproduced in tests/test_quarter_car.py. The stroke is not
given there: 0.1 m is an assumption (the benchmark's largest deflection is 58 mm).
"""

from cargoride.damper.spencer import CurrentLaw, SpencerDamper
from cargoride.vehicle.quarter_car import QuarterCar

SOURCE = "W. M. Baig, Semi-Active-MR-Damper-Control (MIT), quarter_car/parameters.py"


def baig_vehicle_damper() -> SpencerDamper:
    """The Spencer-form vehicle MR damper of Baig's quarter-car benchmark (voltage input)."""
    return SpencerDamper(
        alpha=CurrentLaw.linear(12441.0, 38430.0),
        c0=CurrentLaw.linear(784.0, 1803.0),
        c1=CurrentLaw.linear(14649.0, 34622.0),
        k0=CurrentLaw.constant(3610.0),
        gamma=CurrentLaw.constant(136320.0),
        beta=CurrentLaw.constant(2059020.0),
        A=CurrentLaw.constant(58.0),
        n=2.0,
        k1=840.0,
        x0=0.0245,
        eta=190.0,
        max_input=2.0,
        stroke=0.1,
        input_name="voltage",
        provenance=f"{SOURCE} (MRDamperParameters)",
    )


def baig_quarter_car() -> QuarterCar:
    """Baig's benchmark quarter car: 320 kg on 22 kN/m, 40 kg on a 190 kN/m tyre, no passive
    damping, :func:`baig_vehicle_damper`."""
    return QuarterCar(
        damper=baig_vehicle_damper(),
        sprung_mass=320.0,
        unsprung_mass=40.0,
        spring_stiffness=22_000.0,
        spring_damping=0.0,
        tyre_stiffness=190_000.0,
        tyre_damping=0.0,
        name="Baig quarter car",
    )
