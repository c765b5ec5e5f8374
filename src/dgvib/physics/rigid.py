"""Six-degree-of-freedom rigid-body model of the set on its mounts.

The engine, generator and common frame move as one rigid body on linear
three-axis springs. Axes: x along the frame, y lateral (to port), z up,
right-handed; rotations θ_x (roll), θ_y (pitch), θ_z (yaw), positive by the
right-hand rule. The coordinates ``q = (u_x, u_y, u_z, θ_x, θ_y, θ_z)`` are the
small motion of the body at its centre of mass C [m, rad]; a point at C + d
then moves by ``u + θ × d`` (:func:`transfer`).

Mass and inertia are exact integrals of the description (line sections and
lumped parts, parallel-axis theorem); K is the sum of the mounts' stiffnesses
carried to C, and the modes solve K·φ = ω²·M·φ.

References
----------
.. [1] C. M. Harris, A. G. Piersol (eds.), *Harris' Shock and Vibration
   Handbook*, 5th ed., 2002, ch. 3, "Vibration of a resiliently supported
   rigid body" (the 6×6 stiffness of inclined mounts, coupled modes).
.. [2] H. Goldstein, *Classical Mechanics*, 3rd ed., 2002, §5.3 (inertia
   tensor, parallel-axis theorem).
.. [3] H. W. Kuhn, "The Hungarian method for the assignment problem", *Naval
   Research Logistics Quarterly* 2 (1955) 83–97; the O(n³) form with
   potentials: R. E. Burkard, M. Dell'Amico, S. Martello, *Assignment
   Problems*, 2009, §4.4.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

#: The six coordinates, in the order of q, M and K.
COORDINATES = ("x", "y", "z", "rx", "ry", "rz")
#: The usual name of a mode dominated by each coordinate.
MODE_NAMES = ("surge", "sway", "bounce", "roll", "pitch", "yaw")

#: Condition number from which a static stiffness counts as singular (the solution has no digits left).
ILL_CONDITIONED = 1e13

#: Eigenvalues of K·φ = λ·M·φ below −PSD_TOLERANCE·max|λ| are not round-off:
#: K is then not positive semi-definite.
PSD_TOLERANCE = 1e-10

#: A part: mass [kg], centre [m] (3,), inertia tensor about its own centre [kg·m²] (3, 3).
Part = tuple[float, ArrayLike, ArrayLike]


def point_inertia(mass: ArrayLike, d: ArrayLike) -> FloatArray:
    """Inertia of point masses at offsets d about the origin: m (|d|² 1 − d dᵀ) [2, eq. 5.20].

    Parameters
    ----------
    mass : array_like, shape (...)
        Masses. [kg]
    d : array_like, shape (..., 3)
        Offsets from the reference point. [m]

    Returns
    -------
    ndarray, shape (..., 3, 3)
        [kg·m²]
    """
    dd = np.asarray(d, dtype=float)
    m = np.asarray(mass, dtype=float)
    outer = dd[..., :, None] * dd[..., None, :]
    square = np.einsum("...i,...i->...", dd, dd)[..., None, None] * np.eye(3)
    return m[..., None, None] * (square - outer)


def combine(parts: Sequence[Part]) -> tuple[float, FloatArray, FloatArray]:
    """Total mass, centre of mass and inertia tensor about it (parallel-axis theorem [2]).

    I_C = Σ (I_i + m_i (|d_i|² 1 − d_i d_iᵀ)), d_i = r_i − C, each d taken
    directly (no Σ m r² − m C² cancellation).

    Parameters
    ----------
    parts : sequence of (mass, centre, tensor)
        Mass [kg], centre (3,) [m] and inertia tensor about the part's own
        centre (3, 3) [kg·m²]; a lumped mass has a diagonal one (roll, pitch, yaw).

    Returns
    -------
    (mass, centre, tensor)
        [kg], (3,) [m], (3, 3) about the total centre [kg·m²].

    Raises
    ------
    ValueError
        If the total mass is not positive (the centre is then undefined).
    """
    masses = np.array([float(p[0]) for p in parts], dtype=float)
    centres = np.array([np.asarray(p[1], dtype=float) for p in parts], dtype=float).reshape(-1, 3)
    tensors = np.array([np.asarray(p[2], dtype=float) for p in parts], dtype=float).reshape(-1, 3, 3)
    total = float(masses.sum())
    if not total > 0.0:
        raise ValueError(f"the total mass must be positive, got {total!r} kg")
    centre = masses @ centres / total
    tensor = tensors.sum(axis=0) + point_inertia(masses, centres - centre).sum(axis=0)
    return total, centre, 0.5 * (tensor + tensor.T)


def inertia_of_line(
    stations: ArrayLike, mass_per_length: ArrayLike, roll_inertia_per_length: ArrayLike, z: float = 0.0
) -> tuple[float, FloatArray, FloatArray]:
    """Mass, centre and inertia tensor of piecewise-constant line masses along x at height z.

    Each section [a, b] of length ℓ = b − a is a uniform segment at (ā, 0, z):
    mass μℓ, own inertia diag(ρℓ, μℓ³/12, μℓ³/12) (ρ the roll inertia per length
    about the line), exact; the sections are combined by :func:`combine`.

    Parameters
    ----------
    stations : array_like, shape (n + 1,)
        Section ends, ascending. [m]
    mass_per_length : array_like, shape (n,)
        μ of each section. [kg/m]
    roll_inertia_per_length : array_like, shape (n,)
        ρ of each section, about the x axis through the line. [kg·m²/m]
    z : float
        Height of the line. [m]

    Returns
    -------
    (mass, centre, tensor)
        [kg], (3,) [m], (3, 3) about the line's centre of mass [kg·m²].
    """
    st = np.asarray(stations, dtype=float)
    mu = np.asarray(mass_per_length, dtype=float)
    rho = np.asarray(roll_inertia_per_length, dtype=float)
    h = np.diff(st)
    m = mu * h
    own = np.zeros((h.size, 3, 3))
    own[:, 0, 0] = rho * h
    own[:, 1, 1] = own[:, 2, 2] = m * h * h / 12.0
    mid = 0.5 * (st[:-1] + st[1:])
    centres = np.stack([mid, np.zeros_like(mid), np.full_like(mid, float(z))], axis=1)
    return combine([(float(m[i]), centres[i], own[i]) for i in range(h.size)])


def mass_matrix(mass: float, tensor: ArrayLike) -> FloatArray:
    """Rigid-body mass matrix at the centre of mass: diag(m, m, m) ⊕ I_C [1]. [kg, kg·m²]"""
    out = np.zeros((6, 6))
    out[:3, :3] = float(mass) * np.eye(3)
    out[3:, 3:] = np.asarray(tensor, dtype=float)
    return out


def rotation_about_x(angle: ArrayLike) -> FloatArray:
    """R = [[1, 0, 0], [0, cos θ, −sin θ], [0, sin θ, cos θ]], shape (..., 3, 3)."""
    t = np.asarray(angle, dtype=float)
    c, s = np.cos(t), np.sin(t)
    out = np.zeros((*t.shape, 3, 3))
    out[..., 0, 0] = 1.0
    out[..., 1, 1] = out[..., 2, 2] = c
    out[..., 1, 2] = -s
    out[..., 2, 1] = s
    return out


def mount_stiffness(k_long: ArrayLike, k_lat: ArrayLike, k_vert: ArrayLike, inclination_rad: ArrayLike) -> FloatArray:
    """Global 3×3 stiffness of a mount whose axes are rotated by θ about x [1].

    k = R diag(k_x, k_y, k_z) Rᵀ with R :func:`rotation_about_x`; the local axes
    are x longitudinal, y lateral, z compression. For θ > 0 the compression axis
    R·e_z = (0, −sin θ, cos θ) leans toward −y.

    Parameters
    ----------
    k_long, k_lat, k_vert : array_like, shape (...)
        Stiffness along the local x, y, z axes. [N/m]
    inclination_rad : array_like, shape (...)
        θ. [rad]

    Returns
    -------
    ndarray, shape (..., 3, 3)
        [N/m]
    """
    kx, ky, kz, t = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (k_long, k_lat, k_vert, inclination_rad)))
    r = rotation_about_x(t)
    local = np.stack([kx, ky, kz], axis=-1)
    return np.einsum("...ij,...j,...kj->...ik", r, local, r)


def mirror_pair(
    position: ArrayLike, k_long: float, k_lat: float, k_vert: float, inclination: float
) -> tuple[FloatArray, FloatArray]:
    """A mirror pair of mounts: at (x, +|y|, z) inclined +θ and at (x, −|y|, z) inclined −θ.

    Returns
    -------
    (positions, stiffnesses)
        (2, 3) [m] and (2, 3, 3) global stiffnesses [N/m] (:func:`mount_stiffness`).
    """
    p = np.asarray(position, dtype=float)
    y = abs(float(p[1]))
    positions = np.array([[p[0], y, p[2]], [p[0], -y, p[2]]], dtype=float)
    t = float(inclination)
    return positions, mount_stiffness(k_long, k_lat, k_vert, np.array([t, -t]))


def cross_matrix(d: ArrayLike) -> FloatArray:
    """[d]×, with [d]× v = d × v; shape (..., 3, 3)."""
    dd = np.asarray(d, dtype=float)
    out = np.zeros((*dd.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -dd[..., 2], dd[..., 1]
    out[..., 1, 0], out[..., 1, 2] = dd[..., 2], -dd[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -dd[..., 1], dd[..., 0]
    return out


def transfer(d: ArrayLike) -> FloatArray:
    """T = [I₃, −[d]×]: displacement u + θ × d of the point C + d from q [1].

    Parameters
    ----------
    d : array_like, shape (..., 3)
        Offset of the point from the centre of mass. [m]

    Returns
    -------
    ndarray, shape (..., 3, 6)
        [-, m/rad]
    """
    dd = np.asarray(d, dtype=float)
    out = np.zeros((*dd.shape[:-1], 3, 6))
    out[..., :, :3] = np.eye(3)
    out[..., :, 3:] = -cross_matrix(dd)
    return out


def stiffness_matrix(positions: ArrayLike, stiffnesses: ArrayLike, counts: ArrayLike, centre: ArrayLike) -> FloatArray:
    """6×6 stiffness of the mounts at the centre of mass: K = Σ count_i T_iᵀ k_i T_i [1].

    Parameters
    ----------
    positions : array_like, shape (n, 3)
        Mount positions (elastic centres). [m]
    stiffnesses : array_like, shape (n, 3, 3)
        Global stiffness of one mount at each position. [N/m]
    counts : array_like, shape (n,)
        Mounts at each position (a mirror pair is two positions: :func:`mirror_pair`).
    centre : array_like, shape (3,)
        Centre of mass C. [m]

    Returns
    -------
    ndarray, shape (6, 6)
        [N/m, N/rad, N·m/rad]
    """
    pos = np.asarray(positions, dtype=float).reshape(-1, 3)
    k = np.asarray(stiffnesses, dtype=float).reshape(-1, 3, 3)
    n = np.broadcast_to(np.asarray(counts, dtype=float), (pos.shape[0],))
    t = transfer(pos - np.asarray(centre, dtype=float))
    out = np.einsum("n,nia,nij,njb->ab", n, t, k, t)
    return 0.5 * (out + out.T)


def _kinetic_energy_shares(mass: FloatArray, shapes: FloatArray) -> FloatArray:
    """shares[j, k] = φ_jk (M φ_k)_j; each column sums to φ_kᵀ M φ_k = 1."""
    return shapes * (mass @ shapes)


def rigid_body_modes(mass: ArrayLike, stiffness: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Rigid-body modes: K φ = ω² M φ (through the Cholesky factor of M), f = √λ/2π [1].

    Eigenvalues within round-off below zero (|λ| ≤ PSD_TOLERANCE·max|λ|) are
    set to 0: an unrestrained motion. Each shape is M-normalised and signed so
    its largest-magnitude entry is positive.

    Parameters
    ----------
    mass, stiffness : array_like, shape (6, 6)
        M [kg, kg·m²] and K [N/m, N/rad, N·m/rad], symmetric.

    Returns
    -------
    (frequencies, shapes, shares)
        Ascending frequencies (6,) [Hz]; shapes (6, 6), column k the mode k,
        φᵀ M φ = 1; kinetic-energy shares (6, 6), ``shares[j, k]`` of coordinate
        j in mode k, columns summing to 1 (a share may be slightly negative when
        the inertia tensor has products of inertia).

    Raises
    ------
    numpy.linalg.LinAlgError
        If K is not positive semi-definite beyond round-off (or M not positive definite).
    """
    m = np.asarray(mass, dtype=float)
    k = np.asarray(stiffness, dtype=float)
    # K φ = λ M φ as the standard problem of L⁻¹ K L⁻ᵀ (M = L Lᵀ), in numpy: no scipy import for a 6 × 6.
    chol = np.linalg.cholesky(0.5 * (m + m.T))
    inv = np.linalg.inv(chol)
    lam, y = np.linalg.eigh(inv @ (0.5 * (k + k.T)) @ inv.T)
    shapes = inv.T @ y
    scale = float(np.max(np.abs(lam))) if lam.size else 0.0
    if lam[0] < -PSD_TOLERANCE * scale:
        raise np.linalg.LinAlgError(f"the stiffness matrix is not positive semi-definite (λ = {lam[0]:.3e})")
    lam = np.clip(lam, 0.0, None)
    big = np.argmax(np.abs(shapes), axis=0)
    shapes = shapes * np.sign(shapes[big, np.arange(shapes.shape[1])])
    return np.sqrt(lam) / (2.0 * np.pi), shapes, _kinetic_energy_shares(m, shapes)


def largest_assignment(weights: ArrayLike) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """(rows, cols): one column for each row of a square ``weights`` matrix, each column once, with the
    largest total weight: the assignment problem, by the Hungarian method with potentials, O(n³) [3].

    Written here, not taken from scipy.optimize: a check of a spatial file would otherwise import
    scipy for a 6 × 6 to 16 × 16 problem, several times the analysis's own time.
    """
    cost = -np.asarray(weights, dtype=float)
    n = cost.shape[0]
    u, v = np.zeros(n + 1), np.zeros(n + 1)
    match = np.zeros(n + 1, dtype=np.intp)  # match[j]: the row (1-based) given column j; 0: none
    for i in range(1, n + 1):
        match[0] = i
        j0 = 0
        least = np.full(n + 1, np.inf)
        way = np.zeros(n + 1, dtype=np.intp)
        used = np.zeros(n + 1, dtype=bool)
        while match[j0] != 0:
            used[j0] = True
            i0 = match[j0]
            free = ~used[1:]
            reduced = cost[i0 - 1] - u[i0] - v[1:]
            better = free & (reduced < least[1:])
            least[1:][better] = reduced[better]
            way[1:][better] = j0
            candidates = np.where(free, least[1:], np.inf)
            j1 = int(np.argmin(candidates)) + 1
            delta = candidates[j1 - 1]
            u[match[used]] += delta
            v[used] -= delta
            least[1:][free] -= delta
            j0 = j1
        while j0:
            j1 = way[j0]
            match[j0] = match[j1]
            j0 = j1
    rows = match[1:] - 1
    order = np.argsort(rows)
    return rows[order].astype(np.intp), np.arange(n, dtype=np.intp)[order]


def mode_names(shares: ArrayLike) -> tuple[str, ...]:
    """Name of each mode (column of ``shares``) by its coordinate (:data:`MODE_NAMES`), each name once:
    the assignment of coordinates to modes with the largest total share (:func:`largest_assignment`),
    so two strongly coupled modes are not both called "surge". Decoupled modes get their dominant one."""
    s = np.asarray(shares, dtype=float)
    rows, cols = largest_assignment(s)
    names = [""] * s.shape[1]
    for j, k in zip(rows, cols):
        names[int(k)] = MODE_NAMES[int(j)]
    return tuple(names)


def static_deflection(stiffness: ArrayLike, load: ArrayLike) -> FloatArray:
    """Static motion q of the body under a load at C: K q = (F_x, F_y, F_z, M_x, M_y, M_z).

    Parameters
    ----------
    stiffness : array_like, shape (6, 6)
        K. [N/m, N/rad, N·m/rad]
    load : array_like, shape (6,)
        Forces [N] and moments [N·m] about C.

    Returns
    -------
    ndarray, shape (6,)
        q. [m, rad]
    """
    k = np.asarray(stiffness, dtype=float)
    if not np.linalg.cond(k) < ILL_CONDITIONED:
        raise np.linalg.LinAlgError(
            f"the stiffness matrix is singular to working precision (condition ≥ {ILL_CONDITIONED:.0e})"
        )
    return np.asarray(np.linalg.solve(k, np.asarray(load, dtype=float)))


def mount_deflections(q: ArrayLike, positions: ArrayLike, centre: ArrayLike) -> FloatArray:
    """Displacement T_i q = u + θ × d_i of each mount, d_i = r_i − C. [m], shape (n, 3)"""
    qq = np.asarray(q, dtype=float)
    d = np.asarray(positions, dtype=float).reshape(-1, 3) - np.asarray(centre, dtype=float)
    return qq[:3] + np.cross(qq[3:], d)


def mount_forces(q: ArrayLike, positions: ArrayLike, stiffnesses: ArrayLike, centre: ArrayLike) -> FloatArray:
    """Force the body exerts on one mount at each position: k_i T_i q. [N], shape (n, 3)

    In equilibrium Σ count_i T_iᵀ f_i is the applied load at C.
    """
    k = np.asarray(stiffnesses, dtype=float).reshape(-1, 3, 3)
    return np.einsum("nij,nj->ni", k, mount_deflections(q, positions, centre))
