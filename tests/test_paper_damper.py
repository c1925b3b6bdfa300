"""The shipped paper damper against the seed paper's Table 2 and its 3 kN off-state target."""

import numpy as np
import pytest

from cargoride.damper.spencer import harmonic_force, peak_force_ratio
from cargoride.presets import paper_damper
from cargoride.presets.paper_damper import paper_prototype_damper, paper_reference_damper

# Seed paper Table 2: peak force at I over peak force at 0 A, 0.5 Hz, +-15 mm.
TABLE2_CURRENTS = [0.5, 1.0, 1.5, 2.0]
TABLE2 = np.array([1.414, 1.620, 1.802, 1.920])


def _peak(damper, current, frequency=0.5):
    t, _, _, f = harmonic_force(damper, frequency, 0.015, current)
    return float(np.max(np.abs(f[t >= t[-1] - 1.0 / frequency])))


@pytest.mark.parametrize("make", [paper_prototype_damper, paper_reference_damper])
def test_table2_within_3_percent(make):
    """Seed paper Table 2 (peak-force ratios at 0.5-2 A, 0.5 Hz, +-15 mm); both sets meet it
    within about 1 % (presets/paper_damper.py), 3 % is the chosen acceptance."""
    ratios = peak_force_ratio(make(), TABLE2_CURRENTS)
    np.testing.assert_allclose(ratios, TABLE2, rtol=0.03)


@pytest.mark.parametrize("make", [paper_prototype_damper, paper_reference_damper])
def test_off_state_peak_about_3_kN(make):
    """Seed paper §2's off-state target, 3000 N at 0 A; the sets give 3000-3002 N in the 0.5 Hz,
    +-15 mm test (presets/paper_damper.py), 5 % is the chosen acceptance."""
    assert _peak(make(), 0.0) == pytest.approx(3000.0, rel=0.05)


def test_prototype_is_the_identified_set():
    """Consistency check: the identified set's peaks against the reference set it was fitted
    to (1 %: the fit's 1.2 % NRMSE on 1 %-noise records, presets/paper_damper.py)."""
    damper = paper_prototype_damper()
    assert "identified" in damper.provenance
    assert "benchmarks/identify_paper_damper.py" in damper.provenance
    assert damper.k1 == 0.0 and damper.x0 == 0.0  # double-ended: no accumulator (docs/model.md)
    reference = paper_reference_damper()
    for current in (0.0, 0.75, 2.0):
        assert _peak(damper, current) == pytest.approx(_peak(reference, current), rel=0.01)


def test_provisional_damper_is_gone():
    assert not hasattr(paper_damper, "provisional_paper_damper")


@pytest.mark.slow
def test_prototype_literals_are_regenerated_by_the_script():
    """Regression snapshot, not a physics check: the shipped literals are what the fit gives."""
    from cargoride.damper.identify import FitOptions, fit_records
    from cargoride.damper.rig import run_programme

    records = run_programme(paper_reference_damper(), **paper_damper.PROTOTYPE_RECORDS)
    damper = fit_records(records, FitOptions(workers=2)).damper
    shipped = paper_prototype_damper()
    for name in ("alpha", "c0", "c1", "k0", "gamma", "beta", "A"):
        np.testing.assert_allclose(
            getattr(damper, name).coefficients, getattr(shipped, name).coefficients, rtol=1e-6
        )
