"""Semi-active control laws of the MR dampers: the law a user picks, checked and packed.

The command of each damper is computed in the compiled kernel
(:func:`cargoride.solver.kernel.law_command`) from the sensors a law may use, with the sign
conventions of the literature: for one damper between the pallet (sprung side, vertical
velocity ``v_s`` and acceleration ``a_s`` at the mount) and the chassis (unsprung side, ``v_u``),
``v_rel = v_s - v_u`` (extension positive); the command ``I`` lies in ``[0, I_max]``.

=================== ======================================================================
law                 command
=================== ======================================================================
constant            the given current (no controller)
skyhook             ``I_max`` if ``v_s v_rel >= 0`` else 0 (Karnopp, Crosby, Harwood 1974)
skyhook_continuous  if ``v_s v_rel >= 0``: ``clip(c_sky |v_s| / F_ref I_max, 0, I_max)``, else 0
groundhook          ``I_max`` if ``-v_u v_rel >= 0`` else 0 (Valasek et al. 1997)
hybrid              ``sigma = alpha v_s - (1 - alpha) v_u``; ``I_max`` if ``sigma v_rel >= 0``
                    else 0 (Goncalves, Ahmadian 2003)
add                 ``I_max`` if ``a_s v_rel > 0`` else 0 (Savaresi et al. 2005)
sh_add              the skyhook rule if ``a_s^2 - w_c^2 v_s^2 <= 0``, else the ADD rule
                    (Savaresi, Spelta 2007; ``w_c`` the crossover frequency)
clipped_optimal     ``I_max`` if ``(f_c - f) f > 0`` else 0, ``f`` the measured damper force,
                    ``f_c`` the desired force of an LQR on the linear model (Dyke, Spencer,
                    Sain, Carlson 1996)
force_tracking      the current at which the damper model, its internal states held, gives
                    ``f_c`` (bisection in ``[0, I_max]``; the nearer bound if none does)
schedule            a table of ``(t, I)``: ``I`` interpolated linearly at the sample's time,
                    the first and last values held before and after the table
=================== ======================================================================

The desired forces ``f_c = -K [q, v]`` of the two last laws come from full-state feedback of
the linear model with the four damper forces as inputs (:func:`cargoride.solver.system.
lqr_gains`): Bryson's rule weights the pallet's heave, pitch and roll by ``1 /
lqr_displacement^2`` and their rates by ``1 / lqr_velocity^2``, each force by ``1 / f_ref^2``.

Every law but ``constant`` is sampled and held at ``rate``: the law is evaluated on the state
at each controller sample and its command held until the next sample. The integrator's steps
span the samples while the command does not change and end at a sample where it does, so the
right-hand side stays smooth inside every step (docs/control.md).

The controller does not need to see the true state: each sensor of :data:`SENSORS` may have
seeded noise, a first-order low-pass and a delay (:class:`Sensor`), applied at the controller
samples in that order; the held command may be slew-rate limited (``slew_rate``, at most
``slew_rate / rate`` of change from one sample to the next).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cargoride.csv_files import read_csv_table
from cargoride.errors import (
    InputError,
    UnknownNameError,
    check_finite,
    check_non_negative,
    check_positive,
    within,
)

LAWS = (
    "constant",
    "skyhook",
    "skyhook_continuous",
    "groundhook",
    "hybrid",
    "add",
    "sh_add",
    "clipped_optimal",
    "force_tracking",
    "schedule",
)
"""The control laws, in the order of their compiled id (``kernel.LAW_*``)."""
DESIRED_FORCE_LAWS = ("clipped_optimal", "force_tracking")
"""The laws that follow the LQR's desired force."""
FEEDBACK_LAWS = tuple(law for law in LAWS if law not in ("constant", "schedule"))
"""The laws that read the state (every law but the constant current and the time schedule)."""
MAX_SCHEDULE = 100_000
"""The most points of a ``schedule`` table."""
SHOWN_SCHEDULE = 4
"""The most points :meth:`ControlLaw.describe` shows; a longer table is summarised."""

N_LAW_PARAMETERS = 6
"""Packed per damper: law id, I_max [A], c_sky [N s/m], F_ref [N], alpha [-], w_c [rad/s]."""
SENSORS = ("v_s", "v_u", "a_s", "v_rel", "stroke", "force")
"""The controller's sensors at each damper, in their compiled order: the pallet's absolute
vertical velocity [m/s] and acceleration [m/s^2] at the mount (``v_s``, ``a_s``), the chassis'
velocity there (``v_u``), the extension rate (``v_rel``) and extension from static
(``stroke``) [m], and the damper force (``force``, tension positive) [N]."""
N_SENSOR_PARAMETERS = 3
"""Packed per sensor: the low-pass' coefficient per sample (1: none), the delay in samples and
the noise's standard deviation."""
N_CONTROLLER_PARAMETERS = len(SENSORS) * N_SENSOR_PARAMETERS + 3
"""Packed per damper by :meth:`ControlLaw.pack_controller`: every sensor's parameters, then the
largest change of the command per sample [A], the noise seed and the delay buffer's length."""
MAX_DELAY_SAMPLES = 10_000
"""The longest sensor delay in controller samples (the delay buffer's length)."""


@dataclass(frozen=True)
class Sensor:
    """What a controller's sensor does to the true signal, at each controller sample.

    Parameters
    ----------
    noise : standard deviation of the Gaussian noise added (seeded by ``ControlLaw.seed``).
        [the sensor's unit]
    cutoff : cut-off of a first-order low-pass on the noisy signal, ``None`` for none; sampled
        at the controller rate as ``y_n = y_(n-1) + a (x_n - y_(n-1))``, ``a = 1 - exp(-2 pi
        cutoff / rate)``, which is exact for a signal held between samples. [Hz]
    delay : the filtered signal reaches the law this late, rounded to whole controller
        samples; before the first ``delay`` the law sees the first sample's value. [s]
    """

    noise: float = 0.0
    cutoff: float | None = None
    delay: float = 0.0

    def __post_init__(self) -> None:
        check_non_negative("noise", self.noise)
        if self.cutoff is not None:
            check_positive("cutoff", self.cutoff)
        check_non_negative("delay", self.delay)

    def pack(self, rate: float) -> tuple[float, float, float]:
        """``(a, delay in samples, noise)`` at the controller ``rate`` [Hz] (``a = 1``: none).

        Parameters
        ----------
        rate : controller sample rate. [Hz]

        Returns
        -------
        tuple of float
            The low-pass coefficient [-], the delay [samples] and the noise [sensor unit].
        """
        a = 1.0 if self.cutoff is None else -math.expm1(-2.0 * math.pi * self.cutoff / rate)
        return a, float(round(self.delay * rate)), float(self.noise)


@dataclass(frozen=True)
class ControlLaw:
    """A semi-active control law, the same for the four dampers.

    Parameters
    ----------
    law : the control law, one of :data:`LAWS`: ``constant``, ``skyhook``,
        ``skyhook_continuous``, ``groundhook``, ``hybrid``, ``add``, ``sh_add``. [-]
    i_max : the largest command; ``None`` takes each damper's ``max_input``. [A or V]
    c_sky : skyhook damping of ``skyhook_continuous``. [N s/m]
    f_ref : force that ``c_sky |v_s|`` is compared with (``skyhook_continuous``); the force
        the LQR of ``clipped_optimal`` and ``force_tracking`` weighs as 1. [N]
    alpha : weight of the skyhook part of ``hybrid``, 0 (groundhook) .. 1 (skyhook). [-]
    crossover : crossover frequency ``w_c`` of ``sh_add``. [rad/s]
    rate : controller sample rate (sample-and-hold). [Hz]
    lqr_displacement : the pallet heave [m] (and pitch, roll [rad]) the LQR of
        ``clipped_optimal`` and ``force_tracking`` weighs as 1 (Bryson's rule); ``inf``: no
        weight. [m or rad]
    lqr_velocity : the same for their rates; ``inf``: no weight. [m/s or rad/s]
    slew_rate : largest rate of change of the command, ``None`` for none; the held command
        changes by at most ``slew_rate / rate`` from one sample to the next. [A/s or V/s]
    sensors : a :class:`Sensor` (or the dict of its fields) by name of :data:`SENSORS`; a
        sensor not named is ideal (the true state). [-]
    seed : seed of the sensors' noise (bit-identical runs for one seed). [-]
    schedule : the ``(t [s], I [A])`` points of the ``schedule`` law, times increasing. [s, A]
    """

    law: str = "constant"
    i_max: float | None = None
    c_sky: float = 2200.0
    f_ref: float = 2000.0
    alpha: float = 0.5
    crossover: float = 2.0 * np.pi * 3.0
    rate: float = 1000.0
    lqr_displacement: float = 0.01
    lqr_velocity: float = 0.1
    slew_rate: float | None = None
    sensors: Mapping[str, Sensor] = field(default_factory=dict)
    seed: int = 0
    schedule: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise UnknownNameError("control.law", str(self.law), LAWS)
        if self.i_max is not None:
            check_positive("control.i_max", self.i_max)
        check_finite("control.c_sky", self.c_sky)
        if self.c_sky < 0:
            raise InputError("control.c_sky", self.c_sky, "a damping >= 0 N s/m")
        check_positive("control.f_ref", self.f_ref)
        check_finite("control.alpha", self.alpha)
        if not 0.0 <= self.alpha <= 1.0:
            raise InputError("control.alpha", self.alpha, "a weight in 0 .. 1")
        check_positive("control.crossover", self.crossover)
        check_positive("control.rate", self.rate)
        for name in ("lqr_displacement", "lqr_velocity"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and value > 0.0 and value == value):
                raise InputError(f"control.{name}", value, "a positive number or inf (no weight)")
        if self.slew_rate is not None:
            check_positive("control.slew_rate", self.slew_rate)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer):
            raise InputError("control.seed", self.seed, "a whole number")
        if not 0 <= int(self.seed) < 2**63:
            raise InputError("control.seed", self.seed, "a whole number in 0 .. 2^63 - 1")
        object.__setattr__(self, "sensors", self._sensors(self.sensors))
        object.__setattr__(self, "schedule", self._schedule(self.schedule))

    def _schedule(self, given: Any) -> tuple[tuple[float, float], ...]:
        """``given`` checked: pairs of finite numbers, times >= 0 and increasing, I >= 0."""
        try:
            table = np.asarray(given, dtype=float).reshape(-1, 2) if len(given) else None
        except (TypeError, ValueError):
            raise InputError("control.schedule", given, "a list of [t, I] pairs") from None
        if table is None:
            if self.law == "schedule":
                raise InputError("control.schedule", [], "at least one [t, I] pair")
            return ()
        if len(table) != len(given) or len(table) > MAX_SCHEDULE:
            raise InputError("control.schedule", given, f"up to {MAX_SCHEDULE} [t, I] pairs")
        if not np.all(np.isfinite(table)):
            raise InputError("control.schedule", given, "finite times [s] and currents [A]")
        if table[0, 0] < 0.0 or np.any(np.diff(table[:, 0]) <= 0.0):
            raise InputError("control.schedule", given, "times >= 0 s, strictly increasing")
        if np.any(table[:, 1] < 0.0):
            raise InputError("control.schedule", given, "currents >= 0 A")
        return tuple((float(t), float(i)) for t, i in table)

    def _sensors(self, given: Mapping[str, Any]) -> dict[str, Sensor]:
        """``given`` checked: known names, each a :class:`Sensor`, delays within the buffer."""
        if not isinstance(given, Mapping):
            raise InputError("control.sensors", given, f"a table by sensor ({', '.join(SENSORS)})")
        out = {}
        for name, sensor in given.items():
            if name not in SENSORS:
                raise InputError("control.sensors", name, f"one of {', '.join(SENSORS)}")
            where = f"control.sensors.{name}"
            if isinstance(sensor, Mapping):
                unknown = set(sensor) - {"noise", "cutoff", "delay"}
                if unknown:
                    raise InputError(where, sorted(unknown)[0], "noise, cutoff or delay")
                try:
                    sensor = Sensor(**sensor)
                except InputError as error:
                    raise within(error, where) from None
            if not isinstance(sensor, Sensor):
                raise InputError(where, sensor, "a Sensor or a table of noise, cutoff, delay")
            if sensor.delay * self.rate > MAX_DELAY_SAMPLES:
                most = f"at most {MAX_DELAY_SAMPLES} controller samples"
                raise InputError(f"{where}.delay", sensor.delay, most)
            out[name] = sensor
        return out

    @property
    def switching(self) -> bool:
        """Whether the law depends on the state (sampled and held at ``rate``)."""
        return self.law != "constant"

    def pack(self, max_inputs: np.ndarray) -> np.ndarray:
        """The law's parameters for each damper, ``(4, N_LAW_PARAMETERS)``.

        ``max_inputs`` is each damper's ``max_input``; a given ``i_max`` above it is refused.
        """
        rows = np.empty((len(max_inputs), N_LAW_PARAMETERS))
        for k, limit in enumerate(max_inputs):
            i_max = float(limit) if self.i_max is None else float(self.i_max)
            if i_max > limit:
                raise InputError("control.i_max", i_max, f"at most the damper's max_input {limit}")
            if self.schedule and max(i for _, i in self.schedule) > i_max:
                raise InputError(
                    "control.schedule", max(i for _, i in self.schedule), f"currents <= {i_max}"
                )
            law = float(LAWS.index(self.law))
            rows[k] = (law, i_max, self.c_sky, self.f_ref, self.alpha, self.crossover)
        return rows

    def pack_controller(self, n_dampers: int) -> np.ndarray:
        """The sensors and actuator of each damper, ``(n_dampers, N_CONTROLLER_PARAMETERS)``.

        Parameters
        ----------
        n_dampers : the number of dampers (one identical row each). [-]

        Returns
        -------
        numpy.ndarray
            Per damper: ``(a, delay [samples], noise)`` of each sensor of :data:`SENSORS`, the
            largest command change per sample [A] (inf: no slew limit), the seed and the delay
            buffer's length (0 without a delay).
        """
        row: list[float] = []
        for name in SENSORS:
            row += self.sensors.get(name, Sensor()).pack(self.rate)
        delays = row[1::N_SENSOR_PARAMETERS]
        step = math.inf if self.slew_rate is None else self.slew_rate / self.rate
        longest = max(delays)
        row += [step, float(self.seed), longest + 1.0 if longest > 0 else 0.0]
        return np.tile(np.asarray(row, dtype=float), (n_dampers, 1))

    def pack_schedule(self) -> np.ndarray:
        """The schedule for the kernel: its length ``n``, then ``n`` times [s], ``n`` currents [A].

        Returns
        -------
        numpy.ndarray
            ``[n, t_0 .. t_(n-1), I_0 .. I_(n-1)]`` (``[0]`` without a schedule).
        """
        table = np.asarray(self.schedule, dtype=float).reshape(-1, 2)
        return np.r_[float(len(table)), table[:, 0], table[:, 1]]

    def attrs(self) -> dict[str, object]:
        """The law's settings, for the provenance attributes of a result."""
        out = asdict(self)
        out["sensors"] = {name: asdict(sensor) for name, sensor in self.sensors.items()}
        return out

    def describe(self) -> str:
        """One line naming the law and the settings it uses."""
        used = {
            "constant": (),
            "skyhook": ("i_max", "rate"),
            "skyhook_continuous": ("i_max", "c_sky", "f_ref", "rate"),
            "groundhook": ("i_max", "rate"),
            "hybrid": ("i_max", "alpha", "rate"),
            "add": ("i_max", "rate"),
            "sh_add": ("i_max", "crossover", "rate"),
            "clipped_optimal": ("i_max", "f_ref", "lqr_displacement", "lqr_velocity", "rate"),
            "force_tracking": ("i_max", "f_ref", "lqr_displacement", "lqr_velocity", "rate"),
            "schedule": ("schedule", "rate"),
        }[self.law]
        shown = {
            **self.attrs(),
            "i_max": "the damper's max_input" if self.i_max is None else self.i_max,
        }
        if len(self.schedule) > SHOWN_SCHEDULE:  # a long table (a file) in a few words
            (t0, _), (t1, _) = self.schedule[0], self.schedule[-1]
            most = max(i for _, i in self.schedule)
            shown["schedule"] = f"{len(self.schedule)} points, {t0:g} to {t1:g} s, up to {most:g}"
        if self.switching:
            used += ("slew_rate",) if self.slew_rate is not None else ()
            used += ("sensors", "seed") if self.sensors else ()
        units = {"i_max": " A", "c_sky": " N s/m", "f_ref": " N", "crossover": " rad/s",
                 "rate": " Hz", "slew_rate": " A/s", "lqr_displacement": " m",
                 "lqr_velocity": " m/s"}  # fmt: skip
        if self.i_max is None:
            units["i_max"] = ""
        values = ", ".join(
            f"{name} = {shown[name]:g}{units.get(name, '')}"
            if isinstance(shown[name], float)
            else f"{name} = {shown[name]}"
            for name in used
        )
        return f"{self.law} ({values})" if values else self.law


SCHEDULE_FIELD = "control.schedule_file"


def read_schedule(path: str | Path, i_max: float = math.inf) -> tuple[tuple[float, float], ...]:
    """The ``(t [s], I [A])`` points of a schedule file: a CSV of two columns, time and
    current, a header line optional (:func:`cargoride.csv_files.read_csv_table`).

    Parameters
    ----------
    path : the CSV file.
    i_max : the largest current allowed (the law's ``i_max`` or the damper's
        ``max_input``). [A]

    Returns
    -------
    tuple of (float, float)
        The points, checked: at most :data:`MAX_SCHEDULE`, finite, times >= 0 s and strictly
        increasing, currents in ``[0, i_max]``; an error names the file, the line and the
        value. [s, A]
    """
    table = read_csv_table(path, SCHEDULE_FIELD, ("t [s]", "I [A]"))
    values, lines = table.values, table.lines
    if len(values) > MAX_SCHEDULE:
        raise InputError(
            SCHEDULE_FIELD, str(path), f"at most {MAX_SCHEDULE} points (it has {len(values)})"
        )
    t, current = values[:, 0], values[:, 1]
    later = np.r_[False, np.diff(t) <= 0.0]
    checks = (  # what is wrong on a line, the column named (None: the row), what is allowed
        (~np.isfinite(values).all(axis=1), None, "finite numbers: t [s], I [A]"),
        (t < 0.0, 0, "a time >= 0 s"),
        (current < 0.0, 1, "a current >= 0 A"),
        (current > i_max, 1, f"a current <= {i_max:g} A (the law's i_max or the damper's)"),
        (later, 0, "a time after the line before's (times strictly increasing)"),
    )
    for bad, column, allowed in checks:
        if bad.any():
            k = int(np.argmax(bad))
            where = f"{path}: line {lines[k]}"
            if column is None:
                raise InputError(where, values[k].tolist(), allowed)
            if bad is later:
                allowed = f"{allowed}: after {t[k - 1]:g} s"
            raise InputError(f"{where}: {('t', 'I')[column]}", float(values[k, column]), allowed)
    return tuple((float(t), float(i)) for t, i in values)


__all__ = [
    "DESIRED_FORCE_LAWS",
    "FEEDBACK_LAWS",
    "LAWS",
    "MAX_SCHEDULE",
    "MAX_DELAY_SAMPLES",
    "N_CONTROLLER_PARAMETERS",
    "N_LAW_PARAMETERS",
    "N_SENSOR_PARAMETERS",
    "SENSORS",
    "ControlLaw",
    "Sensor",
    "read_schedule",
]
