"""Finite-element model of the free–free frame and its bending modes.

The frame (engine + generator + common base frame) is an Euler–Bernoulli beam
of piecewise-constant mass per length and bending stiffness, with lumped masses
and pitch inertias at nodes (docs/model.md §1, §6.1). Hermite cubic elements with a
consistent mass matrix; two degrees of freedom per node, ordered
``(w_0, θ_0, w_1, θ_1, ...)``: deflection [m] and slope [rad].

The free–free stiffness matrix is singular (bounce and pitch). Every eigen
solve here works in the basis ``T = [R, Z]`` of the rigid modes ``R`` and an
M-orthogonal complement ``Z``: ``Rᵀ K R`` and ``Rᵀ K Z`` vanish exactly and
are set to zero rather than computed, so the soft mount springs are never
swamped by round-off from the ~1e15 N/m element stiffnesses, and the lowest
frequencies come from the *largest* eigenvalues of the inverse problem.

References
----------
.. [1] The dgvib model notes, docs/model.md §6.1–§6.2 (paper eq. 1, 5, 8, 12).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

#: Default number of elements along the frame. Hermite elements converge as
#: h⁴; with 48 elements the reported frequencies agree with a 4× finer mesh to
#: better than 1e-6 (tests/test_frame.py), and finer meshes only add round-off.
DEFAULT_ELEMENTS = 48


def element_stiffness(bending_stiffness: ArrayLike, length: ArrayLike) -> FloatArray:
    """Hermite beam element stiffness matrices.

    Parameters
    ----------
    bending_stiffness : array_like, shape (n,)
        E·J of each element. [N·m²]
    length : array_like, shape (n,)
        Element lengths. [m]

    Returns
    -------
    ndarray, shape (n, 4, 4)
        Stiffness for DOFs (w1, θ1, w2, θ2). [N/m, N, N·m]
    """
    ej = np.asarray(bending_stiffness, dtype=float)
    h = np.asarray(length, dtype=float)
    k = np.empty((h.size, 4, 4))
    h2 = h * h
    rows = (
        (12.0, 6.0 * h, -12.0, 6.0 * h),
        (6.0 * h, 4.0 * h2, -6.0 * h, 2.0 * h2),
        (-12.0, -6.0 * h, 12.0, -6.0 * h),
        (6.0 * h, 2.0 * h2, -6.0 * h, 4.0 * h2),
    )
    for i, row in enumerate(rows):
        for j, value in enumerate(row):
            k[:, i, j] = value
    return k * (ej / h**3)[:, None, None]


def element_mass(mass_per_length: ArrayLike, length: ArrayLike) -> FloatArray:
    """Consistent mass matrices of Hermite beam elements.

    Parameters
    ----------
    mass_per_length : array_like, shape (n,)
        Mass per unit length of each element. [kg/m]
    length : array_like, shape (n,)
        Element lengths. [m]

    Returns
    -------
    ndarray, shape (n, 4, 4)
        Mass for DOFs (w1, θ1, w2, θ2). [kg, kg·m, kg·m²]
    """
    mu = np.asarray(mass_per_length, dtype=float)
    h = np.asarray(length, dtype=float)
    m = np.empty((h.size, 4, 4))
    h2 = h * h
    rows = (
        (156.0, 22.0 * h, 54.0, -13.0 * h),
        (22.0 * h, 4.0 * h2, 13.0 * h, -3.0 * h2),
        (54.0, 13.0 * h, 156.0, -22.0 * h),
        (-13.0 * h, -3.0 * h2, -22.0 * h, 4.0 * h2),
    )
    for i, row in enumerate(rows):
        for j, value in enumerate(row):
            m[:, i, j] = value
    return m * (mu * h / 420.0)[:, None, None]


#: Breakpoints closer than this fraction of the target element length are one
#: node: a sliver element (EJ/h³ with tiny h) would make K numerically singular.
#: A mount or mass that falls inside an element is applied through the Hermite
#: shape functions at its exact position instead.
SLIVER = 0.1


def mesh_nodes(stations: ArrayLike, points: ArrayLike = (), elements: int = DEFAULT_ELEMENTS) -> FloatArray:
    """Node positions: every station and point, with intervals subdivided.

    Each interval between consecutive breakpoints gets ``round(elements · len/L)``
    equal elements (at least one), so the mesh is close to uniform with about
    ``elements`` elements in all, none longer than 1.5 L/elements. Breakpoints closer than ``SLIVER · L/elements``
    to the previous one are dropped (the frame's ends are always kept).

    Parameters
    ----------
    stations : array_like
        Section boundaries, strictly increasing. [m]
    points : array_like
        Further positions that should be nodes (mounts, lumped masses, force). [m]
    elements : int
        Target number of elements along the frame.

    Returns
    -------
    ndarray
        Sorted node positions. [m]
    """
    st = np.asarray(stations, dtype=float)
    length = st[-1] - st[0]
    tol = SLIVER * length / elements
    # Stations first (they bound the material), then the points that are not
    # within a sliver of a kept breakpoint.
    breaks = _spaced(st, np.array([st[0], st[-1]]), tol)
    breaks = _spaced(np.asarray(points, dtype=float).ravel(), breaks, tol)
    pieces = [np.array(breaks[:1])]
    for a, b in zip(breaks[:-1], breaks[1:]):
        n = max(1, int(np.rint(elements * (b - a) / length)))
        pieces.append(np.linspace(a, b, n + 1)[1:])
    return np.concatenate(pieces)


def _spaced(candidates: ArrayLike, kept: ArrayLike, tol: float) -> list[float]:
    """``kept`` plus each candidate at least ``tol`` from everything kept so far, sorted."""
    out = sorted(float(v) for v in np.ravel(kept))
    for x in np.unique(np.asarray(candidates, dtype=float)).tolist():
        i = bisect.bisect_left(out, x)
        near = (i > 0 and x - out[i - 1] < tol) or (i < len(out) and out[i] - x < tol)
        if not near:
            out.insert(i, x)
    return out


def element_properties(
    nodes: FloatArray, stations: ArrayLike, mass_per_length: ArrayLike, bending_stiffness: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Mass per length and E·J of each element from the piecewise-constant sections.

    An element inside one section takes its values. One that spans a dropped
    sliver section takes the length-weighted mean of m (mass is kept exactly)
    and of 1/EJ (flexibilities in series add under a common bending moment).

    Returns
    -------
    (mass_per_length, bending_stiffness) : ndarray, shape (elements,)
        [kg/m], [N·m²]
    """
    st = np.asarray(stations, dtype=float)
    mu = np.asarray(mass_per_length, dtype=float)
    flex = 1.0 / np.asarray(bending_stiffness, dtype=float)
    # Cumulative integrals of m and 1/EJ at the stations, then at the nodes.
    cum_m = np.concatenate([[0.0], np.cumsum(mu * np.diff(st))])
    cum_f = np.concatenate([[0.0], np.cumsum(flex * np.diff(st))])
    at_m = np.interp(nodes, st, cum_m)
    at_f = np.interp(nodes, st, cum_f)
    h = np.diff(nodes)
    return np.diff(at_m) / h, h / np.diff(at_f)


def shape_functions(nodes: FloatArray, x: ArrayLike, derivative: bool = False) -> FloatArray:
    """Rows that evaluate a DOF-space shape (or its slope) at positions ``x``.

    Hermite cubic interpolation on the element that contains each x; at a
    node the row is a unit vector on that node's DOF.

    Returns
    -------
    ndarray, shape (len(x), 2·nodes)
    """
    xx = np.atleast_1d(np.asarray(x, dtype=float))
    e = np.clip(np.searchsorted(nodes, xx, side="right") - 1, 0, nodes.size - 2)
    h = nodes[e + 1] - nodes[e]
    s = np.clip((xx - nodes[e]) / h, 0.0, 1.0)
    if derivative:
        n = np.stack([(-6 * s + 6 * s**2) / h, 1 - 4 * s + 3 * s**2, (6 * s - 6 * s**2) / h, -2 * s + 3 * s**2], axis=1)
    else:
        n = np.stack(
            [1 - 3 * s**2 + 2 * s**3, h * (s - 2 * s**2 + s**3), 3 * s**2 - 2 * s**3, h * (-(s**2) + s**3)], axis=1
        )
    rows = np.zeros((xx.size, 2 * nodes.size))
    cols = 2 * e[:, None] + np.arange(4)[None, :]
    np.put_along_axis(rows, cols, n, axis=1)
    return rows


def assemble(
    nodes: FloatArray,
    stations: ArrayLike,
    mass_per_length: ArrayLike,
    bending_stiffness: ArrayLike,
    mass_x: ArrayLike = (),
    mass: ArrayLike = (),
    inertia: ArrayLike = (),
) -> tuple[FloatArray, FloatArray]:
    """Global stiffness and mass matrices of the free–free frame.

    Parameters
    ----------
    nodes : ndarray
        Node positions from :func:`mesh_nodes`. [m]
    stations : array_like
        Section boundaries. [m]
    mass_per_length, bending_stiffness : array_like
        Per section. [kg/m], [N·m²]
    mass_x, mass, inertia : array_like
        Lumped masses: positions [m], masses [kg] and pitch inertias about
        their own centres [kg·m²], applied through the shape functions.

    Returns
    -------
    (K, M) : ndarray, shape (2·nodes, 2·nodes)
    """
    h = np.diff(nodes)
    mu, ej = element_properties(nodes, stations, mass_per_length, bending_stiffness)
    ke = element_stiffness(ej, h)
    me = element_mass(mu, h)
    ndof = 2 * nodes.size
    dofs = 2 * np.arange(h.size)[:, None] + np.arange(4)[None, :]
    rows = np.broadcast_to(dofs[:, :, None], ke.shape)
    cols = np.broadcast_to(dofs[:, None, :], ke.shape)
    k = np.zeros((ndof, ndof))
    m = np.zeros((ndof, ndof))
    np.add.at(k, (rows, cols), ke)
    np.add.at(m, (rows, cols), me)
    if np.size(mass_x):
        nw = shape_functions(nodes, mass_x)
        nt = shape_functions(nodes, mass_x, derivative=True)
        m += nw.T @ (np.asarray(mass, dtype=float)[:, None] * nw)
        m += nt.T @ (np.asarray(inertia, dtype=float)[:, None] * nt)
    return k, m


def rigid_modes(nodes: FloatArray, x_ref: float = 0.0) -> FloatArray:
    """Rigid-body modes in DOF space: bounce (w = 1) and pitch (w = x − x_ref, θ = 1).

    Returns
    -------
    ndarray, shape (2·nodes, 2)
    """
    r = np.zeros((2 * nodes.size, 2))
    r[0::2, 0] = 1.0
    r[0::2, 1] = nodes - x_ref
    r[1::2, 1] = 1.0
    return r


def complement_basis(m: FloatArray, r: FloatArray) -> FloatArray:
    """Orthonormal basis ``Z`` of the M-orthogonal complement of the rigid modes.

    ``Rᵀ M Z = 0`` to round-off, so any shape ``Z a`` satisfies the paper's
    orthogonality conditions (12): m1 = m2 = 0.
    """
    q, _ = np.linalg.qr(m @ r, mode="complete")
    return q[:, r.shape[1] :]


def _inverse_eigh(k: FloatArray, m: FloatArray, count: int) -> tuple[FloatArray, FloatArray]:
    """Lowest ``count`` eigenpairs of ``k a = λ m a`` for positive definite ``k``.

    Solved as the largest eigenvalues 1/λ of ``A = L⁻¹ m L⁻ᵀ`` with ``k = L Lᵀ``,
    so the low eigenvalues carry relative, not absolute, round-off.
    Eigenvectors are m-normalised.
    """
    chol = np.linalg.cholesky(k)
    # One solve for L⁻¹ (numpy has no triangular solver), then products only.
    inv = np.linalg.solve(chol, np.eye(chol.shape[0]))
    a = inv @ m @ inv.T
    mu, v = _dominant_eigh(0.5 * (a + a.T), count)
    vec = inv.T @ v
    vec /= np.sqrt(np.einsum("ij,ik,kj->j", vec, m, vec))
    return 1.0 / mu, vec


def _dominant_eigh(a: FloatArray, count: int, tol: float = 1e-13) -> tuple[FloatArray, FloatArray]:
    """The ``count`` largest eigenpairs of a symmetric positive semi-definite ``a``.

    Subspace iteration with Rayleigh–Ritz on a block of ``count + 4`` vectors:
    the wanted eigenvalues of the inverse problem are far larger than the rest,
    so a handful of products replaces a full ``eigh`` (2 ms at n = 160). Falls
    back to the full decomposition if it does not converge.
    """
    n = a.shape[0]
    block = min(n, count + 4)
    if block >= n // 2:
        mu, v = np.linalg.eigh(a)
        return mu[::-1][:count], v[:, ::-1][:, :count]
    x = np.random.default_rng(0).standard_normal((n, block))
    for _ in range(200):
        q, _ = np.linalg.qr(a @ x)
        aq = a @ q
        theta, w = np.linalg.eigh(q.T @ aq)
        theta, w = theta[::-1], w[:, ::-1]
        x = q @ w
        residual = np.linalg.norm(aq @ w[:, :count] - x[:, :count] * theta[:count], axis=0)
        if np.all(residual <= tol * theta[0]):
            return theta[:count], x[:, :count]
    mu, v = np.linalg.eigh(a)
    return mu[::-1][:count], v[:, ::-1][:, :count]


@dataclass(frozen=True)
class FrameModel:
    """Finite-element matrices of the free–free frame, in deflated form.

    Attributes
    ----------
    nodes : ndarray
        Node positions, file coordinates. [m]
    stiffness, mass : ndarray
        Global K [N/m, N, N·m] and M [kg, kg·m, kg·m²].
    rigid : ndarray
        Rigid modes R about the centre of mass (bounce, pitch).
    complement : ndarray
        Orthonormal basis Z with Rᵀ M Z = 0.
    stiffness_z, mass_z : ndarray
        Zᵀ K Z and Zᵀ M Z, the elastic block of the deflated problem.
    centre_of_mass : float
        Centre of mass, file coordinates. [m]
    """

    nodes: FloatArray
    stiffness: FloatArray
    mass: FloatArray
    rigid: FloatArray
    complement: FloatArray
    stiffness_z: FloatArray
    mass_z: FloatArray
    centre_of_mass: float

    def rows(self, x: ArrayLike, derivative: bool = False) -> FloatArray:
        """Rows evaluating a DOF-space shape (or its slope) at ``x`` (file coordinates)."""
        return shape_functions(self.nodes, x, derivative)


def frame_model(
    stations: ArrayLike,
    mass_per_length: ArrayLike,
    bending_stiffness: ArrayLike,
    mass_x: ArrayLike = (),
    mass: ArrayLike = (),
    inertia: ArrayLike = (),
    points: ArrayLike = (),
    elements: int = DEFAULT_ELEMENTS,
) -> FrameModel:
    """Build the deflated FE model of a frame (docs/model.md §6.2).

    Parameters
    ----------
    stations : array_like
        Section boundaries, strictly increasing. [m]
    mass_per_length, bending_stiffness : array_like
        One per section. [kg/m], [N·m²]
    mass_x, mass, inertia : array_like
        Lumped masses: positions [m], masses [kg], pitch inertias [kg·m²].
    points : array_like
        Positions that must be nodes: mounts, force. [m]
    elements : int
        Target number of elements.
    """
    mx = np.asarray(mass_x, dtype=float)
    nodes = mesh_nodes(stations, np.concatenate([mx, np.asarray(points, dtype=float).ravel()]), elements)
    k, m = assemble(nodes, stations, mass_per_length, bending_stiffness, mx, mass, inertia)
    r0 = rigid_modes(nodes)
    total = r0[:, 0] @ m @ r0[:, 0]
    x_c = float((r0[:, 0] @ m @ r0[:, 1]) / total)
    r = rigid_modes(nodes, x_c)
    z = complement_basis(m, r)
    kz = z.T @ k @ z
    mz = z.T @ m @ z
    return FrameModel(nodes, k, m, r, z, 0.5 * (kz + kz.T), 0.5 * (mz + mz.T), x_c)


def free_modes(model: FrameModel, count: int = 1) -> tuple[FloatArray, FloatArray]:
    """Lowest elastic modes of the free–free frame.

    Returns
    -------
    eigenvalues : ndarray, shape (count,)
        Squared circular frequencies p_c². [rad²/s²]
    shapes : ndarray, shape (2·nodes, count)
        Mode shapes in DOF space, M-normalised, free of rigid motion.
    """
    lam, a = _inverse_eigh(model.stiffness_z, model.mass_z, count)
    return lam, model.complement @ a


def normalise_shape(shape: FloatArray) -> FloatArray:
    """Scale a DOF-space shape so that max|g| = 1 over the nodes and g > 0 at the first node."""
    w = shape[0::2]
    scale = np.max(np.abs(w))
    sign = 1.0 if w[0] >= 0 else -1.0
    return shape * (sign / scale)


def mounted_modes(model: FrameModel, mount_x: ArrayLike, mount_stiffness: ArrayLike, count: int = 3) -> FloatArray:
    """Lowest natural frequencies² of the full FE frame on vertical springs.

    Parameters
    ----------
    model : FrameModel
    mount_x : array_like
        Spring positions, file coordinates. [m]
    mount_stiffness : array_like
        Total stiffness at each position (count × one mount). [N/m]
    count : int
        Number of frequencies.

    Returns
    -------
    ndarray, shape (count,)
        Squared circular frequencies. [rad²/s²]

    Raises
    ------
    numpy.linalg.LinAlgError
        When the springs leave a rigid motion unrestrained.
    """
    r, z = model.rigid, model.complement
    t = np.hstack([r, z])
    rows = model.rows(mount_x) @ t
    ks = rows.T @ (np.asarray(mount_stiffness, dtype=float)[:, None] * rows)
    nr = r.shape[1]
    ks[nr:, nr:] += model.stiffness_z
    mt = np.zeros_like(ks)
    mt[:nr, :nr] = r.T @ model.mass @ r
    mt[nr:, nr:] = model.mass_z
    lam, _ = _inverse_eigh(0.5 * (ks + ks.T), mt, count)
    return lam


def interpolate_shape(nodes: FloatArray, shape: FloatArray, x: ArrayLike) -> FloatArray:
    """Hermite interpolation of a DOF-space shape at positions ``x`` (file coordinates)."""
    return shape_functions(nodes, x) @ shape
