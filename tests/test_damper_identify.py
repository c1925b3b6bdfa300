"""Identification round trips: known parameters -> noisy records -> fit -> recover.

The source of every expected value is the known truth (``paper_reference_damper``) the
records were simulated from. The held-out record is at a frequency the fit did not see; the
current laws are checked at currents between the tested ones too. The NRMSE is computed
against the noisy measurement (1 % noise of the peak force sets a floor near 1.2 %, so the
2 % bound leaves 0.8 % for the fit); the 3 % bounds on the noise-free peak force and history
against the truth are the chosen acceptance of a fit to noisy records.
"""

import numpy as np
import pytest

from cargoride.damper.identify import (
    FitOptions,
    fit_law,
    fit_records,
    nrmse,
    record_nrmse,
    select_law,
    simulate_record,
)
from cargoride.damper.rig import PAPER_AMPLITUDE, run_programme, run_test
from cargoride.damper.spencer import CurrentLaw
from cargoride.errors import InputError, UnknownNameError
from cargoride.presets.paper_damper import paper_reference_damper

GRID = np.linspace(0.0, 2.0, 9)


def _law_errors(fitted, truth, frequency=0.5):
    """Largest relative peak-force error and largest force NRMSE over 0..2 A (noise-free)."""
    peaks, histories = [], []
    for current in GRID:
        a = run_test(truth, frequency, PAPER_AMPLITUDE, current)
        b = run_test(fitted, frequency, PAPER_AMPLITUDE, current)
        peaks.append(np.max(np.abs(b.force)) / np.max(np.abs(a.force)) - 1.0)
        histories.append(nrmse(a.force, b.force))
    return float(np.max(np.abs(peaks))), float(np.max(histories))


def test_fit_law_is_exact_on_its_own_family():
    """Exact data of a law's own family (the coefficients written here) is fitted exactly."""
    currents = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    law = CurrentLaw("exponential", (100.0, 80.0, 1.7))
    found = fit_law(currents, law(currents), "exponential")
    np.testing.assert_allclose(found.coefficients, law.coefficients, rtol=1e-5)
    line = fit_law(currents, 3.0 + 2.0 * currents, "polynomial", 1)
    np.testing.assert_allclose(line.coefficients, (3.0, 2.0))


def test_select_law_prefers_the_fewest_terms_that_fit():
    rng = np.random.default_rng(0)
    currents = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    flat = 10.0 * (1 + 0.002 * rng.standard_normal(5))
    assert select_law("k0", currents, flat).law.kind == "polynomial"
    assert len(select_law("k0", currents, flat).law.coefficients) == 1
    line = (5.0 + 3.0 * currents) * (1 + 1e-4 * rng.standard_normal(5))
    assert len(select_law("c0", currents, line).law.coefficients) == 2
    saturating = CurrentLaw("exponential", (1.0, 2.0, 1.9))(currents)
    choice = select_law("alpha", currents, saturating)
    assert choice.law.kind == "exponential"
    assert set(choice.scores) >= {"constant", "polynomial 1", "polynomial 2", "exponential"}


def test_options_reject_unknown_names():
    with pytest.raises(UnknownNameError, match="did you mean 'alpha'"):
        FitOptions(current_dependent=("alfa",))
    with pytest.raises(UnknownNameError, match="threads"):
        FitOptions(parallel="thread")  # type: ignore[arg-type]


def test_fit_rejects_a_bad_record():
    truth = paper_reference_damper()
    good = run_test(truth, 0.5, PAPER_AMPLITUDE, 0.0)
    bad = good.with_(force=-good.force, source="upside_down.csv")
    with pytest.raises(InputError, match="upside_down.csv.*generates energy"):
        fit_records([good, bad])


def test_round_trip_fast():
    # Default-suite variant: 5 records at 0.5 Hz only, a shorter global search; the held-out
    # record is at 0.25 Hz.
    truth = paper_reference_damper()
    records = run_programme(truth, frequencies=(0.5,), relative_noise=0.01, seed=11)
    result = fit_records(records, FitOptions(popsize=6, maxiter=15, seed=2))
    assert np.all(result.nrmse < 0.02)
    held_out = run_test(truth, 0.25, PAPER_AMPLITUDE, 1.0, relative_noise=0.01, seed=12)
    assert record_nrmse(result.damper, held_out) < 0.02
    peak_error, history_error = _law_errors(result.damper, truth)
    assert peak_error < 0.03
    assert history_error < 0.03
    assert result.laws["alpha"].law.kind == "exponential"
    assert "record simulations" in result.summary()


@pytest.mark.slow
def test_round_trip_full_programme():
    # The paper's programme (0.25 and 0.5 Hz x 0..2 A) with 1 % noise; held out: 1 Hz.
    truth = paper_reference_damper()
    records = run_programme(truth, relative_noise=0.01, seed=21)
    result = fit_records(records)
    assert np.all(result.nrmse < 0.02)
    for current in (0.25, 1.0, 1.75):
        held_out = run_test(truth, 1.0, PAPER_AMPLITUDE, current, relative_noise=0.01, seed=22)
        assert record_nrmse(result.damper, held_out) < 0.02
    peak_error, history_error = _law_errors(result.damper, truth)
    assert peak_error < 0.03
    assert history_error < 0.03
    assert [result.laws[n].law.kind for n in ("alpha", "c0", "c1")] == [
        "exponential", "polynomial", "polynomial",
    ]  # fmt: skip


def test_simulate_record_starts_at_rest():
    """Consistency check: the fit's record simulation against the rig's (two integrators of
    Spencer et al. 1997 eqs. 2-4 from rest), to 0.1 % of the peak force."""
    truth = paper_reference_damper()
    r = run_test(truth, 0.5, PAPER_AMPLITUDE, 1.5)
    np.testing.assert_allclose(
        simulate_record(truth, r), r.force, atol=1e-3 * np.abs(r.force).max()
    )


def test_offset_is_removed_only_when_asked():
    """Consistency check: the truth against its own records; a 150 N load-cell offset is a
    residual well above 3 % of the force's standard deviation unless the mean is removed."""
    truth = paper_reference_damper()
    clean = run_test(truth, 0.5, PAPER_AMPLITUDE, 1.0)
    shifted = run_test(truth, 0.5, PAPER_AMPLITUDE, 1.0, force_offset=150.0)
    assert record_nrmse(truth, clean) < 1e-3
    assert record_nrmse(truth, shifted) > 0.03
    assert record_nrmse(truth, shifted, fit_offset=True) < 1e-3
