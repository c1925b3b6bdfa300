"""The cushioned product (one-way coupled SDOF) and its fragility exceedances."""

import numpy as np
import pytest

from cargoride.cargo.packaging import Cushion, cushion_response, exceedances
from cargoride.errors import InputError
from cargoride.vehicle.assembly import GRAVITY


def test_rms_under_white_base_acceleration_matches_closed_form() -> None:
    # Crandall & Mark (1963), Miles' equation: a 1-DOF isolator under white base
    # acceleration of one-sided
    # PSD W0 has RMS absolute acceleration^2 = (pi/2) fn W0 (Q + 1/Q), and RMS relative
    # displacement^2 = W0 Q / (4 wn^3) (W0 in (m/s^2)^2/Hz).
    fs, duration, w0 = 1000.0, 2000.0, 0.02
    rng = np.random.default_rng(11)
    base = rng.standard_normal(int(fs * duration)) * np.sqrt(w0 * fs / 2)
    for fn, q in ((5.0, 2.0), (20.0, 1.0)):
        r = cushion_response(base, fs, Cushion(fn, 1 / (2 * q)))
        expected = np.sqrt(np.pi / 2 * fn * w0 * (q + 1 / q))
        # ~3.5 standard errors of an RMS estimated over fs * duration samples of a process
        # of bandwidth ~fn / Q
        assert np.sqrt(np.mean(r.acceleration**2)) == pytest.approx(expected, rel=0.02)
        wn = 2 * np.pi * fn
        assert np.sqrt(np.mean(r.deflection**2)) == pytest.approx(
            np.sqrt(w0 * q / (4 * wn**3)), rel=0.03
        )


def test_per_axis_cushions_and_peaks() -> None:
    fs = 1000.0
    t = np.arange(20000) / fs
    base = np.stack([GRAVITY * np.sin(2 * np.pi * f * t) for f in (4.0, 8.0, 12.0)])
    r = cushion_response(base[None], fs, Cushion(np.array([4.0, 8.0, 12.0]), 0.1))
    assert r.acceleration.shape == (1, 3, 20000)
    # each axis at its own resonance: base-excitation closed form T(1) = sqrt(1 + (2 zeta)^2) /
    # (2 zeta) = 5.099 at zeta = 0.1; 3e-3 is a margin over the 1 kHz sampling of the peak
    # (at most 1 - cos(pi 12 / 1000) = 7e-4 at 12 Hz)
    np.testing.assert_allclose(r.peak_g[0], 5.099, rtol=3e-3)
    # deflection amplitude at resonance: a / (2 zeta wn^2)
    wn = 2 * np.pi * np.array([4.0, 8.0, 12.0])
    np.testing.assert_allclose(r.peak_deflection[0], GRAVITY / (2 * 0.1 * wn**2), rtol=3e-3)


def test_cushion_from_stiffness() -> None:
    # fn = sqrt(k / m) / (2 pi), zeta = c / (2 sqrt(k m)) of the linear oscillator
    c = Cushion.from_stiffness(stiffness=1.0e4, damping=200.0, mass=25.0)
    assert c.natural_frequency == pytest.approx(np.sqrt(1e4 / 25) / (2 * np.pi))
    assert c.damping_ratio == pytest.approx(200.0 / (2 * np.sqrt(1e4 * 25)))


@pytest.mark.parametrize(("fn", "zeta"), [(0.0, 0.1), (5.0, 1.2), (-1.0, 0.1)])
def test_cushion_rejects_bad_values(fn: float, zeta: float) -> None:
    with pytest.raises(InputError, match="cushion"):
        Cushion(fn, zeta)


def half_sine(peak_g: float, width: float, fs: float, start: float, n: int) -> np.ndarray:
    t = np.arange(n) / fs - start
    return np.where((t >= 0) & (t <= width), peak_g * GRAVITY * np.sin(np.pi * t / width), 0.0)


def test_exceedances_say_which_when_and_by_how_much() -> None:
    fs = 1e5
    a = np.zeros((2, 3, 20000))
    a[1, 2] = half_sine(20.0, 0.01, fs, 0.05, 20000) - half_sine(12.0, 0.01, fs, 0.15, 20000)
    found = exceedances(a, fs, critical_acceleration=15.0)
    assert len(found) == 1
    (e,) = found
    assert e.index == (1, 2)
    assert e.peak_time == pytest.approx(0.055, abs=1e-5)  # mid-pulse, to one sample (1e-5 s)
    assert 0.05 < e.start < e.peak_time < e.end < 0.06
    # |sin| > 15/20 between asin(0.75)/pi and 1 - that of the pulse
    # to two samples at 100 kHz (one at each end)
    assert e.end - e.start == pytest.approx(0.01 * (1 - 2 * np.arcsin(0.75) / np.pi), abs=2e-5)
    assert e.peak_g == pytest.approx(20.0, rel=1e-6)
    assert e.excess_g == pytest.approx(5.0, rel=1e-5)  # 20 g peak - 15 g critical
    # velocity change of a half-sine, 2 A T / pi
    assert e.velocity_change == pytest.approx(2 * 20 * GRAVITY * 0.01 / np.pi, rel=1e-6)
    assert e.damaging


def test_damage_boundary_needs_both_acceleration_and_velocity_change() -> None:
    fs = 1e5
    short = half_sine(30.0, 0.002, fs, 0.01, 5000)  # dv = 0.375 m/s
    long = half_sine(30.0, 0.02, fs, 0.01, 5000)  # dv = 3.75 m/s
    (s,) = exceedances(short, fs, 20.0, critical_velocity_change=1.0)
    (lo,) = exceedances(long, fs, 20.0, critical_velocity_change=1.0)
    # half-sine velocity change 2 A T / pi; 1e-4: the sum over 200 samples of the pulse
    assert s.velocity_change == pytest.approx(2 * 30 * GRAVITY * 0.002 / np.pi, rel=1e-4)
    assert not s.damaging
    assert lo.damaging


def test_exceedance_input_errors() -> None:
    with pytest.raises(InputError, match="critical_acceleration"):
        exceedances(np.zeros(10), 100.0, 0.0)


def test_cushion_values_must_match_the_axes() -> None:
    with pytest.raises(InputError, match="one per axis"):
        cushion_response(np.zeros((2, 3, 100)), 100.0, Cushion(np.array([5.0, 6.0]), 0.1))
