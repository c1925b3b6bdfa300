"""Geometry -> element rows J -> M, K, C; static sag; cargo layout -> centre of mass, inertia."""

from cargoride.vehicle.assembly import COORDINATES, VehicleModel, build_model
from cargoride.vehicle.layout import MassProperties, mass_properties
from cargoride.vehicle.parameters import (
    CargoItem,
    Pallet,
    SecondarySuspension,
    Truck,
    TruckConfiguration,
)

__all__ = [
    "COORDINATES",
    "CargoItem",
    "MassProperties",
    "Pallet",
    "SecondarySuspension",
    "Truck",
    "TruckConfiguration",
    "VehicleModel",
    "build_model",
    "mass_properties",
]
