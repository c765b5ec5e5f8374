"""The frame in three dimensions on three-axis mounts: the full finite-element model (docs/model.md §11).

The frame's axis (at height z_f, y = 0) moves in four families of coordinates:

- vertical bending w(x), Hermite elements with (w, w') at every node (:mod:`dgvib.physics.frame`);
- lateral bending v(x), the same elements in the x–y plane with E·J about the vertical axis;
- torsion θ(x), quadratic elements with the twist at every element end and mid-point
  (:mod:`dgvib.physics.torsion`);
- one longitudinal translation u: the frame is rigid along its axis, as the reduced model takes it.

A family the file gives no stiffness for is rigid: its coordinates are its rigid motions alone
(v = a + b·(x − x_ref), θ = a). A point of the set at (x, y, z), Δz = z − z_f, fixed to the
section at x by a rigid offset, moves by

    (u − Δz·w'(x) − y·v'(x),  v(x) − Δz·θ(x),  w(x) + y·θ(x))

and turns by (θ(x), −w'(x), v'(x)). The mass matrix is the frame's line mass (on the axis, so
the families do not couple through it) and every lumped mass's 6 × 6 point mass carried by its
offset; the stiffness is the frame's (block-diagonal: the families couple only through the
mounts and the lumped masses off the axis) and every mount's 3 × 3 spring at its position.

Like the plane model, no solve factorises an assembled stiffness: the frame's flexibility on
self-equilibrated loads (each family's own, O(n)) and the springs' deflections through a small
bordered system (:func:`mounted_solve`, the plane model's :func:`dgvib.physics.frame.mounted_solve`
in three axes). The reduced spatial model is the Ritz projection of this one on the rigid-body
motions and the families' free–free modes (:func:`Frame3D.project`), so its frequencies lie above
these and converge to them as the mode counts grow (tests/test_frame3d.py).

References
----------
.. [1] K.-J. Bathe, *Finite Element Procedures*, 2nd ed., 2014, §10.3.3 (Rayleigh–Ritz: a projection's
   eigenvalues bound the model's from above), §11.6 (subspace iteration).
.. [2] R. D. Cook et al., *Concepts and Applications of Finite Element Analysis*, 4th ed., 2002,
   §9.5 (rigid offsets: a mass or spring off a beam's axis).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dgvib.physics import frame as frame_fe
from dgvib.physics import torsion as torsion_fe

FloatArray = NDArray[np.float64]
Rows = Callable[[FloatArray], FloatArray]


@dataclass(frozen=True)
class Family:
    """One way the frame's axis moves, in its own coordinates.

    values, slopes: rows (len(x), size) evaluating the field (w, v, θ or u) and its slope at x;
    line_mass: the product with the frame's line mass alone; flexibility: the deflection under
    self-equilibrated loads (None: a rigid family, no stiffness); rigid (size, r): the motions
    without strain; line(a, b, about): the coordinates of the field a + b·(x − about).
    """

    size: int
    values: Rows
    slopes: Rows
    line_mass: Callable[[FloatArray], FloatArray]
    flexibility: Callable[[FloatArray], FloatArray] | None
    rigid: FloatArray
    line: Callable[[float, float, float], FloatArray]


def _zeros(size: int) -> Rows:
    return lambda x: np.zeros((np.atleast_1d(x).size, size))


def bending_family(model: frame_fe.FrameModel) -> Family:
    """A bending family on the Hermite model ``model`` (its mass the frame's line mass alone)."""

    def line(a: float, b: float, about: float) -> FloatArray:
        out = np.empty(model.size)
        out[0::2] = a + b * (model.nodes - about)
        out[1::2] = b
        return out

    return Family(
        size=model.size,
        values=lambda x: model.rows(x),
        slopes=lambda x: model.rows(x, derivative=True),
        line_mass=model.mass_times,
        flexibility=model.deflection,
        rigid=model.rigid,
        line=line,
    )


def rigid_bending_family(stations: ArrayLike, mass_per_length: ArrayLike, about: float) -> Family:
    """A frame rigid in one plane: coordinates (a, b) of a + b·(x − about), the line mass exact."""
    st = np.asarray(stations, dtype=float)
    mu = np.asarray(mass_per_length, dtype=float)
    lo, hi = st[:-1] - about, st[1:] - about
    m = float(mu @ (hi - lo))
    s = float(mu @ (hi**2 - lo**2) / 2.0)
    i = float(mu @ (hi**3 - lo**3) / 3.0)
    mass = np.array([[m, s], [s, i]])

    def values(x: FloatArray) -> FloatArray:
        xx = np.atleast_1d(np.asarray(x, dtype=float))
        return np.stack([np.ones_like(xx), xx - about], axis=1)

    def slopes(x: FloatArray) -> FloatArray:
        xx = np.atleast_1d(np.asarray(x, dtype=float))
        return np.stack([np.zeros_like(xx), np.ones_like(xx)], axis=1)

    return Family(
        size=2,
        values=values,
        slopes=slopes,
        line_mass=lambda v: np.asarray(mass @ v),
        flexibility=None,
        rigid=np.eye(2),
        line=lambda a, b, at: np.array([a + b * (about - at), b]),
    )


def torsion_family(model: torsion_fe.TorsionModel) -> Family:
    """The torsion family on ``model`` (its inertia the frame's own roll inertia per length alone)."""
    return Family(
        size=model.size,
        values=model.rows,
        slopes=_zeros(model.size),
        line_mass=model.mass_times,
        flexibility=model.flexibility,
        rigid=np.ones((model.size, 1)),
        line=lambda a, b, about: np.full(model.size, a),
    )


def constant_family(inertia: float) -> Family:
    """One coordinate that moves the whole frame alike (its surge, or its roll when rigid in torsion);
    ``inertia``: the frame's line mass [kg] or roll inertia [kg·m²] in it."""
    return Family(
        size=1,
        values=lambda x: np.ones((np.atleast_1d(x).size, 1)),
        slopes=_zeros(1),
        line_mass=lambda v: inertia * np.asarray(v, dtype=float),
        flexibility=None,
        rigid=np.ones((1, 1)),
        line=lambda a, b, about: np.array([a]),
    )


#: The families in the order of the coordinates.
FAMILIES = ("vertical", "lateral", "torsion", "axial")
#: Most numbers of one :meth:`Frame3D.maps` that is kept for the next call with the same points (1 MB): the
#: mounts' and masses' maps, not a picture's thousands of stations (the spatial work's memory bound).
MAPS_KEPT = 131_072


@dataclass(frozen=True)
class Frame3D:
    """The full FE model of the frame in space, free–free (mounts enter in :func:`mounted_solve`).

    frame_z [m]: the axis's height; mass_points [m] (k, 3) and mass_inertia (k, 6): every lumped
    mass's position and (m, m, m, J_roll, J_pitch, J_yaw) about its own centre [kg, kg·m²];
    total_mass [kg]: frame and lumped masses.
    """

    vertical: Family
    lateral: Family
    torsion: Family
    axial: Family
    frame_z: float
    mass_points: FloatArray
    mass_inertia: FloatArray
    total_mass: float
    _slices: dict[str, slice] = field(init=False, repr=False, compare=False)
    #: :meth:`maps` of the points last asked for, by their bytes: the mounts' map is asked for by the families'
    #: partial frequencies, the projection and the solve alike.
    _maps: dict[bytes, FloatArray] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        at, out = 0, {}
        for name in FAMILIES:
            n = getattr(self, name).size
            out[name] = slice(at, at + n)
            at += n
        object.__setattr__(self, "_slices", out)
        object.__setattr__(self, "_maps", {})

    @property
    def size(self) -> int:
        """Degrees of freedom of the four families together."""
        return self._slices["axial"].stop

    @property
    def scale(self) -> float:
        """The eigen-solver's mass scale: the set's total mass. [kg]"""
        return self.total_mass

    def block(self, name: str) -> slice:
        """The coordinates of one family."""
        return self._slices[name]

    def maps(self, points: ArrayLike) -> FloatArray:
        """Translation rows (n, 3, size): coordinates → the displacement of points fixed to the frame. [m]

        Read-only: the maps of a few points (up to :data:`MAPS_KEPT` numbers) are kept and shared.
        """
        p = np.ascontiguousarray(points, dtype=float).reshape(-1, 3)
        key = p.tobytes()
        kept = self._maps.get(key)
        if kept is not None:
            return kept
        x, y, dz = p[:, 0], p[:, 1][:, None], (p[:, 2] - self.frame_z)[:, None]
        out = np.zeros((p.shape[0], 3, self.size))
        v, lat, t, a = (self.block(n) for n in FAMILIES)
        twist = self.torsion.values(x)
        out[:, 0, v] = -dz * self.vertical.slopes(x)
        out[:, 0, lat] = -y * self.lateral.slopes(x)
        out[:, 0, a] = self.axial.values(x)
        out[:, 1, lat] = self.lateral.values(x)
        out[:, 1, t] = -dz * twist
        out[:, 2, v] = self.vertical.values(x)
        out[:, 2, t] = y * twist
        out.setflags(write=False)
        if out.size <= MAPS_KEPT:
            if len(self._maps) >= 4:  # a few point sets: mounts, lumped masses, loads
                self._maps.pop(next(iter(self._maps)))
            self._maps[key] = out
        return out

    def rotations(self, x: ArrayLike) -> FloatArray:
        """Rotation rows (n, 3, size): coordinates → the small rotation (about x, y, z) of the sections at x. [rad]"""
        xx = np.atleast_1d(np.asarray(x, dtype=float))
        out = np.zeros((xx.size, 3, self.size))
        out[:, 0, self.block("torsion")] = self.torsion.values(xx)
        out[:, 1, self.block("vertical")] = -self.vertical.slopes(xx)
        out[:, 2, self.block("lateral")] = self.lateral.slopes(xx)
        return out

    @cached_property
    def _lumped(self) -> tuple[NDArray[np.int64], FloatArray]:
        """Every lumped mass's point mass carried by its offset, T_kᵀ·diag(m, m, m, J)·T_k over the few
        coordinates its 6 rows (translation, rotation) touch: indices (k, w) and blocks (k, w, w)."""
        count = self.mass_points.shape[0]
        if not count:
            return np.zeros((0, 1), dtype=np.int64), np.zeros((0, 1, 1))
        rows = np.concatenate([self.maps(self.mass_points), self.rotations(self.mass_points[:, 0])], axis=1)
        touched = [np.flatnonzero(np.any(r != 0.0, axis=0)) for r in rows]
        width = max(1, max(t.size for t in touched))
        index = np.zeros((count, width), dtype=np.int64)
        blocks = np.zeros((count, width, width))
        for k, t in enumerate(touched):
            local = rows[k][:, t]
            index[k, : t.size] = t
            blocks[k, : t.size, : t.size] = local.T @ (self.mass_inertia[k][:, None] * local)
        return index, blocks

    def mass_times(self, v: ArrayLike) -> FloatArray:
        """M·v, v of shape (size,) or (size, k): the families' line masses and the lumped masses."""
        x = np.asarray(v, dtype=float)
        out = np.concatenate([getattr(self, n).line_mass(x[self.block(n)]) for n in FAMILIES], axis=0)
        index, blocks = self._lumped
        if index.shape[0]:
            local = np.einsum("kab,kb...->ka...", blocks, x[index])
            np.add.at(out, index.ravel(), local.reshape((-1,) + x.shape[1:]))
        return np.asarray(out)

    @cached_property
    def rigid(self) -> FloatArray:
        """The frame's motions without strain (size, 6): each family's rigid modes."""
        out = np.zeros((self.size, 6))
        col = 0
        for name in FAMILIES:
            r = getattr(self, name).rigid
            out[self.block(name), col : col + r.shape[1]] = r
            col += r.shape[1]
        return out

    def flexibility(self, load: ArrayLike) -> FloatArray:
        """The deflection under self-equilibrated loads, each family's own (0 in a rigid one)."""
        f = np.asarray(load, dtype=float)
        out = np.zeros_like(f)
        for name in FAMILIES:
            fam: Family = getattr(self, name)
            if fam.flexibility is not None:
                out[self.block(name)] = fam.flexibility(f[self.block(name)])
        return out

    def rigid_motion(self, centre: ArrayLike) -> FloatArray:
        """(size, 6): the coordinates of the rigid-body motion q = (u_x, u_y, u_z, θ_x, θ_y, θ_z) at ``centre``.

        The axis point (x, 0, z_f) moves by u + θ × d, d = (x − c_x, −c_y, z_f − c_z): w = u_z − θ_x·c_y −
        θ_y·(x − c_x), v = u_y − θ_x·(z_f − c_z) + θ_z·(x − c_x), θ = θ_x, u = u_x + θ_y·(z_f − c_z) + θ_z·c_y.
        """
        cx, cy, cz = (float(c) for c in np.asarray(centre, dtype=float))
        dz = self.frame_z - cz
        out = np.zeros((self.size, 6))
        v, lat, t, a = (self.block(n) for n in FAMILIES)
        out[v, 2] = self.vertical.line(1.0, 0.0, cx)
        out[v, 3] = self.vertical.line(-cy, 0.0, cx)
        out[v, 4] = self.vertical.line(0.0, -1.0, cx)
        out[lat, 1] = self.lateral.line(1.0, 0.0, cx)
        out[lat, 3] = self.lateral.line(-dz, 0.0, cx)
        out[lat, 5] = self.lateral.line(0.0, 1.0, cx)
        out[t, 3] = self.torsion.line(1.0, 0.0, cx)
        out[a, 0] = 1.0
        out[a, 4] = dz
        out[a, 5] = cy
        return out

    def embed(self, name: str, shapes: ArrayLike) -> FloatArray:
        """A family's shapes (its size, k) as coordinates of the whole model (size, k)."""
        s = np.asarray(shapes, dtype=float).reshape(getattr(self, name).size, -1)
        out = np.zeros((self.size, s.shape[1]))
        out[self.block(name)] = s
        return out


def mounted_solve(model: Frame3D, positions: ArrayLike, stiffnesses: ArrayLike) -> Callable[[FloatArray], FloatArray]:
    """The solve u = (K + Σ N_iᵀ k_i N_i)⁻¹·f of the frame on three-axis springs, through their deflections.

    As the plane model's :func:`dgvib.physics.frame.mounted_solve`: with ν = N·u the springs'
    deflections (3 per spring), u = G·(f − Nᵀ·C·ν) + R·a for G the frame's flexibility and R its six
    rigid motions, and ν, a solve the bordered system (I + N·G·Nᵀ·C)·ν − N·R·a = N·G·f,
    (N·R)ᵀ·C·ν = Rᵀ·f of 3·springs + 6 rows.

    Raises
    ------
    numpy.linalg.LinAlgError
        When the springs leave a rigid motion of the frame unrestrained.
    """
    n_rows = model.maps(positions).reshape(-1, model.size)  # (3·springs, size)
    k = np.asarray(stiffnesses, dtype=float).reshape(-1, 3, 3)
    c = np.zeros((n_rows.shape[0], n_rows.shape[0]))
    for i in range(k.shape[0]):
        c[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] = k[i]
    scale = float(np.max(np.abs(k)))
    flex = model.flexibility(n_rows.T)  # G·Nᵀ
    nr = n_rows @ model.rigid
    m = n_rows.shape[0]
    border = np.zeros((m + 6, m + 6))
    border[:m, :m] = np.eye(m) + (n_rows @ flex) @ c
    border[:m, m:] = -nr
    border[m:, :m] = nr.T @ (c / scale)
    held = nr.T @ (c / scale) @ nr
    d = 1.0 / np.sqrt(np.maximum(np.diagonal(held), 1e-300))
    if not np.linalg.eigvalsh(d[:, None] * held * d[None, :])[0] > 1e-12:
        raise np.linalg.LinAlgError("the springs leave a rigid motion of the frame unrestrained")
    inverse = np.linalg.inv(border)
    rigid = model.rigid

    def solve(load: FloatArray) -> FloatArray:
        u = model.flexibility(load)
        nu_a = inverse @ np.vstack([n_rows @ u, (rigid.T @ load) / scale])
        return np.asarray(u - flex @ (c @ nu_a[:m]) + rigid @ nu_a[m:])

    return solve


def mounted_modes(
    model: Frame3D,
    positions: ArrayLike,
    stiffnesses: ArrayLike,
    count: int,
    start: FloatArray | None = None,
    tol: float = 1e-10,
) -> tuple[FloatArray, FloatArray]:
    """The ``count`` lowest natural modes of the full FE frame on three-axis springs.

    positions [m] (n, 3) and global stiffnesses [N/m] (n, 3, 3) of every spring. Returns the squared
    circular frequencies [rad²/s²] and the M-normalised shapes (size, count); ``start``: guesses at the
    shapes (a reduced model's modes), which only speed the solve; ``tol``: the residual the subspace
    iteration stops at (:func:`dgvib.physics.frame.lowest_modes`; a frequency's error is about its square).

    Raises
    ------
    numpy.linalg.LinAlgError
        When the springs leave a rigid motion unrestrained, or the description is beyond floating point.
    """
    return frame_fe.lowest_modes(
        model, mounted_solve(model, positions, stiffnesses), min(count, model.size), tol=tol, start=start
    )
