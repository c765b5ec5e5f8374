"""Orchestration: a validated :class:`Machine` in, a :class:`Result` out.

Converts the file's units to SI once, calls the physics core, and packages the
numbers. No I/O and no rendering here.
"""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from dgvib import __version__
from dgvib.config.locate import line_of
from dgvib.config.model import Machine
from dgvib.errors import InputError, ModelError
from dgvib.physics import criteria, frame, iso8528, modal, response, static
from dgvib.result import (
    FORMAT_VERSION,
    ROTOR,
    Check,
    CheckStatus,
    Frequencies,
    IsoEvaluation,
    Modal,
    Mode,
    MountResult,
    Response,
    Result,
    Risk,
    Static,
)

TWO_PI = 2.0 * np.pi
COORDINATES = ("bending", "bounce", "pitch")


@dataclass(frozen=True)
class Excitation:
    """An excitation frequency to keep clear of. [Hz]"""

    name: str
    frequency: float


def excitations(machine: Machine) -> list[Excitation]:
    """The rotor excitation (1× shaft speed) first, then the file's further excitations."""
    shaft = machine.rotor.speed / 60.0
    out = [Excitation(ROTOR, shaft)]
    for e in machine.excitations:
        out.append(Excitation(e.name, e.order * shaft if e.order is not None else float(e.frequency or 0.0)))
    return out


def analyse(machine: Machine, *, elements: int = frame.DEFAULT_ELEMENTS, today: dt.date | None = None) -> Result:
    # Overflow shows up as a clear ModelError below, not as numpy warnings.
    with np.errstate(all="ignore"):
        result = _analyse(machine, elements, today)
    _require_finite(result)
    return result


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
        return self.model.rows(x) @ self.g


def bending_mode(machine: Machine, points: list[float] | np.ndarray, elements: int = frame.DEFAULT_ELEMENTS) -> BendingMode:
    """FE of the machine's frame with nodes at ``points`` (mounts, force), and its first bending mode.

    Depends on the frame only (not on the mounts' stiffness), so `dgvib select`
    computes it once for a whole design space.
    """
    fr = machine.frame
    fm = frame.frame_model(
        fr.stations,
        fr.mass_per_length,
        fr.bending_stiffness,
        mass_x=[m.x for m in fr.masses],
        mass=[m.mass for m in fr.masses],
        inertia=[m.inertia for m in fr.masses],
        points=points,
        elements=elements,
    )
    try:
        lam, shapes = frame.free_modes(fm, 1)
    except np.linalg.LinAlgError:
        raise ModelError(
            "the frame's finite-element stiffness is numerically singular (extreme ratios of section stiffness?)",
            key="frame.bending_stiffness",
        ) from None
    g = frame.normalise_shape(shapes[:, 0])
    mass, r = fm.mass, fm.rigid
    # Modal constants as FE quadratic forms (physics.md §6). C = p_c²·M uses
    # the accurately solved eigenvalue instead of re-forming gᵀKg, which loses
    # digits to the huge element stiffnesses.
    big_m = float(g @ mass @ g)
    return BendingMode(
        model=fm,
        g=g,
        M=big_m,
        C=float(lam[0] * big_m),
        m=float(r[:, 0] @ mass @ r[:, 0]),
        J=float(r[:, 1] @ mass @ r[:, 1]),
        m1=float(r[:, 0] @ mass @ g),
        m2=float(r[:, 1] @ mass @ g),
    )


def _require_finite(result: Result) -> None:
    """Refuse results that floating point could not represent (absurd magnitudes in the file)."""
    f, r = result.frequencies, result.response
    numbers = [
        result.mass, result.centre_of_mass, f.free_bending, f.mounted_bending, *f.rigid, *f.coupled, *f.full_fe,
        *vars(result.modal).values(), r.force, r.A_phi, r.A_y, r.A_alpha, r.max_deflection, *r.mount_forces,
        *(c.margin for c in result.checks),
    ]
    if not np.all(np.isfinite(numbers)):
        raise ModelError(
            "the analysis overflows floating point (a value in the file is far outside engineering magnitudes)",
            key="frame",
        )


def _analyse(machine: Machine, elements: int, today: dt.date | None) -> Result:
    """Run the paper's design check on one machine.

    Parameters
    ----------
    machine : Machine
        A validated machine description (:func:`dgvib.load`).
    elements : int
        Target number of finite elements along the frame.
    today : datetime.date, optional
        The date waivers are judged on (default: today).

    Raises
    ------
    ModelError
        For an ill-posed model (no pitch stiffness, non-positive-definite
        reduced stiffness, undamped resonance at the rotor speed).
    """
    mounts = machine.mounts
    rotor = machine.rotor
    for i, m in enumerate(mounts):
        if m.stiffness is None:
            raise InputError(
                f"no stiffness: group {m.group!r} is to be chosen from a catalogue with `dgvib select --write`",
                key=f"mounts[{i}].stiffness",
                line=line_of(machine.source.lines, ("mounts", i)) if machine.source else None,
            )
    per_mount_c = np.array([float(m.stiffness or 0.0) for m in mounts])
    x_mount = np.array([m.x for m in mounts])
    c_mount = per_mount_c * np.array([m.count for m in mounts])
    eta = np.array([m.loss_factor for m in mounts])

    bm = bending_mode(machine, [*x_mount, rotor.x], elements)
    fm, g_dof, x_c = bm.model, bm.g, bm.model.centre_of_mass
    big_m, big_c, m_total, j_pitch, m1, m2 = bm.M, bm.C, bm.m, bm.J, bm.m1, bm.m2

    g_mount = fm.rows(x_mount) @ g_dof
    g_xf = float((fm.rows([rotor.x]) @ g_dof)[0])
    xm = x_mount - x_c
    xf = rotor.x - x_c

    c0, cx, k, cg2, c2, c3 = (float(v) for v in modal.mount_sums(c_mount, xm, g_mount))
    c1 = big_c + cg2
    if not c0 * k - cx * cx > 1e-12 * c0 * k:
        raise ModelError("the mounts give no pitch stiffness (C0·K − Cx² ≈ 0): place mounts at two or more positions", key="mounts")

    p_c = float(modal.free_bending_frequency(big_c, big_m))
    p_b = float(modal.mounted_bending_frequency(c1, big_m))
    p_t = modal.rigid_body_frequencies(m_total, j_pitch, c0, cx, k)
    kr, mr = modal.reduced_matrices(big_m, m_total, j_pitch, c1, c2, c3, c0, cx, k)
    try:
        p_cpl, vectors = modal.coupled_modes(kr, mr)
        full = np.sqrt(frame.mounted_modes(fm, x_mount, c_mount, 3))
    except np.linalg.LinAlgError:
        raise ModelError("the reduced stiffness matrix is not positive definite: the mounts do not hold the frame", key="mounts") from None
    shares = modal.kinetic_energy_shares(vectors, mr)

    # Forced response with hysteretic mount damping, eq. (26).
    omega = float(response.circular_frequency(rotor.speed))
    if rotor.unbalance is not None:
        unbalance = rotor.unbalance
        basis = f"unbalance U = {rotor.unbalance:g} kg·m (given)"
    else:
        grade = float(rotor.balance_grade) if rotor.balance_grade is not None else response.default_balance_grade(rotor.speed)
        unbalance = float(response.grade_unbalance(float(rotor.mass or 0.0), grade * 1e-3, omega))
        given = "" if rotor.balance_grade is not None else " (assumed: no balance_grade given; ISO 21940-11 default for generators at this speed)"
        basis = f"ISO 21940-11 G {grade:g}{given} on a {rotor.mass:g} kg rotor at {rotor.speed:g} rpm: U = {unbalance:.4g} kg·m"
    f0 = float(response.unbalance_force(unbalance, omega))
    c_complex = response.complex_stiffness(c_mount, eta)
    s0, sx, sk, sg2, s2, s3 = modal.mount_sums(c_complex, xm, g_mount)
    kr_damped, _ = modal.reduced_matrices(big_m, m_total, j_pitch, big_c + sg2, s2, s3, s0, sx, sk)
    try:
        amp = response.forced_amplitudes(kr_damped, mr, omega, response.unbalance_load(f0, g_xf, xf))
    except np.linalg.LinAlgError:
        raise ModelError(
            "undamped resonance at the rotor speed: the response is unbounded; give the mounts a loss_factor",
            key="mounts",
        ) from None
    x_fine = _fine_points(fm.nodes)
    y_fine = response.deflection(amp, frame.interpolate_shape(fm.nodes, g_dof, x_fine), x_fine - x_c)
    worst = int(np.argmax(np.abs(y_fine)))
    y_mount = response.deflection(amp, g_mount, xm)
    per_mount = per_mount_c * (1.0 + 1j * eta)
    static_result = _static(machine, m_total, xm)

    freq = Frequencies(
        free_bending=p_c / TWO_PI,
        mounted_bending=p_b / TWO_PI,
        rigid=(float(p_t[0]) / TWO_PI, float(p_t[1]) / TWO_PI),
        coupled=tuple(float(p) / TWO_PI for p in p_cpl),  # type: ignore[arg-type]
        full_fe=tuple(float(p) / TWO_PI for p in full),  # type: ignore[arg-type]
    )
    modes = tuple(
        Mode(
            frequency_hz=freq.coupled[j],
            name=COORDINATES[int(np.argmax(shares[:, j]))],  # type: ignore[arg-type]
            shares={COORDINATES[i]: float(shares[i, j]) for i in range(3)},
        )
        for j in range(3)
    )
    checks = _checks(machine, freq, modes) + _static_checks(machine, static_result)
    checks = _waive(machine, checks, today or dt.date.today())
    source = machine.source
    return Result(
        file=source.file if source else None,
        machine=machine.machine.name,
        status="fail" if any(c.status == "fail" for c in checks) else "pass",
        excitation_hz=rotor.speed / 60.0,
        mass=m_total,
        centre_of_mass=x_c,
        frequencies=freq,
        modal=Modal(big_m, m_total, j_pitch, big_c, c0, cx, k, c1, c2, c3, m1, m2, g_xf),
        modes=modes,  # type: ignore[arg-type]
        reduction_error=tuple(float(a / b - 1.0) for a, b in zip(p_cpl, full)),  # type: ignore[arg-type]
        response=Response(
            force=f0,
            A_phi=float(abs(amp[0])),
            A_y=float(abs(amp[1])),
            A_alpha=float(abs(amp[2])),
            max_deflection=float(abs(y_fine[worst])),
            max_deflection_x=float(x_fine[worst]),
            mount_forces=tuple(float(v) for v in np.abs(per_mount * y_mount)),
        ),
        static=static_result,
        iso8528=_iso8528(machine, float(np.abs(y_fine).max()), rotor.speed / 60.0),
        mounts=tuple(MountResult(m.name, m.x, m.count, float(m.stiffness or 0.0)) for m in mounts),
        checks=checks,
        risk=_risk(checks, machine.criteria.separation),
        unbalance_basis=basis,
        provenance={
            "dgvib": __version__,
            "format": FORMAT_VERSION,
            "sha256": source.sha256 if source else None,
        },
    )


def _fine_points(nodes: np.ndarray, per_element: int = 4) -> np.ndarray:
    """Nodes and ``per_element − 1`` points inside each element. [m]"""
    s = np.linspace(0.0, 1.0, per_element + 1)[:-1]
    inner = (nodes[:-1, None] + s[None, :] * np.diff(nodes)[:, None]).ravel()
    return np.append(inner, nodes[-1])


_LABELS = {
    "mounted_bending": "mounted bending p",
    "rigid_1": "rigid-body p_T1",
    "rigid_2": "rigid-body p_T2",
}


def _frequency_of(rule: criteria.Rule, freq: Frequencies, modes: tuple[Mode, ...]) -> tuple[float, str]:
    name = rule.frequency
    if name == "mounted_bending":
        return freq.mounted_bending, _LABELS[name]
    if name.startswith("rigid_"):
        return freq.rigid[int(name[-1]) - 1], _LABELS[name]
    j = int(name[-1]) - 1
    return freq.coupled[j], f"coupled mode {j + 1} ({modes[j].name})"


def _checks(machine: Machine, freq: Frequencies, modes: tuple[Mode, ...]) -> tuple[Check, ...]:
    crit = machine.criteria
    exc = excitations(machine)
    source = machine.source
    lines = source.tables if source else {}
    out: list[Check] = []
    for rule in criteria.RULES:
        if rule.kind == "static":
            continue  # _static_checks
        f, label = _frequency_of(rule, freq, modes)
        # Where to look in the file: the frame for bending, the mounts for rigid-body motion.
        bending = rule.frequency == "mounted_bending" or (rule.frequency.startswith("coupled_") and "bending" in label)
        key = "frame" if bending else "mounts"
        line = line_of(lines, ("frame",) if bending else ("mounts", 0))
        if rule.kind == "separation":
            for e in exc:
                margin = float(criteria.separation_margin(f, e.frequency))
                ok = bool(criteria.separation_passes(margin, crit.separation))
                out.append(Check(rule.code, "separation", f"{label} vs {e.name}", label, f, e.name, e.frequency, margin, crit.separation, "pass" if ok else "fail", key, line))
        else:
            rotor = exc[0]
            ratio = float(criteria.isolation_ratio(rotor.frequency, f))
            ok = ratio >= crit.isolation_ratio
            out.append(Check(rule.code, "isolation", f"isolation of {label} from {rotor.name}", label, f, rotor.name, rotor.frequency, ratio, crit.isolation_ratio, "pass" if ok else "fail", key, line))
    return tuple(out)


def _iso8528(machine: Machine, amplitude: float, frequency_hz: float) -> IsoEvaluation | None:
    """Largest frame vibration at rotor speed against ISO 8528-9, when the rated power is given.

    One harmonic (the rotor's): r.m.s. = 0-peak/√2; velocity ω·d, acceleration ω²·d.
    """
    power = machine.machine.power
    if power is None:
        return None
    row = iso8528.limit_row(machine.rotor.speed, power)
    d_rms = float(iso8528.overall_rms([amplitude], [frequency_hz]))  # m
    measured = {
        "displacement_mm": d_rms * 1e3,
        "velocity_mm_s": float(iso8528.velocity_from_displacement(d_rms, frequency_hz)) * 1e3,
        "acceleration_m_s2": float(iso8528.acceleration_from_displacement(d_rms, frequency_hz)),
    }
    if row is None:
        values = {k: {"value": v, "engine": None, "value1": None, "value2": None, "generator": "no limit", "engine_status": "no limit"}
                  for k, v in measured.items()}
        return IsoEvaluation(None, False, iso8528.NO_ROW, values)
    values = {}
    for key, limits in (("displacement_mm", row.displacement), ("velocity_mm_s", row.velocity), ("acceleration_m_s2", row.acceleration)):
        v = measured[key]
        values[key] = {
            "value": v,
            "engine": limits.engine,
            "value1": limits.value1,
            "value2": limits.value2,
            "generator": iso8528.evaluate(v, limits.value1, limits.value2),
            "engine_status": iso8528.evaluate(v, limits.engine, limits.engine) if limits.engine is not None else "no limit",
        }
    return IsoEvaluation(f"{row.speed_band} r/min, {row.power_band} kW", row.uncertain, row.note, values)


def _static(machine: Machine, mass: float, x: np.ndarray) -> Static | None:
    """Static equilibrium when every mount has a static stiffness, else None."""
    mounts = machine.mounts
    if any(m.static_stiffness is None for m in mounts):
        return None
    cs = np.array([float(m.static_stiffness or 0.0) for m in mounts])
    count = np.array([m.count for m in mounts])
    y, alpha = static.equilibrium(mass, cs * count, x)
    d = static.deflections(y, alpha, x)
    return Static(
        sag=float(y),
        tilt=float(alpha),
        loads=tuple(float(v) for v in static.loads(cs, d)),
        deflections=tuple(float(v) for v in d),
        level_difference=float(d.max() - d.min()),
    )


def _static_checks(machine: Machine, st: Static | None) -> tuple[Check, ...]:
    """M101 load vs rated and M102 deflection vs maximum per mount entry; M103 level difference."""
    if st is None:
        return ()
    lines = machine.source.tables if machine.source else {}
    out: list[Check] = []
    for i, (m, load, defl) in enumerate(zip(machine.mounts, st.loads, st.deflections)):
        key, line = f"mounts[{i}]", line_of(lines, ("mounts", i))
        if m.rated_load is not None:
            out.append(Check("M101", "static", f"static load of {m.name} vs its rating", m.name, None, "gravity", None,
                             load, m.rated_load, "pass" if load <= m.rated_load else "fail", key, line))
        if m.max_deflection is not None:
            out.append(Check("M102", "static", f"static deflection of {m.name} vs its maximum", m.name, None, "gravity", None,
                             defl, m.max_deflection, "pass" if defl <= m.max_deflection else "fail", key, line))
    limit = machine.criteria.max_level_difference
    out.append(Check("M103", "static", "level difference between mounts", "level difference", None, "gravity", None,
                     st.level_difference, limit, "pass" if st.level_difference <= limit else "fail", "mounts",
                     line_of(lines, ("mounts",))))
    return tuple(out)


def _waive(machine: Machine, checks: tuple[Check, ...], today: dt.date) -> tuple[Check, ...]:
    """Mark failed checks covered by a waiver: "waived" while it holds, still "fail" once expired."""
    out = []
    for c in checks:
        match = [w for w in machine.waivers if w.code == c.code and w.excitation in (None, c.excitation)]
        if c.status != "fail" or not match:
            out.append(c)
            continue
        w = max(match, key=lambda w: w.expires)
        info = {"reason": w.reason, "approved_by": w.approved_by, "expires": w.expires.isoformat()}
        status: CheckStatus = "waived" if w.expires >= today else "fail"
        if status == "fail":
            info["expired"] = "true"
        out.append(replace(c, status=status, waiver=info))
    return tuple(out)


def _risk(checks: tuple[Check, ...], separation: float) -> Risk:
    """The partial system nearest its limit (paper §5: judge bending and rigid separately)."""

    def utilisation(c: Check) -> float:
        # Fraction of the allowed band used: 1 at the limit, above 1 failing.
        if c.kind == "separation":
            return separation / max(abs(c.margin), 1e-300)
        return c.required / max(c.margin, 1e-300)

    partial = [c for c in checks if c.code in ("S101", "S102", "S103", "I101", "I102")]
    worst = max(partial, key=utilisation)
    system: Literal["bending", "rigid"] = "bending" if worst.code == "S101" else "rigid"
    what = "bending of the frame" if system == "bending" else "rigid-body motion on the mounts"
    if worst.kind == "separation":
        side = "above" if worst.margin >= 0 else "below"
        detail = (
            f"{worst.frequency_name} = {worst.frequency_hz:.2f} Hz is {abs(worst.margin):.0%} {side} "
            f"{worst.excitation} ({worst.excitation_hz:.4g} Hz; ±{separation:.0%} required)"
        )
    else:
        detail = (
            f"isolation ratio f_rotor / {worst.frequency_name.split()[-1]} = {worst.margin:.2f} "
            f"(at least {worst.required:g} required)"
        )
    verdict = "fails" if worst.status == "fail" else "governs"
    return Risk(system, f"{what} {verdict}: {detail}")
