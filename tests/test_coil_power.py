"""Coil resistance, coil power ``P = I^2 R`` and energy ``E = integral P dt`` (Joule's law).

The paper damper's resistance is derived from its design geometry: seed paper Table 1 gives 3
coils of 22 mm wound with 0.8 mm wire in a 95 mm bore; cargoride's assumed 250 turns per coil
and a 2 mm coil gap (cargoride.presets.paper_damper.paper_geometry) complete it. Copper's
resistivity at 20 degC is 1/58 ohm mm^2/m (IEC 60028, the International Annealed Copper
Standard).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from cargoride.batch import simulate_batch
from cargoride.control import ControlLaw
from cargoride.damper.io import damper_from_dict, damper_to_dict
from cargoride.errors import InputError
from cargoride.presets.paper_damper import paper_prototype_damper, paper_reference_damper
from cargoride.road import BumpRoad, ISO8608Road
from cargoride.simulation import simulate

COIL_METRICS = ("mean_coil_power", "total_coil_power", "coil_energy")


def with_dampers(configuration, damper):
    dampers = (damper,) * 4
    return replace(configuration, secondary=replace(configuration.secondary, dampers=dampers))


def test_paper_coil_resistance_from_the_winding_geometry():
    """R = rho L / (pi d^2 / 4): the winding of N = 250 turns of d = 0.8 mm wire over a 22 mm
    coil is N d^2 / 22 mm = 7.27 mm deep below the coil surface at 95 / 2 - 2 mm, so the mean
    turn is 95 - 4 - 7.27 = 83.7 mm across and the 3 coils hold 3 * 250 * pi * 83.7 mm = 197 m
    of wire."""
    depth = 250 * 0.0008**2 / 0.022
    mean_turn = 0.095 - 2 * 0.002 - depth
    length = 3 * 250 * math.pi * mean_turn
    expected = 1.0 / 58e6 * length / (math.pi * 0.0008**2 / 4)
    assert length == pytest.approx(197.28, abs=0.01)
    for damper in (paper_prototype_damper(), paper_reference_damper()):
        assert damper.coil_resistance == pytest.approx(expected, rel=1e-12)
        assert "not measured" in damper.provenance
    assert expected == pytest.approx(6.77, abs=0.005)


def test_constant_current_power_and_energy_closed_forms(paper_a):
    """A constant 1 A: P = R * 1^2 for every damper at every sample, E = 4 R * duration."""
    r = paper_prototype_damper().coil_resistance
    duration = 1.0
    result = simulate(paper_a, BumpRoad(), 1.0, duration=duration)
    assert np.all(result.data["coil_power"].values == r)
    metrics = result.metrics()
    np.testing.assert_allclose(metrics["mean_coil_power"].values, r, rtol=1e-15)
    assert float(metrics["total_coil_power"]) == pytest.approx(4 * r, rel=1e-15)
    assert float(metrics["coil_energy"]) == pytest.approx(4 * r * duration, rel=1e-15)
    batch = simulate_batch(paper_a, BumpRoad(), 1.0, duration=duration, channels="metrics")
    assert np.all(batch.data["mean_coil_power"].values == r)  # mean of 1.0^2 is 1.0 exactly
    assert float(batch.data["total_coil_power"].values[0]) == pytest.approx(4 * r, rel=1e-15)
    assert float(batch.data["coil_energy"].values[0]) == pytest.approx(4 * r, rel=1e-15)


def test_corner_currents_give_their_own_power(paper_a):
    """Different constant currents per corner: P_k = I_k^2 R."""
    r = paper_prototype_damper().coil_resistance
    currents = (0.0, 0.5, 1.5, 2.0)
    metrics = simulate(paper_a, BumpRoad(), currents, duration=0.5).metrics()
    expected = np.square(currents) * r
    np.testing.assert_allclose(metrics["mean_coil_power"].values, expected, rtol=1e-14)
    assert float(metrics["total_coil_power"]) == pytest.approx(expected.sum(), rel=1e-14)


def test_batch_metrics_equal_single_run_metrics_under_a_law(paper_a):
    """Skyhook with a coil lag (the current takes every value between 0 and 2 A): the compiled
    pass' mean I^2 times R equals the single run's mean of I^2 R (a consistency check; the
    bound is 4 dampers at the 2 A ceiling, 4 A^2 x 6.77 ohm each)."""
    eta = 190.0  # Spencer et al. (1997)'s command filter [1/s]
    lagged = with_dampers(paper_a, replace(paper_prototype_damper(), eta=eta))
    law = ControlLaw("skyhook")
    roads = [ISO8608Road(seed=3), BumpRoad()]
    batch = simulate_batch(lagged, roads, duration=1.0, control=law, channels="metrics")
    histories = simulate_batch(lagged, roads, duration=1.0, control=law, workers=1)
    for c, road in enumerate(roads):
        single = simulate(lagged, road, duration=1.0, control=law).metrics()
        assert 0.0 < float(single["total_coil_power"]) < 4 * 4.0 * 6.77
        for name in COIL_METRICS:
            np.testing.assert_allclose(batch.data[name].values[c], single[name], rtol=1e-12)
            assert np.array_equal(batch.data[name].values[c], histories.data[name].values[c])


def test_voltage_driven_damper_has_no_coil_power(paper_a):
    """Spencer et al. (1997)'s damper takes a command voltage: no I^2 R (NaN), and a coil
    resistance is refused for it."""
    from cargoride.presets.spencer1997 import spencer1997

    voltage = spencer1997()
    with pytest.raises(InputError, match=r"coil_resistance.*voltage-driven"):
        replace(voltage, coil_resistance=5.0)
    configuration = with_dampers(paper_a, voltage)
    metrics = simulate(configuration, BumpRoad(), 1.0, duration=0.2).metrics()
    for name in COIL_METRICS:
        assert np.all(np.isnan(metrics[name].values))
    batch = simulate_batch(configuration, BumpRoad(), 1.0, duration=0.2, channels="metrics")
    assert np.isnan(batch.data["coil_energy"].values[0])


@pytest.mark.parametrize("bad", [0.0, -1.0, math.inf, 1e5])
def test_bad_coil_resistance_is_refused(bad):
    with pytest.raises(InputError, match=r"coil_resistance.*ohm"):
        replace(paper_prototype_damper(), coil_resistance=bad)


def test_damper_file_keeps_the_coil_resistance():
    damper = paper_prototype_damper()
    assert damper_from_dict(damper_to_dict(damper)).coil_resistance == damper.coil_resistance
    unknown = damper_to_dict(replace(damper, coil_resistance=None))
    assert "coil_resistance" not in unknown
    assert damper_from_dict(unknown).coil_resistance is None


def test_run_prints_the_coil_power_when_a_current_flows():
    """``cargoride run``'s line: none at 0 A without a law; the total, per damper and energy
    otherwise; "not known" without a coil resistance."""
    import xarray as xr

    from cargoride.cli.run import coil_power_line
    from cargoride.scenario import scenario_from_dict

    metrics = xr.Dataset(
        {"total_coil_power": 27.0, "mean_coil_power": ("damper", [6.75] * 4), "coil_energy": 270.0}
    )
    assert coil_power_line(scenario_from_dict({"current": 0.0}), metrics) == ""
    line = coil_power_line(scenario_from_dict({"current": [0.0, 0.0, 0.0, 1.0]}), metrics)
    assert "27 W" in line and "6.75, 6.75" in line and "270 J" in line
    assert coil_power_line(scenario_from_dict({"control": {"law": "skyhook"}}), metrics)
    unknown = metrics.assign(total_coil_power=np.nan)
    assert "not known" in coil_power_line(scenario_from_dict({"current": 1.0}), unknown)
