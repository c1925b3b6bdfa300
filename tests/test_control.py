"""Semi-active control laws: the property checks of the literature's definitions.

Law definitions and sign conventions: Karnopp, Crosby, Harwood (1974) skyhook; Valasek et al.
(1997) groundhook; Goncalves, Ahmadian (2003) hybrid; Savaresi et al. (2005) ADD; Savaresi,
Spelta (2007) mixed SH-ADD (summarised in docs/control.md). Properties every implementation
must pass: I = 0 and I = I_max reduce to passive-off/on bit for bit, the command stays in
[0, I_max], hybrid alpha = 1 is on-off skyhook and alpha = 0 on-off groundhook.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cargoride.batch import simulate_batch
from cargoride.control import FEEDBACK_LAWS, LAWS, ControlLaw
from cargoride.errors import InputError
from cargoride.road import BumpRoad, ISO8608Road
from cargoride.scenario import scenario_from_dict
from cargoride.simulation import SolverOptions, simulate
from cargoride.solver import kernel

DURATION = 2.0
I_MAX = 2.0  # the paper damper's max_input [A]
ARRAYS = ("z_p", "theta_p", "phi_p", "z_p_acc", "damper_force", "damper_current")


def same(a, b) -> None:
    """Every array of ``ARRAYS`` bit-identical."""
    for name in ARRAYS:
        assert np.array_equal(a.data[name].values, b.data[name].values), name


def command(law: str, v_s: float, v_u: float, a_s: float, alpha: float = 0.5) -> float:
    law_id = float(LAWS.index(law))
    v_rel = v_s - v_u
    return kernel.law_command(
        law_id, I_MAX, 2200.0, 2000.0, alpha, 10.0, v_s, v_u, a_s, v_rel, 0.0, 0.0, 0.0, 0.0
    )


@pytest.mark.parametrize("current", [0.0, I_MAX])
def test_constant_law_is_passive_bit_for_bit(paper_a, current):
    """I = 0 / I_max through the control path equal passive-off / passive-on."""
    road = ISO8608Road(seed=2)
    passive = simulate(paper_a, road, current, duration=DURATION)
    law = ControlLaw("constant", rate=250.0)
    same(simulate(paper_a, road, current, duration=DURATION, control=law), passive)


@pytest.mark.parametrize(
    ("law", "v_s", "v_u", "a_s", "expected"),
    [
        # skyhook: on when the pallet moves away from the chassis in its own direction
        ("skyhook", 0.2, 0.1, 0.0, I_MAX),  # v_s > 0, v_rel = 0.1 > 0
        ("skyhook", 0.2, 0.3, 0.0, 0.0),  # v_s > 0, v_rel < 0
        ("skyhook", -0.2, -0.1, 0.0, I_MAX),  # both negative
        # continuous skyhook: c_sky |v_s| / F_ref I_max = 2200 * 0.5 / 2000 * 2 = 1.1 A
        ("skyhook_continuous", 0.5, 0.1, 0.0, 1.1),
        ("skyhook_continuous", 5.0, 0.1, 0.0, I_MAX),  # clipped at I_max
        ("skyhook_continuous", 0.5, 0.6, 0.0, 0.0),
        # groundhook: on when -v_u v_rel >= 0
        ("groundhook", 0.1, -0.2, 0.0, I_MAX),  # v_u < 0, v_rel = 0.3 > 0
        ("groundhook", 0.3, 0.2, 0.0, 0.0),  # v_u > 0, v_rel > 0
        # ADD: on when a_s v_rel > 0 (strict)
        ("add", 0.2, 0.1, 3.0, I_MAX),
        ("add", 0.2, 0.1, -3.0, 0.0),
        ("add", 0.2, 0.1, 0.0, 0.0),
        # SH-ADD (w_c = 10 rad/s): a_s^2 <= w_c^2 v_s^2 -> skyhook, else ADD
        ("sh_add", 0.2, 0.1, -1.0, I_MAX),  # 1 <= 4: skyhook, on
        ("sh_add", 0.2, 0.1, -3.0, 0.0),  # 9 > 4: ADD, off
        ("sh_add", -0.2, -0.3, 3.0, I_MAX),  # ADD: a_s v_rel = 0.3 > 0
        ("sh_add", 0.25, 0.1, -2.5, I_MAX),  # 6.25 = 100 x 0.0625 exactly: skyhook, on
        ("sh_add", 0.2, 0.1, -2.1, 0.0),  # 4.41 > 4, by 0.41 m^2/s^4: ADD, off (skyhook: on)
        # no relative motion (v_rel = 0): the product is 0, so the rules with >= are on and
        # ADD's strict one is off, whatever the sign of the other factor
        ("skyhook", -0.2, -0.2, 0.0, I_MAX),
        ("skyhook_continuous", -0.5, -0.5, 0.0, 1.1),
        ("groundhook", 0.2, 0.2, 0.0, I_MAX),
        ("hybrid", -0.2, -0.2, 0.0, I_MAX),
        ("add", 0.2, 0.2, 3.0, 0.0),
        ("sh_add", 0.2, 0.2, 3.0, 0.0),  # 9 > 4: ADD, off
        ("sh_add", -0.2, -0.2, 1.0, I_MAX),  # 1 <= 4: skyhook, on
    ],
)
def test_law_at_hand_made_states(law, v_s, v_u, a_s, expected):
    """Each law's switching rule as published (module docstring), worked by hand above."""
    assert command(law, v_s, v_u, a_s) == pytest.approx(expected, rel=1e-15)


def test_hybrid_limits_at_hand_made_states():
    """Goncalves & Ahmadian 2003: hybrid alpha = 1 is skyhook, alpha = 0 groundhook."""
    rng = np.random.default_rng(1)
    for v_s, v_u, a_s in rng.normal(size=(200, 3)):
        assert command("hybrid", v_s, v_u, a_s, 1.0) == command("skyhook", v_s, v_u, a_s)
        assert command("hybrid", v_s, v_u, a_s, 0.0) == command("groundhook", v_s, v_u, a_s)


@pytest.mark.parametrize("law", LAWS[1:])
def test_command_within_limits(law):
    """A semi-active command lies in [0, I_max] (the damper's input range)."""
    rng = np.random.default_rng(2)
    for v_s, v_u, a_s in rng.normal(scale=3.0, size=(500, 3)):
        assert 0.0 <= command(law, v_s, v_u, a_s) <= I_MAX


@pytest.mark.parametrize(("alpha", "equal"), [(1.0, "skyhook"), (0.0, "groundhook")])
def test_hybrid_limits_bit_for_bit(paper_a, alpha, equal):
    road = ISO8608Road(seed=2)
    hybrid = simulate(paper_a, road, duration=DURATION, control=ControlLaw("hybrid", alpha=alpha))
    same(hybrid, simulate(paper_a, road, duration=DURATION, control=ControlLaw(equal)))


@pytest.mark.parametrize("law", FEEDBACK_LAWS)
def test_simulated_current_within_limits_and_held(paper_a, law):
    """The paper damper has no coil lag: its current is the held command, within [0, I_max],
    constant between the 1 kHz controller samples (output at 10 kHz: changes only between
    output samples 10 n and 10 n + 1)."""
    result = simulate(
        paper_a, BumpRoad(), duration=1.0, sample_rate=10_000.0, control=ControlLaw(law)
    )
    current = result.data["damper_current"].values
    assert np.all((current >= 0.0) & (current <= I_MAX))
    changed = np.flatnonzero(np.any(np.diff(current, axis=0) != 0.0, axis=1))
    assert changed.size > 0 or law == "hybrid"
    assert np.all(changed % 10 == 0)


def test_batch_equals_single(paper_a):
    """Consistency: the batch paths against single runs; RMS = sqrt(mean z_p^2)."""
    roads = [ISO8608Road(seed=3), BumpRoad()]
    laws = [ControlLaw("skyhook"), ControlLaw("sh_add", crossover=15.0)]
    batch = simulate_batch(paper_a, roads, duration=DURATION, control=laws, workers=2)
    metrics = simulate_batch(
        paper_a, roads, duration=DURATION, control=laws, channels="metrics", workers=1
    )
    for c, (road, law) in enumerate(zip(roads, laws, strict=True)):
        single = simulate(paper_a, road, duration=DURATION, control=law)
        for name in ARRAYS:
            assert np.array_equal(batch.data[name].values[c], single.data[name].values), name
        rms = np.sqrt(np.mean(single.data["z_p"].values ** 2))
        assert metrics.data["rms_z_p"].values[c] == batch.data["rms_z_p"].values[c]
        assert metrics.data["rms_z_p"].values[c] == pytest.approx(rms, rel=1e-12)


def test_skyhook_reduces_pallet_acceleration_against_passive_on(paper_a):
    """Skyhook's purpose (Karnopp et al. 1974): with a damper weak enough not to lock the
    pallet (1/10 of the paper's force), on-off skyhook lowers the pallet's RMS heave
    acceleration against passive-on on an ISO 8608 road (by about 7 % here)."""
    weak = paper_a.with_damper_force_scale(0.1)
    road = ISO8608Road(seed=1)
    on = simulate(weak, road, I_MAX, duration=5.0)
    sky = simulate(weak, road, duration=5.0, control=ControlLaw("skyhook"))

    def rms(r):
        return float(np.sqrt(np.mean(r.data["z_p_acc"].values ** 2)))

    assert rms(sky) < rms(on)


@pytest.mark.parametrize(
    ("settings", "field"),
    [
        ({"law": "sky"}, "control.law"),
        ({"law": "hybrid", "alpha": 1.5}, "control.alpha"),
        ({"law": "skyhook", "rate": 0.0}, "control.rate"),
        ({"law": "skyhook_continuous", "f_ref": -1.0}, "control.f_ref"),
        ({"law": "skyhook_continuous", "c_sky": -1.0}, "control.c_sky"),
    ],
)
def test_bad_settings_are_named(settings, field):
    with pytest.raises(InputError, match=field.replace(".", r"\.")):
        ControlLaw(**settings)


def test_i_max_above_the_damper_scipy_and_too_many_samples_are_refused(paper_a):
    with pytest.raises(InputError, match="controller samples"):
        simulate(paper_a, BumpRoad(), duration=100.0, control=ControlLaw("add", rate=1e6))
    with pytest.raises(InputError, match="max_input"):
        simulate(paper_a, BumpRoad(), duration=0.1, control=ControlLaw("skyhook", i_max=5.0))
    with pytest.raises(InputError, match="dopri5"):
        simulate(
            paper_a,
            BumpRoad(),
            duration=0.1,
            solver=SolverOptions(method="scipy-RK45"),
            control=ControlLaw("skyhook"),
        )


def test_scenario_control_table_runs_the_law():
    """``[control]`` in a scenario gives the same run as ``simulate(control=...)``."""
    spec = scenario_from_dict(
        {"duration": 0.5, "control": {"law": "hybrid", "alpha": 0.3, "rate": 500.0}}
    )
    law = ControlLaw("hybrid", alpha=0.3, rate=500.0)
    assert spec.control_law() == law
    same(spec.run(), simulate(spec.configuration(), spec.road_model(), duration=0.5, control=law))


def test_scenario_bad_law_names_the_file():
    spec = scenario_from_dict({"control": {"law": "skyhok"}}, source="truck.toml")
    with pytest.raises(InputError, match=r"truck\.toml.*control\.law.*skyhook_continuous"):
        spec.control_law()


def test_command_passes_through_the_coil_lag(paper_a):
    """With a coil lag ``u_dot = -eta (u - I_cmd)`` the current moves no faster than
    ``eta I_max`` (the command jumps between 0 and I_max) and stays in [0, I_max]."""
    eta = 190.0  # Spencer et al. (1997)'s command filter [1/s]
    dampers = tuple(replace(d, eta=eta) for d in paper_a.secondary.dampers)
    lagged = replace(paper_a, secondary=replace(paper_a.secondary, dampers=dampers))
    result = simulate(lagged, BumpRoad(), duration=1.0, control=ControlLaw("skyhook"))
    current = result.data["damper_current"].values
    rate = np.abs(np.diff(current, axis=0)) * 1000.0  # 1 kHz output
    assert np.all((current >= 0.0) & (current <= I_MAX))
    # the lag's slope eta |I_cmd - u| is at most eta I_max; the 1 ms output step after a jump
    # from a settled 0 A averages I_max (1 - exp(-0.19)) / 1 ms = 0.91 eta I_max, so the
    # 0.1 floor holds if the current ever settles before a switch
    assert 0.1 * eta * I_MAX < rate.max() <= eta * I_MAX


def test_a_study_case_with_a_control_law_runs_that_law():
    """Consistency: a sweep case with ``[control]`` gives the metrics of the scenario run
    alone (before the fix the study's metrics-only batch ran every case at constant
    current)."""
    from cargoride.scenario import scenario_from_dict
    from cargoride.studies.cases import run_chunk
    from cargoride.studies.grid import make_case

    base = {"duration": 1.0, "sample_rate": 200.0, "road": {"type": "bump"}}
    laws = ("constant", "skyhook")
    cases = [make_case(base | {"control": {"law": law}}, study="s") for law in laws]
    outputs = run_chunk(cases)
    for law, output in zip(laws, outputs, strict=True):
        alone = scenario_from_dict(base | {"control": {"law": law}}).run().metrics()
        assert output["metrics"]["peak_z_p"] == pytest.approx(float(alone["peak_z_p"]), rel=1e-12)
    assert outputs[0]["metrics"]["rms_z_p"] != outputs[1]["metrics"]["rms_z_p"]


def test_a_sweep_over_a_control_gain_runs_each_case_with_its_gain():
    """examples/sweep_skyhook_gain.toml sweeps ``control.c_sky``: every case's law carries
    its gain, and a case of the study is ``simulate()`` of that scenario (the same numbers: a
    consistency check); between the smallest and the largest gain the pallet's RMS heave
    differs by more than 5 % (the gain acts; a behaviour bound, not a physics value)."""
    from pathlib import Path

    from cargoride.studies.runner import run_study
    from cargoride.studies.sweep import load_sweep

    path = Path(__file__).parents[1] / "examples" / "sweep_skyhook_gain.toml"
    study = load_sweep(path)
    cases = study.cases()
    gains = [case["scenario"]["control"]["c_sky"] for case in cases]
    np.testing.assert_allclose(gains, np.logspace(2.0, 4.0, 5), rtol=1e-12)
    short = replace(study, base={**study.base, "duration": 5.0})
    data = run_study(short, progress=False).data
    rms = data["rms_z_p"].values
    assert abs(rms[0] - rms[-1]) > 0.05 * rms[0]
    scenario = scenario_from_dict(short.cases()[-1]["scenario"], "case 4", str(path.parent))
    direct = simulate(
        scenario.configuration(),
        scenario.road_model(),
        current=scenario.current,
        duration=scenario.duration,
        sample_rate=scenario.sample_rate,
        control=scenario.control_law(),
    )
    assert rms[-1] == pytest.approx(float(direct.metrics()["rms_z_p"]), rel=1e-12)


def test_a_logspace_sweep_is_drawn_on_a_logarithmic_axis():
    """A gain swept in a geometric progression (examples/sweep_skyhook_gain.toml: 100 to
    10 000 N s/m) is drawn on a log axis, so its points are evenly spaced as chosen; an
    evenly spaced (linspace) axis stays linear."""
    import xarray as xr

    from cargoride.report.sweep_figure import plot_sweep

    def study(values):
        coords = {"c_sky": ("c_sky", values, {"units": "N s/m"})}
        variables = {
            "status": ("c_sky", np.zeros(len(values), dtype=int)),
            "rms_z_p": ("c_sky", np.linspace(0.04, 0.035, len(values)), {"units": "m"}),
        }
        return xr.Dataset(variables, coords=coords)

    log = plot_sweep(study(np.logspace(2.0, 4.0, 5)), ["rms_z_p"])
    assert log.axes[0].get_xscale() == "log"
    linear = plot_sweep(study(np.linspace(100.0, 10_000.0, 5)), ["rms_z_p"])
    assert linear.axes[0].get_xscale() == "linear"
