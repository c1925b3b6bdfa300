"""The Spencer damper functions against closed forms (Spencer et al. 1997, eqs. 1-3; linear
viscous damping).

Parameter laws evaluated by hand, the model's limits (a dashpot, the Bouc-Wen saturation, the
first-order command filter), the energy a dashpot dissipates per cycle ``pi c omega X^2``, and
the dynamic range of a dashpot whose damping grows with current.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate

from cargoride.damper.spencer import (
    CurrentLaw,
    SpencerDamper,
    force_history,
    harmonic_force,
    loop_energy,
    peak_force_ratio,
    spencer_rates,
)
from cargoride.presets.spencer1997 import spencer1997


def test_current_laws_by_hand():
    """p(I) = c0 + c1 I + c2 I^2 + ... and p(I) = c0 + c1 (1 - exp(-c2 I))."""
    poly = CurrentLaw("polynomial", (2.0, -3.0, 0.5, 0.25, 0.1, 0.01))
    for i in (0.0, 0.7, 1.9):
        expected = 2.0 - 3.0 * i + 0.5 * i**2 + 0.25 * i**3 + 0.1 * i**4 + 0.01 * i**5
        assert float(poly(i)) == pytest.approx(expected, rel=1e-14)
    exp = CurrentLaw("exponential", (100.0, 40.0, 1.5))
    assert float(exp(0.8)) == pytest.approx(100.0 + 40.0 * (1.0 - math.exp(-1.2)), rel=1e-14)


def test_clamped_law_is_the_polynomial_above_zero():
    """``clamped``: p(I) = max(0, c0 + c1 I + c2 I^2), zero below the polynomial's root, as a
    yield stress is (docs/model.md); by hand, also where it lies between 0 and 1."""
    law = CurrentLaw("clamped", (-0.5, 1.0, 0.25))
    for i, expected in ((0.0, 0.0), (0.3, 0.0), (0.8, -0.5 + 0.8 + 0.25 * 0.64), (1.9, 2.3025)):
        assert float(law(i)) == pytest.approx(expected, rel=1e-14, abs=1e-15), i


@pytest.mark.parametrize("u", [0.0, 0.6])
def test_compiled_clamped_law_equals_the_equations(u):
    """A clamped ``alpha = max(0, -7000 + 35000 u)`` N/m in spencer_rates: 0 at u = 0 (the
    polynomial is -7000 there), 14 000 N/m at u = 0.6, in eqs. 1-3 written out."""
    damper = spencer1997().with_(alpha=CurrentLaw("clamped", (-7000.0, 35000.0)))
    x, x_dot, y, z = 0.004, -0.13, 0.001, 0.003
    alpha, c0, c1 = max(0.0, -7000.0 + 35000.0 * u), 2100.0 + 350.0 * u, 28300.0 + 295.0 * u
    y_dot = (alpha * z + c0 * x_dot + 4690.0 * (x - y)) / (c0 + c1)
    force = spencer_rates(damper.pack(), x, x_dot, y, z, u)[0]
    assert force == pytest.approx(c1 * y_dot + 500.0 * (x - 0.143), rel=1e-12)


@pytest.mark.parametrize("u", [0.0, 0.6, 1.7])
def test_compiled_laws_and_rates_equal_the_equations(u):
    """spencer_rates at voltage u against eqs. 1-3 written out with Table 1's linear laws and an
    exponential law for A (exercising both law kinds in the compiled evaluation)."""
    damper = spencer1997().with_(
        A=CurrentLaw("exponential", (301.0, 50.0, 2.0)),
        gamma=CurrentLaw("polynomial", (3.63e6, 1e5, 2e4, 3e3, 4e2, 5e1)),  # all 6 slots
    )
    p = damper.pack()
    x, x_dot, y, z = 0.004, -0.13, 0.001, 0.003
    alpha, c0, c1 = 14000.0 + 69500.0 * u, 2100.0 + 350.0 * u, 28300.0 + 295.0 * u
    k0, beta, k1, x0 = 4690.0, 3.63e6, 500.0, 0.143
    gamma = 3.63e6 + 1e5 * u + 2e4 * u**2 + 3e3 * u**3 + 4e2 * u**4 + 5e1 * u**5
    a = 301.0 + 50.0 * (1.0 - math.exp(-2.0 * u))
    y_dot = (alpha * z + c0 * x_dot + k0 * (x - y)) / (c0 + c1)
    r = x_dot - y_dot
    z_dot = -gamma * abs(r) * z * abs(z) - beta * r * z * z + a * r
    force, y_rate, z_rate = spencer_rates(p, x, x_dot, y, z, u)
    assert force == pytest.approx(c1 * y_dot + k1 * (x - x0), rel=1e-12)
    assert y_rate == pytest.approx(y_dot, rel=1e-12)
    assert z_rate == pytest.approx(z_dot, rel=1e-12)


@pytest.mark.parametrize("n", [1.0, 1.5, 3.0])
def test_other_exponents(n):
    """z_dot = -gamma |r| z |z|^(n-1) - beta r |z|^n + A r for n = 1, 1.5, 3 (gamma != beta,
    z and r of one sign, so that neither term cancels the other), and the saturation
    |z|max = (A / (beta + gamma))^(1/n) (Spencer et al. 1997)."""
    damper = spencer1997().with_(n=n, gamma=2.0e6)
    p = damper.pack()
    x, x_dot, y, z = 0.002, 0.2, 0.0, 0.004
    _, y_dot, z_dot = spencer_rates(p, x, x_dot, y, z, 0.0)
    r = x_dot - y_dot
    assert r > 0
    expected = -2.0e6 * abs(r) * z * abs(z) ** (n - 1) - 3.63e6 * r * abs(z) ** n + 301.0 * r
    assert z_dot == pytest.approx(expected, rel=1e-12)
    assert damper.z_max(0.0) == pytest.approx((301.0 / 5.63e6) ** (1 / n), rel=1e-12)
    no_saturation = spencer1997().with_(beta=0.0, gamma=0.0)
    assert no_saturation.z_max() == math.inf  # beta = gamma = 0: z grows without bound


def test_dashpot_kind_carries_the_accumulator():
    """A dashpot in the damper's place keeps Spencer et al. 1997's accumulator term (eq. 3):
    ``F = c0 x' + k1 (x - x0)``, the internal states at rest."""
    damper = SpencerDamper(kind="dashpot", c0=CurrentLaw.constant(900.0), k1=500.0, x0=0.143)
    for x, x_dot in ((0.01, 0.2), (-0.03, -0.5)):
        force, y_rate, z_rate = spencer_rates(damper.pack(), x, x_dot, 0.0, 0.0, 0.0)
        assert force == pytest.approx(900.0 * x_dot + 500.0 * (x - 0.143), rel=1e-14)
        assert (y_rate, z_rate) == (x_dot, 0.0)


def test_z_max_of_a_weak_hysteresis():
    """``|z|max = (A / (beta + gamma))^(1/n)`` (Spencer et al. 1997) also for beta + gamma
    below 1 m^-2, and unbounded for beta + gamma = 0 (no saturation)."""
    weak = spencer1997().with_(beta=CurrentLaw.constant(0.2), gamma=CurrentLaw.constant(0.3))
    assert weak.z_max() == pytest.approx((301.0 / 0.5) ** 0.5, rel=1e-14)
    none = weak.with_(beta=CurrentLaw.constant(0.0), gamma=CurrentLaw.constant(0.0))
    assert none.z_max() == math.inf


@pytest.mark.parametrize("eta", [190.0, 0.8])
def test_command_filter_is_first_order(eta):
    """u_dot = -eta (u - v) (Spencer et al. 1997, eta = 190 1/s; and a slow 0.8 1/s): the
    current starts at the first command (0) and the command steps to 1.5 A after the first
    sample, t1; with the force linear in u for a dashpot of c0(u) = 1000 + 2000 u at constant
    x_dot, F(t) = (1000 + 3000 (1 - e^(-eta (t - t1)))) x_dot, to RK4 accuracy, over 9.5 time
    constants."""
    damper = SpencerDamper(
        kind="dashpot", c0=CurrentLaw.linear(1000.0, 2000.0), eta=eta, max_input=2.0
    )
    t = np.linspace(0.0, 9.5 / eta, 2001)
    v = np.full_like(t, 0.1)
    command = np.full_like(t, 1.5)
    command[0] = 0.0
    force = force_history(damper, t, 0.1 * t, v, command)
    lagged = 1.0 - np.exp(-eta * np.clip(t - t[1], 0.0, None))
    expected = (1000.0 + 3000.0 * lagged) * 0.1
    np.testing.assert_allclose(force, expected, rtol=0, atol=1e-8 * expected.max())


def test_varying_command_without_lag_follows_each_sample():
    """A command that steps from 0 to 1 A half way, no lag (eta = 0): a dashpot
    c0(I) = 500 + 1000 I gives 500 x_dot, then 1500 x_dot."""
    damper = SpencerDamper(kind="dashpot", c0=CurrentLaw.linear(500.0, 1000.0))
    t = np.linspace(0.0, 1.0, 11)
    command = np.where(t < 0.5, 0.0, 1.0)
    force = force_history(damper, t, 0.2 * t, np.full_like(t, 0.2), command)
    np.testing.assert_allclose(force, np.where(t < 0.5, 100.0, 300.0), rtol=1e-14)


def test_harmonic_test_of_a_dashpot_dissipates_pi_c_omega_x2():
    """x = X sin(omega t): a dashpot c dissipates pi c omega X^2 per cycle (closed form),
    ``loop_energy`` integrates F dx to the trapezoid rule's O(dt^2)."""
    c, frequency, amplitude = 1500.0, 4.0, 0.02
    damper = SpencerDamper(kind="dashpot", c0=CurrentLaw.constant(c))
    t, x, v, f = harmonic_force(damper, frequency, amplitude, 0.0, cycles=2.0, sample_rate=4000)
    assert t[-1] == pytest.approx(2.0 / frequency, abs=1e-9)
    np.testing.assert_allclose(x, amplitude * np.sin(2 * np.pi * frequency * t), atol=1e-15)
    np.testing.assert_allclose(
        v, amplitude * 2 * np.pi * frequency * np.cos(2 * np.pi * frequency * t)
    )
    np.testing.assert_allclose(f, c * v, rtol=1e-13, atol=1e-12)
    per_cycle = math.pi * c * 2 * math.pi * frequency * amplitude**2
    assert loop_energy(x, f) == pytest.approx(2 * per_cycle, rel=1e-5)


def test_dynamic_range_of_a_current_dependent_dashpot():
    """Peak force ratio (paper Table 2's "dynamic range"): for c0(I) = 800 (1 + I^2) the peak
    over the last cycle is proportional to c0, so the ratios are 1 + I^2."""
    damper = SpencerDamper(kind="dashpot", c0=CurrentLaw("polynomial", (800.0, 0.0, 800.0)))
    ratios = peak_force_ratio(damper, [0.5, 1.0, 2.0], frequency=5.0, cycles=1.5)
    np.testing.assert_allclose(ratios, [1.25, 2.0, 5.0], rtol=1e-12)


def test_dynamic_range_is_taken_over_the_last_cycle():
    """Paper Table 2's dynamic range is a steady-cycle ratio: peak |F| over the last period
    ``1 / f``. Started at rest, the Spencer et al. 1997 damper's internal displacement relaxes
    with ``(c0 + c1) / k0`` = 6.5 s, so at 5 Hz over 1.5 cycles the first half cycle differs
    and the whole record's ratio (1.35) is not the last cycle's (1.25); those two values are
    what the model gives (not asserted), the test asserts only that they differ by 0.05."""
    damper, frequency = spencer1997(), 5.0
    peaks, whole = [], []
    for current in (0.0, 1.0):
        t, _, _, f = harmonic_force(damper, frequency, 0.015, current, cycles=1.5)
        peaks.append(np.abs(f[t >= t[-1] - 1.0 / frequency]).max())
        whole.append(np.abs(f).max())
    ratio = peak_force_ratio(damper, [1.0], frequency=frequency, cycles=1.5)
    assert ratio[0] == pytest.approx(peaks[1] / peaks[0], rel=1e-12)
    assert abs(whole[1] / whole[0] - ratio[0]) > 0.05


def test_rig_force_of_the_full_model_matches_an_independent_integration():
    """Spencer et al. 1997, eqs. 1-3 with Table 1's parameters at 1 V, written out here and
    integrated by scipy's RK45 at rtol 1e-10 for x = X sin(w t) (2.5 Hz, +-15 mm, their test),
    from rest: the rig's force matches to 2e-4 of its peak after the first 10 ms (RK4 over
    motion sampled at 4 kHz; z rises within the first samples, where it is within 2e-3).
    The Bouc-Wen state z enters the force through alpha z, so a rig that fed it the wrong
    state would be off by about alpha |z|max."""
    u, amplitude, frequency = 1.0, 0.015, 2.5
    alpha, c0, c1 = 14000.0 + 69500.0 * u, 2100.0 + 350.0 * u, 28300.0 + 295.0 * u
    k0, k1, x0, gamma, beta, a, n = 4690.0, 500.0, 0.143, 3.63e6, 3.63e6, 301.0, 2
    w = 2 * np.pi * frequency

    def rates(time, state):
        y, z = state
        x, v = amplitude * np.sin(w * time), amplitude * w * np.cos(w * time)
        y_dot = (alpha * z + c0 * v + k0 * (x - y)) / (c0 + c1)
        r = v - y_dot
        z_dot = -gamma * abs(r) * z * abs(z) ** (n - 1) - beta * r * abs(z) ** n + a * r
        return [y_dot, z_dot]

    t, x, v, force = harmonic_force(
        spencer1997(), frequency, amplitude, u, cycles=1.0, sample_rate=4000.0
    )
    solution = scipy.integrate.solve_ivp(
        rates, (0.0, t[-1]), [0.0, 0.0], t_eval=t, rtol=1e-10, atol=1e-13, method="RK45"
    )
    y, z = solution.y
    y_dot = (alpha * z + c0 * v + k0 * (x - y)) / (c0 + c1)
    expected = c1 * y_dot + k1 * (x - x0)
    scale, late = np.abs(expected).max(), t >= 0.01
    np.testing.assert_allclose(force[late], expected[late], rtol=0, atol=2e-4 * scale)
    np.testing.assert_allclose(force, expected, rtol=0, atol=2e-3 * scale)


def test_rig_integrates_the_internal_state_to_its_closed_form():
    """With alpha = 0 the internal displacement obeys the linear ODE
    ``y' = (c0 x' + k0 (x - y)) / (c0 + c1)`` (Spencer et al. 1997, eq. 2): for
    x = X sin(w t) and y(0) = 0 it is y = Im(Y e^{iwt}) - Im(Y) e^{-lambda t} with
    lambda = k0 / (c0 + c1), Y = (i w c0 + k0) X / (i w (c0 + c1) + k0); the force
    F = c1 y' + k1 (x - x0). The rig's RK4 over linearly interpolated motion (samples at
    2 kHz, 4 substeps) reproduces it to 5e-5 of the force amplitude (the error of the linear
    interpolation between samples, O(dt^2), is 1e-5)."""
    c0, c1, k0, k1, x0 = 2000.0, 3000.0, 250_000.0, 500.0, 0.02
    damper = spencer1997().with_(alpha=0.0, c0=c0, c1=c1, k0=k0, k1=k1, x0=x0)
    amplitude, frequency = 0.01, 3.0
    w, rate = 2 * np.pi * frequency, k0 / (c0 + c1)
    t, x, v, force = harmonic_force(
        damper, frequency, amplitude, 0.0, cycles=2.0, sample_rate=2000.0
    )
    big_y = (1j * w * c0 + k0) * amplitude / (1j * w * (c0 + c1) + k0)
    y_rate = (1j * w * big_y * np.exp(1j * w * t)).imag + rate * big_y.imag * np.exp(-rate * t)
    expected = c1 * y_rate + k1 * (x - x0)
    scale = np.abs(expected).max()
    np.testing.assert_allclose(force, expected, rtol=0, atol=5e-5 * scale)
