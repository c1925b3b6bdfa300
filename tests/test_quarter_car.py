"""The quarter car and the three-mass car on the truck's solver (cargoride.quarter_car).

Sources: the peer benchmark of W. M. Baig, "Semi-Active-MR-Damper-Control" (MIT-licensed GitHub
repository, quarter_car case, README "Benchmark Case Studies"); the ideal skyhook of Karnopp,
Crosby & Harwood (1974), "Vibration control using semi-active force generators", J. Eng. Ind.
96(2); the linear transmissibility of a chain of masses (e.g. Gillespie, "Fundamentals of
Vehicle Dynamics", 1992, ch. 5), here written out by hand from the cars' parameters.
"""

from __future__ import annotations

import numpy as np
import pytest

from cargoride.control import LAWS, ControlLaw
from cargoride.damper.spencer import CurrentLaw, SpencerDamper, loop_energy
from cargoride.errors import InputError
from cargoride.presets.baig import baig_quarter_car, baig_vehicle_damper
from cargoride.presets.registry import damper_preset, quarter_car_preset
from cargoride.quarter_car import simulate_quarter_car
from cargoride.road import FourPostRig, HaversineBumpRoad
from cargoride.solver.options import SolverOptions
from cargoride.vehicle.quarter_car import QuarterCar, ThreeMassCar

# Baig's bump benchmark: haversine bump 0.05 m high, 1.0 m long at 45 km/h from t = 0.5 s,
# zero initial state (coil voltage 0), RMS and peaks over 0 .. 2.5 s on a 2e-4 s grid. His
# table (RMS sprung acceleration m/s^2, peak |z_s| mm, peak |z_s - z_u| mm), and the RMS
# accelerations of an independent reproduction to three decimals.
PEER_TABLE = {
    "passive-off": (1.41, 17.0, 58.3),
    "passive-on": (2.51, 23.9, 29.4),
    "on-off skyhook": (2.17, 8.5, 58.4),
    "continuous skyhook": (1.53, 10.5, 58.3),
}
REPRODUCED_RMS = {
    "passive-off": 1.414,
    "passive-on": 2.513,
    "on-off skyhook": 2.168,
    "continuous skyhook": 1.526,
}
# The peer evaluates the law continuously; a 20 kHz sample-and-hold is that to 0.1 % (at
# 1 kHz the on-off skyhook's peak |z_s| is 1.2 % higher: docs/quarter_car.md).
RATE = 20_000.0
PEER_CASES = {
    "passive-off": (0.0, None),
    "passive-on": (2.0, None),
    "on-off skyhook": (0.0, ControlLaw("skyhook", rate=RATE)),
    "continuous skyhook": (0.0, ControlLaw("skyhook_continuous", 2.0, 2200.0, 2000.0, rate=RATE)),
}


def peer_run(name: str):  # type: ignore[no-untyped-def]
    voltage, law = PEER_CASES[name]
    road = HaversineBumpRoad(height=0.05, length=1.0, speed=45.0 / 3.6, distance=0.5 * 45.0 / 3.6)
    return simulate_quarter_car(
        baig_quarter_car(),
        road,
        voltage,
        control=law,
        duration=2.5,
        sample_rate=5000.0,
        initial_current=0.0,
    )


@pytest.mark.parametrize("name", list(PEER_TABLE))
def test_peer_bump_benchmark(name: str) -> None:
    """Baig's quarter-car bump table: RMS sprung acceleration and peak displacements within
    1 % of the table (its rounding to the printed digits is up to 0.6 %, for 8.5 mm), the RMS
    within 0.2 % of the independent reproduction (given to three decimals)."""
    data = peer_run(name)
    assert int(data.status) == 0
    rms = float(np.sqrt(np.mean(data.a_s.values**2)))
    peak_zs = 1e3 * float(np.max(np.abs(data.z_s.values)))
    peak_x = 1e3 * float(np.max(np.abs(data.z_s.values - data.z_u.values)))
    table = PEER_TABLE[name]
    assert rms == pytest.approx(table[0], rel=0.01)
    assert peak_zs == pytest.approx(table[1], rel=0.01)
    assert peak_x == pytest.approx(table[2], rel=0.01)
    assert rms == pytest.approx(REPRODUCED_RMS[name], rel=0.002)
    np.testing.assert_allclose(data.stroke.values, data.z_s.values - data.z_u.values, atol=1e-15)


def test_peer_bump_order() -> None:
    """What the benchmark shows: continuous skyhook is far smoother than passive-on and the
    on-off skyhook holds the body best (Baig's table)."""
    rms = {name: float(np.sqrt(np.mean(peer_run(name).a_s.values ** 2))) for name in PEER_TABLE}
    assert rms["passive-off"] < rms["continuous skyhook"] < rms["on-off skyhook"]
    assert rms["on-off skyhook"] < rms["passive-on"]


def test_haversine_road_is_the_closed_form() -> None:
    """The compiled haversine bump against ``H/2 (1 - cos 2 pi tau)`` and its rate, to the cubic
    Hermite bounds of segments ds = L / 200 (as in test_road_rate): heights ds^4 / 384
    max|h| = 6e-11 m, rates 2 ds^3 / 72 max|h| V = 1.7e-6 m/s."""
    from cargoride.solver.system import road_heights

    road = HaversineBumpRoad(height=0.05, length=1.0, speed=12.5, distance=6.25)
    t = np.linspace(0.0, 1.0, 20001)
    h, hd = road_heights(road.compile(0.0, 1.0), t)
    tau = np.clip((12.5 * t - 6.25) / 1.0, 0.0, 1.0)
    np.testing.assert_allclose(h[:, 0], 0.025 * (1.0 - np.cos(2 * np.pi * tau)), atol=1e-10)
    expected_rate = 0.025 * 2 * np.pi * 12.5 * np.sin(2 * np.pi * tau)
    np.testing.assert_allclose(hd[:, 0], expected_rate, atol=2e-6)


def _amplitudes(data, names, frequency, periods=2):  # type: ignore[no-untyped-def]
    """Complex amplitudes of ``names`` at ``frequency`` [Hz] over the last ``periods`` cycles
    (least squares on sin, cos and a constant)."""
    t = data.time.values
    keep = t >= t[-1] - periods / frequency - 1e-9
    w = 2 * np.pi * frequency
    basis = np.column_stack([np.sin(w * t[keep]), np.cos(w * t[keep]), np.ones(keep.sum())])
    out = []
    for name in names:
        (s, c, _), *_ = np.linalg.lstsq(basis, data[name].values[keep], rcond=None)
        out.append(c - 1j * s)  # a sin + b cos = Re((b - i a) e^{i w t})
    return np.array(out)


def skyhook_isolator(zeta_p: float, zeta_sky: float) -> QuarterCar:
    """A 1-DOF isolator (100 kg, 1 Hz) on a damped wheel, with an idealised variable dashpot
    hooked to the sky: ``c0(I) = c_sky I / I_max``, so the on-off skyhook's command ``I_max``
    (``v_s v_rel = v_s^2 >= 0``) gives exactly the skyhook force ``c_sky v_s``."""
    m, wn = 100.0, 2 * np.pi * 1.0
    c_crit = 2 * m * wn
    dashpot = SpencerDamper(kind="dashpot", c0=CurrentLaw.linear(0.0, zeta_sky * c_crit / 2.0))
    return QuarterCar(
        damper=dashpot,
        sprung_mass=m,
        unsprung_mass=50.0,
        spring_stiffness=m * wn**2,
        spring_damping=zeta_p * c_crit,
        tyre_stiffness=2e5,
        tyre_damping=0.5 * 2 * np.sqrt(2e5 * 50.0),
        damper_mount="sky",
    )


@pytest.mark.parametrize("zeta_p", [0.0, 0.1])
def test_ideal_skyhook_transmissibility(zeta_p: float) -> None:
    """Karnopp, Crosby & Harwood (1974): an ideal skyhook on a 1-DOF isolator gives
    ``|X/Y| = sqrt(1 + (2 zeta_p r)^2) / sqrt((1 - r^2)^2 + (2 (zeta_p + zeta_sky) r)^2)``;
    zeta_p = 0, zeta_sky = 0.707: T(1) = 0.707 and no resonance peak. The force comes from the
    control law (sensors, law, command, damper), Y is the wheel's motion."""
    zeta_sky = 0.707
    car = skyhook_isolator(zeta_p, zeta_sky)
    law = ControlLaw("skyhook", rate=1000.0)
    measured = []
    ratios = np.array([0.5, 1.0, np.sqrt(2.0), 2.0, 3.0])
    for r in ratios:
        data = simulate_quarter_car(
            car, FourPostRig(0.01, r), 0.0, control=law, duration=8.0, sample_rate=400.0 * r
        )
        zu, zs = _amplitudes(data, ["z_u", "z_s"], r)
        measured.append(abs(zs / zu))
    closed = np.sqrt(1 + (2 * zeta_p * ratios) ** 2) / np.sqrt(
        (1 - ratios**2) ** 2 + (2 * (zeta_p + zeta_sky) * ratios) ** 2
    )
    np.testing.assert_allclose(measured, closed, rtol=2e-3)
    if zeta_p == 0.0:
        assert measured[1] == pytest.approx(0.707, rel=2e-3)
        assert np.all(np.diff(measured) < 0) and measured[0] < 1.0  # no resonance peak


@pytest.mark.parametrize("law", LAWS)
def test_semi_active_dissipates_per_cycle(law: str) -> None:
    """A semi-active damper never injects energy: on a sine (four-post rig at the body and at
    the wheel-hop frequency) the damper's work per cycle ``integral F dx`` is >= 0 for every
    law (the Bouc-Wen storage and the accumulator return over a steady cycle)."""
    car = baig_quarter_car()
    # a schedule ramps the command over the run (its table is the law's only input)
    extra = {"schedule": ((0.0, 0.0), (4.0, 2.0))} if law == "schedule" else {}
    for frequency in (1.25, 10.0):
        data = simulate_quarter_car(
            car,
            FourPostRig(0.02, frequency),
            1.0,
            control=ControlLaw(law, rate=5000.0, **extra),
            duration=4.0,
            sample_rate=400.0 * frequency,
        )
        n = 400
        x, f = data.stroke.values, data.force.values
        for end in (x.size - n, x.size):  # the last two cycles, n + 1 samples each
            assert loop_energy(x[end - n - 1 : end], f[end - n - 1 : end]) > 0.0


def test_energy_balance_of_the_plumbing() -> None:
    """The work of the road through the tyre equals the damper's work plus the change of the
    car's kinetic and spring energy (Newton's equations of the quarter car integrated once),
    for a switching law: the damper force reaches the masses with its sign."""
    car = baig_quarter_car()
    data = simulate_quarter_car(
        car,
        FourPostRig(0.02, 2.0),
        0.0,
        control=ControlLaw("skyhook", rate=1000.0),
        duration=3.0,
        sample_rate=20_000.0,
    )
    t = data.time.values
    h, hd = data.road.values, data.road_rate.values
    zs, zu, vs, vu = (data[n].values for n in ("z_s", "z_u", "v_s", "v_u"))

    def integral(y: np.ndarray) -> float:
        return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))

    road_work = integral(car.tyre_stiffness * (h - zu) * hd)
    damper_work = integral(data.force.values * data.stroke_rate.values)
    energy = (
        0.5 * car.sprung_mass * vs**2
        + 0.5 * car.unsprung_mass * vu**2
        + 0.5 * car.spring_stiffness * (zs - zu) ** 2
        + 0.5 * car.tyre_stiffness * (zu - h) ** 2
    )
    assert damper_work > 0.0  # a passive-sign (semi-active) damper only dissipates
    # 1e-4 is a loose bound: the balance closes to about 2e-7 here (trapezoidal rule at
    # 20 kHz, rtol 1e-6); a damper force of the wrong sign would miss it by order 1
    assert road_work == pytest.approx(damper_work + energy[-1] - energy[0], rel=1e-4)


def _three_mass_closed_form(car: ThreeMassCar, c_d: float, f: float) -> np.ndarray:
    """``(K - w^2 M + i w C)^-1 (k_t + i w c_t) e_w`` written out from the car's parameters."""
    w = 2 * np.pi * f
    m = np.diag([car.wheel_mass, car.chassis_mass, car.pallet_mass])
    k1, k2, kt = car.primary_stiffness, car.secondary_stiffness, car.tyre_stiffness
    c1, ct = car.primary_damping, car.tyre_damping
    k = np.array([[kt + k1, -k1, 0.0], [-k1, k1 + k2, -k2], [0.0, -k2, k2]])
    c = np.array([[ct + c1, -c1, 0.0], [-c1, c1 + c_d, -c_d], [0.0, -c_d, c_d]])
    b = np.array([kt + 1j * w * ct, 0.0, 0.0])
    return np.linalg.solve(k - w**2 * m + 1j * w * c, b)


@pytest.mark.parametrize("frequency", [1.0, 2.5, 6.0, 11.0])
def test_three_mass_linear_transmissibility(frequency: float) -> None:
    """The three-mass car with a linear dashpot against its closed-form frequency response
    (wheel, chassis, pallet amplitudes per unit road amplitude)."""
    c_d = 1500.0
    dashpot = SpencerDamper(kind="dashpot", c0=CurrentLaw.constant(c_d))
    car = ThreeMassCar(damper=dashpot, tyre_damping=300.0, primary_damping=3000.0)
    closed = _three_mass_closed_form(car, c_d, frequency)
    np.testing.assert_allclose(car.assemble().transmissibility(frequency, c_d)[0], closed)
    data = simulate_quarter_car(
        car, FourPostRig(0.01, frequency), 0.0, duration=20.0, sample_rate=200.0 * frequency
    )
    *amplitudes, road = _amplitudes(data, ["z_w", "z_c", "z_p", "road"], frequency)
    measured = np.array(amplitudes) / road
    np.testing.assert_allclose(measured, closed, rtol=2e-3)


def test_presets_and_inputs() -> None:
    """The peer car and damper are named presets; bad inputs name their field."""
    assert quarter_car_preset("baig") == baig_quarter_car()
    assert damper_preset("baig-vehicle") == baig_vehicle_damper()
    with pytest.raises(InputError, match="quarter_car.sprung_mass"):
        baig_quarter_car().with_(sprung_mass=-1.0)
    with pytest.raises(InputError, match="three_mass_car.primary_damping"):
        ThreeMassCar(damper=baig_vehicle_damper(), primary_damping=float("nan"))
    with pytest.raises(InputError, match="quarter_car.damper"):
        QuarterCar(damper="baig-vehicle")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="initial_current"):
        simulate_quarter_car(baig_quarter_car(), FourPostRig(), initial_current=3.0, duration=0.1)
    with pytest.raises(InputError, match="current"):
        simulate_quarter_car(baig_quarter_car(), FourPostRig(), 2.5, duration=0.1)


def _independent_switching_run(  # type: ignore[no-untyped-def]
    car: QuarterCar, law: str, road: FourPostRig, t_out: np.ndarray
):
    """The quarter car with a variable dashpot ``c0(I) (v_s - v_u)`` under an on-off law held
    for each 1 ms controller period, integrated by scipy's RK45 period by period: an
    implementation that shares nothing with the compiled kernel."""
    from scipy.integrate import solve_ivp

    ms, mu, ks, kt = car.sprung_mass, car.unsprung_mass, car.spring_stiffness, car.tyre_stiffness
    i_max = car.damper.max_input
    w = 2 * np.pi * road.frequency

    def rates(t, s, command):  # type: ignore[no-untyped-def]
        zs, zu, vs, vu = s
        h = road.amplitude * np.sin(w * t)  # no tyre damping: the rate is not needed
        f = float(car.damper.c0(command)) * (vs - vu)
        return [vs, vu, (-ks * (zs - zu) - f) / ms, (ks * (zs - zu) + f - kt * (zu - h)) / mu]

    def command(s) -> float:  # type: ignore[no-untyped-def]
        vs, vu = s[2], s[3]
        sensed = vs if law == "skyhook" else -vu  # Karnopp et al. 1974; Valasek et al. 1997
        return i_max if sensed * (vs - vu) >= 0.0 else 0.0

    state = np.zeros(4)
    out = np.empty((t_out.size, 2))
    out[0] = state[:2]
    for k in range(t_out.size - 1):
        sol = solve_ivp(
            rates, (t_out[k], t_out[k + 1]), state, args=(command(state),), rtol=1e-11, atol=1e-13
        )
        state = sol.y[:, -1]
        out[k + 1] = state[:2]
    return out


@pytest.mark.parametrize("law", ["skyhook", "groundhook"])
def test_switching_law_against_an_independent_implementation(law: str) -> None:
    """Sensors, law, sample-and-hold and damper of the compiled run against a scipy
    implementation of the same quarter car (a variable dashpot between the masses, the law's
    command held at 1 kHz): the sprung and unsprung heave agree to 1e-6 of their peaks."""
    dashpot = SpencerDamper(kind="dashpot", c0=CurrentLaw.linear(300.0, 1200.0))
    car = baig_quarter_car().with_(damper=dashpot)
    road = FourPostRig(0.02, 1.5)
    data = simulate_quarter_car(
        car, road, 0.0, control=ControlLaw(law, rate=1000.0), duration=1.5, sample_rate=1000.0,
        solver=SolverOptions(rtol=1e-10),
    )  # fmt: skip
    expected = _independent_switching_run(car, law, road, data.time.values)
    for i, name in enumerate(("z_s", "z_u")):
        peak = np.max(np.abs(expected[:, i]))
        np.testing.assert_allclose(data[name].values, expected[:, i], atol=1e-6 * peak)


def test_paper_corner_shares_out_the_truck() -> None:
    """The paper truck's corner: four corners weigh what the truck does (its static tyre loads
    from the 10-DOF assembly, an independent sum), with the truck's damper, scaled on request;
    it runs over the paper's bump."""
    from cargoride.presets.corner import paper_corner
    from cargoride.presets.paper import paper_configuration
    from cargoride.road import BumpRoad
    from cargoride.vehicle.assembly import build_model

    corner = quarter_car_preset("paper-corner")
    assert isinstance(corner, ThreeMassCar)
    truck = paper_configuration("A")
    loads = build_model(truck).static_tyre_load()
    assert 4 * corner.assemble().static_tyre_load()[0] == pytest.approx(loads.sum(), rel=1e-12)
    assert corner.damper == truck.secondary.dampers[0]
    assert paper_corner("A", 0.1).damper == truck.secondary.dampers[0].force_scaled(0.1)
    data = simulate_quarter_car(corner, BumpRoad(), 1.0, duration=3.0)
    assert int(data.status) == 0 and float(np.max(data.z_p)) > 0.0  # smoke: the bump is felt


def test_each_entry_point_names_the_other() -> None:
    """A lumped car given to the truck's entry points, or a truck to the quarter car's, is
    refused with a message naming the right one."""
    from cargoride.batch import simulate_batch
    from cargoride.presets.paper import paper_configuration
    from cargoride.simulation import simulate

    car = baig_quarter_car()
    with pytest.raises(InputError, match="simulate_quarter_car"):
        simulate(car, FourPostRig(), duration=0.1)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="simulate_quarter_car"):
        simulate_batch(car.assemble(), [FourPostRig()], duration=0.1)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="cargoride.simulate"):
        simulate_quarter_car(paper_configuration("A"), FourPostRig(), duration=0.1)  # type: ignore[arg-type]
