"""Parameter vectors of the fit: the searched coordinates <-> Spencer parameters."""

from __future__ import annotations

import numpy as np

from cargoride.damper.identify.options import FitOptions
from cargoride.damper.spencer import (
    CURRENT_PARAMETERS,
    HEADER,
    LAW_ROW,
    CurrentLaw,
    SpencerDamper,
)


def shape_to_natural(A: float, n: float, k0: float, yield_disp: float, ratio: float):
    z_max = A * yield_disp
    total = A / z_max**n
    return z_max, k0, total * (1.0 + ratio) / 2.0, total * (1.0 - ratio) / 2.0


def local_natural(theta: np.ndarray, A: float, n: float) -> dict[str, float]:
    """Per-current vector ``[ln fy, ln c0, ln c1, ln k0, ln z_max/A, ratio]`` -> parameters."""
    fy, c0, c1, k0, yd = np.exp(theta[:5])
    z_max, k0, gamma, beta = shape_to_natural(A, n, k0, yd, float(theta[5]))
    return {"alpha": fy / z_max, "c0": c0, "c1": c1, "k0": k0, "gamma": gamma, "beta": beta}


def pack_constants(template: np.ndarray, values: dict[str, float]) -> np.ndarray:
    p = template.copy()
    for i, name in enumerate(CURRENT_PARAMETERS):
        if name in values:
            base = HEADER + i * LAW_ROW
            p[base : base + LAW_ROW] = 0.0
            p[base + 1] = values[name]
    return p


def template_damper(options: FitOptions, max_input: float) -> SpencerDamper:
    return SpencerDamper(
        alpha=CurrentLaw.constant(1.0),
        c0=CurrentLaw.constant(1.0),
        c1=CurrentLaw.constant(1.0),
        A=CurrentLaw.constant(options.A),
        n=options.n,
        max_input=max_input,
    )
