"""Sobol screening against the Ishigami function's closed-form indices (Ishigami & Homma 1990;
Sobol' & Levitan 1999): f = sin x1 + a sin^2 x2 + b x3^4 sin x1 on [-pi, pi]^3 with a = 7,
b = 0.1 has S1 = (0.3139, 0.4424, 0) and ST = (0.5576, 0.4424, 0.2437)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargoride.design import Continuous, DesignSpace, Objective
from cargoride.design.screening import sobol_screening
from cargoride.errors import InputError

A, B = 7.0, 0.1


def closed_form():
    v1 = 0.5 * (1 + B * math.pi**4 / 5) ** 2
    v2 = A**2 / 8
    v13 = B**2 * math.pi**8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return np.array([v1, v2, 0.0]) / v, np.array([v1 + v13, v2, v13]) / v


def ishigami(designs):
    return [
        math.sin(d["x1"]) + A * math.sin(d["x2"]) ** 2 + B * d["x3"] ** 4 * math.sin(d["x1"])
        for d in designs
    ]


def test_ishigami_indices():
    s1, st = closed_form()
    assert s1 == pytest.approx([0.3139, 0.4424, 0.0], abs=1e-4)
    assert st == pytest.approx([0.5576, 0.4424, 0.2437], abs=1e-4)
    space = DesignSpace(tuple(Continuous(f"x{i}", -math.pi, math.pi) for i in (1, 2, 3)))
    calls = []

    def evaluate(designs):
        calls.append(len(designs))
        return ishigami(designs)

    table = sobol_screening(space, evaluate, [Objective("f", lambda e: e)], samples=4096)
    assert calls == [4096 * 5]  # one call: N (D + 2) designs
    # 0.03: the sampling error of Saltelli's estimators at N = 4096 (a few 1 / sqrt(N) = 0.016)
    np.testing.assert_allclose(table.loc["f"]["S1"].to_numpy(), s1, atol=0.03)
    np.testing.assert_allclose(table.loc["f"]["ST"].to_numpy(), st, atol=0.03)


def test_samples_must_be_a_power_of_two():
    space = DesignSpace((Continuous("x", 0.0, 1.0),))
    with pytest.raises(InputError, match="power of 2"):
        sobol_screening(space, lambda ds: [0.0] * len(ds), [Objective("f", lambda e: e)], 100)
