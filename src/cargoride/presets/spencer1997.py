"""Spencer, Dyke, Sain and Carlson (1997), J. Eng. Mech. 123(3) 230-238: their MR damper.

The published parameter set of the modified Bouc-Wen model (their Table 1), converted to SI.
The laws take the command *voltage* [V] (0 to 2.25 V in their tests), filtered by
``u_dot = -eta (u - v)`` with ``eta = 190 1/s``. Trust: the values are the paper's Table 1; the
model reproduces their 2.5 Hz, +-1.5 cm test (published peaks, unverified here, about
+-0.5 to 0.6 kN at 0 V and +-1.5 kN at 2.25 V).
"""

from cargoride.damper.spencer import CurrentLaw, SpencerDamper


def spencer1997() -> SpencerDamper:
    """The Spencer et al. (1997) damper (voltage input), their Table 1."""
    return SpencerDamper(
        alpha=CurrentLaw.linear(14000.0, 69500.0),  # 140 N/cm + 695 N/(cm V)
        c0=CurrentLaw.linear(2100.0, 350.0),  # 21.0 N s/cm + 3.50 N s/(cm V)
        c1=CurrentLaw.linear(28300.0, 295.0),  # 283 N s/cm + 2.95 N s/(cm V)
        k0=CurrentLaw.constant(4690.0),  # 46.9 N/cm
        gamma=CurrentLaw.constant(3.63e6),  # 363 cm^-2
        beta=CurrentLaw.constant(3.63e6),  # 363 cm^-2
        A=CurrentLaw.constant(301.0),
        n=2.0,
        k1=500.0,  # 5.00 N/cm
        x0=0.143,  # 14.3 cm
        eta=190.0,
        max_input=2.25,
        stroke=0.04,
        input_name="voltage",
        provenance="Spencer et al. (1997), J. Eng. Mech. 123(3), Table 1.",
    )
