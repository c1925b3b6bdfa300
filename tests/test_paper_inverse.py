"""The inverse question of the paper study: the force scale that reproduces a Table 4 row."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargoride.batch import simulate_batch
from cargoride.presets.paper import PAPER_ROADS, paper_configuration
from cargoride.studies.paper_inverse import _crossings, implied_force_range, inverse_force_scales


def test_crossings_are_exact_for_a_value_linear_in_log_scale():
    """Closed form: ``v = 2 ln s + 3`` crosses v at ``s = exp((v - 3) / 2)``; interpolation in
    log s is exact for it."""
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


def _synthetic_grid(worst: np.ndarray, status: np.ndarray | None = None):
    import xarray as xr

    scales = [0.01, 0.1, 1.0]
    roads = ["bump", "random"]
    values = worst.reshape(len(roads), 1, len(scales), 1)  # road, current, scale, item
    grid = xr.Dataset(
        {
            "rms_g_z": (("road", "current", "force_scale", "cargo_item"), values),
            "status": (
                ("road", "current", "force_scale"),
                np.zeros(values.shape[:3], int) if status is None else status,
            ),
        },  # fmt: skip
        coords={"road": roads, "current": [0.0], "force_scale": scales, "cargo_item": ["m1"]},
    )
    reference = grid.isel(force_scale=-1, drop=True)
    return grid, reference


def test_sized_scale_minimises_the_geometric_mean_of_the_roads_ratios():
    from cargoride.studies.paper_inverse import sized_force_scale

    # bump: 0.5 x, 0.8 x, 1 x the paper's; random: 3 x, 1 x, 1 x -> geometric means
    # sqrt(1.5) = 1.22, sqrt(0.8) = 0.894, 1: s = 0.1 (a plain mean of the ratios agrees;
    # the minimum of the bump road alone, s = 0.01, is not chosen)
    grid, reference = _synthetic_grid(np.array([0.5, 0.8, 1.0, 3.0, 1.0, 1.0]))
    scale, table = sized_force_scale(grid, reference)
    assert scale == 0.1
    np.testing.assert_allclose(table["score"], [math.sqrt(1.5), math.sqrt(0.8), 1.0])
    # a failed run at s = 0.1 (status not success) rules that scale out
    status = np.zeros((2, 1, 3), int)
    status[1, 0, 1] = 3
    scale, table = sized_force_scale(*_synthetic_grid(np.array([0.5, 0.8, 1, 3, 1, 1]), status))
    assert scale == 1.0 and math.isnan(table.loc[0.1, "score"])
