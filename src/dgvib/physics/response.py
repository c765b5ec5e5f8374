"""Forced response: unbalance force, hysteretic stiffness, overall r.m.s. of harmonics (paper eq. 23–26).

Amplitudes are complex and 0-peak: y(x, t) = Re(y(x)·e^{iωt}). The reduced
model's harmonic solve is :func:`dgvib.physics.reduced.harmonic_amplitudes`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def circular_frequency(speed_rpm: ArrayLike) -> FloatArray:
    """ω = 2π·n/60 for a shaft speed n. [rad/s]"""
    return 2.0 * np.pi * np.asarray(speed_rpm, dtype=float) / 60.0


def unbalance_force(unbalance: ArrayLike, omega: ArrayLike) -> FloatArray:
    """Amplitude of the rotating unbalance force, F0 = U·ω² (docs/model.md §4.1).

    Parameters
    ----------
    unbalance : array_like
        U = m_u·e. [kg·m]
    omega : array_like
        Shaft speed. [rad/s]

    Returns
    -------
    ndarray
        F0, 0-peak. [N]
    """
    w = np.asarray(omega, dtype=float)
    return np.asarray(unbalance, dtype=float) * w * w


def complex_stiffness(stiffness: ArrayLike, loss_factor: ArrayLike) -> ComplexArray:
    """Hysteretic mount stiffness C(1 + iη). [N/m]"""
    return np.asarray(stiffness, dtype=float) * (1.0 + 1j * np.asarray(loss_factor, dtype=float))


def solve_symmetric_3x3(
    a11: ArrayLike, a22: ArrayLike, a33: ArrayLike, a12: ArrayLike, a13: ArrayLike, a23: ArrayLike, b: ArrayLike
) -> ComplexArray:
    """Solve many complex symmetric 3×3 systems A·x = b by the adjugate (Cramer's rule).

    For batches of candidate designs where a loop over ``numpy.linalg.solve``
    would cost more than the arithmetic; the dynamic stiffness of eq. (26) is
    3×3 and well conditioned away from undamped resonance.

    Parameters
    ----------
    a11 ... a23 : array_like
        Entries of the symmetric (not Hermitian) matrix, over designs.
    b : array_like, shape (..., 3)
        Right-hand sides.

    Returns
    -------
    ndarray, shape (..., 3)
    """
    m11, m22, m33, m12, m13, m23 = (np.asarray(v) for v in (a11, a22, a33, a12, a13, a23))
    r = np.asarray(b)
    c11 = m22 * m33 - m23 * m23
    c12 = m13 * m23 - m12 * m33
    c13 = m12 * m23 - m13 * m22
    c22 = m11 * m33 - m13 * m13
    c23 = m12 * m13 - m11 * m23
    c33 = m11 * m22 - m12 * m12
    det = m11 * c11 + m12 * c12 + m13 * c13
    x1 = (c11 * r[..., 0] + c12 * r[..., 1] + c13 * r[..., 2]) / det
    x2 = (c12 * r[..., 0] + c22 * r[..., 1] + c23 * r[..., 2]) / det
    x3 = (c13 * r[..., 0] + c23 * r[..., 1] + c33 * r[..., 2]) / det
    return np.stack([x1, x2, x3], axis=-1)


def overall_rms(
    amplitudes: ArrayLike, frequencies_hz: ArrayLike, groups: ArrayLike | None = None, derivative: int = 0
) -> FloatArray:
    """Overall r.m.s. of harmonics given as 0-peak amplitudes, or of their velocity or acceleration.

    The one rule for combining harmonics (docs/model.md §4.5): harmonics of one
    coherent group (the same engine order, or the same fixed frequency: one
    source, phase fixed but unknown) are added in magnitude first, the worst
    case; the group sums are independent and combine as sqrt(Σ (ω^d·A)² / 2),
    which is also the phase-average of two same-frequency sources whose
    relative phase drifts (a fixed-frequency load meeting an engine order).

    Parameters
    ----------
    amplitudes : array_like, shape (H, ...) or (H, k, ...)
        Complex or real 0-peak amplitudes, axis 0 over harmonics.
    frequencies_hz : array_like, shape (H,) or (H, k)
        Frequency of each harmonic (at each of k points). [Hz]
    groups : array_like of int, shape (H,), optional
        Coherent group of each harmonic; harmonics of one group must share their
        frequency. Default: every harmonic its own group.
    derivative : int
        0 the amplitudes themselves, 1 velocity (× ω), 2 acceleration (× ω²).

    Returns
    -------
    ndarray, shape (...) or (k, ...)
        In the unit of the amplitudes (times s⁻ᵈ).

    Raises
    ------
    ValueError
        If the shapes disagree, a frequency is negative or not finite, or one group mixes frequencies.
    """
    a = np.abs(np.asarray(amplitudes))
    f = np.asarray(frequencies_hz, dtype=float)
    g = np.arange(f.shape[0]) if groups is None else np.asarray(groups)
    if f.ndim not in (1, 2) or a.ndim < f.ndim or a.shape[: f.ndim] != f.shape or g.shape != f.shape[:1]:
        raise ValueError(f"amplitudes {a.shape}, frequencies {f.shape} and groups {g.shape} do not match")
    if not np.all(np.isfinite(f)) or np.any(f < 0.0):
        raise ValueError("frequencies must be finite and not negative")
    _, first, which = np.unique(g, return_index=True, return_inverse=True)
    if not np.allclose(f, f[first][which], rtol=1e-12, atol=0.0):
        raise ValueError("harmonics of one coherent group must share their frequency")
    summed = np.zeros((first.size, *a.shape[1:]))
    np.add.at(summed, which.ravel(), a)
    omega = (2.0 * np.pi * f[first]) ** derivative
    summed *= omega.reshape(omega.shape + (1,) * (a.ndim - f.ndim))
    return np.asarray(np.sqrt(np.sum(summed * summed, axis=0) / 2.0), dtype=float)
