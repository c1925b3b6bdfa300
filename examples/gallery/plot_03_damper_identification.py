"""
Identifying a damper from test records
======================================

The paper publishes no Spencer parameters for its damper, so cargoride identifies them from
test records. Here the records come from the virtual test rig (sinusoidal displacement, the
force recorded with load-cell noise), are written to CSV files as a laboratory would deliver
them, read back and fitted.
"""

import tempfile

import matplotlib.pyplot as plt

from cargoride.damper.identify import FitOptions, fit_records
from cargoride.damper.record_files import read_records
from cargoride.damper.rig import run_programme, run_test, write_records
from cargoride.presets.registry import damper_preset

truth = damper_preset("paper-reference")
records = run_programme(
    truth, frequencies=(0.5,), currents=(0.0, 1.0, 2.0), seed=1, cycles=3.0, noise_std=20.0
)

# %%
# Write the records as CSV files with a metadata header, then read them back: current and
# frequency come from the header (or the file name ``..._0.5Hz_1A.csv``).
folder = tempfile.mkdtemp()
paths = write_records(records, folder)
print([p.name for p in paths])
print("\n".join(paths[0].read_text().splitlines()[:9]))
measured = read_records(paths)

# %%
# Fit: a global search and least squares per current, current laws chosen by AICc, then a
# joint refinement. Small settings keep this example quick.
options = FitOptions(popsize=5, maxiter=8, max_nfev=15, max_degree=1, seed=0)
fit = fit_records(measured, options=options)
print(fit.summary())

# %%
# The identified damper on the same virtual rig, against the records: force against velocity
# at each current, after the first cycle (both start at rest).
fig, ax = plt.subplots(figsize=(6, 4))
for record in measured:
    model = run_test(fit.damper, record.frequency, record.amplitude, record.current, cycles=3.0)
    keep = record.time >= 1.0 / record.frequency
    ax.plot(record.v[keep], record.force[keep], ".", ms=2, label=f"record {record.current:g} A")
    ax.plot(model.v[keep], model.force[keep], lw=1, color="k")
ax.set(xlabel="velocity [m/s]", ylabel="force [N]", title="records (dots) and the fit (lines)")
ax.legend()
fig.tight_layout()
