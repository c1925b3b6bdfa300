"""The registry of named parameter sets: what a scenario's ``preset = "..."`` can name.

The scenario reader (:mod:`cargoride.scenario`), the CLI's ``presets`` and ``damper``
commands and the studies all look names up here. Each entry names the function that builds the
set, imported only when the set is asked for, so that listing the names stays cheap.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from cargoride.errors import UnknownNameError

if TYPE_CHECKING:
    from cargoride.damper.spencer import SpencerDamper
    from cargoride.vehicle.parameters import TruckConfiguration
    from cargoride.vehicle.quarter_car import LumpedCar

DAMPER_PRESETS: dict[str, str] = {
    "paper-prototype": "cargoride.presets.paper_damper:paper_prototype_damper",
    "paper-reference": "cargoride.presets.paper_damper:paper_reference_damper",
    "spencer1997": "cargoride.presets.spencer1997:spencer1997",
    "baig-vehicle": "cargoride.presets.baig:baig_vehicle_damper",
}
"""Damper preset name -> ``module:function`` returning the :class:`SpencerDamper`."""

VEHICLE_PRESETS: dict[str, str] = {
    "paper": "cargoride.presets.paper:paper_configuration",
}
"""Vehicle preset name -> ``module:function(layout, geometry, damper)`` returning the
:class:`TruckConfiguration`."""

QUARTER_CAR_PRESETS: dict[str, str] = {
    "baig": "cargoride.presets.baig:baig_quarter_car",
    "paper-corner": "cargoride.presets.corner:paper_corner",
}
"""Lumped-car preset name -> ``module:function`` returning the
:class:`~cargoride.vehicle.quarter_car.QuarterCar` or
:class:`~cargoride.vehicle.quarter_car.ThreeMassCar`."""

DEFAULT_DAMPER = "paper-prototype"
DEFAULT_VEHICLE = "paper"


def _load(registry: dict[str, str], name: str, field: str) -> Callable[..., Any]:
    if name not in registry:
        raise UnknownNameError(field, name, registry)
    module, function = registry[name].split(":")
    return getattr(importlib.import_module(module), function)  # type: ignore[no-any-return]


def damper_preset(name: str, field: str = "damper.preset") -> SpencerDamper:
    """A named damper parameter set.

    Parameters
    ----------
    name : a key of :data:`DAMPER_PRESETS`.
    field : how the caller names the setting, for the error of an unknown name.

    Returns
    -------
    SpencerDamper
    """
    return _load(DAMPER_PRESETS, name, field)()  # type: ignore[no-any-return]


def vehicle_preset(name: str, field: str = "vehicle.preset") -> Callable[..., TruckConfiguration]:
    """The function building a named vehicle, ``(layout, geometry, damper) -> configuration``.

    Parameters
    ----------
    name : a key of :data:`VEHICLE_PRESETS`.
    field : how the caller names the setting, for the error of an unknown name.

    Returns
    -------
    Callable
        The preset's configuration function.
    """
    return _load(VEHICLE_PRESETS, name, field)


def quarter_car_preset(name: str, field: str = "quarter_car.preset") -> LumpedCar:
    """A named quarter car or three-mass car, with its defaults.

    Parameters
    ----------
    name : a key of :data:`QUARTER_CAR_PRESETS`.
    field : how the caller names the setting, for the error of an unknown name.

    Returns
    -------
    QuarterCar or ThreeMassCar
    """
    return _load(QUARTER_CAR_PRESETS, name, field)()  # type: ignore[no-any-return]


__all__ = [
    "DAMPER_PRESETS",
    "DEFAULT_DAMPER",
    "DEFAULT_VEHICLE",
    "QUARTER_CAR_PRESETS",
    "VEHICLE_PRESETS",
    "damper_preset",
    "quarter_car_preset",
    "vehicle_preset",
]
