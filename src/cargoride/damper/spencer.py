"""The modified Bouc-Wen (Spencer et al., 1997) MR damper model.

For relative displacement ``x`` (extension positive) and velocity ``x_dot`` across the damper,
with internal states ``y`` and ``z``::

    F     = c1 y_dot + k1 (x - x0)
    y_dot = (alpha z + c0 x_dot + k0 (x - y)) / (c0 + c1)
    z_dot = -gamma |x_dot - y_dot| z |z|^(n-1) - beta (x_dot - y_dot) |z|^n + A (x_dot - y_dot)

``alpha, c0, c1, k0, gamma, beta, A`` are functions of the coil current (or, for Spencer's own
damper, the command voltage) through a :class:`CurrentLaw` each; the current may follow its
command through the first-order lag ``u_dot = -eta (u - I_cmd)``.

The compiled functions at the bottom work on a *packed* parameter vector (see :func:`pack`) so
that the vehicle kernel and the damper test rig share one implementation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Literal

import numpy as np
from numba import njit

from cargoride.errors import InputError, check_finite, check_positive

LAW_KINDS = ("polynomial", "exponential", "clamped")
MAX_LAW_COEFFICIENTS = 6
CURRENT_PARAMETERS = ("alpha", "c0", "c1", "k0", "gamma", "beta", "A")
DAMPER_KINDS = ("spencer", "dashpot")

# Layout of a packed damper: [kind, n, k1, x0, eta, max_input, law rows (7 x LAW_ROW)].
LAW_ROW = 1 + MAX_LAW_COEFFICIENTS
HEADER = 6
PACK_SIZE = HEADER + len(CURRENT_PARAMETERS) * LAW_ROW

# Physical bounds of a damper's parameters, as the vehicle's have (vehicle/parameters.py). Each
# is 4 or more orders of magnitude beyond the largest published value: Spencer et al. (1997)
# alpha 8.4e4 N/m, c1 2.9e4 N s/m, gamma = beta 3.63e6 1/m^2, A 301, k1 500 N/m, x0 0.143 m,
# eta 190 1/s, 0..2.25 V; the paper's identified damper alpha 4.7e5 N/m and c1 8.7e5 N s/m at
# 2 A, beta 3.8e6 1/m^2, stroke 0.15 m; a published quarter-car ("vehicle") set beta 2.06e6
# 1/m^2, A 58, k1 840 N/m; all with n = 2.
MAX_EXPONENT = 10.0
LAW_BOUNDS = {
    "alpha": (1e10, "N/m"),
    "c0": (1e10, "N s/m"),
    "c1": (1e10, "N s/m"),
    "k0": (1e10, "N/m"),
    "gamma": (1e16, "1/m^n"),
    "beta": (1e16, "1/m^n"),
    "A": (1e6, "-"),
}
SCALAR_BOUNDS = {
    "k1": (0.0, 1e10, "N/m"),
    "x0": (-10.0, 10.0, "m"),
    "eta": (0.0, 1e6, "1/s"),
    "max_input": (0.0, 1e3, "A or V"),
    "stroke": (0.0, 10.0, "m"),
}
POSITIVE_SCALARS = ("max_input", "stroke")
MAX_COIL_RESISTANCE = 1e4  # [ohm]: MR damper coils have a few ohms
FORCE_PARAMETERS = ("alpha", "c0", "c1", "k0")
"""The current laws that scale the force for a given motion (with ``k1``)."""
MAX_FORCE_SCALE = 1000.0
BOUNDS_NOTE = (
    "physical bounds, 4 or more orders of magnitude beyond every published damper: "
    "Spencer et al. 1997, the paper's identified damper, a published vehicle damper"
)


@dataclass(frozen=True)
class CurrentLaw:
    """A parameter as a function of coil current ``I`` [A] (or command voltage [V]).

    ``polynomial``: ``p(I) = c[0] + c[1] I + c[2] I^2 + ...`` (up to 6 coefficients).
    ``exponential``: ``p(I) = c[0] + c[1] (1 - exp(-c[2] I))``, a law that saturates as the
    fluid does.
    ``clamped``: ``p(I) = max(0, c[0] + c[1] I + ...)``, a polynomial that is zero below a
    threshold, as the yield stress of the paper's design model is (eq. 4 with ``a3 < 0``: no
    field force below about 0.9 A in the paper's geometry).
    """

    kind: Literal["polynomial", "exponential", "clamped"] = "polynomial"
    coefficients: tuple[float, ...] = (0.0,)

    def __post_init__(self) -> None:
        if self.kind not in LAW_KINDS:
            raise InputError("law kind", self.kind, f"one of {', '.join(LAW_KINDS)}")
        coefficients = tuple(float(c) for c in self.coefficients)
        if not 1 <= len(coefficients) <= MAX_LAW_COEFFICIENTS:
            raise InputError(
                "law coefficients", self.coefficients, f"1 to {MAX_LAW_COEFFICIENTS} numbers"
            )
        if self.kind == "exponential" and len(coefficients) != 3:
            raise InputError(
                "law coefficients", self.coefficients, "exactly 3 numbers for an exponential law"
            )
        for c in coefficients:
            check_finite("law coefficient", c)
        object.__setattr__(self, "coefficients", coefficients)

    @classmethod
    def constant(cls, value: float) -> CurrentLaw:
        """A law that does not depend on current."""
        return cls("polynomial", (float(value),))

    @classmethod
    def linear(cls, at_zero: float, slope: float) -> CurrentLaw:
        """``p(I) = at_zero + slope I`` (Spencer et al. 1997 use this form)."""
        return cls("polynomial", (float(at_zero), float(slope)))

    def __call__(self, current: float | np.ndarray) -> np.ndarray:
        """Evaluate the law at ``current`` [A]."""
        i = np.asarray(current, dtype=float)
        c = self.coefficients
        if self.kind == "polynomial":
            return np.polynomial.polynomial.polyval(i, np.asarray(c))
        if self.kind == "clamped":
            return np.maximum(np.polynomial.polynomial.polyval(i, np.asarray(c)), 0.0)
        return c[0] + c[1] * (1.0 - np.exp(-c[2] * i))

    def scaled(self, factor: float) -> CurrentLaw:
        """The law times ``factor`` at every current: every polynomial coefficient, or an
        exponential law's ``c[0]`` and ``c[1]`` (``c[2]`` is a rate and stays).

        >>> CurrentLaw("exponential", (2.0, 4.0, 1.5)).scaled(0.5).coefficients
        (1.0, 2.0, 1.5)
        """
        c = [float(factor) * value for value in self.coefficients]
        if self.kind == "exponential":
            c[2] = self.coefficients[2]
        return CurrentLaw(self.kind, tuple(c))

    def formula(self) -> str:
        """The law as text in ``I`` [A], e.g. ``2.149e+05 + 2.529e+05 (1 - exp(-1.913 I))``.

        >>> CurrentLaw.linear(2.0, 0.5).formula()
        '2 + 0.5 I'
        """
        c = self.coefficients
        if self.kind == "exponential":
            return f"{c[0]:.4g} + {c[1]:.4g} (1 - exp(-{c[2]:.4g} I))"
        powers = ["", " I", *(f" I^{k}" for k in range(2, len(c)))]
        text = " + ".join(f"{value:.4g}{power}" for value, power in zip(c, powers, strict=False))
        return f"max(0, {text})" if self.kind == "clamped" else text

    def row(self) -> np.ndarray:
        """This law as one row of the packed parameter vector."""
        out = np.zeros(LAW_ROW)
        out[0] = LAW_KINDS.index(self.kind)
        out[1 : 1 + len(self.coefficients)] = self.coefficients
        return out


def parameter_units() -> dict[str, str]:
    """The unit of every :class:`SpencerDamper` field, as its docstring states it."""
    from cargoride.docfields import field_docs

    return {name: doc.unit for name, doc in field_docs(SpencerDamper).items()}


def _finite_number(value: object) -> bool:
    return isinstance(value, int | float) and math.isfinite(value)


def _law(value: float | CurrentLaw) -> CurrentLaw:
    return value if isinstance(value, CurrentLaw) else CurrentLaw.constant(value)


@dataclass(frozen=True)
class SpencerDamper:
    """Parameters of one MR damper in Spencer's modified Bouc-Wen form (SI units).

    Parameters
    ----------
    alpha : Bouc-Wen stiffness of the evolutionary variable ``z``. [N/m]
    c0 : viscous damping at large velocity. [N s/m]
    c1 : viscous damping for the roll-off at low velocity. [N s/m]
    k0 : stiffness at large velocity. [N/m]
    gamma, beta : shape parameters of the hysteresis loop. [1/m^n]
    A : Bouc-Wen scale parameter. [-]
    n : Bouc-Wen exponent. [-]
    k1 : accumulator stiffness; 0 for a double-ended damper. [N/m]
    x0 : accumulator initial displacement. [m]
    eta : coil (or command filter) lag rate; 0 means the current follows its command at once. [1/s]
    max_input : largest current (or voltage) the damper accepts. [A]
    stroke : half stroke: the displacement that the damper tolerates either way. [m]
    kind : ``"spencer"``, or ``"dashpot"`` for a linear dashpot ``F = c0(I) x_dot + k1 x``
        (used for tests against closed forms).
    input_name : what the laws take: ``"current"`` (in A) or ``"voltage"`` (in V).
    provenance : where the numbers come from.
    coil_resistance : resistance of the coil (its coils in series), for the coil power
        ``I^2 R``; ``None``: not known. A voltage-driven damper has none: its input is a
        driver's command, not the coil current. [ohm]
    """

    alpha: CurrentLaw = field(default_factory=lambda: CurrentLaw.constant(0.0))
    c0: CurrentLaw = field(default_factory=lambda: CurrentLaw.constant(0.0))
    c1: CurrentLaw = field(default_factory=lambda: CurrentLaw.constant(1e9))
    k0: CurrentLaw = field(default_factory=lambda: CurrentLaw.constant(0.0))
    gamma: CurrentLaw = field(default_factory=lambda: CurrentLaw.constant(0.0))
    beta: CurrentLaw = field(default_factory=lambda: CurrentLaw.constant(0.0))
    A: CurrentLaw = field(default_factory=lambda: CurrentLaw.constant(0.0))
    n: float = 2.0
    k1: float = 0.0
    x0: float = 0.0
    eta: float = 0.0
    max_input: float = 2.0
    stroke: float = 0.1
    kind: Literal["spencer", "dashpot"] = "spencer"
    input_name: Literal["current", "voltage"] = "current"
    provenance: str = ""
    coil_resistance: float | None = None

    def __post_init__(self) -> None:
        for name in CURRENT_PARAMETERS:
            object.__setattr__(self, name, _law(getattr(self, name)))
        if self.kind not in DAMPER_KINDS:
            raise InputError("damper kind", self.kind, f"one of {', '.join(DAMPER_KINDS)}")
        if not (_finite_number(self.n) and 1.0 <= self.n <= MAX_EXPONENT):
            # n < 1 makes |z|^(n-1) infinite at z = 0: NaN forces from the first step
            raise InputError(
                "damper n",
                self.n,
                f"a number from 1 to {MAX_EXPONENT:g} (Bouc-Wen exponent; for n < 1 the term "
                f"z |z|^(n-1) is infinite at z = 0; {BOUNDS_NOTE})",
            )
        for name, (low, high, unit) in SCALAR_BOUNDS.items():
            value = getattr(self, name)
            if not (_finite_number(value) and low <= value <= high) or (
                name in POSITIVE_SCALARS and value == 0
            ):
                kind = "> 0" if name in POSITIVE_SCALARS else f">= {low:g}"
                allowed = f"a number {kind} and <= {high:g} {unit} ({BOUNDS_NOTE})"
                raise InputError(f"damper {name}", value, allowed)
        if self.coil_resistance is not None:
            self._check_coil_resistance()
        with np.errstate(over="ignore", invalid="ignore"):  # an overflowing law is refused below
            at = self.at(np.linspace(0.0, self.max_input, 9))
        over = f"over 0..{self.max_input:g} {self.input_unit}"
        for name, (high, unit) in LAW_BOUNDS.items():
            worst = float(np.max(np.abs(at[name])))
            if not np.all(np.isfinite(at[name])) or worst > high:
                allowed = f"a law within +-{high:g} {unit} {over} ({BOUNDS_NOTE})"
                raise InputError(f"damper {name}", worst, allowed)
        if self.kind == "spencer":
            for name in ("c0", "c1"):
                if np.any(at[name] <= 0):
                    raise InputError(f"damper {name}", float(np.min(at[name])), f"> 0 {over}")
            for name in ("alpha", "k0", "gamma", "beta", "A"):
                if np.any(at[name] < 0):
                    raise InputError(f"damper {name}", float(np.min(at[name])), f">= 0 {over}")

    def _check_coil_resistance(self) -> None:
        value = self.coil_resistance
        if self.input_name != "current":
            raise InputError(
                "damper coil_resistance",
                value,
                "none for a voltage-driven damper (its input in V is a driver's command, not "
                "the coil current)",
            )
        if not (_finite_number(value) and 0.0 < value <= MAX_COIL_RESISTANCE):  # type: ignore[operator]
            raise InputError(
                "damper coil_resistance", value, f"a number > 0 and <= {MAX_COIL_RESISTANCE:g} ohm"
            )
        object.__setattr__(self, "coil_resistance", float(value))  # type: ignore[arg-type]

    @property
    def input_unit(self) -> str:
        return "A" if self.input_name == "current" else "V"

    def at(self, current: float | np.ndarray) -> dict[str, np.ndarray]:
        """The current-dependent parameters evaluated at ``current``."""
        return {name: getattr(self, name)(current) for name in CURRENT_PARAMETERS}

    def with_(self, **changes: object) -> SpencerDamper:
        """A copy with some fields changed (plain numbers become constant laws)."""
        names = {f.name for f in fields(self)}
        for key in changes:
            if key not in names:
                from cargoride.errors import UnknownNameError

                raise UnknownNameError("damper parameter", key, names)
        return replace(self, **changes)  # type: ignore[arg-type]

    def force_scaled(self, scale: float) -> SpencerDamper:
        """This damper with its force scaled by ``scale`` for any given motion and current.

        ``alpha``, ``c0``, ``c1``, ``k0`` and ``k1`` scale together: the internal rates
        ``y_dot = (alpha z + c0 x_dot + k0 (x - y)) / (c0 + c1)`` and ``z_dot`` (Spencer et al.
        1997, eqs. 2-4) do not change, so ``F = c1 y_dot + k1 (x - x0)`` scales by ``scale``
        exactly. For a dashpot, ``F = c0(I) x_dot + k1 x`` scales the same way.

        Parameters
        ----------
        scale : the force factor, ``0 < scale <= 1000``. [-]

        Returns
        -------
        SpencerDamper
            The scaled damper; its provenance says so.

        >>> dashpot = SpencerDamper(kind="dashpot", c0=CurrentLaw.linear(1000.0, 500.0))
        >>> float(dashpot.force_scaled(0.1).c0(1.0))
        150.0
        """
        if not (_finite_number(scale) and 0.0 < scale <= MAX_FORCE_SCALE):
            raise InputError("force_scale", scale, f"a number > 0 and <= {MAX_FORCE_SCALE:g}")
        if scale == 1.0:
            return self
        laws = {name: getattr(self, name).scaled(scale) for name in FORCE_PARAMETERS}
        note = f"force scaled by {scale:g}"
        provenance = f"{self.provenance}; {note}" if self.provenance else note
        return replace(self, k1=self.k1 * scale, provenance=provenance, **laws)

    def z_max(self, current: float = 0.0) -> float:
        """Saturation of the Bouc-Wen variable, ``(A / (beta + gamma))^(1/n)``. [m]"""
        p = self.at(current)
        denominator = float(p["beta"] + p["gamma"])
        if denominator <= 0:
            return math.inf
        return float((p["A"] / denominator) ** (1.0 / self.n))

    def pack(self) -> np.ndarray:
        """The flat float vector the compiled kernels read (layout in this module's header)."""
        out = np.zeros(PACK_SIZE)
        out[0] = DAMPER_KINDS.index(self.kind)
        out[1:HEADER] = (self.n, self.k1, self.x0, self.eta, self.max_input)
        for i, name in enumerate(CURRENT_PARAMETERS):
            out[HEADER + i * LAW_ROW : HEADER + (i + 1) * LAW_ROW] = getattr(self, name).row()
        return out


def pack(dampers: list[SpencerDamper] | tuple[SpencerDamper, ...]) -> np.ndarray:
    """Pack several dampers into a (n_dampers, PACK_SIZE) array."""
    return np.stack([d.pack() for d in dampers])


# --------------------------------------------------------------------------------------------
# Compiled core, shared by the vehicle kernel and the test rig.


@njit(cache=True, inline="always")
def law_value(p: np.ndarray, index: int, u: float) -> float:
    """Evaluate current law ``index`` of packed damper ``p`` at input ``u``."""
    base = HEADER + index * LAW_ROW
    if p[base] != 1.0:
        value = 0.0
        for k in range(MAX_LAW_COEFFICIENTS - 1, -1, -1):
            value = value * u + p[base + 1 + k]
        return max(value, 0.0) if p[base] == 2.0 else value
    return p[base + 1] + p[base + 2] * (1.0 - math.exp(-p[base + 3] * u))


@njit(cache=True, inline="always")
def evaluate_laws(p: np.ndarray, u: float, out: np.ndarray, offset: int) -> None:
    """Write ``u, alpha, c0, c1, k0, gamma, beta, A`` of damper ``p`` at ``u`` to out[offset:]."""
    out[offset] = u
    for i in range(7):
        out[offset + 1 + i] = law_value(p, i, u)


@njit(cache=True, inline="always")
def spencer_core(kind, n, k1, x0, alpha, c0, c1, k0, gamma, beta, a, x, x_dot, y, z):
    """The Spencer model (module docstring) for evaluated parameters: ``(F, y_dot, z_dot)``.

    ``F`` is the damper tension [N] (positive when it resists extension); ``y_dot`` and
    ``z_dot`` the rates of the internal states [m/s]. ``kind`` 1 is a linear dashpot ``c0``.
    """
    if kind == 1.0:
        return c0 * x_dot + k1 * (x - x0), x_dot, 0.0
    y_dot = (alpha * z + c0 * x_dot + k0 * (x - y)) / (c0 + c1)
    v = x_dot - y_dot
    az = abs(z)
    if n == 2.0:
        zn1 = az
        zn = az * az
    elif n == 1.0:
        zn1 = 1.0
        zn = az
    else:
        zn1 = az ** (n - 1.0)
        zn = zn1 * az
    z_dot = -gamma * abs(v) * z * zn1 - beta * v * zn + a * v
    return c1 * y_dot + k1 * (x - x0), y_dot, z_dot


@njit(cache=True)
def spencer_rates(p: np.ndarray, x: float, x_dot: float, y: float, z: float, u: float):
    """Force and internal-state rates of packed damper ``p`` at current ``u`` [A].

    Returns ``(F, y_dot, z_dot)`` as :func:`spencer_core`.
    """
    return spencer_core(
        p[0],
        p[1],
        p[2],
        p[3],
        law_value(p, 0, u),
        law_value(p, 1, u),
        law_value(p, 2, u),
        law_value(p, 3, u),
        law_value(p, 4, u),
        law_value(p, 5, u),
        law_value(p, 6, u),
        x,
        x_dot,
        y,
        z,
    )


@njit(cache=True)
def _rig_rates(p, x, x_dot, s, command, out):
    eta = p[4]
    u = s[2] if eta > 0.0 else command  # eta = 0: the current follows its command at once
    force, y_dot, z_dot = spencer_rates(p, x, x_dot, s[0], s[1], u)
    out[0] = y_dot
    out[1] = z_dot
    out[2] = -eta * (u - command) if eta > 0.0 else 0.0
    return force


@njit(cache=True)
def prescribed_motion_force(p, t, x, x_dot, command, substeps):
    """Damper force [N] for a prescribed motion sampled at times ``t`` [s].

    ``x`` [m] and ``x_dot`` [m/s] are sampled with ``t`` and interpolated linearly between
    samples; ``command`` [A] is the commanded current at each sample. The internal states start
    at rest (``y = z = 0``, current at its first command; with ``eta = 0`` the current is the
    command, held over each sample interval) and are advanced by classical RK4 with
    ``substeps`` steps per sample interval.
    """
    n = t.shape[0]
    force = np.empty(n)
    s = np.zeros(3)
    s[2] = command[0]
    k1s = np.empty(3)
    k2s = np.empty(3)
    k3s = np.empty(3)
    k4s = np.empty(3)
    tmp = np.empty(3)
    force[0] = _rig_rates(p, x[0], x_dot[0], s, command[0], k1s)
    for i in range(n - 1):
        h = (t[i + 1] - t[i]) / substeps
        for j in range(substeps):
            f0 = j / substeps
            fm = (j + 0.5) / substeps
            f1 = (j + 1.0) / substeps
            xa = x[i] + f0 * (x[i + 1] - x[i])
            va = x_dot[i] + f0 * (x_dot[i + 1] - x_dot[i])
            xm = x[i] + fm * (x[i + 1] - x[i])
            vm = x_dot[i] + fm * (x_dot[i + 1] - x_dot[i])
            xb = x[i] + f1 * (x[i + 1] - x[i])
            vb = x_dot[i] + f1 * (x_dot[i + 1] - x_dot[i])
            c = command[i]
            _rig_rates(p, xa, va, s, c, k1s)
            for k in range(3):
                tmp[k] = s[k] + 0.5 * h * k1s[k]
            _rig_rates(p, xm, vm, tmp, c, k2s)
            for k in range(3):
                tmp[k] = s[k] + 0.5 * h * k2s[k]
            _rig_rates(p, xm, vm, tmp, c, k3s)
            for k in range(3):
                tmp[k] = s[k] + h * k3s[k]
            _rig_rates(p, xb, vb, tmp, c, k4s)
            for k in range(3):
                s[k] += h / 6.0 * (k1s[k] + 2.0 * k2s[k] + 2.0 * k3s[k] + k4s[k])
        force[i + 1] = _rig_rates(p, x[i + 1], x_dot[i + 1], s, command[i + 1], k1s)
    return force


def force_history(
    damper: SpencerDamper,
    time: np.ndarray,
    displacement: np.ndarray,
    velocity: np.ndarray,
    current: float | np.ndarray,
    *,
    substeps: int = 4,
) -> np.ndarray:
    """Force history of ``damper`` driven through a prescribed displacement history.

    (The design model's force at a velocity is :func:`cargoride.damper.design.damper_force`.)

    Parameters
    ----------
    damper : the Spencer damper, starting at rest at the first sample.
    time : sample times, increasing. [s]
    displacement : extension of the damper at each sample. [m]
    velocity : extension rate at each sample. [m/s]
    current : commanded input (current [A] or voltage [V], ``damper.input_name``), a number or
        one value per sample.
    substeps : RK4 steps per sample interval for the internal states.

    Returns
    -------
    numpy.ndarray
        The force at each sample, tension positive. [N]
    """
    t = np.ascontiguousarray(time, dtype=float)
    x = np.ascontiguousarray(displacement, dtype=float)
    v = np.ascontiguousarray(velocity, dtype=float)
    if not (t.shape == x.shape == v.shape) or t.ndim != 1 or t.size < 2:
        raise InputError("time/displacement/velocity", t.shape, "1-D arrays of one length >= 2")
    if np.any(np.diff(t) <= 0):
        raise InputError("time", "not increasing", "strictly increasing sample times")
    command = np.broadcast_to(np.asarray(current, dtype=float), t.shape).copy()
    if np.any(command < 0) or np.any(command > damper.max_input):
        raise InputError(
            "current", float(command.max()), f"0..{damper.max_input} {damper.input_unit}"
        )
    return prescribed_motion_force(damper.pack(), t, x, v, command, int(substeps))


def harmonic_force(
    damper: SpencerDamper,
    frequency: float,
    amplitude: float,
    current: float,
    *,
    cycles: float = 3.0,
    sample_rate: float = 2000.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A sinusoidal displacement test ``x = amplitude sin(2 pi f t)``, noise-free.

    The argument order is that of every sinusoidal test: :func:`cargoride.damper.rig.run_test`
    (a test record with noise) and :func:`cargoride.damper.sizing.design_test`.

    Parameters
    ----------
    damper : the Spencer damper.
    frequency : test frequency. [Hz]
    amplitude : displacement amplitude. [m]
    current : constant input (current [A] or voltage [V]).
    cycles : test length in periods. [-]
    sample_rate : samples per second. [Hz]

    Returns
    -------
    tuple of numpy.ndarray
        ``(time [s], displacement [m], velocity [m/s], force [N])``.
    """
    check_positive("frequency", frequency)
    check_positive("amplitude", amplitude)
    check_positive("sample_rate", sample_rate)
    t = np.arange(0.0, cycles / frequency + 0.5 / sample_rate, 1.0 / sample_rate)
    w = 2.0 * np.pi * frequency
    x = amplitude * np.sin(w * t)
    v = amplitude * w * np.cos(w * t)
    return t, x, v, force_history(damper, t, x, v, current)


def loop_energy(displacement: np.ndarray, force: np.ndarray) -> float:
    """Energy a force-displacement history absorbs, ``integral F dx`` (trapezoid). [J]

    Positive for a damper that dissipates (its tension opposes extension rate).

    Parameters
    ----------
    displacement : displacement history ``x``. [m]
    force : force history ``F``, sampled with ``displacement``. [N]

    Returns
    -------
    float
        The energy ``integral F dx``. [J]
    """
    x = np.asarray(displacement, dtype=float)
    f = np.asarray(force, dtype=float)
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(x)))


def peak_force_ratio(
    damper: SpencerDamper,
    currents: np.ndarray | list[float],
    frequency: float = 0.5,
    amplitude: float = 0.015,
    cycles: float = 3.0,
) -> np.ndarray:
    """Paper Table 2's "dynamic range": peak |F| at each current over peak |F| at 0 A.

    Measured over the last full cycle of a sinusoidal test.

    Parameters
    ----------
    damper : the Spencer damper.
    currents : the currents to compare with 0 A. [A]
    frequency : test frequency. [Hz]
    amplitude : displacement amplitude. [m]
    cycles : test length in periods. [-]

    Returns
    -------
    numpy.ndarray
        Peak |F| at each current divided by peak |F| at 0 A. [-]
    """
    peaks = []
    for current in [0.0, *list(currents)]:
        t, _, _, f = harmonic_force(damper, frequency, amplitude, current, cycles=cycles)
        last = t >= t[-1] - 1.0 / frequency
        peaks.append(np.max(np.abs(f[last])))
    peaks_arr = np.asarray(peaks)
    return peaks_arr[1:] / peaks_arr[0]
