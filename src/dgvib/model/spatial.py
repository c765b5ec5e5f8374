"""The spatial model: six rigid-body coordinates and the frame's free–free modes in space (vertical
bending, and where the file gives their stiffness lateral bending and torsion), coupled through
three-axis mounts and the lumped masses off the frame's axis (docs/model.md §9, §11).

Coordinates q = (u_x, u_y, u_z, θ_x, θ_y, θ_z, φ_1 … φ_N, ψ_1 … ψ_L, τ_1 … τ_T): the rigid body's
translations and rotations at its centre of mass C, then the modal coordinates of the vertical
bending modes g_k(x) of :mod:`dgvib.model.mounted` (the same modes, so the vertical-plane analysis
is the special case), of the lateral bending modes h_k(x) and of the twist modes θ_k(x). A point
(x, y, z) of the set, Δz = z − z_f above the frame's axis, moves by

    u + θ × (r − C)  +  (−Δz·g'φ − y·h'ψ,  hψ − Δz·θτ,  gφ + y·θτ)

(:mod:`dgvib.physics.frame3d`). The reduced model is the Ritz projection of the full FE model of the
frame in space on these motions: M_r = Rᵀ·M·R over the frame's line mass and every lumped mass's
6 × 6 point mass, so every coupling (a mass above the axis couples sway, roll, lateral bending and
torsion; one to port, bounce, vertical bending and torsion) is the kinetic energy's own, and
K_r = diag(0, C) + Σ_i Φ_iᵀ k_i Φ_i over every physical mount (a pair at ±y counts twice), Φ_i the
3 × (6 + N + L + T) map of q to the mount's displacement.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dgvib.errors import ModelError
from dgvib.io.locate import line_of
from dgvib.io.machine import MAX_BENDING_MODES, LumpedMass, Machine, Mount, scalar
from dgvib.model import loadcases, mounted
from dgvib.physics import frame, frame3d, response, rigid, torsion

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Names of the six rigid-body coordinates, then "bending k", "lateral k", "torsion k".
RIGID = rigid.COORDINATES


@dataclass(frozen=True)
class FamilyModes:
    """The first free–free modes of the frame in one family ("lateral" or "torsion").

    shapes (family coordinates, k): each max = 1 over the nodes, positive at the first one (as g);
    M, C: modal masses and stiffnesses [kg·m²… per unit shape: kg and N/m for lateral bending, kg·m²
    and N·m/rad for torsion]; cutoff_hz: the cut-off that chose them ("auto"), None for a given count;
    spare: the further modes solved on the way, not kept.
    """

    name: str
    shapes: FloatArray
    M: FloatArray
    C: FloatArray
    cutoff_hz: float | None = None
    #: Further modes solved but not kept (shapes as ``shapes``): guesses that speed the full 3-D FE solve.
    spare: FloatArray | None = None

    @property
    def count(self) -> int:
        """The number of modes."""
        return int(self.shapes.shape[1])

    @property
    def free_hz(self) -> FloatArray:
        """The free–free frequencies √(C/M)/2π. [Hz]"""
        return np.asarray(np.sqrt(self.C / self.M) / (2.0 * math.pi))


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
    """The spatial reduced model of one machine (dimension 6 + N + L + T).

    mass [kg], centre [m] (3,) and inertia [kg·m²] (3, 3) of the whole set about its centre;
    positions [m] (n, 3) and stiffnesses [N/m] (n, 3, 3, global axes) of every physical mount,
    with loss factors; mr, kr_undamped, kr the reduced mass and (real, damped) stiffness; model:
    the full FE model of the frame in space and basis its Ritz vectors (model size, 6 + N + L + T);
    lateral and torsion the families' modes (None where the frame is rigid in that sense);
    frame_stiffness (6 + N + L + T,) the frame's own stiffness in each coordinate (0 for the rigid
    ones, C_k for every mode).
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
    model: frame3d.Frame3D
    basis: FloatArray
    frame_stiffness: FloatArray
    lateral: FamilyModes | None = None
    torsion: FamilyModes | None = None
    #: Height of the frame's axis. [m]
    frame_z: float = 0.0
    #: Further free–free modes of the families (model coordinates), solved but not in the basis: guesses for
    #: the full 3-D FE solve.
    spare: FloatArray | None = None
    #: Φ_i of every physical mount, (n, 3, 6 + N + L + T) (:meth:`mount_maps`; built with the model).
    maps: FloatArray | None = None

    @property
    def bending(self) -> int:
        """N, the number of vertical bending modes."""
        return self.mounted.modes.count

    @property
    def lateral_count(self) -> int:
        """L, the number of lateral bending modes (0 where the frame is rigid laterally)."""
        return 0 if self.lateral is None else self.lateral.count

    @property
    def torsion_count(self) -> int:
        """T, the number of twist modes (0 where the frame is rigid in torsion)."""
        return 0 if self.torsion is None else self.torsion.count

    @property
    def coordinates(self) -> tuple[str, ...]:
        """x, y, z, rx, ry, rz, then "bending 1" … "bending N", "lateral 1" …, "torsion 1" …."""
        return (
            *RIGID,
            *(f"bending {k + 1}" for k in range(self.bending)),
            *(f"lateral {k + 1}" for k in range(self.lateral_count)),
            *(f"torsion {k + 1}" for k in range(self.torsion_count)),
        )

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
        """The 6 + N + L + T coupled modes, each named once by its share of kinetic energy (:func:`_names`)."""
        try:  # the same generalised eigenproblem as the rigid body's, of the full dimension
            f, shapes, shares = rigid.rigid_body_modes(self.mr, self.kr_undamped)
        except np.linalg.LinAlgError:
            raise ModelError(mounted.NOT_HELD, key="mounts") from None
        return SpatialModes(f, shapes, shares, _names(self.coordinates, shares))

    @cached_property
    def partial_hz(self) -> FloatArray:
        """Each coordinate's partial frequency √(K_jj/M_jj)/2π: it alone moves, every other held (the paper's
        eq. 20 for a bending mode, in space). [Hz]"""
        return np.asarray(np.sqrt(np.diagonal(self.kr_undamped) / np.diagonal(self.mr)) / (2.0 * math.pi))

    def mount_maps(self) -> FloatArray:
        """Φ_i of every physical mount: (n, 3, 6 + N + L + T), q → the mount's displacement (global axes)."""
        return self.maps if self.maps is not None else point_maps(self, self.positions)


def _names(coordinates: tuple[str, ...], shares: FloatArray) -> tuple[str, ...]:
    """Each mode's name, each once: the coordinate the assignment of coordinates to modes with the largest
    total share gives it (as :func:`rigid.mode_names`), in the words of the rigid-body modes."""
    rows, cols = rigid.largest_assignment(shares)
    words = dict(zip(rigid.COORDINATES, rigid.MODE_NAMES))
    names = [""] * shares.shape[1]
    for j, k in zip(rows, cols):
        names[int(k)] = words.get(coordinates[int(j)], coordinates[int(j)])
    return tuple(names)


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


def held_mass_properties(machine: Machine) -> tuple[float, FloatArray, FloatArray]:
    """:func:`mass_properties`, refused when the set has no inertia about one axis (a rotation with no mass).

    Raises
    ------
    ModelError
        When the smallest principal inertia is round-off beside the largest.
    """
    mass, centre, inertia = mass_properties(machine)
    if not (np.all(np.isfinite(centre)) and np.all(np.isfinite(inertia))):
        raise ModelError(OVERFLOW.format(what="the set's inertia"), key="frame")
    principal = np.linalg.eigvalsh(inertia)
    if not principal[0] > 1e-12 * principal[-1]:
        raise ModelError(
            f"the set's principal inertias span more than 12 orders of magnitude ({principal[0]:.3g} to "
            f"{principal[-1]:.3g} kg·m²): a roll inertia of 0 (give [frame] roll_inertia_per_length, kg·m²/m, or "
            "the lumped masses' inertia_roll), or an inertia or a position far outside engineering magnitudes",
            key="frame",
        )
    return mass, centre, inertia


#: The message for a spatial model that floating point cannot hold (absurd magnitudes in the file).
OVERFLOW = "{what} overflows floating point: a position, a stiffness or an inertia in the file is far outside engineering magnitudes"


#: A mount's stiffness keys along its own x, y and z axes.
MOUNT_AXES = ("stiffness_longitudinal", "stiffness_lateral", "stiffness")


def mounts_in_space(machine: Machine) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Every physical mount: positions (n, 3) [m], global stiffness (n, 3, 3) [N/m] and loss factor (n,).

    An entry with ``count = 2`` is a mirror pair at ±y (inclination ±θ); with ``count = 1`` one
    mount at y.
    """
    positions: list[FloatArray] = []
    stiffnesses: list[FloatArray] = []
    eta: list[float] = []
    for m in machine.mounts:
        where, theta, _ = entry_mounts(m)
        k = [float(scalar(getattr(m, key)) or 0.0) for key in MOUNT_AXES]
        positions.extend(where)
        stiffnesses.extend(rigid.mount_stiffness(k[0], k[1], k[2], theta))
        eta.extend([float(scalar(m.loss_factor) or 0.0)] * theta.size)
    return np.asarray(positions, dtype=float), np.asarray(stiffnesses, dtype=float), np.asarray(eta, dtype=float)


def entry_mounts(entry: Mount, x: float | None = None) -> tuple[FloatArray, FloatArray, tuple[str, ...]]:
    """The physical mounts of one ``[[mounts]]`` entry (at ``x``, default its own): positions (n, 3) [m],
    inclinations (n,) [rad] and name suffixes. A ``count = 2`` entry is a mirror pair at +|y| (" port",
    inclined +θ) and −|y| (" starboard", −θ); any other one mount at y ("")."""
    theta = math.radians(float(entry.inclination))
    at_x = float(entry.x) if x is None else float(x)
    y, z = float(entry.y or 0.0), float(entry.z)
    if entry.count == 2:
        pair = np.array([[at_x, abs(y), z], [at_x, -abs(y), z]])
        return pair, np.array([theta, -theta]), (" port", " starboard")
    return np.array([[at_x, y, z]]), np.array([theta]), ("",)


def frame_in_space(machine: Machine, nodes: ArrayLike) -> frame3d.Frame3D:
    """The full FE model of the machine's frame in space on ``nodes`` (the vertical model's): each family
    with its stiffness, rigid where the file gives none (docs/model.md §11)."""
    fr = machine.frame
    z_f = _frame_z(machine)
    at = np.asarray(nodes, dtype=float)
    sections = len(fr.stations) - 1
    rho = np.broadcast_to(np.asarray(fr.roll_inertia_per_length or [0.0], dtype=float), (sections,))
    h = np.diff(np.asarray(fr.stations, dtype=float))
    mu = np.asarray(fr.mass_per_length, dtype=float)
    vertical = frame3d.bending_family(frame.frame_model_on(at, fr.stations, mu, fr.bending_stiffness))
    if fr.lateral_bending_stiffness is not None:
        lateral = frame3d.bending_family(frame.frame_model_on(at, fr.stations, mu, fr.lateral_bending_stiffness))
    else:
        lateral = frame3d.rigid_bending_family(fr.stations, mu, float(fr.stations[0]))
    if fr.torsional_stiffness is not None:
        twist = frame3d.torsion_family(torsion.torsion_model(fr.stations, rho, fr.torsional_stiffness, ends=at))
    else:
        twist = frame3d.constant_family(float(rho @ h))
    points = np.array([_mass_position(m, z_f) for m in fr.masses], dtype=float).reshape(-1, 3)
    inertia = np.array(
        [(m.mass, m.mass, m.mass, m.inertia_roll, m.inertia, m.inertia_yaw) for m in fr.masses], dtype=float
    ).reshape(-1, 6)
    return frame3d.Frame3D(
        vertical=vertical,
        lateral=lateral,
        torsion=twist,
        axial=frame3d.constant_family(float(mu @ h)),
        frame_z=z_f,
        mass_points=points,
        mass_inertia=inertia,
        total_mass=float(mu @ h) + float(inertia[:, 0].sum()),
    )


#: Residual at which the families' free–free solves stop: their frequencies are then good to ~1e-12, and the
#: shapes only span the Ritz basis (the projection is exact whatever they are).
FAMILY_TOL = 1e-6


def _vertical_modes(machine: Machine, nodes: FloatArray, count: int) -> FamilyModes:
    """The first ``count`` free–free vertical bending modes in space: as the vertical plane's, with every lumped
    mass's inertia about the frame's axis in pitch (its own and m·(z − z_f)², the fore-and-aft motion of a mass
    above the axis as the frame bends), as the twist modes take m·r². With every mass on the axis they are the
    vertical plane's modes g_k; the reduced model converges much faster in space with them."""
    z_f = _frame_z(machine)
    pitch = [float(m.inertia) + float(m.mass) * (_mass_position(m, z_f)[2] - z_f) ** 2 for m in machine.frame.masses]
    return _bending_modes(machine, nodes, count, "vertical", machine.frame.bending_stiffness, pitch)


def _bending_modes(
    machine: Machine, nodes: FloatArray, count: int, name: str, stiffness: ArrayLike, inertia: ArrayLike
) -> FamilyModes:
    """A bending family's first ``count`` free–free modes on ``nodes``: E·J ``stiffness`` per section, every lumped
    mass on the axis with its rotary ``inertia`` [kg·m²], normalised like g; M [kg] and C = λ·M [N/m]."""
    fr = machine.frame
    model = frame.frame_model_on(
        nodes,
        fr.stations,
        fr.mass_per_length,
        stiffness,
        mass_x=[m.x for m in fr.masses],
        mass=[m.mass for m in fr.masses],
        inertia=inertia,
    )
    start = frame.uniform_free_shapes(nodes, fr.stations[0], fr.stations[-1], count)
    lam, shapes = _solved(lambda: frame.free_modes(model, count, start=start, tol=FAMILY_TOL), f"{name} bending")
    g = np.column_stack([frame.normalise_shape(shapes[:, k]) for k in range(count)])
    big_m = np.einsum("ik,ik->k", g, model.mass_times(g))
    return FamilyModes(name, g, big_m, lam * big_m)


def _lateral_modes(machine: Machine, nodes: FloatArray, count: int) -> FamilyModes:
    """The first ``count`` free–free lateral bending modes: the vertical model's elements with E·J about
    the vertical axis, every lumped mass with its inertia about the frame's axis in yaw (its own and m·y²,
    the fore-and-aft motion of a mass to one side as the frame bends sideways: as :func:`_vertical_modes`)."""
    z_f = _frame_z(machine)
    yaw = [float(m.inertia_yaw) + float(m.mass) * _mass_position(m, z_f)[1] ** 2 for m in machine.frame.masses]
    stiffness = machine.frame.lateral_bending_stiffness or []
    return _bending_modes(machine, nodes, count, "lateral", stiffness, yaw)


def _torsion_modes(machine: Machine, nodes: FloatArray, count: int) -> FamilyModes:
    """The first ``count`` free–free twist modes: roll inertia per length, and every lumped mass's roll
    inertia about the frame's axis (its own and m·r², r its distance from the axis)."""
    fr = machine.frame
    z_f = _frame_z(machine)
    about_axis = []
    for m in fr.masses:
        _, y, z = _mass_position(m, z_f)
        about_axis.append(float(m.inertia_roll) + float(m.mass) * (y * y + (z - z_f) ** 2))
    model = torsion.torsion_model(
        fr.stations,
        fr.roll_inertia_per_length or [0.0],
        fr.torsional_stiffness or [],
        mass_x=[m.x for m in fr.masses],
        roll_inertia=about_axis,
        ends=nodes,
    )
    if count >= model.size:
        count = model.size - 1
    lam, shapes = _solved(lambda: torsion.free_torsion_modes(model, count, tol=FAMILY_TOL), "torsion")
    t = np.column_stack([torsion.normalise_twist(shapes[:, k]) for k in range(count)])
    big_m = np.einsum("ik,ik->k", t, model.mass_times(t))
    return FamilyModes("torsion", t, big_m, lam * big_m)


def _solved(solve: Callable[[], tuple[FloatArray, FloatArray]], what: str) -> tuple[FloatArray, FloatArray]:
    try:
        return solve()
    except np.linalg.LinAlgError:
        raise ModelError(
            f"the frame's {what} modes cannot be solved in floating point (a stiffness or inertia far outside "
            "engineering magnitudes)",
            key="frame",
        ) from None


def _partial_hz(
    model: frame3d.Frame3D, name: str, modes: FamilyModes, positions: FloatArray, k: FloatArray
) -> FloatArray:
    """Each family mode's partial frequency on the mounts, √((C + Σ_i φ_iᵀ k_i φ_i)/M)/2π (eq. 20 per mode). [Hz]"""
    phi = model.maps(positions)[:, :, model.block(name)] @ modes.shapes  # (n, 3, k)
    on_mounts = np.einsum("nak,nab,nbk->k", phi, k, phi)
    return np.asarray(np.sqrt((modes.C + on_mounts) / modes.M) / (2.0 * math.pi))


def _uniform_first_hz(machine: Machine, name: str) -> float:
    """The first lateral ("lateral") or twist ("torsion") mode of a uniform free frame of the set's length and
    the frame's mean stiffness and line mass (the lumped masses spread along) or roll inertia per length: a
    scale before any solve. [Hz]"""
    fr = machine.frame
    if name == "torsion":
        gj = mounted.section_mean(fr.stations, fr.torsional_stiffness or [0.0])
        rho = mounted.section_mean(fr.stations, fr.roll_inertia_per_length or [0.0])
        return torsion.uniform_free_twist_hz(fr.length, gj, rho)
    return mounted.uniform_first_hz(fr.stations, fr.lateral_bending_stiffness or [0.0], fr.mass_per_length, fr.masses)


def _chosen(
    machine: Machine,
    name: str,
    wanted: int | str,
    build: Callable[[int], FamilyModes],
    model: frame3d.Frame3D,
    positions: FloatArray,
    k: FloatArray,
) -> FamilyModes:
    """A family's modes: ``wanted`` of them, or with "auto" every one whose partial frequency on the mounts
    lies below f_cut (at least one), as :func:`dgvib.model.mounted.chosen_modes` for the vertical ones."""
    if wanted != "auto":
        return _kept(build(int(wanted) + SPARE), int(wanted), None)
    cutoff = mounted.mode_cutoff_hz(machine, machine.rotor.speed)
    # One spare more than an explicit count gets: the 9L's full 3-D solve then needs 5 steps instead of 6.
    trial = mounted.first_trial(_uniform_first_hz(machine, name), cutoff, torsion=name == "torsion", beyond=SPARE + 1)
    while True:
        modes = build(trial)
        below = np.flatnonzero(_partial_hz(model, modes.name, modes, positions, k) < cutoff)
        if below.size < modes.count or trial >= MAX_BENDING_MODES:
            break
        trial = min(2 * trial, MAX_BENDING_MODES)
    return _kept(modes, max(1, int(below[-1]) + 1 if below.size else 1), cutoff)


#: Modes solved beyond those kept, as guesses for the full 3-D FE solve.
SPARE = 2


def _kept(modes: FamilyModes, keep: int, cutoff: float | None) -> FamilyModes:
    """The first ``keep`` of ``modes``, the rest as spare."""
    return FamilyModes(
        modes.name, modes.shapes[:, :keep], modes.M[:keep], modes.C[:keep], cutoff, spare=modes.shapes[:, keep:]
    )


def _mass_position(m: LumpedMass, z_f: float) -> tuple[float, float, float]:
    """(x, y, z) of a lumped mass, y defaulting to 0 and z to the frame's axis. [m]"""
    y = getattr(m, "y", None)
    z = getattr(m, "z", None)
    return float(m.x), 0.0 if y is None else float(y), z_f if z is None else float(z)


def _require_restrained(positions: FloatArray) -> None:
    """ModelError when the mounts stand on one straight line: a rotation about it moves none of them
    (whatever their inclination), so nothing restrains it."""
    spread = positions - positions.mean(axis=0)
    sizes = np.linalg.svd(spread, compute_uv=False) if positions.shape[0] > 1 else np.zeros(1)
    if sizes.size < 2 or not sizes[1] > 1e-9 * max(float(sizes[0]), 1e-300):
        raise ModelError(
            "nothing restrains a rotation about the line the mounts stand on: every mount is on one straight line; "
            "give them positions off that line (a count = 2 pair at ±y, or entries at different y)",
            key="mounts",
        )


@dataclass(frozen=True)
class _Families:
    """The frame's modes in space that the reduced model keeps (None: the frame rigid in that sense)."""

    vertical: FamilyModes
    lateral: FamilyModes | None
    torsion: FamilyModes | None

    def named(self) -> tuple[tuple[str, FamilyModes], ...]:
        out = (("vertical", self.vertical), ("lateral", self.lateral), ("torsion", self.torsion))
        return tuple((name, family) for name, family in out if family is not None)


def _families(
    machine: Machine, ms: mounted.MountedSet, model: frame3d.Frame3D, positions: FloatArray, stiffnesses: FloatArray
) -> _Families:
    """Each family's free–free modes: the vertical ones (the plane's when every mass is on the axis), the lateral
    and twist ones where the file gives their stiffness, chosen by ``[model] lateral_modes``, ``torsion_modes``."""
    fr, settings = machine.frame, machine.model
    nodes = ms.modes.model.nodes
    lateral = twist = None
    if fr.lateral_bending_stiffness is not None:
        build = lambda n: _lateral_modes(machine, nodes, n)  # noqa: E731
        lateral = _chosen(machine, "lateral", settings.lateral_modes, build, model, positions, stiffnesses)
    if fr.torsional_stiffness is not None:
        build = lambda n: _torsion_modes(machine, nodes, n)  # noqa: E731
        twist = _chosen(machine, "torsion", settings.torsion_modes, build, model, positions, stiffnesses)
    modes = ms.modes
    if all(_mass_position(m, _frame_z(machine))[2] == _frame_z(machine) for m in fr.masses):
        vertical = FamilyModes("vertical", modes.g, modes.M, modes.C)
    else:
        vertical = _kept(_vertical_modes(machine, nodes, modes.count + SPARE), modes.count, None)
    return _Families(vertical, lateral, twist)


#: Highest first lateral or twist mode over the rotor frequency the spatial model holds: its dense solves keep
#: their digits up to a condition number of ~1e13, (f_mode / f_rigid)², and real frames lie below 100.
MAX_ELASTIC_RATIO = 1e5


def _require_elastic_scales(machine: Machine) -> None:
    """Refuse, before any solve, a lateral or torsional stiffness whose first mode floating point cannot hold
    beside the rotor (as :func:`dgvib.model.mounted.require_solvable_scales` does for the vertical one), and
    torsion without inertia: a uniform free frame of the set's length and mean properties gives the scale,
    λ₁ = 4.730 for bending, f_1 = c/(2L) for torsion."""
    fr = machine.frame
    h = np.diff(np.asarray(fr.stations, dtype=float))
    rotor = machine.rotor.speed / 60.0

    def line(key: str) -> int | None:  # the file's key lines, found only for a message (a ms a file otherwise)
        return line_of(machine.source.lines, ("frame", key)) if machine.source else None

    rho = np.broadcast_to(np.asarray(fr.roll_inertia_per_length or [0.0], dtype=float), h.shape)
    if fr.torsional_stiffness is not None and not np.all(rho > 0.0):
        k = int(np.argmin(rho))
        raise ModelError(
            f"section {k} has no roll inertia per length: the frame's twist there has no inertia; give "
            "roll_inertia_per_length > 0 on every section (kg·m²/m about the frame's axis) with torsional_stiffness",
            key="frame.roll_inertia_per_length",
            line=line("roll_inertia_per_length"),
        )
    scales = {
        key: _uniform_first_hz(machine, name)
        for key, name in (("lateral_bending_stiffness", "lateral"), ("torsional_stiffness", "torsion"))
        if getattr(fr, key) is not None
    }
    for key, f1 in scales.items():
        what = "lateral bending" if key.startswith("lateral") else "torsion"
        if np.isfinite(f1) and rotor / mounted.MAX_FREQUENCY_RATIO <= f1 <= MAX_ELASTIC_RATIO * rotor:
            continue
        beyond = "almost no stiffness" if np.isfinite(f1) and f1 < rotor else "a stiffness far too large"
        inertia = "frame.roll_inertia_per_length (kg·m²/m)" if what == "torsion" else "frame.mass_per_length (kg/m)"
        raise ModelError(
            f"the frame's first {what} mode would lie at about {f1:.2g} Hz: {beyond} for a frame of its length and mass; "
            f"check frame.{key} (N·m²) and {inertia}, and their units",
            key=f"frame.{key}",
            line=line(key),
        )


#: Most (physical mounts + lumped masses) × degrees of freedom of the full 3-D model: each such point's map is
#: a row of the model's size, and the solve's flexibility one column per spring (8 bytes each), so this
#: bounds the spatial analysis's memory at about 700 MB (390 MB measured at 2.2e6) (README, "Hostile input and limits").
MAX_SPATIAL_WORK = 4_000_000


def _require_bounded(machine: Machine, model: frame3d.Frame3D, mounts: int) -> None:
    """Refuse a spatial file whose full 3-D model would need more than :data:`MAX_SPATIAL_WORK` (E004)."""
    points = mounts + len(machine.frame.masses)
    if points * model.size > MAX_SPATIAL_WORK:
        raise ModelError(
            f"the spatial model of {mounts} physical mounts and {len(machine.frame.masses)} lumped masses on a frame "
            f"of {model.size} degrees of freedom (its stations, mounts and masses make the mesh) is beyond the "
            f"analysis's bound of {MAX_SPATIAL_WORK:.0e} points × degrees of freedom (about 700 MB): fewer mounts "
            "or stations, or the vertical-plane analysis (no mount y)",
            key="mounts",
        )


def spatial_set(machine: Machine, ms: mounted.MountedSet | None = None) -> SpatialSet:
    """The spatial model of a machine whose every mount has ``y`` (see the module notes): the Ritz projection
    of the full 3-D model (:func:`frame_in_space`) on the rigid-body motions and the families' modes.

    ``ms``: the vertical-plane model of the same machine, for its bending modes and mesh (built when not given).
    """
    _require_elastic_scales(machine)
    ms = ms if ms is not None else mounted.mounted_set(machine)
    mass, centre, inertia = held_mass_properties(machine)
    positions, stiffnesses, eta = mounts_in_space(machine)
    _require_restrained(positions)
    model = frame_in_space(machine, ms.modes.model.nodes)
    _require_bounded(machine, model, positions.shape[0])
    families = _families(machine, ms, model, positions, stiffnesses)
    named = families.named()
    basis = np.hstack([model.rigid_motion(centre), *(model.embed(name, f.shapes) for name, f in named)])
    frame_stiffness = np.concatenate([np.zeros(6), *(f.C for _, f in named)])
    spare = [model.embed(name, f.spare) for name, f in named if f.spare is not None and f.spare.size]
    mr = basis.T @ model.mass_times(basis)
    phi = np.einsum("nas,sj->naj", model.maps(positions), basis)
    if not np.all(np.isfinite(mr)):
        raise ModelError(OVERFLOW.format(what="the mounts' stiffness in space"), key="mounts")
    return SpatialSet(
        mounted=ms,
        mass=mass,
        centre=centre,
        inertia=inertia,
        positions=positions,
        **_stiffness_parts(phi, stiffnesses, eta, frame_stiffness),
        mr=0.5 * (mr + mr.T),
        model=model,
        basis=basis,
        frame_stiffness=frame_stiffness,
        lateral=families.lateral,
        torsion=families.torsion,
        frame_z=_frame_z(machine),
        spare=np.hstack(spare) if spare else np.zeros((model.size, 0)),
        maps=phi,
    )


def _stiffness_parts(
    phi: FloatArray, stiffnesses: FloatArray, eta: FloatArray, frame_stiffness: FloatArray
) -> dict[str, Any]:
    """The parts of a :class:`SpatialSet` the mounts' stiffness makes, from their maps Φ_i, stiffness (n, 3, 3) and
    loss factors: those, and the reduced stiffness, real and damped."""
    per_mount = np.einsum("nai,nab,nbj->nij", phi, stiffnesses, phi)
    k_real = np.diag(frame_stiffness) + per_mount.sum(axis=0)
    if not np.all(np.isfinite(k_real)):
        raise ModelError(OVERFLOW.format(what="the mounts' stiffness in space"), key="mounts")
    return {
        "stiffnesses": stiffnesses,
        "loss_factors": eta,
        "kr_undamped": 0.5 * (k_real + k_real.T),
        "kr": np.diag(frame_stiffness) + np.einsum("n,nij->ij", 1.0 + 1j * eta, per_mount),
    }


def restiffened(ss: SpatialSet, machine: Machine, ms: mounted.MountedSet | None = None) -> SpatialSet:
    """``ss`` with the mounts' dynamic stiffness and loss factors of ``machine`` (the same machine with its
    frequency tables taken at another frequency; ``ms``: its vertical-plane model, :func:`mounted.restiffened`):
    the frame's modes, the basis and the mass stay. Exactly :func:`spatial_set` of that machine with the same mode
    counts, without its eigen-solves."""
    _, stiffnesses, eta = mounts_in_space(machine)
    parts = _stiffness_parts(ss.mount_maps(), stiffnesses, eta, ss.frame_stiffness)
    return replace(ss, mounted=ms if ms is not None else mounted.restiffened(ss.mounted, machine), **parts)


# --- harmonic loads and the forced response in space (docs/model.md §9 "Loads"; issue 14 point 3) ---
#
# Sign conventions (axes of :mod:`dgvib.physics.rigid`: x along the frame, y to port, z up,
# right-handed; amplitudes complex 0-peak, u(t) = Re(u·e^{iωt})):
#
# - Rotor unbalance. ``rotation`` is seen from +x looking toward −x: the viewer's line of sight
#   is −x, so +x points at the viewer and the y–z plane is seen with y to the right and z up
#   (y × z = x toward the eye). Counterclockwise there is the positive sense about +x by the
#   right-hand rule: +y turns toward +z, and +z toward −y. The unbalance vector turning with
#   angular velocity σω about +x (σ = +1 counterclockwise, −1 clockwise) points along
#   R_x(σωt)·e_z = (0, −sin σωt, cos σωt), so F(t) = F0·(0, −σ sin ωt, cos ωt): complex amplitude
#   F0·(0, iσ, 1). The vertical component is real, as the vertical-plane model's F0; the lateral
#   one leads it by 90° counterclockwise (F_y/F_z = +i) and lags it clockwise (−i).
# - Pitch couple (``moment_axis = "pitch"``). The file's M0 is the vertical-plane model's couple
#   (docs/model.md §4.4): it works on the slope dw/dx of the vertical deflection, i.e. it turns
#   +x upward — counterclockwise in the side view with x to the right and z up. A rotation θ_y
#   about +y lowers +x (Δz = −θ_y·(x − x_c)), so this couple is the moment vector −M0·e_y. Its
#   work on the frame's bending is that of −M0 on the section's rotation about y, −Σ g_k'(x)φ_k
#   (the same rotation that moves a point at height h by −h·g'φ along x): Q_φk = +M0·g_k'(x), and
#   the spatial model gives the vertical-plane model's response exactly (tests/test_spatial_loads.py).
# - Yaw couple: the moment vector +M0·e_z (counterclockwise seen from above, +x toward +y); the
#   vertical bending modes have no rotation about z, so it does no work on them.
# - Torque (roll moment about the shaft axis): the moment vector +T·e_x (right-hand rule about +x,
#   i.e. counterclockwise seen from +x, as ``rotation``); a couple is a free vector, so the shaft's
#   height does not enter, and vertical bending has no rotation about x.

#: Which load a :class:`SpatialLoad` is.
SpatialKind = Literal["unbalance", "force", "pitch", "yaw", "torque"]


@dataclass(frozen=True)
class SpatialLoad:
    """One harmonic load of the spatial model at one shaft speed.

    harmonic: the load as the vertical-plane model describes it (frequency and speed law; a torque
    or a yaw couple is a ``"moment"`` there); frequency_hz [Hz] and amplitude (F0 = U·ω² [N], a
    force [N] or a couple [N·m], 0-peak) at the speed; point [m] (3,) where it acts; force [N] and
    couple [N·m] (3,), complex, the physical load in global axes; q (6 + N,) its generalised load.
    """

    name: str
    kind: SpatialKind
    harmonic: mounted.Harmonic
    frequency_hz: float
    amplitude: float
    point: FloatArray
    force: ComplexArray
    couple: ComplexArray
    q: ComplexArray

    def moment_about(self, centre: ArrayLike) -> ComplexArray:
        """Moment of the load about ``centre`` [m]: (r − c) × F + M. [N·m]"""
        d = self.point - np.asarray(centre, dtype=float)
        return np.asarray(np.cross(d, self.force) + self.couple, dtype=complex)


def point_maps(ss: SpatialSet, points: ArrayLike) -> FloatArray:
    """Φ(r) (n, 3, 6 + N + L + T) at any points of the set: q → the point's displacement (the mounts' map)."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    return np.asarray(np.einsum("nas,sj->naj", ss.model.maps(p), ss.basis))


def rotation_map(ss: SpatialSet, x: float) -> FloatArray:
    """R(x) (3, 6 + N + L + T): q → the small rotation of the frame's section at x, (θ_x + Σ θ_k(x)τ_k,
    θ_y − Σ g_k'(x)φ_k, θ_z + Σ h_k'(x)ψ_k).

    The bending part about y is the rotation −dw/dx behind the longitudinal term −(z − z_f)·g'(x)·φ of a
    point above the axis; about z, +dv/dx behind −y·h'(x)·ψ.
    """
    return np.asarray(ss.model.rotations([float(x)])[0] @ ss.basis)


def load_vector(
    ss: SpatialSet, point: ArrayLike, force: ArrayLike, couple: ArrayLike = (0.0, 0.0, 0.0)
) -> ComplexArray:
    """Generalised load of a force F at ``point`` and a couple M at the same section, by virtual work:
    Q = Φ(r)ᵀ F + R(x)ᵀ M (:func:`point_maps`, :func:`rotation_map`). [N, N·m], shape (6 + N + L + T,)"""
    return load_vectors(ss, np.atleast_2d(point), np.atleast_2d(force), np.atleast_2d(couple))[0]


def load_vectors(ss: SpatialSet, points: ArrayLike, forces: ArrayLike, couples: ArrayLike) -> ComplexArray:
    """:func:`load_vector` of many loads at once, points (k, 3) [m], forces and couples (k, 3): one pass over the
    model's maps. [N, N·m], shape (k, 6 + N + L + T)"""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    f = np.asarray(forces, dtype=complex).reshape(-1, 3)
    m = np.asarray(couples, dtype=complex).reshape(-1, 3)
    turns = np.einsum("nas,sj->naj", ss.model.rotations(p[:, 0]), ss.basis)
    return np.asarray(np.einsum("naj,na->nj", point_maps(ss, p), f) + np.einsum("naj,na->nj", turns, m))


def shaft_position(machine: Machine) -> FloatArray:
    """(x_r, y_s, z_s) of the shaft at the rotor: y default 0, z default the frame's axis. [m]"""
    r = machine.rotor
    return np.array([float(r.x), 0.0 if r.y is None else float(r.y), _frame_z(machine) if r.z is None else float(r.z)])


def rotation_sign(machine: Machine) -> float:
    """σ = +1 for a rotor turning counterclockwise seen from +x toward −x (positive about +x), −1 clockwise."""
    return 1.0 if machine.rotor.rotation == "counterclockwise" else -1.0


def spatial_harmonics(machine: Machine) -> tuple[tuple[mounted.Harmonic, SpatialKind], ...]:
    """Every harmonic load of the spatial analysis with its kind: the rotor unbalance first, then every
    ``[[excitations]]`` entry with a force, couple (pitch or yaw) or torque, in file order.

    The rotor and the force and pitch-couple entries are those of :func:`mounted.harmonics`; a yaw
    couple and a torque (loads of the spatial analysis only) are ``"moment"`` harmonics here, a torque
    at its x or the rotor's.
    """
    out: list[tuple[mounted.Harmonic, SpatialKind]] = [(mounted.rotor_harmonic(machine), "unbalance")]
    for i, e in enumerate(machine.excitations):
        if e.force is not None:
            kind: SpatialKind = "force"
            amplitude, x, key = float(e.force), float(e.x or 0.0), "force"
        elif e.moment is not None:
            kind = "yaw" if e.moment_axis == "yaw" else "pitch"
            amplitude, x, key = float(e.moment), float(e.x or 0.0), "moment"
        elif e.torque is not None:
            kind = "torque"
            amplitude, x, key = float(e.torque), float(machine.rotor.x if e.x is None else e.x), "torque"
        else:
            continue
        vertical_kind: mounted.Kind = "force" if kind == "force" else "moment"
        harmonic = mounted.Harmonic(
            e.name, vertical_kind, amplitude, x, e.order, e.frequency, e.speed_law, key=("excitations", i, key)
        )
        out.append((harmonic, kind))
    return tuple(out)


def spatial_loads(machine: Machine, ss: SpatialSet, rpm: float | None = None) -> tuple[SpatialLoad, ...]:
    """The harmonic loads of the spatial model at shaft speed ``rpm`` (default: rated), in the order of
    :func:`spatial_harmonics`, each with its generalised load Q (docs/model.md §4.1, §4.4, §9 "Loads").

    The amplitude is that at the rated speed scaled by the load's speed law (the unbalance as U·ω²),
    the frequency ``order`` × the shaft's or the fixed one (:meth:`mounted.Harmonic.frequency_at`).
    Unbalance: F0·(0, iσ, 1) at the shaft (:func:`shaft_position`, :func:`rotation_sign`); force:
    (0, 0, F) at (x, 0, z_f); couples and torque as the notes above this function state.
    """
    n = machine.rotor.speed if rpm is None else float(rpm)
    z_f = ss.frame_z
    parts: list[tuple[mounted.Harmonic, SpatialKind, float, FloatArray, ComplexArray, ComplexArray]] = []
    for harmonic, kind in spatial_harmonics(machine):
        amplitude = float(harmonic.load_at(n, machine.rotor.speed))
        force = np.zeros(3, dtype=complex)
        couple = np.zeros(3, dtype=complex)
        if kind == "unbalance":
            point = shaft_position(machine)
            force[1], force[2] = 1j * rotation_sign(machine) * amplitude, amplitude
        else:
            point = np.array([harmonic.x, 0.0, z_f])
            if kind == "force":
                force[2] = amplitude
            elif kind == "pitch":
                couple[1] = -amplitude  # the vertical-plane model's couple: +x up (see the notes above)
            elif kind == "yaw":
                couple[2] = amplitude
            else:
                point = np.array([harmonic.x, *shaft_position(machine)[1:]])
                couple[0] = amplitude
        parts.append((harmonic, kind, amplitude, point, force, couple))
    q = load_vectors(ss, [p[3] for p in parts], [p[4] for p in parts], [p[5] for p in parts])
    return tuple(
        SpatialLoad(
            name=harmonic.name,
            kind=kind,
            harmonic=harmonic,
            frequency_hz=float(harmonic.frequency_at(n)),
            amplitude=amplitude,
            point=point,
            force=force,
            couple=couple,
            q=q[i],
        )
        for i, (harmonic, kind, amplitude, point, force, couple) in enumerate(parts)
    )


def dynamic_stiffness(machine: Machine, ss: SpatialSet) -> ComplexArray:
    """The complex stiffness the forced response uses: ``ss.kr`` (mounts k_i(1 + iη_i)) with the
    frame's structural damping, every mode's stiffness C_k(1 + iη_frame) in each family (docs/model.md
    §4.2, as the vertical-plane model). [N/m, N, N·m]"""
    return np.asarray(ss.kr + np.diag(1j * float(machine.frame.loss_factor) * ss.frame_stiffness), dtype=complex)


#: Condition number of the mass-scaled dynamic stiffness from which the system counts as singular (§4.2).
SINGULAR = 1e13


def solve_amplitudes(
    ss: SpatialSet, stiffness: ArrayLike, omega: float, q: ArrayLike, name: str = "the load"
) -> ComplexArray:
    """A of (K − ω²M)·A = Q by a dense complex solve. [m, rad]

    Raises
    ------
    ModelError
        When the dynamic stiffness is singular at ω (no damping at a natural frequency), judged like
        the vertical-plane model on the mass-scaled matrix (condition number ≥ :data:`SINGULAR`).
    """
    dyn = np.asarray(stiffness, dtype=complex) - float(omega) ** 2 * ss.mr
    d = 1.0 / np.sqrt(np.diagonal(ss.mr))
    cond = float(np.linalg.cond(d[:, None] * dyn * d[None, :]))
    if not (np.isfinite(cond) and cond < SINGULAR):
        raise ModelError(
            f"the spatial response to {name} at {omega / (2.0 * math.pi):g} Hz cannot be solved (condition number "
            f"{cond:.2g}): an undamped resonance (give the mounts a loss_factor), or stiffnesses and positions so far "
            "apart in magnitude that the model loses its digits (check mounts' stiffness_lateral, "
            "stiffness_longitudinal, y and z, and their units)",
            key="mounts",
        )
    return np.asarray(np.linalg.solve(dyn, np.asarray(q, dtype=complex)), dtype=complex)


@dataclass(frozen=True)
class SpatialResponse:
    """The steady-state response to one harmonic load (complex, 0-peak).

    amplitudes (6 + N,) [m, rad]; mount_forces (n, 3) [N]: the dynamic force k_i(1 + iη_i)·Φ_i·A that
    each physical mount passes to its seating, global x, y, z; net_force (3,) [N] their sum and
    net_moment (3,) [N·m] Σ d_i × F_i about the centre of mass (d_i = r_i − C); mount_displacements
    (n, 3) [m] Φ_i·A; largest_vertical and largest_lateral [m]: the largest |z| and |y| of those.
    """

    load: SpatialLoad
    amplitudes: ComplexArray
    mount_forces: ComplexArray
    net_force: ComplexArray
    net_moment: ComplexArray
    mount_displacements: ComplexArray
    largest_vertical: float
    largest_lateral: float


def respond(ss: SpatialSet, stiffness: ArrayLike, load: SpatialLoad, omega: float | None = None) -> SpatialResponse:
    """The response of ``ss`` to ``load`` at ω [rad/s] (default: the load's own frequency; 0: static),
    with the complex ``stiffness`` (:func:`dynamic_stiffness`)."""
    w = 2.0 * math.pi * load.frequency_hz if omega is None else float(omega)
    a = solve_amplitudes(ss, stiffness, w, load.q, load.name)
    moved = np.einsum("nij,j->ni", ss.mount_maps(), a)
    forces = np.einsum("n,nij,nj->ni", 1.0 + 1j * ss.loss_factors, ss.stiffnesses, moved)
    return SpatialResponse(
        load=load,
        amplitudes=a,
        mount_forces=forces,
        net_force=forces.sum(axis=0),
        net_moment=np.cross(ss.positions - ss.centre, forces).sum(axis=0),
        mount_displacements=moved,
        largest_vertical=float(np.max(np.abs(moved[:, 2]))),
        largest_lateral=float(np.max(np.abs(moved[:, 1]))),
    )


@dataclass(frozen=True)
class SpatialForcedResponse:
    """Every harmonic load's response at one shaft speed, and the totals.

    The loads have their own frequencies (and, within one coherent group, a fixed but unknown phase
    to each other), so the totals are overall r.m.s. values by the one rule for combining harmonics
    (:func:`dgvib.physics.response.overall_rms`, docs/model.md §4.5), not phasor sums.
    """

    rpm: float
    responses: tuple[SpatialResponse, ...]

    @property
    def amplitudes(self) -> ComplexArray:
        """Per load (rows), the amplitudes A (6 + N). [m, rad]"""
        return np.stack([r.amplitudes for r in self.responses])

    def _rms(self, values: ArrayLike) -> FloatArray:
        f = np.array([r.load.frequency_hz for r in self.responses])
        groups = mounted.coherent_groups([r.load.harmonic for r in self.responses])
        return response.overall_rms(values, f, groups)

    @property
    def mount_forces_rms(self) -> FloatArray:
        """Overall r.m.s. force of every physical mount in x, y, z, (n, 3). [N]"""
        return self._rms(np.stack([r.mount_forces for r in self.responses]))

    @property
    def net_force_rms(self) -> FloatArray:
        """Overall r.m.s. of the net force into the seating in x, y, z. [N]"""
        return self._rms(np.stack([r.net_force for r in self.responses]))

    @property
    def net_moment_rms(self) -> FloatArray:
        """Overall r.m.s. of the net moment into the seating about the centre of mass. [N·m]"""
        return self._rms(np.stack([r.net_moment for r in self.responses]))

    @property
    def largest_vertical_rms(self) -> float:
        """The largest overall r.m.s. vertical displacement at the mount positions. [m]"""
        return float(np.max(self._rms(np.stack([r.mount_displacements[:, 2] for r in self.responses]))))

    @property
    def largest_lateral_rms(self) -> float:
        """The largest overall r.m.s. lateral displacement at the mount positions. [m]"""
        return float(np.max(self._rms(np.stack([r.mount_displacements[:, 1] for r in self.responses]))))


def spatial_response(
    machine: Machine,
    ss: SpatialSet,
    rpm: float | None = None,
    at: Callable[[float], SpatialSet] | None = None,
) -> SpatialForcedResponse:
    """The forced response of the spatial model to every harmonic load at shaft speed ``rpm`` (default:
    rated): (K − ω²M)·A = Q per load (:func:`spatial_loads`, :func:`dynamic_stiffness`); ``at(f)``: the model
    with the mounts' stiffness at a load's frequency f [Hz] (frequency tables; default ``ss`` for every load).

    Raises
    ------
    ModelError
        At an undamped resonance of any load (:func:`solve_amplitudes`).
    """
    n = machine.rotor.speed if rpm is None else float(rpm)
    if at is None:
        k = dynamic_stiffness(machine, ss)
        return SpatialForcedResponse(n, tuple(respond(ss, k, load) for load in spatial_loads(machine, ss, n)))
    out = []
    for load in spatial_loads(machine, ss, n):
        own = at(load.frequency_hz)
        out.append(respond(own, dynamic_stiffness(machine, own), load))
    return SpatialForcedResponse(n, tuple(out))


# --- statics in space (docs/model.md §10 "In space"; issue 14 point 3) ---


@dataclass(frozen=True)
class PhysicalMounts:
    """Every physical mount in the order of :func:`mounts_in_space`: its ``[[mounts]]`` entry (index),
    its name ("M1 port" / "M1 starboard" for a pair at ±y, else the entry's) and its inclination [rad]."""

    entries: tuple[int, ...]
    names: tuple[str, ...]
    inclinations: FloatArray


def physical_mounts(machine: Machine) -> PhysicalMounts:
    """The physical mounts behind :func:`mounts_in_space`: a ``count = 2`` entry is a pair at +|y|
    (port, inclined +θ) and −|y| (starboard, −θ)."""
    entries: list[int] = []
    names: list[str] = []
    theta: list[float] = []
    for i, m in enumerate(machine.mounts):
        _, turned, sides = entry_mounts(m)
        entries += [i] * len(sides)
        names += [f"{m.name}{side}" for side in sides]
        theta += [float(t) for t in turned]
    seen: dict[str, int] = {}
    for entry, name in zip(entries, names):
        if seen.setdefault(name, entry) != entry:
            raise ModelError(
                f"two mounts would both be called {name!r} (a pair's port or starboard mount and another entry); "
                "rename one",
                key=f"mounts[{entry}].name",
            )
    return PhysicalMounts(tuple(entries), tuple(names), np.asarray(theta, dtype=float))


@dataclass(frozen=True)
class StaticCase:
    """The set at rest under one static load, as a rigid body on the mounts' static stiffnesses.

    q (6,): the motion of the centre of mass (u_x, u_y, u_z [m], θ_x, θ_y, θ_z [rad]); for every
    physical mount, in its own axes (longitudinal, lateral, compression): loads [N], the force the
    set puts on the mount, and deflections [m], compression positive along the third axis and the
    mount's top displaced along its own x and y in the first two; vertical [m] (n,): each mount's
    downward deflection in global z (its level).
    """

    name: str
    q: FloatArray
    loads: FloatArray
    deflections: FloatArray
    vertical: FloatArray
    #: A peak case (judged against max_load), and its index in ``[[load_cases]]`` (None: gravity, class rules).
    peak: bool = False
    entry: int | None = None
    #: What loads the set, in words, and the torque reaction as a multiple of the rated torque.
    definition: str = "gravity alone"
    torque: float = 0.0


def static_stiffnesses(machine: Machine, ss: SpatialSet) -> FloatArray | None:
    """The static global 3×3 stiffness of every physical mount [N/m], (n, 3, 3): the dynamic one scaled
    by the entry's static_stiffness / stiffness (one ratio for the three axes); None when an entry has
    no static_stiffness (as the vertical-plane statics)."""
    ratios: list[float] = []
    for m in machine.mounts:
        k = scalar(m.stiffness)
        if m.static_stiffness is None or not k:
            return None
        ratios.append(float(m.static_stiffness) / k)
    per_mount = np.asarray([ratios[i] for i in physical_mounts(machine).entries])
    return np.asarray(per_mount[:, None, None] * ss.stiffnesses, dtype=float)


def rated_torque(machine: Machine) -> float | None:
    """T = P/ω of the rated power at the rated speed [N·m] (``[machine] power`` in kW), None without a power."""
    power = machine.machine.power
    if power is None:
        return None
    return float(power) * 1e3 / (2.0 * math.pi * machine.rotor.speed / 60.0)


def _static_motion(k6: FloatArray, load: FloatArray) -> FloatArray:
    """q of K_s·q = Q, refused (ModelError) when K_s is singular or so ill-conditioned that q has no digits."""
    try:
        q = rigid.static_deflection(k6, load)
    except np.linalg.LinAlgError:
        raise ModelError(
            "the static equilibrium in space cannot be solved: the mounts' static stiffness hardly restrains one "
            "motion of the set (check static_stiffness and the mounts' positions) or spans magnitudes floating "
            "point cannot hold",
            key="mounts",
        ) from None
    if not np.all(np.isfinite(q)):
        raise ModelError(OVERFLOW.format(what="the static equilibrium in space"), key="mounts")
    return np.asarray(q, dtype=float)


def static_cases(machine: Machine, ss: SpatialSet) -> tuple[StaticCase, ...]:
    """Every load case of :func:`dgvib.model.loadcases.case_specs` (gravity first); empty when an entry has
    no static_stiffness.

    The torque reaction is that of the engine's block, −σ·T about +x (opposite the shaft's sense of
    rotation, :func:`rotation_sign`). On one rigid common frame the generator's stator takes +σ·T and
    the two cancel; the case then bounds the roll a real frame's torsion passes to the mounts from
    above, as mount makers take it.
    """
    k_static = static_stiffnesses(machine, ss)
    if k_static is None:
        return ()
    ones = np.ones(ss.positions.shape[0])
    k6 = rigid.stiffness_matrix(ss.positions, k_static, ones, ss.centre)
    specs, loads = loadcases.case_loads(machine, ss.mass, ss.centre, ss.inertia, torque_reaction(machine))
    axes = rigid.rotation_about_x(physical_mounts(machine).inclinations)
    out = []
    for spec, load in zip(specs, loads):
        q = _static_motion(k6, load)
        moved = rigid.mount_deflections(q, ss.positions, ss.centre)
        forces = rigid.mount_forces(q, ss.positions, k_static, ss.centre)
        # In the mount's own axes; compression is the top moving down its third axis.
        local_moved = np.einsum("nji,nj->ni", axes, moved) * np.array([1.0, 1.0, -1.0])
        local_forces = np.einsum("nji,nj->ni", axes, forces) * np.array([1.0, 1.0, -1.0])
        out.append(
            StaticCase(
                spec.name,
                q,
                local_forces,
                local_moved,
                -moved[:, 2],
                spec.peak,
                spec.entry,
                loadcases.describe(spec),
                spec.torque,
            )
        )
    return tuple(out)


def torque_reaction(machine: Machine) -> float:
    """The rated torque's reaction about +x, −σ·P/ω [N·m]; 0 without ``[machine] power``."""
    torque = rated_torque(machine)
    return 0.0 if torque is None else -rotation_sign(machine) * torque


# --- the response in space over a range of speeds (issue 15 point 4: the sweep) ---


@dataclass(frozen=True)
class SpatialSweep:
    """The spatial model's damped response over speed: overall r.m.s. over every load at each speed.

    rpm (S,); largest_vertical, largest_lateral (S,) [m]: the largest vertical and lateral motion at a
    mount; largest_mount_force (S,) [N]: the largest force vector's length a mount passes to its seating;
    net_force (S, 3) [N] and net_moment (S, 3) [N·m, about the centre of mass] into the seating; modes:
    the coupled modes' names and frequencies [Hz].
    """

    rpm: FloatArray
    largest_vertical: FloatArray
    largest_lateral: FloatArray
    largest_mount_force: FloatArray
    net_force: FloatArray
    net_moment: FloatArray
    mode_names: tuple[str, ...]
    natural_frequencies: FloatArray


#: Working memory of one block of speeds in :func:`spatial_sweep`. [bytes]
SWEEP_BLOCK_BYTES = 32 * 2**20


def spatial_sweep(
    machine: Machine,
    ss: SpatialSet,
    rpm: ArrayLike,
    over: Callable[[FloatArray], tuple[ComplexArray, ComplexArray]] | None = None,
    natural_hz: FloatArray | None = None,
) -> SpatialSweep:
    """The response in space at every shaft speed of ``rpm``: (K(1 + iη) − ω²M)·A = Q(n) per load, each load's Q
    its pattern at rated speed (:func:`spatial_loads`) times its speed law, combined over loads by the one rule
    (:func:`dgvib.physics.response.overall_rms`), in blocks of speeds whose working memory is about
    :data:`SWEEP_BLOCK_BYTES`, the batched solves of numpy. ``over(f)``: the reduced stiffness and the mounts'
    springs at each load frequency f [Hz] (the mounts' tables over frequency,
    :class:`dgvib.model.over_frequency.SpaceOverFrequency`), and ``natural_hz`` the coupled modes' frequencies
    to report (default: ``ss``'s).

    Raises
    ------
    ModelError
        When the response overflows floating point (values far outside engineering magnitudes).
    """
    n = np.asarray(rpm, dtype=float).ravel()
    rated = machine.rotor.speed
    loads = spatial_loads(machine, ss, rated)
    k = dynamic_stiffness(machine, ss)
    phi = ss.mount_maps()
    springs = (1.0 + 1j * ss.loss_factors)[:, None, None] * ss.stiffnesses
    arms = ss.positions - ss.centre
    groups = mounted.coherent_groups([ld.harmonic for ld in loads])
    size = ss.mr.shape[0]
    # With tables, each speed has its own stiffness and springs: twice the matrix, and the springs.
    tables = 0 if over is None else size * size + 9 * phi.shape[0]
    per_speed = len(loads) * (size * size + 8 * phi.shape[0] * 3 + 12 + tables) * 16
    block = max(1, min(n.size, SWEEP_BLOCK_BYTES // max(per_speed, 1)))
    parts: list[tuple[FloatArray, ...]] = []
    for start in range(0, n.size, block):
        speeds = n[start : start + block]
        f = np.empty((len(loads), speeds.size))
        moved = np.empty((len(loads), speeds.size, *phi.shape[:2]), dtype=complex)
        forces = np.empty_like(moved)
        for h, load in enumerate(loads):
            scale = load.harmonic.load_at(speeds, rated) / load.amplitude if load.amplitude else np.zeros_like(speeds)
            f[h] = load.harmonic.frequency_at(speeds)
            omega2 = (2.0 * math.pi * f[h]) ** 2
            if over is None:
                dyn = k[None, :, :] - omega2[:, None, None] * ss.mr[None, :, :]
            else:
                at_f, springs_at_f = over(f[h])
                dyn = at_f - omega2[:, None, None] * ss.mr[None, :, :]
            amplitudes = np.linalg.solve(dyn, (np.asarray(scale)[:, None] * load.q[None, :])[:, :, None])[:, :, 0]
            moved[h] = np.einsum("naj,sj->sna", phi, amplitudes)
            if over is None:
                forces[h] = np.einsum("nab,snb->sna", springs, moved[h])
            else:
                forces[h] = np.einsum("snab,snb->sna", springs_at_f, moved[h])
        disp_rms = response.overall_rms(moved, f, groups)  # (S, n, 3)
        force_rms = response.overall_rms(forces, f, groups)
        net_force = response.overall_rms(forces.sum(axis=2), f, groups)
        net_moment = response.overall_rms(np.cross(arms[None, None], forces).sum(axis=2), f, groups)
        parts.append(
            (
                disp_rms[:, :, 2].max(axis=1),
                disp_rms[:, :, 1].max(axis=1),
                np.sqrt((force_rms**2).sum(axis=2)).max(axis=1),
                net_force,
                net_moment,
            )
        )
    vertical, lateral, largest_force, net_force, net_moment = (np.concatenate(p) for p in zip(*parts))
    if not all(np.all(np.isfinite(v)) for v in (vertical, lateral, largest_force, net_force, net_moment)):
        raise ModelError(OVERFLOW.format(what="the response in space over speed"), key="mounts")
    return SpatialSweep(
        rpm=n,
        largest_vertical=vertical,
        largest_lateral=lateral,
        largest_mount_force=largest_force,
        net_force=net_force,
        net_moment=net_moment,
        mode_names=ss.coupled.names,
        natural_frequencies=ss.coupled.frequencies_hz if natural_hz is None else natural_hz,
    )
