"""The base-excited single-degree-of-freedom oscillator, discretised ramp-invariantly.

A mass on a spring and dashpot (natural frequency f_n, damping ratio zeta = 1/(2Q)) whose base
accelerates with a(t) has the relative displacement z (mass minus base)

    z'' + 2 zeta w_n z' + w_n^2 z = -a(t),

and the absolute acceleration of the mass is ``a + z'' = -(2 zeta w_n z' + w_n^2 z)``. The
shock spectrum, the cushioned product and the fatigue spectra all are this oscillator, so its
filter lives here once.

Sampled input is read as piecewise linear between samples (a first-order hold). For such input
the ramp-invariant recursion is exact: it equals the state-space solution of the oscillator at
the sample times, i.e. ``scipy.signal.cont2discrete(..., method="foh")``
(``tests/test_cargo_sdof.py`` checks this). Smallwood (1981), "An improved recursive formula
for calculating shock response spectra", Shock Vib. Bull. 51, gives the coefficients;
ISO 18431-4 standardises them.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import scipy.signal

from cargoride.errors import InputError

DEFAULT_Q = 10.0  # Q = 1/(2 zeta) customary for shock and fatigue spectra (ISO 18431-4)

Response = Literal["absolute_acceleration", "relative_displacement"]
RESPONSES: tuple[Response, ...] = ("absolute_acceleration", "relative_displacement")


def check_damping_ratio(field: str, value: np.ndarray | float) -> np.ndarray:
    """Check damping ratios of underdamped oscillators.

    Parameters
    ----------
    field : name for the error message.
    value : damping ratio(s). [-]

    Returns
    -------
    ``value`` as a float array if every entry is in (0, 1); else :class:`InputError`.

    Examples
    --------
    >>> check_damping_ratio("zeta", [0.05, 0.5]).tolist()
    [0.05, 0.5]
    """
    zeta = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(zeta)) or np.any(zeta <= 0.0) or np.any(zeta >= 1.0):
        raise InputError(field, value, "damping ratios in (0, 1) (an underdamped oscillator)")
    return zeta


def check_frequencies(field: str, value: np.ndarray | float) -> np.ndarray:
    """Check frequencies.

    Parameters
    ----------
    field : name for the error message.
    value : frequency or frequencies. [Hz]

    Returns
    -------
    ``value`` as a float array if every entry is finite and > 0; else :class:`InputError`.

    Examples
    --------
    >>> check_frequencies("f", 12).tolist()
    12.0
    """
    f = np.asarray(value, dtype=float)
    if f.size == 0 or not np.all(np.isfinite(f)) or np.any(f <= 0.0):
        raise InputError(field, value, "finite frequencies > 0 Hz")
    return f


def ramp_invariant_filter(
    natural_frequency: np.ndarray | float,
    damping_ratio: np.ndarray | float,
    time_step: float,
    response: Response = "absolute_acceleration",
) -> tuple[np.ndarray, np.ndarray]:
    """Recursive-filter coefficients of the base-excited oscillator for ``scipy.signal.lfilter``.

    Parameters
    ----------
    natural_frequency : f_n, scalar or array. [Hz]
    damping_ratio : zeta in (0, 1), broadcast against ``natural_frequency``. [-]
    time_step : sample interval dt. [s]
    response : ``"absolute_acceleration"`` (output in the units of the base acceleration) or
        ``"relative_displacement"`` (z for a base acceleration in m/s^2: [m]).

    Returns
    -------
    b, a : arrays of shape ``(..., 3)``, numerator and denominator (``a[..., 0] = 1``).

    Notes
    -----
    With E = exp(-zeta w_n dt), K = w_d dt, C = E cos K, S = E sin K, S' = S / K
    (Smallwood 1981; ISO 18431-4): absolute acceleration b = [1 - S', 2 (S' - C), E^2 - S'],
    a = [1, -2 C, E^2]. The relative displacement shares ``a``; its numerator is the same
    construction applied to ``-1 / (s^2 + 2 zeta w_n s + w_n^2)``.

    Examples
    --------
    >>> b, a = ramp_invariant_filter(10.0, 0.05, 1e-3)
    >>> round(float(b.sum() / a.sum()), 12)  # unit static gain
    1.0
    """
    if response not in RESPONSES:
        raise InputError("response", response, f"one of {', '.join(RESPONSES)}")
    fn = check_frequencies("natural_frequency", natural_frequency)
    zeta = check_damping_ratio("damping_ratio", damping_ratio)
    fn, zeta = np.broadcast_arrays(fn, zeta)
    wn = 2.0 * np.pi * fn
    sqz = np.sqrt(1.0 - zeta**2)
    e = np.exp(-zeta * wn * time_step)
    k = wn * sqz * time_step
    c = e * np.cos(k)
    s = e * np.sin(k)
    a = np.stack([np.ones_like(c), -2.0 * c, e**2], axis=-1)
    if response == "absolute_acceleration":
        sp = s / k
        b = np.stack([1.0 - sp, 2.0 * (sp - c), e**2 - sp], axis=-1)
        return b, a
    q_inv = 2.0 * zeta
    f = time_step * wn**3
    p = (2.0 * zeta**2 - 1.0) / sqz
    wdt = wn * time_step
    b = np.stack(
        [
            ((1.0 - c) * q_inv - p * s - wdt) / f,
            (2.0 * c * wdt - (1.0 - e**2) * q_inv + 2.0 * p * s) / f,
            (-(e**2) * (wdt + q_inv) + c * q_inv - p * s) / f,
        ],
        axis=-1,
    )
    return b, a


def base_response(
    base_acceleration: np.ndarray,
    sample_rate: float,
    natural_frequency: float,
    damping_ratio: float,
    response: Response = "absolute_acceleration",
) -> np.ndarray:
    """Response of one oscillator to a sampled base acceleration (zero initial state).

    Parameters
    ----------
    base_acceleration : samples along the last axis; any leading shape. [m/s^2]
    sample_rate : [Hz]
    natural_frequency : f_n. [Hz]
    damping_ratio : zeta in (0, 1). [-]
    response : see :func:`ramp_invariant_filter`.

    Returns
    -------
    The response, same shape as ``base_acceleration``: [m/s^2] or [m].

    Examples
    --------
    >>> z = base_response(np.full(20000, -9.80665), 1000.0, 2.0, 0.2, "relative_displacement")
    >>> round(float(z[-1]), 6)  # a steady -g at the base: z = g / w_n^2 [m]
    0.062101
    """
    b, a = ramp_invariant_filter(natural_frequency, damping_ratio, 1.0 / sample_rate, response)
    return scipy.signal.lfilter(b, a, np.asarray(base_acceleration, dtype=float), axis=-1)
