"""
Monte Carlo on an ISO 8608 road
===============================

The paper's random road (roughness index k = 7, 12 m/s) is one realisation; cargoride draws as
many as you like from their seeds. ``simulate_batch`` runs every case in one compiled call on
all cores, each case bit-identical to its own ``simulate()`` run.
"""

import matplotlib.pyplot as plt
import numpy as np

from cargoride.batch import simulate_batch
from cargoride.presets.paper import paper_configuration
from cargoride.road import ISO8608Road

truck = paper_configuration(layout="A")
roads = [ISO8608Road(k=7, speed=12.0, seed=seed) for seed in range(40)]

# %%
# Keep the pallet heave of every case (``channels`` selects the time histories).
batch = simulate_batch(truck, roads, 0.5, duration=10.0, sample_rate=200.0, channels=["z_p"])
z_p = batch.data.z_p  # dimensions (case, time) [m]
print(z_p.dims, z_p.attrs["units"])

# %%
# Percentile bands over the 40 road realisations.
bands = z_p.quantile([0.05, 0.25, 0.5, 0.75, 0.95], dim="case")
t = z_p.time
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.fill_between(t, bands.sel(quantile=0.05), bands.sel(quantile=0.95), alpha=0.25, label="5-95 %")
ax.fill_between(t, bands.sel(quantile=0.25), bands.sel(quantile=0.75), alpha=0.45, label="25-75 %")
ax.plot(t, bands.sel(quantile=0.5), lw=1, label="median")
ax.set(xlabel="time [s]", ylabel="pallet heave z_p [m]", title="40 ISO 8608 roads, k = 7")
ax.legend(loc="upper right")
fig.tight_layout()

# %%
# Metrics only (no time histories) is the fast path for large Monte Carlo runs: the RMS heave
# at two currents over the same 40 roads.
for current in (0.0, 1.6):
    mc = simulate_batch(truck, roads, current, duration=10.0, channels="metrics")
    rms = mc.data.rms_z_p.values
    print(f"{current} A: RMS heave {rms.mean():.4f} m +- {rms.std(ddof=1):.4f} m")
    lo, hi = np.percentile(rms, [5, 95])
    print(f"      5-95 % of roads: {lo:.4f} .. {hi:.4f} m")
