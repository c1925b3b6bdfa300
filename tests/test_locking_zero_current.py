"""The 0 A locking verdict and its warning (``run``, ``modes``, the design report).

The force scale multiplies the damper's force for a given motion exactly
(``SpencerDamper.force_scaled``), so the energy per cycle, the equivalent viscous damping
``c_eq = E / (pi omega X^2)`` (Chopra, *Dynamics of Structures*, ch. 3) and the damping ratio
scale by the same factor on the same stroke.
"""

from __future__ import annotations

import math

import pytest

from cargoride.presets.paper import paper_configuration
from cargoride.vehicle.assembly import build_model
from cargoride.vehicle.locking import locking, locking_at_zero_current, locking_warning
from tests.conftest import dashpot


def test_paper_damper_locks_the_pallet_at_zero_current():
    """A damping ratio ``c_eq / (2 sqrt(k m))`` above 1 (critical damping of one corner) is the
    locked limit (``vehicle/locking.py``); only the side of 1 is checked, not a value."""
    verdict = locking_at_zero_current(build_model(paper_configuration("A")))
    assert verdict.limit == "locked" and verdict.damping_ratio > 1.0
    text = locking_warning(verdict)
    assert text is not None and "even at 0 A" in text


def test_equivalent_damping_of_a_dashpot_is_its_rate():
    """Closed form: a dashpot c on ``x = X sin(omega t)`` dissipates ``pi c omega X^2`` a cycle,
    so ``c_eq = c`` (Chopra, *Dynamics of Structures*, ch. 3); the critical damping of a corner
    is ``2 sqrt(k m / 4)`` with the paper's 25 kN/m springs and 2621 kg pallet (layout A). The
    last cycle is cut on the 2 kHz grid of ``harmonic_force``, at most one sample short:
    relative energy error below ``2 f dt`` = 1.3e-3 at 1.3 Hz."""
    c = 2000.0
    verdict = locking(build_model(paper_configuration("A", damper=dashpot(c))), 0.0, 1.3, 0.015)
    critical = 2.0 * math.sqrt(25_000.0 * 2621.0 / 4.0)
    assert verdict.critical_damping == pytest.approx(critical, rel=1e-12)
    assert verdict.equivalent_damping == pytest.approx(c, rel=1.3e-3)
    assert verdict.damping_ratio == pytest.approx(c / critical, rel=1.3e-3)
    assert verdict.limit == "removed"  # ratio 0.247 <= LIGHT = 0.3


@pytest.mark.parametrize("scale", [0.5, 0.05])
def test_damping_ratio_scales_with_the_force_scale(scale):
    """``c_eq = E / (pi omega X^2)`` is linear in the force on the same stroke (module doc):
    the ratio scales by the force scale exactly (to the loop-energy quadrature's rounding)."""
    base = locking_at_zero_current(build_model(paper_configuration("A")))
    scaled = locking_at_zero_current(
        build_model(paper_configuration("A").with_damper_force_scale(scale))
    )
    assert scaled.damping_ratio == pytest.approx(scale * base.damping_ratio, rel=1e-9)
    assert (locking_warning(scaled) is None) == (scaled.damping_ratio < 1.0)


def test_suggested_force_scale_is_absolute_for_a_scaled_damper():
    """A damper already at force scale 0.5 that still locks: the warning suggests the scale to
    set, 0.5 * 0.5 / ratio (the ratio is proportional to the scale, above), which gives a
    damping ratio of 0.5 when set (checked by running the verdict at it)."""
    config = paper_configuration("A").with_damper_force_scale(0.5)
    verdict = locking_at_zero_current(build_model(config))
    assert verdict.limit == "locked"
    text = locking_warning(verdict, 0.5)
    suggested = 0.5 * 0.5 / verdict.damping_ratio
    assert text is not None and f"force_scale = {suggested:.2g} instead of 0.5" in text
    at_it = locking_at_zero_current(
        build_model(paper_configuration("A").with_damper_force_scale(suggested))
    )
    assert at_it.damping_ratio == pytest.approx(0.5, rel=1e-6)
