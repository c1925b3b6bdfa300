"""Tests of the MR damper design model (seed paper eqs. 1-13, docs/guide/damper.md)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from cargoride.damper import design
from cargoride.damper.design import (
    DamperGeometry,
    damper_force,
    darcy_friction_factor,
    magnetic_induction,
    minor_loss_coefficients,
    viscous_force,
    yield_stress,
)
from cargoride.damper.sizing import design_test, peak_forces, size_to_targets
from cargoride.errors import InputError
from cargoride.presets.paper_damper import paper_geometry
from cargoride.report.colours import current_colour
from cargoride.report.design_figure import plot_design_loops

DESIGN_SPEED = 2.0 * math.pi * 1.0 * 0.015  # peak speed of the 1 Hz, +-15 mm sinusoid [m/s]


@pytest.fixture(scope="module")
def geometry() -> DamperGeometry:
    return paper_geometry()


def test_paper_geometry_meets_the_design_targets(geometry):
    # seed paper §2: 3000 N at 0 A and 6500 N at 2 A, 1 Hz, +-15 mm; peak speed 2 pi f X (the
    # speed line is arithmetic of the test's constant only, no model value)
    assert DESIGN_SPEED == pytest.approx(0.0942, abs=5e-5)
    force = damper_force(DESIGN_SPEED, np.array([0.0, 2.0]), geometry)
    np.testing.assert_allclose(force, [3000.0, 6500.0], rtol=0.01)
    np.testing.assert_allclose(peak_forces(geometry, [0.0, 2.0]), [3000.0, 6500.0], rtol=0.01)


def test_paper_geometry_keeps_table_1_and_plausible_assumptions(geometry):
    """Seed paper Table 1 (bore 95 mm, piston 93 mm, gap 1 mm, 3 coils of 22 mm, 0.8 mm wire);
    the bounds on the assumed rod (25 mm) and permeability (4; commercial fluids quote 3-5) are
    the ranges argued in ``paper_geometry``'s docstring; piston area is the annulus
    ``pi / 4 (D_p^2 - d_rod^2)`` of a double-ended damper."""
    assert (geometry.bore_diameter, geometry.piston_diameter, geometry.gap) == (
        0.095,
        0.093,
        0.001,
    )
    assert (geometry.coils, geometry.coil_length, geometry.wire_diameter) == (3, 0.022, 0.0008)
    assert 0.02 <= geometry.rod_diameter <= 0.03
    assert 3.0 <= geometry.relative_permeability <= 6.0
    assert geometry.coil_length < geometry.active_length < 0.05
    assert math.pi / 4 * (0.093**2 - 0.025**2) == pytest.approx(geometry.piston_area)


def test_solved_design_values_snapshot(geometry):
    """Regression snapshot, not a physics check: the solved values quoted in paper_geometry's
    docstring (the targets they meet are checked against the paper above)."""
    assert geometry.active_length == pytest.approx(0.0300, abs=5e-5)
    assert geometry.magnetic_path_width == pytest.approx(8.19e-3, abs=5e-6)
    assert magnetic_induction(2.0, geometry) == pytest.approx(0.153, abs=5e-4)


def test_design_test_peak_matches_peak_forces(geometry):
    """Consistency check: the virtual design test's peak force against ``peak_forces`` (two
    paths through eq. 1); the physics targets are checked against the paper above."""
    dataset = design_test(geometry, sample_rate=400.0)
    measured = np.abs(dataset["force"]).max("time").to_numpy()
    np.testing.assert_allclose(measured, peak_forces(geometry, dataset["current"]), rtol=1e-9)
    assert dataset["force"].dims == ("current", "time")
    assert {dataset[name].attrs["units"] for name in ("displacement", "velocity", "force")} == {
        "m",
        "m/s",
        "N",
    }
    assert dataset["time"][-1] == pytest.approx(2.0)


def test_force_grows_with_current_and_speed(geometry):
    """Eq. (1)-(4): the yield force grows with B (eq. 4 rises for B > 0) and so with I (eq. 6),
    the viscous and minor-loss forces (eqs. 7-13) grow with speed."""
    currents = np.linspace(0.0, 2.0, 41)
    speeds = np.linspace(0.001, 1.0, 200)
    force = damper_force(speeds[np.newaxis, :], currents[:, np.newaxis], geometry)
    assert np.all(np.diff(force, axis=0) >= 0.0)
    assert np.all(np.diff(force, axis=1) > 0.0)
    assert force[-1, 0] > force[0, 0]


def test_force_is_odd_in_velocity_and_zero_at_rest(geometry):
    """Eq. (1): ``F_D = (F_MR + F_V) sgn(v_p)`` of a symmetric double-ended damper is odd in v."""
    speeds = np.linspace(-1.0, 1.0, 101)
    for current in (0.0, 1.2, 2.0):
        force = damper_force(speeds, current, geometry)
        np.testing.assert_allclose(force, -force[::-1], rtol=0, atol=1e-9)
        assert damper_force(0.0, current, geometry) == 0.0
        assert np.all(np.sign(force) == np.sign(speeds))


def test_yield_stress_by_hand(geometry):
    # Seed paper eq. (4), tau_y = a1 B^2 + a2 B + a3 (kPa, B in gauss), its Table 1 coefficients.
    # B = 0.2 T = 2000 G: 1.43e-6 * 2000^2 + 4.74e-4 * 2000 - 1
    #   = 5.72 + 0.948 - 1 = 5.668 kPa = 5668 Pa.
    assert yield_stress(0.2, geometry) == pytest.approx(5668.0, rel=1e-12)
    assert yield_stress(-0.2, geometry) == pytest.approx(5668.0, rel=1e-12)


def test_yield_stress_is_clamped_at_zero_at_small_field(geometry):
    # 0.05 T = 500 G: 0.3575 + 0.237 - 1 = -0.4055 kPa < 0, clamped
    # (docs/guide/errata.md, "Negative yield stress").
    assert yield_stress(0.05, geometry) == 0.0
    assert yield_stress(0.0, geometry) == 0.0
    b = np.linspace(0.0, 1.0, 1001)
    tau = yield_stress(b, geometry)
    assert np.all(tau >= 0.0)
    assert np.all(np.diff(tau) >= 0.0)


def test_magnetic_induction_is_eq_6(geometry):
    """Seed paper eq. (6), ``B = mu_0 mu_r N I / (2 h)``, written out."""
    g = geometry
    permeability = 4e-7 * math.pi * g.relative_permeability
    expected = permeability * g.turns * 1.5 / (2 * g.magnetic_path_width)
    assert magnetic_induction(1.5, g) == pytest.approx(expected, rel=1e-12)


def test_friction_factor_is_continuous_across_the_regimes():
    """Laminar Darcy factor ``64 / Re`` (Hagen-Poiseuille) and Blasius ``0.316 Re^-0.25``
    (smooth pipe); the pressure drop ``f Re^2`` rises monotonically through the blend."""
    for reynolds in (design.LAMINAR_REYNOLDS, design.TURBULENT_REYNOLDS):
        below, above = darcy_friction_factor([reynolds * (1 - 1e-9), reynolds * (1 + 1e-9)])
        assert below == pytest.approx(above, rel=1e-6)
    assert darcy_friction_factor(100.0) == pytest.approx(0.64)
    assert darcy_friction_factor(1e5) == pytest.approx(0.316 * 1e5**-0.25)
    reynolds = np.geomspace(1.0, 1e5, 2000)
    assert np.all(np.diff(darcy_friction_factor(reynolds) * reynolds**2) > 0)


def test_minor_losses_and_viscous_force_are_laminar_at_the_design_speed(geometry):
    k = minor_loss_coefficients(geometry)
    opening = 1 - geometry.valve_area / geometry.coil_gap_area
    assert k.sudden_expansion == k.exit == pytest.approx(opening**2)
    assert k.sudden_contraction == k.entry == pytest.approx(0.42 * opening)
    # Borda-Carnot expansion loss (1 - A_1/A_2)^2 and contraction 0.42 (1 - A_1/A_2), eq. (12).
    # Laminar passage: the channel friction grows linearly, the minor losses quadratically:
    # F = a v + b v^2 gives F(2v) / F(v) = 2 + 2 b v / (a + b v); the chosen upper bound 2.2
    # says the minor losses are under 10 % of the viscous force at the design speed.
    rest, slow, fast = viscous_force(np.array([0.0, DESIGN_SPEED, 2 * DESIGN_SPEED]), geometry)
    assert rest == 0.0
    assert 2.0 * slow < fast < 2.2 * slow


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"gap": -0.001}, "gap"),
        ({"gap": 0.0015}, "gap"),
        ({"piston_diameter": 0.097, "gap": 0.001}, "piston_diameter"),
        ({"rod_diameter": 0.1}, "rod_diameter"),
        ({"coil_gap": 0.0005}, "coil_gap"),
        ({"turns": 1e6}, "turns"),
        ({"fluid_viscosity": float("nan")}, "fluid_viscosity"),
        ({"coils": 0}, "coils"),
        ({"relative_permeability": 0.5}, "relative_permeability"),
    ],
)
def test_bad_geometry_names_the_field(geometry, changes, field):
    with pytest.raises(InputError) as info:
        replace(geometry, **changes)
    assert info.value.field == field
    assert field in str(info.value)


@pytest.mark.parametrize("current", [float("nan"), -0.1, 2.5, [0.0, float("nan")]])
def test_bad_current_names_the_field(geometry, current):
    with pytest.raises(InputError, match="current") as info:
        damper_force(0.05, current, geometry)
    assert info.value.field == "current"


def test_bad_velocity_and_test_settings_name_the_field(geometry):
    with pytest.raises(InputError, match="piston_velocity"):
        damper_force([0.1, float("inf")], 1.0, geometry)
    with pytest.raises(InputError, match="frequency"):
        design_test(geometry, frequency=0.0)
    with pytest.raises(InputError, match="on_state_force"):
        size_to_targets(geometry, off_state_force=3000.0, on_state_force=2000.0)


def test_plot_has_three_labelled_axes(geometry):
    figure = plot_design_loops(design_test(geometry, currents=(0.0, 2.0), sample_rate=200.0))
    axes = figure.get_axes()
    assert len(axes) == 3
    for ax in axes:
        assert ax.get_xlabel() and ax.get_ylabel()
        assert [t.get_text() for t in ax.get_legend().get_texts()] == ["0 A", "2 A"]
    assert axes[0].get_lines()[0].get_color() == current_colour(0.0)


def test_current_colour_is_sequential_and_bounded():
    dark, light = current_colour(0.0), current_colour(2.0)
    assert dark != light
    assert current_colour(3.0) == light
    assert sum(dark[:3]) < sum(light[:3])
    with pytest.raises(InputError, match="current"):
        current_colour(float("nan"))
