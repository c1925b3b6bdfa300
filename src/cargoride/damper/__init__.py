"""MR dampers: the design model (eqs. 1-13), the Spencer model, the virtual test rig, records and
identification."""

from __future__ import annotations

from cargoride.exports import lazy_exports

# Public name -> the module that defines it, imported on first use (cargoride.exports).
_EXPORTS = {
    "DamperGeometry": "cargoride.damper.design",
    "coil_resistance": "cargoride.damper.design",
    "damper_force": "cargoride.damper.design",
    "design_test": "cargoride.damper.sizing",
    "peak_forces": "cargoride.damper.sizing",
    "size_to_targets": "cargoride.damper.sizing",
    "CurrentLaw": "cargoride.damper.spencer",
    "SpencerDamper": "cargoride.damper.spencer",
    "force_history": "cargoride.damper.spencer",
    "harmonic_force": "cargoride.damper.spencer",
    "loop_energy": "cargoride.damper.spencer",
    "peak_force_ratio": "cargoride.damper.spencer",
    "run_test": "cargoride.damper.rig",
    "run_programme": "cargoride.damper.rig",
    "write_records": "cargoride.damper.rig",
    "TestRecord": "cargoride.damper.records",
    "smooth_velocity": "cargoride.damper.records",
    "read_csv": "cargoride.damper.record_files",
    "read_mat": "cargoride.damper.record_files",
    "read_record": "cargoride.damper.record_files",
    "read_records": "cargoride.damper.record_files",
    "write_csv": "cargoride.damper.record_files",
    "FitOptions": "cargoride.damper.identify",
    "FitResult": "cargoride.damper.identify",
    "fit_records": "cargoride.damper.identify",
    "nrmse": "cargoride.damper.identify",
    "record_nrmse": "cargoride.damper.identify",
    "simulate_record": "cargoride.damper.identify",
    "damper_from_dict": "cargoride.damper.io",
    "damper_to_dict": "cargoride.damper.io",
    "load_damper": "cargoride.damper.io",
    "save_damper": "cargoride.damper.io",
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
