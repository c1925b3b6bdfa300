"""Identification of Spencer MR-damper parameters from test records (the paper gives none).

The procedure, :func:`fit_records`, follows the usual laboratory practice:

1. **Per current.** The records at one current (typically 0.25 and 0.5 Hz) are fitted by a
   global search (``scipy.optimize.differential_evolution``) followed by local least squares
   (``scipy.optimize.least_squares``) over six parameters: the yield force ``alpha z_max``
   [N], ``c0``, ``c1`` [N s/m], ``k0`` [N/m], the Bouc-Wen yield displacement
   ``z_max / A`` [m] and the loop-shape ratio ``(gamma - beta) / (gamma + beta)`` [-].
   ``A`` is held fixed: it only sets the scale of ``z`` (``alpha, A, beta, gamma`` ->
   ``alpha / s, s A, beta / s^(n-1), gamma / s^(n-1)`` gives the same force for any ``s``),
   so fixing it removes an exact redundancy; ``n``, ``k1``, ``x0`` and ``eta`` are held too.
   The global search scores the first ``global_cycles`` after the warm-up (cheaper), the least
   squares whole records.
2. **Shared loop shape.** The parameters not listed in ``current_dependent`` (by default
   ``k0``, ``gamma``, ``beta``, as in Spencer et al. 1997) are set to the median of the
   per-current values, and the current-dependent ones are re-fitted per current with that shape.
3. **Current laws.** For each current-dependent parameter, a constant, polynomial (degree 1 to
   ``max_degree``), exponential (``c0 + c1 (1 - exp(-c2 I))``) and clamped polynomial law
   (``max(0, polynomial)``, a force with a threshold current, tried where it clamps) are
   fitted to the per-current values and the one with the smallest corrected Akaike criterion
   ``AICc = m ln(RSS / m) + 2 k + 2 k (k + 1) / (m - k - 1)`` (m currents, k coefficients) is
   kept: fit quality with a penalty for extra terms.
4. **Joint refinement.** Every law coefficient and the shared shape are refined together by least
   squares over all records.

The residual of a record is ``(F_model - F_measured) / std(F_measured)`` over the samples after
``warmup_cycles`` (the model starts at rest at the record's first sample, as the virtual rig
does), so every record weighs the same whatever its force level. A record cut from a longer test
does not start at rest; its initial-state error decays with the time constant ``(c0 + c1) / k0``
of the internal ``y`` (6 to 13 s for the paper damper), so give such records a longer
``warmup_cycles``. The model force comes from the
compiled :func:`cargoride.damper.spencer.prescribed_motion_force` on the packed parameter
vector; a candidate's RK4 substeps follow from its own stiffness
(:func:`cargoride.damper.rig.stable_substeps`). Candidates are evaluated in parallel on
``workers`` threads (the kernel runs without the Python lock) or, with
``parallel="processes"``, in a process pool; ``benchmarks/bench_identification.py`` compares them.

The reported NRMSE of each record, :func:`record_nrmse`, is computed afresh from the final
damper over the whole record after the warm-up.
"""

from cargoride.damper.identify.fit import fit_records
from cargoride.damper.identify.laws import fit_law, select_law
from cargoride.damper.identify.options import FITTED, LAWS_FITTED, FitOptions, FitResult, LawChoice
from cargoride.damper.identify.residuals import nrmse, record_nrmse, simulate_record

__all__ = [
    "FITTED",
    "LAWS_FITTED",
    "FitOptions",
    "FitResult",
    "LawChoice",
    "fit_law",
    "fit_records",
    "nrmse",
    "record_nrmse",
    "select_law",
    "simulate_record",
]
