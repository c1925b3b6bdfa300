"""Road inputs (docs/model.md, "Roads") and the ISO 8608 generator (ISO 8608:2016)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import scipy.interpolate
import scipy.signal

from cargoride.errors import InputError, UnknownNameError
from cargoride.road import (
    BumpRoad,
    FourPostRig,
    HarmonicRoad,
    HaversineBumpRoad,
    ISO8608Road,
    MeasuredRoad,
    iso8608_gd0,
)
from cargoride.road_profile import ISO_BAND, ISO_N0, iso8608_profile, periodic_spline_table
from cargoride.solver.system import road_heights

WHEELBASE = 3.8


def test_gd0_from_k_and_class():
    """ISO 8608: k gives 2^(2k-1) 1e-6 m^3, the class upper limits; letters the geometric means."""
    assert iso8608_gd0(k=7) == pytest.approx(8192e-6)
    assert iso8608_gd0(k=3) == pytest.approx(32e-6)  # upper limit of A
    assert iso8608_gd0("A") == pytest.approx(16e-6)
    assert iso8608_gd0("H") == pytest.approx(262144e-6)
    with pytest.raises(UnknownNameError, match="road.class"):
        iso8608_gd0("Z")
    with pytest.raises(InputError):
        iso8608_gd0()


@pytest.mark.parametrize("letter, rms_mm", [("A", 3.81), ("C", 15.23), ("E", 60.9)])
def test_iso_variance_matches_closed_form(letter, rms_mm):
    """ISO 8608: sigma^2 = Gd(n0) n0^2 (1/n1 - 1/n2); RMS over 0.011..2.83 cycles/m tabulated."""
    gd0 = iso8608_gd0(letter)
    expected = gd0 * ISO_N0**2 * (1 / ISO_BAND[0] - 1 / ISO_BAND[1])
    variances = [np.var(iso8608_profile(500.0, gd0, seed)[1], axis=1) for seed in range(8)]
    # random phases over fixed band amplitudes: by Parseval's theorem each profile's variance
    # is the sum of its bins' variances, which telescopes to the closed form (equal to 2e-16
    # here), so 5 % is a loose bound
    assert np.mean(variances) == pytest.approx(expected, rel=0.05)
    assert np.sqrt(expected) * 1000 == pytest.approx(rms_mm, rel=2e-3)


def test_iso_periodogram_slope_minus_two():
    """Gd(n) ~ n^-2 (waviness 2): the fitted log-log slope of a Welch estimate is -2 +- 0.1."""
    spacing = 0.02
    slopes = []
    for seed in range(4):
        _, h = iso8608_profile(2000.0, iso8608_gd0(k=7), seed, spacing=spacing)
        n, psd = scipy.signal.welch(h[0], fs=1 / spacing, nperseg=8192)
        band = (n > 0.05) & (n < 2.0)
        slopes.append(np.polyfit(np.log(n[band]), np.log(psd[band]), 1)[0])
    assert np.mean(slopes) == pytest.approx(-2.0, abs=0.1)


def test_iso_psd_level_at_n0():
    """The one-sided PSD at n0 equals Gd(n0) (within the Welch estimate's scatter)."""
    spacing = 0.02
    gd0 = iso8608_gd0(k=7)
    levels = []
    for seed in range(6):
        _, h = iso8608_profile(2000.0, gd0, seed, spacing=spacing)
        n, psd = scipy.signal.welch(h[1], fs=1 / spacing, nperseg=8192)
        band = (n > 0.05) & (n < 1.0)
        levels.append(np.exp(np.mean(np.log(psd[band] * (n[band] / ISO_N0) ** 2))))
    assert np.mean(levels) == pytest.approx(gd0, rel=0.1)


def test_iso_seed_reproducible_and_tracks_independent():
    a = iso8608_profile(300.0, 1e-3, seed=3)[1]
    b = iso8608_profile(300.0, 1e-3, seed=3)[1]
    c = iso8608_profile(300.0, 1e-3, seed=4)[1]
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    # slopes are nearly white (PSD ~ n^0), so their sample correlation is a sharp test: the
    # N = 845 harmonics of the band over 300 m weigh about equally, so the correlation of two
    # independent tracks scatters by 1/sqrt(2 N) = 0.024 (0.025 over 40 seeds); 0.05 is 2
    # sigma, for the one fixed seed (-0.019), while identical tracks give 1
    assert abs(np.corrcoef(np.diff(a[0]), np.diff(a[1]))[0, 1]) < 0.05
    same = iso8608_profile(300.0, 1e-3, seed=3, coherence="identical")[1]
    np.testing.assert_array_equal(same[0], same[1])


def test_rear_wheels_see_the_road_wheelbase_later():
    """docs/model.md, "Roads": rear wheels see h(V t - wheelbase)."""
    road = BumpRoad(height=0.15, length=1.2, speed=1.5, distance=1.0).compile(WHEELBASE, 10.0)
    t = np.linspace(0, 10, 20001)
    h, hd = road_heights(road, t)
    front_peak = t[np.argmax(h[:, 0])]
    rear_peak = t[np.argmax(h[:, 2])]
    assert front_peak == pytest.approx((1.0 + 0.6) / 1.5, abs=1e-3)
    assert rear_peak - front_peak == pytest.approx(WHEELBASE / 1.5, abs=1e-3)
    assert h.max() == pytest.approx(0.15, rel=1e-6)
    np.testing.assert_array_equal(h[:, 0], h[:, 1])  # left = right on a bump
    assert set(np.round(road.breakpoints, 9)) == {
        round(x, 9) for x in (1.0 / 1.5, 2.2 / 1.5, 4.8 / 1.5, 6.0 / 1.5)
    }
    # rates are the time derivative of the heights
    smooth = np.min(np.abs(t[:, None] - road.breakpoints[None, :]), axis=1) > 1e-3
    np.testing.assert_allclose(np.gradient(h[:, 0], t)[smooth], hd[smooth, 0], atol=2e-3)


def test_harmonic_and_four_post():
    """Closed forms: ``h = H sin(2 pi s / lambda)`` with the rear track ``wheelbase`` behind;
    the four-post rig's ``R sin(2 pi f t)`` at its crest (rate 0)."""
    road = HarmonicRoad(height=0.1, wavelength=5.0, speed=4.0).compile(WHEELBASE, 5.0)
    t = np.array([0.3125])  # a quarter wavelength: 1.25 m at 4 m/s
    h, _ = road_heights(road, t)
    assert h[0, 0] == pytest.approx(0.1)
    assert h[0, 2] == pytest.approx(0.1 * np.sin(2 * np.pi * (1.25 - WHEELBASE) / 5.0))
    rig = FourPostRig(amplitude=0.01, frequency=2.0).compile(WHEELBASE, 5.0)
    h, hd = road_heights(rig, np.array([0.125]))
    np.testing.assert_allclose(h, 0.01)
    np.testing.assert_allclose(hd, 0.0, atol=1e-12)


def test_iso_road_spline_reproduces_profile():
    """Consistency check: the compiled road at the grid points equals the generated profile
    (a spline interpolates its knots); the profile's statistics are checked against ISO 8608
    above."""
    iso = ISO8608Road(k=7, speed=12.0, seed=2, fade_in=0.0)
    compiled = iso.compile(WHEELBASE, 10.0)
    s, h = iso.profile(12.0 * 10 + WHEELBASE + 4 * iso.spacing)
    t = (s[10:-10] - WHEELBASE) / 12.0  # front wheel position is s - wheelbase on the grid
    heights, _ = road_heights(compiled, t[(t >= 0) & (t <= 10)])
    expected = h[0, 10:-10][(t >= 0) & (t <= 10)]
    np.testing.assert_allclose(heights[:, 0], expected, atol=1e-12)


def test_iso_road_starts_level_under_both_axles():
    """The ISO road's docstring: the truck starts at rest on a level road, so every wheel is at
    height zero at t = 0, the rear wheels until they reach the front axle's start, and the
    profile is faded in ahead of the front axle by the half-cosine 0.5 (1 - cos(pi x / L)).
    Before the fix the fade began at the rear axle and the front wheels started 86 % in."""
    speed, fade = 12.0, 5.0
    road = ISO8608Road(k=7, speed=speed, seed=19, fade_in=fade)
    t = np.linspace(0.0, 0.999 * WHEELBASE / speed, 50)
    h, _ = road_heights(road.compile(WHEELBASE, 10.0), t)
    np.testing.assert_allclose(h[0], 0.0, atol=1e-15)  # all four wheels at t = 0
    # the rear, up to the front's start: the knots are zero (below); between them the cubic
    # spline rings from its couplings (the periodic closure of the profile's far end onto its
    # start, the fade's start), decaying by 2 - sqrt(3) a knot: at most ~3e-5 m
    np.testing.assert_allclose(h[:, 2:], 0.0, atol=1e-4)
    s, faded = road.profile(40.0, level=WHEELBASE)
    _, plain = replace(road, fade_in=0.0).profile(40.0)
    x = s - WHEELBASE
    ramp = np.where(x < 0.0, 0.0, np.where(x < fade, 0.5 * (1.0 - np.cos(np.pi * x / fade)), 1.0))
    np.testing.assert_allclose(faded, plain * ramp, rtol=1e-12, atol=1e-15)
    assert np.abs(faded[:, x >= fade]).max() > 0.01  # the road itself, after the fade


@pytest.mark.parametrize("n", [3, 4, 7, 100, 6254])
def test_periodic_spline_table_matches_scipy(n):
    """The O(n) periodic spline equals scipy's CubicSpline(bc_type="periodic") to rounding and
    satisfies its C2 condition ``m[i-1] + 4 m[i] + m[i+1] = 3 (y[i+1] - y[i-1]) / dx`` to 1e-14
    (scipy's own residual is about 1e-12 at n = 6254)."""
    rng = np.random.default_rng(n)
    heights = rng.normal(size=(2, n))
    dx = 0.02
    s = np.arange(n + 1) * dx
    closed = np.concatenate([heights, heights[:, :1]], axis=1)
    ref = scipy.interpolate.CubicSpline(s, closed, axis=1, bc_type="periodic")
    table = periodic_spline_table(heights, dx)
    expected = np.transpose(ref.c, (2, 1, 0))
    np.testing.assert_allclose(table, expected, rtol=0, atol=1e-11 * np.abs(expected).max())
    m = table[:, :, 2]
    rhs = 3.0 * (np.roll(heights, -1, 1) - np.roll(heights, 1, 1)) / dx
    residual = np.roll(m, 1, 1) + 4.0 * m + np.roll(m, -1, 1) - rhs
    assert np.abs(residual).max() <= 1e-14 * np.abs(rhs).max()


def _plain_iso_profile(length, gd0, seed, spacing, coherence):
    """iso8608_profile's definition: every harmonic drawn and exponentiated, fade-in by mask."""
    n_points = int(np.ceil(length / spacing))
    n_points += n_points % 2
    dn = 1.0 / (n_points * spacing)
    i = np.arange(n_points // 2 + 1)
    lo = np.clip((i - 0.5) * dn, *ISO_BAND)
    hi = np.clip((i + 0.5) * dn, *ISO_BAND)
    band_variance = gd0 * ISO_N0**2 * (1.0 / lo - 1.0 / hi)
    band_variance[hi <= lo] = 0.0
    n_draw = 1 if coherence == "identical" else 2
    phases = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, size=(n_draw, i.size))
    spectrum = 0.5 * n_points * np.sqrt(2.0 * band_variance) * np.exp(1j * phases)
    return np.fft.irfft(spectrum, n=n_points, axis=-1).repeat(2 // n_draw, axis=0)


@pytest.mark.parametrize("spacing", [0.01, 0.02, 0.05])
@pytest.mark.parametrize("coherence", ["independent", "identical"])
def test_iso_profile_equals_its_plain_definition(spacing, coherence):
    """Skipping the draws and the exp of the harmonics outside the band, the caches and the
    fade-in's prefix leave every bit of the profile as the plain definition gives it."""
    for seed, length in ((0, 123.9), (7, 40.0), (12345, 7.77)):
        road = ISO8608Road(seed=seed, spacing=spacing, fade_in=5.0, coherence=coherence)
        for _ in range(2):  # the second call reads the caches
            s, h = road.profile(length)
            expected = _plain_iso_profile(length, road.gd0, seed, spacing, coherence)
            ramp = s < 5.0
            expected[:, ramp] *= 0.5 * (1.0 - np.cos(np.pi * s[ramp] / 5.0))
            np.testing.assert_array_equal(h, expected)


def _plain_periodic_spline(heights, dx):
    """The cyclic Thomas algorithm of periodic_spline_table, written plainly track by track."""
    tracks, n = heights.shape
    diagonal = np.full(n, 4.0)
    diagonal[0], diagonal[n - 1] = 8.0, 4.25
    pivot, factor = diagonal.copy(), np.zeros(n)
    for i in range(1, n):
        factor[i] = 1.0 / pivot[i - 1]
        pivot[i] = diagonal[i] - factor[i]

    def solve(rhs):
        for i in range(1, n):
            rhs[i] -= factor[i] * rhs[i - 1]
        rhs[n - 1] /= pivot[n - 1]
        for i in range(n - 2, -1, -1):
            rhs[i] = (rhs[i] - rhs[i + 1]) / pivot[i]

    z = np.zeros(n)
    z[0], z[n - 1] = -4.0, 1.0
    solve(z)
    table = np.empty((tracks, n, 4))
    for k, y in enumerate(heights):
        m = np.array([3.0 * (y[(i + 1) % n] - y[i - 1]) / dx for i in range(n)])
        solve(m)
        m -= (m[0] + m[n - 1] / -4.0) / (1.0 + z[0] + z[n - 1] / -4.0) * z
        for i in range(n):
            j = (i + 1) % n
            chord = (y[j] - y[i]) / dx
            table[k, i] = (
                (m[i] + m[j] - 2.0 * chord) / dx**2,
                (3.0 * chord - 2.0 * m[i] - m[j]) / dx,
                m[i],
                y[i],
            )
    return table


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 50])
def test_periodic_spline_table_equals_its_plain_algorithm(n):
    """The compiled spline (cached factorisation, tracks in one sweep, wrap-around segments
    apart) gives every bit of the plain algorithm, for one, two and three tracks."""
    rng = np.random.default_rng(n)
    for tracks in (1, 2, 3):
        heights = rng.normal(size=(tracks, n))
        for _ in range(2):
            np.testing.assert_array_equal(
                periodic_spline_table(heights, 0.013), _plain_periodic_spline(heights, 0.013)
            )


def test_measured_road_from_csv(tmp_path):
    """The CSV's closed form ``0.01 sin(s)`` at the front (s = wheelbase + V t) and rear (s = V t)
    wheels; a cubic spline's error at 0.1 m spacing is about (5/384) h^4 0.01 = 1e-9 m, so
    1e-6 m has room."""
    path = tmp_path / "profile.csv"
    s = np.linspace(0, 50, 501)
    rows = ["distance,left,right"] + [f"{x},{0.01 * np.sin(x)},{-0.01 * np.sin(x)}" for x in s]
    path.write_text("\n".join(rows))
    road = MeasuredRoad.from_csv(path, speed=5.0)
    compiled = road.compile(WHEELBASE, 5.0)
    h, _ = road_heights(compiled, np.array([1.0]))
    x_front = WHEELBASE + 5.0
    assert h[0, 0] == pytest.approx(0.01 * np.sin(x_front), abs=1e-6)
    assert h[0, 1] == pytest.approx(-0.01 * np.sin(x_front), abs=1e-6)
    assert h[0, 2] == pytest.approx(0.01 * np.sin(5.0), abs=1e-6)
    with pytest.raises(InputError, match="profile length"):
        road.compile(WHEELBASE, 20.0)


def test_measured_road_rejects_bad_rows(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("distance,left,right\n0,0,0\n1,0,0\n0.5,0,0\n2,0,0\n")
    with pytest.raises(InputError, match="increasing"):
        MeasuredRoad.from_csv(path)
    path.write_text("0,0,0\n1,nan,0\n2,0,0\n3,0,0\n")
    with pytest.raises(InputError, match="left"):
        MeasuredRoad.from_csv(path)
    path.write_text("0,0\n")
    with pytest.raises(InputError, match="three"):
        MeasuredRoad.from_csv(path)


def test_road_parameters_validated():
    with pytest.raises(InputError, match="road.speed"):
        BumpRoad(speed=0.0)
    with pytest.raises(InputError, match="road.height"):
        HarmonicRoad(height=-1.0)
    # a height in millimetres, 150 for 0.15 m, is refused before it runs into the step limit
    for road in (BumpRoad, HaversineBumpRoad, HarmonicRoad):
        refused = r"road.height = 150.0 is not allowed: a number in \(0, 1\] m"
        with pytest.raises(InputError, match=refused):
            road(height=150.0)
    with pytest.raises(InputError, match="road.k"):
        ISO8608Road(k=40.0)
