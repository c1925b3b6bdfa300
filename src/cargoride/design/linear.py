"""Exact evaluators of linear models under white noise: stationary covariances from a Lyapunov
equation (docs/design.md). They give the design search closed-form test problems.

A linear system ``x' = A x + B w`` driven by white noise ``w`` of one-sided power spectral
density ``W0`` (so ``E[w(t) w(t + tau)] = W0 / 2 delta(tau)``) has the stationary covariance
``P`` of ``A P + P A^T + B (W0 / 2) B^T = 0``; an output ``y = C x`` has the variance
``C P C^T``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import solve_continuous_lyapunov


def stationary_covariance(A: np.ndarray, B: np.ndarray, psd: float = 1.0) -> np.ndarray:
    """The stationary state covariance of ``x' = A x + B w`` under white ``w``.

    Parameters
    ----------
    A : the (stable) system matrix.
    B : the input column.
    psd : the one-sided power spectral density of ``w`` (per Hz).

    Returns
    -------
    numpy.ndarray
        The covariance ``P`` (states x states).
    """
    B = np.asarray(B, dtype=float).reshape(len(A), -1)
    return np.asarray(solve_continuous_lyapunov(np.asarray(A, float), -0.5 * psd * B @ B.T))


def quarter_car_rms(
    damping: float,
    sprung_mass: float,
    unsprung_mass: float,
    spring: float,
    tyre: float,
    psd: float = 1.0,
) -> tuple[float, float]:
    """RMS sprung-mass acceleration and RMS tyre deflection of a linear quarter car whose road
    *velocity* is white (one-sided PSD ``psd`` [(m/s)^2/Hz]).

    Parameters
    ----------
    damping : the suspension dashpot. [N s/m]
    sprung_mass, unsprung_mass : the body and wheel masses. [kg]
    spring, tyre : the suspension and tyre stiffnesses. [N/m]
    psd : one-sided PSD of the road velocity. [(m/s)^2/Hz]

    Returns
    -------
    tuple of float
        (RMS body acceleration [m/s^2], RMS tyre deflection [m]).
    """
    ms, mu, ks, kt, c = sprung_mass, unsprung_mass, spring, tyre, damping
    # x = (z_s - z_u, z_s', z_u - z_r, z_u'), road velocity w = z_r'
    A = np.array(
        [
            [0.0, 1.0, 0.0, -1.0],
            [-ks / ms, -c / ms, 0.0, c / ms],
            [0.0, 0.0, 0.0, 1.0],
            [ks / mu, c / mu, -kt / mu, -c / mu],
        ]
    )
    P = stationary_covariance(A, np.array([0.0, 0.0, -1.0, 0.0]), psd)
    acc = A[1]
    return math.sqrt(float(acc @ P @ acc)), math.sqrt(float(P[2, 2]))


def isolator_rms(
    damping_ratio: float, natural_frequency: float, psd: float = 1.0
) -> tuple[float, float]:
    """RMS absolute acceleration and RMS relative displacement of a 1-DOF isolator on a base
    whose acceleration is white (one-sided PSD ``psd`` [(m/s^2)^2/Hz]).

    Parameters
    ----------
    damping_ratio : zeta. [-]
    natural_frequency : fn. [Hz]
    psd : one-sided PSD of the base acceleration. [(m/s^2)^2/Hz]

    Returns
    -------
    tuple of float
        (RMS absolute acceleration [m/s^2], RMS relative displacement [m]).
    """
    wn = 2.0 * math.pi * natural_frequency
    # x = (z_rel, z_rel'), z_rel'' = -a_base - 2 zeta wn z_rel' - wn^2 z_rel
    A = np.array([[0.0, 1.0], [-(wn**2), -2.0 * damping_ratio * wn]])
    P = stationary_covariance(A, np.array([0.0, -1.0]), psd)
    absolute = A[1]  # absolute acceleration = z_rel'' + a_base
    return math.sqrt(float(absolute @ P @ absolute)), math.sqrt(float(P[0, 0]))
