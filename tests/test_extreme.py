"""Extreme but legal scenarios (issue 6): they finish within tolerance, or stop with an error
that gives the time and the state, and the partial result is kept and flagged."""

from __future__ import annotations

import numpy as np
import pytest

from cargoride.scenario import scenario_from_dict
from cargoride.simulation import SolverOptions, simulate

EXTREME = {
    "ISO class H at 30 m/s": {"road": {"type": "iso8608", "class": "H", "speed": 30.0}},
    "zero current, zero primary damping": {
        "current": 0.0, "vehicle": {"truck": {"primary_damping": 0.0}}, "road": {"type": "bump"},
    },
    "very stiff secondary springs": {
        "vehicle": {"secondary": {"spring_stiffness": 1e8}}, "road": {"type": "bump"},
    },
    "tiny wheel masses": {"vehicle": {"truck": {"wheel_mass": 0.5}}, "road": {"type": "bump"}},
    "full current on the roughest road": {
        "current": 2.0, "road": {"type": "iso8608", "class": "H", "speed": 30.0},
    },
}  # fmt: skip


@pytest.mark.parametrize("name", list(EXTREME))
def test_extreme_scenarios_finish_within_tolerance(name):
    """Each runs to the end; a looser-tolerance run agrees with a tighter one. Convergence
    check: the reference is the same integrator at rtol 1e-9; the default rtol 1e-6 run must
    agree to 1e-5 of each channel's peak, 10 times the default rtol as against scipy Radau in
    test_solver (observed: 2e-9 to 3e-8 over these five cases)."""
    scenario = scenario_from_dict({**EXTREME[name], "duration": 3.0, "sample_rate": 500.0})
    result = scenario.run()
    tight = simulate(scenario.configuration(), scenario.road_model(), scenario.current,
                     duration=3.0, sample_rate=500.0, solver=SolverOptions(rtol=1e-9))  # fmt: skip
    for channel in ("z_p", "theta_p", "phi_p", "z_c"):
        scale = float(np.max(np.abs(tight.data[channel].values)))
        error = float(np.max(np.abs(result.data[channel].values - tight.data[channel].values)))
        assert error <= 1e-5 * scale + 1e-12, channel
    stats = result.data.attrs
    assert stats["steps"] > 0 and stats["min_step"] > 0 and "rejected_steps" in stats


def test_roughest_road_warns_about_stroke_and_lift_off():
    # 10 s: the rear-left stroke passes the +-150 mm limit after 5 s (0.141 m in the first 5 s)
    result = scenario_from_dict({**EXTREME["ISO class H at 30 m/s"], "duration": 10.0}).run()
    text = " ".join(result.warnings)
    assert "stroke" in text and "tensile" in text


def test_same_scenario_and_seed_bit_identical():
    data = {"duration": 2.0, "road": {"type": "iso8608", "k": 7, "seed": 11}, "current": 0.3}
    a = scenario_from_dict(data).run().data
    b = scenario_from_dict(data).run().data
    for name in ("z_p", "theta_p", "phi_p", "damper_force", "road_height"):
        np.testing.assert_array_equal(a[name].values, b[name].values)
    other = scenario_from_dict({**data, "road": {**data["road"], "seed": 12}}).run().data
    assert not np.array_equal(a.z_p.values, other.z_p.values)


def test_result_records_what_reproduces_it():
    import json

    from cargoride import __version__

    data = {"duration": 0.5, "road": {"type": "iso8608", "k": 6, "seed": 4}}
    result = scenario_from_dict(data).run()
    attrs = result.data.attrs
    assert attrs["cargoride_version"] == __version__
    scenario = json.loads(attrs["scenario"])
    assert scenario["road"]["seed"] == 4 and scenario["solver"]["rtol"] == 1e-6
    again = scenario_from_dict(scenario).run()
    np.testing.assert_array_equal(again.data.z_p.values, result.data.z_p.values)
    assert json.loads(attrs["solver"])["method"] == "dopri5"
