"""Property-based tests (hypothesis): any scenario either runs to finite outputs or raises a
cargoride error naming what is wrong; never another exception (issue 6)."""

from __future__ import annotations

import math
import os

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cargoride.errors import CargorideError
from cargoride.scenario import scenario_from_dict

EXAMPLES = int(os.environ.get("CARGORIDE_HYPOTHESIS_EXAMPLES", "400"))
ODD_NUMBERS = st.sampled_from([0.0, -1.0, 1e-12, 1e12, math.nan, math.inf, -math.inf, 1e300])
NUMBER = st.one_of(st.floats(-10, 1e6), ODD_NUMBERS, st.integers(-5, 10))
ANYTHING = st.one_of(
    NUMBER, st.text(max_size=5), st.none(), st.booleans(), st.lists(NUMBER, max_size=5)
)

ROADS = {
    "harmonic": ("height", "wavelength", "speed"),
    "bump": ("height", "length", "speed", "distance"),
    "iso8608": ("speed", "k", "class", "seed", "spacing", "fade_in", "coherence"),
    "four-post": ("amplitude", "frequency"),
    "measured": ("file", "speed"),
}
TRUCK = (
    "wheel_mass",
    "tyre_stiffness",
    "tyre_damping",
    "primary_stiffness",
    "primary_damping",
    "chassis_mass",
    "front_axle",
    "rear_axle",
    "half_track",
)


@st.composite
def scenarios(draw):
    data: dict = {
        "duration": draw(st.one_of(st.floats(0.01, 0.4), ODD_NUMBERS)),
        "sample_rate": draw(st.one_of(st.floats(1.0, 300.0), ODD_NUMBERS)),
    }
    if draw(st.booleans()):
        data["current"] = draw(st.one_of(NUMBER, st.lists(st.floats(0, 2.5), max_size=5)))
    kind = draw(st.sampled_from([*ROADS, "bumpy", None]))
    road: dict = {"type": kind} if kind else {}
    for key in draw(st.lists(st.sampled_from(ROADS.get(kind, ("height",))), max_size=3)):
        road[key] = draw(ANYTHING)
    if draw(st.integers(0, 9)) == 0:
        road[draw(st.text(min_size=1, max_size=6))] = 1.0  # an unknown key
    data["road"] = road
    vehicle: dict = {}
    if draw(st.booleans()):
        vehicle["truck"] = {
            k: draw(NUMBER) for k in draw(st.lists(st.sampled_from(TRUCK), max_size=2))
        }
    if draw(st.booleans()):
        vehicle["layout"] = draw(st.sampled_from(["A", "B", "C", "D", ""]))
    if draw(st.booleans()):
        vehicle["cargo"] = [
            {
                "name": draw(st.sampled_from(["a", "b", "a b", ""])),
                "mass": draw(NUMBER),
                "x": draw(NUMBER),
                "y": draw(NUMBER),
            }
            for _ in range(draw(st.integers(0, 2)))
        ]
    if draw(st.booleans()):
        vehicle["geometry"] = draw(st.sampled_from(["layout", "paper-table3", "other"]))
    if vehicle:
        data["vehicle"] = vehicle
    if draw(st.booleans()):
        data["damper"] = {
            "preset": draw(
                st.sampled_from(["paper-prototype", "paper-reference", "spencer1997", "spencr"])
            )
        }
    if draw(st.booleans()):
        data["solver"] = {"rtol": draw(NUMBER)}
    return data


def run_or_reject(data: dict) -> bool:
    """True if it ran, False if it was rejected with a cargoride error."""
    try:
        result = scenario_from_dict(data, "generated.toml").run(throw=False)
    except CargorideError as error:
        assert str(error)  # a message, never empty
        return False
    if result.ok:
        for name in ("z_p", "theta_p", "phi_p", "damper_force", "item_acceleration"):
            assert np.all(np.isfinite(result.data[name].values)), name
    else:
        assert "at t =" in result.message
    return True


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenarios())
def test_any_scenario_runs_or_gets_a_clean_error(data):
    run_or_reject(data)


@settings(max_examples=60, deadline=None)
@given(
    st.floats(0.0, 2.0),
    st.sampled_from(["A", "B", "C"]),
    st.sampled_from(["layout", "paper-table3"]),
    st.integers(0, 2**31 - 1),
)
def test_valid_scenarios_give_finite_outputs(current, layout, geometry, seed):
    data = {
        "duration": 0.5,
        "sample_rate": 200.0,
        "current": current,
        "vehicle": {"layout": layout, "geometry": geometry},
        "road": {"type": "iso8608", "k": 6, "seed": seed},
    }
    assert run_or_reject(data)
