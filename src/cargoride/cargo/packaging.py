"""An item on its cushion: one-way coupled SDOF response per axis, and fragility exceedances.

The cushion is a spring and dashpot under the product (natural frequency f_n, damping ratio
zeta, or stiffness k and damping c with the product's mass m: f_n = sqrt(k/m) / (2 pi),
zeta = c / (2 sqrt(k m))). One-way coupled: the product is light against the pallet, so its
motion does not act back on it; its base acceleration is the item's acceleration on the pallet
(:mod:`cargoride.cargo.kinematics`). The response is the exact ramp-invariant solution for the
sampled base motion (:mod:`cargoride.cargo.sdof`). Fragility follows the damage-boundary idea
of ASTM D3332: a shock damages when its peak acceleration exceeds the critical acceleration
and, if one is given, its velocity change exceeds the critical velocity change.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.integrate

from cargoride.cargo.kinematics import in_g
from cargoride.cargo.sdof import base_response, check_damping_ratio, check_frequencies
from cargoride.errors import InputError, check_positive


@dataclass(frozen=True)
class Cushion:
    """A product's cushion, one oscillator per axis.

    Attributes
    ----------
    natural_frequency : f_n, one value or one per axis (longitudinal, lateral, vertical). [Hz]
    damping_ratio : zeta in (0, 1), one value or one per axis. [-]

    Examples
    --------
    >>> c = Cushion.from_stiffness(stiffness=4.0e5, damping=2.0e3, mass=100.0)
    >>> round(float(c.natural_frequency), 3), round(float(c.damping_ratio), 3)
    (10.066, 0.158)
    """

    natural_frequency: np.ndarray | float
    damping_ratio: np.ndarray | float

    def __post_init__(self) -> None:
        check_frequencies("cushion natural_frequency", self.natural_frequency)
        check_damping_ratio("cushion damping_ratio", self.damping_ratio)

    @classmethod
    def from_stiffness(
        cls, stiffness: np.ndarray | float, damping: np.ndarray | float, mass: float
    ) -> Cushion:
        """The cushion of a spring and dashpot under a product.

        Parameters
        ----------
        stiffness : k, one value or one per axis. [N/m]
        damping : c, one value or one per axis. [N s/m]
        mass : the product's mass m. [kg]

        Returns
        -------
        :class:`Cushion` with f_n = sqrt(k/m) / (2 pi) and zeta = c / (2 sqrt(k m)).
        """
        m = check_positive("mass", mass)
        k = check_frequencies("cushion stiffness", stiffness)
        c = np.asarray(damping, dtype=float)
        return cls(np.sqrt(k / m) / (2.0 * np.pi), c / (2.0 * np.sqrt(k * m)))


@dataclass(frozen=True)
class CushionResponse:
    """The product's motion on its cushion.

    Attributes
    ----------
    acceleration : absolute acceleration of the product, shape of the base input. [m/s^2]
    deflection : cushion deflection z = product - base displacement. [m]
    peak_g : max |acceleration| over time. [g]
    peak_deflection : max |deflection| over time. [m]
    """

    acceleration: np.ndarray
    deflection: np.ndarray
    peak_g: np.ndarray
    peak_deflection: np.ndarray


def cushion_response(
    base_acceleration: np.ndarray, sample_rate: float, cushion: Cushion
) -> CushionResponse:
    """Response of a cushioned product to its base acceleration, per axis.

    Parameters
    ----------
    base_acceleration : (..., 3, n_time) accelerations along longitudinal, lateral and vertical
        (or (..., n_time) with one cushion value). [m/s^2]
    sample_rate : [Hz]
    cushion : the cushion; per-axis values broadcast against the axis dimension.

    Returns
    -------
    :class:`CushionResponse` (zero initial state: the product at rest on its cushion).

    Examples
    --------
    >>> fs, f = 1000.0, 10.0
    >>> t = np.arange(20000) / fs
    >>> base = 9.80665 * np.sin(2 * np.pi * f * t)  # 1 g at resonance
    >>> r = cushion_response(base, fs, Cushion(f, 0.1))
    >>> round(float(r.peak_g), 2)  # transmissibility at r = 1, zeta = 0.1: 5.099
    5.1
    """
    x = np.asarray(base_acceleration, dtype=float)
    axes = x.shape[-2:-1] if x.ndim > 1 else ()
    try:
        fn = np.broadcast_to(np.asarray(cushion.natural_frequency, dtype=float), axes)
        zeta = np.broadcast_to(np.asarray(cushion.damping_ratio, dtype=float), axes)
    except ValueError:
        raise InputError(
            "cushion",
            cushion,
            f"one value or one per axis of the base acceleration ({axes[0] if axes else 1})",
        ) from None
    acceleration = np.empty_like(x)
    deflection = np.empty_like(x)
    for axis in np.ndindex(fn.shape):
        where = (..., *axis, slice(None))
        acceleration[where] = base_response(
            x[where], sample_rate, float(fn[axis]), float(zeta[axis])
        )
        deflection[where] = base_response(
            x[where], sample_rate, float(fn[axis]), float(zeta[axis]), "relative_displacement"
        )
    return CushionResponse(
        acceleration,
        deflection,
        np.max(np.abs(in_g(acceleration)), axis=-1),
        np.max(np.abs(deflection), axis=-1),
    )


@dataclass(frozen=True)
class Exceedance:
    """One shock above a product's fragility.

    Attributes
    ----------
    index : position in the leading dimensions of the input (e.g. (item, axis)).
    start, end : first and last time above the critical acceleration. [s]
    peak_time : time of the peak. [s]
    peak_g : signed peak acceleration. [g]
    excess_g : |peak| - critical acceleration. [g]
    velocity_change : |integral of the acceleration| over the pulse, between the zero
        crossings around the exceedance. [m/s]
    damaging : above the critical acceleration and, if one is given, the critical velocity
        change (the damage boundary).
    """

    index: tuple[int, ...]
    start: float
    end: float
    peak_time: float
    peak_g: float
    excess_g: float
    velocity_change: float
    damaging: bool


def exceedances(
    acceleration: np.ndarray,
    sample_rate: float,
    critical_acceleration: float,
    critical_velocity_change: float | None = None,
) -> list[Exceedance]:
    """Every pulse of ``acceleration`` whose magnitude exceeds the critical acceleration.

    Parameters
    ----------
    acceleration : samples along the last axis, any leading shape. [m/s^2]
    sample_rate : [Hz]
    critical_acceleration : the product's fragility, > 0. [g]
    critical_velocity_change : the damage boundary's critical velocity change; None for an
        acceleration limit alone. [m/s]

    Returns
    -------
    The exceedances, in order of their leading index and time.

    Examples
    --------
    >>> fs = 1e5
    >>> t = np.arange(10000) / fs
    >>> a = np.where(t < 0.01, 9.80665 * 20 * np.sin(np.pi * t / 0.01), 0.0)  # 20 g, 10 ms
    >>> e, = exceedances(a, fs, critical_acceleration=15.0, critical_velocity_change=1.0)
    >>> # velocity change of a half-sine: 2 A T / pi = 1.249 m/s
    >>> round(e.peak_g, 1), round(e.excess_g, 1), round(e.velocity_change, 3), e.damaging
    (20.0, 5.0, 1.249, True)
    """
    fs = check_positive("sample_rate", sample_rate)
    limit = check_positive("critical_acceleration", critical_acceleration)
    if critical_velocity_change is not None:
        check_positive("critical_velocity_change", critical_velocity_change)
    x = np.asarray(acceleration, dtype=float)
    if x.ndim == 0:
        raise InputError("acceleration", x.shape, "samples along the last axis")
    found = []
    for index in np.ndindex(x.shape[:-1]):
        a = x[index]
        g = in_g(a)
        above = np.abs(g) > limit
        if not above.any():
            continue
        edges = np.flatnonzero(np.diff(np.concatenate([[0], above.astype(np.int8), [0]])))
        sign_change = np.flatnonzero(np.signbit(a[1:]) != np.signbit(a[:-1])) + 1
        for first, stop in zip(edges[::2], edges[1::2], strict=True):
            peak = first + int(np.argmax(np.abs(g[first:stop])))
            lo = sign_change[sign_change <= peak]
            hi = sign_change[sign_change > peak]
            begin = int(lo[-1]) if lo.size else 0
            finish = int(hi[0]) if hi.size else a.size
            dv = abs(float(scipy.integrate.trapezoid(a[begin:finish], dx=1.0 / fs)))
            damaging = critical_velocity_change is None or dv > critical_velocity_change
            found.append(
                Exceedance(
                    index,
                    first / fs,
                    (stop - 1) / fs,
                    peak / fs,
                    float(g[peak]),
                    float(abs(g[peak]) - limit),
                    dv,
                    bool(damaging),
                )
            )
    return found
