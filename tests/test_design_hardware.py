"""From force to hardware: the design-model geometry for a force scale, and the chain
geometry -> virtual rig -> identified Spencer damper -> truck.

The targets are the seed paper's design condition (§2, Fig. 2): in a 1 Hz, +-15 mm sinusoidal
test the damper gives 3000 N at 0 A and 6500 N at 2 A; a design with force scale s asks for
s times both. The force of the solved geometry is read from the design model's force over a
sampled test (eq. 1 at every sample), not from the sizing's own peak-speed shortcut.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from cargoride.cli import app
from cargoride.damper.design import damper_force, mr_force
from cargoride.damper.identify import select_law
from cargoride.damper.io import load_damper, save_damper
from cargoride.damper.sizing import size_for_forces
from cargoride.damper.spencer import CurrentLaw, SpencerDamper, law_value
from cargoride.design.hardware import (
    MIN_ACTIVE_LENGTH,
    design_model_force,
    geometry_for_force_scale,
    hardware_chain,
    recommended_design,
)
from cargoride.design.truck import load_design
from cargoride.errors import InputError
from cargoride.presets.paper_damper import paper_geometry
from cargoride.scenario import scenario_from_dict
from cargoride.solver.reference import _law as reference_law


def sampled_peak(geometry, current):
    t = np.linspace(0.0, 1.0, 20_001)
    v = 2 * np.pi * 1.0 * 0.015 * np.cos(2 * np.pi * t)
    return float(np.max(np.abs(damper_force(v, current, geometry))))


@pytest.mark.parametrize("scale", [1.0, 0.5, 0.2, 0.1, 0.05])
def test_solved_geometry_delivers_the_target_force(scale):
    # seed paper §2's targets times s; the sizing solves them with brentq (xtol 1e-12) at the
    # test's peak speed 2 pi f X, which the sampled test reaches at t = 0: to 1e-9
    geometry = geometry_for_force_scale(scale)
    assert sampled_peak(geometry, 0.0) == pytest.approx(3000.0 * scale, rel=1e-9)
    assert sampled_peak(geometry, 2.0) == pytest.approx(6500.0 * scale, rel=1e-9)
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
    # consistency: the rig's force function is the design model's eq. 1, bit for bit
    geometry = geometry_for_force_scale(0.2)
    v = np.array([-0.1, 0.0, 0.05])
    force = design_model_force(geometry)(np.zeros(3), np.zeros(3), v, 1.0)
    np.testing.assert_array_equal(force, damper_force(v, 1.0, geometry))
    assert force[0] < 0 < force[2] and force[1] == 0.0  # tension for extension


runner = CliRunner()
# The three bounds below are regression snapshots: margins over measured values, not physics.
QUICK_NRMSE = 0.035  # measured 1.5 to 2.9 % (docs/design.md)
# The identified and the force-scaled damper are different dampers (the scaled one has a field
# force at 0 A and 43 % more force in the 1 Hz design test), so their objectives differ by
# more than the fit's error: measured within 5.6 % (full programme, an ISO road faded in from
# the rear axle), 7.4 % (full) and 6.5 % (quick) on the road level under the whole truck.
CONFIRMATION_TOLERANCE = 0.10
# The full programme (0.25 and 0.5 Hz) at s = 0.15, largest NRMSE per current: measured
# 1.8, 1.7, 2.4, 3.8, 6.5 % at 0, 0.5, 1, 1.5, 2 A (docs/design.md).
FULL_NRMSE = {0.0: 0.025, 0.5: 0.025, 1.0: 0.03, 1.5: 0.045, 2.0: 0.07}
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
        by_hand = max(0.0, -1000.0 + 400.0 * u + 900.0 * u * u)  # the clamped quadratic
        assert law_value(packed, 0, u) == pytest.approx(by_hand, abs=1e-9)
        assert reference_law(packed, 0, u) == pytest.approx(by_hand, abs=1e-9)
        assert float(law(u)) == pytest.approx(by_hand, abs=1e-9)
    assert load_damper(save_damper(damper, tmp_path / "d.toml")).alpha == law
    assert law.formula().startswith("max(0, ")


HARDWARE_DESIGN = """
name = "hardware chain"
generations = 1
population = 4
[base]
duration = 10.0
sample_rate = 200.0
[variables]
spring_stiffness = { low = 20000.0, high = 60000.0 }
force_scale = { low = 0.05, high = 1.0 }
current = { low = 0.0, high = 1.6 }
[[roads]]
name = "iso"
type = "iso8608"
class = "C"
speed = 15.0
seeds = 1
[[objectives]]
metric = "worst_item_rms_g_z"
roads = "iso"
"""


def fake_search(tmp_path, design):
    """A design file and the comparison.csv of a search that recommended ``design``."""
    path = tmp_path / "design.toml"
    path.write_text(HARDWARE_DESIGN)
    out = tmp_path / "search"
    out.mkdir()
    table = pd.DataFrame({"design": ["recommended"], "variables": [json.dumps(design)]})
    table.to_csv(out / "comparison.csv", index=False)
    return path, out


def test_recommended_design_is_read_back(tmp_path):
    design = {"spring_stiffness": 40000.0, "force_scale": 0.15, "current": 0.8}
    _, out = fake_search(tmp_path, design)
    assert recommended_design(out) == design
    with pytest.raises(InputError, match="design optimise"):
        recommended_design(tmp_path / "nowhere")
    pd.DataFrame({"design": ["paper 0 A"], "variables": ["{}"]}).to_csv(
        out / "comparison.csv", index=False
    )
    with pytest.raises(InputError, match="recommended"):
        recommended_design(out)


@pytest.mark.slow
def test_design_hardware_command_quick(tmp_path):
    # The quick programme (0.5 Hz, 0..2 A, 1 % noise) and the short identification: the
    # command writes a damper file a scenario loads, the records, the tables and the report.
    design = {"spring_stiffness": 40000.0, "force_scale": 0.15, "current": 0.8}
    path, search = fake_search(tmp_path, design)
    out = tmp_path / "hw"
    result = runner.invoke(
        app, ["design", "hardware", str(path), str(search), "-o", str(out), "--quick"]
    )
    assert result.exit_code == 0, result.output
    for name in ("damper.toml", "nrmse.csv", "objectives.csv", "report.md", "figures/loops.png"):
        assert (out / name).is_file(), name
    assert len(list((out / "records").glob("*.csv"))) == 5
    scenario = scenario_from_dict({"damper": {"file": str(out / "damper.toml")}})
    assert scenario.damper_model().alpha.kind == "clamped"
    nrmse = pd.read_csv(out / "nrmse.csv")
    assert nrmse["NRMSE [-]"].max() < QUICK_NRMSE
    objectives = pd.read_csv(out / "objectives.csv")
    assert np.all(np.abs(objectives["difference [-]"]) < CONFIRMATION_TOLERANCE)
    report = (out / "report.md").read_text()
    assert "magnetic_path_width" in report and "NRMSE" in report


@pytest.mark.slow
def test_chain_closes_at_the_full_programme():
    # s = 0.15 on the paper's programme (0.25 and 0.5 Hz, 0..2 A, 1 % noise) and the default
    # identification; the confirming run on the example search's roads (ISO 8608 class C at
    # 15 m/s, three seeds, and a 0.1 m bump) at three currents.
    problem = load_design(Path(__file__).parents[1] / "examples" / "design.toml")
    design = {"spring_stiffness": 40000.0, "force_scale": 0.15, "current": 0.8}
    chain = hardware_chain(problem, design)
    for current, error in chain.nrmse_by_current().items():
        assert error < FULL_NRMSE[current], (current, error)
    assert chain.damper.alpha.kind == "clamped"
    for current in (0.0, 1.6):
        at = {**design, "current": current}
        with_damper = {**at, "damper": chain.damper, "force_scale": 1.0}
        scaled, identified = problem.evaluate([at, with_damper])
        for objective in problem.objectives:
            a, b = objective.function(scaled), objective.function(identified)
            assert abs(b / a - 1.0) < CONFIRMATION_TOLERANCE, (objective.name, current, a, b)
    for name, _, a, b in chain.objectives(problem):
        assert abs(b / a - 1.0) < CONFIRMATION_TOLERANCE, (name, a, b)
