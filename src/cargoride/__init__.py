"""cargoride: MR-damped secondary suspension for sensitive cargo on a light truck.

The main entry points load on first use (PEP 562), so that ``import cargoride`` and the command
line stay quick:

>>> import cargoride
>>> result = cargoride.simulate(
...     cargoride.paper_configuration("A"), cargoride.BumpRoad(), 0.5, duration=2.0
... )
>>> result.ok, round(float(result.metrics()["peak_z_p"]), 4) > 0
(True, True)
"""

from cargoride.compiled_cache import drop_stale
from cargoride.exports import lazy_exports
from cargoride.version import __version__

drop_stale()  # before any compiled function loads from the cache (see compiled_cache)

# Public name -> the module that defines it (cargoride.exports).
_EXPORTS = {
    "simulate": "cargoride.simulation",
    "simulate_batch": "cargoride.batch",
    "simulate_quarter_car": "cargoride.quarter_car",
    "BatchResult": "cargoride.batch",
    "Result": "cargoride.results",
    "load_result": "cargoride.results",
    "load_scenario": "cargoride.scenario",
    "Scenario": "cargoride.scenario",
    "SolverOptions": "cargoride.solver.options",
    "Status": "cargoride.solver.status",
    "METRICS": "cargoride.metrics",
    "HarmonicRoad": "cargoride.road",
    "BumpRoad": "cargoride.road",
    "ISO8608Road": "cargoride.road",
    "MeasuredRoad": "cargoride.road",
    "FourPostRig": "cargoride.road",
    "HaversineBumpRoad": "cargoride.road",
    "TruckConfiguration": "cargoride.vehicle.parameters",
    "CargoItem": "cargoride.vehicle.parameters",
    "build_model": "cargoride.vehicle.assembly",
    "QuarterCar": "cargoride.vehicle.quarter_car",
    "ThreeMassCar": "cargoride.vehicle.quarter_car",
    "paper_configuration": "cargoride.presets.paper",
    "damper_preset": "cargoride.presets.registry",
    "vehicle_preset": "cargoride.presets.registry",
    "quarter_car_preset": "cargoride.presets.registry",
    "ControlLaw": "cargoride.control",
    "run_study": "cargoride.studies.runner",
    "CargorideError": "cargoride.errors",
    "InputError": "cargoride.errors",
    "SimulationError": "cargoride.errors",
}

_names, __getattr__, _dir = lazy_exports(__name__, _EXPORTS)
__all__ = ["__version__", *_names]


def __dir__() -> list[str]:
    return sorted({*globals(), *_dir()})
