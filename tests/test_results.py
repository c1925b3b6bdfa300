"""Result Dataset: channels, units, attributes, netCDF round trip, metrics."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cargoride.errors import InputError
from cargoride.metrics import RUN_METRICS, amplitude_spectrum, flatten, peak, rms
from cargoride.results import load_result
from cargoride.road import BumpRoad
from cargoride.simulation import simulate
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
    assert list(data.cargo_item.values) == ["m5", "m3", "m4"]
    assert data.time.size == 2001  # 4 s at 500 Hz, both ends
    np.testing.assert_allclose(data.damper_current.values, 0.5)
    assert json.loads(data.attrs["scenario"]) == {"name": "test"}
    assert data.attrs["steps"] > 0 and data["status"] == Status.SUCCESS


def test_item_acceleration_is_the_pallet_point_acceleration(bump_result, paper_a):
    """At an item at (x, y) from the pallet's centre of mass: z'' - x theta'' + y phi''
    (small-angle rigid-body kinematics, docs/cargo_metrics.md)."""
    from cargoride.vehicle import build_model

    model = build_model(paper_a)
    data = bump_result.data
    for name, (x, y) in model.items.items():
        expected = data.z_p_acc - x * data.theta_p_acc + y * data.phi_p_acc
        np.testing.assert_allclose(data.item_acceleration.sel(cargo_item=name), expected, atol=1e-9)


def test_accelerations_are_derivatives_of_rates(bump_result):
    data = bump_result.data
    t = data.time.values
    # consistency: central differences (numpy.gradient) of the rate output; their O(h^2) error
    # at h = 2 ms is 1e-3 m/s^2 here (peak 1.7 m/s^2): 2e-2 m/s^2 is a margin over it
    numeric = np.gradient(data.z_p_rate.values, t)
    np.testing.assert_allclose(numeric[5:-5], data.z_p_acc.values[5:-5], atol=2e-2)


def test_tyre_force_static_part(bump_result, paper_a):
    from cargoride.vehicle import build_model

    static = build_model(paper_a).static_tyre_load()
    np.testing.assert_allclose(bump_result.data.tyre_force.values[0], static)
    # static equilibrium: the tyres carry the whole weight, chassis 1800 kg + 4 x 225 kg wheels
    # (paper Table 3) + 2621 kg on the secondary springs (321 kg frame, 2300 kg cargo), at g_n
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
    x = 0.3 * np.sin(2 * np.pi * 2.0 * t)  # whole cycles: peak A, RMS A / sqrt 2, one line A
    assert peak(x) == pytest.approx(0.3, rel=1e-6)
    assert rms(x) == pytest.approx(0.3 / np.sqrt(2), rel=1e-6)
    f, a = amplitude_spectrum(x, 1000.0)
    assert f[np.argmax(a)] == pytest.approx(2.0)
    assert a.max() == pytest.approx(0.3, rel=1e-6)


def test_summary_metrics(bump_result):
    # the definitions max |x| and sqrt(mean x^2), recomputed with numpy
    m = bump_result.metrics()
    assert m["peak_z_p"] == pytest.approx(np.max(np.abs(bump_result.data.z_p.values)))
    assert m["rms_phi_p"] == pytest.approx(np.sqrt(np.mean(bump_result.data.phi_p.values**2)))
    assert {"peak_acc_m5", "rms_acc_m4", "peak_damper_force"} <= set(flatten(m).data_vars)


def test_every_variable_and_coordinate_has_cf_attributes(bump_result):
    """CF 1.10 §3.1-3.3: units and long_name on every variable and coordinate (string labels:
    long_name); time has its standard_name; status its flag_values and flag_meanings."""
    data = bump_result.data
    for name, variable in data.variables.items():
        assert "long_name" in variable.attrs, name
        if variable.dtype.kind == "f":
            assert "units" in variable.attrs, name
    assert data.time.attrs["standard_name"] == "time"
    assert list(data.status.attrs["flag_values"]) == [int(s) for s in Status]
    assert data.status.attrs["flag_meanings"].split()[0] == "success"
    assert list(data.cargo_item.values) == ["m5", "m3", "m4"]  # ds.item.values was .item()


def test_saved_file_is_compressed_cf_and_reads_back_bit_identical(bump_result, tmp_path):
    path = bump_result.save(tmp_path / "r.nc")
    plain = tmp_path / "plain.nc"
    bump_result.data.to_netcdf(plain, engine="h5netcdf")
    assert path.stat().st_size < 0.8 * plain.stat().st_size
    loaded = load_result(path).data
    for name, variable in bump_result.data.variables.items():
        np.testing.assert_array_equal(loaded[name].values, variable.values, err_msg=str(name))
    assert loaded.attrs["Conventions"] == "CF-1.10"
    assert {"title", "history", "source"} <= set(loaded.attrs)
    assert loaded["z_p"].encoding["zlib"] and loaded["z_p"].encoding["complevel"] == 4


def test_voltage_driven_damper_input_is_in_volts():
    """The Spencer et al. (1997) damper is driven by a voltage (their command voltage u)."""
    from cargoride.presets.paper import paper_configuration
    from cargoride.presets.spencer1997 import spencer1997

    result = simulate(paper_configuration("C", damper=spencer1997()), BumpRoad(), 1.0, duration=1.0)
    assert result.data.damper_current.attrs["units"] == "V"
    assert "voltage" in result.data.damper_current.attrs["long_name"]


def test_metrics_come_from_the_registry(bump_result):
    """Every metric has its registry name, units and kept dimension; peaks and RMS equal their
    definitions max |x| and sqrt(mean x^2) (paper Tables 4 and 5) sample for sample."""
    m = bump_result.metrics()
    data = bump_result.data
    assert list(m.data_vars) == [metric.name for metric in RUN_METRICS]
    for metric in RUN_METRICS:
        assert m[metric.name].attrs["units"] == metric.units
        assert m[metric.name].dims == (() if metric.keeps is None else (metric.keeps,))
    acc = data.item_acceleration.sel(cargo_item="m3").values
    assert float(m.peak_acc.sel(cargo_item="m3")) == np.max(np.abs(acc))
    assert float(m.rms_acc.sel(cargo_item="m3")) == np.sqrt(np.mean(acc**2))
    stroke = data.damper_stroke.values
    assert float(m.peak_damper_stroke) == float(m.peak_stroke.max()) == np.max(np.abs(stroke))
    assert list(flatten(m).data_vars)[6:9] == ["peak_acc_m5", "peak_acc_m3", "peak_acc_m4"]
    assert f"{m['peak_z_p']:.3f}" == f"{np.max(np.abs(data.z_p.values)):.3f}"  # the README's
