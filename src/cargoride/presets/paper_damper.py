"""The paper's double-ended MR damper (seed paper §2, Table 1, Table 2).

The paper publishes neither its test records nor its identified Spencer parameters (MODEL.md §8
E16), only the design targets (3000 N at 0 A, 6500 N at 2 A) and Table 2's dynamic range.

:func:`provisional_paper_damper` is a *provisional* stand-in used until the identified prototype
ships: Spencer et al.'s (1997) loop shape (gamma, beta, A, n kept) with alpha, c0, c1 and k0
scaled by 15.6 so that the peak force of a 0.5 Hz, +-15 mm test is about 3 kN at 0 A, and all
four multiplied by ``1 + 1.053 (1 - exp(-I))`` so that the peak force ratio is close to
Table 2's dynamic range (1.41, 1.67, 1.82, 1.91 against 1.414, 1.620, 1.802, 1.920 at
0.5 .. 2 A). k1 = x0 = 0 (no accumulator in a double-ended damper, MODEL.md §4).
"""

from cargoride.damper.spencer import CurrentLaw, SpencerDamper

_SCALE = 15.6
_GAIN = 1.053  # saturating current gain of every law
_RATE = 1.0  # 1/A


def _scaled(value: float) -> CurrentLaw:
    base = _SCALE * value
    return CurrentLaw("exponential", (base, _GAIN * base, _RATE))


def provisional_paper_damper() -> SpencerDamper:
    """Provisional paper damper: about 3 kN peak at 0 A, 0.5 Hz, +-15 mm (see module doc)."""
    return SpencerDamper(
        alpha=_scaled(14000.0),
        c0=_scaled(2100.0),
        c1=_scaled(28300.0),
        k0=_scaled(4690.0),
        gamma=CurrentLaw.constant(3.63e6),
        beta=CurrentLaw.constant(3.63e6),
        A=CurrentLaw.constant(301.0),
        n=2.0,
        k1=0.0,
        x0=0.0,
        eta=0.0,
        max_input=2.0,
        stroke=0.15,
        provenance=(
            "PROVISIONAL: Spencer et al. (1997) loop shape scaled to about 3 kN at 0 A "
            "(0.5 Hz, +-15 mm) with a saturating current gain fitted to the paper's Table 2; "
            "to be replaced by the damper identified from test records."
        ),
    )
