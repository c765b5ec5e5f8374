"""Finite-element model of the free–free frame in torsion, and its twist modes θ_k(x).

The frame twists about its own axis: piecewise-constant torsional stiffness G·J_t and
roll inertia per length ρ·I_p (``[frame] roll_inertia_per_length``), with the lumped
masses' roll inertias about the frame's axis at their exact positions (docs/model.md §9,
"The elastic frame in 3-D"). Quadratic (three-node) Lagrange elements with a consistent
mass matrix, one degree of freedom per node, the twist angle θ [rad]; element ends at every
station, so each element takes its section's values unchanged, as in :mod:`dgvib.physics.frame`.
Quadratic elements converge as h⁴ in the eigenvalues: at the default mesh the first twist
frequency of a uniform bar is within 1e-9 of the closed form and the fourth within 3e-7
(tests/test_torsion.py).

As in :mod:`dgvib.physics.frame`, no solve factorises the assembled stiffness: the flexibility
(:meth:`TorsionModel.flexibility`) condenses each element's mid-node, which is exact (the
condensed quadratic element is the linear one, G·J_t/h·[[1, −1], [−1, 1]], and half of the
mid-node's load goes to each end), and integrates the torque along the frame from its first
end, held. Every operation is O(elements); eigenpairs come from the same subspace iteration
(:func:`dgvib.physics.frame.lowest_modes`).

The free–free bar has one rigid mode, the roll of the whole frame (θ constant); the elastic
modes are taken M-orthogonal to it, so the first has one node, like g_1's two.

References
----------
.. [1] K.-J. Bathe, *Finite Element Procedures*, 2nd ed., 2014, §5.3 (one-dimensional
   Lagrange elements: the quadratic bar element's stiffness and consistent mass).
.. [2] S. P. Timoshenko, D. H. Young, W. Weaver, *Vibration Problems in Engineering*,
   4th ed., 1974, §5.5 (torsional vibration of a free bar: f_n = n·c/(2L), c = √(G·J_t/ρI_p)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dgvib.physics.frame import (
    DEFAULT_ELEMENTS,
    band_dense,
    band_product,
    lowest_modes,
    mesh_nodes,
    section_of_elements,
)

FloatArray = NDArray[np.float64]

#: Quadratic bar element on [0, h], nodes (0, h/2, h): K·h/(G·J_t) and M·30/(ρI_p·h).
_K_UNIT = np.array([[7.0, -8.0, 1.0], [-8.0, 16.0, -8.0], [1.0, -8.0, 7.0]]) / 3.0
_M_UNIT = np.array([[4.0, 2.0, -1.0], [2.0, 16.0, 2.0], [-1.0, 2.0, 4.0]]) / 30.0


#: Half-bandwidth of K and M: an element couples its end, mid and end twists.
BAND = 2


@dataclass(frozen=True)
class TorsionModel:
    """The frame in torsion over 2·elements + 1 nodal twists [rad] (ends and mid-points, in order).

    ends [m] (file coordinates); torsional_stiffness G·J_t [N·m²] of each element; stiffness and mass
    K [N·m/rad] and M [kg·m²] in upper band storage (:func:`dgvib.physics.frame.band_product`), M with
    the lumped roll inertias about the frame's axis at their exact positions.
    """

    ends: FloatArray
    torsional_stiffness: FloatArray
    stiffness: FloatArray
    mass: FloatArray

    @property
    def size(self) -> int:
        """Degrees of freedom: the twist at every element end and mid-point."""
        return 2 * (int(self.ends.size) - 1) + 1

    @property
    def scale(self) -> float:
        """The eigen-solver's scale: the frame's total roll inertia about its axis. [kg·m²]"""
        return float(np.sum(self.mass_times(np.ones(self.size))))

    def rows(self, x: ArrayLike) -> FloatArray:
        """Rows evaluating a nodal shape at ``x`` (file coordinates): the quadratic shape functions. (len(x), dofs)"""
        return _rows(self.ends, x)

    def interpolate(self, shapes: ArrayLike, x: ArrayLike) -> FloatArray:
        """Nodal shapes (dofs,) or (dofs, k) at ``x``."""
        return np.asarray(self.rows(x) @ np.asarray(shapes, dtype=float))

    def mass_times(self, v: ArrayLike) -> FloatArray:
        """M·v, v of shape (dofs,) or (dofs, k)."""
        return band_product(self.mass, v)

    def stiffness_times(self, v: ArrayLike) -> FloatArray:
        """K·v (for checks: no solve uses K)."""
        return band_product(self.stiffness, v)

    def dense(self) -> tuple[FloatArray, FloatArray]:
        """K and M as dense arrays, for small models and independent checks."""
        return band_dense(self.stiffness), band_dense(self.mass)

    def flexibility(self, load: ArrayLike) -> FloatArray:
        """The twist under nodal torques with the first end held (θ = 0 there): K·θ = load there, exact.

        ``load`` (dofs,) or (dofs, k) [N·m]; returns the same shape [rad].
        """
        f = np.asarray(load, dtype=float)
        flat = f.ndim == 1
        f = f.reshape(f.shape[0], -1)
        h = np.diff(self.ends)[:, None]
        gj = self.torsional_stiffness[:, None]
        mid = f[1::2]
        ends = f[0::2].copy()
        ends[:-1] += 0.5 * mid
        ends[1:] += 0.5 * mid
        # The torque each element carries is the sum of the loads beyond it.
        carried = np.cumsum(ends[::-1], axis=0)[::-1][1:]
        theta_ends = np.vstack([np.zeros((1, f.shape[1])), np.cumsum(carried * h / gj, axis=0)])
        out = np.empty_like(f)
        out[0::2] = theta_ends
        out[1::2] = 0.5 * (theta_ends[:-1] + theta_ends[1:]) + 3.0 * h * mid / (16.0 * gj)
        return out[:, 0] if flat else out


def _band(elements: int, factor: FloatArray, unit: FloatArray) -> FloatArray:
    """Upper band storage of Σ_e factor_e·unit over the elements' (end, mid, end) twists."""
    band = np.zeros((BAND + 1, 2 * elements + 1))
    for a in range(3):
        for b in range(a, 3):
            # One entry per element, every second column: a strided slice adds as np.add.at would.
            band[BAND - (b - a), b : b + 2 * elements : 2] += factor * unit[a, b]
    return band


def _rows(ends: FloatArray, x: ArrayLike) -> FloatArray:
    """The quadratic Lagrange shape functions of the elements between ``ends``, at ``x``. (len(x), 2·elements + 1)"""
    xx = np.asarray(x, dtype=float).ravel()
    e = np.clip(np.searchsorted(ends, xx, side="right") - 1, 0, ends.size - 2)
    s = (xx - ends[e]) / (ends[e + 1] - ends[e])  # 0 … 1 along the element
    out = np.zeros((xx.size, 2 * (ends.size - 1) + 1))
    for k, n in enumerate(((1 - s) * (1 - 2 * s), 4 * s * (1 - s), s * (2 * s - 1))):
        out[np.arange(xx.size), 2 * e + k] = n
    return out


def torsion_model(
    stations: ArrayLike,
    roll_inertia_per_length: ArrayLike,
    torsional_stiffness: ArrayLike,
    mass_x: ArrayLike = (),
    roll_inertia: ArrayLike = (),
    points: ArrayLike = (),
    elements: int = DEFAULT_ELEMENTS,
    ends: ArrayLike | None = None,
) -> TorsionModel:
    """Build the torsion FE model of a frame.

    Parameters
    ----------
    stations : array_like
        Section boundaries, strictly increasing. [m]
    roll_inertia_per_length, torsional_stiffness : array_like
        ρ·I_p [kg·m²/m] and G·J_t [N·m²], one per section (a single ρ·I_p for every section).
    mass_x, roll_inertia : array_like
        Lumped masses: positions [m] and roll inertias about the frame's axis [kg·m²] (their own
        plus m·r², r their distance from the axis).
    points : array_like
        Positions that should be element ends: mounts, loads. [m]
    elements : int
        Most elements per frame length (as the bending model's mesh).
    ends : array_like, optional
        The element ends themselves (a bending model's nodes), instead of meshing.
    """
    mx = np.asarray(mass_x, dtype=float).ravel()
    if ends is None:
        at = mesh_nodes(stations, np.concatenate([mx, np.asarray(points, dtype=float).ravel()]), elements)
    else:
        at = np.asarray(ends, dtype=float).ravel()
    section = section_of_elements(at, stations)
    sections = np.asarray(stations, dtype=float).size - 1
    rho = np.broadcast_to(np.asarray(roll_inertia_per_length, dtype=float).ravel(), (sections,))[section]
    gj = np.broadcast_to(np.asarray(torsional_stiffness, dtype=float).ravel(), (sections,))[section]
    h = np.diff(at)
    stiffness = _band(h.size, gj / h, _K_UNIT)
    mass = _band(h.size, rho * h, _M_UNIT)
    roll = np.asarray(roll_inertia, dtype=float).ravel()
    if mx.size and roll.size:
        e = np.clip(np.searchsorted(at, mx, side="right") - 1, 0, h.size - 1)
        n = _rows(at, mx)[np.arange(mx.size)[:, None], 2 * e[:, None] + np.arange(3)[None, :]]
        for a in range(3):
            for b in range(a, 3):
                np.add.at(mass[BAND - (b - a)], 2 * e + b, roll * n[:, a] * n[:, b])
    return TorsionModel(at, np.array(gj), stiffness, mass)


def uniform_free_twist_hz(length: float, torsional_stiffness: float, inertia_per_length: float) -> float:
    """First free–free twist frequency of a uniform bar, √(G·J_t/ρI_p)/(2L) [Hz] [2]: a frequency scale of a
    frame from its length [m], mean G·J_t [N·m²] and roll inertia per length [kg·m²/m]; inf or 0, not an
    exception, where the values are beyond floating point."""
    with np.errstate(all="ignore"):
        return float(np.sqrt(np.float64(torsional_stiffness) / np.float64(inertia_per_length)) / (2.0 * length))


def free_torsion_modes(model: TorsionModel, count: int = 1, tol: float = 1e-10) -> tuple[FloatArray, FloatArray]:
    """Lowest elastic twist modes of the free–free frame, M-orthogonal to its roll as a whole.

    The operator is the flexibility on the M-orthogonal complement of the rigid roll (θ = 1
    everywhere), as :func:`dgvib.physics.frame.free_modes` does for bending; the uniform bar's
    modes cos(nπ(x − x_0)/L) begin the iteration (they only speed it); ``tol`` as
    :func:`dgvib.physics.frame.lowest_modes`.

    Returns
    -------
    eigenvalues : ndarray, shape (count,)
        Squared circular frequencies. [rad²/s²]
    shapes : ndarray, shape (dofs, count)
        Nodal twists, M-normalised, free of rigid roll.

    Raises
    ------
    ValueError
        When the model has fewer elastic modes than ``count``.
    numpy.linalg.LinAlgError
        When the description is beyond floating point.
    """
    dofs = model.size
    if not 1 <= count < dofs:
        raise ValueError(f"a torsion model of {dofs} nodes has at most {dofs - 1} elastic modes, not {count}")
    ones = np.ones(dofs)
    m_ones = model.mass_times(ones)
    total = float(ones @ m_ones)

    def without_roll(shapes: FloatArray) -> FloatArray:
        return (
            shapes - np.outer(ones, m_ones @ shapes / total)
            if shapes.ndim == 2
            else shapes - ones * (m_ones @ shapes / total)
        )

    def solve(load: FloatArray) -> FloatArray:
        balanced = (
            load - np.outer(m_ones, ones @ load / total) if load.ndim == 2 else load - m_ones * (ones @ load / total)
        )
        return without_roll(model.flexibility(balanced))

    x = np.empty(dofs)
    x[0::2] = model.ends
    x[1::2] = 0.5 * (model.ends[:-1] + model.ends[1:])
    phase = (x - model.ends[0]) / (model.ends[-1] - model.ends[0]) * np.pi
    start = np.cos(np.outer(phase, np.arange(1, count + 1)))
    lam, shapes = lowest_modes(model, solve, count, tol=tol, start=start)
    return lam, without_roll(shapes)


def normalise_twist(shape: FloatArray) -> FloatArray:
    """Scale a nodal twist shape so that max|θ| = 1 over the nodes and θ > 0 at the first node (as g)."""
    scale = np.max(np.abs(shape))
    sign = 1.0 if shape[0] >= 0 else -1.0
    return shape * (sign / scale)
