"""The design search engine against closed-form optima.

Quarter car on a white road velocity (Hrovat 1997, "Survey of advanced suspension developments
and related optimal control applications", Automatica 33; Crolla & Yu's restatement): the RMS
body acceleration is least at c_A = k_s sqrt((m_s + m_u) / k_t), the RMS tyre deflection at
c_RH = sqrt([k_s^2 (m_s + m_u)^3 - 2 k_s k_t m_s m_u (m_s + m_u) + k_t^2 m_s^2 m_u]
/ (k_t (m_s + m_u)^2)), and the Pareto set of the two over c is exactly [c_A, c_RH]. The car is
the quarter car of the Semi-Active-MR-Damper-Control benchmark (waqasmbaig, MIT): m_s = 320 kg,
m_u = 40 kg, k_s = 22 000 N/m, k_t = 190 000 N/m, for which c_A = 957.63 and
c_RH = 2314.64 N s/m. 1-DOF isolator under white base acceleration (Miles 1954; Crandall &
Mark 1963): RMS absolute acceleration^2 = (pi/2) fn W0 (Q + 1/Q), least at Q = 1, zeta = 0.5.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargoride.design import (
    Choice,
    Constraint,
    Continuous,
    DesignSpace,
    Integer,
    Objective,
    optimise,
)
from cargoride.design.linear import isolator_rms, quarter_car_rms
from cargoride.errors import InputError

MS, MU, KS, KT = 320.0, 40.0, 22_000.0, 190_000.0
C_A = KS * math.sqrt((MS + MU) / KT)
C_RH = math.sqrt(
    (KS**2 * (MS + MU) ** 3 - 2 * KS * KT * MS * MU * (MS + MU) + KT**2 * MS**2 * MU)
    / (KT * (MS + MU) ** 2)
)


def named(names, values):
    return dict(zip(names, values, strict=True))


def quarter_car(designs):
    return [named(("acc", "tyre"), quarter_car_rms(d["c"], MS, MU, KS, KT)) for d in designs]


def isolator(designs):
    return [named(("acc", "rel"), isolator_rms(d["zeta"], d.get("fn", 2.0))) for d in designs]


ACC = Objective("acc", lambda e: e["acc"])
TYRE = Objective("tyre", lambda e: e["tyre"])


def test_published_optima_of_the_benchmark_car():
    assert C_A == pytest.approx(957.63, abs=0.01)
    assert C_RH == pytest.approx(2314.64, abs=0.01)


def test_evaluator_matches_miles_closed_form():
    fn, w0 = 3.0, 0.04
    for zeta in (0.05, 0.5, 1.5):
        q = 1 / (2 * zeta)
        acc, rel = isolator_rms(zeta, fn, w0)
        assert acc**2 == pytest.approx(math.pi / 2 * fn * w0 * (q + 1 / q), rel=1e-9)
        assert rel**2 == pytest.approx(w0 * q / (4 * (2 * math.pi * fn) ** 3), rel=1e-9)


@pytest.mark.parametrize("method", ["ga", "de"])
def test_single_objective_finds_zeta_one_half(method):
    # Miles' Q + 1/Q is least at Q = 1, zeta = 0.5 (module docstring); 1 %: the search's
    # convergence in 40 generations of 20 (a margin, far below the optimum's neighbours' spread)
    space = DesignSpace((Continuous("zeta", 0.02, 3.0), Continuous("fn", 1.0, 1.0001)))
    result = optimise(space, isolator, [ACC], generations=40, population=20, seed=3, method=method)
    (best,) = result.designs()
    assert best["zeta"] == pytest.approx(0.5, rel=0.01)


def test_comfort_and_road_holding_optima():
    # Hrovat 1997's c_A and c_RH (module docstring); 1 %: the search's convergence
    space = DesignSpace((Continuous("c", 100.0, 6000.0),))
    for objective, target in ((ACC, C_A), (TYRE, C_RH)):
        result = optimise(space, quarter_car, [objective], generations=30, population=20, seed=1)
        assert result.designs()[0]["c"] == pytest.approx(target, rel=0.01)


def test_pareto_set_is_the_interval_between_the_optima():
    # Hrovat 1997: the Pareto set over c is exactly [c_A, c_RH]; 1 %: the search's convergence
    space = DesignSpace((Continuous("c", 100.0, 6000.0),))
    result = optimise(space, quarter_car, [ACC, TYRE], generations=40, population=24, seed=2)
    c = np.array([d["c"] for d in result.designs()])
    assert len(c) >= 10
    assert c.min() == pytest.approx(C_A, rel=0.01)
    assert c.max() == pytest.approx(C_RH, rel=0.01)
    assert np.all((c > C_A * 0.99) & (c < C_RH * 1.01))
    # the front is sorted by acceleration and trades it against tyre deflection
    F = result.F[result.front]
    assert np.all(np.diff(F[:, 0]) >= 0) and np.all(np.diff(F[:, 1]) <= 0)


def test_constraint_is_kept():
    """Relative displacement limited below the zeta = 0.5 value: the optimum sits on the limit,
    where rel^2 = W0 Q / (4 wn^3) (Crandall & Mark 1963) gives Q = 4 wn^3 limit^2 / W0."""
    fn, w0 = 2.0, 1.0
    limit = 0.8 * isolator_rms(0.5, fn, w0)[1]
    q = 4 * (2 * math.pi * fn) ** 3 * limit**2 / w0
    space = DesignSpace((Continuous("zeta", 0.02, 3.0),))
    result = optimise(
        space,
        lambda ds: [named(("acc", "rel"), isolator_rms(d["zeta"], fn, w0)) for d in ds],
        [ACC],
        [Constraint("rel", lambda e: e["rel"], limit)],
        generations=40,
        population=20,
        seed=5,
    )
    # zeta = 1 / (2 Q) on the limit; 1 %: the search's convergence
    assert result.designs()[0]["zeta"] == pytest.approx(1 / (2 * q), rel=0.01)
    assert result.G[result.front[0], 0] <= 0.0


def test_same_seed_same_front_other_seed_other_run():
    """Consistency (reproducibility), not a physics value."""
    space = DesignSpace((Continuous("c", 100.0, 6000.0),))
    runs = [
        optimise(space, quarter_car, [ACC, TYRE], generations=5, population=12, seed=s)
        for s in (7, 7, 8)
    ]
    assert np.array_equal(runs[0].X, runs[1].X) and np.array_equal(runs[0].front, runs[1].front)
    assert not np.array_equal(runs[0].X, runs[2].X)


def test_resumed_run_equals_uninterrupted(tmp_path):
    space = DesignSpace((Continuous("c", 100.0, 6000.0), Integer("n", 1, 4), Choice("k", (1, 2))))

    def evaluate(designs):
        return quarter_car([{"c": d["c"] * d["k"] / d["n"]} for d in designs])

    def run(evaluator, seed=4, **options):
        return optimise(
            space, evaluator, [ACC, TYRE], generations=6, population=10, seed=seed, **options
        )

    whole = run(evaluate)
    calls = []

    def interrupted(designs):
        calls.append(1)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return evaluate(designs)

    path = tmp_path / "checkpoint.npz"
    with pytest.raises(KeyboardInterrupt):
        run(interrupted, checkpoint=path)
    resumed = run(evaluate, checkpoint=path, resume=True)
    for name in ("X", "F", "G", "generation", "front"):
        assert np.array_equal(getattr(whole, name), getattr(resumed, name)), name
    with pytest.raises(InputError, match="same search"):
        run(evaluate, seed=5, checkpoint=path, resume=True)


def test_space_decodes_integers_and_choices():
    space = DesignSpace((Integer("n", 1, 3), Choice("mount", ("a", "b"))))
    low, high = space.bounds()
    assert space.decode(low) == {"n": 1, "mount": "a"}
    assert space.decode(high) == {"n": 3, "mount": "b"}
    assert space.decode([2.4, 0.99]) == {"n": 2, "mount": "a"}
    with pytest.raises(InputError, match="low < high"):
        Continuous("x", 1.0, 1.0)
    with pytest.raises(InputError, match="unique"):
        DesignSpace((Integer("n", 1, 3), Integer("n", 1, 3)))


def test_checkpoint_the_replay_does_not_reproduce_is_refused(tmp_path):
    space = DesignSpace((Continuous("c", 100.0, 6000.0),))
    path = tmp_path / "checkpoint.npz"
    optimise(space, quarter_car, [ACC, TYRE], generations=2, population=6, seed=1, checkpoint=path)
    with np.load(path, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    arrays["X1"] = arrays["X1"] + 1.0  # designs the seeded search never asks for
    np.savez(path, **arrays)
    with pytest.raises(InputError, match="generation 2 asks for other designs"):
        optimise(
            space,
            quarter_car,
            [ACC, TYRE],
            generations=3,
            population=6,
            seed=1,
            checkpoint=path,
            resume=True,
        )
    path.write_bytes(b"not a checkpoint")
    with pytest.raises(InputError, match="readable design checkpoint"):
        optimise(
            space,
            quarter_car,
            [ACC, TYRE],
            generations=3,
            population=6,
            seed=1,
            checkpoint=path,
            resume=True,
        )
