"""Peak, RMS and amplitude spectra against closed forms (a sinusoid of amplitude a: peak a,
RMS a / sqrt 2, one spectral line of height a; a constant: its value at 0 Hz), and every run
metric of a hand-made result Dataset."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from cargoride.batch import simulate_batch
from cargoride.metrics import (
    CARGO_ITEM,
    COIL_POWER_METRICS,
    COMPILED_METRICS,
    GRMS,
    ITEM_AXIS_METRICS,
    PALLET_CHANNELS,
    RUN_METRICS,
    STATISTICS,
    Metric,
    amplitude_spectrum,
    grms_of,
    largest,
    peak,
    peak_g,
    rms,
    rms_g,
    summary,
)
from cargoride.presets.paper import paper_configuration
from cargoride.road import BumpRoad
from cargoride.simulation import simulate


def test_peak_and_rms_of_a_sinusoid():
    """Over whole periods: peak = a (sampled at the crests), RMS = a / sqrt(2); an offset b adds
    b^2 to the mean square."""
    t = np.arange(4000) / 1000.0
    x = -0.3 * np.sin(2 * np.pi * 2.0 * t)
    assert peak(x) == pytest.approx(0.3, rel=1e-12)
    assert rms(x) == pytest.approx(0.3 / np.sqrt(2), rel=1e-12)
    assert rms(x + 0.1) == pytest.approx(np.sqrt(0.3**2 / 2 + 0.1**2), rel=1e-12)
    assert peak(np.array([1.0, -2.5, 2.0])) == 2.5
    assert np.isnan(peak(np.zeros(0))) and np.isnan(rms(np.zeros(0)))


@pytest.mark.parametrize("n", [1000, 1001])
def test_amplitude_spectrum_lines(n):
    """Sinusoids on bins 1, 20 and the last one below Nyquist have one line of their
    amplitude each; the mean stays as it is at 0 Hz; the Nyquist line of an even record is not
    doubled (cos(pi k) has amplitude 1)."""
    rate = 200.0
    t = np.arange(n) / rate
    last = (n - 1) // 2
    lines = {1: 0.1, 20: 0.25, last: 0.05}
    x = 0.7 + sum(a * np.sin(2 * np.pi * k * rate / n * t + 1.0) for k, a in lines.items())
    frequency, amplitude = amplitude_spectrum(x, rate)
    np.testing.assert_allclose(frequency, np.arange(n // 2 + 1) * rate / n, rtol=1e-14)
    assert amplitude[0] == pytest.approx(0.7, rel=1e-12)
    for k, a in lines.items():
        assert amplitude[k] == pytest.approx(a, rel=1e-10)
    others = np.delete(amplitude, [0, *lines])
    assert others.max() < 1e-12
    if n % 2 == 0:
        _, nyquist = amplitude_spectrum(np.cos(np.pi * np.arange(n)), rate)
        assert nyquist[-1] == pytest.approx(1.0, rel=1e-12)
        assert nyquist[:-1].max() < 1e-12


G = 9.80665  # standard gravity [m/s^2] (3rd CGPM, 1901)
CORNER_NAMES = ("fl", "fr", "rl", "rr")
AMPLITUDES = np.array([[0.5, 1.5, 3.0], [2.0, 0.25, 4.0]])  # acc of items a, b along x, y, z


COIL_MEANS = np.array([2.0, 5.0, 0.5, 8.0])  # [W], each damper's mean coil power


def _hand_result() -> xr.Dataset:
    """A result Dataset of hand-made signals over 10 s at 1 kHz, starting at t = 1 s: sines of
    whole periods (peak a at the crests, RMS a / sqrt 2) of a different amplitude in every
    column, so that a metric read from the wrong column, axis or statistic shows."""
    t = 1.0 + np.arange(10_000) / 1000.0
    one_hz, ten_hz = np.sin(2 * np.pi * t), np.sin(2 * np.pi * 10.0 * t)
    stroke_amplitude = np.array([0.004, 0.007, 0.002, 0.005])
    wheel_offset = np.array([0.001, -0.002, 0.003, 0.0])
    tyre_force = np.full((t.size, 4), 1000.0)
    tyre_force[0, 0] = -1.0  # fl: tensile at the first sample
    tyre_force[3217:, 1] = -5.0  # fr: from t = 4.217 s on
    tyre_force[4000, 3] = 0.0  # rr: exactly zero (not tensile) at 5 s, tensile at 7.5 s
    tyre_force[6500, 3] = -0.1
    acc = AMPLITUDES[:, :, None] * ten_hz  # item, axis, time
    acc[1, 2] += 0.8  # a mean on one item's vertical axis: in the RMS, not in the Grms
    data = {
        "z_p": ("time", 0.02 * one_hz),
        "theta_p": ("time", -0.003 * one_hz),
        "phi_p": ("time", 0.001 * ten_hz),
        "item_acceleration": (("time", "cargo_item"), np.outer(ten_hz, [1.2, 3.4])),
        "acc": (("cargo_item", "axis", "time"), acc),
        "damper_stroke": (("time", "damper"), np.outer(one_hz, stroke_amplitude)),
        "damper_force": (("time", "damper"), np.outer(ten_hz, [300.0, -800.0, 500.0, 100.0])),
        "road_height": (("time", "wheel"), np.outer(0.01 * one_hz, np.ones(4))),
        "tyre_force": (("time", "wheel"), tyre_force),
        "coil_power": (("time", "damper"), np.outer(1.0 + one_hz, COIL_MEANS)),  # [W]
    }
    for corner, offset in zip(CORNER_NAMES, wheel_offset, strict=True):
        data[f"z_{corner}"] = ("time", offset + 0.005 * one_hz)
    coords = {"time": t, "cargo_item": ["a", "b"], "axis": ["x", "y", "z"],
              "damper": list(CORNER_NAMES), "wheel": list(CORNER_NAMES)}  # fmt: skip
    return xr.Dataset(data, coords=coords)


def test_every_run_metric_of_hand_signals():
    """Each metric of RUN_METRICS against its closed form: a sine's peak a and RMS a / sqrt 2
    (with a mean b: sqrt(a^2 / 2 + b^2)); in g over g = 9.80665 m/s^2; the Grms of a 10 Hz
    sine inside 1-200 Hz a / sqrt(2) / g whatever its mean (Parseval's theorem for Welch's
    1967 averaged periodogram, segments detrended); the tyre extension z_wheel - h, here
    offset + 0.005 sin - 0.01 sin, largest offset + 0.005; the first time of a negative tyre
    force (not of a zero one), NaN if never."""
    data = _hand_result()
    out = summary(data)
    assert set(out.data_vars) == {m.name for m in RUN_METRICS}
    a = 1 / np.sqrt(2)
    expected_scalars = {
        "peak_z_p": 0.02, "rms_z_p": 0.02 * a, "peak_theta_p": 0.003, "rms_theta_p": 0.003 * a,
        "peak_phi_p": 0.001, "rms_phi_p": 0.001 * a, "peak_damper_stroke": 0.007,
        "peak_damper_force": 800.0,
    }  # fmt: skip
    for name, value in expected_scalars.items():
        assert out[name].dims == () and float(out[name]) == pytest.approx(value, rel=1e-9), name
    np.testing.assert_allclose(out["peak_acc"].values, [1.2, 3.4], rtol=1e-9)
    np.testing.assert_allclose(out["rms_acc"].values, np.array([1.2, 3.4]) * a, rtol=1e-9)
    means = np.zeros((2, 3))
    means[1, 2] = 0.8
    expected_in_g = {
        "peak_g": (AMPLITUDES + means) / G,  # the crest of a sin + b, b > 0
        "rms_g": np.sqrt(AMPLITUDES**2 / 2 + means**2) / G,
        "grms": AMPLITUDES * a / G,
    }
    for j, axis in enumerate("xyz"):
        for statistic, values in expected_in_g.items():
            variable = out[f"{statistic}_{axis}"]
            assert variable.dims == ("cargo_item",)
            rtol = 1e-6 if statistic == "grms" else 1e-9
            np.testing.assert_allclose(variable.values, values[:, j], rtol=rtol, err_msg=axis)
    np.testing.assert_allclose(out["peak_stroke"].values, [0.004, 0.007, 0.002, 0.005], rtol=1e-9)
    # the coil power (I^2 R) 1 + sin over whole periods: its mean per damper, their sum, and
    # the sum times the run's length, 10 s less one sample
    np.testing.assert_allclose(out["mean_coil_power"].values, COIL_MEANS, rtol=1e-9)
    assert float(out["total_coil_power"]) == pytest.approx(COIL_MEANS.sum(), rel=1e-9)
    assert float(out["coil_energy"]) == pytest.approx(COIL_MEANS.sum() * 9.999, rel=1e-9)
    np.testing.assert_allclose(
        out["peak_tyre_extension"].values, np.array([0.001, -0.002, 0.003, 0.0]) + 0.005, rtol=1e-9
    )
    lift_off = out["lift_off_time"].values
    assert lift_off[0] == 1.0 and lift_off[1] == pytest.approx(4.217, abs=1e-12)
    assert np.isnan(lift_off[2]) and lift_off[3] == pytest.approx(7.5, abs=1e-12)
    assert list(out["wheel"].values) == list(CORNER_NAMES)


def test_largest_and_the_statistics_in_g():
    """max x (not max |x|); peak and RMS in g are those in m/s^2 over g = 9.80665 m/s^2."""
    x = np.array([-3.0, 1.5, 0.5, -0.2])
    assert largest(x) == 1.5 and np.isnan(largest(np.zeros(0)))
    assert peak_g(x) == 3.0 / G and rms_g(x) == pytest.approx(np.sqrt(np.mean(x**2)) / G, rel=1e-15)
    assert STATISTICS["max"](x) == 1.5 and STATISTICS["peak_g"](x) == 3.0 / G


def test_grms_of_short_records_and_of_every_sample_at_once():
    """Fewer than two samples have no spectrum: NaN, one per leading index (a float for a
    single record); two samples already have one; the band's frequencies are those of the
    samples' rate (1 / the time step). A Grms metric that keeps no dimension
    takes every sample of the channel as one record: for one item, that item's Grms (a 10 Hz
    sine of amplitude a: a / sqrt(2) / g, Parseval's theorem)."""
    for shape in (
        (4, 1),
        (2, 3, 1),
    ):  # (items, time) as summary() passes it; and (items, axes, time)
        one = grms_of(np.ones(shape), np.array([0.0]))
        assert isinstance(one, np.ndarray) and one.shape == shape[:-1] and np.isnan(one).all()
    single = grms_of(np.ones(1), np.array([0.0]))
    assert isinstance(single, float) and np.isnan(single)
    assert np.isfinite(grms_of(np.array([1.0, -1.0]), np.array([0.0, 0.001])))
    # The band is in Hz of the samples' own rate: at 1 kHz a 150 Hz sine is inside 1-200 Hz
    # (a / sqrt(2) / g), a 250 Hz one outside it.
    t = 1.0 + np.arange(10_000) / 1000.0
    inside, outside = (grms_of(2.0 * np.sin(2 * np.pi * f * t), t) for f in (150.0, 250.0))
    assert inside == pytest.approx(2.0 / np.sqrt(2) / G, rel=1e-6) and outside < 1e-3 * inside
    data = _hand_result().isel(cargo_item=[1])
    every = Metric("grms_all", "acc_y", GRMS, "g", "Grms", "every sample")
    roll = Metric("grms_roll", "phi_p", GRMS, "g", "Grms", "a channel over time alone")
    out = summary(data, [every, roll])
    assert out["grms_all"].dims == () and out["grms_roll"].dims == ()
    assert float(out["grms_all"]) == pytest.approx(0.25 / np.sqrt(2) / G, rel=1e-6)
    assert float(out["grms_roll"]) == pytest.approx(0.001 / np.sqrt(2) / G, rel=1e-6)


def test_item_axis_metrics_are_those_of_the_box_accelerations():
    """ITEM_AXIS_METRICS: the metrics of the items' accelerations along x, y, z (``acc``) in
    g, and no other (the CLI's table leaves them out)."""
    names = {m.name for m in ITEM_AXIS_METRICS}
    assert names == {f"{s}_{axis}" for s in ("peak_g", "rms_g", "grms") for axis in "xyz"}
    assert all(m.channel.startswith("acc_") for m in ITEM_AXIS_METRICS)


def test_coil_power_metrics_are_the_three_of_the_coil_channel():
    """COIL_POWER_METRICS: the three coil metrics of docs/control.md's table (mean per damper,
    total, energy), and no other (the CLI shows them apart from the run table)."""
    assert {m.name for m in COIL_POWER_METRICS} == {
        "mean_coil_power",
        "total_coil_power",
        "coil_energy",
    }


# The runs last: a mutant fails the hand-made signals' tests above without a compiled call.


def test_summary_of_a_run():
    """Consistency check: summary() holds max |x| and sqrt(mean x^2) of every pallet channel,
    item acceleration and damper channel of the run (written here with numpy on the Dataset's
    arrays)."""
    result = simulate(paper_configuration("A"), BumpRoad(), 0.5, duration=3.0, sample_rate=200.0)
    data = result.data
    out = summary(data)
    for name in PALLET_CHANNELS:
        values = data[name].values
        assert float(out[f"peak_{name}"]) == np.abs(values).max()
        assert float(out[f"rms_{name}"]) == pytest.approx(np.sqrt(np.mean(values**2)), rel=1e-14)
    acceleration = data["item_acceleration"]
    items = acceleration.coords[acceleration.dims[-1]].values
    for i, item in enumerate(items):
        values = acceleration.values[:, i] if acceleration.dims[0] == "time" else None
        assert values is not None
        at = {acceleration.dims[-1]: item}
        assert float(out["peak_acc"].sel(at)) == np.abs(values).max()
        rms = float(out["rms_acc"].sel(at))
        assert rms == pytest.approx(np.sqrt(np.mean(values**2)), rel=1e-14)
    assert float(out["peak_damper_stroke"]) == np.abs(data["damper_stroke"].values).max()
    assert float(out["peak_damper_force"]) == np.abs(data["damper_force"].values).max()


def test_compiled_slots_hold_the_metric_of_their_name():
    """Consistency check: a metrics-only batch (the compiled pass, read back through each
    metric's slot) gives every compiled metric as summary() reduces it from the same case's
    history (the closed forms above), for a layout of three items whose accelerations differ
    along every axis."""
    configuration = paper_configuration("C", "layout")
    road, current = BumpRoad(distance=0.5), (0.2, 0.4, 0.6, 0.8)
    history = simulate(configuration, road, current, duration=1.0).data
    batch = simulate_batch([configuration], [road], [current], duration=1.0, channels="metrics")
    expected = summary(history, COMPILED_METRICS)
    for metric in COMPILED_METRICS:
        got = batch.data[metric.name].isel(case=0)
        if metric.keeps == CARGO_ITEM:
            got = got.sel(cargo_item=history[CARGO_ITEM].values)
        np.testing.assert_allclose(
            got.values, expected[metric.name].values, rtol=1e-9, atol=1e-300, err_msg=metric.name
        )
