"""
Transmissibility on a four-post rig
===================================

A four-post rig shakes all four tyres with the same sine. The pallet's steady-state heave
amplitude over the post amplitude, against frequency, is the transmissibility (the paper's
Fig. 11). The MR dampers make the system nonlinear, so each frequency is a simulation. The
linear model with the dampers removed (springs only) or locked (the pallet rigid on the
chassis) is drawn for comparison: the damper identified for the paper's force targets keeps
the pallet close to locked at every current (see the user guide's errata page).
"""

import matplotlib.pyplot as plt
import numpy as np

from cargoride.batch import simulate_batch
from cargoride.presets.paper import paper_configuration
from cargoride.road import FourPostRig
from cargoride.studies.cases import steady_sine
from cargoride.studies.paper import linear_transmissibility

truck = paper_configuration(layout="A")
frequencies = np.geomspace(0.5, 8.0, 16)  # [Hz]
amplitude = 0.01  # [m]
rigs = [FourPostRig(amplitude=amplitude, frequency=float(f)) for f in frequencies]

# %%
# Twenty seconds at each frequency; the amplitude is fitted over the last ten periods.
curves = {}
for current in (0.0, 1.0):
    batch = simulate_batch(truck, rigs, current, duration=20.0, sample_rate=200.0, channels=["z_p"])
    z_p = batch.data.z_p
    curves[current] = [
        steady_sine(z_p.time.values, z_p.isel(case=i).values, f)[0] / amplitude
        for i, f in enumerate(frequencies)
    ]

# %%
fine = np.geomspace(0.5, 8.0, 200)
linear = linear_transmissibility(fine)
fig, ax = plt.subplots(figsize=(7, 4))
ax.loglog(fine, linear["removed"], "k:", label="linear, dampers removed")
ax.loglog(fine, linear["locked"], "k--", label="linear, dampers locked")
for current, curve in curves.items():
    ax.loglog(frequencies, curve, "o-", label=f"MR dampers at {current} A")
ax.set(xlabel="frequency [Hz]", ylabel="|z_p| / post amplitude [-]", title="transmissibility")
ax.legend()
fig.tight_layout()
