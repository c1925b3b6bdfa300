"""The inverse question of the paper study: the force scale that reproduces a Table 4 row."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargoride.batch import simulate_batch
from cargoride.presets.paper import PAPER_ROADS, paper_configuration
from cargoride.studies.paper_inverse import _crossings, implied_force_range, inverse_force_scales


def test_crossings_are_exact_for_a_value_linear_in_log_scale():
    scales = np.geomspace(0.01, 10.0, 7)
    values = 2.0 * np.log(scales) + 3.0  # crosses 3 at s = 1, 5 at s = e
    assert _crossings(scales, values, 3.0) == pytest.approx([1.0])
    assert _crossings(scales, values, 5.0) == pytest.approx([math.e])
    assert _crossings(scales, np.log(scales) ** 2, 100.0) == []
    both = _crossings(scales, np.abs(np.log(scales)), 1.0)  # too weak and too strong
    assert both == pytest.approx([1 / math.e, math.e])


def test_found_scale_reproduces_the_paper_bump_heave():
    """Run the paper's truck at the interpolated scale: its RMS heave is the paper's value
    (to the interpolation error of the 10-point grid, here 5 %)."""
    table = inverse_force_scales(np.geomspace(0.003, 3.0, 10), roads=("bump",))
    assert set(table["metric"]) == {"peak_z_p", "rms_z_p"} and len(table) == 6
    hits = table[np.isfinite(table["force_scale"]) & (table["metric"] == "rms_z_p")]
    assert len(hits) >= 1
    row = hits.iloc[0]
    config = paper_configuration("A").with_damper_force_scale(row["force_scale"])
    out = simulate_batch(config, PAPER_ROADS["bump"], row["current"], channels="metrics")
    assert float(out.data["rms_z_p"].values[0]) == pytest.approx(row["paper"], rel=0.05)
    ranges = implied_force_range(table)
    assert set(ranges["road"]) == {"bump"} and len(ranges) == 2
