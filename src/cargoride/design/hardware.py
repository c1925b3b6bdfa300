"""From a force level to hardware: the damper geometry that delivers a design's force, its
virtual test, the Spencer parameters identified from it, and a confirming truck run
(docs/design.md).

A design's ``force_scale`` s asks for the base damper's force times s. The paper's damper was
sized for 3000 N at 0 A and 6500 N at 2 A in the 1 Hz, +-15 mm design test (seed paper §2);
:func:`geometry_for_force_scale` sizes the design model (eqs. 1-13,
:mod:`cargoride.damper.design`) for s times those targets (active length, magnetic path width,
and the valve gap when a shorter valve cannot go low enough,
:func:`cargoride.damper.sizing.size_for_forces`). :func:`hardware_chain` then tests that
geometry on the virtual rig (the paper's programme, 1 % load-cell noise), identifies a Spencer
damper from the records (:func:`cargoride.damper.identify.fit_records`), and runs the truck
with it on the design's road set, next to the force-scaled damper the search used.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from cargoride.damper.design import DamperGeometry, damper_force
from cargoride.damper.identify import FitOptions, FitResult, fit_records
from cargoride.damper.records import TestRecord
from cargoride.damper.rig import run_programme
from cargoride.damper.sizing import (
    OFF_STATE_TARGET,
    ON_STATE_TARGET,
    size_for_forces,
)
from cargoride.damper.spencer import SpencerDamper
from cargoride.design.space import Design
from cargoride.design.truck import TruckEvaluation, TruckProblem
from cargoride.docfields import field_docs
from cargoride.errors import InputError, check_positive
from cargoride.presets.paper_damper import PROTOTYPE_RECORDS, paper_geometry

MIN_ACTIVE_LENGTH = 0.005  # shortest valve under a pole accepted [m]
QUICK_PROGRAMME = {**PROTOTYPE_RECORDS, "frequencies": (0.5,)}
"""A short rig programme (0.5 Hz only) for a first look and the fast tests."""
CHAIN_FIT = FitOptions(current_dependent=("alpha",))
"""The identification of a design-model damper: only the yield force follows the current.

The design model's passive force (eq. 13) does not depend on the current, and its field
force (eqs. 2-4) is zero below the threshold where eq. 4 turns positive; fitted per current,
the records below the threshold (no yield force) are best met by a different split of the
damping between ``c0`` and ``c1`` than those above, a step no current law follows. With
``c0``, ``c1`` and ``k0`` shared, ``alpha`` alone gets a law (a ``clamped`` polynomial
follows eq. 4's threshold)."""
QUICK_FIT = replace(CHAIN_FIT, popsize=6, maxiter=15, max_nfev=20)
"""A short identification for a first look and the fast tests."""


def geometry_for_force_scale(
    scale: float, geometry: DamperGeometry | None = None
) -> DamperGeometry:
    """The design-model geometry whose design-test peak forces are ``scale`` times the paper's
    targets (3000 N at 0 A, 6500 N at 2 A).

    Parameters
    ----------
    scale : the force scale of the design. [-]
    geometry : the starting geometry; default :func:`cargoride.presets.paper_damper.paper_geometry`.

    Returns
    -------
    DamperGeometry
    """
    check_positive("force_scale", scale)
    start = geometry if geometry is not None else paper_geometry()
    return size_for_forces(
        start,
        scale * OFF_STATE_TARGET,
        scale * ON_STATE_TARGET,
        min_active_length=MIN_ACTIVE_LENGTH,
    )


def recommended_design(folder: str | Path) -> Design:
    """The recommended design of a finished search, read from the ``comparison.csv`` that
    :func:`cargoride.design.search.run_design` writes.

    Parameters
    ----------
    folder : the output folder of ``cargoride design optimise``.

    Returns
    -------
    Design
        Variable name to value.
    """
    path = Path(folder) / "comparison.csv"
    if not path.is_file():
        raise InputError(
            "design output", str(folder), "the output folder of `cargoride design optimise`"
        )
    table = pd.read_csv(path, index_col="design")
    if "recommended" not in table.index or "variables" not in table.columns:
        raise InputError(
            "comparison.csv", str(path), "a search with a recommended (feasible) design"
        )
    return dict(json.loads(str(table.loc["recommended", "variables"])))


def design_model_force(geometry: DamperGeometry):  # type: ignore[no-untyped-def]
    """The design model as a rig force model ``(t, x, v, current) -> force`` (tension
    positive, eq. 1).

    Parameters
    ----------
    geometry : the damper.

    Returns
    -------
    callable
        A :data:`cargoride.damper.rig.ForceModel`.
    """

    def force(t: np.ndarray, x: np.ndarray, v: np.ndarray, current: float) -> np.ndarray:
        return np.asarray(damper_force(v, current, geometry), dtype=float)

    return force


@dataclass
class HardwareDesign:
    """A design taken to hardware.

    Attributes
    ----------
    design : the design (its ``force_scale``).
    geometry : the design-model geometry that delivers its force level.
    records : the virtual rig's records of that geometry.
    fit : the Spencer damper identified from those records.
    scaled, identified : the truck's evaluation with the force-scaled base damper (what the
        search used) and with the identified damper, on the design's road set.
    """

    design: Design
    geometry: DamperGeometry
    records: list[TestRecord]
    fit: FitResult
    scaled: TruckEvaluation
    identified: TruckEvaluation

    @property
    def damper(self) -> SpencerDamper:
        """The identified damper."""
        return self.fit.damper

    def nrmse_by_current(self) -> dict[float, float]:
        """The largest record NRMSE of the fit at each test current. [A] -> [-]"""
        out: dict[float, float] = {}
        for current, error in zip(self.fit.currents, self.fit.nrmse, strict=True):
            out[float(current)] = max(out.get(float(current), 0.0), float(error))
        return dict(sorted(out.items()))

    def objectives(self, problem: TruckProblem) -> list[tuple[str, str, float, float]]:
        """``(name, units, force-scaled, identified)`` of each of the search's objectives.

        Parameters
        ----------
        problem : the design search (its objectives).

        Returns
        -------
        list of tuple
        """
        return [
            (o.name, o.units, float(o.function(self.scaled)), float(o.function(self.identified)))
            for o in problem.objectives
        ]


def geometry_rows(geometry: DamperGeometry) -> list[tuple[str, float, str]]:
    """The geometry's dimensions and fluid as ``(field, value, unit)`` rows, SI.

    Parameters
    ----------
    geometry : the damper.

    Returns
    -------
    list of tuple
        One row per number of :class:`DamperGeometry` (the yield coefficients left out).
    """
    docs = field_docs(DamperGeometry)
    return [
        (f.name, float(getattr(geometry, f.name)), docs[f.name].unit if f.name in docs else "")
        for f in fields(geometry)
        if f.name != "yield_coefficients"
    ]


def hardware_chain(
    problem: TruckProblem,
    design: Design,
    options: FitOptions | None = None,
    workers: int | None = None,
    programme: dict[str, Any] | None = None,
) -> HardwareDesign:
    """Geometry, virtual rig, identification and a confirming truck run for ``design``.

    Parameters
    ----------
    problem : the design search the design comes from (its base truck and roads).
    design : the design; ``force_scale`` 1 when it has none.
    options : identification settings (default :data:`CHAIN_FIT`).
    workers : threads of the confirming batch.
    programme : the rig's test programme (options of :func:`cargoride.damper.rig.run_programme`);
        default the paper's (``PROTOTYPE_RECORDS``: 0.25 and 0.5 Hz, +-15 mm, 0 to 2 A in 0.5 A
        steps, 1 % load-cell noise).

    Returns
    -------
    HardwareDesign
    """
    scale = float(design.get("force_scale", 1.0))
    geometry = geometry_for_force_scale(scale)
    tests = PROTOTYPE_RECORDS if programme is None else programme
    records = run_programme(design_model_force(geometry), **tests)  # type: ignore[arg-type]
    fit = fit_records(records, options or CHAIN_FIT, max_input=geometry.max_current)
    with_damper = {k: v for k, v in design.items() if k != "force_scale"}
    scaled, identified = problem.evaluate([design, {**with_damper, "damper": fit.damper}], workers)
    return HardwareDesign(design, geometry, records, fit, scaled, identified)
