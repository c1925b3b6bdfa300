"""Fatigue damage and extreme response spectra (Lalanne), and rainflow counting."""

import contextlib
import io

import numpy as np
import pytest
import scipy.special

from cargoride.cargo.fatigue import (
    fatigue_spectra_from_psd,
    fatigue_spectra_from_time,
    rainflow_cycles,
    response_rms_from_psd,
)
from cargoride.errors import InputError
from cargoride.vehicle.assembly import GRAVITY

FN = np.array([2.0, 10.0, 50.0, 150.0])
WIDE = np.array([0.0, 1e6])  # a flat PSD over all the oscillators' response


def test_rainflow_counts_of_the_astm_e1049_sequence() -> None:
    # ASTM E1049-85, example sequence and its (range, count) pairs.
    cycles = rainflow_cycles(np.array([-2, 1, -3, 5, -1, 3, -4, 4, -2.0]))
    assert cycles.tolist() == [[3, 0.5], [4, 1.5], [6, 0.5], [8, 1.0], [9, 0.5]]


def test_rainflow_ignores_points_between_reversals() -> None:
    # the ASTM E1049-85 example again, sampled densely between its reversals: the same pairs
    dense = np.interp(np.linspace(0, 8, 81), np.arange(9), [-2, 1, -3, 5, -1, 3, -4, 4, -2.0])
    assert rainflow_cycles(dense).tolist() == [[3, 0.5], [4, 1.5], [6, 0.5], [8, 1.0], [9, 0.5]]


def test_flat_psd_response_rms_matches_closed_form() -> None:
    # Lalanne (Mechanical Vibration and Shock Analysis, vol. 5): flat G gives
    # sigma_z^2 = G Q / (4 wn^3) and n0+ = fn exactly. 1e-3: the quadrature on the ratio grid
    # of response_rms_from_psd (documented there to 1e-4 for flat PSDs).
    g, q = 0.02, 10.0
    sz, sv = response_rms_from_psd(WIDE, np.full(2, g), FN, q)
    wn = 2 * np.pi * FN
    np.testing.assert_allclose(sz, np.sqrt(g * GRAVITY**2 * q / (4 * wn**3)), rtol=1e-3)
    np.testing.assert_allclose(sv / (2 * np.pi * sz), FN, rtol=1e-3)


@pytest.mark.parametrize("b", [4.0, 8.0])
def test_flat_psd_fds_and_ers_match_closed_forms(b: float) -> None:
    # Lalanne (vol. 4 eq. 4.41, vol. 5 ch. 2): narrow band, Rayleigh peaks. The FDS goes as
    # sigma_z^b, so a relative quadrature error of sigma_z grows b-fold in it (rtol 1e-3 b).
    g, q, duration = 0.01, 10.0, 1800.0
    s = fatigue_spectra_from_psd(WIDE, np.full(2, g), FN, duration, b=b, q=q)
    wn = 2 * np.pi * FN
    sz = np.sqrt(g * GRAVITY**2 * q / (4 * wn**3))
    fds = FN * duration * (np.sqrt(2) * sz) ** b * scipy.special.gamma(1 + b / 2)
    ers = np.sqrt(np.pi / 2 * FN * q * g) * np.sqrt(2 * np.log(FN * duration))  # Miles, in g
    np.testing.assert_allclose(s.fds, fds, rtol=1e-3 * b)
    np.testing.assert_allclose(s.ers, ers, rtol=1e-3)


def _quiet_fatigueds():  # type: ignore[no-untyped-def]
    module = pytest.importorskip("FatigueDS", reason="fatigueds (test extra) not installed")
    return module, contextlib.redirect_stderr(io.StringIO())


def test_psd_spectra_agree_with_fatigueds() -> None:
    fatigueds, quiet = _quiet_fatigueds()
    # the FatigueDS package (an independent implementation of Lalanne's spectra) reads a
    # PSD as flat strips around equally spaced points: give both a fine grid. They agree to
    # 1e-4 (ERS) and 5e-4 (FDS, ~ sigma^b), worst at fn = 2 Hz near the PSD's 1 Hz edge;
    # 0.2 % and 1 % are margins over that
    f = np.arange(1.0, 400.0, 0.25)
    g = np.interp(f, [1.0, 20.0, 80.0, 400.0], [0.001, 0.02, 0.02, 0.0005])  # g^2/Hz
    b, duration = 6.0, 3600.0
    ours = fatigue_spectra_from_psd(f, g, FN, duration, b=b)
    theirs = fatigueds.Spectrum(freq_data=FN, Q=10)
    with quiet:
        theirs.set_random_load((g * GRAVITY**2, f), T=duration, unit="ms2")
        theirs.get_ers()
        theirs.get_fds(k=b)
    np.testing.assert_allclose(ours.ers * GRAVITY, theirs.ers, rtol=2e-3)
    np.testing.assert_allclose(ours.fds, theirs.fds, rtol=1e-2)


def test_time_fds_agrees_with_fatigueds() -> None:
    fatigueds, quiet = _quiet_fatigueds()
    fs = 2000.0
    x = np.random.default_rng(1).standard_normal(int(100 * fs))
    # FatigueDS's time-domain FDS (convolution, rainflow) as the independent implementation;
    # they agree to 3.4e-3 at 20 Hz (100 samples a cycle), inside the 1 %
    fn = np.array([5.0, 10.0, 20.0])  # >= 100 samples a cycle: fatigueds' convolution is close
    ours = fatigue_spectra_from_time(x, fs, fn, b=5.0)
    theirs = fatigueds.Spectrum(freq_data=fn, Q=10)
    with quiet:
        theirs.set_random_load((x, 1 / fs), unit="ms2", method="convolution")
        theirs.get_fds(k=5.0)
    np.testing.assert_allclose(ours.fds, theirs.fds, rtol=1e-2)


def test_time_spectra_of_a_sine_match_closed_forms() -> None:
    # A sine base acceleration A at f: the oscillator's pseudo-acceleration amplitude is
    # A / sqrt((1 - h^2)^2 + (h/Q)^2), h = f / fn; f T full cycles of amplitude z_a give
    # the damage f T z_a^b (Lalanne vol. 5 eq. 3.19 with K = C = 1).
    fs, f, amplitude, duration, q, b = 4000.0, 20.0, 3.0, 200.0, 10.0, 3.0
    t = np.arange(int(duration * fs)) / fs
    fn = np.array([10.0, 20.0, 40.0])
    s = fatigue_spectra_from_time(amplitude * np.sin(2 * np.pi * f * t), fs, fn, b=b, q=q)
    h = f / fn
    pseudo = amplitude / np.sqrt((1 - h**2) ** 2 + (h / q) ** 2)
    z = pseudo / (2 * np.pi * fn) ** 2
    # 2 %: room for the oscillators' start transient (below), whose extra cycles count in the
    # damage; the closed form is for the steady state only
    np.testing.assert_allclose(s.fds, f * duration * z**b, rtol=2e-2)
    # the start transient can overshoot off resonance; at resonance the peak is Q A
    assert s.ers[1] * GRAVITY == pytest.approx(pseudo[1], rel=1e-3)


@pytest.mark.parametrize(("kwargs", "field"), [({"b": 0.0}, "b"), ({"q": 0.4}, "q")])
def test_input_errors(kwargs: dict, field: str) -> None:
    with pytest.raises(InputError, match=field):
        fatigue_spectra_from_psd(WIDE, np.ones(2), FN, 10.0, **kwargs)


def test_variance_below_is_parsevals_share_of_the_low_sines() -> None:
    """Two sines of whole cycles: the share below the cut is A^2 / (A^2 + B^2) (Parseval);
    a noise record's share agrees with the integral of its Welch PSD (scipy.signal.welch)."""
    import scipy.signal

    from cargoride.cargo.fatigue import variance_below

    t = np.arange(4001) / 200.0  # odd length: no Nyquist bin
    low, high = 3.0 * np.sin(2 * np.pi * 0.5 * t[:4000]), 4.0 * np.sin(2 * np.pi * 7.0 * t[:4000])
    both = np.stack([low + high + 2.0, low, high])  # an offset is no variance
    np.testing.assert_allclose(variance_below(both, 200.0, 1.0), [9 / 25, 1.0, 0.0], atol=1e-12)
    noise = np.random.default_rng(3).standard_normal(2**16)
    f, psd = scipy.signal.welch(noise, fs=100.0, nperseg=4096)
    share = psd[(f > 0) & (f < 10.0)].sum() / psd[f > 0].sum()
    # Welch's Hann segments and the whole record's periodogram differ by ~1e-3 here (both
    # near the white-noise share 10 / 50 = 0.2); 0.01 is a margin over that
    assert float(variance_below(noise, 100.0, 10.0)) == pytest.approx(share, abs=0.01)
    assert np.isnan(variance_below(np.ones(10), 10.0, 1.0))


def test_fds_figure_says_how_much_of_a_bump_lies_below_its_band() -> None:
    """Issue 13: on the paper's bump the pallet heaves near 0.5 Hz, below the 1-200 Hz band of
    the FDS. The items' vertical acceleration has most of its variance there (computed from
    the run), and the figure's vertical panel names each such item with its share."""
    from cargoride.cargo.fatigue import variance_below
    from cargoride.presets.paper import paper_configuration
    from cargoride.report.cargo_figures import plot_item_fds
    from cargoride.road import BumpRoad
    from cargoride.simulation import simulate

    result = simulate(paper_configuration("A"), BumpRoad(), 0.5, duration=10.0,
                      sample_rate=200.0)  # fmt: skip
    fds = result.fds()
    time = result.data["time"].values
    below = variance_below(result.data["acc"].values, 1.0 / (time[1] - time[0]), 1.0)
    z = list(fds["axis"].values).index("z")
    # consistency: the figure's note against variance_below of the run (the bound 0.5 is the
    # claim "most of the variance"; variance_below itself is checked by Parseval above)
    assert np.all(below[:, z] > 0.5)
    figure = plot_item_fds(fds, "bump", below)
    notes = [t.get_text() for t in figure.axes[z].texts]
    assert len(notes) == 1 and "below 1 Hz" in notes[0].replace("\n", " ")
    lines = notes[0].splitlines()
    for item, share in zip(fds["cargo_item"].values, below[:, z], strict=True):
        # each item and its share on one line of the wrapped note (joined by no-break spaces)
        assert any(f"{item}\u00a0{100 * share:.0f}\u00a0%" in line for line in lines)
    quiet = [a for a in range(3) if np.all(below[:, a] <= 0.5)]
    assert all(not figure.axes[a].texts for a in quiet)
