"""Result Dataset: channels, units, attributes, netCDF round trip, metrics."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cargoride.errors import InputError
from cargoride.metrics import amplitude_spectrum, peak, rms
from cargoride.results import load_result
from cargoride.road import BumpRoad
from cargoride.simulate import simulate
from cargoride.solver.status import Status
from cargoride.vehicle.assembly import COORDINATES


@pytest.fixture(scope="module")
def bump_result(paper_a):
    return simulate(
        paper_a, BumpRoad(), 0.5, duration=4.0, sample_rate=500.0, scenario={"name": "test"}
    )


def test_every_channel_has_units(bump_result):
    data = bump_result.data
    for name in COORDINATES:
        assert data[name].attrs["units"] in ("m", "rad")
        assert data[f"{name}_rate"].attrs["units"] in ("m/s", "rad/s")
        assert data[f"{name}_acc"].attrs["units"] in ("m/s^2", "rad/s^2")
    for name in (
        "damper_force",
        "damper_stroke",
        "damper_velocity",
        "damper_current",
        "road_height",
        "item_acceleration",
        "tyre_force",
    ):
        assert "units" in data[name].attrs
    assert list(data.damper.values) == ["fl", "fr", "rl", "rr"]
    assert list(data.item.values) == ["m5", "m3", "m4"]
    assert data.time.size == 2001
    np.testing.assert_allclose(data.damper_current.values, 0.5)
    assert json.loads(data.attrs["scenario"]) == {"name": "test"}
    assert data.attrs["steps"] > 0 and data["status"] == Status.SUCCESS


def test_item_acceleration_is_the_pallet_point_acceleration(bump_result, paper_a):
    """At an item at (x, y) from the pallet's centre of mass: z'' - x theta'' + y phi''."""
    from cargoride.vehicle import build_model

    model = build_model(paper_a)
    data = bump_result.data
    for name, (x, y) in model.items.items():
        expected = data.z_p_acc - x * data.theta_p_acc + y * data.phi_p_acc
        np.testing.assert_allclose(data.item_acceleration.sel(item=name), expected, atol=1e-9)


def test_accelerations_are_derivatives_of_rates(bump_result):
    data = bump_result.data
    t = data.time.values
    numeric = np.gradient(data.z_p_rate.values, t)
    np.testing.assert_allclose(numeric[5:-5], data.z_p_acc.values[5:-5], atol=2e-2)


def test_tyre_force_static_part(bump_result, paper_a):
    from cargoride.vehicle import build_model

    static = build_model(paper_a).static_tyre_load()
    np.testing.assert_allclose(bump_result.data.tyre_force.values[0], static)
    assert static.sum() == pytest.approx((1800 + 2621 + 900) * 9.80665)


def test_netcdf_round_trip(bump_result, tmp_path):
    path = bump_result.save(tmp_path / "r.nc")
    loaded = load_result(path)
    np.testing.assert_array_equal(loaded.data.z_p.values, bump_result.data.z_p.values)
    assert loaded.data.z_p.attrs["units"] == "m"
    assert loaded.scenario == {"name": "test"}
    assert not list(tmp_path.glob("*.tmp"))
    with pytest.raises(InputError):
        load_result(tmp_path / "missing.nc")


def test_metrics_peak_rms_spectrum():
    t = np.arange(0, 10, 1e-3)
    x = 0.3 * np.sin(2 * np.pi * 2.0 * t)
    assert peak(x) == pytest.approx(0.3, rel=1e-6)
    assert rms(x) == pytest.approx(0.3 / np.sqrt(2), rel=1e-6)
    f, a = amplitude_spectrum(x, 1000.0)
    assert f[np.argmax(a)] == pytest.approx(2.0)
    assert a.max() == pytest.approx(0.3, rel=1e-6)


def test_summary_metrics(bump_result):
    m = bump_result.metrics()
    assert m["peak_z_p"] == pytest.approx(np.max(np.abs(bump_result.data.z_p.values)))
    assert m["rms_phi_p"] == pytest.approx(np.sqrt(np.mean(bump_result.data.phi_p.values**2)))
    assert {"peak_acc_m5", "rms_acc_m4", "peak_damper_force"} <= set(m)
