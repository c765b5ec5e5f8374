"""The mounted set as a linear system: N bending modes, harmonic loads, response at any speed.

Orchestration over :mod:`dgvib.physics` (no I/O): turns a validated
:class:`~dgvib.io.machine.Machine` into the reduced model with
``[model] bending_modes`` modes (docs/model.md §3.5, §6; :mod:`dgvib.physics.reduced`)
and solves each harmonic load (rotor unbalance, ``[[excitations]]`` forces and
couples) at any shaft speed. ``dgvib check`` evaluates it at the rated speed,
``dgvib sweep`` and the pictures over a speed range.

Positions are file coordinates unless a name says "from the centre of mass";
SI units; amplitudes complex 0-peak, y(x, t) = Re(y(x)·e^{iωt}).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dgvib.errors import InputError, ModelError
from dgvib.io.locate import line_of
from dgvib.io.machine import MAX_BENDING_MODES, ROTOR, Machine, scalar
from dgvib.physics import criteria, frame, modal, reduced, response
from dgvib.standards import iso21940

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
        return self.model.interpolate(self.g, np.atleast_1d(np.asarray(x, dtype=float)), derivative)

    def first(self, count: int) -> BendingModes:
        """The first ``count`` of these modes."""
        return replace(
            self, g=self.g[:, :count], M=self.M[:count], C=self.C[:count], m1=self.m1[:count], m2=self.m2[:count]
        )

    def mounted_frequencies(self, mount_x: ArrayLike, stiffness: ArrayLike) -> FloatArray:
        """Each mode's partial frequency on the mounts, eq. (20) per mode: √((C_k + Σ C_i g_k(x_i)²)/M_k). [rad/s]

        ``stiffness``: total (count × one mount) real stiffness at each position [N/m].
        """
        g = self.at(mount_x)
        return np.asarray(np.sqrt((self.C + np.asarray(stiffness, dtype=float) @ (g * g)) / self.M))


def bending_modes(
    machine: Machine, points: Sequence[float] | FloatArray, count: int = 1, elements: int = frame.DEFAULT_ELEMENTS
) -> BendingModes:
    """FE model of the machine's frame with nodes at ``points``, and its first ``count`` bending modes.

    Depends on the frame only, not on the mounts' stiffness.

    Raises
    ------
    ModelError
        When the frame's modes are beyond floating point.
    """
    fr = machine.frame
    # Elements enough for the modes asked for: the h⁴ error grows as (mode number)⁴.
    elements = max(elements, 24 * (count + 2))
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
        start = frame.uniform_free_shapes(fm.nodes, fr.stations[0], fr.stations[-1], count)
        lam, shapes = frame.free_modes(fm, count, start=start)
    except np.linalg.LinAlgError:
        raise ModelError(
            "the frame's bending modes cannot be solved in floating point (a mass or stiffness far outside"
            " engineering magnitudes)",
            key="frame",
        ) from None
    g = np.column_stack([frame.normalise_shape(shapes[:, k]) for k in range(count)])
    mass_g = fm.mass_times(g)
    # Modal constants as FE quadratic forms (docs/model.md §6.1). C = p_c²·M uses
    # the accurately solved eigenvalue instead of re-forming gᵀKg, which loses
    # digits to the huge element stiffnesses. m and J are the exact integrals.
    big_m = np.einsum("ik,ik->k", g, mass_g)
    m1m2 = fm.rigid.T @ mass_g
    return BendingModes(
        model=fm,
        g=g,
        M=big_m,
        C=lam * big_m,
        m=fm.properties.mass,
        J=fm.properties.inertia,
        m1=m1m2[0],
        m2=m1m2[1],
    )


#: Why a reduced stiffness with a non-positive eigenvalue is refused (E004).
NOT_HELD = "the reduced stiffness matrix is not positive definite: the mounts do not hold the frame"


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


def coherent_groups(harmonics: Sequence[Harmonic]) -> NDArray[np.int64]:
    """Group number of each harmonic: loads of one engine order, or of one fixed frequency, share a group.

    Loads of a group come from one source turning with the shaft (or one fixed
    source) and keep a fixed, unknown phase to each other: their amplitudes add
    (:func:`dgvib.physics.response.overall_rms`). A fixed-frequency load and an
    engine order are separate groups even where their frequencies meet.
    """
    keys = [("order", h.order) if h.order is not None else ("fixed", h.frequency) for h in harmonics]
    distinct = list(dict.fromkeys(keys))
    return np.array([distinct.index(k) for k in keys], dtype=np.int64)


def rotor_unbalance(machine: Machine) -> tuple[float, str]:
    """The rotor's unbalance U [kg·m] and how it was obtained (for the report).

    The file's ``unbalance``, or the ISO 21940-11 permissible unbalance of the
    rotor ``mass`` at its grade (the default grade for the speed when none is given).
    Every command takes the unbalance from here.
    """
    rotor = machine.rotor
    if rotor.unbalance is not None:
        return float(rotor.unbalance), f"unbalance U = {rotor.unbalance:g} kg·m (given)"
    omega = float(response.circular_frequency(rotor.speed))
    assumed = rotor.balance_grade is None
    grade = iso21940.default_balance_grade(rotor.speed) if assumed else float(rotor.balance_grade or 0.0)
    unbalance = float(iso21940.permissible_unbalance(float(rotor.mass or 0.0), grade * 1e-3, omega))
    given = " (assumed: no balance_grade given; ISO 21940-11 default for generators at this speed)" if assumed else ""
    basis = (
        f"ISO 21940-11 G {grade:g}{given} on a {rotor.mass:g} kg rotor at {rotor.speed:g} rpm: U = {unbalance:.4g} kg·m"
    )
    return unbalance, basis


def rotor_harmonic(machine: Machine) -> Harmonic:
    """The rotor unbalance as a harmonic load: F0 = U·ω² at the shaft speed, at ``[rotor] x``."""
    unbalance, _ = rotor_unbalance(machine)
    return Harmonic(ROTOR, "unbalance", unbalance, machine.rotor.x, 1.0, None, "unbalance")


def harmonics(machine: Machine) -> tuple[Harmonic, ...]:
    """Every harmonic load: the rotor unbalance first, then the loaded ``[[excitations]]`` in file order."""
    out = [rotor_harmonic(machine)]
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
    #: ψ at every mount position (:meth:`rows`), built once: K_r and every force need it.
    mount_rows: FloatArray
    counts: FloatArray
    mount_stiffness: ComplexArray
    kr: ComplexArray
    kr_undamped: FloatArray
    mr: FloatArray
    harmonics: tuple[Harmonic, ...]
    rated_rpm: float
    #: The cut-off that chose the bending modes (``bending_modes = "auto"``), or None for an explicit count. [Hz]
    cutoff_hz: float | None = None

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
            raise ModelError(NOT_HELD, key="mounts") from None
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
        return self.mount_stiffness * np.asarray(np.asarray(amplitudes) @ self.mount_rows.T, dtype=complex)

    def hull_force_phasor(self, amplitudes: ArrayLike) -> ComplexArray:
        """Complex net vertical force into the seating, Σ count_i·C_i(1 + iη_i)·y(x_i). [N]"""
        return np.asarray(self.mount_forces(amplitudes) @ self.counts)

    def net_hull_force(self, amplitudes: ArrayLike) -> FloatArray:
        """Net force into the seating, |Σ count_i·C_i(1 + iη_i)·y(x_i)| over every physical mount. [N]

        What the hull feels as a whole: mounts moving in opposite phase cancel here.
        """
        return np.asarray(np.abs(self.hull_force_phasor(amplitudes)), dtype=float)

    def mount_force_sum(self, amplitudes: ArrayLike) -> FloatArray:
        """Sum of mount force amplitudes, Σ count_i·|C_i(1 + iη_i)·y(x_i)| over every physical mount. [N]

        The conservative figure for structure-borne noise: each mount excites
        its own seating, and no phase cancellation is counted.
        """
        return np.asarray(np.abs(self.mount_forces(amplitudes)) @ self.counts, dtype=float)

    @cached_property
    def frame_points(self) -> FloatArray:
        """Where "largest along the frame" looks: FE nodes and points inside each element. [m]"""
        return frame_points(self.modes.model.nodes)

    @property
    def rotor(self) -> Harmonic:
        """The rotor unbalance (always the first harmonic)."""
        return self.harmonics[0]


def uniform_first_hz(
    stations: ArrayLike, bending_stiffness: ArrayLike, mass_per_length: ArrayLike, masses: Sequence[object] = ()
) -> float:
    """The first bending mode of a uniform free frame of the set's length, mean E·J [N·m²] and mean line mass
    with the lumped ``masses`` spread over it (each has ``.mass`` [kg]): a frequency scale before any solve. [Hz]"""
    length = float(np.ptp(np.asarray(stations, dtype=float)))
    with np.errstate(all="ignore"):  # a value beyond floating point gives inf or 0, which the callers judge
        lumped = np.sum([float(getattr(m, "mass", 0.0)) for m in masses]) / length
        mu = section_mean(stations, mass_per_length) + lumped
    return frame.uniform_free_bending_hz(length, section_mean(stations, bending_stiffness), float(mu))


def section_mean(stations: ArrayLike, values: ArrayLike) -> float:
    """The length-weighted mean of per-section ``values`` (one, or one per section) over the frame; inf or 0,
    not an exception, beyond floating point."""
    h = np.diff(np.asarray(stations, dtype=float))
    with np.errstate(all="ignore"):
        return float(np.dot(np.broadcast_to(np.asarray(values, dtype=float), h.shape), h) / h.sum())


def first_trial(first_hz: float, cutoff_hz: float, torsion: bool = False, beyond: int = 1) -> int:
    """How many free–free modes "auto" solves first: those of a uniform free frame with its first mode at
    ``first_hz`` (:func:`uniform_first_hz`) that lie below the cut-off, and ``beyond`` more (doubled on while
    every one is below f_cut: the estimate only saves solves). Torsion: f_n = n·f_1; bending:
    f_n ≈ f_1·((n + ½)π/λ₁)², within 2 % of the 9L's frame modes with the lumped masses spread along."""
    with np.errstate(all="ignore"):
        ratio = cutoff_hz / first_hz
        estimate = ratio if torsion else frame.UNIFORM_FREE_ROOT / np.pi * np.sqrt(ratio) - 0.5
    if not np.isfinite(estimate):
        return 2
    return int(min(max(2, np.floor(estimate) + beyond), MAX_BENDING_MODES))


def highest_excitation(machine: Machine, rpm: float) -> float:
    """The highest excitation frequency at shaft speed ``rpm``: every order and every fixed frequency. [Hz]"""
    return max(e.frequency for e in excitations(machine, rpm))


def mode_cutoff_hz(machine: Machine, rpm: float) -> float:
    """f_cut = 1.5·(1 + separation)·the highest excitation at shaft speed ``rpm`` (docs/model.md §3.7). [Hz]"""
    return float(criteria.mode_cutoff(highest_excitation(machine, rpm), machine.criteria.separation))


def chosen_modes(
    machine: Machine, points: Sequence[float], stiffness: FloatArray, top_rpm: float, elements: int
) -> tuple[BendingModes, float | None]:
    """The bending modes of the reduced model, and the cut-off that chose them (None for an explicit count).

    ``[model] bending_modes = "auto"`` keeps every free–free mode whose mounted
    partial frequency (eq. 20 per mode, on the mounts' total ``stiffness`` [N/m])
    lies below f_cut = 1.5·(1 + separation)·the highest excitation at ``top_rpm``
    (docs/model.md §3.7); at least one, at most ``MAX_BENDING_MODES``.
    """
    wanted = machine.model.bending_modes
    if wanted != "auto":
        return bending_modes(machine, points, int(wanted), elements), None
    cutoff = mode_cutoff_hz(machine, top_rpm)
    x_mount = np.array([m.x for m in machine.mounts])
    fr = machine.frame
    trial = first_trial(uniform_first_hz(fr.stations, fr.bending_stiffness, fr.mass_per_length, fr.masses), cutoff)
    while True:
        modes = bending_modes(machine, points, trial, elements)
        below = np.flatnonzero(modes.mounted_frequencies(x_mount, stiffness) / (2.0 * np.pi) < cutoff)
        if below.size < trial or trial >= MAX_BENDING_MODES:
            break
        trial = min(2 * trial, MAX_BENDING_MODES)
    return modes.first(max(1, int(below[-1]) + 1 if below.size else 1)), cutoff


#: Widest ratio between the model's frequency scales (frame bending, rigid body on the mounts,
#: excitation) that float64 eigen-solves still resolve; real sets span about 1e3.
MAX_FREQUENCY_RATIO = 1e8
#: Lowest rigid-body frequency with a meaning: below it the mounts carry nothing. [Hz]
MIN_RIGID_HZ = 1e-3


def _frequency_scales(machine: Machine) -> dict[str, float]:
    """Order-of-magnitude frequencies [Hz] from the file alone, before any solve: the set bouncing on
    its mounts (√(ΣK/m)), the frame's first free–free bending mode as a uniform beam of the set's
    length, mean EJ and mean mass per length (λ₁ = 4.730), and the rotor excitation."""
    fr = machine.frame
    props = frame.mass_properties(
        fr.stations, fr.mass_per_length, [m.x for m in fr.masses], [m.mass for m in fr.masses]
    )
    k_total = sum(float(m.vertical_stiffness or 0.0) * m.count for m in machine.mounts)
    with np.errstate(all="ignore"):
        rigid = np.sqrt(np.float64(k_total) / props.mass) / (2 * np.pi)
    bending = uniform_first_hz(fr.stations, fr.bending_stiffness, fr.mass_per_length, fr.masses)
    return {"rigid": float(rigid), "bending": bending, "rotor": machine.rotor.speed / 60.0}


_SCALE_WORDS = {
    "rigid": ("the set's rigid-body motion on its mounts", "mounts' stiffness (N/m) and the masses (kg)"),
    "bending": ("the frame's first bending mode", "frame.bending_stiffness (N·m²) and frame.mass_per_length (kg/m)"),
    "rotor": ("the rotor excitation", "rotor.speed (rpm)"),
}


def require_solvable_scales(machine: Machine) -> None:
    """Refuse, before any solve, a file whose frequency scales float64 cannot hold together: a wrong
    message (an undamped resonance, no pitch stiffness) or a PASS would follow otherwise."""
    scales = _frequency_scales(machine)
    if scales["rigid"] < MIN_RIGID_HZ:
        raise ModelError(
            f"the mounts carry the set at a rigid-body frequency of about {scales['rigid']:.2g} Hz, below "
            f"{MIN_RIGID_HZ:g} Hz: they hold nothing; check the mounts' stiffness and its unit (N/m)",
            key="mounts",
        )
    finite = all(np.isfinite(v) and v > 0 for v in scales.values())
    low, high = min(scales, key=scales.__getitem__), max(scales, key=scales.__getitem__)
    if not finite or scales[high] > MAX_FREQUENCY_RATIO * scales[low]:
        bad = [k for k, v in scales.items() if not (np.isfinite(v) and v > 0)]
        if bad:
            low = high = bad[0]
        what_high, check_high = _SCALE_WORDS[high]
        what_low, check_low = _SCALE_WORDS[low]
        if bad:
            message = f"{what_high} has no finite frequency scale (values beyond floating point); check {check_high}"
        else:
            message = (
                f"{what_high} (about {scales[high]:.2g} Hz) lies {scales[high] / scales[low]:.1g} times above "
                f"{what_low} (about {scales[low]:.2g} Hz); beyond {MAX_FREQUENCY_RATIO:.0e} the model cannot be "
                f"solved in floating point: check {check_high}"
            )
        raise ModelError(message, key="frame" if high == "bending" else "mounts" if high == "rigid" else "rotor")


def require_numbers(machine: Machine, what: str = "this command", keys: tuple[str, ...] | None = None) -> None:
    """Refuse a machine whose mounts give a property as a table over frequency where ``what`` needs numbers
    (``dgvib check`` takes the tables: it takes them at a frequency before it builds a model).

    Raises
    ------
    InputError
        Naming the first table, its key and line.
    """
    for i, m in enumerate(machine.mounts):
        for key in m.tables if keys is None else [k for k in m.tables if k in keys]:
            raise InputError(
                f"a table over frequency: {what} takes a number here for now (the value at the frequencies of "
                "interest); `dgvib check` takes the table",
                file=machine.source.file if machine.source else None,
                key=f"mounts[{i}].{key}",
                line=line_of(machine.source.lines, ("mounts", i, key)) if machine.source else None,
            )


def mounted_set(
    machine: Machine,
    elements: int = frame.DEFAULT_ELEMENTS,
    bending: int | None = None,
    top_rpm: float | None = None,
) -> MountedSet:
    """The reduced model of ``machine`` with ``bending`` modes (default: ``[model] bending_modes``).

    ``top_rpm``: the highest shaft speed the caller evaluates (default: rated),
    which sets the cut-off of ``bending_modes = "auto"``.

    Raises
    ------
    InputError
        When a mount has no stiffness yet (a group left to ``dgvib select``).
    """
    require_numbers(machine)
    mounts = machine.mounts
    for i, m in enumerate(mounts):
        if m.stiffness is None:
            raise InputError(
                f"no stiffness: group {m.group!r} is to be chosen from a catalogue with `dgvib select --write`",
                key=f"mounts[{i}].stiffness",
                line=line_of(machine.source.lines, ("mounts", i)) if machine.source else None,
            )
    require_solvable_scales(machine)
    loads = harmonics(machine)
    x_mount = np.array([m.x for m in mounts])
    counts = np.array([m.count for m in mounts], dtype=float)
    per_mount = response.complex_stiffness(
        [float(m.vertical_stiffness or 0.0) for m in mounts], [float(scalar(m.loss_factor) or 0.0) for m in mounts]
    )
    points = [*x_mount, *(h.x for h in loads)]
    if bending is not None:
        modes, cutoff = bending_modes(machine, points, bending, elements), None
    else:
        top = machine.rotor.speed if top_rpm is None else top_rpm
        modes, cutoff = chosen_modes(machine, points, per_mount.real * counts, top, elements)
    psi = reduced.coordinates(modes.at(x_mount), x_mount - modes.model.centre_of_mass)
    return MountedSet(
        modes=modes,
        mount_x=x_mount,
        mount_rows=psi,
        counts=counts,
        **_stiffness_parts(machine, modes, psi, counts, per_mount),
        mr=reduced.reduced_mass(modes.M, modes.m, modes.J),
        harmonics=loads,
        rated_rpm=machine.rotor.speed,
        cutoff_hz=cutoff,
    )


def _stiffness_parts(
    machine: Machine, modes: BendingModes, psi: FloatArray, counts: FloatArray, per_mount: ComplexArray
) -> dict[str, Any]:
    """The parts of a :class:`MountedSet` the mounts' stiffness makes: the complex stiffness of one mount of each
    entry and the reduced stiffness, damped and real."""
    return {
        "mount_stiffness": per_mount,
        # Frame damping E·J(1 + iη): every free–free mode's stiffness C_k becomes C_k(1 + iη).
        "kr": np.asarray(
            reduced.reduced_stiffness(modes.C * (1.0 + 1j * machine.frame.loss_factor), psi, per_mount * counts),
            dtype=complex,
        ),
        "kr_undamped": np.asarray(reduced.reduced_stiffness(modes.C, psi, per_mount.real * counts), dtype=float),
    }


def restiffened(ms: MountedSet, machine: Machine) -> MountedSet:
    """``ms`` with the mounts' dynamic stiffness and loss factor of ``machine`` (the same machine with its
    frequency tables taken at another frequency): the frame's modes, the mesh and the loads stay. Exactly
    :func:`mounted_set` with ``bending = ms.modes.count`` on the same mesh, without its eigen-solves."""
    per_mount = response.complex_stiffness(
        [float(m.vertical_stiffness or 0.0) for m in machine.mounts],
        [float(scalar(m.loss_factor) or 0.0) for m in machine.mounts],
    )
    return replace(ms, **_stiffness_parts(machine, ms.modes, ms.mount_rows, ms.counts, per_mount))


@dataclass(frozen=True, kw_only=True)
class Modal:
    """The paper's constants (eq. 5, 8, 21, 25), centre-of-mass coordinates, SI units.

    M [kg], m [kg], J [kg·m²], C [N/m], C0 [N/m], Cx [N], K [N·m], C1 [N/m],
    C2 [N/m], C3 [N], m1 [kg], m2 [kg·m] (both round-off small), g_xf [-].
    """

    M: float
    m: float
    J: float
    C: float
    C0: float
    Cx: float
    K: float
    C1: float
    C2: float
    C3: float
    m1: float
    m2: float
    g_xf: float


@dataclass(frozen=True)
class PaperModel:
    """The paper's partial systems and 3-DOF model, from the first bending mode (eq. 18–25).

    constants: M, m, J, C, C0, Cx, K, C1, C2, C3, m1, m2, g_xf (SI, centre of
    mass coordinates); free_bending p_c, mounted_bending p, rigid (p_T1, p_T2)
    and coupled (the 3-DOF model's three): [rad/s].
    """

    constants: Modal
    free_bending: float
    mounted_bending: float
    rigid: tuple[float, float]
    coupled: FloatArray


def _three_dof_frequencies(ms: MountedSet) -> FloatArray:
    """The paper's 3-DOF model: the (φ_1, y_c, α) block of the N-mode one (the modes are mass-orthogonal). [rad/s]"""
    first = [0, ms.modes.count, ms.modes.count + 1]
    try:
        p, _ = reduced.natural_frequencies(ms.kr_undamped[np.ix_(first, first)], ms.mr[np.ix_(first, first)])
    except np.linalg.LinAlgError:
        raise ModelError(NOT_HELD, key="mounts") from None
    return p


def _no_pitch_stiffness(ms: MountedSet) -> str:
    """Why the mounts give no pitch stiffness: where they stand, or which one holds nearly nothing."""
    per_entry = ms.mount_stiffness.real * ms.counts
    spread = float(np.ptp(ms.mount_x))
    if spread > 0 and per_entry.max() > 0:
        weak = int(np.argmin(per_entry))
        share = float(per_entry[weak] / per_entry.max())
        if share < 1e-6:
            return (
                f"the mounts give no pitch stiffness (C0·K − Cx² ≈ 0): mounts[{weak}] holds {share:.1g} of the "
                f"stiffest entry's stiffness, so the set rests on one position; check mounts[{weak}].stiffness"
            )
    where = "all stand at one x" if spread == 0 else f"stand within {spread:.2g} m of one another along the frame"
    return f"the mounts give no pitch stiffness (C0·K − Cx² ≈ 0): they {where}; place mounts well apart"


def paper_model(ms: MountedSet, x_f: float) -> PaperModel:
    """The paper's model of a mounted set with the unbalance at ``x_f`` (file coordinates) [m].

    Raises
    ------
    ModelError
        When the mounts give no pitch stiffness (C0·K − Cx² ≈ 0), or the 3-DOF
        stiffness is not positive definite.
    """
    bm = ms.modes
    g_mount = ms.mount_rows[:, 0]
    c0, cx, k, cg2, c2, c3 = (
        float(v) for v in modal.mount_sums(ms.mount_stiffness.real * ms.counts, ms.mount_x - ms.centre_of_mass, g_mount)
    )
    # C0·K − Cx² > 0 written as K/C0 − (Cx/C0)² > 0: the same test without overflow for huge stiffnesses.
    a, b = (k / c0, cx / c0) if c0 > 0 else (0.0, 0.0)
    if not a - b * b > 1e-12 * a:
        raise ModelError(_no_pitch_stiffness(ms), key="mounts")
    big_m, big_c = float(bm.M[0]), float(bm.C[0])
    c1 = big_c + cg2
    g_xf = float(bm.at([x_f])[0, 0])
    constants = Modal(
        M=big_m, m=bm.m, J=bm.J, C=big_c, C0=c0, Cx=cx, K=k, C1=c1, C2=c2, C3=c3,
        m1=float(bm.m1[0]), m2=float(bm.m2[0]), g_xf=g_xf,
    )  # fmt: skip
    p_t = modal.rigid_body_frequencies(bm.m, bm.J, c0, cx, k)
    coupled = ms.coupled.p if bm.count == 1 else _three_dof_frequencies(ms)
    return PaperModel(
        constants=constants,
        free_bending=float(modal.free_bending_frequency(big_c, big_m)),
        mounted_bending=float(modal.mounted_bending_frequency(c1, big_m)),
        rigid=(float(p_t[0]), float(p_t[1])),
        coupled=np.asarray(coupled, dtype=float),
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


@dataclass(frozen=True)
class Excitation:
    """An excitation frequency to keep clear of. [Hz]"""

    name: str
    frequency: float


def excitations(machine: Machine, rpm: float | None = None) -> list[Excitation]:
    """The rotor excitation (1× shaft speed) first, then the file's further excitations, at shaft
    speed ``rpm`` (default: rated).

    An excitation at the frequency of an earlier one (a 1st-order couple at the
    rotor's) is left out: its checks would repeat the earlier one's.
    """
    shaft = (machine.rotor.speed if rpm is None else rpm) / 60.0
    out = [Excitation(ROTOR, shaft)]
    for e in machine.excitations:
        f = e.order * shaft if e.order is not None else float(e.frequency or 0.0)
        if all(abs(f - o.frequency) > 1e-9 * f for o in out):
            out.append(Excitation(e.name, f))
    return out


@dataclass(frozen=True)
class BendingMode:
    """The frame's first free–free bending mode and the paper's mass-side constants.

    g is the DOF-space shape (max|g| = 1 at the nodes, g > 0 at the first
    station); M [kg], C [N/m], m [kg], J [kg·m²] about the centre of mass;
    m1 [kg], m2 [kg·m] round-off small (eq. 12).
    """

    model: frame.FrameModel
    g: np.ndarray
    M: float
    C: float
    m: float
    J: float
    m1: float
    m2: float

    def at(self, x: np.ndarray | list[float]) -> np.ndarray:
        """g at positions x (file coordinates). [-]"""
        return self.model.interpolate(self.g, x)


def bending_mode(
    machine: Machine, points: list[float] | np.ndarray, elements: int = frame.DEFAULT_ELEMENTS
) -> BendingMode:
    """FE of the machine's frame with nodes at ``points`` (mounts, force), and its first bending mode.

    Depends on the frame only (not on the mounts' stiffness), so `dgvib select`
    computes it once for a whole design space.
    """
    bm = bending_modes(machine, points, 1, elements)
    return BendingMode(
        bm.model, bm.g[:, 0], float(bm.M[0]), float(bm.C[0]), bm.m, bm.J, float(bm.m1[0]), float(bm.m2[0])
    )
