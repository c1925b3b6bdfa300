"""Benchmark: what the coil power slots cost the compiled metrics pass, in this process.

The case is the paper's ISO 8608 road (k = 7, 12 m/s, layout A: three items, 1 A, 10 s at
1 kHz). Timed, best of several runs each: the case's integration (the compiled integrator,
as ``bench_single.py`` times it), the compiled metrics pass
(:func:`cargoride.solver.kernel.accumulate_metrics`) over its 10 001 recorded samples with the
items' x, y, z rows, and the coil power's share of that pass on its own: the sum of ``u^2`` of
the four dampers over the same samples, a compiled loop like the pass'. The floor: the added
sums cost a few per cent of the pass, and the pass a few per cent of the integration.

Run: ``.venv/bin/python benchmarks/bench_coil_power.py``
"""

from __future__ import annotations

import os

import numpy as np
from _common import best_time, machine, problem, run_cargoride
from numba import njit

from cargoride.cargo.kinematics import axis_rows
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.solver.kernel import U0, accumulate_metrics
from cargoride.solver.metrics_layout import M_CURRENT_SQUARES, new_metrics
from cargoride.vehicle.assembly import build_model


@njit(cache=True, error_model="numpy")
def coil_squares(x_block, n, metrics):  # type: ignore[no-untyped-def]
    """The coil power's additions of the metrics pass alone: each damper's sum of ``u^2``."""
    for s in range(n):
        x = x_block[s]
        for k in range(4):
            metrics[M_CURRENT_SQUARES + k] += x[U0 + k] * x[U0 + k]


def main() -> None:
    model = build_model(paper_configuration("A", geometry="layout"))
    packed = problem("ISO k=7 12 m/s", ISO8608Road(k=7.0, speed=12.0, seed=0), model=model)
    x = run_cargoride(packed)
    rows = axis_rows(model).reshape(-1, 10)
    n = packed.t_out.size

    def metrics_pass():  # type: ignore[no-untyped-def]
        metrics = new_metrics(1, len(model.items))[0]
        accumulate_metrics(packed.t_out, x, n, 0, packed.system, rows, rows.shape[0], metrics)
        return metrics

    def added():  # type: ignore[no-untyped-def]
        metrics = new_metrics(1, len(model.items))[0]
        coil_squares(x, n, metrics)
        return metrics

    metrics_pass(), added()  # compile
    coil = slice(M_CURRENT_SQUARES, M_CURRENT_SQUARES + 4)
    np.testing.assert_array_equal(metrics_pass()[coil], added()[coil])
    t_case, _ = best_time(lambda: run_cargoride(packed), 10)
    t_pass, _ = best_time(metrics_pass, 50)
    t_added, _ = best_time(added, 200)
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.1f}")
    print(f"{n} samples, layout A ({len(model.items)} items, x, y, z rows)")
    print(f"integration:            {1e3 * t_case:8.2f} ms")
    print(f"metrics pass:           {1e3 * t_pass:8.3f} ms ({t_pass / t_case:.3%} of it)")
    print(f"coil sums of u^2 alone: {1e3 * t_added:8.3f} ms ({t_added / t_pass:.2%} of the pass)")


if __name__ == "__main__":
    main()
