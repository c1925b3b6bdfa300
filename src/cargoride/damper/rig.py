"""A virtual universal testing machine (UTM): the records a damper test would give.

The actuator drives a sinusoidal displacement ``x = amplitude sin(2 pi f t)`` from rest at
``x = 0`` (paper §2: 0.25 and 0.5 Hz, +-15 mm, 0 / 0.5 / 1 / 1.5 / 2 A), the damper model
(:func:`cargoride.damper.spencer.prescribed_motion_force`) gives the force, and the
load-cell channel may add what a real one does:

- white Gaussian noise, absolute (``noise_std`` [N]) and/or relative to the record's peak force
  (``relative_noise`` [-]; "1 % noise" is ``relative_noise=0.01``);
- a zero offset (``force_offset`` [N]);
- a delay of the force channel behind the displacement channel (``force_delay`` [s]):
  ``F_recorded(t) = F(t - delay)``, holding the first value before the motion starts.

The records are :class:`~cargoride.damper.records.TestRecord` objects (velocity derived from the
displacement, as for a file) and can be written as CSV with :func:`write_records`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TypeAlias

import numpy as np

from cargoride.damper.record_files import write_csv
from cargoride.damper.records import TestRecord
from cargoride.damper.spencer import (
    CURRENT_PARAMETERS,
    HEADER,
    LAW_ROW,
    SpencerDamper,
    prescribed_motion_force,
)
from cargoride.errors import (
    InputError,
    SimulationError,
    check_finite,
    check_non_negative,
    check_positive,
)

ForceModel: TypeAlias = Callable[[np.ndarray, np.ndarray, np.ndarray, float], np.ndarray]
"""A damper model as a function ``(time [s], displacement [m], velocity [m/s], current [A])``
-> force [N] (tension positive), e.g. the design model of :mod:`cargoride.damper.design`."""

PAPER_FREQUENCIES = (0.25, 0.5)
PAPER_CURRENTS = (0.0, 0.5, 1.0, 1.5, 2.0)
PAPER_AMPLITUDE = 0.015
MAX_SAMPLES = 10_000_000
"""Most samples one test record may have (80 MB per channel). [-]"""


def stable_substeps(
    packed: np.ndarray,
    current: float,
    sample_interval: float,
    peak_velocity: float,
    step_factor: float = 0.25,
    max_substeps: int = 2000,
) -> int:
    """RK4 substeps per sample interval that keep ``h * lambda <= step_factor``.

    ``lambda`` [1/s] bounds the fastest rate of the Spencer internal states: the
    Bouc-Wen decay near saturation, ``n (beta + gamma) z_max^(n-1) |x_dot|``, plus the linear
    rates ``A alpha / (c0 + c1)`` and ``k0 / (c0 + c1)``.

    Parameters
    ----------
    packed : a damper packed by :meth:`SpencerDamper.pack`.
    current : the current it is driven at. [A]
    sample_interval : time between samples. [s]
    peak_velocity : largest |x_dot| of the motion. [m/s]
    step_factor : target ``h * lambda``. [-]
    max_substeps : upper limit.
    """
    if packed[0] != 0.0:
        return 1
    values = {}
    for i, name in enumerate(CURRENT_PARAMETERS):
        row = packed[HEADER + i * LAW_ROW : HEADER + (i + 1) * LAW_ROW]
        c = row[1:]
        if row[0] == 1.0:
            values[name] = float(c[0] + c[1] * (1.0 - math.exp(-c[2] * current)))
        else:
            values[name] = float(np.polynomial.polynomial.polyval(current, c))
            if row[0] == 2.0:  # clamped
                values[name] = max(values[name], 0.0)
    n = packed[1]
    damping = max(values["c0"] + values["c1"], 1e-30)
    shape = max(values["beta"] + values["gamma"], 0.0)
    z_max = (values["A"] / shape) ** (1.0 / n) if shape > 0 else 0.0
    rate = n * shape * z_max ** (n - 1.0) * peak_velocity
    rate += (values["A"] * values["alpha"] + max(values["k0"], 0.0)) / damping
    if not math.isfinite(rate):  # A / (beta + gamma) overflows for a subnormal beta + gamma
        return max_substeps
    return int(min(max_substeps, max(1, math.ceil(sample_interval * rate / step_factor))))


def run_test(
    damper: SpencerDamper | ForceModel,
    frequency: float,
    amplitude: float,
    current: float,
    *,
    cycles: float = 3.0,
    sample_rate: float = 200.0,
    noise_std: float = 0.0,
    relative_noise: float = 0.0,
    force_offset: float = 0.0,
    force_delay: float = 0.0,
    seed: int | np.random.Generator | None = None,
) -> TestRecord:
    """One sinusoidal test of ``damper`` on the virtual UTM.

    Parameters
    ----------
    damper : the damper model: a Spencer damper, or any :data:`ForceModel` function.
    frequency : excitation frequency. [Hz]
    amplitude : displacement amplitude. [m]
    current : constant coil current. [A]
    cycles : test length in periods. [-]
    sample_rate : recorder sample rate. [Hz]
    noise_std : standard deviation of additive load-cell noise. [N]
    relative_noise : further noise, as a fraction of the noise-free peak |force|. [-]
    force_offset : load-cell zero offset. [N]
    force_delay : delay of the force channel behind the displacement channel. [s]
    seed : random seed or generator for the noise.

    Returns
    -------
    TestRecord
        time [s], displacement [m], force [N] (velocity derived from displacement), with the
        test settings in ``metadata``.
    """
    check_positive("frequency", frequency)
    check_positive("amplitude", amplitude)
    check_positive("cycles", cycles)
    check_positive("sample_rate", sample_rate)
    check_non_negative("noise_std", noise_std)
    check_non_negative("relative_noise", relative_noise)
    check_finite("force_offset", force_offset)
    check_non_negative("force_delay", force_delay)
    if not force_delay < 0.25 / frequency:
        raise InputError(
            "force_delay", force_delay,
            f"< {0.25 / frequency:g} s, a quarter period of the {frequency:g} Hz test (a delay d "
            "turns the loop by 2 pi f d: beyond a quarter period it no longer dissipates energy "
            "and the record is refused when read)",
        )  # fmt: skip
    check_non_negative("current", current)
    if isinstance(damper, SpencerDamper) and current > damper.max_input:
        raise InputError("current", current, f"0..{damper.max_input} {damper.input_unit}")
    if sample_rate < 20 * frequency:
        raise InputError("sample_rate", sample_rate, f">= {20 * frequency:g} Hz (20 per cycle)")
    samples = cycles * sample_rate / frequency
    if not samples <= MAX_SAMPLES:
        raise InputError(
            "cycles * sample_rate / frequency", f"{samples:.3g} samples",
            f"at most {MAX_SAMPLES:g} samples per record (fewer cycles or a lower sample rate)",
        )  # fmt: skip
    dt = 1.0 / sample_rate
    n = int(round(samples)) + 1
    t = np.arange(n) * dt
    w = 2.0 * np.pi * frequency
    x = amplitude * np.sin(w * t)
    v = amplitude * w * np.cos(w * t)
    if isinstance(damper, SpencerDamper):
        packed = damper.pack()
        substeps = stable_substeps(packed, current, dt, amplitude * w)
        command = np.full(n, float(current))
        force = prescribed_motion_force(packed, t, x, v, command, substeps)
        if not np.all(np.isfinite(force)):
            i = int(np.argmax(~np.isfinite(force)))
            raise SimulationError(
                f"damper force is not finite at t = {t[i]:g} s of the {frequency:g} Hz, "
                f"{current:g} A test: check the damper's parameters",
                float(t[i]),
                "damper force",
            )
        name = damper.provenance or "unnamed Spencer damper"
    else:
        force = np.asarray(damper(t, x, v, float(current)), dtype=float)
        if force.shape != t.shape or not np.all(np.isfinite(force)):
            raise InputError("damper model output", force.shape, f"{n} finite forces [N]")
        name = str(getattr(damper, "__doc__", None) or getattr(damper, "__name__", "damper model"))
    if force_delay > 0:
        force = np.interp(t - force_delay, t, force, left=force[0])
    rng = np.random.default_rng(seed)
    std = math.hypot(noise_std, relative_noise * float(np.max(np.abs(force))))
    if std > 0:
        force = force + rng.normal(0.0, std, n)
    force = force + force_offset
    metadata = {
        "source": "cargoride virtual UTM (cargoride.damper.rig)",
        "damper": " ".join(str(name).split()),
        "cycles": f"{cycles:g}",
        "sample_rate": f"{sample_rate:g} Hz",
        "noise_std": f"{std:.6g} N",
        "force_offset": f"{force_offset:g} N",
        "force_delay": f"{force_delay:g} s",
    }
    return TestRecord(
        time=t,
        displacement=x,
        force=force,
        current=float(current),
        frequency=float(frequency),
        amplitude=float(amplitude),
        metadata=metadata,
    )


def run_programme(
    damper: SpencerDamper | ForceModel,
    frequencies: Sequence[float] = PAPER_FREQUENCIES,
    currents: Sequence[float] = PAPER_CURRENTS,
    seed: int | None = 0,
    amplitude: float = PAPER_AMPLITUDE,
    **options: float,
) -> list[TestRecord]:
    """The test programme: every frequency at every current (paper §2 by default).

    Every test has the same ``amplitude``; the other ``options`` are passed to :func:`run_test`
    (cycles, sample rate, noise ...); the noise of each record comes from one generator seeded
    with ``seed``.

    Parameters
    ----------
    damper : the damper model: a Spencer damper, or any :data:`ForceModel` function.
    frequencies : the test frequencies. [Hz]
    currents : the coil currents, each tested at every frequency. [A]
    seed : seed of the one random generator that gives every record its noise.
    amplitude : displacement amplitude of every test. [m]
    **options : forwarded to :func:`run_test` (``cycles``, ``sample_rate``, ``noise_std``,
        ``relative_noise``, ``force_offset``, ``force_delay``).

    Returns
    -------
    list of TestRecord
        One record per (frequency, current), frequencies outermost.
    """
    if not frequencies or not currents:
        raise InputError("test programme", (frequencies, currents), "frequencies and currents")
    rng = np.random.default_rng(seed)
    return [
        run_test(damper, f, amplitude, i, seed=rng, **options)  # type: ignore[arg-type]
        for f in frequencies
        for i in currents
    ]


def record_file_name(record: TestRecord, prefix: str = "record") -> str:
    """``<prefix>_<f>Hz_<I>A.csv``, a name :func:`~cargoride.damper.records.read_csv` parses."""
    return f"{prefix}_{record.frequency:.4g}Hz_{record.current:.4g}A.csv"


def write_records(
    records: Sequence[TestRecord],
    folder: str | Path,
    prefix: str = "record",
    overwrite: bool = False,
) -> list[Path]:
    """Write records as CSV files into ``folder`` (created if missing); return the paths.

    Parameters
    ----------
    records : the test records; no two may share a frequency and current.
    folder : the output folder.
    prefix : start of each file name (see :func:`record_file_name`); no path separator.
    overwrite : replace existing files instead of refusing to write.

    Returns
    -------
    list of pathlib.Path
        The files written, one per record, in order.
    """
    folder = Path(folder)
    if not prefix or prefix in (".", "..") or any(sep in prefix for sep in ("/", "\\", os.sep)):
        raise InputError(
            "prefix",
            prefix,
            "a file name prefix without a path separator (files stay in the folder)",
        )
    if folder.exists() and not folder.is_dir():
        raise InputError("output folder", str(folder), "a folder (a file of that name exists)")
    paths = [folder / record_file_name(r, prefix) for r in records]
    if len(set(paths)) != len(paths):
        raise InputError("records", "two records with one frequency and current", "unique tests")
    if not overwrite:
        for p in paths:
            if p.exists():
                raise InputError("output file", str(p), "a new file (or overwrite=True)")
    for record, p in zip(records, paths, strict=True):
        record.with_(source=str(p)).check()  # what read_csv would refuse is not written
    for record, p in zip(records, paths, strict=True):
        write_csv(record, p)
    return paths
