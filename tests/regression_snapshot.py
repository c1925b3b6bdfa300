"""The regression snapshot: SHA-256 of every numeric array and every metric value of a few
paper-study cases, single runs (:func:`cargoride.simulation.simulate`), batches
(:func:`cargoride.batch.simulate_batch`: every channel, a channel list, metrics only) and a
small study, so that a refactoring can prove its results bit-identical to those before it.

``python tests/regression_snapshot.py`` writes ``tests/data/regression_snapshot_results.json``;
``tests/test_regression_snapshot.py`` recomputes and compares. Names that a change renamed map
to the names the snapshot was written with in :data:`RENAMED`.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from cargoride.batch import simulate_batch
from cargoride.metrics import flatten
from cargoride.presets.paper import paper_configuration
from cargoride.road import BumpRoad, HarmonicRoad, ISO8608Road
from cargoride.simulation import simulate
from cargoride.studies.executors import SerialExecutor
from cargoride.studies.grid import Axis, Study
from cargoride.studies.runner import run_study

SNAPSHOT = Path(__file__).parent / "data" / "regression_snapshot_results.json"
# the paper study's roads (cargoride.studies.paper.ROADS), shortened runs
ROADS = {
    "harmonic": (HarmonicRoad(height=0.10, wavelength=5.0, speed=4.0), 6.0),
    "bump": (BumpRoad(height=0.15, length=1.2, speed=1.5), 4.0),
    "random": (ISO8608Road(k=7.0, speed=12.0, seed=1), 4.0),
}
CURRENTS = (0.0, 0.5, 1.6)
LAYOUTS = ("A", "C")
RENAMED: dict[str, str] = {"cargo_item": "item"}
"""New variable or dimension name -> the name in the snapshot."""
SAMPLE_RATE = 1000.0  # of the batches (simulate_batch's default)


def array_hash(values: Any) -> str:
    """SHA-256 of the array's shape and its values as float64 bytes (C order)."""
    array = np.ascontiguousarray(np.asarray(values, dtype=np.float64))
    digest = hashlib.sha256(repr(array.shape).encode())
    digest.update(array.tobytes())
    return digest.hexdigest()


def dataset_hashes(data: xr.Dataset) -> dict[str, str]:
    """A hash of every numeric variable and coordinate, by (old) name."""
    out = {}
    for name in sorted([*data.data_vars, *data.coords], key=str):
        values = data[name].values
        if name == "lift_off_time":  # was lift_off_sample: the first sample, -1 if none
            name = "lift_off_sample"
            values = np.where(np.isnan(values), -1, np.round(values * SAMPLE_RATE))
        if values.dtype.kind in "fiub":
            out[RENAMED.get(str(name), str(name))] = array_hash(values)
    return out


def flat_metrics(metrics: xr.Dataset) -> dict[str, Any]:
    """The metrics under the flat names the snapshot has (``peak_acc_m5``)."""
    return {str(k): exact(float(v)) for k, v in flatten(metrics).data_vars.items()}


def exact(value: float) -> Any:
    """A float as JSON stores it exactly (repr round-trips; NaN as a string)."""
    return "nan" if math.isnan(value) else float(value)


def compute() -> dict[str, Any]:
    """Every hash and metric value of the snapshot."""
    out: dict[str, Any] = {}
    for layout in LAYOUTS:
        configuration = paper_configuration(layout)
        for road_name, (road, duration) in ROADS.items():
            for current in CURRENTS:
                key = f"simulate/{layout}/{road_name}/{current}"
                result = simulate(configuration, road, current, duration=duration)
                out[key] = {
                    "arrays": dataset_hashes(result.data),
                    "metrics": flat_metrics(result.metrics()),
                }
    configs = [paper_configuration(layout) for layout in ("A", "C", "A")]
    roads = [ROADS[name][0] for name in ("bump", "harmonic", "random")]
    currents = [0.0, 0.5, 1.6]
    for label, channels in (
        ("all", None),
        ("list", ["z_p", "item_acceleration", "damper_force"]),
        ("metrics", "metrics"),
    ):
        for workers in (1, 2) if label == "metrics" else (1,):
            batch = simulate_batch(
                configs, roads, currents, duration=3.0, channels=channels, workers=workers
            )
            out[f"batch/{label}/{workers}"] = {
                "arrays": dataset_hashes(batch.data),
                "metrics": {
                    str(case): flat_metrics(batch.metrics(case)) for case in range(len(configs))
                },
            }
    data = run_study(small_study(), SerialExecutor(), progress=False).data
    out["study"] = {"arrays": dataset_hashes(flatten(data).assign_coords(data.coords))}
    return out


def small_study() -> Study:
    """Layouts x currents on the paper's bump, and a four-post case (metrics and histories)."""
    return Study(
        "snapshot",
        {"duration": 3.0, "sample_rate": 500.0, "road": {"type": "bump"}},
        (
            Axis.over("layout", "vehicle.layout", ["A", "C"]),
            Axis.over("current", "current", [0.0, 1.6], "A"),
            Axis.choices(
                "road",
                {
                    "bump": {"road": {"type": "bump"}},
                    "rig": {"road": {"type": "four-post", "frequency": 3.0}, "duration": 5.0},
                },
            ),
        ),
        history=("z_p",),
    )


if __name__ == "__main__":
    SNAPSHOT.write_text(json.dumps(compute(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {SNAPSHOT}")
