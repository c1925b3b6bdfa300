"""What the cargo feels: item accelerations, packaging, spectra, shock, fatigue and comfort.

Pure functions of sampled accelerations (numpy in, dataclasses of arrays out), SI inside,
spectra in g^2/Hz and peaks in g (g = 9.80665 m/s^2). ``docs/cargo_metrics.md`` describes each
metric, its formula and source.
"""

from cargoride.cargo.comfort import (
    WEIGHTINGS,
    RideMetrics,
    ride_metrics,
    weighted_acceleration,
    weighting_filter,
    weighting_magnitude,
)
from cargoride.cargo.fatigue import (
    FatigueSpectra,
    fatigue_spectra_from_psd,
    fatigue_spectra_from_time,
    rainflow_cycles,
    response_rms_from_psd,
)
from cargoride.cargo.kinematics import AXES, in_g, item_positions, point_acceleration
from cargoride.cargo.nonstationary import MovingRms, kurtosis, moving_rms
from cargoride.cargo.packaging import (
    Cushion,
    CushionResponse,
    Exceedance,
    cushion_response,
    exceedances,
)
from cargoride.cargo.profiles import (
    PROFILE_AXES,
    BandMargins,
    EquivalentTestTime,
    Profile,
    ProfileAxis,
    band_margins,
    equivalent_test_time,
    load_profile,
    standard_profile,
    standard_profiles,
    third_octave_bands,
)
from cargoride.cargo.sdof import base_response, ramp_invariant_filter
from cargoride.cargo.shock import (
    ShockSpectrum,
    item_shock_response_spectra,
    octave_grid,
    shock_response_spectrum,
)
from cargoride.cargo.spectra import (
    Psd,
    acceleration_psd,
    breakpoint_power,
    grms,
    loglog_interpolate,
    record_duration,
)

__all__ = [
    "AXES",
    "PROFILE_AXES",
    "WEIGHTINGS",
    "BandMargins",
    "Cushion",
    "CushionResponse",
    "EquivalentTestTime",
    "Exceedance",
    "FatigueSpectra",
    "MovingRms",
    "Profile",
    "ProfileAxis",
    "Psd",
    "RideMetrics",
    "ShockSpectrum",
    "acceleration_psd",
    "band_margins",
    "base_response",
    "breakpoint_power",
    "cushion_response",
    "equivalent_test_time",
    "exceedances",
    "fatigue_spectra_from_psd",
    "fatigue_spectra_from_time",
    "grms",
    "in_g",
    "item_positions",
    "item_shock_response_spectra",
    "kurtosis",
    "load_profile",
    "loglog_interpolate",
    "moving_rms",
    "octave_grid",
    "point_acceleration",
    "rainflow_cycles",
    "record_duration",
    "ramp_invariant_filter",
    "response_rms_from_psd",
    "ride_metrics",
    "shock_response_spectrum",
    "standard_profile",
    "standard_profiles",
    "third_octave_bands",
    "weighted_acceleration",
    "weighting_filter",
    "weighting_magnitude",
]
