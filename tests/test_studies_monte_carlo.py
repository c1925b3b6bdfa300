"""Monte Carlo over road seeds (cargoride.studies.monte_carlo): statistics against numpy, and
the median over seeds of an item's RMS acceleration against the linear random-vibration closed
form on an ISO 8608 road."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from cargoride.errors import InputError
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.road_profile import ISO_BAND
from cargoride.studies.monte_carlo import (
    percentile_standard_error,
    road_seed_monte_carlo,
    seed_statistics,
)
from cargoride.vehicle import build_model
from tests.conftest import dashpot

C_DAMPER = 3000.0  # [N s/m], the MR damper's linear limit (Spencer et al. 1997: a dashpot)
SPEED, DURATION, SEEDS = 12.0, 60.0, 24
G = 9.80665  # [m/s^2], standard gravity (CGPM 1901)


def test_seed_statistics_are_numpys() -> None:
    rng = np.random.default_rng(1)
    values = rng.normal(2.0, 0.5, size=(40, 3))
    data = xr.Dataset(
        {"x": (("seed", "cargo_item"), values, {"units": "g"}), "label": ("seed", ["a"] * 40)}
    )
    stats = seed_statistics(data, percentiles=(10, 50, 97.5))
    assert stats["statistic"].values.tolist() == ["mean", "std", "sem", "p10", "p50", "p97.5"]
    assert "label" not in stats and stats["x"].attrs["units"] == "g"
    x = stats["x"]
    np.testing.assert_allclose(x.sel(statistic="mean"), values.mean(0), rtol=1e-14)
    np.testing.assert_allclose(x.sel(statistic="std"), values.std(0, ddof=1), rtol=1e-14)
    np.testing.assert_allclose(x.sel(statistic="sem"), values.std(0, ddof=1) / np.sqrt(40))
    for q in (10, 50, 97.5):
        np.testing.assert_allclose(x.sel(statistic=f"p{q:g}"), np.percentile(values, q, axis=0))
    with pytest.raises(InputError, match="percentiles"):
        seed_statistics(data, percentiles=(101,))


def test_percentile_standard_error_of_the_median() -> None:
    # Kendall & Stuart vol. 1 §10.10: the median of n normal draws has standard error
    # sqrt(pi / 2) sigma / sqrt(n) = 1.2533 sigma / sqrt(n).
    assert percentile_standard_error(2.0, 100, 50) == pytest.approx(np.sqrt(np.pi / 2) * 0.2)


def linear_item_rms_g(model, gd0: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Stationary RMS [g] of each item's vertical acceleration: sigma^2 = integral over the ISO
    8608 band of Gd(n) |H(2 pi n v)|^2 dn, Gd(n) = Gd(n0) (n / n0)^-2 with n0 = 0.1 cycles/m
    (ISO 8608:2016), H the linear model's response, ``-w^2 row (K - w^2 M + i w C)^-1
    (B_k + i w B_c) u`` with u = (1, 1, e^-iwT, e^-iwT): identical tracks, the rear axle a
    wheelbase T = L / v behind (the response spectral density is |H|^2 times the input's:
    Newland, An Introduction to Random Vibrations, ch. 7)."""
    c = model.C + C_DAMPER * model.damper_rows.T @ model.damper_rows
    delay = model.config.truck.wheelbase / SPEED
    n = np.geomspace(*ISO_BAND, 20001)
    rows = model.item_rows()
    response = np.empty((n.size, rows.shape[0]))
    for i, spatial in enumerate(n):
        w = 2.0 * np.pi * spatial * SPEED
        u = np.array([1.0, 1.0, np.exp(-1j * w * delay), np.exp(-1j * w * delay)])
        q = np.linalg.solve(
            model.K - w**2 * model.M + 1j * w * c, (model.B_k + 1j * w * model.B_c) @ u
        )
        response[i] = np.abs(w**2 * (rows @ q)) ** 2
    psd = gd0 * (n / 0.1) ** -2
    return np.sqrt(np.trapezoid(psd[:, None] * response, n, axis=0)) / G


def test_median_item_rms_over_seeds_is_the_linear_closed_form() -> None:
    config = paper_configuration("A", "layout", damper=dashpot(C_DAMPER))
    road = ISO8608Road(speed=SPEED, k=7.0, coherence="identical")
    mc = road_seed_monte_carlo(
        config, road, range(SEEDS), 0.0, duration=DURATION, sample_rate=200.0, workers=2
    )
    expected = linear_item_rms_g(build_model(config), road.gd0)
    stats = mc.statistics["rms_g_z"]
    assert mc.data["rms_g_z"].sizes["seed"] == SEEDS
    # The run starts at rest and the road fades in: the first t0 = (fade-in + wheelbase) / v
    # plus 2 s of settling are not stationary, which can lower the RMS by up to t0 / (2 T).
    t0 = (road.fade_in + config.truck.wheelbase) / SPEED + 2.0
    start = t0 / (2.0 * DURATION)
    for item, sigma in zip(stats["cargo_item"].values, expected, strict=True):
        one = stats.sel(cargo_item=item)
        error = percentile_standard_error(float(one.sel(statistic="std")), SEEDS, 50.0)
        median = float(one.sel(statistic="p50"))
        assert sigma * (1.0 - start) - 3.0 * error <= median <= sigma + 3.0 * error, item
        assert float(one.sel(statistic="p5")) < median < float(one.sel(statistic="p95"))
        assert error < 0.01 * sigma  # the check is tight: 24 seeds of 60 s
