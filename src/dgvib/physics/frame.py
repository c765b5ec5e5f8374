"""Finite-element model of the free–free frame and its bending modes.

The frame (engine + generator + common base frame) is an Euler–Bernoulli beam
of piecewise-constant mass per length and bending stiffness, with lumped masses
and pitch inertias (docs/model.md §1, §6.1). Hermite cubic elements with a
consistent mass matrix; two degrees of freedom per node, ordered
``(w_0, θ_0, w_1, θ_1, ...)``: deflection [m] and slope [rad].

The description is taken exactly: every station is a node, so every element
lies inside one section and takes its m and E·J unchanged; lumped masses,
mounts and loads act through the shape functions at their exact positions.
Mass, centre of mass and pitch inertia are closed-form integrals of the
description (:func:`mass_properties`), independent of the mesh.

No solve factorises the assembled stiffness: with stations a few millimetres
apart, or ten thousand of them, its condition number (~(L/h)³·n) swamps the
soft mounts and even the bending frequencies (Cholesky of K is off by 3e-2 at
10,000 elements). Every solve is a flexibility solve instead
(:func:`static_deflection`): the bending moment of the nodal loads, integrated
twice element by element, which is the Hermite model's exact nodal solution,
costs O(n) and carries only the round-off of the loads. Eigenpairs come from
subspace iteration with that solve as the operator (the inverse iteration of
shift-invert about zero, Rayleigh–Ritz in the M-inner product): the free–free
modes on the mass-orthogonal complement of the rigid modes, the mounted ones
through the spring deflections (a small bordered system). K and M are kept in
symmetric band storage: the beam couples only neighbouring nodes.

References
----------
.. [1] The dgvib model notes, docs/model.md §6.1–§6.2 (paper eq. 1, 5, 8, 12).
.. [2] K.-J. Bathe, *Finite Element Procedures*, 2nd ed., 2014, §11.6 (subspace
   iteration with Rayleigh–Ritz for the lowest eigenpairs of K·u = λ·M·u).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

#: Default number of elements along the frame (stations add more). Hermite
#: elements converge as h⁴: at 96 elements the first four bending frequencies of
#: a uniform beam are within 4e-7 of the closed form (tests/test_frame.py).
DEFAULT_ELEMENTS = 96

#: Points (mounts, masses, loads) within this fraction of the frame length of a
#: station or of each other are not made nodes of their own: they are the same
#: place up to round-off, and still act at their exact positions.
COINCIDENT = 1e-9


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


def _sorted_unique(values: FloatArray) -> FloatArray:
    """np.unique of a flat float array, without the import of numpy.ma that np.unique makes (5 ms of start-up)."""
    a = np.sort(values)
    return a[np.concatenate([[True], a[1:] != a[:-1]])] if a.size else a


def generic_block(rows: int, columns: int, offset: int = 0) -> FloatArray:
    """A fixed block of columns with no special direction (Weyl sequences frac(i·√p_j) − ½ over the first
    primes p_j): the subspace iteration's start, the same digits every run, without numpy.random's import."""
    primes = _PRIMES[offset : offset + columns]
    if primes.size < columns:  # more columns than the table: irrational multipliers all the same
        primes = np.concatenate([primes, 1000.0 + np.arange(columns - primes.size) * np.pi])
    i = np.arange(1, rows + 1, dtype=float)[:, None]
    return np.asarray(np.modf(i * np.sqrt(primes)[None, :])[0] - 0.5)


_PRIMES = np.array(
    [
        2,
        3,
        5,
        7,
        11,
        13,
        17,
        19,
        23,
        29,
        31,
        37,
        41,
        43,
        47,
        53,
        59,
        61,
        67,
        71,
        73,
        79,
        83,
        89,
        97,
        101,
        103,
        107,
        109,
        113,
        127,
        131,
        137,
        139,
        149,
        151,
        157,
        163,
        167,
        173,
        179,
        181,
        191,
        193,
        197,
        199,
        211,
        223,
        227,
        229,
        233,
        239,
        241,
        251,
        257,
        263,
        269,
        271,
        277,
        281,
        283,
        293,
        307,
        311,
        313,
        317,
        331,
        337,
        347,
        349,
        353,
        359,
        367,
        373,
        379,
        383,
        389,
        397,
        401,
        409,
        419,
        421,
        431,
        433,
        439,
        443,
        449,
        457,
        461,
        463,
        467,
        479,
        487,
        491,
        499,
        503,
        509,
        521,
        523,
        541,
    ],
    dtype=float,
)


def mesh_nodes(stations: ArrayLike, points: ArrayLike = (), elements: int = DEFAULT_ELEMENTS) -> FloatArray:
    """Node positions: every station and point, with long intervals subdivided.

    Each interval between consecutive breakpoints gets ``ceil(elements · len/L)``
    equal elements, so no element is longer than L/elements. Every station is
    kept; a point within ``COINCIDENT · L`` of a kept breakpoint is not added.

    Parameters
    ----------
    stations : array_like
        Section boundaries, strictly increasing. [m]
    points : array_like
        Further positions that should be nodes (mounts, lumped masses, loads). [m]
    elements : int
        Most elements per frame length.

    Returns
    -------
    ndarray
        Sorted node positions. [m]
    """
    st = np.asarray(stations, dtype=float)
    length = st[-1] - st[0]
    tol = COINCIDENT * length
    pts = _sorted_unique(np.asarray(points, dtype=float).ravel())
    pts = pts[(pts > st[0] + tol) & (pts < st[-1] - tol)]
    i = np.searchsorted(st, pts)
    pts = pts[np.minimum(pts - st[i - 1], st[i] - pts) > tol]
    pts = pts[np.concatenate([[True], np.diff(pts) > tol])] if pts.size else pts
    breaks = _sorted_unique(np.concatenate([st, pts]))
    pieces = np.maximum(1, np.ceil(elements * np.diff(breaks) / length - 1e-9).astype(int))
    first = np.repeat(np.cumsum(pieces) - pieces, pieces)
    step = np.repeat(np.diff(breaks) / pieces, pieces)
    nodes = np.repeat(breaks[:-1], pieces) + (np.arange(pieces.sum()) - first) * step
    return np.append(nodes, breaks[-1])


@dataclass(frozen=True)
class MassProperties:
    """Mass [kg], centre of mass [m, file coordinates] and pitch inertia about it [kg·m²]."""

    mass: float
    centre: float
    inertia: float


def mass_properties(
    stations: ArrayLike,
    mass_per_length: ArrayLike,
    mass_x: ArrayLike = (),
    mass: ArrayLike = (),
    inertia: ArrayLike = (),
) -> MassProperties:
    """Exact integrals of the piecewise-constant m(x) plus the lumped masses (paper eq. 5).

    m = Σ m_s h_s + Σ m_i; x_c = (Σ m_s h_s x̄_s + Σ m_i x_i)/m;
    J = Σ m_s ∫(x − x_c)² dx + Σ (m_i (x_i − x_c)² + J_i). Each section's
    second moment is written as h(a² + ab + b²)/3 with a, b its ends from x_c,
    which has no cancellation.
    """
    st = np.asarray(stations, dtype=float)
    mu = np.asarray(mass_per_length, dtype=float)
    mx, mm, mj = (np.asarray(v, dtype=float).ravel() for v in (mass_x, mass, inertia))
    h = np.diff(st)
    sections = mu * h
    total = float(sections.sum() + mm.sum())
    centre = float((sections @ (0.5 * (st[:-1] + st[1:])) + mm @ mx) / total)
    a, b = st[:-1] - centre, st[1:] - centre
    second = mu * h * (a * a + a * b + b * b) / 3.0
    return MassProperties(total, centre, float(second.sum() + mm @ (mx - centre) ** 2 + mj.sum()))


#: λ₁L of the first free–free mode of a uniform beam (cosh λ · cos λ = 1).
UNIFORM_FREE_ROOT = 4.730040745


def uniform_free_bending_hz(length: float, bending_stiffness: float, mass_per_length: float) -> float:
    """First free–free bending frequency of a uniform beam, λ₁²/(2πL²)·√(E·J/μ) [Hz]: a frequency scale of a
    frame from its length [m], mean E·J [N·m²] and mass per length [kg/m]; inf or 0, not an exception, where
    the values are beyond floating point."""
    with np.errstate(all="ignore"):
        ratio = np.float64(bending_stiffness) / np.float64(mass_per_length)
        return float(UNIFORM_FREE_ROOT**2 / (2.0 * np.pi * length**2) * np.sqrt(ratio))


def uniform_free_shapes(nodes: ArrayLike, x0: float, x1: float, count: int) -> FloatArray:
    """The first ``count`` free–free bending shapes of a uniform beam from x0 to x1 [m] on ``nodes``, in DOF
    space (w and its slope at each node): w = cosh + cos − σ(sinh + sin) of λ_n(x − x0)/L, λ_n ≈ (n + ½)π,
    each scaled to max|w| = 1. Guesses at a frame's modes: they only speed the solve."""
    length = float(x1) - float(x0)
    s = (np.asarray(nodes, dtype=float) - float(x0)) / length
    out = np.empty((2 * s.size, count))
    for k in range(count):
        lam = (k + 1.5) * np.pi
        sigma = (np.cosh(lam) - np.cos(lam)) / (np.sinh(lam) - np.sin(lam))
        a = lam * s
        w = np.cosh(a) + np.cos(a) - sigma * (np.sinh(a) + np.sin(a))
        dw = lam / length * (np.sinh(a) - np.sin(a) - sigma * (np.cosh(a) + np.cos(a)))
        scale = max(float(np.max(np.abs(w))), 1e-300)
        out[0::2, k], out[1::2, k] = w / scale, dw / scale
    return out


def section_of_elements(nodes: FloatArray, stations: ArrayLike) -> NDArray[np.int64]:
    """Index of the section each element lies in (every station is a node)."""
    st = np.asarray(stations, dtype=float)
    mid = 0.5 * (nodes[:-1] + nodes[1:])
    return np.clip(np.searchsorted(st, mid) - 1, 0, st.size - 2).astype(np.int64)


def _shape_values(nodes: FloatArray, x: ArrayLike, derivative: bool) -> tuple[NDArray[np.int64], FloatArray]:
    """Element of each x and its four Hermite shape-function values (or slopes) there."""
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
    return e, n


def interpolate(nodes: FloatArray, shapes: ArrayLike, x: ArrayLike, derivative: bool = False) -> FloatArray:
    """DOF-space shapes (or their slopes) at positions ``x`` by Hermite interpolation.

    Parameters
    ----------
    shapes : array_like, shape (2·nodes,) or (2·nodes, k)

    Returns
    -------
    ndarray, shape (len(x),) or (len(x), k)
    """
    v = np.asarray(shapes)
    e, n = _shape_values(nodes, x, derivative)
    dofs = 2 * e[:, None] + np.arange(4)[None, :]
    if v.ndim == 1:
        return np.asarray(np.einsum("pj,pj->p", n, v[dofs]))
    return np.asarray(np.einsum("pj,pjk->pk", n, v[dofs]))


def shape_rows(nodes: FloatArray, x: ArrayLike, derivative: bool = False) -> FloatArray:
    """Rows that evaluate a DOF-space shape (or its slope) at ``x``; shape (len(x), 2·nodes).

    Dense: for a few points (mounts, loads); :func:`interpolate` evaluates many.
    """
    e, n = _shape_values(nodes, x, derivative)
    rows = np.zeros((e.size, 2 * nodes.size))
    np.put_along_axis(rows, 2 * e[:, None] + np.arange(4)[None, :], n, axis=1)
    return rows


def interpolate_shape(nodes: FloatArray, shape: FloatArray, x: ArrayLike) -> FloatArray:
    """Hermite interpolation of a DOF-space shape at positions ``x`` (file coordinates)."""
    return interpolate(nodes, shape, x)


def static_deflection(nodes: FloatArray, bending_stiffness: FloatArray, load: ArrayLike) -> FloatArray:
    """Deflection under nodal loads of the beam simply supported at its two ends.

    The Hermite model's exact nodal solution (its elements are exact for end
    loads), found without forming K: the bending moment M = E·J·w'' of the
    loads and the end reactions, linear in each element, integrated twice.
    A point force F at x_i adds F·(x − x_i) to M beyond x_i; a couple T on a
    slope DOF subtracts T (virtual work T·δw').

    Parameters
    ----------
    nodes : ndarray, shape (n,)
        Node positions. [m]
    bending_stiffness : ndarray, shape (n − 1,)
        E·J of each element. [N·m²]
    load : array_like, shape (2n,) or (2n, k)
        Force on each deflection DOF [N], couple on each slope DOF [N·m].

    Returns
    -------
    ndarray, same shape as ``load``
        (w, θ) with w = 0 at both ends. [m, rad]
    """
    return _deflection(beam_geometry(nodes, bending_stiffness), load)


@dataclass(frozen=True)
class BeamGeometry:
    """What :func:`static_deflection` needs of a mesh, column vectors over the elements (n − 1, 1):
    lengths h [m], h² [m²], left and right ends from the first node [m], E·J [N·m²]; over the nodes
    (n, 1), positions from the first node [m]; and the span [m]."""

    h: FloatArray
    h2: FloatArray
    x_left: FloatArray
    x_right: FloatArray
    bending_stiffness: FloatArray
    x_nodes: FloatArray
    span: float


def beam_geometry(nodes: FloatArray, bending_stiffness: FloatArray) -> BeamGeometry:
    """The mesh constants of :func:`static_deflection`, formed once per model instead of once per solve."""
    nodes = np.asarray(nodes, dtype=float)
    h = np.diff(nodes)[:, None]
    return BeamGeometry(
        h=h,
        h2=h * h,
        x_left=(nodes[:-1] - nodes[0])[:, None],
        x_right=(nodes[1:] - nodes[0])[:, None],
        bending_stiffness=np.asarray(bending_stiffness, dtype=float)[:, None],
        x_nodes=(nodes - nodes[0])[:, None],
        span=float(nodes[-1] - nodes[0]),
    )


def _deflection(geo: BeamGeometry, load: ArrayLike) -> FloatArray:
    """:func:`static_deflection` on a mesh's constants: the same operations in the same order (the same
    digits), with no array formed twice; its cost is numpy's per-call overhead, so every call counts."""
    g = np.asarray(load, dtype=float)
    flat = g.ndim == 1
    g = g.reshape(g.shape[0], -1)
    force, couple = g[0::2], g[1::2]
    h = geo.h
    cols = g.shape[1]
    shear = np.cumsum(force[:-1], axis=0)
    moment = shear * h
    # Moment at the right end of each element, then at its left end (no reactions yet).
    m_right = np.cumsum(moment, axis=0)
    m_right -= np.cumsum(couple[:-1], axis=0)
    m_left = m_right - moment
    # The reaction at the first end makes the moment beyond the last end vanish.
    reaction = -(m_right[-1] - couple[-1]) / geo.span
    k_left = (m_left + reaction * geo.x_left) / geo.bending_stiffness
    k_right = (m_right + reaction * geo.x_right) / geo.bending_stiffness
    theta = np.empty((h.shape[0] + 1, cols))
    theta[0] = 0.0
    np.cumsum(h * (k_left + k_right) / 2.0, axis=0, out=theta[1:])
    w = np.empty_like(theta)
    w[0] = 0.0
    np.cumsum(theta[:-1] * h + geo.h2 * (2 * k_left + k_right) / 6.0, axis=0, out=w[1:])
    # The slope at the first end that brings the last end back to w = 0.
    tilt = -w[-1] / geo.span
    out = np.empty_like(g)
    out[0::2] = w + tilt * geo.x_nodes
    out[1::2] = theta + tilt
    return out[:, 0] if flat else out


#: Half-bandwidth of K and M: a node's two DOFs couple only to the next node's.
BAND = 3


def _banded(nodes: FloatArray, element: FloatArray) -> FloatArray:
    """Upper band storage, ``band[BAND + i − j, j] = A[i, j]`` for i ≤ j, of element matrices (n − 1, 4, 4)."""
    band = np.zeros((BAND + 1, 2 * nodes.size))
    elements = nodes.size - 1
    for a in range(4):
        for b in range(a, 4):
            # One entry per element, every second column: a strided slice adds as np.add.at would.
            band[BAND - (b - a), b : b + 2 * elements : 2] += element[:, a, b]
    return band


def _add_point(band: FloatArray, nodes: FloatArray, x: ArrayLike, weight: ArrayLike, derivative: bool) -> None:
    """Add Σ weight·n(x)ᵀn(x) (n the shape-function row at x, or its slope) to a band matrix."""
    e, n = _shape_values(nodes, x, derivative)
    w = np.asarray(weight, dtype=float)
    for a in range(4):
        for b in range(a, 4):
            np.add.at(band[BAND - (b - a)], 2 * e + b, w * n[:, a] * n[:, b])


def band_product(band: FloatArray, v: ArrayLike) -> FloatArray:
    """A·v for a symmetric A in upper band storage (``band[w + i − j, j] = A[i, j]``, w = rows − 1, the
    half-bandwidth); v of shape (n,) or (n, k)."""
    x = np.asarray(v)
    d = band if x.ndim == 1 else band[:, :, None]
    width = band.shape[0] - 1
    y = d[width] * x
    for k in range(1, width + 1):
        upper = d[width - k, k:]
        y[:-k] += upper * x[k:]
        y[k:] += upper * x[:-k]
    return np.asarray(y)


def band_dense(band: FloatArray) -> FloatArray:
    """The full symmetric matrix of upper band storage."""
    width = band.shape[0] - 1
    a = np.diag(band[width])
    for k in range(1, width + 1):
        off = np.diag(band[width - k, k:], k)
        a += off + off.T
    return np.asarray(a)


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


@dataclass(frozen=True)
class FrameModel:
    """Finite-element model of the free–free frame.

    Attributes
    ----------
    nodes : ndarray
        Node positions, file coordinates. [m]
    bending_stiffness : ndarray
        E·J of each element, from its section. [N·m²]
    stiffness, mass : ndarray, shape (BAND + 1, 2·nodes)
        Global K [N/m, N, N·m] and M [kg, kg·m, kg·m²] in upper band storage
        (:func:`band_product`); K is for checks only (see the module notes).
    properties : MassProperties
        Exact mass, centre of mass and pitch inertia.
    rigid : ndarray
        Rigid modes R about the centre of mass (bounce, pitch).
    """

    nodes: FloatArray
    bending_stiffness: FloatArray
    stiffness: FloatArray
    mass: FloatArray
    properties: MassProperties
    rigid: FloatArray

    @property
    def centre_of_mass(self) -> float:
        """Centre of mass, file coordinates. [m]"""
        return self.properties.centre

    @property
    def size(self) -> int:
        """Degrees of freedom, two per node."""
        return 2 * int(self.nodes.size)

    @property
    def scale(self) -> float:
        """The eigen-solver's mass scale: the frame's total mass. [kg]"""
        return float(self.properties.mass)

    @cached_property
    def rigid_mass(self) -> FloatArray:
        """Rᵀ M R, 2 × 2 (diagonal up to round-off: R is about the centre of mass)."""
        return np.asarray(self.rigid.T @ self.mass_times(self.rigid))

    def mass_times(self, v: ArrayLike) -> FloatArray:
        """M·v, v of shape (dofs,) or (dofs, k)."""
        return band_product(self.mass, v)

    def rows(self, x: ArrayLike, derivative: bool = False) -> FloatArray:
        """Rows evaluating a DOF-space shape (or its slope) at ``x`` (file coordinates)."""
        return shape_rows(self.nodes, x, derivative)

    def interpolate(self, shapes: ArrayLike, x: ArrayLike, derivative: bool = False) -> FloatArray:
        """DOF-space shapes (or slopes) at ``x`` (file coordinates)."""
        return interpolate(self.nodes, shapes, x, derivative)

    @cached_property
    def geometry(self) -> BeamGeometry:
        """The mesh constants of :meth:`deflection`, formed once."""
        return beam_geometry(self.nodes, self.bending_stiffness)

    def deflection(self, load: ArrayLike) -> FloatArray:
        """Static deflection under nodal loads, simply supported at the frame's ends (:func:`static_deflection`)."""
        return _deflection(self.geometry, load)

    def without_rigid(self, shapes: FloatArray) -> FloatArray:
        """Shapes minus their rigid part: M-orthogonal to R (paper eq. 12: m1 = m2 = 0)."""
        return shapes - self.rigid @ np.linalg.solve(self.rigid_mass, self.rigid.T @ self.mass_times(shapes))

    def dense(self) -> tuple[FloatArray, FloatArray]:
        """K and M as dense arrays, for small models and independent checks."""
        return band_dense(self.stiffness), band_dense(self.mass)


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
    """Build the FE model of a frame (docs/model.md §6.2).

    Parameters
    ----------
    stations : array_like
        Section boundaries, strictly increasing. [m]
    mass_per_length, bending_stiffness : array_like
        One per section. [kg/m], [N·m²]
    mass_x, mass, inertia : array_like
        Lumped masses: positions [m], masses [kg], pitch inertias about their own centres [kg·m²].
    points : array_like
        Positions that should be nodes: mounts, loads. [m]
    elements : int
        Most elements per frame length.
    """
    mx = np.asarray(mass_x, dtype=float).ravel()
    nodes = mesh_nodes(stations, np.concatenate([mx, np.asarray(points, dtype=float).ravel()]), elements)
    return frame_model_on(nodes, stations, mass_per_length, bending_stiffness, mx, mass, inertia)


def frame_model_on(
    nodes: ArrayLike,
    stations: ArrayLike,
    mass_per_length: ArrayLike,
    bending_stiffness: ArrayLike,
    mass_x: ArrayLike = (),
    mass: ArrayLike = (),
    inertia: ArrayLike = (),
) -> FrameModel:
    """:func:`frame_model` on given nodes (another model's, every station among them): the same mesh for
    the frame's bending in another plane, or its line mass alone."""
    nodes = np.asarray(nodes, dtype=float).ravel()
    mx = np.asarray(mass_x, dtype=float).ravel()
    section = section_of_elements(nodes, stations)
    mu = np.asarray(mass_per_length, dtype=float)[section]
    ej = np.asarray(bending_stiffness, dtype=float)[section]
    h = np.diff(nodes)
    k = _banded(nodes, element_stiffness(ej, h))
    m = _banded(nodes, element_mass(mu, h))
    if mx.size:
        _add_point(m, nodes, mx, np.asarray(mass, dtype=float).ravel(), derivative=False)
        _add_point(m, nodes, mx, np.asarray(inertia, dtype=float).ravel(), derivative=True)
    props = mass_properties(stations, mass_per_length, mx, mass, inertia)
    return FrameModel(nodes, ej, k, m, props, rigid_modes(nodes, props.centre))


#: Smallest diagonal of the Cholesky factor of the column-scaled Gram matrix, relative to its largest, for
#: which Cholesky QR is trusted (the columns well apart); below it Gram–Schmidt takes over.
CHOLESKY_QR_FLOOR = 1e-4


#: Largest ‖G − I‖_F of the column-scaled Gram matrix for which one Cholesky QR pass is enough.
ONE_PASS_GRAM = 0.5


def _m_orthonormal(
    y: FloatArray, mass_times: Callable[[FloatArray], FloatArray], my: FloatArray | None = None
) -> tuple[FloatArray, FloatArray]:
    """An M-orthonormal basis Q of span(Y) and M·Q (``my``: M·Y when the caller has it).

    Cholesky QR twice (two small factorisations, no product with M but the first) when the
    columns, each scaled to unit M-norm, are well apart (:data:`CHOLESKY_QR_FLOOR`), as
    subspace iteration's Ritz vectors are, once when they are nearly M-orthonormal already
    (:data:`ONE_PASS_GRAM`); else Gram–Schmidt twice (:func:`_gram_schmidt`).
    """
    my = np.asarray(mass_times(y)) if my is None else my
    size = np.sqrt(np.maximum(np.einsum("ij,ij->j", y, my), 0.0))
    if np.all(size > 0.0) and np.all(np.isfinite(size)):
        q, mq = y / size, my / size
        gram = q.T @ mq
        # Columns nearly M-orthonormal already (‖G − I‖_F <= ½, so cond(G) <= 3): one pass leaves them
        # orthonormal to round-off, as the second would (its loss of orthogonality is ~eps·cond(G)).
        passes = 1 if np.linalg.norm(gram - np.eye(gram.shape[0])) <= ONE_PASS_GRAM else 2
        for step in range(passes):
            if step:
                gram = q.T @ mq
            try:
                factor = np.linalg.cholesky(0.5 * (gram + gram.T))
            except np.linalg.LinAlgError:
                break
            diagonal = np.abs(np.diagonal(factor))
            if not diagonal.min() > CHOLESKY_QR_FLOOR * diagonal.max():
                break
            inverse = np.linalg.inv(factor).T  # small: cheaper than two solves with the long columns
            q, mq = q @ inverse, mq @ inverse
        else:
            return q, mq
    return _gram_schmidt(y, mass_times)


def _gram_schmidt(y: FloatArray, mass_times: Callable[[FloatArray], FloatArray]) -> tuple[FloatArray, FloatArray]:
    """An M-orthonormal basis Q of span(Y) and M·Q, by Gram–Schmidt twice (CGS2).

    Stable where the Gram matrix YᵀMY is not: after a step of inverse iteration
    every column is dominated by the lowest modes (by 1e7 on very soft mounts),
    and forming YᵀMY squares that. A column that is dependent to round-off is dropped.
    """
    my = np.asarray(mass_times(y)).T.copy()
    size = np.sqrt(np.einsum("ji,ij->j", my, y))
    # Rows, not columns: each basis vector contiguous, so the projections stream through memory.
    q = np.empty((y.shape[1], y.shape[0]))
    mq = np.empty_like(q)
    k = 0
    for j in range(y.shape[1]):
        v = np.ascontiguousarray(y[:, j])
        mv = my[j]
        for _ in range(2):
            c = mq[:k] @ v
            v = v - c @ q[:k]
            mv = mv - c @ mq[:k]  # M·v carried along: one block product instead of one per column
        norm2 = float(v @ mv)
        if not norm2 > (1e-3 * size[j]) ** 2:
            # Much of the column was projected away: M·v carried along has lost its digits, form it again.
            mv = mass_times(v)
            norm2 = float(v @ mv)
        norm = float(np.sqrt(max(norm2, 0.0)))
        if norm > 1e-13 * size[j]:
            q[k], mq[k] = v / norm, mv / norm
            k += 1
    return q[:k].T, mq[:k].T


class Eigenproblem(Protocol):
    """What :func:`lowest_modes` needs of a model: its size, a mass scale [kg] and the product M·v."""

    @property
    def size(self) -> int: ...

    @property
    def scale(self) -> float: ...

    def mass_times(self, v: ArrayLike) -> FloatArray: ...


def lowest_modes(
    model: Eigenproblem,
    solve: Callable[[FloatArray], FloatArray],
    count: int,
    tol: float = 1e-10,
    start: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    """The ``count`` lowest eigenpairs of K·u = λ·M·u, given the solve u = K⁻¹·f.

    Subspace iteration with Rayleigh–Ritz for A = K⁻¹M, self-adjoint in the
    M-inner product, on a block of count + max(4, count/2) vectors: M-orthonormalise the
    block Q, form Z = A·Q and H = QᵀM·Z, take the Ritz pairs (μ = 1/λ, x = Q·c),
    and continue with A·x = Z·c (``start``: columns to begin the block with, good guesses at the
    wanted modes; random columns fill it). No product with K is formed. It stops when every
    wanted pair has ‖A·x − μ·x‖_M <= ``tol``·μ (or the round-off floor
    16·eps·μ_1, where μ_1/μ is huge: a bending mode on very soft mounts); each
    eigenvalue is the Rayleigh quotient of its vector, exact to ~(that bound)².
    Eigenvectors M-normalised, eigenvalues ascending.

    Raises
    ------
    numpy.linalg.LinAlgError
        When the description is beyond floating point or the iteration stalls.
    """
    n = model.size
    block = min(n, count + max(4, count // 2))
    scale = model.scale
    with np.errstate(all="ignore"):
        held = np.isfinite(scale) and scale > 0 and np.all(np.isfinite(model.mass_times(np.ones(n)) / scale))
    if not held:
        raise np.linalg.LinAlgError("the frame's mass is beyond floating point")

    def mass_times(v: FloatArray) -> FloatArray:
        return model.mass_times(v) / scale  # M per unit total mass keeps every norm finite

    # A fixed start block: the same frame gives the same digits every run.
    y = generic_block(n, block)
    refills = block
    if start is not None:  # good guesses (a reduced model's Ritz vectors) first: fewer steps, the same answer
        guess = np.asarray(start, dtype=float)[:, : block - 1]
        y[:, : guess.shape[1]] = guess / np.maximum(np.abs(guess).max(axis=0), 1e-300)
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        try:
            my = None
            for _ in range(SUBSPACE_STEPS):
                q, mq = _m_orthonormal(y, mass_times, my)
                if q.shape[1] < block:  # directions lost to round-off: refill them
                    fill = generic_block(n, block - q.shape[1], refills)
                    refills += fill.shape[1]
                    q, mq = _m_orthonormal(np.hstack([q, fill]), mass_times)
                z = solve(mq)
                h = mq.T @ z
                mu, c = np.linalg.eigh(0.5 * (h + h.T))
                mu, c = mu[::-1], c[:, ::-1]
                x, y = q @ c, z @ c
                # One product with M a step: M·y serves the quotients, the residuals (M·x = M·Q·c is
                # known) and the next step's orthonormalisation.
                my = mass_times(y)
                # Rayleigh quotients: eigh(H) gives the small μ only to eps·μ_1 absolute,
                # the quotient of each Ritz vector to eps·μ relative (its error is quadratic).
                mu = np.einsum("ij,ij->j", x[:, :count], my[:, :count])
                r = y[:, :count] - x[:, :count] * mu
                mr = my[:, :count] - (mq @ c[:, :count]) * mu
                residual = np.sqrt(np.abs(np.einsum("ij,ij->j", r, mr))) / mu
                # Round-off in x (eps) comes back from A amplified by μ_1/μ: that is the floor.
                if np.all(residual <= np.maximum(tol, 16 * np.finfo(float).eps * mu[0] / mu)):
                    return 1.0 / (mu * scale), x[:, :count] / np.sqrt(scale)
            # A cluster of eigenvalues at the edge of the block (a frame so soft that its
            # mounts act as a foundation) stalls subspace iteration: Lanczos does not stall.
            return _lanczos(model, solve, count, mass_times, scale)
        except FloatingPointError:
            raise np.linalg.LinAlgError("the eigen-solution is beyond floating point") from None


#: Steps of subspace iteration before the Lanczos fallback; ordinary frames need 5–30.
SUBSPACE_STEPS = 120


def _lanczos(
    model: Eigenproblem,
    solve: Callable[[FloatArray], FloatArray],
    count: int,
    mass_times: Callable[[FloatArray], FloatArray],
    scale: float,
) -> tuple[FloatArray, FloatArray]:
    """ARPACK's shift-invert Lanczos about 0 on the same solve (scipy, imported only here: it is slow to import)."""
    from scipy.sparse.linalg import ArpackError, LinearOperator, eigsh

    n = model.size
    mass = LinearOperator((n, n), matvec=mass_times, dtype=float)  # type: ignore[call-arg]
    op = LinearOperator((n, n), matvec=lambda v: solve(v.reshape(n, 1))[:, 0], dtype=float)  # type: ignore[call-arg]
    try:
        lam, vec = eigsh(op, k=count, M=mass, sigma=0.0, OPinv=op, v0=np.ones(n), tol=0.0)
    except ArpackError as err:
        raise np.linalg.LinAlgError(f"the eigen-solution did not converge ({err})") from None
    order = np.argsort(lam)
    vec = vec[:, order]
    vec /= np.sqrt(np.einsum("ij,ij->j", vec, mass_times(vec)))
    return lam[order] / scale, vec / np.sqrt(scale)


def free_modes(
    model: FrameModel, count: int = 1, start: FloatArray | None = None, tol: float = 1e-10
) -> tuple[FloatArray, FloatArray]:
    """Lowest elastic modes of the free–free frame.

    The operator is the flexibility on the M-orthogonal complement of the rigid
    modes: the inertia load is made self-equilibrated, then the rigid part of
    the deflection is removed. The rigid modes are its null space. ``start``:
    guesses at the shapes, which only speed the solve; ``tol``: the residual the
    iteration stops at (:func:`lowest_modes`).

    Returns
    -------
    eigenvalues : ndarray, shape (count,)
        Squared circular frequencies p_c². [rad²/s²]
    shapes : ndarray, shape (2·nodes, count)
        Mode shapes in DOF space, M-normalised, free of rigid motion.
    """
    r, mr = model.rigid, model.rigid_mass
    mass_r = model.mass_times(r)
    # Both projections through M·R, formed once: (M·R)ᵀ·u is Rᵀ·M·u without a product with M a step.
    inverse = np.linalg.inv(mr)
    balance, rigid_part = mass_r @ inverse, r @ inverse

    def solve(load: FloatArray) -> FloatArray:
        balanced = load - balance @ (r.T @ load)
        u = model.deflection(balanced)
        return u - rigid_part @ (mass_r.T @ u)

    lam, shapes = lowest_modes(model, solve, count, tol=tol, start=start)
    return lam, model.without_rigid(shapes)


def normalise_shape(shape: FloatArray) -> FloatArray:
    """Scale a DOF-space shape so that max|g| = 1 over the nodes and g > 0 at the first node."""
    w = shape[0::2]
    scale = np.max(np.abs(w))
    sign = 1.0 if w[0] >= 0 else -1.0
    return shape * (sign / scale)


def mounted_solve(
    model: FrameModel, mount_x: ArrayLike, mount_stiffness: ArrayLike
) -> Callable[[FloatArray], FloatArray]:
    """The solve u = (K + Nᵀ·C·N)⁻¹·f of the frame on vertical springs, through the spring deflections.

    With ν = N·u the spring deflections, K·u = f − Nᵀ·C·ν must be
    self-equilibrated, so u = G·(f − Nᵀ·C·ν) + R·a with G the simply supported
    flexibility (:meth:`FrameModel.deflection`), and ν, a solve the bordered system
    (I + N·G·Nᵀ·C)·ν − N·R·a = N·G·f and (N·R)ᵀ·C·ν = Rᵀ·f, of one row per spring:
    frame and spring flexibilities add, nothing is subtracted.

    Raises
    ------
    numpy.linalg.LinAlgError
        When the springs leave a rigid motion unrestrained.
    """
    rows = model.rows(mount_x)
    c = np.asarray(mount_stiffness, dtype=float)
    scale = float(np.max(c))
    flex = model.deflection(rows.T)  # G·Nᵀ, one column per spring
    nr = np.asarray(rows @ model.rigid)
    n = c.size
    border = np.zeros((n + 2, n + 2))
    border[:n, :n] = np.eye(n) + np.asarray(rows @ flex) * c[None, :]
    border[:n, n:] = -nr
    border[n:, :n] = nr.T * (c / scale)[None, :]
    # The springs restrain bounce and pitch when N·R has rank 2 (two positions or more);
    # a very soft frame makes the bordered matrix ill-scaled, not singular.
    lever = np.linalg.svd(nr * np.sqrt(c / scale)[:, None], compute_uv=False)
    if not (lever.size == 2 and lever[-1] > 1e-9 * lever[0]):
        raise np.linalg.LinAlgError("the springs leave a rigid motion unrestrained")
    inverse = np.linalg.inv(border)

    def solve(load: FloatArray) -> FloatArray:
        u = model.deflection(load)
        nu_a = inverse @ np.vstack([rows @ u, (model.rigid.T @ load) / scale])
        return np.asarray(u - flex @ (c[:, None] * nu_a[:n]) + model.rigid @ nu_a[n:])

    return solve


#: Uniform free–free shapes among the start of :func:`mounted_modes`.
MOUNTED_START_SHAPES = 6


def mounted_modes(
    model: FrameModel,
    mount_x: ArrayLike,
    mount_stiffness: ArrayLike,
    count: int = 3,
    tol: float = 1e-10,
) -> FloatArray:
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
    tol : float
        Residual the iteration stops at (:func:`lowest_modes`); each frequency² is good to about its square.

    Returns
    -------
    ndarray, shape (count,)
        Squared circular frequencies. [rad²/s²]

    Raises
    ------
    numpy.linalg.LinAlgError
        When the springs leave a rigid motion unrestrained.
    """
    # The set rigid on its springs (bounce, pitch) and a uniform free frame's first bending shapes begin the
    # block: the lowest mounted modes are close to them, and a start only speeds the solve (beyond the sixth
    # the closed form loses its digits to cosh − sinh, and the block's generic columns do as well).
    bending = uniform_free_shapes(model.nodes, model.nodes[0], model.nodes[-1], min(count, MOUNTED_START_SHAPES))
    start = np.hstack([model.rigid, bending])
    lam, _ = lowest_modes(model, mounted_solve(model, mount_x, mount_stiffness), count, tol=tol, start=start)
    return lam
