"""The seed paper's truck, pallet, cargo, roads and rig (paper Table 3, §4.1 and §4.2).

Given by the paper (Table 3): wheel mass 225 kg, tyre 75 kN/m, primary spring 25 kN/m and damper
1224.745 N s/m per corner, chassis 1800 kg, axles at +1.52 / -2.28 m, wheels at +-0.82 m, pallet
frame 321 kg with corners at x = +-1.52 m, y = +-0.61 m, secondary springs 25 kN/m per corner,
cargo masses m5 = 1200 kg (pallet centre), m3 = 400 kg (front, co-driver = right side) and
m4 = 700 kg (rear, driver = left side) as §4.2 states (Table 3 swaps m3 and m4).

Assumptions (the paper gives none of these):
- inertias: chassis a uniform plate over wheelbase x track, pallet frame a uniform
  3.04 m x 1.22 m plate, cargo items uniform boxes standing on the deck;
- item boxes and positions: m5 a 1.2 x 1.0 x 1.0 m box at the pallet centre; m3 a
  0.8 x 0.6 x 0.8 m box centred at (+1.0, -0.3) m; m4 a 0.8 x 0.6 x 0.8 m box at (-1.0, +0.3) m
  (front-right and rear-left quarters, as far out as the boxes allow);
- geometry "paper-table3" puts the loaded pallet's centre of mass at Table 3's point
  (-0.76, +0.305) m for every layout, as the paper's Tables 4 and 5 do; "layout" uses the items;
- the four dampers: the paper-prototype MR damper (see :mod:`cargoride.presets.paper_damper`).
"""

from __future__ import annotations

from cargoride.damper.spencer import SpencerDamper
from cargoride.errors import UnknownNameError
from cargoride.presets.paper_damper import paper_prototype_damper
from cargoride.road import BumpRoad, FourPostRig, HarmonicRoad, ISO8608Road, Road
from cargoride.vehicle.parameters import (
    CargoItem,
    Pallet,
    SecondarySuspension,
    Truck,
    TruckConfiguration,
)

M5 = CargoItem("m5", 1200.0, x=0.0, y=0.0, length=1.2, width=1.0, height=1.0)
M3 = CargoItem("m3", 400.0, x=1.0, y=-0.3, length=0.8, width=0.6, height=0.8)
M4 = CargoItem("m4", 700.0, x=-1.0, y=0.3, length=0.8, width=0.6, height=0.8)

LAYOUTS: dict[str, tuple[CargoItem, ...]] = {
    "A": (M5, M3, M4),  # 2300 kg of cargo, 2621 kg on the springs
    "B": (M5, M3),  # A without m4: 1600 kg
    "C": (M5,),  # m5 only: 1200 kg, balanced
}
LAYOUT_CARGO_MASS = {name: sum(item.mass for item in items) for name, items in LAYOUTS.items()}
"""Cargo mass of each layout (paper §4.2: 2300, 1600, 1200 kg). [kg]"""

PAPER_HARMONIC = HarmonicRoad()  # §4.1.2: 0.10 m, 5 m wavelength, 4 m/s (the defaults)
PAPER_BUMP = BumpRoad()  # §4.1.1: 0.15 m high, 1.2 m long, 1.5 m/s (the defaults)
PAPER_RANDOM = ISO8608Road(seed=1)  # §4.1.3: k = 7 at 12 m/s (the defaults); our seed
PAPER_ROADS: dict[str, Road] = {
    "harmonic": PAPER_HARMONIC,
    "bump": PAPER_BUMP,
    "random": PAPER_RANDOM,
}
"""The paper's three roads. Their numbers are the road classes' defaults (:mod:`cargoride.road`);
the random road's realisation is not in the paper, seed 1 is ours."""

PAPER_ROAD_FIELDS: dict[str, tuple[str, ...]] = {
    "harmonic": ("height", "wavelength", "speed"),
    "bump": ("height", "length", "speed"),
    "random": ("k", "speed", "seed"),
}
"""The fields of each paper road that the paper (or, for the seed, the paper study) sets."""

ROAD_NAMES = {"harmonic": "harmonic road", "bump": "speed bump", "random": "ISO 8608 random road"}

PAPER_RIG = FourPostRig()
"""The four-post rig of the paper's Fig. 11 study: its amplitude (10 mm, the class default) is
an assumption, the paper does not state it."""

TABLE_METRICS = ("peak_z_p", "peak_theta_p", "peak_phi_p", "rms_z_p", "rms_theta_p", "rms_phi_p")
"""The columns of the paper's Tables 4 and 5: peak and RMS of pallet heave, pitch and roll."""

_ROAD_TYPES = {HarmonicRoad: "harmonic", BumpRoad: "bump", ISO8608Road: "iso8608"}


def paper_road_table(name: str) -> dict[str, object]:
    """The scenario ``[road]`` table of paper road ``name`` (a key of :data:`PAPER_ROADS`).

    Parameters
    ----------
    name : ``harmonic``, ``bump`` or ``random``.

    Returns
    -------
    dict
        ``type`` and the fields of :data:`PAPER_ROAD_FIELDS`.
    """
    if name not in PAPER_ROADS:
        raise UnknownNameError("paper road", name, PAPER_ROADS)
    road = PAPER_ROADS[name]
    table: dict[str, object] = {"type": _ROAD_TYPES[type(road)]}
    table.update({field: getattr(road, field) for field in PAPER_ROAD_FIELDS[name]})
    return table


def paper_configuration(
    layout: str = "A", geometry: str = "paper-table3", damper: SpencerDamper | None = None
) -> TruckConfiguration:
    """The paper's truck with cargo layout ``layout`` and geometry mode ``geometry``.

    Parameters
    ----------
    layout : ``A``, ``B`` or ``C`` (:data:`LAYOUTS`).
    geometry : ``paper-table3`` or ``layout`` (see the module docstring).
    damper : the four dampers; default the paper-prototype damper.

    Returns
    -------
    TruckConfiguration
    """
    if layout not in LAYOUTS:
        raise UnknownNameError("layout", layout, LAYOUTS)
    d = damper if damper is not None else paper_prototype_damper()
    return TruckConfiguration(
        truck=Truck(),
        pallet=Pallet(),
        secondary=SecondarySuspension(dampers=(d, d, d, d)),
        cargo=LAYOUTS[layout],
        geometry=geometry,  # type: ignore[arg-type]
        name=f"paper-{layout}",
    )
