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

from dataclasses import dataclass
from typing import Any

import numpy as np

from cargoride.damper.design import DamperGeometry, damper_force
from cargoride.damper.identify import FitOptions, FitResult, fit_records
from cargoride.damper.rig import run_programme
from cargoride.damper.sizing import (
    OFF_STATE_TARGET,
    ON_STATE_TARGET,
    size_for_forces,
)
from cargoride.damper.spencer import SpencerDamper
from cargoride.design.space import Design
from cargoride.design.truck import TruckEvaluation, TruckProblem
from cargoride.errors import check_positive
from cargoride.presets.paper_damper import PROTOTYPE_RECORDS, paper_geometry

MIN_ACTIVE_LENGTH = 0.005  # shortest valve under a pole accepted [m]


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
    fit : the Spencer damper identified from the virtual tests of that geometry.
    scaled, identified : the truck's evaluation with the force-scaled base damper (what the
        search used) and with the identified damper, on the design's road set.
    """

    design: Design
    geometry: DamperGeometry
    fit: FitResult
    scaled: TruckEvaluation
    identified: TruckEvaluation

    @property
    def damper(self) -> SpencerDamper:
        """The identified damper."""
        return self.fit.damper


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
    options : identification settings (default :class:`FitOptions`).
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
    fit = fit_records(records, options, max_input=geometry.max_current)
    with_damper = {k: v for k, v in design.items() if k != "force_scale"}
    scaled, identified = problem.evaluate([design, {**with_damper, "damper": fit.damper}], workers)
    return HardwareDesign(design, geometry, fit, scaled, identified)
