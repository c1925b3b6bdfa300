"""Damper test records: what a universal testing machine (UTM) gives, and the record's checks.

A :class:`TestRecord` holds one sinusoidal displacement test at one coil current: sample times,
displacement, velocity, force, and the test's current, frequency and amplitude, all in SI units
and in cargoride's sign convention (docs/model.md): **displacement positive in extension, force
positive in tension**, so that a damper resisting extension gives a positive force and every loop
``integral F dx`` dissipates energy.

Velocity is taken from the file when it has a velocity channel; otherwise it is derived from the
displacement by a Savitzky-Golay filter (a cubic fitted over a window of about 1/20 of the test
period, differentiated analytically, :func:`smooth_velocity`), which is smooth where a finite
difference would amplify sensor noise and, unlike a spectral derivative, does not need a whole
number of cycles. Reading and writing record files: :mod:`cargoride.damper.record_files`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import ClassVar

import numpy as np
from scipy.signal import savgol_filter

from cargoride.damper.spencer import SCALAR_BOUNDS, loop_energy
from cargoride.errors import InputError

CHANNELS = ("time", "displacement", "velocity", "force", "current")
REQUIRED_CHANNELS = ("time", "displacement", "force")
SIGN_CONVENTION = "displacement positive in extension, force positive in tension"
MIN_SAMPLES_PER_CYCLE = 20


@dataclass(frozen=True, eq=False)
class TestRecord:
    """One sinusoidal displacement test of a damper at one current (SI units).

    Parameters
    ----------
    time : sample times, strictly increasing. [s]
    displacement : extension of the damper. [m]
    force : damper force, positive in tension. [N]
    current : coil current during the test. [A]
    frequency : excitation frequency. [Hz]
    amplitude : displacement amplitude; estimated as half the peak-to-peak displacement when
        not given. [m]
    velocity : extension rate; derived with :func:`smooth_velocity` when not given. [m/s]
    metadata : free text from the file header (units, sign convention, source).
    source : the file the record came from (for error messages).
    """

    __test__: ClassVar[bool] = False  # not a pytest test class

    time: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    current: float
    frequency: float
    amplitude: float | None = None
    velocity: np.ndarray | None = None
    metadata: dict[str, str] = field(default_factory=dict)
    source: str = "<memory>"
    velocity_source: str = "measured"

    def __post_init__(self) -> None:
        for name in ("time", "displacement", "force"):
            object.__setattr__(self, name, np.ascontiguousarray(getattr(self, name), dtype=float))
        for name in ("current", "frequency"):
            value = getattr(self, name)
            try:
                object.__setattr__(self, name, float(value))
            except (TypeError, ValueError):
                raise InputError(name, value, "a number", self.source) from None
        if not self.time.shape == self.displacement.shape == self.force.shape:
            raise InputError(
                "time/displacement/force lengths",
                (self.time.size, self.displacement.size, self.force.size),
                "one length for every channel",
                self.source,
            )
        if self.amplitude is None:
            with np.errstate(invalid="ignore"):  # inf - inf: check() reports the channel
                amplitude = (
                    0.5 * float(np.ptp(self.displacement)) if self.displacement.size else 0.0
                )
            object.__setattr__(self, "amplitude", amplitude)
        else:
            object.__setattr__(self, "amplitude", float(self.amplitude))
        if self.velocity is None:
            velocity = np.full(self.time.shape, np.nan)
            if (
                self.time.size >= 5
                and np.all(np.isfinite(self.time))
                and np.all(np.isfinite(self.displacement))
                and np.all(np.diff(self.time) > 0)
                and math.isfinite(self.frequency)
                and self.frequency > 0
            ):
                with np.errstate(over="ignore", invalid="ignore"):  # check() reports inf/NaN
                    velocity = smooth_velocity(self.time, self.displacement, self.frequency)
            object.__setattr__(self, "velocity", velocity)
            object.__setattr__(self, "velocity_source", "savitzky-golay")
        else:
            object.__setattr__(self, "velocity", np.ascontiguousarray(self.velocity, dtype=float))
            if self.v.shape != self.time.shape:
                raise InputError("velocity length", self.v.size, "the length of time", self.source)

    @property
    def v(self) -> np.ndarray:
        """The velocity channel (never None after construction). [m/s]"""
        assert self.velocity is not None
        return self.velocity

    @property
    def period(self) -> float:
        """Test period ``1 / frequency``. [s]"""
        return 1.0 / self.frequency

    @property
    def cycles(self) -> float:
        """Number of test periods the record covers. [-]"""
        return float(self.time[-1] - self.time[0]) * self.frequency

    @property
    def sample_rate(self) -> float:
        """Mean sample rate. [Hz]"""
        return (self.time.size - 1) / float(self.time[-1] - self.time[0])

    @property
    def label(self) -> str:
        """A short name: the file name, or frequency and current."""
        if self.source != "<memory>":
            return Path(self.source).name
        return f"{self.frequency:g} Hz, {self.current:g} A"

    def cycle_energies(self) -> np.ndarray:
        """Energy ``integral F dx`` absorbed in each full test period from the start. [J]"""
        t0 = self.time[0]
        n_full = int(math.floor(self.cycles + 1e-9))
        energies = []
        for k in range(n_full):
            inside = (self.time >= t0 + k * self.period) & (self.time <= t0 + (k + 1) * self.period)
            with np.errstate(over="ignore", invalid="ignore"):  # check() reports inf/NaN
                energies.append(loop_energy(self.displacement[inside], self.force[inside]))
        return np.asarray(energies)

    def last_cycles(self, cycles: float = 1.0) -> np.ndarray:
        """Boolean mask of the samples in the last ``cycles`` test periods."""
        return self.time >= self.time[-1] - cycles * self.period - 1e-12

    def with_(self, **changes: object) -> TestRecord:
        """A copy with some fields changed."""
        return replace(self, **changes)  # type: ignore[arg-type]

    def check(self, min_cycles: float = 1.5) -> TestRecord:
        """Check that the record can be used for identification; return it.

        Checks: one length for all channels, finite values, strictly increasing time, a positive
        frequency and amplitude, a non-negative current, at least ``min_cycles`` periods and
        20 samples per period, and that every full loop dissipates energy.

        Raises
        ------
        InputError
            naming the file, the problem, and what to change.
        """
        src = self.source
        n = self.time.size
        if n < 2 * MIN_SAMPLES_PER_CYCLE:
            raise InputError("number of samples", n, f">= {2 * MIN_SAMPLES_PER_CYCLE}", src)
        for name in ("time", "displacement", "velocity", "force"):
            values = getattr(self, name)
            bad = ~np.isfinite(values)
            if np.any(bad) and not (name == "velocity" and self.velocity_source != "measured"):
                i = int(np.argmax(bad))
                raise InputError(
                    f"{name} at sample {i}",
                    float(values[i]),
                    "finite values in every channel (remove or fill NaN/inf samples)",
                    src,
                )
        steps = np.diff(self.time)
        if np.any(steps <= 0):
            i = int(np.argmax(steps <= 0)) + 1
            raise InputError(
                f"time at sample {i}",
                float(self.time[i]),
                f"strictly increasing time (sample {i - 1} is at {self.time[i - 1]!r} s): "
                "the time column is not monotone",
                src,
            )
        if not math.isfinite(self.frequency) or self.frequency <= 0:
            raise InputError("frequency", self.frequency, "a finite number > 0 [Hz]", src)
        stroke = SCALAR_BOUNDS["stroke"][1]
        if (
            not self.amplitude
            or not math.isfinite(self.amplitude)
            or not 0 < self.amplitude <= stroke
        ):
            raise InputError(
                "amplitude",
                self.amplitude,
                f"a number > 0 and <= {stroke:g} m (a damper's stroke)",
                src,
            )
        if not math.isfinite(self.current) or self.current < 0:
            raise InputError("current", self.current, "a finite number >= 0 [A]", src)
        bad_v = ~np.isfinite(self.v)
        if np.any(bad_v):
            i = int(np.argmax(bad_v))
            raise InputError(f"velocity at sample {i}", float(self.v[i]), "finite values", src)
        if self.cycles < min_cycles:
            raise InputError(
                "number of cycles",
                round(self.cycles, 3),
                f">= {min_cycles} periods of {self.frequency:g} Hz (record a longer test)",
                src,
            )
        per_cycle = self.sample_rate / self.frequency
        if per_cycle < MIN_SAMPLES_PER_CYCLE:
            raise InputError(
                "samples per cycle",
                round(per_cycle, 1),
                f">= {MIN_SAMPLES_PER_CYCLE} (sample faster than "
                f"{MIN_SAMPLES_PER_CYCLE * self.frequency:g} Hz)",
                src,
            )
        energies = self.cycle_energies()
        if energies.size and not np.all(energies > 0):
            k = int(np.argmax(~(energies > 0)))
            raise InputError(
                f"loop energy of cycle {k + 1} of {energies.size}",
                f"{energies[k]:.4g} J",
                "> 0: the loop generates energy instead of dissipating it; check the sign "
                f"convention ({SIGN_CONVENTION}) and the delay between force and displacement "
                "channels",
                src,
            )
        return self


def smooth_velocity(
    time: np.ndarray, displacement: np.ndarray, frequency: float, window_fraction: float = 0.05
) -> np.ndarray:
    """Velocity from displacement by a Savitzky-Golay derivative. [m/s]

    A cubic is fitted by least squares over a sliding window of about ``window_fraction`` of the
    test period (at least 7 samples) and differentiated; the mean sample interval is used, so the
    sampling should be close to uniform.

    Parameters
    ----------
    time : sample times. [s]
    displacement : displacement samples. [m]
    frequency : test frequency, which sets the window. [Hz]
    window_fraction : window length as a fraction of the period. [-]
    """
    t = np.asarray(time, dtype=float)
    x = np.asarray(displacement, dtype=float)
    dt = float(t[-1] - t[0]) / (t.size - 1)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        wanted = np.float64(window_fraction) / (np.float64(frequency) * dt)
    # tiny or huge frequency * dt (1e-300 Hz, 1e300 s): the window is the whole record
    window = int(round(wanted)) if math.isfinite(wanted) and wanted < t.size else t.size
    window = max(7, window | 1)
    window = min(window, t.size if t.size % 2 else t.size - 1)
    polyorder = min(3, window - 1)
    return savgol_filter(x, window, polyorder, deriv=1, delta=dt, mode="interp")
