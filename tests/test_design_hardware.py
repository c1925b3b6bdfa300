"""From force to hardware: the design-model geometry for a force scale, and the chain
geometry -> virtual rig -> identified Spencer damper -> truck.

The targets are the seed paper's design condition (§2, Fig. 2): in a 1 Hz, +-15 mm sinusoidal
test the damper gives 3000 N at 0 A and 6500 N at 2 A; a design with force scale s asks for
s times both. The force of the solved geometry is read from the design model's force over a
sampled test (eq. 1 at every sample), not from the sizing's own peak-speed shortcut.
"""

from __future__ import annotations

import numpy as np
import pytest

from cargoride.damper.design import damper_force, mr_force
from cargoride.damper.identify import select_law
from cargoride.damper.io import load_damper, save_damper
from cargoride.damper.sizing import size_for_forces
from cargoride.damper.spencer import CurrentLaw, SpencerDamper, law_value
from cargoride.design.hardware import (
    MIN_ACTIVE_LENGTH,
    design_model_force,
    geometry_for_force_scale,
)
from cargoride.errors import InputError
from cargoride.presets.paper_damper import paper_geometry
from cargoride.solver.reference import _law as reference_law


def sampled_peak(geometry, current):
    t = np.linspace(0.0, 1.0, 20_001)
    v = 2 * np.pi * 1.0 * 0.015 * np.cos(2 * np.pi * t)
    return float(np.max(np.abs(damper_force(v, current, geometry))))


@pytest.mark.parametrize("scale", [1.0, 0.5, 0.2, 0.1, 0.05])
def test_solved_geometry_delivers_the_target_force(scale):
    geometry = geometry_for_force_scale(scale)
    assert sampled_peak(geometry, 0.0) == pytest.approx(3000.0 * scale, rel=0.005)
    assert sampled_peak(geometry, 2.0) == pytest.approx(6500.0 * scale, rel=0.005)
    assert geometry.active_length >= MIN_ACTIVE_LENGTH
    base = paper_geometry()
    assert geometry.bore_diameter == base.bore_diameter and geometry.turns == base.turns
    assert geometry.piston_diameter == pytest.approx(base.bore_diameter - 2 * geometry.gap)


def test_light_damper_needs_a_wider_gap():
    assert geometry_for_force_scale(1.0).gap == paper_geometry().gap
    assert geometry_for_force_scale(0.05).gap > paper_geometry().gap


def test_unreachable_force_is_refused():
    with pytest.raises(InputError, match="off_state_force"):
        size_for_forces(paper_geometry(), 1e9, 2e9)  # beyond a 10 m valve


def test_design_model_on_the_rig_is_eq_1():
    geometry = geometry_for_force_scale(0.2)
    v = np.array([-0.1, 0.0, 0.05])
    force = design_model_force(geometry)(np.zeros(3), np.zeros(3), v, 1.0)
    np.testing.assert_array_equal(force, damper_force(v, 1.0, geometry))
    assert force[0] < 0 < force[2] and force[1] == 0.0  # tension for extension


CURRENTS = np.array([0.0, 0.5, 1.0, 1.5, 2.0])  # the paper's test currents (seed paper §2)


@pytest.mark.parametrize("scale", [1.0, 0.15])
def test_clamped_law_is_the_design_models_yield_force(scale):
    # Seed paper eq. 4: tau_y = a1 B^2 + a2 B + a3 with a3 < 0, zero below its root, and
    # B proportional to I (eq. 6), so F_MR(I) (eq. 2) is max(0, quadratic in I): from the five
    # test currents the clamped law must give the force at every current between them.
    geometry = geometry_for_force_scale(scale)
    choice = select_law("alpha", CURRENTS, mr_force(CURRENTS, geometry), max_current=2.0)
    assert choice.law.kind == "clamped"
    grid = np.linspace(0.0, 2.0, 81)
    np.testing.assert_allclose(
        choice.law(grid), mr_force(grid, geometry), rtol=0, atol=1e-6 * mr_force(2.0, geometry)
    )
    assert float(mr_force(0.5, geometry)) == 0.0 < float(mr_force(1.0, geometry))


def test_clamped_law_compiled_reference_and_file_agree(tmp_path):
    law = CurrentLaw("clamped", (-1000.0, 400.0, 900.0))  # root at 0.86 A
    damper = SpencerDamper(alpha=law, c0=CurrentLaw.constant(1e3), c1=CurrentLaw.constant(1e4))
    packed = damper.pack()
    for u in (0.0, 0.5, 0.86, 1.0, 2.0):
        by_hand = max(0.0, -1000.0 + 400.0 * u + 900.0 * u * u)
        assert law_value(packed, 0, u) == pytest.approx(by_hand, abs=1e-9)
        assert reference_law(packed, 0, u) == pytest.approx(by_hand, abs=1e-9)
        assert float(law(u)) == pytest.approx(by_hand, abs=1e-9)
    assert load_damper(save_damper(damper, tmp_path / "d.toml")).alpha == law
    assert law.formula().startswith("max(0, ")
