"""ISO 2631-1 whole-body vibration: frequency weightings Wk, Wd, Wf and the ride metrics.

Each weighting is the product of analog sections (ISO 2631-1:1997 Annex A, ISO 8041-1):
band limiting ``Hh = s^2 / (s^2 + w1 s/Q1 + w1^2)``, ``Hl = w2^2 / (s^2 + w2 s/Q2 + w2^2)``
(Q1 = Q2 = 1/sqrt 2), the acceleration-velocity transition
``Ht = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)`` and the upward step
``Hs = (s^2 + w5 s/Q5 + w5^2) / (s^2 + w6 s/Q6 + w6^2)``. Wk (vertical) gives 0.4825 at 1 Hz,
1.054 at 6.31 Hz and 0.7743 at 15.8 Hz, Wd (horizontal) 1.011 at 1 Hz (ISO 8041-1 Annex B, at
the exact nominal frequencies 10^(n/10) Hz).

Digital filters: each section goes through the bilinear transform with its own frequency
prewarped (w1, w2, w4, w6), so that every corner sits where the standard puts it whatever the
sample rate, and the sections are cascaded as second-order sections (stable, causal, a time
history for VDV and MTVV). Between corners the warping is small for sample rates well above
the band limit: at 1 kHz, Wk matches its analog magnitude to 0.2 % up to 20 Hz
(``tests/test_cargo_comfort.py``). A frequency-domain weighting would be exact in magnitude
but circular in time, which VDV and MTVV (peaks in time) would feel.

Metrics (ISO 2631-1 §6): a_w the RMS of the weighted acceleration, VDV = (int a_w(t)^4 dt)^(1/4),
crest factor = max|a_w(t)| / a_w, MTVV the largest running RMS over a window (1 s).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.signal

from cargoride.errors import InputError, UnknownNameError, check_positive

Q_BAND = 1.0 / np.sqrt(2.0)


@dataclass(frozen=True)
class Weighting:
    """Parameters of one ISO 2631-1 frequency weighting (Annex A). [Hz] and [-]

    ``f3 = None``: no numerator in Ht; ``f5 = None``: no upward step Hs.
    """

    f1: float
    f2: float
    f3: float | None
    f4: float
    q4: float
    f5: float | None = None
    q5: float | None = None
    f6: float | None = None
    q6: float | None = None


WEIGHTINGS = {
    "Wk": Weighting(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wd": Weighting(0.4, 100.0, 2.0, 2.0, 0.63),
    "Wf": Weighting(0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80),
}


def _weighting(name: str) -> Weighting:
    if name not in WEIGHTINGS:
        raise UnknownNameError("weighting", name, WEIGHTINGS)
    return WEIGHTINGS[name]


def _sections(w: Weighting) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """Analog (b, a, prewarp frequency [Hz]) of each section, polynomials in s [rad/s]."""
    wf = 2.0 * np.pi
    w1, w2, w4 = wf * w.f1, wf * w.f2, wf * w.f4
    out = [
        (np.array([1.0, 0.0, 0.0]), np.array([1.0, w1 / Q_BAND, w1**2]), w.f1),
        (np.array([0.0, 0.0, w2**2]), np.array([1.0, w2 / Q_BAND, w2**2]), w.f2),
    ]
    numerator = np.array([0.0, 0.0, 1.0]) if w.f3 is None else np.array([0.0, 1 / (wf * w.f3), 1])
    out.append((numerator, np.array([1.0 / w4**2, 1.0 / (w.q4 * w4), 1.0]), w.f4))
    if w.f5 is not None and w.f6 is not None and w.q5 is not None and w.q6 is not None:
        w5, w6 = wf * w.f5, wf * w.f6
        out.append((np.array([1.0, w5 / w.q5, w5**2]), np.array([1.0, w6 / w.q6, w6**2]), w.f6))
    return out


def weighting_magnitude(name: str, frequency: np.ndarray | float) -> np.ndarray:
    """|H(i 2 pi f)| of the analog weighting ``name``.

    Parameters
    ----------
    name : "Wk", "Wd" or "Wf".
    frequency : [Hz]

    Returns
    -------
    The magnitude, shape of ``frequency``. [-]

    Examples
    --------
    >>> round(float(weighting_magnitude("Wk", 10 ** 0.8)), 4)
    1.0544
    """
    s = 2j * np.pi * np.asarray(frequency, dtype=float)
    h = np.ones_like(s)
    for b, a, _ in _sections(_weighting(name)):
        h = h * np.polyval(b, s) / np.polyval(a, s)
    return np.abs(h)


def weighting_filter(name: str, sample_rate: float) -> np.ndarray:
    """The digital weighting filter (bilinear transform, each section's corner prewarped).

    Parameters
    ----------
    name : "Wk", "Wd" or "Wf".
    sample_rate : > twice the weighting's upper band limit f2. [Hz]

    Returns
    -------
    (n_sections, 6) second-order sections for ``scipy.signal.sosfilt``.

    Examples
    --------
    >>> sos = weighting_filter("Wk", 1000.0)
    >>> _, h = scipy.signal.sosfreqz(sos, worN=[10 ** 0.8], fs=1000.0)
    >>> round(float(abs(h[0])), 3)
    1.054
    """
    w = _weighting(name)
    fs = check_positive("sample_rate", sample_rate)
    if not fs > 2.0 * w.f2:
        raise InputError("sample_rate", fs, f"> {2 * w.f2:g} Hz for {name} (twice its band limit)")
    rows = []
    for b, a, f_warp in _sections(w):
        wp = 2.0 * np.pi * f_warp
        bz, az = scipy.signal.bilinear(b, a, fs=wp / (2.0 * np.tan(wp / (2.0 * fs))))
        rows.append(np.concatenate([np.pad(bz, (3 - bz.size, 0)), np.pad(az, (3 - az.size, 0))]))
    return np.array(rows)


@dataclass(frozen=True)
class RideMetrics:
    """ISO 2631-1 metrics of one weighted acceleration.

    Attributes
    ----------
    a_w : RMS of the weighted acceleration. [m/s^2]
    vdv : vibration dose value. [m/s^1.75]
    crest_factor : max |a_w(t)| / a_w. [-]
    mtvv : maximum transient vibration value, the largest running RMS. [m/s^2]
    """

    a_w: np.ndarray | float
    vdv: np.ndarray | float
    crest_factor: np.ndarray | float
    mtvv: np.ndarray | float


def weighted_acceleration(
    acceleration: np.ndarray, sample_rate: float, weighting: str
) -> np.ndarray:
    """The acceleration through a digital weighting, zero initial state.

    Parameters
    ----------
    acceleration : samples along the last axis, any leading shape. [m/s^2]
    sample_rate : [Hz]
    weighting : "Wk", "Wd" or "Wf".

    Returns
    -------
    The weighted acceleration a_w(t), same shape. [m/s^2]

    Examples
    --------
    >>> t = np.arange(20000) / 1000.0
    >>> aw = weighted_acceleration(np.sin(2 * np.pi * 1.0 * t), 1000.0, "Wd")
    >>> round(float(np.max(np.abs(aw[10000:]))), 3)  # Wd at 1 Hz
    1.011
    """
    sos = weighting_filter(weighting, sample_rate)
    return scipy.signal.sosfilt(sos, np.asarray(acceleration, dtype=float), axis=-1)


def ride_metrics(
    acceleration: np.ndarray,
    sample_rate: float,
    weighting: str = "Wk",
    *,
    running_window: float = 1.0,
) -> RideMetrics:
    """a_w, VDV, crest factor and MTVV of an acceleration at a point (ISO 2631-1).

    Parameters
    ----------
    acceleration : samples along the last axis, any leading shape. [m/s^2]
    sample_rate : [Hz]
    weighting : "Wk" (vertical), "Wd" (horizontal) or "Wf" (motion sickness).
    running_window : window of the running RMS for MTVV (rectangular, one sample steps),
        cut to the record if longer. [s]

    Returns
    -------
    :class:`RideMetrics`.

    Examples
    --------
    >>> t = np.arange(100000) / 1000.0
    >>> m = ride_metrics(np.sin(2 * np.pi * 6.31 * t), 1000.0)
    >>> round(float(m.a_w), 3), round(float(m.vdv), 2)  # 1.054 / sqrt 2, 1.054 (3 T / 8)^(1/4)
    (0.745, 2.61)
    """
    check_positive("running_window", running_window)
    aw = weighted_acceleration(acceleration, sample_rate, weighting)
    n = aw.shape[-1]
    dt = 1.0 / sample_rate
    rms = np.sqrt(np.mean(aw**2, axis=-1))
    vdv = np.sum(aw**4, axis=-1) ** 0.25 * dt**0.25
    window = max(1, min(n, round(running_window * sample_rate)))
    energy = np.concatenate([np.zeros((*aw.shape[:-1], 1)), np.cumsum(aw**2, axis=-1)], axis=-1)
    running = (energy[..., window:] - energy[..., :-window]) / window
    mtvv = np.sqrt(np.max(np.maximum(running, 0.0), axis=-1))
    crest = np.max(np.abs(aw), axis=-1) / rms

    def out(v: np.ndarray) -> np.ndarray | float:
        return float(v) if np.ndim(v) == 0 else v

    return RideMetrics(out(rms), out(vdv), out(crest), out(mtvv))
