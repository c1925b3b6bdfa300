"""Named parameter sets, one module per source, and the registry that names them."""

from __future__ import annotations

import importlib
from typing import Any

# Public name -> the module that defines it; imported on first use (PEP 562), so that
# importing one submodule does not import them all.
_EXPORTS = {
    "DAMPER_PRESETS": "cargoride.presets.registry",
    "VEHICLE_PRESETS": "cargoride.presets.registry",
    "damper_preset": "cargoride.presets.registry",
    "vehicle_preset": "cargoride.presets.registry",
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

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(_EXPORTS[name]), name)


def __dir__() -> list[str]:
    return __all__
