"""The paper's double-ended MR damper (seed paper §2, Table 1, Table 2).

The paper publishes neither its test records nor its identified Spencer parameters, only the
design targets (3000 N at 0 A, 6500 N at 2 A) and Table 2's dynamic range, the
peak force at a current over the peak force at 0 A in a 0.5 Hz, +-15 mm test: 1.414, 1.620,
1.802, 1.920 at 0.5, 1, 1.5, 2 A. Two parameter sets are given here.

:func:`paper_reference_damper` is the *reference* set, an assumption chosen to meet those
figures: Spencer et al.'s (1997) loop shape (``gamma = beta = 3.63e6 1/m^2``, ``A = 301``,
``n = 2``: the Bouc-Wen variable saturates at 6.44 mm) with their ``alpha``,
``c0``, ``c1`` and ``k0`` at 0 V scaled by 15.35, so that the 0 A peak is 3000 N; the yield term
``alpha`` saturates with current, ``alpha(I) = alpha(0) (1 + 1.177 (1 - exp(-1.913 I)))``, and the
post-yield damping grows linearly, ``c0(I) = c0(0) (1 + 0.5 I)``, ``c1(I) = c1(0) (1 + 0.5 I)``
(gain, rate and 0.5 1/A chosen by least squares on Table 2). It reproduces Table 2 within 1 %.
No accumulator (``k1 = x0 = 0``: a double-ended damper), no coil lag.

:func:`paper_prototype_damper` is the damper cargoride ships for the paper (the default of the
paper preset): the set *identified* by :func:`cargoride.damper.identify.fit_records` from
synthetic records of the reference damper on the virtual test rig (paper §2's programme: 0.25
and 0.5 Hz, +-15 mm, 0 / 0.5 / 1 / 1.5 / 2 A, 3 cycles at 200 Hz, 1 % load-cell noise, seed 0),
as a laboratory would identify the real prototype. Its coefficients are the literals printed by
``benchmarks/identify_paper_damper.py``, which regenerates them. Its dynamic range is 1.408,
1.635, 1.791, 1.920 (Table 2 within 1 %; tested to 3 % in tests/test_paper_damper.py), its 0 A
peak 3002 N, its force NRMSE on the records 1.2 to 1.3 % (the 1 % noise sets that floor) and
1.2 % on a held-out 1 Hz record.
"""

import functools
import math

from cargoride.damper.design import DamperGeometry, coil_resistance
from cargoride.damper.rig import PAPER_AMPLITUDE, PAPER_CURRENTS, PAPER_FREQUENCIES
from cargoride.damper.sizing import size_to_targets
from cargoride.damper.spencer import CurrentLaw, SpencerDamper

TABLE2_FREQUENCY = 0.5  # paper Table 2's test: 0.5 Hz ... [Hz]
TABLE2_AMPLITUDE = PAPER_AMPLITUDE  # ... +-15 mm [m]
TABLE2_CURRENTS = PAPER_CURRENTS[1:]  # the ratios at 0.5 to 2 A over the one at 0 A [A]

_SCALE = 15.35  # on Spencer et al. (1997) at 0 V (their Table 1)
_ALPHA_GAIN = 1.177  # saturating gain of alpha [-]
_ALPHA_RATE = 1.913  # [1/A]
_DAMPING_SLOPE = 0.5  # post-yield damping growth [1/A]


def paper_reference_damper() -> SpencerDamper:
    """The reference parameter set (an assumption meeting Table 2; see the module doc)."""
    alpha0 = _SCALE * 14000.0  # 140 N/cm in Spencer et al. (1997), Table 1
    c00 = _SCALE * 2100.0  # 21.0 N s/cm
    c10 = _SCALE * 28300.0  # 283 N s/cm
    return SpencerDamper(
        alpha=CurrentLaw("exponential", (alpha0, _ALPHA_GAIN * alpha0, _ALPHA_RATE)),
        c0=CurrentLaw.linear(c00, _DAMPING_SLOPE * c00),
        c1=CurrentLaw.linear(c10, _DAMPING_SLOPE * c10),
        k0=CurrentLaw.constant(_SCALE * 4690.0),  # 46.9 N/cm
        gamma=CurrentLaw.constant(3.63e6),  # 363 cm^-2
        beta=CurrentLaw.constant(3.63e6),
        A=CurrentLaw.constant(301.0),
        n=2.0,
        k1=0.0,
        x0=0.0,
        eta=0.0,
        max_input=2.0,
        stroke=0.15,
        coil_resistance=paper_coil_resistance(),
        provenance=(
            "Reference paper damper (assumed): Spencer et al. (1997) loop shape scaled to 3000 N "
            "at 0 A (0.5 Hz, +-15 mm), current laws fitted to the paper's Table 2. "
            f"{_RESISTANCE_NOTE}"
        ),
    )


PROTOTYPE_RECORDS = {
    "frequencies": PAPER_FREQUENCIES,
    "currents": PAPER_CURRENTS,
    "amplitude": PAPER_AMPLITUDE,
    "cycles": 3.0,
    "sample_rate": 200.0,
    "relative_noise": 0.01,
    "seed": 0,
}
"""The synthetic test programme the prototype was identified from (``run_programme`` options)."""

_IDENTIFIED: dict[str, tuple[str, tuple[float, ...]]] = {
    "alpha": ("exponential", (217576.95227935413, 256463.25311425782, 1.9152455429878725)),
    "c0": ("polynomial", (32284.09889328787, 16084.310721053673)),
    "c1": ("polynomial", (434910.909301958, 217264.62056634043)),
    "k0": ("polynomial", (72027.19303541588,)),
    "gamma": ("polynomial", (3648846.5640050694,)),
    "beta": ("polynomial", (3804329.4139580233,)),
    "A": ("polynomial", (301.0,)),
}
_IDENTIFIED_NRMSE = (1.23, 1.34)  # mean and largest record NRMSE of the fit [%]


def paper_prototype_damper() -> SpencerDamper:
    """The shipped paper damper, identified from noisy synthetic records (see the module doc)."""
    return SpencerDamper(
        **{name: CurrentLaw(kind, c) for name, (kind, c) in _IDENTIFIED.items()},  # type: ignore[arg-type]
        n=2.0,
        k1=0.0,
        x0=0.0,
        eta=0.0,
        max_input=2.0,
        stroke=0.15,
        coil_resistance=paper_coil_resistance(),
        provenance=(
            "Paper prototype damper: identified by cargoride.damper.identify.fit_records from "
            "synthetic virtual-UTM records of the reference damper (0.25 and 0.5 Hz, +-15 mm, "
            "0..2 A in 0.5 A steps, 1 % load-cell noise; force NRMSE mean "
            f"{_IDENTIFIED_NRMSE[0]:.2f} %, max {_IDENTIFIED_NRMSE[1]:.2f} %), "
            f"generated by benchmarks/identify_paper_damper.py. {_RESISTANCE_NOTE}"
        ),
    )


_RESISTANCE_NOTE = (
    "Coil resistance derived from the design geometry (3 coils of 250 turns of 0.8 mm copper "
    "wire, 1.72e-8 ohm m at 20 C), not measured."
)


def paper_coil_resistance() -> float:
    """The paper damper's coil resistance, derived from :func:`paper_geometry` (3 coils of
    250 turns of 0.8 mm copper wire around a mean turn of 83.7 mm, in series: 197 m of wire),
    not measured: :func:`cargoride.damper.design.coil_resistance`, 6.77 ohm. [ohm]"""
    return coil_resistance(paper_geometry())


@functools.cache
def paper_geometry() -> DamperGeometry:
    """The paper's damper: Table 1, plus assumptions sized to the paper's force targets.

    From the paper (Table 1, eq. 4, §2): bore 95 mm, piston 93 mm, annular gap 1 mm, 3 coils
    of 22 mm wound with 0.8 mm wire, ``a1, a2, a3 = 1.43e-6, 4.74e-4, -1``, 2 A maximum.

    Assumed (the paper does not give them):

    - rod diameter 25 mm: a rod for a 6.5 kN damper, which leaves an effective piston area
      (the annulus of a double-ended damper) of 63.0 cm^2.
    - relative permeability of the fluid 4: 25 vol% iron spheres give 2.0 by Maxwell-Garnett
      mixing; chain formation in the field raises it, and commercial fluids of 20-30 vol%
      quote about 3 to 5.
    - 250 turns per coil: 25 turns of 0.8 mm wire per layer over 22 mm, 10 layers (a winding
      7.3 mm deep, well inside the piston).
    - coil gap 2 mm: the winding sits 1 mm below the pole surface (potting), so the annulus over
      the coil is twice the valve gap, which makes eq. (12)'s coefficients positive.
    - fluid density 2620 kg/m^3: the volume-weighted mean of 25 % carbonyl iron
      (7860 kg/m^3), 67 % H-68 oil (870 kg/m^3) and 8 % lithium grease (900 kg/m^3).
    - fluid viscosity 0.294 Pa s: the H-68 oil at 25 C (a laboratory test), 152.8 cSt by
      the ASTM D341 (Walther) line through the paper's 68 cSt at 40 C and 9 cSt at 100 C,
      times 870 kg/m^3, times 2.21 for 25 vol% spheres (Krieger-Dougherty, maximum packing
      0.64, intrinsic viscosity 2.5). The grease's thickening is not counted.

    Solved (with :func:`size_to_targets`) so that the peak force of the 1 Hz, +-15 mm design
    test is 3000 N at 0 A and 6500 N at 2 A:

    - active length ``L_a`` = 30.0 mm (the passive force fixes it at 0 A);
    - magnetic path width ``h`` = 8.19 mm (the field at 2 A: B = 0.153 T). Read as the fluid
      gap of eq. (5) (``h = d``), the same field would need about 31 turns; with a few hundred
      turns ``h`` is an effective length that also carries the steel's reluctance and leakage.
      Only ``mu N / h`` enters the force.

    With these values eq. (4)'s yield stress is zero below 0.90 A (B < 0.069 T), so the
    design model gives no field force at 0.5 A (the paper's Table 2 measures 1.41 times the
    off-state force there).

    Returns
    -------
    The geometry (cached; it is immutable).
    """
    density = 0.25 * 7860.0 + 0.67 * 870.0 + 0.08 * 900.0
    carrier_viscosity = _walther_viscosity(25.0, (40.0, 68.0), (100.0, 9.0)) * 870.0
    start = DamperGeometry(
        rod_diameter=0.025,
        active_length=0.02,
        turns=250.0,
        relative_permeability=4.0,
        magnetic_path_width=0.01,
        coil_gap=0.002,
        fluid_density=density,
        fluid_viscosity=carrier_viscosity * _krieger_dougherty(0.25),
    )
    return size_to_targets(start)


def _walther_viscosity(
    temperature: float, first: tuple[float, float], second: tuple[float, float]
) -> float:
    """Kinematic viscosity of a mineral oil at ``temperature`` [C], by ASTM D341. [m^2/s]

    ``first`` and ``second`` are two (temperature [C], viscosity [cSt]) points of the oil.
    """

    def line(point: tuple[float, float]) -> tuple[float, float]:
        t, nu = point
        return math.log10(t + 273.15), math.log10(math.log10(nu + 0.7))

    (x1, y1), (x2, y2) = line(first), line(second)
    x = math.log10(temperature + 273.15)
    y = y1 + (y2 - y1) * (x - x1) / (x2 - x1)
    return (10.0 ** (10.0**y) - 0.7) * 1e-6


def _krieger_dougherty(volume_fraction: float, max_fraction: float = 0.64) -> float:
    """Relative viscosity of a suspension of hard spheres (intrinsic viscosity 2.5). [-]"""
    return (1.0 - volume_fraction / max_fraction) ** (-2.5 * max_fraction)
