"""The mounted set as a linear system: N bending modes, harmonic loads, response at any speed.

Orchestration over :mod:`dgvib.physics` (no I/O): turns a validated
:class:`~dgvib.io.machine.Machine` into the reduced model with
``[model] bending_modes`` modes (physics.md §6, :mod:`dgvib.physics.reduced`)
and solves each harmonic load (rotor unbalance, ``[[excitations]]`` forces and
couples) at any shaft speed. ``dgvib check`` evaluates it at the rated speed,
``dgvib sweep`` and the pictures over a speed range.

Positions are file coordinates unless a name says "from the centre of mass";
SI units; amplitudes complex 0-peak, y(x, t) = Re(y(x)·e^{iωt}).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dgvib.analysis.result import ROTOR
from dgvib.errors import InputError, ModelError
from dgvib.io.locate import line_of
from dgvib.io.machine import Machine
from dgvib.physics import frame, modal, reduced, response

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True)
class BendingModes:
    """The frame's first N free–free bending modes and the mass-side constants.

    g: DOF-space shapes, shape (dofs, N), each max|g| = 1 at the nodes and
    g > 0 at the first station; M, C: modal masses [kg] and stiffnesses [N/m];
    m [kg], J [kg·m²] about the centre of mass; m1 [kg], m2 [kg·m] the
    orthogonality residuals of eq. (12) per mode (round-off small).
    """

    model: frame.FrameModel
    g: FloatArray
    M: FloatArray
    C: FloatArray
    m: float
    J: float
    m1: FloatArray
    m2: FloatArray

    @property
    def count(self) -> int:
        """N, the number of bending modes."""
        return int(self.g.shape[1])

    def at(self, x: ArrayLike, derivative: bool = False) -> FloatArray:
        """g_k (or g_k') at positions x, file coordinates; shape (len(x), N). [-] or [1/m]"""
        return self.model.rows(np.atleast_1d(np.asarray(x, dtype=float)), derivative) @ self.g


def bending_modes(
    machine: Machine, points: Sequence[float] | FloatArray, count: int = 1, elements: int = frame.DEFAULT_ELEMENTS
) -> BendingModes:
    """FE model of the machine's frame with nodes at ``points``, and its first ``count`` bending modes.

    Depends on the frame only, not on the mounts' stiffness.

    Raises
    ------
    ModelError
        When the frame's stiffness is numerically singular.
    """
    fr = machine.frame
    fm = frame.frame_model(
        fr.stations,
        fr.mass_per_length,
        fr.bending_stiffness,
        mass_x=[m.x for m in fr.masses],
        mass=[m.mass for m in fr.masses],
        inertia=[m.inertia for m in fr.masses],
        points=np.asarray(points, dtype=float),
        elements=elements,
    )
    try:
        lam, shapes = frame.free_modes(fm, count)
    except np.linalg.LinAlgError:
        raise ModelError(
            "the frame's finite-element stiffness is numerically singular (extreme ratios of section stiffness?)",
            key="frame.bending_stiffness",
        ) from None
    g = np.column_stack([frame.normalise_shape(shapes[:, k]) for k in range(count)])
    mass, r = fm.mass, fm.rigid
    # Modal constants as FE quadratic forms (physics.md §6). C = p_c²·M uses
    # the accurately solved eigenvalue instead of re-forming gᵀKg, which loses
    # digits to the huge element stiffnesses.
    big_m = np.einsum("ik,ij,jk->k", g, mass, g)
    return BendingModes(
        model=fm,
        g=g,
        M=big_m,
        C=lam * big_m,
        m=float(r[:, 0] @ mass @ r[:, 0]),
        J=float(r[:, 1] @ mass @ r[:, 1]),
        m1=r[:, 0] @ mass @ g,
        m2=r[:, 1] @ mass @ g,
    )


def coordinate_names(bending: int) -> tuple[str, ...]:
    """Names of the reduced model's coordinates: bending, bending 2 …, bounce, pitch."""
    return ("bending", *(f"bending {k}" for k in range(2, bending + 1)), "bounce", "pitch")


@dataclass(frozen=True)
class CoupledModes:
    """Natural modes of the undamped reduced model, K_r·a = p²·M_r·a.

    p: ascending [rad/s]; vectors: mass-normalised columns; shares[i, j]: share
    of coordinate i in the kinetic energy of mode j; names: each mode's
    dominant coordinate (:func:`coordinate_names`).
    """

    p: FloatArray
    vectors: FloatArray
    shares: FloatArray
    names: tuple[str, ...]


Kind = Literal["unbalance", "force", "moment"]
SpeedLaw = Literal["unbalance", "constant", "quadratic"]


@dataclass(frozen=True)
class Harmonic:
    """One harmonic load: the rotor unbalance or an ``[[excitations]]`` force or couple.

    amplitude: U [kg·m] for the unbalance (force U·ω²), else the force [N] or
    couple [N·m] at the rated speed; x: where it acts (file coordinates) [m];
    order: multiple of the shaft speed, or None with a fixed ``frequency`` [Hz].
    """

    name: str
    kind: Kind
    amplitude: float
    x: float
    order: float | None
    frequency: float | None
    speed_law: SpeedLaw
    #: Where the load is given in the machine file, for messages.
    key: tuple[str | int, ...] = ("rotor",)

    @property
    def where(self) -> str:
        """The key as messages name it: ``rotor`` or ``excitations[2].moment``."""
        return "".join(f"[{k}]" if isinstance(k, int) else ("." if i else "") + k for i, k in enumerate(self.key))

    def frequency_at(self, rpm: ArrayLike) -> FloatArray:
        """Frequency of the load at shaft speeds ``rpm``. [Hz]"""
        n = np.asarray(rpm, dtype=float)
        if self.order is None:
            return np.full(n.shape, float(self.frequency or 0.0))
        return self.order * n / 60.0

    def load_at(self, rpm: ArrayLike, rated_rpm: float) -> FloatArray:
        """Force [N] or couple [N·m] amplitude at shaft speeds ``rpm``."""
        n = np.asarray(rpm, dtype=float)
        if self.speed_law == "unbalance":
            return np.asarray(response.unbalance_force(self.amplitude, 2.0 * np.pi * self.frequency_at(n)), dtype=float)
        if self.speed_law == "quadratic":
            return self.amplitude * (n / rated_rpm) ** 2
        return np.full(n.shape, self.amplitude)


def rotor_harmonic(machine: Machine) -> tuple[Harmonic, str]:
    """The rotor unbalance as a harmonic, and how its unbalance was obtained (for the report)."""
    rotor = machine.rotor
    if rotor.unbalance is not None:
        unbalance = rotor.unbalance
        basis = f"unbalance U = {rotor.unbalance:g} kg·m (given)"
    else:
        omega = float(response.circular_frequency(rotor.speed))
        grade = (
            float(rotor.balance_grade)
            if rotor.balance_grade is not None
            else response.default_balance_grade(rotor.speed)
        )
        unbalance = float(response.grade_unbalance(float(rotor.mass or 0.0), grade * 1e-3, omega))
        given = (
            ""
            if rotor.balance_grade is not None
            else " (assumed: no balance_grade given; ISO 21940-11 default for generators at this speed)"
        )
        basis = f"ISO 21940-11 G {grade:g}{given} on a {rotor.mass:g} kg rotor at {rotor.speed:g} rpm: U = {unbalance:.4g} kg·m"
    return Harmonic(ROTOR, "unbalance", unbalance, rotor.x, 1.0, None, "unbalance"), basis


def harmonics(machine: Machine) -> tuple[Harmonic, ...]:
    """Every harmonic load: the rotor unbalance first, then the loaded ``[[excitations]]`` in file order."""
    out = [rotor_harmonic(machine)[0]]
    for i, e in enumerate(machine.excitations):
        if not e.loaded:
            continue
        kind: Kind = "force" if e.force is not None else "moment"
        out.append(
            Harmonic(
                e.name,
                kind,
                float(e.force or e.moment or 0.0),
                float(e.x or 0.0),
                e.order,
                e.frequency,
                e.speed_law,
                key=("excitations", i, kind),
            )
        )
    return tuple(out)


@dataclass(frozen=True)
class MountedSet:
    """The reduced model of one machine with N bending modes, ready to solve harmonic loads.

    kr: damped reduced stiffness (C_i(1 + iη_i)), kr_undamped: real, mr: mass,
    all of dimension N + 2; mount_stiffness: complex stiffness of ONE mount of
    each entry [N/m]; counts: mounts per entry.
    """

    modes: BendingModes
    mount_x: FloatArray
    counts: FloatArray
    mount_stiffness: ComplexArray
    kr: ComplexArray
    kr_undamped: FloatArray
    mr: FloatArray
    harmonics: tuple[Harmonic, ...]
    rated_rpm: float

    @cached_property
    def coupled(self) -> CoupledModes:
        """The coupled natural modes, solved once.

        Raises
        ------
        ModelError
            When the reduced stiffness is not positive definite.
        """
        try:
            p, vectors = reduced.natural_frequencies(self.kr_undamped, self.mr)
        except np.linalg.LinAlgError:
            raise ModelError(
                "the reduced stiffness matrix is not positive definite: the mounts do not hold the frame", key="mounts"
            ) from None
        shares = modal.kinetic_energy_shares(vectors, self.mr)
        coordinates = coordinate_names(self.modes.count)
        names = tuple(coordinates[int(np.argmax(shares[:, j]))] for j in range(p.size))
        return CoupledModes(p, vectors, shares, names)

    @property
    def centre_of_mass(self) -> float:
        """Centre of mass, file coordinates. [m]"""
        return self.modes.model.centre_of_mass

    def rows(self, x: ArrayLike) -> FloatArray:
        """ψ(x) = (g_1 … g_N, 1, x − x_c) at positions x (file coordinates); shape (len(x), N + 2)."""
        xx = np.atleast_1d(np.asarray(x, dtype=float))
        return reduced.coordinates(self.modes.at(xx), xx - self.centre_of_mass)

    def load(self, harmonic: Harmonic, rpm: ArrayLike) -> FloatArray:
        """Generalised force of a harmonic at shaft speeds ``rpm``; shape (len(rpm), N + 2)."""
        amplitude = harmonic.load_at(np.atleast_1d(np.asarray(rpm, dtype=float)), self.rated_rpm)
        if harmonic.kind == "moment":
            q = reduced.moment_load(amplitude, reduced.slopes(self.modes.at([harmonic.x], derivative=True))[0])
        else:
            q = reduced.force_load(amplitude, self.rows([harmonic.x])[0])
        return np.asarray(q, dtype=float)

    def amplitudes(self, harmonic: Harmonic, rpm: ArrayLike) -> ComplexArray:
        """Generalised amplitudes (φ_1 … φ_N, y_c, α) of one harmonic at shaft speeds ``rpm``.

        Shape (len(rpm), N + 2); NaN where the undamped system is at resonance.
        """
        n = np.atleast_1d(np.asarray(rpm, dtype=float))
        omega = 2.0 * np.pi * harmonic.frequency_at(n)
        return reduced.harmonic_amplitudes(self.kr, self.mr, omega, self.load(harmonic, n))

    def deflection(self, amplitudes: ArrayLike, x: ArrayLike) -> ComplexArray:
        """Complex deflection at positions x (file coordinates); shape (..., len(x)). [m]"""
        return np.asarray(np.asarray(amplitudes) @ self.rows(x).T, dtype=complex)

    def mount_forces(self, amplitudes: ArrayLike) -> ComplexArray:
        """Dynamic force in ONE mount of each entry, C_i(1 + iη_i)·y(x_i); shape (..., mounts). [N]"""
        return self.mount_stiffness * self.deflection(amplitudes, self.mount_x)

    def hull_force(self, amplitudes: ArrayLike) -> ComplexArray:
        """Net vertical force into the hull, Σ count_i·C_i(1 + iη_i)·y(x_i). [N]"""
        return np.asarray(self.mount_forces(amplitudes) @ self.counts)


def mounted_set(machine: Machine, elements: int = frame.DEFAULT_ELEMENTS, bending: int | None = None) -> MountedSet:
    """The reduced model of ``machine`` with ``bending`` modes (default: ``[model] bending_modes``).

    Raises
    ------
    InputError
        When a mount has no stiffness yet (a group left to ``dgvib select``).
    """
    mounts = machine.mounts
    for i, m in enumerate(mounts):
        if m.stiffness is None:
            raise InputError(
                f"no stiffness: group {m.group!r} is to be chosen from a catalogue with `dgvib select --write`",
                key=f"mounts[{i}].stiffness",
                line=line_of(machine.source.lines, ("mounts", i)) if machine.source else None,
            )
    loads = harmonics(machine)
    x_mount = np.array([m.x for m in mounts])
    counts = np.array([m.count for m in mounts], dtype=float)
    per_mount = response.complex_stiffness([float(m.stiffness or 0.0) for m in mounts], [m.loss_factor for m in mounts])
    modes = bending_modes(machine, [*x_mount, *(h.x for h in loads)], bending or machine.model.bending_modes, elements)
    psi = reduced.coordinates(modes.at(x_mount), x_mount - modes.model.centre_of_mass)
    return MountedSet(
        modes=modes,
        mount_x=x_mount,
        counts=counts,
        mount_stiffness=per_mount,
        kr=np.asarray(reduced.reduced_stiffness(modes.C, psi, per_mount * counts), dtype=complex),
        kr_undamped=np.asarray(reduced.reduced_stiffness(modes.C, psi, per_mount.real * counts), dtype=float),
        mr=reduced.reduced_mass(modes.M, modes.m, modes.J),
        harmonics=loads,
        rated_rpm=machine.rotor.speed,
    )


def frame_points(nodes: FloatArray, per_element: int = 4) -> FloatArray:
    """The FE nodes and ``per_element − 1`` points inside each element: where "largest along the frame" looks. [m]"""
    s = np.linspace(0.0, 1.0, per_element + 1)[:-1]
    inner = (nodes[:-1, None] + s[None, :] * np.diff(nodes)[:, None]).ravel()
    return np.append(inner, nodes[-1])


def locations(machine: Machine) -> tuple[tuple[str, float], ...]:
    """Where the response is reported: the frame's ends and every mount, as (name, x [m])."""
    fr = machine.frame
    return (
        (f"frame end x = {fr.stations[0]:g} m", fr.stations[0]),
        *((m.name, m.x) for m in machine.mounts),
        (f"frame end x = {fr.stations[-1]:g} m", fr.stations[-1]),
    )


def overall_rms(amplitudes: ArrayLike, frequencies_hz: ArrayLike, derivative: int = 0) -> FloatArray:
    """Overall r.m.s. over harmonics of 0-peak amplitudes, or of their velocity or acceleration.

    Harmonics at one frequency are added in magnitude first: their phases are
    not known, so this is the worst case. Distinct frequencies then combine as
    sqrt(Σ A²/2) (:func:`dgvib.standards.iso8528.overall_rms`, which this
    extends to coinciding and zero frequencies: a sweep starts at standstill).

    Parameters
    ----------
    amplitudes : array_like, shape (harmonics, ...)
        Complex or real 0-peak displacement amplitudes. [m]
    frequencies_hz : array_like, shape (harmonics,)
        Frequency of each harmonic (positive). [Hz]
    derivative : int
        0 displacement [m], 1 velocity [m/s], 2 acceleration [m/s²].
    """
    a = np.abs(np.asarray(amplitudes))
    f = np.asarray(frequencies_hz, dtype=float)
    _, first, which = np.unique(np.round(f, 9), return_index=True, return_inverse=True)
    summed = np.zeros((first.size, *a.shape[1:]))
    np.add.at(summed, which, a)
    scale = (2.0 * np.pi * f[first]) ** derivative
    summed *= scale.reshape(-1, *([1] * (a.ndim - 1)))
    return np.asarray(np.sqrt(np.sum(summed * summed, axis=0) / 2.0), dtype=float)
