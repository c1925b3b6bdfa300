"""What the cargo feels: item accelerations, packaging, spectra, shock, fatigue and comfort.

Pure functions of sampled accelerations (numpy in, dataclasses of arrays out), SI inside,
spectra in g^2/Hz and peaks in g (g = 9.80665 m/s^2). ``docs/cargo_metrics.md`` describes each
metric, its formula and source.
"""

from __future__ import annotations

from cargoride.exports import lazy_exports

# Public name -> the module that defines it, imported on first use (cargoride.exports): importing
# one module of the package (kinematics, for every result) does not load scipy.signal.
_EXPORTS = {
    "RideMetrics": "cargoride.cargo.comfort",
    "WEIGHTINGS": "cargoride.cargo.comfort",
    "ride_metrics": "cargoride.cargo.comfort",
    "weighted_acceleration": "cargoride.cargo.comfort",
    "weighting_filter": "cargoride.cargo.comfort",
    "weighting_magnitude": "cargoride.cargo.comfort",
    "CrossSpectra": "cargoride.cargo.cross_spectra",
    "band_matrix": "cargoride.cargo.cross_spectra",
    "combination_grms": "cargoride.cargo.cross_spectra",
    "combination_psd": "cargoride.cargo.cross_spectra",
    "real_cross_spectra": "cargoride.cargo.cross_spectra",
    "FatigueSpectra": "cargoride.cargo.fatigue",
    "fatigue_spectra_from_psd": "cargoride.cargo.fatigue",
    "fatigue_spectra_from_time": "cargoride.cargo.fatigue",
    "rainflow_cycles": "cargoride.cargo.fatigue",
    "response_rms_from_psd": "cargoride.cargo.fatigue",
    "AXES": "cargoride.cargo.kinematics",
    "axis_rows": "cargoride.cargo.kinematics",
    "in_g": "cargoride.cargo.kinematics",
    "item_positions": "cargoride.cargo.kinematics",
    "LinearBasis": "cargoride.cargo.linear",
    "check_basis": "cargoride.cargo.linear",
    "linear_basis": "cargoride.cargo.linear",
    "point_acceleration": "cargoride.cargo.kinematics",
    "MovingRms": "cargoride.cargo.nonstationary",
    "kurtosis": "cargoride.cargo.nonstationary",
    "moving_rms": "cargoride.cargo.nonstationary",
    "Cushion": "cargoride.cargo.packaging",
    "CushionResponse": "cargoride.cargo.packaging",
    "Exceedance": "cargoride.cargo.packaging",
    "cushion_response": "cargoride.cargo.packaging",
    "exceedances": "cargoride.cargo.packaging",
    "BandMargins": "cargoride.cargo.profiles",
    "EquivalentTestTime": "cargoride.cargo.profiles",
    "PROFILE_AXES": "cargoride.cargo.profiles",
    "Profile": "cargoride.cargo.profiles",
    "ProfileAxis": "cargoride.cargo.profiles",
    "band_margins": "cargoride.cargo.profiles",
    "equivalent_test_time": "cargoride.cargo.profiles",
    "load_profile": "cargoride.cargo.profiles",
    "standard_profile": "cargoride.cargo.profiles",
    "standard_profiles": "cargoride.cargo.profiles",
    "third_octave_bands": "cargoride.cargo.profiles",
    "base_response": "cargoride.cargo.sdof",
    "ramp_invariant_filter": "cargoride.cargo.sdof",
    "ShockSpectrum": "cargoride.cargo.shock",
    "octave_grid": "cargoride.cargo.shock",
    "shock_response_spectrum": "cargoride.cargo.shock",
    "shock_response_spectrum_by_scaling": "cargoride.cargo.shock",
    "Psd": "cargoride.cargo.spectra",
    "acceleration_psd": "cargoride.cargo.spectra",
    "breakpoint_power": "cargoride.cargo.spectra",
    "grms": "cargoride.cargo.spectra",
    "loglog_interpolate": "cargoride.cargo.spectra",
    "record_duration": "cargoride.cargo.spectra",
    "random_road_duration": "cargoride.cargo.spectra",
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
