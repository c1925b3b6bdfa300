"""The DP5(4) integrator against closed forms: its coefficients' order conditions, and the free
vibration of the linear truck (dashpots for dampers), ``x(t) = expm(A t) x0``.

Order conditions: Butcher's rooted-tree conditions ``b . Phi(t) = 1 / gamma(t)`` (Hairer,
Norsett, Wanner, *Solving ODEs I*, §II.2, Theorem 2.13): order 5 for the solution weights,
order 4 for the embedded ones and for the continuous extension ``b(theta)`` of the dense output
at every theta (Shampine 1986; Dormand and Prince 1980). Dense output samples between steps are
checked against the exact solution at the accuracy the interpolant's order implies.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from cargoride.control import ControlLaw
from cargoride.presets.paper import paper_configuration
from cargoride.road import BumpRoad, FourPostRig
from cargoride.simulation import simulate
from cargoride.solver import dopri5 as dp
from cargoride.solver.dopri5 import integrate, integrate_metrics, solver_settings
from cargoride.solver.kernel import accumulate_metrics, outputs
from cargoride.solver.metrics_layout import new_metrics
from cargoride.solver.system import default_atol, pack_system
from cargoride.vehicle import build_model
from tests.conftest import dashpot

DAMPER_DAMPING = 2000.0  # [N s/m]


@functools.cache
def trees(order: int) -> frozenset:
    """Rooted trees of ``order`` nodes, each as the sorted tuple of its subtrees."""
    if order == 1:
        return frozenset({()})
    return frozenset(tuple(sorted(forest)) for forest in _forests(order - 1))


def _forests(nodes: int):
    if nodes == 0:
        yield ()
        return
    for first in range(1, nodes + 1):
        for tree in trees(first):
            for rest in _forests(nodes - first):
                yield (tree, *rest)


def _size(tree) -> int:
    return 1 + sum(_size(t) for t in tree)


def _density(tree) -> int:
    return _size(tree) * math.prod(_density(t) for t in tree)


def _stage_weights(tree, a: np.ndarray) -> np.ndarray:
    """Phi_i(tree) = prod over subtrees of (A Phi(subtree))_i."""
    out = np.ones(a.shape[0])
    for sub in tree:
        out = out * (a @ _stage_weights(sub, a))
    return out


def _tableau() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, c, b, b_hat) of the seven stages, the seventh the first-same-as-last one."""
    a = np.zeros((7, 7))
    a[1, 0] = dp.A21
    a[2, :2] = dp.A31, dp.A32
    a[3, :3] = dp.A41, dp.A42, dp.A43
    a[4, :4] = dp.A51, dp.A52, dp.A53, dp.A54
    a[5, :5] = dp.A61, dp.A62, dp.A63, dp.A64, dp.A65
    b = np.array([dp.B1, 0.0, dp.B3, dp.B4, dp.B5, dp.B6, 0.0])
    a[6] = b
    c = np.array([0.0, dp.C2, dp.C3, dp.C4, dp.C5, 1.0, 1.0])
    error = np.array([dp.E1, 0.0, dp.E3, dp.E4, dp.E5, dp.E6, dp.E7])
    return a, c, b, b + error  # the error estimate is h (b_hat - b) . k


def test_stage_times_are_the_row_sums():
    """c_i = sum_j a_ij (consistency for non-autonomous problems)."""
    a, c, _, _ = _tableau()
    np.testing.assert_allclose(a.sum(axis=1), c, rtol=0, atol=1e-15)


@pytest.mark.parametrize("weights, order", [("b", 5), ("b_hat", 4)])
def test_order_conditions(weights, order):
    """All 17 rooted-tree conditions to order 5 for b, all 8 to order 4 for b_hat, and b_hat
    is not of order 5 (else the error estimate would vanish)."""
    a, _, b, b_hat = _tableau()
    w = b if weights == "b" else b_hat
    for p in range(1, order + 1):
        for tree in trees(p):
            value = w @ _stage_weights(tree, a)
            assert value == pytest.approx(1.0 / _density(tree), rel=1e-14, abs=1e-15), tree
    if weights == "b_hat":
        misses = [abs(w @ _stage_weights(t, a) - 1 / _density(t)) for t in trees(5)]
        assert max(misses) > 1e-4
    assert len(trees(4)) == 4 and len(trees(5)) == 9  # 1, 1, 2, 4, 9 trees


def _dense_weights(theta: float) -> np.ndarray:
    """b_i(theta): the dense output is x + h theta sum_c (sum_i k_i DENSE[i, c]) theta^c."""
    return theta * (dp.DENSE @ theta ** np.arange(dp.DENSE.shape[1]))


@pytest.mark.parametrize("theta", [0.1, 0.25, 0.5, 0.6, 0.8, 0.95, 1.0])
def test_dense_output_order_conditions(theta):
    """The continuous extension has order 4 at every theta:
    ``b(theta) . Phi(t) = theta^|t| / gamma(t)`` for the 8 trees of up to 4 nodes; at
    theta = 1 it is the step's own solution, b(1) = b."""
    a, _, b, _ = _tableau()
    w = _dense_weights(theta)
    for p in range(1, 5):
        for tree in trees(p):
            assert w @ _stage_weights(tree, a) == pytest.approx(
                theta**p / _density(tree), rel=1e-13, abs=1e-15
            ), tree
    if theta == 1.0:
        np.testing.assert_allclose(w, b, rtol=0, atol=1e-15)


@pytest.fixture(scope="module")
def linear_truck():
    """The paper's truck with layout A and dashpots for dampers on a level road (the bump far
    ahead): a linear system, ``q'' = -M^-1 K q - M^-1 (C + c J_d^T J_d) q'``."""
    model = build_model(paper_configuration("A", "layout", damper=dashpot(DAMPER_DAMPING)))
    road = BumpRoad(distance=1000.0).compile(model.wheelbase, 2.0)
    system = pack_system(model, road, np.zeros(4))
    minv = np.linalg.inv(model.M)
    damping = model.C + DAMPER_DAMPING * model.damper_rows.T @ model.damper_rows
    a = np.block([[np.zeros((10, 10)), np.eye(10)], [-minv @ model.K, -minv @ damping]])
    x0 = np.zeros(32)
    x0[[0, 4, 5, 6, 7, 8, 9]] = (0.01, 0.02, 0.01, -0.01, 0.03, 0.01, 0.02)
    x0[20:24] = model.damper_rows @ x0[:10]  # a dashpot's y is its stroke
    return system, a, x0


@pytest.fixture(scope="module")
def full_state_matrix():
    """The linear truck's A for all 32 states: a dashpot's y follows its stroke
    (y' = J_d v), z and the currents stay."""
    model = build_model(paper_configuration("A", "layout", damper=dashpot(DAMPER_DAMPING)))
    minv = np.linalg.inv(model.M)
    damping = model.C + DAMPER_DAMPING * model.damper_rows.T @ model.damper_rows
    a = np.zeros((32, 32))
    a[:10, 10:20] = np.eye(10)
    a[10:20, :10], a[10:20, 10:20] = -minv @ model.K, -minv @ damping
    a[20:24, 10:20] = model.damper_rows
    return a


def _exact(a: np.ndarray, x0: np.ndarray, t: np.ndarray) -> np.ndarray:
    return np.array([scipy.linalg.expm(a * ti) @ x0[:20] for ti in t])


def _relative_error(x: np.ndarray, exact: np.ndarray) -> float:
    return float(np.max(np.abs(x[:, :10] - exact[:, :10])) / np.max(np.abs(exact[:, :10])))


def _fixed_run(system, x0, h: float, thetas: np.ndarray, t_end: float = 1.0):
    steps = int(round(t_end / h))
    t_out = (np.arange(steps)[:, None] + thetas[None, :]).ravel() * h
    settings = solver_settings(t_end, 1e-6, h, h, fixed_step=True)
    x, stats, filled = integrate(system, x0, t_out, settings, default_atol(), np.zeros(0))
    assert stats[0] == dp.SUCCESS and filled == t_out.size
    return t_out, x


# The quick tests first: a mutant that slows the integration down fails one of these (-x).


def _dp5_step(a: np.ndarray, x0: np.ndarray, h: float, rtol: float, atol) -> tuple:
    """One DP5(4) step of x' = A x: the new state and its scaled error (Hairer et al. §II.4:
    the RMS over the states of ``h (b_hat - b) . k / (atol + rtol max(|x0|, |x1|))``)."""
    tableau, _, b, b_hat = _tableau()
    k = np.zeros((7, x0.size))
    for i in range(7):
        k[i] = a @ (x0 + h * tableau[i, :i] @ k[:i])
    x1 = x0 + h * b @ k
    scale = atol + rtol * np.maximum(np.abs(x0), np.abs(x1))
    return x1, float(np.sqrt(np.mean((h * (b_hat - b) @ k / scale) ** 2)))


def _first_step_error(a: np.ndarray, x0: np.ndarray, h: float, rtol: float, atol) -> float:
    return _dp5_step(a, x0, h, rtol, atol)[1]


def _step_for_error(a, x0, target, rtol, atol) -> float:
    """The first step whose scaled error is ``target`` (bisection in log h)."""
    lo, hi = 1e-6, 0.5
    for _ in range(80):
        mid = math.sqrt(lo * hi)
        if _first_step_error(a, x0, mid, rtol, atol) < target:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


def test_rejected_first_step_shrinks_by_the_error_law(linear_truck, full_state_matrix):
    """A first step whose error is 1.5 times the tolerance is rejected and retried at
    ``h max(0.2, 0.9 err^(-1/5))`` (Hairer et al. §II.4, eq. 4.13 with q = 4), which passes:
    one step allowed, the run stops at exactly that time."""
    system, _, x0 = linear_truck
    rtol, atol = 1e-8, default_atol(0.01)
    h = _step_for_error(full_state_matrix, x0, 1.5, rtol, atol)
    settings = solver_settings(1.0, rtol, 1.0, h, max_steps=1)
    _, stats, _ = integrate(system, x0, np.array([1.0]), settings, atol, np.zeros(0))
    assert stats[0] == dp.TOO_MANY_STEPS and stats[1] == 1 and stats[2] == 1
    assert stats[6] == pytest.approx(h * max(0.2, 0.9 * 1.5**-0.2), rel=1e-9)


@pytest.mark.parametrize("error", [0.3, 1e-9])
def test_accepted_step_grows_by_the_pi_law(linear_truck, full_state_matrix, error):
    """After an accepted first step of error e (the previous error taken as 1e-4), DOPRI5's PI
    controller (Hairer et al., *Solving ODEs I*, §II.4, and the DOPRI5 code: beta = 0.04,
    safety 0.9, factors within 0.2 .. 10) takes ``h / clip(e^(0.2 - 0.75 beta) / 1e-4^beta
    / 0.9, 1/10, 1/0.2)`` next: two steps allowed, the run stops at h1 + h2."""
    system, _, x0 = linear_truck
    rtol, atol = 1e-8, default_atol(0.01)
    h = _step_for_error(full_state_matrix, x0, error, rtol, atol)
    e = _first_step_error(full_state_matrix, x0, h, rtol, atol)
    settings = solver_settings(1.0, rtol, 1.0, h, max_steps=2)
    _, stats, _ = integrate(system, x0, np.array([1.0]), settings, atol, np.zeros(0))
    assert stats[0] == dp.TOO_MANY_STEPS and stats[1] == 2 and stats[2] == 0
    fac = min(max(e ** (0.2 - 0.75 * 0.04) / 1e-4**0.04 / 0.9, 0.1), 5.0)
    assert stats[6] == pytest.approx(h + h / fac, rel=1e-9)


def test_breakpoints_at_or_before_the_start_are_passed_over(linear_truck):
    """Breakpoints at t <= 0 are behind the run: it goes on to the later one and ends."""
    system, a, x0 = linear_truck
    t_out = np.array([0.0, 0.25, 0.5])
    settings = solver_settings(0.5, 1e-8, 0.05, 1e-4)
    breakpoints = np.array([-1.0, -0.5, 0.0, 0.3])
    x, stats, filled = integrate(system, x0, t_out, settings, default_atol(0.01), breakpoints)
    assert stats[0] == dp.SUCCESS and filled == 3
    assert _relative_error(x, _exact(a, x0, t_out)) < 1e-6
    assert stats[3] == 6 * (stats[1] + stats[2]) + 2  # one FSAL break, at t = 0.3


def _pi_factor(error: float, previous: float) -> float:
    """DOPRI5's step divisor: clip(e^(0.2 - 0.75 beta) / e_old^beta / 0.9, 1/10, 1/0.2)."""
    return min(max(error ** (0.2 - 0.75 * 0.04) / previous**0.04 / 0.9, 0.1), 5.0)


def test_pi_controller_remembers_the_last_error(linear_truck, full_state_matrix):
    """The third step uses the second step's error and the first one's as e_old (floored at
    1e-4): three steps allowed, the run stops at h1 + h2 + h3 (Hairer et al. §II.4)."""
    system, _, x0 = linear_truck
    rtol, atol = 1e-8, default_atol(0.01)
    h1 = _step_for_error(full_state_matrix, x0, 0.3, rtol, atol)
    x1, e1 = _dp5_step(full_state_matrix, x0, h1, rtol, atol)
    h2 = h1 / _pi_factor(e1, 1e-4)
    _, e2 = _dp5_step(full_state_matrix, x1, h2, rtol, atol)
    h3 = h2 / _pi_factor(e2, max(e1, 1e-4))
    settings = solver_settings(1.0, rtol, 1.0, h1, max_steps=3)
    _, stats, _ = integrate(system, x0, np.array([1.0]), settings, atol, np.zeros(0))
    assert stats[1] == 3 and stats[2] == 0
    assert stats[6] == pytest.approx(h1 + h2 + h3, rel=1e-9)


def test_blow_up_stops_as_non_finite_and_names_a_state(linear_truck):
    """Fixed steps of 0.5 s, about 3.5 times the explicit method's stability limit for the
    wheel hop (eigenvalue -2.7 + 20.9i 1/s: DP5's stability function exceeds 1 from
    h = 0.14 s; at 0.5 s |R(h lambda)| = 1.9e3), and no divergence limit: the state overflows,
    the run stops as non-finite and names the state of the first non-finite error."""
    system, _, x0 = linear_truck
    settings = solver_settings(200.0, 1e-6, 0.5, 0.5, fixed_step=True, divergence_limit=1e308)
    with np.errstate(all="ignore"):  # the overflow is the point (run as Python, it warns)
        _, stats, _ = integrate(
            system, x0, np.array([200.0]), settings, default_atol(), np.zeros(0)
        )
    assert stats[0] == dp.NON_FINITE
    assert 0 <= stats[7] < 32 and stats[6] < 200.0


@pytest.mark.parametrize(
    "h_first, h, t_end, steps, shortest",
    [
        (0.01, 0.03, 0.1, 4, 0.01),
        (0.03, 0.03, 0.1, 4, 0.01),
        (0.005 - 0.75e-12, 0.005 - 0.75e-12, 0.01, 3, 1.5e-12),
        (0.005 - 0.25e-12, 0.005 - 0.25e-12, 0.01, 2, 0.005 - 0.25e-12),
    ],
)
def test_fixed_steps_end_at_the_stop_and_report_their_extremes(
    linear_truck, h_first, h, t_end, steps, shortest
):
    """Fixed steps of h after a first one of min(h_first, h): the last step is cut to end at
    the stop (0.01 + 3 x 0.03 = 0.1; 3 x 0.03 + 0.01); a step that would end short of it by
    more than 1e-12 max(1, |t_stop|) s is taken as it is (a sliver of 1.5e-12 s follows), one
    that would end closer is stretched to it (no sliver). The statistics are the shortest and
    the longest step taken, wherever in the run they fall."""
    system, _, x0 = linear_truck
    settings = solver_settings(t_end, 1e-6, h, h_first, fixed_step=True)
    _, stats, _ = integrate(system, x0, np.array([t_end]), settings, default_atol(), np.zeros(0))
    assert stats[0] == dp.SUCCESS and stats[1] == steps and stats[6] == t_end
    assert stats[7] == -1  # a run that succeeds blames no state
    assert stats[4] == pytest.approx(shortest, rel=1e-3, abs=1e-17)
    assert stats[5] == pytest.approx(max(h, shortest), rel=1e-12)


@pytest.mark.parametrize("case", ["one", "two", "after_one_at_the_limit"])
def test_divergence_stops_the_run_and_names_the_state_beyond_the_limit(linear_truck, case):
    """A wheel displaced by 50 mm against a divergence limit of 40 mm: the run stops after its
    first step as diverged and names that state (index 2, the rear-left wheel's heave), the
    only one beyond the limit (``solver_settings``: a state beyond the limit stops the run).
    A state exactly at the limit before it is not named: a dashpot's Bouc-Wen z has no rate,
    and z of the front-left damper (state 24) at 40 mm, that of the front-right (25) at 50 mm,
    name state 25."""
    system, _, _ = linear_truck
    x0 = np.zeros(32)
    named = 2
    if case == "after_one_at_the_limit":
        x0[24], x0[25] = 0.04, 0.05
        named = 25
    else:
        x0[2] = 0.05
        x0[3] = 0.06 * (case == "two")  # two beyond the limit: the first is named
    settings = solver_settings(1.0, 1e-6, 0.01, 1e-4, divergence_limit=0.04)
    _, stats, _ = integrate(system, x0, np.array([1.0]), settings, default_atol(), np.zeros(0))
    assert stats[0] == dp.DIVERGED and stats[1] == 1 and stats[7] == named
    assert stats[6] == pytest.approx(1e-4, rel=1e-12)
    # A state exactly at the limit is not beyond it: a dashpot's Bouc-Wen z (state 24) has no
    # rate and stays at 0.04; one step allowed, the run ends on its step budget.
    x0[:] = 0.0
    x0[24] = 0.04
    settings = solver_settings(1.0, 1e-6, 0.01, 1e-4, divergence_limit=0.04, max_steps=1)
    _, stats, _ = integrate(system, x0, np.array([1.0]), settings, default_atol(), np.zeros(0))
    assert stats[0] == dp.TOO_MANY_STEPS and stats[1] == 1


def test_dense_output_between_steps_converges_at_fifth_order(linear_truck):
    """Samples at theta = 0.2, 0.5, 0.8 of fixed steps: an order-4 interpolant's error is
    O(h^5) per step and does not accumulate, the step solution's global error O(h^5): the
    observed order between steps is 5 (4.5 .. 5.6), the error there at most that at the
    steps' ends times 3 (the interpolant adds no error of a lower order)."""
    system, a, x0 = linear_truck
    between = np.array([0.2, 0.5, 0.8])
    errors = []
    for h in (0.04, 0.02, 0.01):
        t, x = _fixed_run(system, x0, h, between)
        errors.append(_relative_error(x, _exact(a, x0, t)))
        t_end, x_end = _fixed_run(system, x0, h, np.array([1.0]))
        at_steps = _relative_error(x_end, _exact(a, x0, t_end))
        assert errors[-1] <= 3.0 * at_steps, (h, errors[-1], at_steps)
    order = np.polyfit(np.log([0.04, 0.02, 0.01]), np.log(errors), 1)[0]
    assert 4.5 < order < 5.6, (order, errors)
    assert errors[-1] < 1e-7


def test_adaptive_run_matches_free_vibration(linear_truck):
    """Error control (steps up to 0.1 s, so that the tolerance sets them): samples at 1 kHz,
    nearly all between steps, within rtol of the exact free vibration relative to its
    amplitude, and the error proportional to rtol (an error-per-step controller, Hairer et al.
    §II.4): 100 times tighter, at least 20 times smaller."""
    system, a, x0 = linear_truck
    t_out = np.arange(0.0, 1.0005, 0.001)
    exact = _exact(a, x0, t_out)
    errors = []
    for rtol in (1e-4, 1e-6, 1e-8):
        settings = solver_settings(1.0, rtol, 0.1)
        atol = default_atol(rtol / 1e-6)
        x, stats, filled = integrate(system, x0, t_out, settings, atol, np.zeros(0))
        assert stats[0] == dp.SUCCESS and filled == t_out.size
        errors.append(_relative_error(x, exact))
        assert errors[-1] < rtol
    assert errors[0] > 20 * errors[1] > 400 * errors[2]


def test_step_count_close_to_scipy_rk45(linear_truck):
    """scipy's RK45 is the same Dormand-Prince pair with the same error norm (an I controller
    where DOPRI5 has a PI one, Hairer et al. §IV.2): at the same tolerances the accepted steps
    agree within 25 % and few steps are rejected."""
    system, a, x0 = linear_truck
    rtol, h_max = 1e-7, 5e-3
    atol = default_atol(0.1)
    settings = solver_settings(1.0, rtol, h_max, 1e-4)
    _, stats, _ = integrate(system, x0, np.array([1.0]), settings, atol, np.zeros(0))
    reference = scipy.integrate.solve_ivp(
        lambda t, y: a @ y,
        (0.0, 1.0),
        x0[:20],
        "RK45",
        rtol=rtol,
        atol=atol[:20],
        max_step=h_max,
        first_step=1e-4,
    )
    accepted = reference.t.size - 1
    assert abs(stats[1] - accepted) <= 0.25 * accepted, (stats[1], accepted)
    assert stats[2] <= 0.1 * stats[1]
    assert stats[3] == 6 * (stats[1] + stats[2]) + 1  # FSAL: six new stages a step


def test_run_stops_at_every_breakpoint(linear_truck):
    """A step never crosses a breakpoint: with breakpoints every 0.0731 s and a long maximum
    step the solution still matches the exact one, and the shortest step is no longer than
    the spacing that is left at the end."""
    system, a, x0 = linear_truck
    breakpoints = np.arange(0.0731, 1.0, 0.0731)
    t_out = np.array([0.5, 1.0])
    settings = solver_settings(1.0, 1e-8, 0.05, 1e-4)
    x, stats, _ = integrate(system, x0, t_out, settings, default_atol(0.01), breakpoints)
    assert _relative_error(x, _exact(a, x0, t_out)) < 1e-6
    assert stats[3] == 6 * (stats[1] + stats[2]) + 1 + breakpoints.size  # no FSAL over a kink
    assert stats[1] >= 1.0 / 0.05 + breakpoints.size


def test_metrics_run_reduces_the_history(linear_truck):
    """Consistency check: integrate_metrics takes the same steps as integrate: its peaks and
    sums of squares are those of the full history, reduced here with numpy, at any block
    size (the history itself is checked against expm(A t) x0 above)."""
    system, a, x0 = linear_truck
    t_out = np.arange(0.0, 1.0005, 0.01)
    settings = solver_settings(1.0, 1e-6, 5e-3)
    x, _, _ = integrate(system, x0, t_out, settings, default_atol(), np.zeros(0))
    n = t_out.size
    acc, force = np.empty((n, 10)), np.empty((n, 4))
    stroke, velocity, h, hd = (np.empty((n, 4)) for _ in range(4))
    outputs(t_out, x, system, acc, force, stroke, velocity, h, hd)
    rows = np.zeros((1, 10))
    rows[0, 7:10] = (1.0, 0.3, -0.2)  # an item 0.3 m behind, 0.2 m right of the centre of mass
    item = acc @ rows[0]
    for block in (1, 7, 1000):  # 1: the block is full after the sample at t = 0
        metrics = new_metrics(1, 1)[0]
        stats, filled = integrate_metrics(
            system, x0, t_out, settings, default_atol(), np.zeros(0), rows, 1, metrics, block
        )
        assert filled == n
        for c, name in enumerate((7, 8, 9)):
            assert metrics[2 * c] == np.max(np.abs(x[:, name]))
            assert metrics[2 * c + 1] == pytest.approx(np.sum(x[:, name] ** 2), rel=1e-12)
        assert metrics[6] == np.max(np.abs(stroke))
        assert metrics[7] == pytest.approx(np.max(np.abs(force)), rel=1e-12)
        np.testing.assert_array_equal(metrics[8:12], np.max(np.abs(stroke), axis=0))
        np.testing.assert_allclose(metrics[12:16], np.max(x[:, :4] - h, axis=0), rtol=1e-12)
        np.testing.assert_allclose(metrics[20:24], np.sum(x[:, 28:32] ** 2, axis=0), rtol=1e-12)
        assert metrics[24] == pytest.approx(np.max(np.abs(item)), rel=1e-12)
        assert metrics[25] == pytest.approx(np.sum(item**2), rel=1e-12)
    again = new_metrics(1, 1)[0]
    accumulate_metrics(t_out, x, n, 0, system, rows, 1, again)
    np.testing.assert_array_equal(again, metrics)
    # kept generalised accelerations, in two blocks: outputs()' acc (the same right-hand side)
    kept, half = np.full((n, 10), np.nan), n // 2
    for first, last in ((0, half), (half, n)):
        block_metrics = new_metrics(1, 1)[0]
        accumulate_metrics(t_out[first:last], x[first:last], last - first, first, system, rows,
                           1, block_metrics, kept)  # fmt: skip
    np.testing.assert_array_equal(kept, acc)


def _four_post_truck(frequency: float, t_out: np.ndarray, amplitude: float = 0.01):
    """The linear truck on a four-post input h = R sin(w t) from rest: the packed system and
    the exact ``x = expm(A t) (x0 - x_p(0)) + x_p(t)`` at ``t_out``, x_p = Im(X e^{iwt}) the
    steady state with ``(iw - A) X = [0; M^-1 (B_k + iw B_c) 1 R]`` (closed form of a linear
    system)."""
    model = build_model(paper_configuration("A", "layout", damper=dashpot(DAMPER_DAMPING)))
    road = FourPostRig(amplitude, frequency).compile(model.wheelbase, float(t_out[-1]))
    system = pack_system(model, road, np.zeros(4))
    minv = np.linalg.inv(model.M)
    damping = model.C + DAMPER_DAMPING * model.damper_rows.T @ model.damper_rows
    a = np.block([[np.zeros((10, 10)), np.eye(10)], [-minv @ model.K, -minv @ damping]])
    w = 2 * np.pi * frequency
    forcing = np.concatenate([np.zeros(10), minv @ (model.B_k + 1j * w * model.B_c) @ np.ones(4)])
    steady = np.linalg.solve(1j * w * np.eye(20) - a, forcing * amplitude)
    exact = [
        scipy.linalg.expm(a * t) @ -steady.imag + (steady * np.exp(1j * w * t)).imag for t in t_out
    ]
    return system, np.array(exact)


def test_forced_vibration_with_time_dependent_input():
    """A four-post input h = R sin(w t) (2 Hz, 10 mm) makes the stage times count: the run
    matches the closed form of the linear system (:func:`_four_post_truck`)."""
    t_out = np.linspace(0.0, 1.0, 201)
    system, exact = _four_post_truck(2.0, t_out)
    settings = solver_settings(1.0, 1e-9, 0.1)
    x, stats, _ = integrate(system, np.zeros(32), t_out, settings, default_atol(1e-3), np.zeros(0))
    assert stats[0] == dp.SUCCESS
    assert _relative_error(x, exact) < 1e-7


def test_a_run_stopped_before_its_first_step_keeps_its_initial_state(linear_truck):
    """Ctrl-C before the first step (the abort flag already set): the run stops as
    interrupted at t = 0 with the sample at t = 0, the initial state, and no other."""
    system, _, x0 = linear_truck
    settings = solver_settings(1.0, 1e-6, 0.01)
    abort = np.ones(1, dtype=np.int64)
    t_out = np.array([0.0, 0.5])
    x, stats, filled = integrate(system, x0, t_out, settings, default_atol(), np.zeros(0), abort)
    assert stats[0] == dp.INTERRUPTED and stats[1] == 0 and filled == 1
    assert stats[7] == -1  # no state to blame (batch.py: no fail_state)
    np.testing.assert_array_equal(x[0, : x0.size], x0)  # then the dampers' commands
    assert np.isnan(x[1]).all()


def test_the_controller_samples_its_first_command_at_the_start(paper_a):
    """A controller's first sample is at t = 0: a schedule of 1.5 A from the start, with no
    coil lag, holds every current at 1.5 A from the first step on (the output at t = 0 is the
    initial state, 0 A), not only from the second sample at 1 ms."""
    law = ControlLaw("schedule", schedule=((0.0, 1.5), (1.0, 1.5)))
    result = simulate(paper_a, BumpRoad(), duration=0.003, control=law)
    current = result.data["damper_current"].values
    assert (current[0] == 0.0).all()
    np.testing.assert_array_equal(current[1:], 1.5)


def test_samples_that_end_before_the_end_time(linear_truck):
    """Output times that end before the end time: the run still goes on to it, and its one
    sample at 0.25 s is the free vibration's there (closed form expm(A t) x0)."""
    system, a, x0 = linear_truck
    t_out = np.array([0.25])
    settings = solver_settings(0.5, 1e-8, 0.05)
    x, stats, filled = integrate(system, x0, t_out, settings, default_atol(0.01), np.zeros(0))
    assert stats[0] == dp.SUCCESS and stats[6] == 0.5 and filled == 1
    assert _relative_error(x, _exact(a, x0, t_out)) < 1e-6


def test_the_blamed_state_is_the_one_whose_tolerance_fails(linear_truck):
    """A tolerance that only state 12 (a velocity) can fail, 1e-300 where every other state has
    1e30, no relative tolerance: the step shrinks until the run stops, and the failure names
    state 12, the largest scaled error, not the last state looked at."""
    system, _, x0 = linear_truck
    atol = np.full(32, 1e30)
    atol[12] = 1e-300
    settings = solver_settings(1.0, 0.0, 0.01, 1e-3)
    with np.errstate(all="ignore"):  # the squared scaled error overflows (run as Python, it warns)
        _, stats, _ = integrate(system, x0, np.array([1.0]), settings, atol, np.zeros(0))
    assert stats[0] in (dp.NON_FINITE, dp.STEP_UNDERFLOW) and stats[7] == 12
    # The smallest step allowed is 1e-14 max(1, t_end): run to 100 s, the same failure gives up
    # below 1e-12 s; every try's error overflows, so each shrinks the step by FAC_MIN = 0.2:
    # 1e-3 s 0.2^13 = 8.2e-13 s is the first below it, after 13 rejections and no step.
    settings = solver_settings(100.0, 0.0, 0.01, 1e-3)
    with np.errstate(all="ignore"):
        _, longer, _ = integrate(system, x0, np.array([1.0]), settings, atol, np.zeros(0))
    assert longer[0] == dp.NON_FINITE and longer[1] == 0 and longer[2] == 13
    # A tolerance of zero on state 12 fails every try whatever its error (inf, or NaN for an
    # error of exactly 0). Run to 1 s from 2.5e-3 s the limit is 1e-14 s: 2.5e-3 s 0.2^16 =
    # 1.64e-14 s is above it and tried, 0.2^17 below: 17 rejections.
    atol[12] = 0.0
    settings = solver_settings(1.0, 0.0, 0.01, 2.5e-3)
    with np.errstate(all="ignore"):
        _, short, _ = integrate(system, x0, np.array([1.0]), settings, atol, np.zeros(0))
    assert short[0] == dp.NON_FINITE and short[1] == 0 and short[2] == 17 and short[7] == 12


def test_fixed_steps_of_a_forced_vibration_converge_at_fifth_order():
    """The four-post input of the forced-vibration test at 2.3 Hz, fixed steps of 12.3 and
    6.15 ms: within 3e-6 of the closed form and 20 times closer at half the step (order 5:
    32 times). The stages see the input at their own times t + c_i h; the second stage enters
    the step only at O(h^4) (b A^3 e_2 = -1/72 for DP5), which an adaptive run at a tight
    tolerance does not show."""
    t_out = np.linspace(0.0, 0.5, 11)
    system, exact = _four_post_truck(2.3, t_out)
    errors = []
    for h in (0.0123, 0.00615):
        settings = solver_settings(0.5, 1e-6, h, h, fixed_step=True)
        x, _, _ = integrate(system, np.zeros(32), t_out, settings, default_atol(), np.zeros(0))
        errors.append(_relative_error(x, exact))
    assert errors[0] < 3e-6 and errors[0] > 20 * errors[1], errors
