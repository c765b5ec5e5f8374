"""The reduced model with N bending modes: coordinates (φ_1 … φ_N, y_c, α).

The paper's 3-DOF model (eq. 24–26) is the case N = 1. With more free–free
modes g_k the model stays a Ritz projection of the FE beam on springs onto
(g_1 … g_N, 1, x); the modes are mass-orthogonal to each other and to the rigid
motions, so the mass matrix stays diagonal and the mounts couple everything:

    M_r = diag(M_1 … M_N, m, J)
    K_r = diag(C_1 … C_N, 0, 0) + Σ_i C_i·ψ_iψ_iᵀ,   ψ_i = (g_1(x_i) … g_N(x_i), 1, x_i)

A vertical force F at x loads Q = F·ψ(x); a pitching couple M0 at x loads
Q = M0·ψ'(x) = M0·(g_1'(x) … g_N'(x), 0, 1), by virtual work on the slope
y'(x) = Σ g_k'(x)·φ_k + α. All positions from the centre of mass, SI units.
Functions broadcast over leading axes (speeds, designs).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def coordinates(g: ArrayLike, x: ArrayLike) -> FloatArray:
    """Rows ψ(x) = (g_1(x) … g_N(x), 1, x) turning generalised amplitudes into deflections.

    Parameters
    ----------
    g : array_like, shape (n, N)
        Bending shapes at the points. [-]
    x : array_like, shape (n,)
        Points from the centre of mass. [m]

    Returns
    -------
    ndarray, shape (n, N + 2)
    """
    gg = np.atleast_2d(np.asarray(g, dtype=float))
    xx = np.asarray(x, dtype=float).reshape(-1, 1)
    return np.hstack([gg, np.ones_like(xx), xx])


def slopes(dg: ArrayLike) -> FloatArray:
    """Rows ψ'(x) = (g_1'(x) … g_N'(x), 0, 1): the slope a pitching couple works on.

    Parameters
    ----------
    dg : array_like, shape (n, N)
        Slopes of the bending shapes at the points. [1/m]
    """
    d = np.atleast_2d(np.asarray(dg, dtype=float))
    return np.hstack([d, np.zeros((d.shape[0], 1)), np.ones((d.shape[0], 1))])


def reduced_mass(modal_mass: ArrayLike, mass: float, inertia: float) -> FloatArray:
    """M_r = diag(M_1 … M_N, m, J), eq. (24) extended. [kg, kg·m²]"""
    return np.diag(np.concatenate([np.atleast_1d(np.asarray(modal_mass, dtype=float)), [mass, inertia]]))


def reduced_stiffness(
    modal_stiffness: ArrayLike, mount_rows: ArrayLike, mount_stiffness: ArrayLike
) -> NDArray[np.generic]:
    """K_r = diag(C_1 … C_N, 0, 0) + Σ C_i ψ_iψ_iᵀ, eq. (24)–(25) extended.

    Parameters
    ----------
    modal_stiffness : array_like, shape (N,)
        C_k = ∫EJ g_k''² dx of each bending mode; complex C_k(1 + iη) for frame damping. [N/m]
    mount_rows : array_like, shape (n, N + 2)
        ψ at each mount position (:func:`coordinates`).
    mount_stiffness : array_like, shape (n,)
        Total stiffness at each position; complex C_i(1 + iη_i) for damping. [N/m]

    Returns
    -------
    ndarray, shape (N + 2, N + 2)
        Real or complex, as the stiffnesses are. For N = 1 the entries are
        [[C1, C2, C3], [C2, C0, Cx], [C3, Cx, K]].
    """
    psi = np.asarray(mount_rows, dtype=float)
    c = np.asarray(mount_stiffness)
    modal = np.atleast_1d(np.asarray(modal_stiffness))
    k = (psi.T @ (c[:, None] * psi)).astype(np.result_type(c, modal, float))
    n = modal.size
    k[np.arange(n), np.arange(n)] += modal
    return k


def natural_frequencies(kr: ArrayLike, mr: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Natural frequencies and mass-normalised modes of K_r·a = p²·M_r·a (real K_r, diagonal M_r).

    Returns
    -------
    p : ndarray, shape (N + 2,)
        Ascending. [rad/s]
    modes : ndarray, shape (N + 2, N + 2)
        Columns are the mode vectors.

    Raises
    ------
    numpy.linalg.LinAlgError
        When K_r is not positive definite.
    """
    d = 1.0 / np.sqrt(np.diagonal(np.asarray(mr, dtype=float)))
    scaled = d[:, None] * np.asarray(kr, dtype=float) * d[None, :]
    lam, v = np.linalg.eigh(0.5 * (scaled + scaled.T))
    if np.any(lam <= 0):
        raise np.linalg.LinAlgError("reduced stiffness is not positive definite")
    return np.sqrt(lam), d[:, None] * v


def force_load(force: ArrayLike, rows: ArrayLike) -> NDArray[np.generic]:
    """Generalised force of vertical forces F at points with rows ψ: Q = F·ψ (eq. 26 for N = 1).

    Parameters
    ----------
    force : array_like, shape (...)
        Force amplitude, may be complex. [N]
    rows : array_like, shape (N + 2,)
        ψ at the point of the force.

    Returns
    -------
    ndarray, shape (..., N + 2)
    """
    return np.asarray(force)[..., None] * np.asarray(rows, dtype=float)


def moment_load(moment: ArrayLike, slope_rows: ArrayLike) -> NDArray[np.generic]:
    """Generalised force of a pitching couple M0: Q = M0·ψ'(x) = M0·(g'(x), 0, 1). [N, N·m]"""
    return np.asarray(moment)[..., None] * np.asarray(slope_rows, dtype=float)


def harmonic_amplitudes(kr: ArrayLike, mr: ArrayLike, omega: ArrayLike, load: ArrayLike) -> ComplexArray:
    """Steady-state amplitudes of (K_r − ω²·M_r)·A = Q at many frequencies at once.

    Parameters
    ----------
    kr : array_like, shape (D, D) or (k, D, D)
        Complex reduced stiffness (mount damping C(1 + iη)); one per frequency where the mounts' stiffness
        depends on it.
    mr : array_like, shape (D, D)
        Reduced mass.
    omega : array_like, shape (k,)
        Excitation frequencies. [rad/s]
    load : array_like, shape (k, D)
        Generalised force at each frequency.

    Returns
    -------
    ndarray, shape (k, D)
        Complex 0-peak amplitudes (φ_1 … φ_N [m], y_c [m], α [rad]); NaN where
        the dynamic stiffness is singular (undamped resonance).
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    k = np.asarray(kr, dtype=complex)
    dyn = (k if k.ndim == 3 else k[None]) - (w * w)[:, None, None] * np.asarray(mr, dtype=float)[None]
    q = np.asarray(load, dtype=complex).reshape(w.size, -1)
    out = np.full(q.shape, np.nan + 0j)
    # Refuse near-singular systems rather than print round-off as amplitudes;
    # judged on the mass-scaled matrix so that the units of φ, y and α do not count.
    d = 1.0 / np.sqrt(np.diagonal(np.asarray(mr, dtype=float)))
    cond = np.linalg.cond(d[None, :, None] * dyn * d[None, None, :])
    ok = np.isfinite(cond) & (cond < 1e13)
    if np.any(ok):
        out[ok] = np.linalg.solve(dyn[ok], q[ok][..., None])[..., 0]
    return out
