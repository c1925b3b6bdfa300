"""Current laws of the identified parameters: least-squares fits and a choice by AICc."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

from cargoride.damper.identify.options import LawChoice
from cargoride.damper.spencer import LAW_KINDS, CurrentLaw
from cargoride.errors import UnknownNameError


def fit_law(currents: np.ndarray, values: np.ndarray, kind: str, degree: int = 1) -> CurrentLaw:
    """Least-squares law of ``kind`` through ``values`` at ``currents`` [A].

    ``polynomial`` of ``degree``; ``clamped``, ``max(0, polynomial of degree)``, by least
    squares from the polynomial through the values above 1 % of the largest (a threshold law
    sees its zeros only as a bound); or ``exponential`` ``c0 + c1 (1 - exp(-c2 I))`` (linear in
    ``c0, c1`` for a given rate ``c2``, which is searched over 0.05 to 20 1/A).
    """
    i = np.asarray(currents, dtype=float)
    y = np.asarray(values, dtype=float)
    if kind == "polynomial":
        degree = min(degree, i.size - 1)
        return CurrentLaw("polynomial", tuple(np.polynomial.polynomial.polyfit(i, y, degree)))
    if kind == "clamped":
        return _fit_clamped(i, y, min(degree, i.size - 1))
    if kind != "exponential":
        raise UnknownNameError("law kind", kind, LAW_KINDS)

    def linear_part(log_rate: float) -> tuple[float, np.ndarray]:
        basis = np.column_stack([np.ones_like(i), 1.0 - np.exp(-math.exp(log_rate) * i)])
        coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
        return float(np.sum((basis @ coef - y) ** 2)), coef

    grid = np.linspace(math.log(0.05), math.log(20.0), 25)
    best = grid[int(np.argmin([linear_part(g)[0] for g in grid]))]
    found = minimize_scalar(
        lambda g: linear_part(g)[0], bounds=(best - 0.3, best + 0.3), method="bounded"
    )
    coef = linear_part(float(found.x))[1]
    return CurrentLaw("exponential", (float(coef[0]), float(coef[1]), math.exp(found.x)))


def _fit_clamped(i: np.ndarray, y: np.ndarray, degree: int) -> CurrentLaw:
    """``max(0, p(I))`` nearest ``y`` in least squares (see :func:`fit_law`)."""
    above = y > 0.01 * float(np.max(np.abs(y)))
    starts = [np.polynomial.polynomial.polyfit(i, y, degree)]
    if np.count_nonzero(above) > degree:
        starts.append(np.polynomial.polynomial.polyfit(i[above], y[above], degree))
    scale = float(np.max(np.abs(y))) or 1.0

    def residual(c: np.ndarray) -> np.ndarray:
        return np.maximum(np.polynomial.polynomial.polyval(i, c), 0.0) - y

    fits = [least_squares(residual, start, x_scale=scale) for start in starts]
    best = min(fits, key=lambda fit: float(np.sum(fit.fun**2)))
    return CurrentLaw("clamped", tuple(float(c) for c in best.x))


def select_law(
    name: str,
    currents: np.ndarray,
    values: np.ndarray,
    kinds: Sequence[str] = LAW_KINDS,
    max_degree: int = 2,
    max_current: float | None = None,
) -> LawChoice:
    """The law with the smallest AICc among a constant, polynomials, an exponential and
    clamped polynomials (``kinds``).

    ``AICc = m ln(RSS / m) + 2 k + 2 k (k + 1) / (m - k - 1)`` with ``m`` currents and ``k``
    coefficients (plain AIC where ``m - k - 1 <= 0``); a law must stay >= 0 (> 0 for ``c0`` and
    ``c1``) over 0..``max_current``, and has at most ``m - 1`` coefficients (a law through every
    point has no residual to judge it by).
    """
    i = np.asarray(currents, dtype=float)
    y = np.asarray(values, dtype=float)
    m = i.size
    top = float(max(i.max(), max_current or 0.0))
    grid = np.linspace(0.0, top, 41)
    floor = (1e-12 * float(np.mean(np.abs(y))) + 1e-300) ** 2 * m
    candidates: list[tuple[str, CurrentLaw]] = [("constant", CurrentLaw.constant(float(y.mean())))]
    if "polynomial" in kinds:
        for degree in range(1, min(max_degree, m - 2) + 1):
            candidates.append((f"polynomial {degree}", fit_law(i, y, "polynomial", degree)))
    if "exponential" in kinds and m >= 4:
        candidates.append(("exponential", fit_law(i, y, "exponential")))
    if "clamped" in kinds:  # one that never clamps on 0..top is a polynomial, tried above
        for degree in range(1, min(max_degree, m - 2) + 1):
            law = fit_law(i, y, "clamped", degree)
            if np.any(np.polynomial.polynomial.polyval(grid, law.coefficients) < 0.0):
                candidates.append((f"clamped {degree}", law))
    scores: dict[str, float] = {}
    best: tuple[float, str, CurrentLaw] | None = None
    for label, law in candidates:
        k = len(law.coefficients)
        on_grid = law(grid)
        if np.any(on_grid < 0) or (name in ("c0", "c1") and np.any(on_grid <= 0)):
            continue
        rss = max(float(np.sum((law(i) - y) ** 2)), floor)
        score = m * math.log(rss / m) + 2 * k
        if m - k - 1 > 0:
            score += 2 * k * (k + 1) / (m - k - 1)
        scores[label] = score
        if best is None or score < best[0]:
            best = (score, label, law)
    assert best is not None  # the constant is always admissible
    return LawChoice(name, best[2], scores)
