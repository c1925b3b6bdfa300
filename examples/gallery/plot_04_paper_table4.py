"""
The paper's Table 4 in a few lines
==================================

Table 4 of the paper gives the peak and RMS heave, pitch and roll of the pallet (layout A) on
its three roads at 0, 0.5 and 1.6 A. One batch per road computes them; the paper's published
values ship with cargoride (``paper_values()``) for the comparison. The model departs from the
paper's equations where they are in error (see the user guide's errata page), so the numbers
are not expected to agree; the paper study (``make run``) discusses why.
"""

import matplotlib.pyplot as plt
import numpy as np

from cargoride.batch import simulate_batch
from cargoride.presets.paper import PAPER_ROADS, TABLE_METRICS, paper_configuration
from cargoride.studies.paper import paper_values

truck = paper_configuration(layout="A", geometry="paper-table3")
currents = [0.0, 0.5, 1.6]
ours = {
    road: simulate_batch(truck, PAPER_ROADS[road], currents, duration=10.0, channels="metrics")
    for road in PAPER_ROADS
}

# %%
# Our table: one row per road and current.
print(f"{'road':9} {'I [A]':>5} " + " ".join(f"{m:>12}" for m in TABLE_METRICS))
for road, batch in ours.items():
    for case, current in enumerate(currents):
        row = " ".join(f"{float(batch.data[m][case]):12.4f}" for m in TABLE_METRICS)
        print(f"{road:9} {current:5.1f} {row}")

# %%
# The paper's value next to ours for every cell Table 4 gives.
published = [r for r in paper_values() if r["table"] == "4"]
paper_cell, our_cell = [], []
for r in published:
    case = currents.index(r["current"])
    paper_cell.append(r["value"])
    our_cell.append(float(ours[r["road"]].data[r["metric"]][case]))
fig, ax = plt.subplots(figsize=(4.5, 4.5))
ax.loglog(paper_cell, our_cell, "o")
lims = [min(paper_cell + our_cell) / 2, max(paper_cell + our_cell) * 2]
ax.plot(lims, lims, "k--", lw=1, label="equal")
ax.set(xlabel="paper, Table 4", ylabel="cargoride", title="Table 4: every published cell")
ax.legend()
fig.tight_layout()
print(f"median ratio cargoride / paper: {np.median(np.array(our_cell) / paper_cell):.2f}")
