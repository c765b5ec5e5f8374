"""Forced response to the rotor unbalance (physics.md §4, paper eq. 23–26).

Amplitudes are complex and 0-peak: y(x, t) = Re(y(x)·e^{iωt}).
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
    """Amplitude of the rotating unbalance force, F0 = U·ω² (physics.md §4).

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


def grade_unbalance(rotor_mass: ArrayLike, balance_grade: ArrayLike, omega: ArrayLike) -> FloatArray:
    """Permissible residual unbalance of ISO 21940-11: U = m_r·G/ω.

    Parameters
    ----------
    rotor_mass : array_like
        Rotor mass m_r. [kg]
    balance_grade : array_like
        Balance quality grade G as a speed. [m/s] (G 6.3 = 6.3e-3 m/s)
    omega : array_like
        Maximum service speed. [rad/s]

    Returns
    -------
    ndarray
        U. [kg·m]

    References
    ----------
    .. [1] ISO 21940-11:2016, e_per = G/Ω, U_per = m·e_per (standards.md).
    """
    return np.asarray(rotor_mass, dtype=float) * np.asarray(balance_grade, dtype=float) / np.asarray(omega, dtype=float)


def default_balance_grade(speed_rpm: float) -> float:
    """ISO 21940-11 balance grade of an electric machine rotor when none is given. [mm/s]

    G 6.3 for maximum rated speeds up to 950 r/min, G 2.5 above (generators with
    shaft height >= 80 mm; standards.md).
    """
    return 6.3 if speed_rpm <= 950.0 else 2.5


def complex_stiffness(stiffness: ArrayLike, loss_factor: ArrayLike) -> ComplexArray:
    """Hysteretic mount stiffness C(1 + iη). [N/m]"""
    return np.asarray(stiffness, dtype=float) * (1.0 + 1j * np.asarray(loss_factor, dtype=float))


def forced_amplitudes(kr: ArrayLike, mr: ArrayLike, omega: float, load: ArrayLike) -> ComplexArray:
    """Solve (K_r − ω²·M_r)·A = Q for the amplitudes (A_φ, A_y, A_α), eq. (26).

    Parameters
    ----------
    kr : array_like, shape (..., 3, 3)
        Reduced stiffness, complex with mount damping.
    mr : array_like, shape (..., 3, 3)
        Reduced mass diag(M, m, J).
    omega : float
        Excitation frequency. [rad/s]
    load : array_like, shape (..., 3)
        Generalised force Q, e.g. :func:`unbalance_load`.

    Returns
    -------
    ndarray, shape (..., 3)
        Complex 0-peak amplitudes: A_φ [m], A_y [m], A_α [rad].

    Raises
    ------
    numpy.linalg.LinAlgError
        At an undamped resonance (singular dynamic stiffness).
    """
    dyn = np.asarray(kr) - omega * omega * np.asarray(mr)
    q = np.asarray(load, dtype=complex)
    a = np.linalg.solve(dyn, q[..., None])[..., 0]
    # A singular dynamic stiffness in floating point gives huge, not infinite,
    # amplitudes; refuse them rather than print noise.
    scale = np.linalg.norm(dyn, axis=(-2, -1)) * np.linalg.norm(a, axis=-1)
    if np.any(~np.isfinite(a)) or np.any(scale > 1e13 * np.linalg.norm(q, axis=-1)):
        raise np.linalg.LinAlgError("undamped resonance: dynamic stiffness is singular")
    return a


def unbalance_load(force: ArrayLike, g_xf: ArrayLike, x_f: ArrayLike) -> FloatArray:
    """Generalised forces of a vertical force F0 at x_f: F0·(g(x_f), 1, x_f).

    Parameters
    ----------
    force : array_like
        F0. [N]
    g_xf : array_like
        Bending shape at the force. [-]
    x_f : array_like
        Force position from the centre of mass. [m]
    """
    f = np.asarray(force, dtype=float)
    return np.stack(
        np.broadcast_arrays(f * np.asarray(g_xf, dtype=float), f, f * np.asarray(x_f, dtype=float)), axis=-1
    )


def deflection(amplitudes: ArrayLike, g: ArrayLike, x: ArrayLike) -> ComplexArray:
    """Complex deflection y(x) = g(x)·A_φ + A_y + x·A_α, eq. (2).

    Parameters
    ----------
    amplitudes : array_like, shape (..., 3)
        (A_φ, A_y, A_α).
    g : array_like, shape (..., n)
        Bending shape at the points. [-]
    x : array_like, shape (..., n)
        Points from the centre of mass. [m]

    Returns
    -------
    ndarray, shape (..., n)
        Complex 0-peak deflection. [m]
    """
    a = np.asarray(amplitudes)
    return a[..., 0:1] * np.asarray(g) + a[..., 1:2] + a[..., 2:3] * np.asarray(x)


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
