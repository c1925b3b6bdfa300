"""Named parameter sets, one module per source, and the registry that names them."""

from __future__ import annotations

from cargoride.exports import lazy_exports

# Public name -> the module that defines it, imported on first use (cargoride.exports).
_EXPORTS = {
    "DAMPER_PRESETS": "cargoride.presets.registry",
    "VEHICLE_PRESETS": "cargoride.presets.registry",
    "damper_preset": "cargoride.presets.registry",
    "vehicle_preset": "cargoride.presets.registry",
    "QUARTER_CAR_PRESETS": "cargoride.presets.registry",
    "quarter_car_preset": "cargoride.presets.registry",
    "baig_quarter_car": "cargoride.presets.baig",
    "baig_vehicle_damper": "cargoride.presets.baig",
    "paper_corner": "cargoride.presets.corner",
    "LAYOUTS": "cargoride.presets.paper",
    "LAYOUT_CARGO_MASS": "cargoride.presets.paper",
    "PAPER_RIG": "cargoride.presets.paper",
    "PAPER_ROADS": "cargoride.presets.paper",
    "TABLE_METRICS": "cargoride.presets.paper",
    "paper_configuration": "cargoride.presets.paper",
    "paper_road_table": "cargoride.presets.paper",
    "paper_geometry": "cargoride.presets.paper_damper",
    "paper_prototype_damper": "cargoride.presets.paper_damper",
    "paper_reference_damper": "cargoride.presets.paper_damper",
    "spencer1997": "cargoride.presets.spencer1997",
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
