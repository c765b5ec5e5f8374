"""The paper's modal constants and natural frequencies (docs/model.md §2–§3).

All positions are measured from the centre of mass. Functions broadcast over
leading axes, so a batch of candidate mount sets (shape ``(..., n)``) is
evaluated in one call.

References
----------
.. [1] "On the Vibrations of Multi-Cylinder Marine Diesel Generators",
   eq. (5), (8), (18), (20)–(22), (24)–(25).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def mount_sums(
    stiffness: ArrayLike, x: ArrayLike, g: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """Mount sums of eq. (21) and (25), without the frame's own C.

    Parameters
    ----------
    stiffness : array_like, shape (..., n)
        Total stiffness at each mount position (count × one mount); may be
        complex, C_i(1 + iη_i). [N/m]
    x : array_like, shape (..., n)
        Mount positions from the centre of mass. [m]
    g : array_like, shape (..., n)
        Bending mode shape at the mounts. [-]

    Returns
    -------
    C0, Cx, K, Cg2, C2, C3
        ΣC_i [N/m], ΣC_i x_i [N], ΣC_i x_i² [N·m], ΣC_i g_i² [N/m],
        ΣC_i g_i [N/m], ΣC_i g_i x_i [N].
    """
    c = np.asarray(stiffness)
    xx = np.asarray(x, dtype=float)
    gg = np.asarray(g, dtype=float)
    return (
        c.sum(axis=-1),
        (c * xx).sum(axis=-1),
        (c * xx * xx).sum(axis=-1),
        (c * gg * gg).sum(axis=-1),
        (c * gg).sum(axis=-1),
        (c * gg * xx).sum(axis=-1),
    )


def free_bending_frequency(bending_stiffness: ArrayLike, modal_mass: ArrayLike) -> FloatArray:
    """Bending frequency of the free (unsupported) frame, eq. (18): p_c = √(C/M).

    Parameters
    ----------
    bending_stiffness : array_like
        Modal stiffness C = ∫EJ g''² dx. [N/m]
    modal_mass : array_like
        Modal mass M = ∫m g² dx. [kg]

    Returns
    -------
    ndarray
        p_c. [rad/s]
    """
    return np.sqrt(np.asarray(bending_stiffness, dtype=float) / np.asarray(modal_mass, dtype=float))


def mounted_bending_frequency(c1: ArrayLike, modal_mass: ArrayLike) -> FloatArray:
    """Partial bending frequency of the mounted frame, eq. (20): p = √(C1/M).

    Parameters
    ----------
    c1 : array_like
        C1 = C + ΣC_i g(x_i)². [N/m]
    modal_mass : array_like
        M. [kg]

    Returns
    -------
    ndarray
        p. [rad/s]
    """
    return np.sqrt(np.asarray(c1, dtype=float) / np.asarray(modal_mass, dtype=float))


def rigid_body_frequencies(
    mass: ArrayLike, inertia: ArrayLike, c0: ArrayLike, cx: ArrayLike, k: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Partial rigid-body frequencies, roots of the biquadratic eq. (22).

    m·J·p⁴ − (m·K + J·C0)·p² + (C0·K − Cx²) = 0. The discriminant is written as
    (mK − JC0)² + 4mJ·Cx² (never negative) and the small root comes from
    Vieta's product, so neither root suffers cancellation.

    Parameters
    ----------
    mass : array_like
        Total mass m. [kg]
    inertia : array_like
        Pitch inertia J about the centre of mass. [kg·m²]
    c0, cx, k : array_like
        ΣC_i [N/m], ΣC_i x_i [N], ΣC_i x_i² [N·m].

    Returns
    -------
    (p_T1, p_T2) : ndarray
        p_T1 <= p_T2. [rad/s]; NaN where the mounts do not restrain pitch
        (C0·K − Cx² <= 0).
    """
    m = np.asarray(mass, dtype=float)
    j = np.asarray(inertia, dtype=float)
    c0 = np.asarray(c0, dtype=float)
    cx = np.asarray(cx, dtype=float)
    k = np.asarray(k, dtype=float)
    a = m * j
    b = m * k + j * c0
    c = c0 * k - cx * cx
    disc = np.sqrt((m * k - j * c0) ** 2 + 4.0 * a * cx * cx)
    upper = (b + disc) / (2.0 * a)
    with np.errstate(invalid="ignore", divide="ignore"):
        lower = np.where(c > 0, c / (a * upper), np.nan)
    return np.sqrt(lower), np.sqrt(upper)


def kinetic_energy_shares(modes: ArrayLike, mr: ArrayLike) -> FloatArray:
    """Share of each coordinate (φ, y_c, α) in each mode's kinetic energy.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``shares[..., i, j]``: share of coordinate i in mode j; columns sum to 1.
    """
    a = np.asarray(modes, dtype=float)
    diag = np.diagonal(np.asarray(mr, dtype=float), axis1=-2, axis2=-1)
    energy = diag[..., :, None] * a * a
    return energy / energy.sum(axis=-2, keepdims=True)


def symmetric_eigenvalues_3x3(
    a11: ArrayLike, a22: ArrayLike, a33: ArrayLike, a12: ArrayLike, a13: ArrayLike, a23: ArrayLike
) -> FloatArray:
    """Eigenvalues of many real symmetric 3×3 matrices at once, ascending.

    Cyclic Jacobi rotations over arrays of matrices, the (2, 3) pair first:
    for eq. (24) that rotation diagonalises the rigid-body block exactly, and
    the weak bending couplings left then vanish quadratically: after two sweeps
    they move the eigenvalues by far less than round-off. Matrices not yet
    diagonal get more sweeps.
    Unlike the closed-form trigonometric solution, Jacobi keeps full accuracy
    when two eigenvalues nearly coincide (bounce and pitch often do).

    Parameters
    ----------
    a11, a22, a33, a12, a13, a23 : array_like, same shape
        The six distinct entries.

    Returns
    -------
    ndarray, shape (..., 3)
    """
    arrays = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float)) for v in (a11, a22, a33, a12, a13, a23)))
    shape = np.broadcast(*(np.asarray(v) for v in (a11, a22, a33, a12, a13, a23))).shape
    d = np.stack(arrays[:3], axis=0)
    o = np.stack(arrays[3:], axis=0)
    _jacobi(d, o, 2)
    for _ in range(30):
        # An off-diagonal o between diagonals a, b moves the eigenvalues by about
        # o²/|a − b|: stop when that is below 1e-14 of their size.
        pending = np.zeros(d.shape[1], dtype=bool)
        for (p, q), off in zip(((0, 1), (0, 2), (1, 2)), o):
            a, b = d[p], d[q]
            pending |= off * off > 1e-14 * np.abs(a - b) * (np.abs(a) + np.abs(b))
        if not np.any(pending):
            break
        dp, op = d[:, pending], o[:, pending]
        _jacobi(dp, op, 1)
        d[:, pending], o[:, pending] = dp, op
    # Sorting network on the three rows (no arithmetic, so no round-off).
    lo01, hi01 = np.minimum(d[0], d[1]), np.maximum(d[0], d[1])
    low = np.minimum(lo01, d[2])
    high = np.maximum(hi01, d[2])
    mid = np.maximum(lo01, np.minimum(hi01, d[2]))
    return np.stack([low, mid, high], axis=-1).reshape(*shape, 3)


#: Jacobi pairs (p, q), the slot of a_pq among (a12, a13, a23), and the slots of
#: (a_rp, a_rq) for the third index r; the rigid-body pair (1, 2) goes first.
_PAIRS = ((1, 2, 2, 0, 0, 1), (0, 1, 0, 2, 1, 2), (0, 2, 1, 1, 0, 2))


def _jacobi(d: FloatArray, o: FloatArray, sweeps: int) -> None:
    """In-place Jacobi sweeps on diagonals ``d`` (3, ...) and off-diagonals ``o`` (a12, a13, a23)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        for _ in range(sweeps):
            # p, q: the pair zeroed; k: its slot; r: the third index, with slots rp, rq.
            for p, q, k, _r, rp, rq in _PAIRS:
                apq = o[k]
                tau = d[q] - d[p]
                h = 2.0 * apq
                # tan of the rotation, the smaller root; the 1e-300 makes apq = tau = 0 a no-op, not 0/0.
                t = h * np.copysign(1.0, tau) / (np.abs(tau) + np.sqrt(tau * tau + h * h) + 1e-300)
                c = 1.0 / np.sqrt(1.0 + t * t)
                s = t * c
                shift = t * apq
                d[p] -= shift
                d[q] += shift
                arp, arq = o[rp], o[rq]
                rotated = c * arp - s * arq  # a new array: arp is still needed
                o[rq] = s * arp + c * arq
                o[rp] = rotated
                o[k] = 0.0


def coupled_frequencies(kr: tuple[ArrayLike, ...], mr: tuple[ArrayLike, ArrayLike, ArrayLike]) -> FloatArray:
    """Coupled 3-DOF frequencies of many designs, without eigenvectors.

    Parameters
    ----------
    kr : (C1, C2, C3, C0, Cx, K)
        Entries of K_r, eq. (24), each an array over designs.
    mr : (M, m, J)
        Diagonal of M_r.

    Returns
    -------
    ndarray, shape (..., 3)
        Ascending frequencies. [rad/s]; NaN where K_r is not positive definite.
    """
    c1, c2, c3, c0, cx, k = (np.asarray(v, dtype=float) for v in kr)
    d = [1.0 / np.sqrt(np.asarray(v, dtype=float)) for v in mr]
    lam = symmetric_eigenvalues_3x3(
        c1 * d[0] ** 2, c0 * d[1] ** 2, k * d[2] ** 2, c2 * d[0] * d[1], c3 * d[0] * d[2], cx * d[1] * d[2]
    )
    with np.errstate(invalid="ignore"):
        return np.where(lam > 0, np.sqrt(np.abs(lam)), np.nan)
