"""Model validity said where the user looks (issue 12): a warning when a pallet angle goes
beyond the small-angle model (the paper's geometry on the ISO road rolls the pallet by
0.2-0.28 rad)."""

from __future__ import annotations

import math

import pytest

from cargoride.batch import simulate_batch
from cargoride.presets.paper import paper_configuration
from cargoride.road import BumpRoad, ISO8608Road
from cargoride.simulation import SMALL_ANGLE_LIMIT, simulate, small_angle_warnings


def test_small_angle_warning_states_the_angle_the_limit_and_the_error():
    # closed form: 0.28 rad = 16.04 deg, 1 - cos(0.28) = 3.89 %
    (warning,) = small_angle_warnings({"phi_p": 0.28, "theta_p": 0.05})
    assert warning.startswith("pallet roll phi_p reaches 0.28 rad (16.0 deg)")
    assert "0.1 rad (5.7 deg)" in warning and "3.9 %" in warning
    assert small_angle_warnings({"phi_p": SMALL_ANGLE_LIMIT, "theta_p": -1.0}) == []
    # the limit's meaning: cos(0.1 rad) is 1 to 0.5 % (1 - cos 0.1 = 0.0049958)
    assert math.isclose(1 - math.cos(SMALL_ANGLE_LIMIT), 0.005, rel_tol=0.001)


@pytest.fixture(scope="module")
def iso_run():
    return simulate(paper_configuration("A"), ISO8608Road(), 0.0, duration=10.0, sample_rate=200.0)


def test_paper_geometry_on_the_iso_road_warns_about_the_roll(iso_run):
    """The roll (0.2-0.28 rad, what the model gave: not a published value) is beyond the
    0.1 rad small-angle limit; only that side is checked, and that the warning quotes it."""
    roll = float(abs(iso_run.data["phi_p"]).max())
    assert roll > SMALL_ANGLE_LIMIT
    assert any(w.startswith(f"pallet roll phi_p reaches {roll:.3g} rad") for w in iso_run.warnings)


def test_metrics_batch_gives_the_same_small_angle_warning(iso_run):
    """Consistency check: the metrics-only batch warns as the full-history run does."""
    batch = simulate_batch(paper_configuration("A"), ISO8608Road(), 0.0, duration=10.0,
                           sample_rate=200.0, channels="metrics", workers=1)  # fmt: skip
    assert batch.warnings(0) == iso_run.warnings


def test_a_bump_at_rest_angles_gives_no_small_angle_warning():
    result = simulate(paper_configuration("A"), BumpRoad(), 0.5, duration=2.0, sample_rate=200.0)
    assert not [w for w in result.warnings if "small-angle" in w]
