"""Benchmark: a Monte Carlo that gives each item's 1-200 Hz band Grms per axis against the
metrics-only Monte Carlo (peaks and broadband RMS), on the same seeds, one core.

``n`` ten-second ISO 8608 roads (k = 7, 12 m/s, seeds 0..n-1, layout A: three items, 1 A,
1 kHz output). The baseline is :func:`cargoride.studies.monte_carlo.road_seed_monte_carlo`
(one metrics-only batch); the band Grms comes from
:func:`cargoride.studies.monte_carlo.road_seed_psd_monte_carlo` (metrics-only batches of 16
seeds that keep the generalised accelerations, each seed's cross-spectral matrix of the
pallet's heave, pitch and roll, each item's PSD and Grms per axis as quadratic forms). The two
alternate, best of ``repeats`` each in wall and in CPU time, with every thread of the process
pinned to one CPU. The issue's floor: the band-Grms Monte Carlo within 1.5x of the
metrics-only one.

Run: ``.venv/bin/python benchmarks/bench_band_grms.py [n_cases] [repeats]``
"""

from __future__ import annotations

import sys

import numpy as np
from _common import CURRENT, DURATION, alternate_on_one_core, print_rates

from cargoride.item_metrics import CargoOptions
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road
from cargoride.studies.monte_carlo import road_seed_monte_carlo, road_seed_psd_monte_carlo


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    config = paper_configuration("A", geometry="layout")
    road = ISO8608Road(k=7.0, speed=12.0)
    seeds = range(n)
    options = CargoOptions()

    def metrics_only():  # type: ignore[no-untyped-def]
        return road_seed_monte_carlo(
            config, road, seeds, CURRENT, duration=DURATION, workers=1
        ).statistics

    def band_grms():  # type: ignore[no-untyped-def]
        return road_seed_psd_monte_carlo(
            config, road, seeds, CURRENT, duration=DURATION, options=options, workers=1
        )

    road_seed_monte_carlo(config, road, range(2), CURRENT, duration=1.0, workers=1)  # compile
    road_seed_psd_monte_carlo(config, road, range(2), CURRENT, duration=4.0, workers=1)
    variants = {"metrics only (peak, RMS g)": metrics_only, "band Grms per item": band_grms}
    best, outputs, best_cpu = alternate_on_one_core(variants, repeats)
    print(f"{n} ISO k=7 cases, {DURATION:g} s at 1 kHz, layout A (3 items), 1 core")
    print_rates(best, n, repeats)
    ratio = best["band Grms per item"] / best["metrics only (peak, RMS g)"]
    print(f"time ratio band Grms / metrics only: {ratio:.3f} (floor 1.5)")
    cpu_ratio = best_cpu["band Grms per item"] / best_cpu["metrics only (peak, RMS g)"]
    print(f"CPU-time ratio (best of {repeats} each, less moved by the load): {cpu_ratio:.3f}")
    grms = outputs["band Grms per item"]["grms"].sel(statistic="mean").values
    rms = outputs["metrics only (peak, RMS g)"]["rms_g_z"].sel(statistic="mean").values
    print(f"mean Grms 1-200 Hz, z, per item: {np.round(grms[:, 2], 4).tolist()} g")
    print(f"mean broadband RMS, z, per item: {np.round(rms, 4).tolist()} g")


if __name__ == "__main__":
    main()
