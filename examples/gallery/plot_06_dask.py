"""
A study on a Dask cluster
=========================

A study is a grid of scenarios. Any executor runs it: local processes (the default), serially,
or a Dask cluster, here a small local one. On a real cluster give the scheduler's address
(``cargoride study sweep ... --scheduler tcp://host:8786``); its workers need cargoride
installed.
"""

import matplotlib.pyplot as plt
from distributed import LocalCluster

from cargoride.studies.executors import DaskExecutor
from cargoride.studies.runner import run_study
from cargoride.studies.sweep import sweep_from_dict

# %%
# The sweep as a sweep file would give it: damper current x road seed on the ISO road,
# the seed axis marked as Monte Carlo.
study = sweep_from_dict(
    {
        "name": "current x seed",
        "base": {"duration": 6.0, "road": {"type": "iso8608", "k": 7, "speed": 12.0}},
        "axis": [
            {"name": "current", "field": "current", "values": [0.0, 0.5, 1.0, 1.6], "units": "A"},
            {
                "name": "seed",
                "field": "road.seed",
                "range": {"start": 0, "stop": 6},
                "monte_carlo": True,
            },
        ],
    }
)
print(study.shape, "cases")

# %%
# A local cluster of one worker with two threads in this process starts in about a second.
cluster = LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None)
with DaskExecutor(scheduler=cluster.scheduler_address) as executor:
    result = run_study(study, executor=executor, progress=False)
cluster.close()
data = result.data
print(data.rms_z_p)

# %%
# Mean and spread over the road seeds, against current.
mean = data.rms_z_p.mean("seed")
spread = data.rms_z_p.std("seed")
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.errorbar(data.current, mean, yerr=spread, fmt="o-", capsize=3)
ax.set(xlabel="damper current [A]", ylabel="RMS pallet heave [m]", title="6 roads per current")
fig.tight_layout()
