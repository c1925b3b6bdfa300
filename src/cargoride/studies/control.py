"""The control study: every semi-active law against passive-off and passive-on.

Two grids over the paper truck (layout A) with the paper's damper (``force_scale = 1``) and
with the same damper at a tenth of its force (``force_scale = 0.1``, sized so that it does not
lock the pallet to the chassis):

- ``control_roads``: damper force scale x the paper's three roads (harmonic, speed bump,
  ISO 8608 random with the paper study's seed 1) x law;
- ``control_seeds``: damper force scale x ISO 8608 road seed x law (a Monte Carlo axis).

The laws are ``passive-off`` (constant 0 A), ``passive-on`` (constant at the damper's
``max_input``) and each law that reads the state (:data:`cargoride.control.FEEDBACK_LAWS`)
at its default settings, its command starting at 0 A. Every case is a metrics-only scenario,
so the cases of a chunk run together in one compiled batch, each with its own law
(:mod:`cargoride.studies.cases`).

:func:`compare_laws` reduces the two grids to one table over (force scale, road, law): the
pallet's RMS heave, pitch and roll, the cargo items' worst peak and RMS vertical acceleration
and the peak damper stroke, with each law's ratio to passive-off and to the better of the two
passive settings; the random road also as the mean over the seeds, with the spread of the
ratios over the seeds.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from cargoride.control import FEEDBACK_LAWS
from cargoride.metrics import CARGO_ITEM
from cargoride.presets.paper import paper_road_table
from cargoride.presets.registry import DEFAULT_DAMPER, DEFAULT_VEHICLE, damper_preset
from cargoride.studies.executors import Executor
from cargoride.studies.grid import Axis, Study
from cargoride.studies.runner import RunStats, run_grids

PASSIVE = ("passive-off", "passive-on")
"""The two passive settings every law is compared with: constant 0 A and constant max_input."""
SAME = 1e-3
"""Relative difference below which :func:`same_as_passive` calls a law's values a passive one's."""
SEEDS_ROAD = "random, seed mean"
"""The road label of the mean over the ISO 8608 seeds in :func:`compare_laws`."""
COMPARED = {
    "rms_z_p": ("rms_z_p", None),
    "rms_theta_p": ("rms_theta_p", None),
    "rms_phi_p": ("rms_phi_p", None),
    "worst_rms_acc": ("rms_acc", CARGO_ITEM),
    "worst_peak_acc": ("peak_acc", CARGO_ITEM),
    "peak_damper_stroke": ("peak_damper_stroke", None),
}
"""The compared quantities: name -> (study metric, dimension taken the largest value over)."""
COIL_POWER = "total_coil_power"
"""The study metric of the electric cost, kept as it is (W; passive-off's is 0, no ratio)."""


@dataclass(frozen=True)
class ControlStudyOptions:
    """What the control study runs (defaults: the full study; smaller ones for tests).

    Parameters
    ----------
    force_scales : damper force scales (``[damper] force_scale``). [-]
    laws : the laws compared with the passive settings (names of ``FEEDBACK_LAWS``).
    roads : the paper roads of ``control_roads`` (``harmonic``, ``bump``, ``random``).
    seeds : the ISO 8608 seeds of ``control_seeds`` (empty: no such grid). [-]
    duration : simulated time of every case. [s]
    sample_rate : output rate (the metrics are taken over its samples). [Hz]
    rate : controller sample rate of every law. [Hz]
    layout : cargo layout of the paper truck.
    """

    force_scales: tuple[float, ...] = (1.0, 0.1)
    laws: tuple[str, ...] = FEEDBACK_LAWS
    roads: tuple[str, ...] = ("harmonic", "bump", "random")
    seeds: tuple[int, ...] = tuple(range(1, 11))
    duration: float = 10.0
    sample_rate: float = 1000.0
    rate: float = 1000.0
    layout: str = "A"


def passive_on_current() -> float:
    """The paper damper's largest command (passive-on). [A]

    Returns
    -------
    float
        The ``max_input`` of the default damper preset. [A]
    """
    return float(damper_preset(DEFAULT_DAMPER).max_input)


def _law_axis(options: ControlStudyOptions) -> Axis:
    patches: dict[str, dict[str, Any]] = {
        "passive-off": {"current": 0.0},
        "passive-on": {"current": passive_on_current()},
    }
    for law in options.laws:
        patches[law] = {"current": 0.0, "control": {"law": law, "rate": options.rate}}
    return Axis.choices("law", patches, long_name="damper control law")


def control_studies(options: ControlStudyOptions | None = None) -> dict[str, Study]:
    """The control study's grids (see the module docstring), by name.

    Parameters
    ----------
    options : what to run; default :class:`ControlStudyOptions`.

    Returns
    -------
    dict of str to Study
        ``control_roads`` and (with seeds) ``control_seeds``.
    """
    options = options or ControlStudyOptions()
    base = {
        "duration": options.duration,
        "sample_rate": options.sample_rate,
        "vehicle": {"preset": DEFAULT_VEHICLE, "layout": options.layout},
        "damper": {"preset": DEFAULT_DAMPER},
    }
    scale = Axis.over(
        "force_scale", "damper.force_scale", options.force_scales, "1", "damper force scale"
    )
    roads = Axis.choices(
        "road",
        {name: {"road": paper_road_table(name)} for name in options.roads},
        long_name="road profile",
    )
    studies = {
        "control_roads": Study(
            "control_roads",
            base,
            (scale, roads, _law_axis(options)),
            description="every control law against passive-off and -on on the paper's roads",
        )
    }
    if options.seeds:
        seed = Axis.over("seed", "road.seed", options.seeds, long_name="ISO 8608 road seed")
        seed.attrs["monte_carlo"] = "true"
        studies["control_seeds"] = Study(
            "control_seeds",
            {**base, "road": paper_road_table("random")},
            (scale, seed, _law_axis(options)),
            description="every control law on the paper's random road over several seeds",
        )
    return studies


def _quantities(data: xr.Dataset) -> xr.Dataset:
    """The :data:`COMPARED` quantities of a study Dataset."""
    out = {}
    for name, (metric, over) in COMPARED.items():
        value = data[metric]
        out[name] = (value.max(over) if over else value).assign_attrs(value.attrs)
        if over:
            out[name].attrs["long_name"] = f"largest {value.attrs.get('long_name', metric)}"
    return xr.Dataset(out)


def compare_laws(datasets: dict[str, xr.Dataset]) -> xr.Dataset:
    """Each law's :data:`COMPARED` quantities and their ratios to the passive settings.

    Parameters
    ----------
    datasets : the study Datasets of :func:`control_studies`, by name.

    Returns
    -------
    xarray.Dataset
        Over (``force_scale``, ``road``, ``law``): each quantity ``q``, ``q_vs_off`` (its
        ratio to passive-off) and ``q_vs_passive`` (its ratio to the smaller of passive-off and
        passive-on); the road :data:`SEEDS_ROAD` holds the means over the seeds of
        ``control_seeds`` and the ratios' smallest and largest value over the seeds
        (``q_vs_off_min``, ``q_vs_off_max``; for one road the ratio itself); and the mean
        coil power in total, :data:`COIL_POWER` [W], as it is (the seed mean for the seeds).
    """
    parts = []
    for name, data in datasets.items():
        q = _quantities(data)
        ratios = _ratios(q)
        power = data[[COIL_POWER]] if COIL_POWER in data else xr.Dataset()
        if name == "control_seeds":
            spread = {f"{v}_vs_off_min": ratios[f"{v}_vs_off"].min("seed") for v in COMPARED}
            spread |= {f"{v}_vs_off_max": ratios[f"{v}_vs_off"].max("seed") for v in COMPARED}
            mean = q.mean("seed", keep_attrs=True)
            power = power.mean("seed", keep_attrs=True) if power.data_vars else power
            part = mean.merge(_ratios(mean)).merge(xr.Dataset(spread)).merge(power)
            part = part.expand_dims(road=[SEEDS_ROAD])
        else:
            part = q.merge(ratios).merge(power)
            for v in COMPARED:
                part[f"{v}_vs_off_min"] = part[f"{v}_vs_off"]
                part[f"{v}_vs_off_max"] = part[f"{v}_vs_off"]
        parts.append(part.transpose("force_scale", "road", "law"))
    out = xr.concat(parts, "road") if len(parts) > 1 else parts[0]
    out.attrs["description"] = "control laws against passive-off and passive-on"
    return out


def _ratios(q: xr.Dataset) -> xr.Dataset:
    """``q_vs_off`` and ``q_vs_passive`` of every quantity of ``q`` (over a ``law`` axis)."""
    out = {}
    for name in q.data_vars:
        off = q[name].sel(law="passive-off", drop=True)
        best = np.minimum(off, q[name].sel(law="passive-on", drop=True))
        out[f"{name}_vs_off"] = (q[name] / off).assign_attrs(
            units="1", long_name=f"{name} over passive-off"
        )
        out[f"{name}_vs_passive"] = (q[name] / best).assign_attrs(
            units="1", long_name=f"{name} over the better passive setting"
        )
    return xr.Dataset(out)


@dataclass(frozen=True)
class Finding:
    """The best law for one quantity on one road with one damper.

    Attributes
    ----------
    force_scale : the damper force scale. [-]
    road : the road label of the comparison.
    quantity : a key of :data:`COMPARED`.
    best_law : the law (switching or passive) with the smallest value.
    best_vs_passive : its value over the better passive setting's (< 1: control helps). [-]
    better_passive : ``passive-off`` or ``passive-on``, whichever is smaller.
    on_vs_off : passive-on's value over passive-off's (near 1: the current hardly matters). [-]
    """

    force_scale: float
    road: str
    quantity: str
    best_law: str
    best_vs_passive: float
    better_passive: str
    on_vs_off: float


def findings(comparison: xr.Dataset) -> list[Finding]:
    """The best law of every (force scale, road, quantity) of :func:`compare_laws`.

    Parameters
    ----------
    comparison : the Dataset :func:`compare_laws` returns.

    Returns
    -------
    list of Finding
        Force scale outermost, then road, then the quantities in :data:`COMPARED` order.
    """
    out = []
    for scale in comparison.force_scale.values:
        for road in comparison.road.values:
            for name in COMPARED:
                ratio = comparison[f"{name}_vs_passive"].sel(force_scale=scale, road=road)
                if not np.isfinite(ratio.values).any():  # every case of the road failed
                    continue
                on_off = float(comparison[f"{name}_vs_off"].sel(
                    force_scale=scale, road=road, law="passive-on"))  # fmt: skip
                best = int(np.nanargmin(ratio.values))
                out.append(
                    Finding(
                        force_scale=float(scale),
                        road=str(road),
                        quantity=name,
                        best_law=str(ratio.law.values[best]),
                        best_vs_passive=float(ratio.values[best]),
                        better_passive="passive-on" if on_off < 1.0 else "passive-off",
                        on_vs_off=on_off,
                    )
                )
    return out


def same_as_passive(comparison: xr.Dataset) -> dict[str, str]:
    """The switching laws whose every quantity equals a passive setting's everywhere.

    Parameters
    ----------
    comparison : the Dataset :func:`compare_laws` returns.

    Returns
    -------
    dict of str to str
        Law -> ``passive-off`` or ``passive-on``, for each law that gave that setting's values
        (to :data:`SAME` relative) on every road with every damper: its command stayed at that
        setting (but for the first controller sample, before which every law holds 0 A).
    """
    out = {}
    for law in comparison.law.values:
        if law in PASSIVE:
            continue
        for passive in PASSIVE:
            if all(
                np.allclose(comparison[q].sel(law=law), comparison[q].sel(law=passive),
                            rtol=SAME, atol=0.0, equal_nan=True)
                for q in COMPARED
            ):  # fmt: skip
                out[str(law)] = passive
    return out


@dataclass
class ControlStudy:
    """Everything the control study computed (input of :mod:`cargoride.report.control_report`).

    Attributes
    ----------
    options : what ran.
    datasets : the study Datasets, by name.
    comparison : :func:`compare_laws` of ``datasets``.
    stats : the run's statistics.
    timings : wall times of the phases. [s]
    """

    options: ControlStudyOptions
    datasets: dict[str, xr.Dataset]
    comparison: xr.Dataset
    stats: RunStats
    timings: dict[str, float] = field(default_factory=dict)


def run_control_study(
    out: str | Path,
    executor: Executor | None = None,
    resume: bool = False,
    progress: bool = True,
    options: ControlStudyOptions | None = None,
    phase: Callable[[str], None] | None = None,
) -> ControlStudy:
    """Run the control study, write its netCDF results and return what the report needs.

    Parameters
    ----------
    out : the output folder: every case goes to ``out/cases/`` as it finishes, each grid's
        Dataset to ``out/<grid>.nc`` and the comparison to ``out/control_comparison.nc``.
    executor : where the chunks run; default :class:`SerialExecutor`.
    resume : load the cases already in ``out/cases/`` instead of running them again.
    progress : show a progress bar.
    options : what to run; default :class:`ControlStudyOptions`.
    phase : called with the name of each phase as it starts.

    Returns
    -------
    ControlStudy
    """
    from cargoride.results import save_dataset

    options = options or ControlStudyOptions()
    out = Path(out)
    datasets, stats, simulated = run_grids(
        control_studies(options), out, executor, resume, progress, phase, "control study"
    )
    started = time.perf_counter()
    comparison = compare_laws(datasets)
    for name, data in {**datasets, "control_comparison": comparison}.items():
        save_dataset(data, out / f"{name}.nc")
    return ControlStudy(
        options=options,
        datasets=datasets,
        comparison=comparison,
        stats=stats,
        timings={"simulation": simulated, "analysis": time.perf_counter() - started},
    )


__all__ = [
    "COIL_POWER",
    "COMPARED",
    "PASSIVE",
    "SAME",
    "SEEDS_ROAD",
    "ControlStudy",
    "ControlStudyOptions",
    "Finding",
    "compare_laws",
    "control_studies",
    "findings",
    "passive_on_current",
    "run_control_study",
    "same_as_passive",
]
