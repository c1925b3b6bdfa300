"""
Crossing a speed bump
=====================

The paper's speed bump (0.15 m high, 1.2 m long, crossed at 1.5 m/s) under cargo layout A, at
three coil currents of the MR dampers. ``simulate`` returns a :class:`cargoride.results.Result`
whose ``data`` is an xarray Dataset; every channel carries its unit.
"""

import matplotlib.pyplot as plt

from cargoride.presets.paper import paper_configuration
from cargoride.road import BumpRoad
from cargoride.simulation import simulate

truck = paper_configuration(layout="A", geometry="paper-table3")
road = BumpRoad(height=0.15, length=1.2, speed=1.5)

results = {current: simulate(truck, road, current, duration=8.0) for current in (0.0, 0.5, 1.6)}

# %%
# Peak and RMS of the pallet's heave and pitch, the paper's Table 4 metrics:
for current, result in results.items():
    m = result.metrics()
    print(
        f"{current:3.1f} A: peak heave {float(m['peak_z_p']):.3f} m, "
        f"RMS pitch {float(m['rms_theta_p']):.4f} rad"
    )

# %%
# The pallet's heave and pitch against time. ``z_p`` is measured from static equilibrium.
fig, (heave, pitch) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
for current, result in results.items():
    result.data.z_p.plot(ax=heave, label=f"{current} A")
    result.data.theta_p.plot(ax=pitch)
heave.set_xlabel("")
heave.legend()
heave.set_title("pallet on the speed bump")
fig.tight_layout()

# %%
# The Dataset holds every coordinate, rate and acceleration, the damper forces and the
# accelerations at each cargo item; attributes record the scenario, solver and status.
data = results[0.5].data
print(data.damper_force.attrs["units"], results[0.5].status)
