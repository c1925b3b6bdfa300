"""The controller's sensors (noise, low-pass, delay) and actuator (slew-rate limit), compiled.

Closed forms: a first-order low-pass ``tau y' + y = x`` with ``tau = 1 / (2 pi f_c)`` driven by
a signal held between samples (zero-order hold) has the exact sampled solution
``y_n = y_(n-1) + (1 - exp(-T / tau)) (x_n - y_(n-1))`` (Franklin, Powell & Workman, *Digital
Control of Dynamic Systems*, 3rd ed., §6.3, the ZOH equivalent), so its step response at the
samples is ``1 - exp(-n T / tau)``. The noise generator is splitmix64 (Steele, Lea & Flood
2014, "Fast splittable pseudorandom number generators", OOPSLA) with Box-Muller, checked here
against a plain-Python implementation of the same words.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargoride.batch import simulate_batch
from cargoride.control import SENSORS, ControlLaw, Sensor
from cargoride.errors import InputError
from cargoride.road import ISO8608Road
from cargoride.scenario import scenario_from_dict
from cargoride.simulation import simulate
from cargoride.solver import kernel
from cargoride.solver.case import prepare_case

RATE = 1000.0
MASK = 2**64 - 1
GOLDEN = 0x9E3779B97F4A7C15


def _mix(z: int) -> int:
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def python_normal(seed: int, stream: int, sample: int) -> float:
    """The kernel's noise_normal, in plain Python integers."""
    key = _mix((_mix((seed + GOLDEN) & MASK) + stream * GOLDEN) & MASK)
    z1 = _mix((key + (2 * sample + 1) * GOLDEN) & MASK)
    z2 = _mix((key + (2 * sample + 2) * GOLDEN) & MASK)
    u1 = ((z1 >> 11) + 1.0) * 2.0**-53
    u2 = (z2 >> 11) * 2.0**-53
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


def sensed(paper_a, law: ControlLaw, signal: np.ndarray, sensor: str = "v_s") -> np.ndarray:
    """What ``sensor`` of damper 0 reports for the true ``signal``, sample after sample."""
    case = prepare_case(paper_a, ISO8608Road(seed=1), 0.0, duration=0.1, control=law)
    system = case.system
    work = kernel.new_work(system)
    c = int(system[kernel.S_CONTROL])
    index = SENSORS.index(sensor)
    return np.array(
        [kernel.sense(system, c, work, 0, index, float(v), n) for n, v in enumerate(signal)]
    )


# Without the compiler (NUMBA_DISABLE_JIT=1, the mutation run) numpy warns of the uint64
# products that wrap modulo 2^64, which is what splitmix64 means.
@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
def test_the_noise_is_the_splitmix64_box_muller_normal():
    for seed, stream, sample in [(0, 0, 0), (1, 5, 17), (2**40 + 3, 23, 123_456)]:
        assert kernel.noise_normal(seed, stream, sample) == python_normal(seed, stream, sample)
    draws = np.array([kernel.noise_normal(7, 3, n) for n in range(20_000)])
    assert abs(draws.mean()) < 4.0 / math.sqrt(draws.size)  # mean 0 within 4 sigma
    # standard errors of n = 20 000 standard normals: 1 / sqrt(2 n) = 0.005 for the standard
    # deviation (0.03 is 6 of them), 1 / sqrt(n) = 0.007 for a correlation (0.03 is 4)
    assert draws.std() == pytest.approx(1.0, abs=0.03)
    other = np.array([kernel.noise_normal(7, 4, n) for n in range(20_000)])
    assert abs(np.corrcoef(draws, other)[0, 1]) < 0.03  # streams independent


def test_the_low_pass_step_response_is_the_sampled_first_order_one(paper_a):
    """A step of 1 after one sample at 0: y_n = 1 - exp(-2 pi f_c n T) (ZOH equivalent)."""
    cutoff = 20.0
    law = ControlLaw("skyhook", sensors={"v_s": Sensor(cutoff=cutoff)})
    step = np.r_[0.0, np.ones(200)]
    n = np.arange(step.size)
    expected = np.where(n == 0, 0.0, 1.0 - np.exp(-2.0 * np.pi * cutoff * n / RATE))
    np.testing.assert_allclose(sensed(paper_a, law, step), expected, rtol=0, atol=1e-12)


def test_the_delay_shifts_by_whole_samples(paper_a):
    """A delay of 3.4 ms at 1 kHz is floor(3.4) = 3 whole samples, the input held before."""
    law = ControlLaw("skyhook", sensors={"a_s": Sensor(delay=0.0034), "v_s": Sensor(delay=0.01)})
    ramp = np.arange(1.0, 51.0)
    out = sensed(paper_a, law, ramp, "a_s")
    d = 3  # 3.4 ms at 1 kHz
    np.testing.assert_array_equal(out[d:], ramp[:-d])
    np.testing.assert_array_equal(out[:d], np.full(d, ramp[0]))  # before the delay: the first
    np.testing.assert_array_equal(sensed(paper_a, law, ramp, "v_u"), ramp)  # an ideal sensor


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # as above
def test_noise_then_low_pass_then_delay(paper_a):
    """The chain written out: the plain-Python splitmix64 noise, the ZOH first-order low-pass
    (Franklin, Powell & Workman, module docstring) and the whole-sample delay."""
    std, cutoff, delay = 0.5, 50.0, 2
    sensor = Sensor(noise=std, cutoff=cutoff, delay=delay / RATE)
    law = ControlLaw("skyhook", sensors={"v_rel": sensor}, seed=11)
    signal = np.sin(np.arange(40) / 5.0)
    a = -math.expm1(-2.0 * math.pi * cutoff / RATE)
    stream = kernel.N_SENSORS * 0 + SENSORS.index("v_rel")
    noisy = signal + std * np.array([python_normal(11, stream, n) for n in range(signal.size)])
    filtered = np.empty_like(noisy)
    filtered[0] = noisy[0]
    for n in range(1, noisy.size):
        filtered[n] = filtered[n - 1] + a * (noisy[n] - filtered[n - 1])
    expected = np.r_[np.full(delay, filtered[0]), filtered[:-delay]]
    np.testing.assert_allclose(sensed(paper_a, law, signal, "v_rel"), expected, atol=1e-14)


def test_noisy_sensors_are_bit_identical_across_runs_and_batch_and_single(paper_a):
    """Seeded noise: the same seed gives the same run, alone or in a batch (in any position)
    and on any number of threads; another seed another run."""
    sensors = {"v_s": Sensor(noise=0.05), "v_rel": Sensor(noise=0.02, cutoff=100.0)}
    law = ControlLaw("skyhook", sensors=sensors, seed=4)
    road = ISO8608Road(seed=3)
    one = simulate(paper_a, road, duration=1.0, control=law)
    again = simulate(paper_a, road, duration=1.0, control=law)
    for name in ("z_p", "damper_current", "damper_force"):
        assert np.array_equal(one.data[name].values, again.data[name].values)
    laws = [ControlLaw("skyhook"), law, ControlLaw("skyhook", sensors=sensors, seed=5)]
    batch = simulate_batch(paper_a, road, duration=1.0, control=laws, workers=2)
    for name in ("z_p", "damper_current"):
        assert np.array_equal(batch.data[name].values[1], one.data[name].values)
    assert not np.array_equal(batch.data["z_p"].values[0], one.data["z_p"].values)  # no noise
    assert not np.array_equal(batch.data["z_p"].values[2], one.data["z_p"].values)  # seed 5
    metrics = simulate_batch(paper_a, road, duration=1.0, control=laws, channels="metrics")
    # consistency: the metrics-only batch against the single run's metric
    assert float(metrics.data["rms_z_p"].values[1]) == pytest.approx(
        float(one.metrics()["rms_z_p"]), rel=1e-12
    )


def test_the_slew_rate_limits_the_held_command(paper_a):
    """With no coil lag the current is the held command: it changes by at most slew / rate
    per controller sample, and reaches both limits on a rough road."""
    slew = 100.0  # [A/s]: 0.1 A per sample at 1 kHz
    law = ControlLaw("skyhook", slew_rate=slew)
    result = simulate(paper_a, ISO8608Road(seed=2), duration=2.0, control=law)
    current = result.data["damper_current"].values  # 1 kHz output: one sample per command
    assert np.abs(np.diff(current, axis=0)).max() <= slew / RATE * (1 + 1e-12)
    assert current.max() == pytest.approx(2.0) and current.min() == 0.0  # [0, I_max = 2 A]
    free = simulate(paper_a, ISO8608Road(seed=2), duration=2.0, control=ControlLaw("skyhook"))
    assert np.abs(np.diff(free.data["damper_current"].values, axis=0)).max() == 2.0


def test_ideal_sensors_and_no_slew_limit_change_nothing(paper_a):
    """Sensors given with no noise, filter or delay are the true state: bit for bit."""
    road = ISO8608Road(seed=2)
    plain = simulate(paper_a, road, duration=0.5, control=ControlLaw("sh_add"))
    ideal = ControlLaw("sh_add", sensors={name: Sensor() for name in SENSORS}, seed=9)
    same = simulate(paper_a, road, duration=0.5, control=ideal)
    assert np.array_equal(plain.data["z_p"].values, same.data["z_p"].values)


def test_sensor_settings_in_a_scenario_and_their_errors():
    base = {"duration": 0.2, "road": {"type": "bump"}}
    control = {"law": "skyhook", "slew_rate": 50.0, "seed": 3,
               "sensors": {"v_s": {"noise": 0.1, "cutoff": 30.0, "delay": 0.002}}}  # fmt: skip
    law = scenario_from_dict(base | {"control": control}).control_law()
    assert law.sensors["v_s"] == Sensor(noise=0.1, cutoff=30.0, delay=0.002)
    assert law.slew_rate == 50.0 and law.seed == 3
    assert "sensors" in law.describe() and law.attrs()["sensors"]["v_s"]["cutoff"] == 30.0
    bad = [
        ({"sensors": {"speed": {"noise": 0.1}}}, "control.sensors"),
        ({"sensors": {"v_s": {"noise": -1.0}}}, "control.sensors.v_s.noise"),
        ({"sensors": {"v_s": {"cutoff": 0.0}}}, "control.sensors.v_s.cutoff"),
        ({"slew_rate": 0.0}, "control.slew_rate"),
    ]
    for patch, field in bad:
        with pytest.raises(InputError) as caught:
            scenario_from_dict(base | {"control": {"law": "skyhook"} | patch}).control_law()
        assert caught.value.field == field
    with pytest.raises(InputError, match="delay"):
        ControlLaw("skyhook", sensors={"v_s": Sensor(delay=20.0)})  # 20 000 samples


def test_the_controller_settings_are_in_the_provenance(paper_a, tmp_path):
    """The law, its sensors, slew limit and seed travel with the result into its netCDF file
    and with a batch's Dataset."""
    import json

    import xarray as xr

    law = ControlLaw("skyhook", slew_rate=300.0, seed=2, sensors={"a_s": Sensor(cutoff=40.0)})
    result = simulate(paper_a, ISO8608Road(seed=1), duration=0.2, control=law)
    result.save(tmp_path / "r.nc")
    saved = json.loads(xr.open_dataset(tmp_path / "r.nc", engine="h5netcdf").attrs["control"])
    assert saved["law"] == "skyhook" and saved["slew_rate"] == 300.0 and saved["seed"] == 2
    assert saved["sensors"] == {"a_s": {"noise": 0.0, "cutoff": 40.0, "delay": 0.0}}
    assert ControlLaw(**saved) == law  # the settings rebuild the law
    batch = simulate_batch(paper_a, ISO8608Road(seed=1), duration=0.2, control=law)
    assert json.loads(batch.data.attrs["control"]) == saved


def test_new_work_layout_with_delay_buffers(paper_a):
    """The kernel's work array (solver/kernel.py): WORK_SIZE slots, then one delay buffer of L
    samples per damper and sensor (L = 4 for 3 ms at 1 kHz: the sample itself and the three
    before it); the commands at their initial values and every sensor filter unset (NaN) until
    its first sample."""
    law = ControlLaw("skyhook", sensors={"a_s": Sensor(delay=0.003, cutoff=30.0)})
    system = prepare_case(paper_a, ISO8608Road(seed=1), 0.0, duration=0.1, control=law).system
    work = kernel.new_work(system)
    assert work.size == kernel.WORK_SIZE + kernel.N_DAMPER * kernel.N_SENSORS * 4
    filters = work[kernel.FILTERS : kernel.FILTERS + kernel.N_DAMPER * kernel.N_SENSORS]
    assert np.all(np.isnan(filters))
    command = int(system[kernel.S_COMMAND])
    np.testing.assert_array_equal(
        work[kernel.COMMAND : kernel.COMMAND + 4], system[command : command + 4]
    )
    np.testing.assert_array_equal(work[kernel.RING :], 0.0)
