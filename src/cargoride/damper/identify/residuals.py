"""The model force on a test record and its normalised error (NRMSE)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from cargoride.damper.records import TestRecord
from cargoride.damper.rig import stable_substeps
from cargoride.damper.spencer import (
    SpencerDamper,
    prescribed_motion_force,
)
from cargoride.errors import InputError

INVALID_RESIDUAL = 10.0  # residual of an inadmissible candidate (NRMSE units)


@njit(nogil=True, cache=True)
def record_residuals(p, t, x, v, command, force, fit_from, substeps, fit_offset, out):
    """Normalised residual of one record into ``out``; returns the sum of squares."""
    model = prescribed_motion_force(p, t, x, v, command, substeps)
    n = t.shape[0]
    m = n - fit_from
    mean = 0.0
    for i in range(fit_from, n):
        mean += force[i]
    mean /= m
    var = 0.0
    for i in range(fit_from, n):
        var += (force[i] - mean) ** 2
    scale = 1.0 / math.sqrt(var / m) / math.sqrt(m)
    offset = 0.0
    if fit_offset:
        for i in range(fit_from, n):
            offset += model[i] - force[i]
        offset /= m
    total = 0.0
    for i in range(fit_from, n):
        r = (model[i] - force[i] - offset) * scale
        if not math.isfinite(r):
            r = INVALID_RESIDUAL
        out[i - fit_from] = r
        total += r * r
    return total


@dataclass
class PreparedRecord:
    """One record as the compiled kernel wants it."""

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    command: np.ndarray
    force: np.ndarray
    fit_from: int
    current: float
    dt: float
    peak_velocity: float

    @property
    def size(self) -> int:
        return self.t.size - self.fit_from


def prepare_record(
    record: TestRecord, warmup_cycles: float, cycles: float | None = None
) -> PreparedRecord:
    """The record for the kernel; with ``cycles``, only its first ``warmup + cycles`` periods."""
    if cycles is not None:
        end = np.searchsorted(
            record.time - record.time[0], (warmup_cycles + cycles) * record.period + 1e-9, "right"
        )
        record = record.with_(
            time=record.time[:end],
            displacement=record.displacement[:end],
            force=record.force[:end],
            velocity=record.v[:end],
        )
    t = np.ascontiguousarray(record.time - record.time[0])
    fit_from = int(np.searchsorted(t, warmup_cycles * record.period))
    if t.size - fit_from < 10:
        raise InputError(
            "warmup_cycles",
            warmup_cycles,
            f"fewer than the record's {record.cycles:.2f} cycles",
            record.source,
        )
    # The model starts at rest at the first sample: y = x[0] in the record's coordinates.
    x = np.ascontiguousarray(record.displacement - record.displacement[0])
    return PreparedRecord(
        t=t,
        x=x,
        v=np.ascontiguousarray(record.v),
        command=np.full(t.size, record.current),
        force=np.ascontiguousarray(record.force),
        fit_from=fit_from,
        current=record.current,
        dt=float(np.max(np.diff(t))),
        peak_velocity=float(np.max(np.abs(record.v))),
    )


def simulate_record(
    damper: SpencerDamper, record: TestRecord, step_factor: float = 0.5
) -> np.ndarray:
    """The model force [N] of ``damper`` driven by the record's displacement and velocity.

    The model starts at rest at the first sample (internal states ``y = x[0]``, ``z = 0``), as a
    record of the virtual rig does.

    Parameters
    ----------
    damper : the Spencer damper to simulate.
    record : the test record whose displacement, velocity and current drive the model.
    step_factor : target ``h * lambda`` of the RK4 substeps between samples (see
        :func:`cargoride.damper.rig.stable_substeps`). [-]

    Returns
    -------
    numpy.ndarray
        The model force at each sample of the record. [N]
    """
    prepared = prepare_record(record, 0.0)
    packed = damper.pack()
    substeps = stable_substeps(
        packed, record.current, prepared.dt, prepared.peak_velocity, step_factor
    )
    return prescribed_motion_force(
        packed, prepared.t, prepared.x, prepared.v, prepared.command, substeps
    )


def nrmse(measured: np.ndarray, model: np.ndarray, fit_offset: bool = False) -> float:
    """Normalised root-mean-square error ``rms(model - measured) / std(measured)``. [-]

    The one definition of the force NRMSE; :func:`record_residuals` is its compiled form on the
    fitted samples of a record (its sum of squares is ``nrmse**2``).

    Parameters
    ----------
    measured : measured values (their standard deviation normalises the error).
    model : model values, same shape.
    fit_offset : remove the mean residual (a load-cell offset) first.

    Returns
    -------
    float
        The NRMSE. [-]

    >>> round(nrmse(np.array([1.0, -1.0, 1.0, -1.0]), np.array([1.1, -0.9, 1.1, -0.9])), 3)
    0.1
    """
    f = np.asarray(measured, dtype=float)
    residual = np.asarray(model, dtype=float) - f
    if fit_offset:
        residual = residual - residual.mean()
    return float(np.sqrt(np.mean(residual**2)) / np.std(f))


def record_nrmse(
    damper: SpencerDamper,
    record: TestRecord,
    warmup_cycles: float = 1.0,
    fit_offset: bool = False,
) -> float:
    """Force NRMSE (:func:`nrmse`) of ``damper`` on ``record`` after ``warmup_cycles``. [-]

    Parameters
    ----------
    damper : the damper model.
    record : the test record.
    warmup_cycles : periods at the start of the record left out. [-]
    fit_offset : remove the mean residual (a load-cell offset) first.

    Returns
    -------
    float
        The NRMSE over the samples after the warm-up. [-]
    """
    model = simulate_record(damper, record)
    keep = record.time - record.time[0] >= warmup_cycles * record.period - 1e-12
    return nrmse(record.force[keep], model[keep], fit_offset)
