"""Shock response spectra: Smallwood's filter against published values and pyyeti."""

import numpy as np
import pytest

from cargoride.cargo.kinematics import point_acceleration
from cargoride.cargo.shock import (
    octave_grid,
    shock_response_spectrum,
    shock_response_spectrum_by_scaling,
)
from cargoride.errors import InputError

# SRS / A of a half-sine pulse A sin(pi t / T) against x = fn T (Smallwood,
# Shock Vib. Bull. 51, 1981; the same values by three methods to 4 digits).
X = np.array([0.1, 0.2, 0.5, 0.8, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0])
UNDAMPED = np.array(
    [0.3963, 0.7705, 1.5708, 1.7683, 1.7320, 1.5000, 1.2681, 1.1699, 1.0998, 1.0497]
)
Q10 = np.array([0.3691, 0.7176, 1.4626, 1.6510, 1.6238, 1.4213, 1.2124, 1.1016, 1.0430, 1.0112])


def half_sine_srs(q: float):  # type: ignore[no-untyped-def]
    width, fs = 0.1, 20_000.0  # 200 samples per cycle at the highest fn (100 Hz)
    t = np.arange(int(round(width * fs)) + 1) / fs
    return shock_response_spectrum(np.sin(np.pi * t / width), fs, X / width, q=q)


@pytest.mark.parametrize(("q", "table"), [(1e8, UNDAMPED), (10.0, Q10)])
def test_half_sine_maximax_matches_published_table(q: float, table: np.ndarray) -> None:
    # Smallwood 1981's table (above), printed to four digits: half a unit in the last one is
    # at most 1.4e-4 of the smallest entry (0.3691); the filter meets it to 9e-5
    np.testing.assert_allclose(half_sine_srs(q).maximax, table, rtol=5e-4)


def test_undamped_residual_closed_form() -> None:
    # Closed form (Harris' Shock and Vibration Handbook): undamped residual
    # 4 x |cos(pi x)| / |1 - 4 x^2| (pi/2 at x = 1/2).
    s = half_sine_srs(1e8)
    with np.errstate(divide="ignore", invalid="ignore"):
        closed = np.where(
            X == 0.5, np.pi / 2, 4 * X * np.abs(np.cos(np.pi * X)) / np.abs(1 - 4 * X**2)
        )
    np.testing.assert_allclose(s.residual, closed, rtol=2e-3, atol=2e-4)
    # for x >= 1 the peak comes during the pulse: maximax = primary
    np.testing.assert_array_equal(s.maximax[X >= 1], s.primary[X >= 1])


def test_agrees_with_pyyeti_on_a_random_record() -> None:
    options = np.get_printoptions()
    srs_module = pytest.importorskip("pyyeti.srs", reason="pyyeti (test extra) not installed")
    np.set_printoptions(**options)  # importing pyyeti sets numpy's legacy 1.13 printing
    rng = np.random.default_rng(2)
    fs = 1000.0
    signal = rng.standard_normal(3000)
    freq = octave_grid(1.0, 100.0)
    ours = shock_response_spectrum(signal, fs, freq, q=10.0)
    for time, mine in (
        ("total", ours.maximax),
        ("primary", ours.primary),
        ("residual", ours.residual),
    ):
        # pyyeti.srs, an independent implementation of the same ramp-invariant filter:
        # agreement to rounding (1e-9)
        theirs = srs_module.srs(signal, fs, freq, 10.0, rolloff=None, time=time)
        np.testing.assert_allclose(mine, theirs, rtol=1e-9, err_msg=time)


def test_vectorised_over_leading_dimensions_and_equal_to_single_records() -> None:
    """Consistency: a stack of records against one record on its own."""
    rng = np.random.default_rng(4)
    x = rng.standard_normal((2, 3, 2000))
    s = shock_response_spectrum(x, 1000.0)
    assert s.maximax.shape == (2, 3, s.frequency.size)
    one = shock_response_spectrum(x[1, 2], 1000.0)
    np.testing.assert_array_equal(s.maximax[1, 2], one.maximax)
    assert s.tail_duration == 1.0  # one period of the lowest frequency, 1 Hz


def test_octave_grid() -> None:
    # fractional-octave spacing: each step is 2^(1/n), from the lower bound to the upper
    g = octave_grid(1.0, 200.0, 12)
    np.testing.assert_allclose(g[1:] / g[:-1], 2 ** (1 / 12))
    assert g[0] == 1.0 and g[-1] <= 200.0 < g[-1] * 2 ** (1 / 12)
    assert octave_grid(10.0, 80.0, 3).tolist() == pytest.approx(
        [10 * 2 ** (k / 3) for k in range(10)]
    )


@pytest.mark.parametrize(
    ("kwargs", "field"), [({"q": 0.5}, "q"), ({"tail_duration": 0.1}, "tail_duration")]
)
def test_input_errors(kwargs: dict, field: str) -> None:
    with pytest.raises(InputError, match=field):
        shock_response_spectrum(np.zeros(100), 1000.0, **kwargs)


def test_item_spectra_by_linearity_equal_the_direct_ones() -> None:
    # The filter is linear from rest: SRS(c x) = |c| SRS(x); an item's longitudinal and
    # lateral accelerations h theta'' and -h phi'' are filtered once for every item.
    rng = np.random.default_rng(12)
    z_dd, theta_dd, phi_dd = rng.standard_normal((3, 3000))
    positions = np.array([[1.0, 0.3, 0.4], [-0.8, -0.2, -0.1], [0.0, 0.5, 0.25]])
    acc = point_acceleration(positions, z_dd, theta_dd, phi_dd)
    fast = shock_response_spectrum_by_scaling(acc, 1000.0)
    direct = shock_response_spectrum(acc, 1000.0)
    for name in ("maximax", "primary", "residual"):
        np.testing.assert_allclose(getattr(fast, name), getattr(direct, name), rtol=1e-10, atol=0)


def test_srs_by_scaling_equals_the_direct_srs_of_every_record() -> None:
    # The SDOF filter is linear and starts at rest (Smallwood 1981's ramp-invariant recursion
    # is a linear difference equation), so the SRS of c x is |c| times that of x: the shortcut
    # must give the direct filter's numbers for records that are and are not scalings.
    rng = np.random.default_rng(7)
    base = rng.normal(size=(2, 3000))
    records = np.stack([base[0], -0.3 * base[0], base[1], 2.5 * base[1], base[0] + base[1]])
    fast = shock_response_spectrum_by_scaling(records.reshape(5, 1, -1), 1000.0)
    direct = shock_response_spectrum(records, 1000.0)
    # the residual (free vibration after the record) of a record is a few per cent of its
    # maximax where the forced response cancels: its rounding is 1e-12 of that, not of itself
    for name, rtol in (("maximax", 1e-12), ("primary", 1e-12), ("residual", 1e-10)):
        np.testing.assert_allclose(
            getattr(fast, name)[:, 0], getattr(direct, name), rtol=rtol, err_msg=name
        )
    assert fast.maximax.shape == (5, 1, direct.frequency.size)
