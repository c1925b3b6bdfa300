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

EXAMPLES = int(os.environ.get("CARGORIDE_HYPOTHESIS_EXAMPLES", "200"))
ODD_NUMBERS = st.sampled_from([0.0, -1.0, 1e-12, 1e12, math.nan, math.inf, -math.inf, 1e300])
NUMBER = st.one_of(st.floats(-10, 1e6), ODD_NUMBERS, st.integers(-5, 10))
ANYTHING = st.one_of(
    NUMBER, st.text(max_size=5), st.none(), st.booleans(), st.lists(NUMBER, max_size=5)
)

ROADS = {
    "harmonic": ("height", "wavelength", "speed"),
    "bump": ("height", "length", "speed", "distance"),
    "haversine": ("height", "length", "speed", "distance"),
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


# Ranges a user would give (paper Table 3 and §4 values within a factor of about 3), so that
# three generated scenarios in four run and the physics checks of run_or_reject are exercised.
VALID_ROADS = {
    "harmonic": {
        "height": st.floats(0.005, 0.15),
        "wavelength": st.floats(1.0, 20.0),
        "speed": st.floats(1.0, 25.0),
    },
    "bump": {
        "height": st.floats(0.01, 0.2),
        "length": st.floats(0.3, 3.0),
        "speed": st.floats(0.5, 15.0),
        "distance": st.floats(0.0, 2.0),
    },
    "haversine": {
        "height": st.floats(0.01, 0.2),
        "length": st.floats(0.3, 3.0),
        "speed": st.floats(0.5, 15.0),
        "distance": st.floats(0.0, 2.0),
    },
    "iso8608": {
        "speed": st.floats(2.0, 25.0),
        "k": st.integers(3, 7),
        "seed": st.integers(0, 2**31 - 1),
    },
    "four-post": {"amplitude": st.floats(0.001, 0.05), "frequency": st.floats(0.5, 15.0)},
}
VALID_TRUCK = {
    "wheel_mass": st.floats(100.0, 400.0),
    "tyre_stiffness": st.floats(5e4, 1.5e5),
    "tyre_damping": st.floats(0.0, 1500.0),
    "primary_stiffness": st.floats(1e4, 6e4),
    "primary_damping": st.floats(200.0, 4000.0),
    "chassis_mass": st.floats(900.0, 3000.0),
}


CURRENT = st.floats(0.0, 2.0)


@st.composite
def valid_scenarios(draw):
    """A scenario inside the ranges above: it must run (or fail with its time, never raise)."""
    kind = draw(st.sampled_from(list(VALID_ROADS)))
    road = {"type": kind} | {
        k: draw(v) for k, v in VALID_ROADS[kind].items() if draw(st.booleans())
    }
    truck = {k: draw(v) for k, v in VALID_TRUCK.items() if draw(st.integers(0, 3)) == 0}
    return {
        "duration": draw(st.floats(0.05, 0.4)),
        "sample_rate": draw(st.floats(50.0, 300.0)),
        "current": draw(st.one_of(CURRENT, st.lists(CURRENT, min_size=4, max_size=4))),
        "road": road,
        "vehicle": {
            "layout": draw(st.sampled_from(["A", "B", "C"])),
            "geometry": draw(st.sampled_from(["layout", "paper-table3"])),
            "truck": truck,
        },
        "damper": {"preset": draw(st.sampled_from(["paper-prototype", "paper-reference"]))},
    }


@st.composite
def scenarios(draw):
    if draw(st.integers(0, 3)) > 0:
        return draw(valid_scenarios())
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
        road = data.get("road", {})
        bound = road.get("height", road.get("amplitude"))
        if road.get("type") in ("harmonic", "bump", "four-post") and isinstance(bound, float):
            # the road never leaves +-H (eq. 27, 28), and starts level for a bump
            assert np.abs(result.data["road_height"].values).max() <= bound * (1 + 1e-12)
        if road.get("type") == "haversine" and isinstance(bound, float):
            # 0 .. H, to the compiled spline's error (below 1.3e-9 H: HAVERSINE_SEGMENTS)
            heights = result.data["road_height"].values
            assert heights.max() <= bound * (1 + 2e-9) and heights.min() >= -2e-9 * bound
    else:
        assert "at t =" in result.message
    return True


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenarios())
def test_any_scenario_runs_or_gets_a_clean_error(data):
    run_or_reject(data)


@settings(max_examples=EXAMPLES // 4, deadline=None)
@given(valid_scenarios())
def test_scenarios_in_range_run(data):
    assert run_or_reject(data)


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
