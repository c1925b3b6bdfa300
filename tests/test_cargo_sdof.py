"""The base-excited oscillator's ramp-invariant filter (cargoride.cargo.sdof)."""

import numpy as np
import pytest
import scipy.signal

from cargoride.cargo.sdof import base_response, ramp_invariant_filter
from cargoride.errors import InputError

CASES = [(0.5, 0.05, 1e-3), (7.0, 0.05, 1e-3), (80.0, 0.3, 1e-3), (200.0, 0.01, 5e-4)]


@pytest.mark.parametrize(("fn", "zeta", "dt"), CASES)
def test_filters_equal_the_first_order_hold_solution(fn: float, zeta: float, dt: float) -> None:
    # Ramp-invariant = exact state-space solution for piecewise-linear input, which is
    # scipy's "foh" discretisation of the same transfer functions.
    wn = 2 * np.pi * fn
    den = [1.0, 2 * zeta * wn, wn**2]
    for response, num in (
        ("absolute_acceleration", [2 * zeta * wn, wn**2]),
        ("relative_displacement", [-1.0]),
    ):
        b, a = ramp_invariant_filter(fn, zeta, dt, response)  # type: ignore[arg-type]
        bd, ad, _ = scipy.signal.cont2discrete((num, den), dt, method="foh")
        np.testing.assert_allclose(a, ad, rtol=1e-12)
        np.testing.assert_allclose(b, np.ravel(bd), rtol=1e-6, atol=1e-15 * np.abs(bd).max())


def test_steady_state_transmissibility_matches_closed_form() -> None:
    # Base-excitation closed form T = sqrt((1 + (2 zeta r)^2) / ((1 - r^2)^2 + (2 zeta r)^2)):
    # T(r = 1, zeta = 0.1) = 5.099; T(r = sqrt 2) = 1. 2e-4: the last second's sampled peak.
    fs, fn, zeta = 2000.0, 10.0, 0.1
    t = np.arange(int(40 * fs)) / fs
    for r, expected in ((1.0, 5.099), (np.sqrt(2.0), 1.0)):
        y = base_response(np.sin(2 * np.pi * r * fn * t), fs, fn, zeta)
        assert np.max(np.abs(y[-int(fs) :])) == pytest.approx(expected, rel=2e-4)


def test_vectorised_over_frequencies() -> None:
    b, a = ramp_invariant_filter(np.array([1.0, 10.0, 100.0]), 0.05, 1e-3)
    assert b.shape == a.shape == (3, 3)
    b1, a1 = ramp_invariant_filter(10.0, 0.05, 1e-3)
    np.testing.assert_array_equal(b[1], b1)


@pytest.mark.parametrize(("fn", "zeta"), [(0.0, 0.1), (10.0, 0.0), (10.0, 1.0), (np.nan, 0.1)])
def test_rejects_bad_oscillators(fn: float, zeta: float) -> None:
    with pytest.raises(InputError):
        ramp_invariant_filter(fn, zeta, 1e-3)


def test_rejects_unknown_response() -> None:
    with pytest.raises(InputError, match="response"):
        ramp_invariant_filter(10.0, 0.1, 1e-3, "velocity")  # type: ignore[arg-type]
