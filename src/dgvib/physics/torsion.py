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
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from dgvib.physics.frame import DEFAULT_ELEMENTS, mesh_nodes, section_of_elements

FloatArray = NDArray[np.float64]

#: Quadratic bar element on [0, h], nodes (0, h/2, h): K·h/(G·J_t) and M·30/(ρI_p·h).
_K_UNIT = np.array([[7.0, -8.0, 1.0], [-8.0, 16.0, -8.0], [1.0, -8.0, 7.0]]) / 3.0
_M_UNIT = np.array([[4.0, 2.0, -1.0], [2.0, 16.0, 2.0], [-1.0, 2.0, 4.0]]) / 30.0


@dataclass(frozen=True)
class TorsionModel:
    """The frame in torsion: element ends [m] (file coordinates), and K [N·m/rad] and M [kg·m²] over the
    2·elements + 1 nodal twists (ends and mid-points, in order)."""

    ends: FloatArray
    stiffness: FloatArray
    mass: FloatArray

    def rows(self, x: ArrayLike) -> FloatArray:
        """Rows evaluating a nodal shape at ``x`` (file coordinates): the quadratic shape functions. (len(x), dofs)"""
        return _rows(self.ends, x)

    def interpolate(self, shapes: ArrayLike, x: ArrayLike) -> FloatArray:
        """Nodal shapes (dofs,) or (dofs, k) at ``x``."""
        return np.asarray(self.rows(x) @ np.asarray(shapes, dtype=float))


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
    """
    mx = np.asarray(mass_x, dtype=float).ravel()
    ends = mesh_nodes(stations, np.concatenate([mx, np.asarray(points, dtype=float).ravel()]), elements)
    section = section_of_elements(ends, stations)
    sections = np.asarray(stations, dtype=float).size - 1
    rho = np.broadcast_to(np.asarray(roll_inertia_per_length, dtype=float).ravel(), (sections,))[section]
    gj = np.asarray(torsional_stiffness, dtype=float).ravel()[section]
    h = np.diff(ends)
    dofs = 2 * h.size + 1
    k = np.zeros((dofs, dofs))
    m = np.zeros((dofs, dofs))
    for e in range(h.size):
        at = slice(2 * e, 2 * e + 3)
        k[at, at] += _K_UNIT * (gj[e] / h[e])
        m[at, at] += _M_UNIT * (rho[e] * h[e])
    if mx.size:
        rows = _rows(ends, mx)
        m += rows.T @ (np.asarray(roll_inertia, dtype=float).ravel()[:, None] * rows)
    return TorsionModel(ends, k, m)


def free_torsion_modes(model: TorsionModel, count: int = 1) -> tuple[FloatArray, FloatArray]:
    """Lowest elastic twist modes of the free–free frame, M-orthogonal to its roll as a whole.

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
    """
    dofs = model.mass.shape[0]
    if not 1 <= count < dofs:
        raise ValueError(f"a torsion model of {dofs} nodes has at most {dofs - 1} elastic modes, not {count}")
    # Reduce to the complement of the rigid roll (θ = 1 everywhere) so that no eigenvalue is a round-off 0.
    ones = np.ones(dofs)
    basis = scipy.linalg.null_space((model.mass @ ones)[None, :])
    k = basis.T @ model.stiffness @ basis
    m = basis.T @ model.mass @ basis
    lam, v = scipy.linalg.eigh(0.5 * (k + k.T), 0.5 * (m + m.T), subset_by_index=[0, count - 1])
    return np.asarray(lam), np.asarray(basis @ v)


def normalise_twist(shape: FloatArray) -> FloatArray:
    """Scale a nodal twist shape so that max|θ| = 1 over the nodes and θ > 0 at the first node (as g)."""
    scale = np.max(np.abs(shape))
    sign = 1.0 if shape[0] >= 0 else -1.0
    return shape * (sign / scale)
