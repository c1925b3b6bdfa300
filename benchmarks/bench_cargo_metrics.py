"""Benchmark: the cargo metrics of one 10 s, 1 kHz case against the integration of that case.

The case is the paper's ISO 8608 road (k = 7, 12 m/s, layout A, 1 A). Its pallet accelerations
become item accelerations on three axes (3 items x 3 axes = 9 signals); then each metric is
timed on those signals, best of several runs, and printed as a ratio to two baselines run in
the same process: the case's integration (the compiled integrator alone, as
``bench_single.py`` times it; the issue's floor: "PSD, Grms and SRS for all items cost at most
the integration"; ``simulate()`` as a whole is printed too) and ``scipy.signal.lfilter`` of one
second-order filter over one 10 001-sample signal (a machine-independent unit of filtering
work). The floor's rows are then timed again alternating with the integration, round by round,
so that a loaded machine slows both alike.

The user calls each start from a new ``Result`` of the case's Dataset (a Result keeps the
spectra it computed): ``Result.psd()`` + ``.grms()`` + ``.srs()``, ``Result.cargo_metrics()``,
and what ``cargoride run`` computes for its summary, cargo table and PSD and SRS figures
(``.metrics()``, ``.cargo_metrics()``, ``.psd()``, ``.srs()``); the same three calls again on
a Result that has its spectra show what the xarray Datasets cost alone.

Run: ``.venv/bin/python benchmarks/bench_cargo_metrics.py``
"""

from __future__ import annotations

import os
import time

import numpy as np
import scipy.signal
from _common import best_time, machine, problem, run_cargoride

from cargoride.cargo.comfort import ride_metrics
from cargoride.cargo.fatigue import fatigue_spectra_from_psd, fatigue_spectra_from_time
from cargoride.cargo.kinematics import item_positions, point_acceleration
from cargoride.cargo.nonstationary import kurtosis, moving_rms
from cargoride.cargo.packaging import Cushion, cushion_response
from cargoride.cargo.profiles import band_margins, standard_profile
from cargoride.cargo.shock import (
    octave_grid,
    shock_response_spectrum,
    shock_response_spectrum_by_scaling,
)
from cargoride.cargo.spectra import acceleration_psd, grms
from cargoride.item_metrics import CargoOptions
from cargoride.presets.paper import paper_configuration
from cargoride.results import Result
from cargoride.road import ISO8608Road
from cargoride.simulation import simulate
from cargoride.vehicle.assembly import build_model

SAMPLE_RATE = 1000.0
DURATION = 10.0
ROUNDS = 40


def main() -> None:
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.1f}\n")
    model = build_model(paper_configuration("A"))
    road = ISO8608Road(k=7.0, speed=12.0, seed=0)

    def integrate():  # type: ignore[no-untyped-def]
        return simulate(model, road, current=1.0, duration=DURATION, sample_rate=SAMPLE_RATE)

    integrate()  # compile
    t_run, result = best_time(integrate, 10)
    packed = problem("ISO k=7 12 m/s", road, DURATION, 1.0, model)
    t_case, _ = best_time(lambda: run_cargoride(packed), 10)
    data = result.data
    pallet = [data[name].values for name in ("z_p_acc", "theta_p_acc", "phi_p_acc")]
    positions = item_positions(model)
    acc = point_acceleration(positions, *pallet)
    signals = acc.shape[0] * acc.shape[1]
    one = np.ascontiguousarray(acc[0, 2])
    b, a = scipy.signal.butter(2, 0.1)
    t_filter, _ = best_time(lambda: scipy.signal.lfilter(b, a, one), 200)
    fn = octave_grid()
    vertical = standard_profile("mil_std_810h_common_carrier").axes["vertical"]
    psd = acceleration_psd(acc, SAMPLE_RATE)
    shock_response_spectrum(acc, SAMPLE_RATE)  # compile
    records = acc.reshape(-1, acc.shape[-1])

    def floor():  # type: ignore[no-untyped-def]
        psd = acceleration_psd(acc, SAMPLE_RATE)
        return grms(psd), shock_response_spectrum_by_scaling(acc, SAMPLE_RATE)

    def user_calls():  # type: ignore[no-untyped-def]
        fresh = Result(data)  # a new Result: nothing computed yet
        return fresh.psd(), fresh.grms(), fresh.srs()

    kept = Result(data)
    kept.psd(), kept.srs()

    def user_calls_kept():  # type: ignore[no-untyped-def]
        return kept.psd(), kept.grms(), kept.srs()

    def cargo_metrics():  # type: ignore[no-untyped-def]
        return Result(data).cargo_metrics()

    def run_path():  # type: ignore[no-untyped-def]
        """What ``cargoride run`` computes for its summary, cargo table and PSD/SRS figures
        (``cli/run.py`` write_outputs, without the files and the FDS)."""
        fresh, options = Result(data), CargoOptions()
        fresh.metrics()
        fresh.cargo_metrics(options)
        return fresh.psd(options), fresh.srs(q=options.q)

    timed = {
        "PSD, scipy.signal.welch of the 9 records": lambda: scipy.signal.welch(
            acc, SAMPLE_RATE, nperseg=2000, noverlap=1000, axis=-1
        ),
        "PSD (Welch, 2 s Hann, 50 %), 9 records alone": lambda: [
            acceleration_psd(r, SAMPLE_RATE) for r in records
        ],
        "PSD of the 9 records together (3 transforms)": lambda: acceleration_psd(acc, SAMPLE_RATE),
        "Grms 1-200 Hz from the PSD": lambda: grms(psd),
        f"SRS maximax/primary/residual, {fn.size} freq": lambda: shock_response_spectrum(
            acc, SAMPLE_RATE
        ),
        "SRS by scaling (3 items + 2 records)": lambda: shock_response_spectrum_by_scaling(
            acc, SAMPLE_RATE
        ),
        "PSD + Grms + SRS by linearity (the floor)": floor,
        "Result.psd() + .grms() + .srs() (xarray)": user_calls,
        "the same, spectra kept (xarray only)": user_calls_kept,
        "Result.cargo_metrics()": cargo_metrics,
        "Result.metrics() (grms_x..z included)": lambda: Result(data).metrics(),
        "cargoride run: metrics, cargo, psd(), srs()": run_path,
        "cushion response (3 axes x 3 items)": lambda: cushion_response(
            acc, SAMPLE_RATE, Cushion(np.array([8.0, 8.0, 12.0]), 0.2)
        ),
        "band margins vs MIL-STD-810H vertical": lambda: band_margins(psd, vertical),
        f"FDS/ERS from the PSD, {fn.size} freq": lambda: fatigue_spectra_from_psd(
            psd.frequency, psd.density, fn, DURATION
        ),
        "FDS/ERS from time, 24 freq, 1 signal": lambda: fatigue_spectra_from_time(
            one, SAMPLE_RATE, octave_grid(1.0, 200.0, 3)
        ),
        "ISO 2631 Wk a_w/VDV/MTVV (9 signals)": lambda: ride_metrics(acc, SAMPLE_RATE, "Wk"),
        "moving RMS + kurtosis": lambda: (moving_rms(acc, SAMPLE_RATE), kurtosis(acc)),
    }
    print(f"case: {signals} signals (items x axes) of {one.size} samples")
    print(f"integration of the case (compiled DP5 alone): {1e3 * t_case:8.2f} ms")
    print(f"simulate() of the case (road, packing, Dataset): {1e3 * t_run:8.2f} ms")
    print(f"lfilter, one signal:      {1e3 * t_filter:8.3f} ms\n")
    print(f"{'metric':44s} {'ms':>8s} {'/ integration':>14s} {'/ lfilter':>10s}")
    for name, fn_call in timed.items():
        t, _ = best_time(fn_call, 10)
        print(f"{name:44s} {1e3 * t:8.2f} {t / t_case:14.2f} {t / t_filter:10.1f}")
    floors = {
        "integration": lambda: run_cargoride(packed),
        "PSD + Grms + SRS by linearity": floor,
        "Result.psd() + .grms() + .srs()": user_calls,
        "Result.cargo_metrics()": cargo_metrics,
        "cargoride run: metrics, cargo, psd(), srs()": run_path,
    }
    best = dict.fromkeys(floors, np.inf)
    cpu = dict.fromkeys(floors, np.inf)
    for _ in range(ROUNDS):  # alternating, so that a loaded machine slows all alike
        for name, fn_call in floors.items():
            start, start_cpu = time.perf_counter(), time.thread_time()
            fn_call()
            cpu[name] = min(cpu[name], time.thread_time() - start_cpu)
            best[name] = min(best[name], time.perf_counter() - start)
    print(f"\nalternating, best of {ROUNDS} rounds (the issue's floor: <= 1 x the integration);")
    print("CPU time of this thread too: a call longer than the scheduler's slice is preempted")
    print("on a loaded machine, its CPU time is not")
    print(f"{'':44s} {'ms':>8s} {'ratio':>8s} {'CPU ms':>8s} {'ratio':>8s}")
    for name, t in best.items():
        ratio, c = t / best["integration"], cpu[name]
        cpu_ratio = c / cpu["integration"]
        print(f"{name:44s} {1e3 * t:8.2f} {ratio:8.2f} {1e3 * c:8.2f} {cpu_ratio:8.2f}")


if __name__ == "__main__":
    main()
