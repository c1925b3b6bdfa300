"""Tests of the Spencer model against exact consequences (Spencer, Dyke, Sain & Carlson 1997,
"Phenomenological model for magnetorheological dampers", J. Eng. Mech. 123(3) 230-238)."""

import numpy as np
import pytest

from cargoride.damper.spencer import (
    SpencerDamper,
    force_history,
    harmonic_force,
    loop_energy,
    spencer_rates,
)
from cargoride.presets.spencer1997 import spencer1997

# Spencer, Dyke, Sain & Carlson (1997), J. Eng. Mech. 123(3), their test 2.5 Hz, +-1.5 cm.
FREQUENCY = 2.5
AMPLITUDE = 0.015
VOLTAGES = (0.0, 0.75, 1.5, 2.25)


def _last_cycle(t, frequency):
    return t >= t[-1] - 1.0 / frequency - 1e-12


def test_dashpot_limit_is_exact():
    # Spencer et al. 1997, eqs. 1-3: with alpha = 0, k0 = 0, x0 = 0 the model is a dashpot
    # c0 c1 / (c0 + c1) in parallel with k1: 1955 N s/m at 0 V.
    damper = spencer1997().with_(alpha=0.0, k0=0.0, x0=0.0)
    c0, c1 = 2100.0, 28300.0
    assert c0 * c1 / (c0 + c1) == pytest.approx(1955.0, abs=0.5)
    t = np.linspace(0.0, 1.2, 2401)
    x = AMPLITUDE * np.sin(2 * np.pi * FREQUENCY * t) + 0.002 * np.sin(2 * np.pi * 7.0 * t)
    v = AMPLITUDE * 2 * np.pi * FREQUENCY * np.cos(2 * np.pi * FREQUENCY * t) + 0.002 * (
        2 * np.pi * 7.0
    ) * np.cos(2 * np.pi * 7.0 * t)
    force = force_history(damper, t, x, v, 0.0)
    expected = c0 * c1 / (c0 + c1) * v + 500.0 * x
    np.testing.assert_allclose(force, expected, rtol=0, atol=1e-6 * np.max(np.abs(expected)))


def test_z_saturates_at_published_value():
    # Spencer et al. 1997 (Bouc-Wen saturation): |z|max = (A / (beta + gamma))^(1/n) = 6.44e-3 m.
    damper = spencer1997()
    assert damper.z_max(0.0) == pytest.approx(6.44e-3, rel=1e-3)
    z_max = damper.z_max(0.0)
    p = damper.pack()
    # For extension (x_dot - y_dot > 0), z_dot > 0 below z_max, = 0 at it, < 0 above it.
    rates = [spencer_rates(p, 0.0, 0.1, 0.0, z, 0.0)[2] for z in (0.5 * z_max, z_max, 1.5 * z_max)]
    assert rates[0] > 0
    assert abs(rates[1]) < 1e-9 * abs(rates[0])
    assert rates[2] < 0


@pytest.mark.parametrize("voltage", VOLTAGES)
def test_every_loop_dissipates_energy(voltage):
    """A passive damper dissipates: the loop energy ``integral F dx`` of each cycle of Spencer
    et al.'s 1997 test is positive (Bouc-Wen hysteresis with A, beta + gamma > 0)."""
    t, x, _, f = harmonic_force(spencer1997(), FREQUENCY, AMPLITUDE, voltage, cycles=3.0)
    period = 1.0 / FREQUENCY
    for k in range(3):
        inside = (t >= k * period - 1e-12) & (t <= (k + 1) * period + 1e-12)
        assert loop_energy(x[inside], f[inside]) > 0


def test_peak_force_grows_with_voltage():
    peaks = []
    for voltage in VOLTAGES:
        t, _, _, f = harmonic_force(spencer1997(), FREQUENCY, AMPLITUDE, voltage, cycles=3.0)
        peaks.append(np.max(np.abs(f[_last_cycle(t, FREQUENCY)])))
    assert np.all(np.diff(peaks) > 0)
    # Spencer et al. 1997's published loops (read off, unverified): roughly 0.5-0.6 kN at 0 V
    # and 1.5 kN at 2.25 V: a loose sanity check.
    assert 300.0 < peaks[0] < 900.0
    assert 1000.0 < peaks[-1] < 2000.0


def test_accumulator_offset_k1_x0():
    # Spencer et al. 1997, eq. 3: the loop is shifted by k1 x0 = 71.5 N; with tension positive
    # the mean force over a steady cycle is -k1 x0 (c1 y_dot and k1 x average to zero).
    damper = spencer1997()
    assert damper.k1 * damper.x0 == pytest.approx(71.5)
    t, _, _, f = harmonic_force(damper, FREQUENCY, AMPLITUDE, 0.0, cycles=6.0)
    last = _last_cycle(t, FREQUENCY)
    # abs=2 N: the steady-cycle means of c1 y_dot and k1 x vanish only to the sampling of one
    # cycle and the relaxation of y; the exact shift is checked against x0 = 0 just below
    assert np.mean(f[last][:-1]) == pytest.approx(-71.5, abs=2.0)
    without = damper.with_(x0=0.0)
    t, _, _, g = harmonic_force(without, FREQUENCY, AMPLITUDE, 0.0, cycles=6.0)
    np.testing.assert_allclose(f - g, -71.5, atol=1e-6)


def test_dashpot_kind_is_linear():
    """Closed form of a dashpot with an accumulator spring: ``F = c0 x' + k1 x`` (x0 = 0)."""
    damper = SpencerDamper(c0=1000.0, kind="dashpot", k1=10.0)
    t = np.linspace(0.0, 1.0, 101)
    force = force_history(damper, t, 0.01 * t, np.full_like(t, 0.01), 0.0)
    np.testing.assert_allclose(force, 1000.0 * 0.01 + 10.0 * 0.01 * t)


def test_exponent_below_one_refused():
    """n < 1 gives |z|^(n-1) = inf at z = 0 (NaN forces from the first step)."""
    from cargoride.errors import InputError
    from cargoride.presets.spencer1997 import spencer1997

    with pytest.raises(InputError, match="damper n"):
        spencer1997().with_(n=0.5)
