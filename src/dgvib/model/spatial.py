"""The spatial model: six rigid-body coordinates and the frame's vertical bending modes, coupled
through three-axis mounts (docs/model.md §9).

Coordinates q = (u_x, u_y, u_z, θ_x, θ_y, θ_z, φ_1 … φ_N): the rigid body's translations and
rotations at its centre of mass C, then the modal coordinates of the free–free bending modes
g_k(x) of :mod:`dgvib.model.mounted` (the same modes, so the vertical-plane analysis is the
special case). A point (x, y, z) of the set moves by

    u + θ × (r − C)  +  (−(z − z_f)·g'(x)·φ, 0, g(x)·φ)

the second part the frame's bending: vertical g(x)φ, and the small longitudinal motion of a
point at height z − z_f above the frame's axis from the slope (it couples surge and pitch with
bending for mounts below the axis). The stiffness is K = Σ_i Φ_iᵀ k_i Φ_i + diag(0, C_k) over
every physical mount (a pair at ±y counts twice), Φ_i the 3 × (6 + N) map of q to the mount's
displacement; the mass matrix is the rigid body's diag(m, m, m) ⊕ I_C, the modal masses M_k,
and the couplings of off-axis lumped masses with bending (roll: Σ m_i y_i g_k(x_i); surge,
pitch, yaw and the bending block through the slope term). The frame's own mass lies on its
axis and its modes are mass-orthogonal to bounce and pitch (paper eq. 12), so it adds no
coupling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from dgvib.errors import ModelError
from dgvib.io.machine import LumpedMass, Machine
from dgvib.model import mounted
from dgvib.physics import rigid

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Names of the six rigid-body coordinates, then "bending k".
RIGID = rigid.COORDINATES


@dataclass(frozen=True)
class SpatialModes:
    """Natural modes of the spatial model: frequencies [Hz] ascending, M-normalised shapes (one per
    column), kinetic-energy shares [-] (coordinate × mode, columns sum to 1) and each mode's name."""

    frequencies_hz: FloatArray
    shapes: FloatArray
    shares: FloatArray
    names: tuple[str, ...]


@dataclass(frozen=True)
class SpatialSet:
    """The spatial reduced model of one machine (dimension 6 + N).

    mass [kg], centre [m] (3,) and inertia [kg·m²] (3, 3) of the whole set about its centre;
    positions [m] (n, 3) and stiffnesses [N/m] (n, 3, 3, global axes) of every physical mount,
    with loss factors; mr, kr_undamped, kr the reduced mass and (real, damped) stiffness.
    """

    mounted: mounted.MountedSet
    mass: float
    centre: FloatArray
    inertia: FloatArray
    positions: FloatArray
    stiffnesses: FloatArray
    loss_factors: FloatArray
    mr: FloatArray
    kr_undamped: FloatArray
    kr: ComplexArray
    #: Height of the frame's axis. [m]
    frame_z: float = 0.0

    @property
    def bending(self) -> int:
        """N, the number of bending modes."""
        return self.mounted.modes.count

    @property
    def coordinates(self) -> tuple[str, ...]:
        """x, y, z, rx, ry, rz, then "bending 1" … "bending N"."""
        return (*RIGID, *(f"bending {k + 1}" for k in range(self.bending)))

    @cached_property
    def rigid_body(self) -> SpatialModes:
        """The six modes of the set as a rigid body on its mounts (the frame held rigid)."""
        try:
            f, shapes, shares = rigid.rigid_body_modes(self.mr[:6, :6], self.kr_undamped[:6, :6])
        except np.linalg.LinAlgError:
            raise ModelError(mounted.NOT_HELD, key="mounts") from None
        return SpatialModes(f, shapes, shares, rigid.mode_names(shares))

    @cached_property
    def coupled(self) -> SpatialModes:
        """The 6 + N coupled modes, each named by its largest share of kinetic energy."""
        import scipy.linalg

        k = 0.5 * (self.kr_undamped + self.kr_undamped.T)
        m = 0.5 * (self.mr + self.mr.T)
        try:
            lam, shapes = scipy.linalg.eigh(k, m)
        except np.linalg.LinAlgError:
            raise ModelError(mounted.NOT_HELD, key="mounts") from None
        if lam[0] < -rigid.PSD_TOLERANCE * float(np.max(np.abs(lam))):
            raise ModelError(mounted.NOT_HELD, key="mounts")
        shares = shapes * (m @ shapes)
        names = tuple(_name(self.coordinates, shares[:, j]) for j in range(lam.size))
        return SpatialModes(np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * math.pi), shapes, shares, names)

    def mount_maps(self) -> FloatArray:
        """Φ_i of every physical mount: (n, 3, 6 + N), q → the mount's displacement (global axes)."""
        return _maps(self.mounted.modes, self.positions, self.centre, self.frame_z)


def _name(coordinates: tuple[str, ...], shares: FloatArray) -> str:
    """A mode's name: its dominant coordinate, in the words of the rigid-body modes."""
    j = int(np.argmax(shares))
    words = dict(zip(rigid.COORDINATES, rigid.MODE_NAMES))
    return words.get(coordinates[j], coordinates[j])


def _frame_z(machine: Machine) -> float:
    return float(machine.frame.z)


def mass_properties(machine: Machine) -> tuple[float, FloatArray, FloatArray]:
    """Mass [kg], centre of mass [m] (3,) and inertia tensor about it [kg·m²] (3, 3) of the set: the
    frame as line masses on its axis with their roll inertia, and the lumped masses with their own
    inertias (roll, pitch, yaw), by exact integrals and the parallel-axis theorem."""
    fr = machine.frame
    z_f = _frame_z(machine)
    sections = len(fr.stations) - 1
    roll_each = np.broadcast_to(np.asarray(fr.roll_inertia_per_length or [0.0], dtype=float), (sections,))
    parts: list[rigid.Part] = [rigid.inertia_of_line(fr.stations, fr.mass_per_length, roll_each, z_f)]
    for m in fr.masses:
        own = np.diag([float(m.inertia_roll), float(m.inertia), float(m.inertia_yaw)])
        parts.append((float(m.mass), _mass_position(m, z_f), own))
    return rigid.combine(parts)


def mounts_in_space(machine: Machine) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Every physical mount: positions (n, 3) [m], global stiffness (n, 3, 3) [N/m] and loss factor (n,).

    An entry with ``count = 2`` is a mirror pair at ±y (inclination ±θ); with ``count = 1`` one
    mount at y.
    """
    positions: list[FloatArray] = []
    stiffnesses: list[FloatArray] = []
    eta: list[float] = []
    for m in machine.mounts:
        k = (float(m.stiffness_longitudinal or 0.0), float(m.stiffness_lateral or 0.0), float(m.stiffness or 0.0))
        theta = math.radians(float(m.inclination))
        at = (float(m.x), float(m.y or 0.0), float(m.z))
        if m.count == 2:
            where, ks = rigid.mirror_pair(at, *k, theta)
            positions.extend(where)
            stiffnesses.extend(ks)
            eta.extend([m.loss_factor] * 2)
        else:
            positions.append(np.asarray(at))
            stiffnesses.append(rigid.mount_stiffness(*k, theta))
            eta.append(m.loss_factor)
    return np.asarray(positions, dtype=float), np.asarray(stiffnesses, dtype=float), np.asarray(eta, dtype=float)


def _maps(modes: mounted.BendingModes, positions: FloatArray, centre: FloatArray, z_f: float) -> FloatArray:
    """Φ_i = [T(r_i − C) | B_i] (n, 3, 6 + N): rigid transfer, then bending (longitudinal from the slope, vertical)."""
    g = modes.at(positions[:, 0])
    slope = modes.at(positions[:, 0], derivative=True)
    bend = np.zeros((positions.shape[0], 3, modes.count))
    bend[:, 0, :] = -(positions[:, 2:3] - z_f) * slope
    bend[:, 2, :] = g
    return np.concatenate([rigid.transfer(positions - centre), bend], axis=2)


def _mass_matrix(
    machine: Machine, modes: mounted.BendingModes, mass: float, centre: FloatArray, inertia: FloatArray
) -> FloatArray:
    """diag(m, m, m) ⊕ I_C ⊕ diag(M_k), with the couplings of lumped masses off the frame's axis.

    A lumped mass at r_i moves by T(d_i)·q_rigid + b_i·φ with b_i = (−(z_i − z_f)·g'(x_i), 0, g(x_i)).
    The vertical terms of bounce and pitch with φ sum to zero over the whole set (the modes are
    mass-orthogonal to them, eq. 12), and so does Σ m g, which leaves roll × bending as
    Σ m_i y_i g_k(x_i); the longitudinal part b_x couples surge, pitch and yaw (Tᵀ rows x: 1,
    ry: d_z, rz: −d_y) and adds Σ m_i b_x b_xᵀ to the bending block.
    """
    n = modes.count
    out = np.zeros((6 + n, 6 + n))
    out[:6, :6] = rigid.mass_matrix(mass, inertia)
    out[6:, 6:] = np.diag(modes.M)
    z_f = _frame_z(machine)
    for m in machine.frame.masses:
        y, z = _mass_position(m, z_f)[1:]
        if y == 0.0 and z == z_f:
            continue  # on the axis: all in the frame's FE model and the rigid body already
        mi = float(m.mass)
        g = modes.at([float(m.x)])[0]
        b_x = -(z - z_f) * modes.at([float(m.x)], derivative=True)[0]
        d_y, d_z = y - centre[1], z - centre[2]
        coupling = np.zeros((6, n))
        coupling[0] = mi * b_x
        coupling[3] = mi * y * g
        coupling[4] = mi * d_z * b_x
        coupling[5] = -mi * d_y * b_x
        out[:6, 6:] += coupling
        out[6:, :6] += coupling.T
        out[6:, 6:] += mi * np.outer(b_x, b_x)
    return out


def _mass_position(m: LumpedMass, z_f: float) -> tuple[float, float, float]:
    """(x, y, z) of a lumped mass, y defaulting to 0 and z to the frame's axis. [m]"""
    y = getattr(m, "y", None)
    z = getattr(m, "z", None)
    return float(m.x), 0.0 if y is None else float(y), z_f if z is None else float(z)


def spatial_set(machine: Machine, ms: mounted.MountedSet | None = None) -> SpatialSet:
    """The spatial model of a machine whose every mount has ``y`` (see the module notes).

    ``ms``: the vertical-plane model of the same machine, for its bending modes (built when not given).
    """
    ms = ms if ms is not None else mounted.mounted_set(machine)
    modes = ms.modes
    mass, centre, inertia = mass_properties(machine)
    principal = np.linalg.eigvalsh(inertia)
    if not principal[0] > 1e-12 * principal[-1]:
        raise ModelError(
            "the set has no inertia about one axis (a roll inertia of 0?): give [frame] roll_inertia_per_length "
            "(kg·m²/m) or the lumped masses' inertia_roll; without it a rotation has no mass to move",
            key="frame",
        )
    positions, stiffnesses, eta = mounts_in_space(machine)
    phi = _maps(modes, positions, centre, _frame_z(machine))
    k_modal = np.zeros((6 + modes.count, 6 + modes.count))
    k_modal[6:, 6:] = np.diag(modes.C)
    per_mount = np.einsum("nai,nab,nbj->nij", phi, stiffnesses, phi)
    k_real = k_modal + per_mount.sum(axis=0)
    k_damped = k_modal + np.einsum("n,nij->ij", 1.0 + 1j * eta, per_mount)
    return SpatialSet(
        mounted=ms,
        mass=mass,
        centre=centre,
        inertia=inertia,
        positions=positions,
        stiffnesses=stiffnesses,
        loss_factors=eta,
        mr=_mass_matrix(machine, modes, mass, centre, inertia),
        kr_undamped=0.5 * (k_real + k_real.T),
        kr=k_damped,
        frame_z=_frame_z(machine),
    )
