"""The laws that follow a desired force: clipped-optimal (Dyke, Spencer, Sain & Carlson 1996,
Smart Mater. Struct. 5:565) and force tracking through the inverse of the damper model, with
the desired force of an LQR on the linear model.

Closed forms: the LQR of a double integrator ``x'' = u`` with cost ``q1 x^2 + q2 x'^2 + r u^2``
has the gain ``K = [sqrt(q1 / r), sqrt(q2 / r + 2 sqrt(q1 / r))]`` (Anderson & Moore, *Optimal
Control: Linear Quadratic Methods*, 1990, the double-integrator example); clipped-optimal
control with a zero desired force is passive-off (the property of Dyke et al.'s rule
``I = I_max H((f_c - f) f)``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargoride.control import LAWS, ControlLaw
from cargoride.damper.spencer import spencer_rates
from cargoride.road import ISO8608Road
from cargoride.simulation import simulate
from cargoride.solver import kernel
from cargoride.solver.system import lqr_gain, lqr_gains
from cargoride.vehicle.assembly import PALLET, build_model

I_MAX = 2.0


def command(law: str, force: float, desired: float, computed: float = 0.0) -> float:
    return kernel.law_command(
        float(LAWS.index(law)), I_MAX, 0.0, 1.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, force,
        desired, computed,
    )  # fmt: skip


@pytest.mark.parametrize(("q1", "q2", "r"), [(1.0, 0.0, 1.0), (4.0, 1.0, 0.5), (1e6, 1e2, 1e-6)])
def test_the_lqr_gain_of_a_double_integrator_is_the_closed_form(q1, q2, r):
    a = np.array([[0.0, 1.0], [0.0, 0.0]])
    b = np.array([[0.0], [1.0]])
    gain = lqr_gain(a, b, np.diag([q1, q2]), np.array([[r]]))
    # Anderson & Moore 1990's double-integrator gain (module docstring); 1e-8: the Riccati
    # solve's rounding at the weights' spread of up to 1e12
    expected = [math.sqrt(q1 / r), math.sqrt(q2 / r + 2.0 * math.sqrt(q1 / r))]
    np.testing.assert_allclose(gain[0], expected, rtol=1e-8)


def test_the_truck_lqr_damps_the_pallet_and_no_weight_gives_no_feedback(paper_a):
    """The closed loop of the linear model with the LQR forces is stable (an LQR's closed loop
    of a stabilisable, detectable pair is, Anderson & Moore 1990); with every weight infinite
    (no cost on the state) the gain is zero."""
    model = build_model(paper_a)
    gains = lqr_gains(model, ControlLaw("clipped_optimal"))
    assert gains.shape == (4, 20) and np.all(np.isfinite(gains))
    assert np.abs(gains[:, PALLET + 10]).max() > 0.0  # feedback of the pallet's heave rate
    n = 10
    minv = np.linalg.inv(model.M)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ model.K, -minv @ model.C]])
    b = np.vstack([np.zeros((n, 4)), -minv @ model.damper_rows.T])
    assert np.linalg.eigvals(a - b @ gains).real.max() < 0.0
    none = ControlLaw("clipped_optimal", lqr_displacement=math.inf, lqr_velocity=math.inf)
    assert not np.any(lqr_gains(model, none))


def test_the_lqr_gains_are_kept_per_model_and_weights(paper_a):
    """A second call with an equal model and weights returns the kept gains (no Riccati solve);
    a model changed in place (a stiffer suspension) or other weights get their own: the
    closed loop of the changed model with its gains is stable (Anderson & Moore 1990), and
    they differ; a heavier velocity weight gives a larger gain (a consistency check of the
    cache key, not a physics value)."""
    model = build_model(paper_a)
    law = ControlLaw("clipped_optimal")
    first = lqr_gains(model, law)
    assert lqr_gains(build_model(paper_a), law) is first and not first.flags.writeable
    heavier = ControlLaw("clipped_optimal", lqr_velocity=0.05)
    assert np.abs(lqr_gains(model, heavier)).max() > np.abs(first).max()
    model.K = 2.0 * model.K
    stiffer = lqr_gains(model, law)
    assert not np.allclose(stiffer, first)
    n = 10
    minv = np.linalg.inv(model.M)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ model.K, -minv @ model.C]])
    b = np.vstack([np.zeros((n, 4)), -minv @ model.damper_rows.T])
    assert np.linalg.eigvals(a - b @ stiffer).real.max() < 0.0


@pytest.mark.parametrize(
    ("force", "desired", "expected"),
    [
        (100.0, 300.0, I_MAX),  # |f| below the desired, same sign: more force
        (300.0, 100.0, 0.0),  # above it: less
        (-100.0, -300.0, I_MAX),
        (-300.0, -100.0, 0.0),
        (100.0, -300.0, 0.0),  # opposite signs: the damper cannot push: off
        (-100.0, 300.0, 0.0),
        (250.0, 0.0, 0.0),  # zero desired force: passive-off, whatever the force
        (-250.0, 0.0, 0.0),
        (0.0, 0.0, 0.0),
        (0.5, 1.5, I_MAX),  # (f_c - f) f = 0.5 N^2: any positive product, however small
        (-0.5, -0.75, I_MAX),
    ],
)
def test_clipped_optimal_is_dyke_et_al_s_rule(force, desired, expected):
    """Dyke et al. 1996: ``I = I_max H((f_c - f) f)``, worked by hand in the table."""
    assert command("clipped_optimal", force, desired) == expected


def test_force_tracking_and_schedule_return_the_computed_current_within_limits():
    # the computed current, clipped to the damper's input range [0, I_max]
    for law in ("force_tracking", "schedule"):
        assert command(law, 10.0, 20.0, computed=0.75) == 0.75
        assert command(law, 10.0, 20.0, computed=2.5) == I_MAX


def test_the_schedule_is_interpolated_at_the_controller_samples(paper_a):
    """With no coil lag the current is the held command: at 1 kHz output each output sample
    holds the schedule's value at the sample before (linear between the table's points, the
    end values outside)."""
    table = ((0.1, 0.0), (0.3, 2.0), (0.35, 0.5), (0.6, 0.5))
    law = ControlLaw("schedule", schedule=table)
    result = simulate(paper_a, ISO8608Road(seed=1), duration=0.8, control=law)
    current = result.data["damper_current"].values[:, 0]
    t = result.data.time.values
    # the table interpolated independently (numpy.interp) at the sample 1 ms before
    held = np.interp(np.maximum(t - 1e-3, 0.0), *np.array(table).T)
    np.testing.assert_allclose(current[1:], held[1:], rtol=0, atol=1e-12)
    assert current[0] == 0.0


def test_a_bad_schedule_is_refused(paper_a):
    from cargoride.errors import InputError

    for table in ([], [(0.0, 1.0), (0.0, 2.0)], [(0.0, -1.0)], [(0.0, math.nan)], [(1.0,)]):
        with pytest.raises(InputError, match="control.schedule"):
            ControlLaw("schedule", schedule=table)
    with pytest.raises(InputError, match="control.schedule"):
        law = ControlLaw("schedule", schedule=[(0.0, 5.0)])  # above the 2 A max_input
        simulate(paper_a, ISO8608Road(), duration=0.1, control=law)


def test_the_inverse_damper_model_gives_the_desired_force(paper_a):
    """Spencer's force with its internal states held is evaluated independently
    (``spencer_rates``) at the current the inverse returns: equal to the desired force when
    ``[F(0), F(I_max)]`` brackets it, else the nearer bound."""
    p = build_model(paper_a).dampers[0].pack()
    rng = np.random.default_rng(5)
    bracketed = 0
    for _ in range(300):
        x, x_dot = rng.normal(0.0, 0.01), rng.normal(0.0, 0.1)
        y, z = x + rng.normal(0.0, 0.002), rng.normal(0.0, 0.005)
        desired = rng.normal(0.0, 3000.0)
        current = kernel.track_force(p, desired, I_MAX, x, x_dot, y, z)
        low, high = (spencer_rates(p, x, x_dot, y, z, u)[0] for u in (0.0, I_MAX))
        assert 0.0 <= current <= I_MAX
        if min(low, high) <= desired <= max(low, high):
            bracketed += 1
            got = spencer_rates(p, x, x_dot, y, z, current)[0]
            assert got == pytest.approx(desired, rel=1e-6, abs=1e-6 * abs(high - low))
        else:
            assert current == (0.0 if abs(low - desired) <= abs(high - desired) else I_MAX)
    assert 20 < bracketed < 280  # both branches were exercised (coverage, not physics)


def test_clipped_optimal_with_zero_desired_force_is_passive_off(paper_a):
    """No state weight: f_c = 0, the command stays 0 A and the run is passive-off's (to the
    integrator's tolerance: the controller's samples are extra breakpoints)."""
    road = ISO8608Road(seed=2)
    law = ControlLaw("clipped_optimal", lqr_displacement=math.inf, lqr_velocity=math.inf)
    controlled = simulate(paper_a, road, duration=1.0, control=law)
    passive = simulate(paper_a, road, 0.0, duration=1.0)
    assert not np.any(controlled.data["damper_current"].values)
    z_c, z_p = controlled.data["z_p"].values, passive.data["z_p"].values
    assert np.abs(z_c - z_p).max() <= 1e-4 * np.abs(z_p).max()


@pytest.mark.parametrize("law", ["clipped_optimal", "force_tracking"])
def test_the_desired_force_laws_switch_on_a_rough_road(paper_a, law):
    """Behaviour, not a physics value: within [0, I_max], off at times and above half I_max
    at others."""
    damper = paper_a.with_damper_force_scale(0.1)
    result = simulate(damper, ISO8608Road(seed=2), duration=1.0, control=ControlLaw(law))
    current = result.data["damper_current"].values
    assert np.all((current >= 0.0) & (current <= I_MAX))
    assert current.max() > 0.5 * I_MAX and current.min() == 0.0
