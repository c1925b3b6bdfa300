"""Road heights and rates under each wheel against their analytic forms (docs/model.md, "Roads").

Every preset has no tyre damping, so an error in the road's rate would not show in a run of
them: these tests check the rate itself, for every road kind and every wheel: closed-form
derivatives (harmonic, bump, measured sine, four-post rig) and, for the spline roads, a central
difference of the heights (error ``h''' (V dt)^2 / 6``, far below the tolerances). They also
check which track and which delay each wheel sees: fl and rl the left track, fr and rr the
right one, the rear axle ``wheelbase / V`` later.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.interpolate

from cargoride.errors import InputError
from cargoride.road import (
    BUMP,
    SINE,
    SPLINE,
    BumpRoad,
    CompiledRoad,
    FourPostRig,
    HarmonicRoad,
    HaversineBumpRoad,
    ISO8608Road,
    MeasuredRoad,
)
from cargoride.solver.system import road_heights

WHEELBASE = 3.8
OFFSETS = np.array([0.0, 0.0, -WHEELBASE, -WHEELBASE])  # fl, fr, rl, rr behind the front axle


def test_harmonic_road_height_and_rate_closed_form():
    """h = H sin(2 pi s / lambda) (paper eq. 27), s = V t + offset; h' = H (2 pi V / lambda)
    cos(2 pi s / lambda)."""
    height, wavelength, speed = 0.07, 3.3, 5.5
    road = HarmonicRoad(height, wavelength, speed).compile(WHEELBASE, 4.0)
    t = np.linspace(0.0, 4.0, 397)
    h, hd = road_heights(road, t)
    s = speed * t[:, None] + OFFSETS
    w = 2 * np.pi / wavelength
    np.testing.assert_allclose(h, height * np.sin(w * s), rtol=0, atol=1e-14)
    np.testing.assert_allclose(hd, height * w * speed * np.cos(w * s), rtol=0, atol=1e-13)


def test_bump_road_height_and_rate_closed_form():
    """Half sine (paper eq. 28 corrected): h = H sin(pi (s - s_b) / L) on s_b < s < s_b + L, else
    0; h' = H (pi V / L) cos(pi (s - s_b) / L) there, else 0."""
    height, length, speed, distance = 0.12, 0.9, 2.5, 0.7
    road = BumpRoad(height, length, speed, distance).compile(WHEELBASE, 3.0)
    t = np.linspace(0.0, 3.0, 1201)
    h, hd = road_heights(road, t)
    s = speed * t[:, None] + OFFSETS
    phase = np.pi * (s - distance) / length
    inside = (s > distance) & (s < distance + length)
    np.testing.assert_allclose(h, np.where(inside, height * np.sin(phase), 0.0), atol=1e-14)
    rate = np.where(inside, height * np.pi * speed / length * np.cos(phase), 0.0)
    np.testing.assert_allclose(hd, rate, rtol=0, atol=1e-13)
    assert np.abs(hd).max() == pytest.approx(height * np.pi * speed / length, rel=1e-4)


def test_four_post_rig_height_and_rate_closed_form():
    """h = A sin(2 pi f t) under all four tyres, no delay; h' = 2 pi f A cos(2 pi f t)."""
    amplitude, frequency = 0.004, 3.7
    road = FourPostRig(amplitude, frequency).compile(WHEELBASE, 2.0)
    t = np.linspace(0.0, 2.0, 333)
    h, hd = road_heights(road, t)
    w = 2 * np.pi * frequency
    expected = np.repeat((amplitude * np.sin(w * t))[:, None], 4, axis=1)
    np.testing.assert_allclose(h, expected, rtol=0, atol=1e-15)
    rate = np.repeat((amplitude * w * np.cos(w * t))[:, None], 4, axis=1)
    np.testing.assert_allclose(hd, rate, rtol=0, atol=1e-13)


def _central_difference(road, t, dt=1e-5):
    plus, _ = road_heights(road, t + dt)
    minus, _ = road_heights(road, t - dt)
    return (plus - minus) / (2 * dt)


def test_measured_road_rate_closed_form_and_tracks():
    """A measured profile of left 0.01 sin(s / 2) and right 0.02 cos(s / 3) on a 0.05 m grid:
    the spline's heights and rates within its interpolation error of the analytic ones,
    each wheel on its own track, the rear axle starting at the first distance."""
    speed = 6.0
    d = np.arange(0.0, 60.0, 0.05)
    road = MeasuredRoad(
        tuple(d), tuple(0.01 * np.sin(d / 2)), tuple(0.02 * np.cos(d / 3)), speed
    ).compile(WHEELBASE, 8.0)
    t = np.linspace(0.1, 8.0, 301)
    h, hd = road_heights(road, t)
    s = speed * t[:, None] + WHEELBASE + OFFSETS  # the rear axle starts at d = 0
    left = (0.01 * np.sin(s / 2), 0.01 / 2 * np.cos(s / 2) * speed)
    right = (0.02 * np.cos(s / 3), -0.02 / 3 * np.sin(s / 3) * speed)
    for wheel, track in ((0, left), (1, right), (2, left), (3, right)):
        np.testing.assert_allclose(h[:, wheel], track[0][:, wheel], rtol=0, atol=1e-8)
        np.testing.assert_allclose(hd[:, wheel], track[1][:, wheel], rtol=0, atol=1e-6)
    np.testing.assert_allclose(hd, _central_difference(road, t), rtol=0, atol=1e-8)


@pytest.mark.parametrize("coherence", ["independent", "identical"])
def test_iso_road_rate_is_the_derivative_of_its_height(coherence):
    """The ISO spline's rate equals the central difference of its height, at every wheel."""
    road = ISO8608Road(k=7, speed=12.0, seed=11, coherence=coherence).compile(WHEELBASE, 4.0)
    t = np.linspace(0.0, 4.0, 613)[1:]
    h, hd = road_heights(road, t)
    assert np.abs(hd).max() > 0.1  # a rough road at 12 m/s: rates of tenths of m/s
    # the spline's third derivative reaches 6 * 8300 m^-2 on this grid: dt = 1e-7 s keeps the
    # difference's error below 3e-9 m/s (and its rounding below 1e-9 m/s)
    np.testing.assert_allclose(hd, _central_difference(road, t, 1e-7), rtol=0, atol=1e-7)


def test_iso_road_each_wheel_on_its_own_track():
    """fl and rl see the left profile, fr and rr the right one; the rear axle sees at t what
    the front axle saw ``wheelbase / V`` earlier. The table starts ``wheelbase`` behind the front
    axle, so profile point s is under the front axle at ``t = (s - wheelbase) / V``."""
    speed = 12.0
    iso = ISO8608Road(k=7, speed=speed, seed=4, fade_in=0.0)
    compiled = iso.compile(WHEELBASE, 3.0)
    s, profile = iso.profile(speed * 3.0 + WHEELBASE + 4 * iso.spacing, level=WHEELBASE)
    front = (s - WHEELBASE) / speed
    rear = s / speed
    pick = slice(10, 1500)
    h_front, _ = road_heights(compiled, front[pick])
    h_rear, _ = road_heights(compiled, rear[pick])
    np.testing.assert_allclose(h_front[:, 0], profile[0, pick], atol=1e-12)
    np.testing.assert_allclose(h_front[:, 1], profile[1, pick], atol=1e-12)
    np.testing.assert_allclose(h_rear[:, 2], profile[0, pick], atol=1e-12)
    np.testing.assert_allclose(h_rear[:, 3], profile[1, pick], atol=1e-12)
    assert np.abs(profile[0, pick] - profile[1, pick]).max() > 1e-3  # the tracks differ


def test_measured_road_on_an_uneven_grid_is_resampled():
    """Distances 0.05 m apart +- 10 mm: the profile is resampled onto its median step and still
    gives the analytic heights and rates of 0.01 sin(s / 2) (left) and 0.02 cos(s / 3)
    (right) to the spline's accuracy, up to the last distance."""
    speed = 6.0
    rng = np.random.default_rng(2)
    d = np.arange(0.0, 60.0, 0.05) + rng.uniform(-0.01, 0.01, 1200)
    d[0] = 0.0
    road = MeasuredRoad(
        tuple(d), tuple(0.01 * np.sin(d / 2)), tuple(0.02 * np.cos(d / 3)), speed
    ).compile(WHEELBASE, 9.0)
    assert road.params[1] == pytest.approx(np.median(np.diff(d)), rel=1e-12)
    t = np.linspace(0.1, (d[-1] - WHEELBASE) / speed - 0.01, 301)
    h, hd = road_heights(road, t)
    s = speed * t[:, None] + WHEELBASE + OFFSETS
    np.testing.assert_allclose(h[:, 0], 0.01 * np.sin(s[:, 0] / 2), atol=1e-7)
    np.testing.assert_allclose(h[:, 3], 0.02 * np.cos(s[:, 3] / 3), atol=1e-7)
    np.testing.assert_allclose(hd[:, 1], -0.02 / 3 * np.sin(s[:, 1] / 3) * speed, atol=1e-5)
    np.testing.assert_allclose(hd[:, 2], 0.01 / 2 * np.cos(s[:, 2] / 2) * speed, atol=1e-5)


def test_uneven_profile_is_resampled_up_to_its_last_sample():
    """A kink in the last segment: distances every 0.5 m (one moved by 0.25 m, so the grid is
    resampled at the median step), zero height except 10 mm at the last distance. A cubic
    spline passes through its knots, so the front wheels reach exactly 10 mm at the last
    distance, and 0 one step before; a resampled grid that stopped one sample early would
    extrapolate its last cubic there instead."""
    speed = 2.0
    d = np.arange(0.0, 10.01, 0.5)
    d[3] = 1.25
    left = np.zeros(d.size)
    left[-1] = 0.01
    road = MeasuredRoad(tuple(d), tuple(left), tuple(np.zeros(d.size)), speed)
    compiled = road.compile(WHEELBASE, 1.0)
    t = (np.array([d[-2], d[-1]]) - WHEELBASE) / speed  # the front axle starts at d[0] + wheelbase
    h, _ = road_heights(compiled, t)
    np.testing.assert_allclose(h[:, 0], [0.0, 0.01], rtol=0, atol=1e-15)
    np.testing.assert_allclose(h[:, 1], [0.0, 0.0], rtol=0, atol=1e-15)


def test_shortest_feature_of_each_road():
    """The time over the shortest feature, from which the solver caps its step at a quarter
    (``SolverOptions.max_step``): half a period of the shortest wave (two samples per period,
    Nyquist-Shannon): lambda / (2 V) for the harmonic road, 1 / (2 n_max V) for ISO 8608's
    upper band limit n_max = 2.83 cycles/m, 1 / (2 f) for the rig; the bump's length L / V;
    a measured profile's sample step ds / V."""
    speed = 4.0
    harmonic = HarmonicRoad(0.05, 3.0, speed).compile(WHEELBASE, 1.0)
    assert harmonic.shortest_feature == pytest.approx(3.0 / (2 * speed), rel=1e-15)
    iso = ISO8608Road(road_class="B", speed=speed, seed=1).compile(WHEELBASE, 1.0)
    assert iso.shortest_feature == pytest.approx(1.0 / (2 * 2.83 * speed), rel=1e-15)
    rig = FourPostRig(0.01, 2.5).compile(WHEELBASE, 1.0)
    assert rig.shortest_feature == pytest.approx(1.0 / (2 * 2.5), rel=1e-15)
    bump = BumpRoad(0.1, 1.2, speed, 1.0).compile(WHEELBASE, 1.0)
    assert bump.shortest_feature == pytest.approx(1.2 / speed, rel=1e-15)
    d = np.arange(0.0, 20.0, 0.1)
    measured = MeasuredRoad(tuple(d), tuple(0 * d), tuple(0 * d), speed).compile(WHEELBASE, 1.0)
    assert measured.shortest_feature == pytest.approx(0.1 / speed, rel=1e-12)


def test_iso_road_table_is_the_periodic_spline_of_its_profile():
    """An ISO 8608 profile is a sum of harmonics of its length, so it is periodic; its table
    must be scipy's ``CubicSpline(bc_type="periodic")`` through the faded profile, level under
    the truck (an
    independent implementation; a natural or not-a-knot spline differs at both ends)."""
    road = ISO8608Road(road_class="C", speed=5.0, seed=3, spacing=0.05, fade_in=1.0)
    compiled = road.compile(WHEELBASE, 2.0)
    s, h = road.profile(5.0 * 2.0 + WHEELBASE + 4 * 0.05, level=WHEELBASE)
    closed = np.concatenate([h, h[:, :1]], axis=1)
    grid = np.arange(s.size + 1) * 0.05
    reference = scipy.interpolate.CubicSpline(grid, closed, axis=1, bc_type="periodic")
    expected = np.transpose(reference.c, (2, 1, 0))
    scale = np.abs(expected).max()
    np.testing.assert_allclose(compiled.table, expected, rtol=0, atol=1e-11 * scale)


def test_iso_fade_in_is_a_half_cosine():
    """Over the first ``fade_in`` metres the profile is the unfaded one times
    ``(1 - cos(pi s / fade_in)) / 2``, and unchanged beyond (a fade-in shorter than 1 m too)."""
    fade = 0.5
    plain = ISO8608Road(road_class="D", seed=5, fade_in=0.0).profile(20.0)
    s, faded = ISO8608Road(road_class="D", seed=5, fade_in=fade).profile(20.0)
    weight = np.where(s < fade, 0.5 * (1.0 - np.cos(np.pi * s / fade)), 1.0)
    np.testing.assert_allclose(faded, plain[1] * weight, rtol=1e-15, atol=0)
    assert np.abs(faded[:, s < fade]).max() < np.abs(plain[1][:, s < fade]).max()


def test_measured_profile_shorter_than_the_run_is_refused():
    """The front axle starts ``wheelbase`` into the profile and drives ``V T``: a 10 m profile
    serves 3.8 m + 2 m/s * 3 s = 9.8 m and is refused for 3.2 s (10.2 m)."""
    d = np.arange(0.0, 10.001, 0.1)
    road = MeasuredRoad(tuple(d), tuple(0 * d), tuple(0 * d), 2.0)
    assert road.compile(WHEELBASE, 3.0).start == pytest.approx(WHEELBASE)
    with pytest.raises(InputError, match="profile length"):
        road.compile(WHEELBASE, 3.2)


def _compiled(kind, params, table=None, speed=1.0):
    """A compiled road built by hand: the kernel's contract (road.py module docstring) for
    parameters no preset road uses (a sine's phase, a spline evaluated off its grid)."""
    return CompiledRoad(
        kind,
        np.asarray(params, dtype=float),
        np.zeros((2, 1, 4)) if table is None else table,
        speed,
        0.0,
        OFFSETS,
        np.zeros(0),
        1.0,
        "hand-made",
    )


def test_sine_road_with_a_phase_closed_form():
    """Kind 0 is ``H sin(2 pi s / lambda + phase)``: rate ``H (2 pi V / lambda) cos(2 pi s /
    lambda + phase)``, the phase in both."""
    height, wavelength, phase, speed = 0.03, 2.7, 0.9, 3.0
    road = _compiled(SINE, (height, wavelength, phase), speed=speed)
    t = np.linspace(0.0, 2.0, 101)
    h, hd = road_heights(road, t)
    arg = 2 * np.pi * (speed * t[:, None] + OFFSETS) / wavelength + phase
    np.testing.assert_allclose(h, height * np.sin(arg), rtol=0, atol=1e-14)
    rate = height * 2 * np.pi * speed / wavelength * np.cos(arg)
    np.testing.assert_allclose(hd, rate, rtol=0, atol=1e-13)


def test_bump_edges_belong_to_the_flat_road():
    """The half sine ``H sin(pi (s - s_b) / L)`` holds on the open interval ``s_b < s < s_b + L``:
    exactly at either edge (a kink) the height and the rate are the flat road's, 0."""
    height, length, distance = 0.1, 0.5, 1.25  # binary fractions: s hits the edges exactly
    road = _compiled(BUMP, (height, length, distance))
    h, hd = road_heights(road, np.array([distance, distance + length]))
    np.testing.assert_array_equal(h[:, :2], 0.0)
    np.testing.assert_array_equal(hd[:, :2], 0.0)


def test_spline_off_its_grid_extends_its_end_segments():
    """Before the first knot the kernel evaluates the first cubic, at and after the last knot the
    last one (``c0 d^3 + c1 d^2 + c2 d + c3``, d from the segment's knot): checked with numpy's
    polyval on a hand table of three segments."""
    rng = np.random.default_rng(4)
    table = rng.normal(size=(2, 3, 4))
    first, spacing = 2.0, 0.5
    road = _compiled(SPLINE, (first, spacing, 1 / spacing), table)
    s = np.array([first - 0.3, first - 1e-9, first + 3 * spacing, first + 3 * spacing + 0.2])
    h, hd = road_heights(road, s)  # speed 1: t is s; the front wheels see s itself
    segment = np.array([0, 0, 2, 2])
    d = s - (first + segment * spacing)
    for wheel, track in ((0, 0), (1, 1)):
        coefficients = table[track, segment]
        expected = [np.polyval(c, x) for c, x in zip(coefficients, d, strict=True)]
        slope = [np.polyval(np.polyder(c), x) for c, x in zip(coefficients, d, strict=True)]
        np.testing.assert_allclose(h[:, wheel], expected, rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(hd[:, wheel], slope, rtol=1e-13, atol=1e-15)


def test_haversine_bump_height_rate_and_breakpoints_closed_form():
    """The "1 - cos" bump h = H/2 (1 - cos(2 pi (s - s_b) / L)) on s_b <= s <= s_b + L, else 0;
    h' = V H/2 (2 pi / L) sin(2 pi (s - s_b) / L). Compiled as cubic Hermite segments of
    ds = L / 200 through exact values and slopes: the height within ds^4 / 384 max|h''''|
    (the Hermite interpolation error bound), the rate within ds^3 / 72 max|h''''| V of it
    (its derivative's bound, with a factor of 2 to spare). Breakpoints where each axle reaches
    an edge, inside the run only; the shortest feature the bump's length in time, L / V."""
    height, length, speed, distance = 0.05, 0.8, 4.0, 0.6
    bump = HaversineBumpRoad(height, length, speed, distance)
    road = bump.compile(WHEELBASE, 1.2)
    t = np.linspace(0.0, 1.2, 2401)
    h, hd = road_heights(road, t)
    s = speed * t[:, None] + OFFSETS
    w = 2 * np.pi / length
    inside = (s >= distance) & (s <= distance + length)
    fourth = height / 2 * w**4  # max |h''''|
    ds = length / 200
    exact = np.where(inside, height / 2 * (1 - np.cos(w * (s - distance))), 0.0)
    np.testing.assert_allclose(h, exact, rtol=0, atol=ds**4 / 384 * fourth)
    rate = np.where(inside, speed * height / 2 * w * np.sin(w * (s - distance)), 0.0)
    np.testing.assert_allclose(hd, rate, rtol=0, atol=2 * ds**3 / 72 * fourth * speed)
    before, quarter, after = distance - 0.1, distance + length / 4, distance + 1.5 * length
    height_at, slope_at = bump.profile(np.array([before, quarter, after]))
    np.testing.assert_allclose(height_at, [0.0, height / 2, 0.0], atol=1e-15)
    np.testing.assert_allclose(slope_at, [0.0, height / 2 * w, 0.0], rtol=1e-14)
    edges = np.array([distance, distance + length, distance + WHEELBASE])  # not the rear
    np.testing.assert_allclose(road.breakpoints, edges / speed, rtol=1e-15)  # exit at 1.3 s
    assert road.shortest_feature == pytest.approx(length / speed, rel=1e-15)
