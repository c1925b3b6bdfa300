"""Regenerate the shipped paper-prototype damper (cargoride.presets.paper_damper).

Synthetic records of the reference damper on the virtual UTM (paper §2's programme: 0.25 and
0.5 Hz, +-15 mm, 0 / 0.5 / 1 / 1.5 / 2 A, 3 cycles at 200 Hz, 1 % load-cell noise, seed 0),
identified by ``fit_records``; prints the fit report, the held-out check at 1 Hz, Table 2 of
the identified damper, and the ``_IDENTIFIED`` literal to paste into the preset module.

Run: ``.venv/bin/python benchmarks/identify_paper_damper.py``
"""

from __future__ import annotations

import pprint

import numpy as np

from cargoride.damper.identify import FitOptions, fit_records, record_nrmse
from cargoride.damper.rig import PAPER_AMPLITUDE, run_programme, run_test
from cargoride.damper.spencer import CURRENT_PARAMETERS, harmonic_force, peak_force_ratio
from cargoride.presets.paper_damper import PROTOTYPE_RECORDS, paper_reference_damper

TABLE2 = np.array([1.414, 1.620, 1.802, 1.920])


def main() -> None:
    reference = paper_reference_damper()
    records = run_programme(reference, **PROTOTYPE_RECORDS)  # type: ignore[arg-type]
    result = fit_records(records, FitOptions(workers=2))
    print(result.summary())
    held_out = run_test(reference, 1.0, PAPER_AMPLITUDE, 1.0, relative_noise=0.01, seed=1)
    print(f"held-out 1 Hz, 1 A record: NRMSE {100 * record_nrmse(result.damper, held_out):.3f} %")
    damper = result.damper
    ratios = peak_force_ratio(damper, [0.5, 1.0, 1.5, 2.0])
    t, _, _, f = harmonic_force(damper, 0.5, 0.015, 0.0)
    print("Table 2:", np.round(ratios, 4), "error [%]:", np.round(100 * (ratios / TABLE2 - 1), 2))
    print(f"peak at 0 A, 0.5 Hz, +-15 mm: {np.max(np.abs(f[t >= t[-1] - 2.0])):.1f} N")
    identified = {
        name: (
            getattr(damper, name).kind,
            tuple(float(c) for c in getattr(damper, name).coefficients),
        )
        for name in CURRENT_PARAMETERS
    }
    print("_IDENTIFIED = " + pprint.pformat(identified, width=96, sort_dicts=False))
    print(f"_IDENTIFIED_NRMSE = ({100 * result.nrmse.mean():.2f}, {100 * result.nrmse.max():.2f})")


if __name__ == "__main__":
    main()
