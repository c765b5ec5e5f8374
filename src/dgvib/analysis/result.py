"""The result of a design check: plain frozen data, rendered elsewhere (:mod:`dgvib.report`).

Frequencies are in Hz, positions in m in file coordinates unless a field says
"from the centre of mass", amplitudes are 0-peak.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

from dgvib.io.machine import ROTOR as ROTOR  # re-exported for the renderers
from dgvib.model.mounted import Modal
from dgvib.physics import criteria

Status = Literal["pass", "fail"]
CheckStatus = Literal["pass", "fail", "waived"]
FORMAT_VERSION = 1


#: Keys of a result record, in order (an error record has them too, as null).
RECORD_KEYS = (
    "file",
    "machine",
    "status",
    "error",
    "excitation_hz",
    "excitations",
    "criteria",
    "mass",
    "centre_of_mass",
    "frequencies_hz",
    "modal",
    "bending_modes",
    "mode_cutoff_hz",
    "modes",
    "reduction_error",
    "paper_reduction_error",
    "response",
    "harmonics",
    "static",
    "iso8528",
    "mounts",
    "checks",
    "warnings",
    "rigid_body",
    "frame_in_space",
    "spatial",
    "selection",
    "risk",
    "unbalance_basis",
    "tolerance",
    "frequency_tables",
    "inputs",
    "provenance",
)


@dataclass(frozen=True, kw_only=True)
class Frequencies:
    """Natural frequencies. [Hz]

    coupled: the reduced model's N + 2 (N = ``[model] bending_modes``); full_fe:
    as many of the full FE beam on springs; next_full_fe: the full FE frequency
    after those, a mode the reduced model leaves out; left_out: that one and every
    further full-FE mode below the cut-off f_cut (docs/model.md §3.7).
    """

    free_bending: float
    mounted_bending: float
    rigid: tuple[float, float]
    coupled: tuple[float, ...]
    full_fe: tuple[float, ...]
    next_full_fe: float
    #: Full-FE modes the reduced model leaves out that S205 judges: the first, and every further one below f_cut.
    left_out: tuple[float, ...] = ()
    #: The six rigid-body modes of the spatial model (empty in the vertical plane), ascending, and their names.
    rigid_body: tuple[float, ...] = ()
    rigid_body_names: tuple[str, ...] = ()
    #: The spatial coupled model's modes named by the frame's vertical bending ("bending k"), and their names.
    spatial_bending: tuple[float, ...] = ()
    spatial_bending_names: tuple[str, ...] = ()
    #: Every spatial coupled mode's name, ascending (the rigid-body words, "bending k", "lateral k", "torsion k").
    spatial_coupled_names: tuple[str, ...] = ()
    #: The spatial coupled modes named by its lateral bending ("lateral k") and torsion ("torsion k").
    spatial_lateral: tuple[float, ...] = ()
    spatial_lateral_names: tuple[str, ...] = ()
    spatial_torsion: tuple[float, ...] = ()
    spatial_torsion_names: tuple[str, ...] = ()
    #: Each lateral bending and twist mode's partial frequency on the mounts (it alone moves; eq. 20 in space).
    lateral_partial: tuple[float, ...] = ()
    torsion_partial: tuple[float, ...] = ()
    #: Modes of the full 3-D FE frame on its mounts the spatial model leaves out: the first, and every further
    #: one below f_cut (S315).
    spatial_left_out: tuple[float, ...] = ()
    #: Their numbers in the full 3-D FE model's ascending list.
    spatial_left_out_modes: tuple[int, ...] = ()
    #: The highest full 3-D FE mode solved when more lie below f_cut than the solve takes (S315 fails), else empty.
    spatial_unresolved: tuple[float, ...] = ()


@dataclass(frozen=True)
class Mode:
    """A coupled mode of the reduced model, named by its dominant share of modal kinetic energy.

    Names: "bending" (first bending mode), "bending 2" …, "bounce", "pitch".
    """

    frequency_hz: float
    name: str
    shares: dict[str, float]


@dataclass(frozen=True, kw_only=True)
class Response:
    """Forced response at rotor speed, eq. (26), amplitudes 0-peak.

    force [N], A_phi [m], A_y [m], A_alpha [rad], max_deflection [m] at
    max_deflection_x [m], mount_forces [N] in ONE mount of each ``[[mounts]]`` entry;
    net_hull_force [N], |Σ F_i| over every physical mount, the net force into the
    seating; mount_force_sum [N], Σ |F_i|, the sum of mount force amplitudes
    (no phase cancellation: the conservative figure for structure-borne noise).
    """

    force: float
    A_phi: float
    A_y: float
    A_alpha: float
    max_deflection: float
    max_deflection_x: float
    mount_forces: tuple[float, ...]
    net_hull_force: float
    mount_force_sum: float


@dataclass(frozen=True, kw_only=True)
class HarmonicResponse:
    """One harmonic load at the rated speed, amplitudes 0-peak.

    kind: unbalance, force or moment; load: its force [N] or couple [N·m];
    max_deflection [m] at max_deflection_x [m]; mount_forces [N] in ONE mount
    of each ``[[mounts]]`` entry; net_hull_force [N], |Σ F_i| over every physical mount, the net force into the
    seating; mount_force_sum [N], Σ |F_i|, the sum of mount force amplitudes
    (no phase cancellation: the conservative figure for structure-borne noise).
    """

    name: str
    kind: str
    frequency_hz: float
    load: float
    max_deflection: float
    max_deflection_x: float
    mount_forces: tuple[float, ...]
    net_hull_force: float
    mount_force_sum: float


@dataclass(frozen=True)
class MountResult:
    """One ``[[mounts]]`` entry as analysed: position [m], count, stiffness of one mount [N/m]."""

    name: str
    x: float
    count: int
    stiffness: float


@dataclass(frozen=True, kw_only=True)
class Check:
    """One check of one natural frequency against one excitation.

    margin is the signed distance (f − f_e)/f_e for separation checks and the
    ratio f_e/f for isolation checks (None for static checks); value is, for
    static checks only, the load [N], deflection [m] or level difference [m]
    judged (frequency fields are None there); required is the criterion or
    limit it is held to (at most; for M104 the least compression load, at
    least 0, with the mean load as ``reference``).
    key and line locate what the check is about in the machine file (the frame
    for bending, the mounts for rigid-body motion); waiver is the sign-off that
    accepts a failure (status "waived"), or an expired one (status "fail").
    """

    code: str
    kind: Literal["separation", "isolation", "static"]
    name: str
    frequency_name: str
    frequency_hz: float | None
    excitation: str
    excitation_hz: float | None
    margin: float | None = None
    value: float | None = None
    required: float
    status: CheckStatus
    key: str = ""
    line: int | None = None
    waiver: dict[str, str] | None = None
    #: M104 only: the mean compression load [N] that its value (the least one, at least ``required`` = 0) is
    #: measured against.
    reference: float | None = None
    #: With stiffness tolerances: the frequency at the nominal stiffness [Hz], its range over every stiffness
    #: the mounts may have [Hz], and the case that gave the worst margin (the check is judged there).
    nominal_hz: float | None = None
    frequency_range_hz: tuple[float, float] | None = None
    worst_case: str | None = None

    @property
    def normalised_margin(self) -> float:
        """How far inside its limit the check lies, as a fraction of the limit (≥ 0 passes); for M104 the
        least compression over the mean one."""
        if self.reference is not None:
            return float(criteria.compression_margin(float(self.value or 0.0), self.reference))
        judged = self.value if self.kind == "static" else self.margin
        return float(criteria.normalised_margin(self.kind, float(judged or 0.0), self.required))


@dataclass(frozen=True, kw_only=True)
class PlausibilityWarning:
    """One warning: its stable code, what is implausible and why, and where (key, line)."""

    code: str
    message: str
    key: str
    line: int | None = None

    @property
    def summary(self) -> str:
        """The rule's one-line summary."""
        return criteria.WARNINGS_BY_CODE[self.code].summary


@dataclass(frozen=True)
class RigidBody:
    """The spatial model's rigid-body view (null in a vertical-plane analysis).

    frequencies_hz: the six modes of the set as a rigid body on its mounts, ascending; modes: each
    one's name (its dominant coordinate) and kinetic-energy shares {x, y, z, rx, ry, rz} [-];
    inertia: the tensor about the centre of mass [kg·m²]; centre_of_mass [m] (x, y, z);
    coupled_hz and coupled_names: the 6 + N modes with the frame's bending (docs/model.md §8).
    """

    frequencies_hz: tuple[float, ...]
    modes: tuple[dict[str, Any], ...]
    inertia: tuple[tuple[float, float, float], ...]
    centre_of_mass: tuple[float, float, float]
    coupled_hz: tuple[float, ...]
    coupled_names: tuple[str, ...]

    @property
    def frame_modes(self) -> tuple[tuple[float, str], ...]:
        """(frequency [Hz], name) of every coupled mode that is the frame's own (named by one of
        :data:`FRAME_FAMILIES`), ascending."""
        return tuple((f, n) for f, n in zip(self.coupled_hz, self.coupled_names) if n.split()[0] in FRAME_FAMILIES)


#: The first word of a spatial coupled mode's name that is the frame's own: vertical, lateral bending, torsion.
FRAME_FAMILIES = ("bending", "lateral", "torsion")


@dataclass(frozen=True)
class FrameInSpace:
    """The frame's own modes in the spatial analysis, and the full FE reference (null in the vertical plane).

    lateral_modes, torsion_modes: how many lateral bending and twist modes the reduced model keeps (0 where
    the file gives no lateral_bending_stiffness or torsional_stiffness: the frame is rigid in that sense);
    lateral_free_hz, torsion_free_hz: their free–free frequencies [Hz]; full_fe_hz: the lowest modes of the
    full 3-D FE frame on its three-axis mounts, each coupled mode's counterpart by shape (None, null in JSON, for
    a coupled mode far above every full mode solved) [Hz]; reduction_error:
    the reduced model's coupled frequencies relative to those, minus 1 (≥ 0: the reduced model is their
    Ritz projection); next_full_fe_hz: the first mode it leaves out [Hz].
    """

    lateral_modes: int
    torsion_modes: int
    lateral_free_hz: tuple[float, ...]
    torsion_free_hz: tuple[float, ...]
    full_fe_hz: tuple[float | None, ...]
    reduction_error: tuple[float | None, ...]
    next_full_fe_hz: float | None


@dataclass(frozen=True, kw_only=True)
class StaticCase:
    """The set at rest under one load case in space (gravity first; docs/model.md §10 "Load cases").

    displacement [m] and rotation [rad] of the centre of mass (x, y, z; roll, pitch, yaw); loads [N]
    and deflections [m] of every physical mount in its own axes (longitudinal, lateral, compression),
    compression positive, in the order of :attr:`Spatial.mounts`; vertical [m]: each one's downward
    deflection in global z (its level, for M103).
    """

    name: str
    displacement: tuple[float, float, float]
    rotation: tuple[float, float, float]
    loads: tuple[tuple[float, float, float], ...]
    deflections: tuple[tuple[float, float, float], ...]
    vertical: tuple[float, ...]
    #: A peak case (dynamic angles, accelerations, the short-circuit torque), judged against max_load.
    peak: bool = False
    #: Its index in the file's ``[[load_cases]]``; None for gravity and the class rules' default cases.
    entry: int | None = None
    #: What loads the set, in words ("heel 15°, trim 5°, rated torque"), and the torque's multiple of the rated.
    definition: str = "gravity alone"
    torque: float = 0.0

    @property
    def level_difference(self) -> float:
        """The spread of the mounts' levels (global z) in this case, max − min. [m]"""
        return float(max(self.vertical) - min(self.vertical))

    @property
    def tilt_words(self) -> str:
        """``roll 0.026° port down, pitch 0.004° +x end down, yaw 0.000°``: the angles in words.

        θ_x > 0 lifts the +y (port) side and θ_y > 0 lowers the +x end (right-hand rule, z up).
        """
        rx, ry, rz = (math.degrees(v) for v in self.rotation)
        roll = "" if round(rx, 3) == 0 else (" starboard down" if rx > 0 else " port down")
        pitch = "" if round(ry, 3) == 0 else (" +x end down" if ry > 0 else " +x end up")
        return f"roll {abs(rx):.3f}°{roll}, pitch {abs(ry):.3f}°{pitch}, yaw {rz:.3f}°"


@dataclass(frozen=True, kw_only=True)
class SpatialHarmonic:
    """One harmonic load's steady-state response in space at the rated speed (0-peak magnitudes).

    load: F0, the force [N], couple or torque [N·m]; rigid: |u_x|, |u_y|, |u_z| [m], |θ_x|, |θ_y|,
    |θ_z| [rad] at the centre of mass; bending: |φ_k| [m], lateral: |ψ_k| [m] and torsion: |τ_k| [rad]
    the amplitudes of the frame's vertical, lateral and twist modes (empty where the frame is rigid in
    that sense); largest_vertical and largest_lateral [m]:
    the largest vertical and lateral motion at a mount; mount_forces [N]: |F_x|, |F_y|, |F_z| of the
    dynamic force each physical mount passes to its seating (ship axes, in the order of
    :attr:`Spatial.mounts`).
    """

    name: str
    kind: str
    frequency_hz: float
    load: float
    rigid: dict[str, float]
    bending: tuple[float, ...]
    largest_vertical: float
    largest_lateral: float
    mount_forces: tuple[tuple[float, float, float], ...] = ()
    lateral: tuple[float, ...] = ()
    torsion: tuple[float, ...] = ()


@dataclass(frozen=True, kw_only=True)
class Spatial:
    """The spatial analysis's loads and statics (null in a vertical-plane analysis).

    mounts: every physical mount's name and position (x, y, z) [m]; static: the static cases (empty
    without static_stiffness on every entry); harmonics: each load's response; mount_forces_rms: the
    overall r.m.s. dynamic force of each physical mount into its seating, (x, y, z) [N];
    net_force_rms [N] and net_moment_rms [N·m, about the centre of mass] into the seating;
    largest_vertical_rms, largest_lateral_rms [m] at the mounts (docs/model.md §4.5 combination).
    """

    mounts: tuple[dict[str, Any], ...]
    static: tuple[StaticCase, ...]
    harmonics: tuple[SpatialHarmonic, ...]
    mount_forces_rms: tuple[tuple[float, float, float], ...]
    net_force_rms: tuple[float, float, float]
    net_moment_rms: tuple[float, float, float]
    largest_vertical_rms: float
    largest_lateral_rms: float
    #: The rated torque T = P/ω [N·m] whose reaction the torque cases take (a multiple of), or None.
    torque_reaction: float | None = None
    #: Where the load cases come from: the file's [[load_cases]], or the class rules' row (in words).
    load_cases_from: str | None = None


@dataclass(frozen=True)
class SpatialModeRow:
    """One spatial coupled mode beside the full 3-D FE frame: number (1 …), name, frequency and full-FE
    frequency [Hz], reduction error (coupled / full − 1) and the check with the smallest margin (or None)."""

    number: int
    name: str
    frequency_hz: float
    full_fe_hz: float
    reduction_error: float
    check: Check | None


def rigid_senses(fs: FrameInSpace) -> tuple[list[str], list[str]]:
    """The senses the frame is rigid in ("laterally", "in torsion") and the keys that would make it elastic."""
    senses = (
        ("laterally", fs.lateral_modes, "lateral_bending_stiffness"),
        ("in torsion", fs.torsion_modes, "torsional_stiffness"),
    )
    return [w for w, n, _ in senses if not n], [k for _, n, k in senses if not n]


def closest_check(result: Result, label: str) -> Check | None:
    """The check of one frequency (by its label, ``Check.frequency_name``) with the smallest margin."""
    found = [c for c in result.checks if c.frequency_name == label]
    return min(found, key=lambda c: abs(c.margin or 0.0)) if found else None


def _or_nan(values: Sequence[float | None], j: int) -> float:
    value = values[j] if j < len(values) else None
    return float("nan") if value is None else value


def spatial_mode_rows(result: Result) -> tuple[SpatialModeRow, ...]:
    """Every spatial coupled mode with its full 3-D FE reference and closest check (empty in the vertical plane),
    for the reports."""
    rb, fs = result.rigid_body, result.frame_in_space
    if rb is None or fs is None:
        return ()
    return tuple(
        SpatialModeRow(
            number=j + 1,
            name=name,
            frequency_hz=f,
            full_fe_hz=_or_nan(fs.full_fe_hz, j),
            reduction_error=_or_nan(fs.reduction_error, j),
            check=closest_check(result, f"spatial coupled mode {j + 1} ({name})"),
        )
        for j, (f, name) in enumerate(zip(rb.coupled_hz, rb.coupled_names))
    )


def choice_text(select: Sequence[str], ignore: Sequence[str]) -> str:
    """``select = ['S1']; ignore = ['I']``: a selection as the settings file writes it (empty parts left out)."""
    return "; ".join(f"{k} = {list(v)}" for k, v in (("select", select), ("ignore", ignore)) if v)


@dataclass(frozen=True)
class Selection:
    """Which checks and warnings a run left out, and where that choice came from.

    settings_file: the project settings file that applied (None: built-in defaults);
    origin: where ``select``/``ignore`` came from ("command line", "settings file", both
    joined by "and", or "" when nothing was chosen); deselected: the codes of this file's checks and warnings
    the choice left out, sorted.
    """

    settings_file: str | None = None
    origin: str = ""
    select: tuple[str, ...] = ()
    ignore: tuple[str, ...] = ()
    deselected: tuple[str, ...] = ()
    #: The criteria the settings file set for this file (the file's own [criteria] win): (name, value).
    criteria: tuple[tuple[str, float], ...] = ()

    @property
    def note(self) -> str | None:
        """``settings FILE; ignore = ['I'] (settings file) leaves out I101, I102``: which settings file
        applied and what the selection left out, as every report names it; None when neither."""
        if self.settings_file is None and not self.deselected:
            return None
        where = f"settings {self.settings_file}" if self.settings_file else "no settings file"
        if self.criteria:
            where += " (criteria " + ", ".join(f"{k} = {v:g}" for k, v in self.criteria) + ")"
        chosen = choice_text(self.select, self.ignore)
        left = f"; {chosen} ({self.origin}) leaves out {', '.join(self.deselected)}" if self.deselected else ""
        return where + left


@dataclass(frozen=True, kw_only=True)
class Static:
    """Static equilibrium on the static stiffnesses under gravity.

    sag [m] and tilt [rad] of the rigid set; loads [N] and deflections [m]
    (downward) of ONE mount of each ``[[mounts]]`` entry; level_difference [m]
    between the most and least deflected mounts. In a spatial analysis, per
    entry what M101 and M102 judge: the largest compression load and the longest
    three-axis deflection of its mounts over the static cases (:class:`Spatial`
    has every mount and case).
    """

    sag: float
    tilt: float
    loads: tuple[float, ...]
    deflections: tuple[float, ...]
    level_difference: float


@dataclass(frozen=True, kw_only=True)
class IsoEvaluation:
    """The forced response at rated speed against ISO 8528-9, overall r.m.s. over all harmonics.

    row: the table row ("<speed band>, <power band>") or None when the table has
    none; values: the largest along the frame of displacement [mm], velocity
    [mm/s] and acceleration [m/s²], each {value, engine, value1, value2,
    generator, engine_status} with statuses acceptable / assess / fail / no
    limit; points: the same at the frame ends and mounts, each {name, x,
    displacement_mm, velocity_mm_s, acceleration_m_s2, generator, engine_status}
    with the worst status of the three quantities.
    """

    row: str | None
    uncertain: bool
    note: str
    values: dict[str, dict[str, Any]]
    points: tuple[dict[str, Any], ...] = ()


@dataclass(frozen=True)
class Risk:
    """Which partial system (the paper's point) is closest to its limit, and why."""

    partial_system: Literal["bending", "rigid"]
    message: str


@dataclass(frozen=True)
class Tolerance:
    """The stiffnesses the frequency and isolation checks were judged over: each ``[[mounts]]`` entry's
    dynamic stiffness times a multiplier in [low, high] (per entry); ``cases`` the analyses run beside the
    nominal one ("all soft", "all stiff", "sample 1" …), ``samples`` and ``seed`` of the Monte Carlo."""

    low: tuple[float, ...]
    high: tuple[float, ...]
    cases: tuple[str, ...]
    samples: int = 0
    seed: int = 0


@dataclass(frozen=True)
class FrequencyTables:
    """How the mounts' tables over frequency were taken: every natural frequency with the tables at itself
    (self-consistent to ``convergence``, the relative mismatch |ln F(f) − ln f| it stops at), every load's
    response with them at the load's frequency, and the model whose mode shapes, statics and mount stiffnesses
    the result reports at ``model_at_hz``, the rotor's frequency [Hz]; ``stiffness``: a stiffness is a table
    (else only loss factors are)."""

    model_at_hz: float
    convergence: float
    stiffness: bool = True


@dataclass(frozen=True)
class Inputs:
    """What produced the result, echoed for a design review: ``review`` ([review] project, revision, author,
    checked_by, as given); ``machine`` the key figures (length [m], sections, frame mass [kg], lumped masses
    [{name, x [m], mass [kg]}], rated power [kW] or None, service, analysis "vertical plane" or "spatial"); ``rotor`` (speed
    [rpm], x [m], mass [kg], unbalance [kg·m] or balance grade [mm/s] as given); ``mounts`` every ``[[mounts]]``
    entry as the file gives it, in SI (N/m, N, m, degrees); ``model`` the reduced model's settings as given."""

    review: dict[str, str]
    machine: dict[str, Any]
    rotor: dict[str, Any]
    mounts: tuple[dict[str, Any], ...]
    model: dict[str, Any]


@dataclass(frozen=True, kw_only=True)
class Result:
    """Everything ``dgvib check`` reports for one machine."""

    file: str | None
    machine: str
    status: Status
    excitation_hz: float
    mass: float
    centre_of_mass: float
    frequencies: Frequencies
    modal: Modal
    modes: tuple[Mode, ...]
    reduction_error: tuple[float, ...]
    response: Response
    static: Static | None
    iso8528: IsoEvaluation | None
    mounts: tuple[MountResult, ...]
    checks: tuple[Check, ...]
    risk: Risk
    unbalance_basis: str
    provenance: dict[str, Any]
    bending_modes: int = 1
    #: The cut-off below which ``bending_modes = "auto"`` kept every mode, or None for an explicit count. [Hz]
    mode_cutoff_hz: float | None = None
    #: Every excitation checked for separation: name -> frequency [Hz].
    excitations: dict[str, float] = field(default_factory=dict)
    #: The criteria applied: separation, isolation_ratio, max_level_difference [m].
    criteria: dict[str, float] = field(default_factory=dict)
    paper_reduction_error: tuple[float, float, float] = (0.0, 0.0, 0.0)
    harmonics: tuple[HarmonicResponse, ...] = ()
    #: Plausibility warnings W1xx (docs/standards.md §5); they fail the run only when it is strict.
    warnings: tuple[PlausibilityWarning, ...] = ()
    #: True when the run was strict and a warning made the status "fail".
    strict: bool = False
    #: What the run's selection (command line or project settings) left out.
    selection: Selection = field(default_factory=Selection)
    #: The six rigid-body modes and the spatial coupled ones, when every mount has y; else None.
    rigid_body: RigidBody | None = None
    #: The spatial analysis's forced response and statics, when every mount has y; else None.
    spatial: Spatial | None = None
    #: The frame's lateral bending and torsion and the full 3-D FE reference, when every mount has y; else None.
    frame_in_space: FrameInSpace | None = None
    #: The inputs that produced the result (for the review's echo), or None.
    inputs: Inputs | None = None
    #: The stiffness tolerances the frequency and isolation checks were judged over, or None without any.
    tolerance: Tolerance | None = None
    #: How the mounts' tables over frequency were taken, or None when every mount property is a number.
    frequency_tables: FrequencyTables | None = None

    @property
    def modes_kept(self) -> str:
        """How many bending modes the reduced model has, and why (for every report)."""
        sep = self.criteria.get("separation", criteria.DEFAULT_SEPARATION)
        cut = self.mode_cutoff_hz
        capped = cut is not None and any(f < cut for f in self.frequencies.left_out)
        return modes_kept(self.bending_modes, cut, sep, capped=capped)

    @property
    def failed(self) -> tuple[Check, ...]:
        """The checks that fail."""
        return tuple(c for c in self.checks if c.status == "fail")

    def selected(
        self,
        select: tuple[str, ...] = (),
        ignore: tuple[str, ...] = (),
        *,
        strict: bool = False,
        settings_file: str | None = None,
        origin: str = "",
        settings_criteria: tuple[tuple[str, float], ...] = (),
    ) -> Result:
        """Only the checks and warnings whose code starts with a ``select`` prefix (all when empty) and no
        ``ignore`` prefix; ``strict``: a warning left fails the result too.

        ``settings_file`` and ``origin`` (where the selection came from) are recorded in
        :attr:`selection`; a settings file that leaves no check of a family (S, I, M) this
        file has adds warning W110, which no selection removes.
        """

        def chosen(code: str) -> bool:
            return (not select or code.startswith(select)) and not (ignore and code.startswith(ignore))

        checks = tuple(c for c in self.checks if chosen(c.code))
        warnings = tuple(w for w in self.warnings if chosen(w.code) or w.code in criteria.RUN_WARNINGS)
        dropped = {c.code for c in self.checks if not chosen(c.code)} | {w.code for w in self.warnings}
        dropped -= {w.code for w in warnings}
        if "settings file" in origin:
            warnings += self._switched_off(checks, settings_file, select, ignore)
        judged = [w for w in warnings if w.code not in criteria.RUN_WARNINGS]
        failing = any(c.status == "fail" for c in checks) or (strict and bool(judged))
        status: Status = "fail" if failing else "pass"
        risk = risk_of(checks, self.criteria.get("separation", 0.2))
        if strict and judged and not any(c.status == "fail" for c in checks):
            codes = ", ".join(dict.fromkeys(w.code for w in judged))
            risk = Risk(risk.partial_system, f"plausibility warnings fail this strict run ({codes}); {risk.message}")
        selection = Selection(
            settings_file, origin, tuple(select), tuple(ignore), tuple(sorted(dropped)), settings_criteria
        )
        return replace(
            self, checks=checks, warnings=warnings, status=status, risk=risk, strict=strict, selection=selection
        )

    def _switched_off(
        self, kept: tuple[Check, ...], settings_file: str | None, select: tuple[str, ...], ignore: tuple[str, ...]
    ) -> tuple[PlausibilityWarning, ...]:
        """W110 for each family of checks this file has that the settings file's selection leaves empty."""
        out = []
        chosen = choice_text(select, ignore)
        for letter, family in criteria.FAMILIES.items():
            if any(c.code.startswith(letter) for c in self.checks) and not any(c.code.startswith(letter) for c in kept):
                message = f"{settings_file} leaves no {letter} check ({family}) for this file: {chosen}"
                out.append(PlausibilityWarning(code="W110", message=message, key=""))
        return tuple(out)

    def to_dict(self) -> dict[str, Any]:
        """The JSON result record (stable key order, lists for tuples)."""
        d = _plain(self)
        d["frequencies_hz"] = d.pop("frequencies")
        d["error"] = None
        return {k: d[k] for k in RECORD_KEYS}


def modes_kept(count: int, cutoff_hz: float | None, separation: float, *, capped: bool = False) -> str:
    """How many bending modes a reduced model has, and why: the explicit count or the cut-off.

    ``capped``: "auto" stopped at its most modes with full-FE modes still below the cut-off.
    """
    n = f"{count} bending mode{'s' if count > 1 else ''}"
    if cutoff_hz is None:
        return f"{n} (as [model] bending_modes = {count})"
    top = cutoff_hz / (criteria.CUTOFF_FACTOR * (1.0 + separation))
    rule = f"{criteria.CUTOFF_FACTOR:g} × (1 + {separation:.0%}) × {top:.2f} Hz (the highest excitation) = {cutoff_hz:.1f} Hz"
    if capped:
        return (
            f'{n}, the most [model] bending_modes = "auto" keeps: further full-FE modes lie below {rule}; '
            "they are left out of the response and judged by S205 alone"
        )
    return f'{n} ([model] bending_modes = "auto": every free–free mode whose mounted frequency lies below {rule})'


#: The paper's partial systems (§5): the mounted bending frequency and the two rigid-body ones.
_PARTIAL = ("S101", "S102", "S103", "I101", "I102")


#: Checks of the frame's own modes (its bending and torsion, and the full FE's modes left out).
_FRAME_CODES = ("S101", "S205", "S310", "S311", "S312", "S313", "S314", "S315")


def risk_of(checks: tuple[Check, ...], separation: float) -> Risk:
    """The risk line: the worst failing check, or else the partial system nearest its limit (paper §5).

    The paper judges bending and rigid-body motion separately (S101–S103,
    I101–I102); the spatial analysis adds the six rigid-body modes (S301–S306,
    I201–I206) and the frame's modes in space (S310–S315) as partial systems of the same kind.
    When any check fails, the line names the failure instead, so that it never
    points at a margin while another check fails.
    """
    failing = [c for c in checks if c.status == "fail"]
    partial = [c for c in checks if c.code in _PARTIAL or c.code.startswith(("S30", "I20", "S31"))]
    pool = failing or partial or list(checks)
    if not pool:
        return Risk("rigid", "no checks selected")
    worst = min(pool, key=lambda c: c.normalised_margin)
    name = worst.frequency_name or ""
    twist = worst.code in ("S312", "S314") or "torsion" in name
    elastic = worst.code in _FRAME_CODES or twist or "bending" in name or "lateral" in name
    system: Literal["bending", "rigid"] = "bending" if elastic else "rigid"
    what = {"bending": "bending of the frame", "rigid": "rigid-body motion on the mounts"}[system]
    if twist:
        what = "torsion of the frame"
    elif worst.code in ("S205", "S315"):
        what = "a mode of the frame the reduced model leaves out"
    if worst.kind == "static":
        what = _STATIC_WORDS.get(worst.code, "the mounts' statics")
    verdict = "fails" if worst.status == "fail" else "governs"
    return Risk(system, f"{what} {verdict} ({worst.code}): {_risk_detail(worst, separation)}")


#: What each static check judges, for the risk line.
_STATIC_WORDS = {
    "M101": "a mount's static load",
    "M102": "a mount's static deflection",
    "M103": "the mounts' level difference",
    "M104": "a mount in tension",
    "M105": "a mount's peak load",
    "M106": "a mount's travel to its snubber",
}


def _risk_detail(c: Check, separation: float) -> str:
    if c.kind == "separation":
        margin = float(c.margin or 0.0)
        side = "above" if margin >= 0 else "below"
        return (
            f"{c.frequency_name} = {c.frequency_hz:.2f} Hz is {abs(margin):.0%} {side} "
            f"{c.excitation} ({c.excitation_hz:.4g} Hz; ±{separation:.0%} required)"
        )
    if c.kind == "isolation":
        # "rigid-body p_T1" -> p_T1; "rigid-body mode 6 (roll)" stays whole
        name = c.frequency_name.split()[-1] if c.frequency_name.startswith("rigid-body p_") else c.frequency_name
        return f"isolation ratio f_rotor / {name} = {c.margin:.2f} (at least {c.required:g} required)"
    return c.name


_SCALARS = (int, float, str, bool, type(None))


def _plain(value: Any) -> Any:
    """Dataclasses to dicts, tuples to lists (``dataclasses.asdict`` deep-copies: 5× slower)."""
    if hasattr(value, "__dataclass_fields__"):
        return {k: v if type(v) in _SCALARS else _plain(v) for k, v in vars(value).items()}
    if isinstance(value, (list, tuple)):
        return [v if type(v) in _SCALARS else _plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def worst_over_tolerance(checks: Sequence[Check]) -> list[Check]:
    """Per judged frequency (code and name), its check with the smallest margin over the tolerance."""
    worst: dict[tuple[str, str], Check] = {}
    for c in checks:
        if c.frequency_range_hz is None:
            continue
        key = (c.code, c.frequency_name)
        if key not in worst or c.normalised_margin < worst[key].normalised_margin:
            worst[key] = c
    return list(worst.values())
