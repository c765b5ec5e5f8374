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
from dgvib.analysis.result import (
    FORMAT_VERSION,
    ROTOR,
    Check,
    CheckStatus,
    Frequencies,
    HarmonicResponse,
    IsoEvaluation,
    Modal,
    Mode,
    MountResult,
    Response,
    Result,
    Risk,
    Static,
)
from dgvib.errors import ModelError
from dgvib.io.locate import line_of
from dgvib.io.machine import Machine
from dgvib.model import mounted
from dgvib.physics import criteria, frame, modal, static
from dgvib.standards import iso8528

TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class Excitation:
    """An excitation frequency to keep clear of. [Hz]"""

    name: str
    frequency: float


def excitations(machine: Machine) -> list[Excitation]:
    """The rotor excitation (1× shaft speed) first, then the file's further excitations.

    An excitation at the frequency of an earlier one (a 1st-order couple at the
    rotor's) is left out: its checks would repeat the earlier one's.
    """
    shaft = machine.rotor.speed / 60.0
    out = [Excitation(ROTOR, shaft)]
    for e in machine.excitations:
        f = e.order * shaft if e.order is not None else float(e.frequency or 0.0)
        if all(abs(f - o.frequency) > 1e-9 * f for o in out):
            out.append(Excitation(e.name, f))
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


def bending_mode(
    machine: Machine, points: list[float] | np.ndarray, elements: int = frame.DEFAULT_ELEMENTS
) -> BendingMode:
    """FE of the machine's frame with nodes at ``points`` (mounts, force), and its first bending mode.

    Depends on the frame only (not on the mounts' stiffness), so `dgvib select`
    computes it once for a whole design space.
    """
    bm = mounted.bending_modes(machine, points, 1, elements)
    return BendingMode(
        bm.model, bm.g[:, 0], float(bm.M[0]), float(bm.C[0]), bm.m, bm.J, float(bm.m1[0]), float(bm.m2[0])
    )


def _require_finite(result: Result) -> None:
    """Refuse results that floating point could not represent (absurd magnitudes in the file)."""
    f, r = result.frequencies, result.response
    numbers = [
        result.mass,
        result.centre_of_mass,
        f.free_bending,
        f.mounted_bending,
        *f.rigid,
        *f.coupled,
        *f.full_fe,
        *vars(result.modal).values(),
        r.force,
        r.A_phi,
        r.A_y,
        r.A_alpha,
        r.max_deflection,
        *r.mount_forces,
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
    ms = mounted.mounted_set(machine, elements)
    bm = ms.modes
    n_bend = bm.count
    fm, x_c = bm.model, ms.centre_of_mass
    x_mount = ms.mount_x
    c_mount = ms.mount_stiffness.real * ms.counts

    # The paper's partial systems and constants use the first bending mode (eq. 20–25).
    g_mount = bm.at(x_mount)[:, 0]
    g_xf = float(bm.at([rotor.x])[0, 0])
    xm = x_mount - x_c
    c0, cx, k, cg2, c2, c3 = (float(v) for v in modal.mount_sums(c_mount, xm, g_mount))
    big_m, big_c = float(bm.M[0]), float(bm.C[0])
    c1 = big_c + cg2
    if not c0 * k - cx * cx > 1e-12 * c0 * k:
        raise ModelError(
            "the mounts give no pitch stiffness (C0·K − Cx² ≈ 0): place mounts at two or more positions", key="mounts"
        )

    p_c = float(modal.free_bending_frequency(big_c, big_m))
    p_b = float(modal.mounted_bending_frequency(c1, big_m))
    p_t = modal.rigid_body_frequencies(bm.m, bm.J, c0, cx, k)
    kr3, mr3 = modal.reduced_matrices(big_m, bm.m, bm.J, c1, c2, c3, c0, cx, k)
    coupled = ms.coupled
    p_cpl, shares = coupled.p, coupled.shares
    names = mounted.coordinate_names(n_bend)
    try:
        p_paper = p_cpl if n_bend == 1 else modal.coupled_modes(kr3, mr3)[0]
        full = np.sqrt(frame.mounted_modes(fm, x_mount, c_mount, n_bend + 3))
    except np.linalg.LinAlgError:
        raise ModelError(
            "the reduced stiffness matrix is not positive definite: the mounts do not hold the frame", key="mounts"
        ) from None

    # Forced response of every harmonic at the rated speed, hysteretic damping, eq. (26).
    x_fine = mounted.frame_points(fm.nodes)
    responses = []
    for h in ms.harmonics:
        amp = ms.amplitudes(h, [rotor.speed])[0]
        if not np.all(np.isfinite(amp)):
            raise ModelError(
                f"undamped resonance at the rotor speed ({h.name}): the response is unbounded; give the mounts a loss_factor",
                key="mounts",
            )
        y_fine = ms.deflection(amp, x_fine)
        if not np.all(np.isfinite(y_fine)):
            raise ModelError(
                f"the response to {h.name} overflows floating point (a value far outside engineering magnitudes)",
                key=h.where,
                line=line_of(machine.source.lines, h.key) if machine.source else None,
            )
        worst = int(np.argmax(np.abs(y_fine)))
        responses.append(
            (
                h,
                amp,
                y_fine,
                HarmonicResponse(
                    name=h.name,
                    kind=h.kind,
                    frequency_hz=float(h.frequency_at(rotor.speed)),
                    load=float(h.load_at(rotor.speed, rotor.speed)),
                    max_deflection=float(abs(y_fine[worst])),
                    max_deflection_x=float(x_fine[worst]),
                    mount_forces=tuple(float(v) for v in np.abs(ms.mount_forces(amp))),
                    hull_force=float(abs(ms.hull_force(amp))),
                ),
            )
        )
    rotor_load, amp, _, rotor_response = responses[0]
    static_result = _static(machine, bm.m, xm)

    freq = Frequencies(
        free_bending=p_c / TWO_PI,
        mounted_bending=p_b / TWO_PI,
        rigid=(float(p_t[0]) / TWO_PI, float(p_t[1]) / TWO_PI),
        coupled=tuple(float(p) / TWO_PI for p in p_cpl),
        full_fe=tuple(float(p) / TWO_PI for p in full[:-1]),
        next_full_fe=float(full[-1]) / TWO_PI,
    )
    modes = tuple(
        Mode(
            frequency_hz=freq.coupled[j],
            name=coupled.names[j],
            shares={names[i]: float(shares[i, j]) for i in range(n_bend + 2)},
        )
        for j in range(n_bend + 2)
    )
    checks = _checks(machine, freq, modes) + _static_checks(machine, static_result)
    checks = _waive(machine, checks, today or dt.date.today())
    source = machine.source
    return Result(
        file=source.file if source else None,
        machine=machine.machine.name,
        status="fail" if any(c.status == "fail" for c in checks) else "pass",
        excitation_hz=rotor.speed / 60.0,
        mass=bm.m,
        centre_of_mass=x_c,
        frequencies=freq,
        modal=Modal(big_m, bm.m, bm.J, big_c, c0, cx, k, c1, c2, c3, float(bm.m1[0]), float(bm.m2[0]), g_xf),
        modes=modes,
        reduction_error=tuple(float(a / b - 1.0) for a, b in zip(p_cpl, full)),
        response=Response(
            force=rotor_response.load,
            A_phi=float(abs(amp[0])),
            A_y=float(abs(amp[n_bend])),
            A_alpha=float(abs(amp[n_bend + 1])),
            max_deflection=rotor_response.max_deflection,
            max_deflection_x=rotor_response.max_deflection_x,
            mount_forces=rotor_response.mount_forces,
        ),
        static=static_result,
        iso8528=_iso8528(machine, ms, [(h, a) for h, a, _, _ in responses], x_fine),
        mounts=tuple(MountResult(m.name, m.x, m.count, float(m.stiffness or 0.0)) for m in mounts),
        checks=checks,
        risk=_risk(checks, machine.criteria.separation),
        unbalance_basis=mounted.rotor_harmonic(machine)[1],
        provenance={
            "dgvib": __version__,
            "format": FORMAT_VERSION,
            "sha256": source.sha256 if source else None,
        },
        bending_modes=n_bend,
        excitations={e.name: e.frequency for e in excitations(machine)},
        criteria={k: float(v) for k, v in machine.criteria.model_dump().items()},
        paper_reduction_error=tuple(float(a / b - 1.0) for a, b in zip(p_paper, full)),  # type: ignore[arg-type]
        harmonics=tuple(r for _, _, _, r in responses),
    )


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
    j = int(name.split("_")[-1]) - 1
    return freq.coupled[j], f"coupled mode {j + 1} ({modes[j].name})"


def _judged(rule: criteria.Rule, modes: tuple[Mode, ...]) -> list[criteria.Rule]:
    """The rule, or for S204 one rule per coupled mode beyond the third (bending_modes > 1)."""
    if rule.frequency != "coupled_higher":
        return [rule]
    return [replace(rule, frequency=f"coupled_{j + 1}") for j in range(3, len(modes))]


def _checks(machine: Machine, freq: Frequencies, modes: tuple[Mode, ...]) -> tuple[Check, ...]:
    exc = excitations(machine)
    source = machine.source
    lines = source.tables if source else {}
    out: list[Check] = []
    for rule in criteria.RULES:
        if rule.kind == "static":
            continue  # _static_checks
        out.extend(_judge(machine, rule, freq, modes, exc, lines))
    return tuple(out)


def _judge(
    machine: Machine,
    general: criteria.Rule,
    freq: Frequencies,
    modes: tuple[Mode, ...],
    exc: list[Excitation],
    lines: dict[tuple[str | int, ...], int],
) -> list[Check]:
    crit = machine.criteria
    out: list[Check] = []
    for rule in _judged(general, modes):
        f, label = _frequency_of(rule, freq, modes)
        # Where to look in the file: the frame for bending, the mounts for rigid-body motion.
        bending = rule.frequency == "mounted_bending" or (rule.frequency.startswith("coupled_") and "bending" in label)
        key = "frame" if bending else "mounts"
        line = line_of(lines, ("frame",) if bending else ("mounts", 0))
        if rule.kind == "separation":
            for e in exc:
                margin = float(criteria.separation_margin(f, e.frequency))
                ok = bool(criteria.separation_passes(margin, crit.separation))
                out.append(
                    Check(
                        rule.code,
                        "separation",
                        f"{label} vs {e.name}",
                        label,
                        f,
                        e.name,
                        e.frequency,
                        margin,
                        crit.separation,
                        "pass" if ok else "fail",
                        key,
                        line,
                    )
                )
        else:
            rotor = exc[0]
            ratio = float(criteria.isolation_ratio(rotor.frequency, f))
            ok = ratio >= crit.isolation_ratio
            out.append(
                Check(
                    rule.code,
                    "isolation",
                    f"isolation of {label} from {rotor.name}",
                    label,
                    f,
                    rotor.name,
                    rotor.frequency,
                    ratio,
                    crit.isolation_ratio,
                    "pass" if ok else "fail",
                    key,
                    line,
                )
            )
    return out


_ISO_QUANTITIES = ("displacement_mm", "velocity_mm_s", "acceleration_m_s2")


def _iso8528(
    machine: Machine, ms: mounted.MountedSet, solved: list[tuple[mounted.Harmonic, np.ndarray]], x_fine: np.ndarray
) -> IsoEvaluation | None:
    """Frame vibration at rated speed against ISO 8528-9, when the rated power is given.

    Overall r.m.s. over every harmonic load (:func:`dgvib.model.mounted.overall_rms`),
    the largest along the frame and at the frame ends and mounts.
    """
    power = machine.machine.power
    if power is None:
        return None
    speed = machine.rotor.speed
    named = mounted.locations(machine)
    x_all = np.concatenate([x_fine, [x for _, x in named]])
    y = np.stack([ms.deflection(a, x_all) for _, a in solved])
    f = np.array([float(h.frequency_at(speed)) for h, _ in solved])
    # mm, mm/s and m/s² at every point.
    measured = np.stack(
        [mounted.overall_rms(y, f, 0) * 1e3, mounted.overall_rms(y, f, 1) * 1e3, mounted.overall_rms(y, f, 2)]
    )
    if not np.all(np.isfinite(measured)):
        culprit = solved[int(np.argmax(np.abs(y).max(axis=1)))][0]
        raise ModelError(
            f"the vibration under {culprit.name} overflows floating point (a value far outside engineering magnitudes)",
            key=culprit.where,
            line=line_of(machine.source.lines, culprit.key) if machine.source else None,
        )
    row = iso8528.limit_row(speed, power)
    limits = (row.displacement, row.velocity, row.acceleration) if row is not None else (None, None, None)

    def verdicts(q: int, v: float) -> tuple[str, str]:
        lim = limits[q]
        if lim is None:
            return "no limit", "no limit"
        engine = iso8528.evaluate(v, lim.engine, lim.engine) if lim.engine is not None else "no limit"
        return iso8528.evaluate(v, lim.value1, lim.value2), engine

    values = {}
    for q, key in enumerate(_ISO_QUANTITIES):
        v = float(measured[q, : x_fine.size].max())
        lim = limits[q]
        generator, engine = verdicts(q, v)
        values[key] = {
            "value": v,
            "engine": lim.engine if lim is not None else None,
            "value1": lim.value1 if lim is not None else None,
            "value2": lim.value2 if lim is not None else None,
            "generator": generator,
            "engine_status": engine,
        }
    points = []
    for j, (name, x) in enumerate(named):
        col = x_fine.size + j
        point: dict[str, object] = {"name": name, "x": float(x)}
        found = []
        for q, key in enumerate(_ISO_QUANTITIES):
            point[key] = float(measured[q, col])
            found.append(verdicts(q, float(measured[q, col])))
        point["generator"] = _worst([g for g, _ in found])
        point["engine_status"] = _worst([e for _, e in found])
        points.append(point)
    if row is None:
        return IsoEvaluation(None, False, iso8528.NO_ROW, values, tuple(points))
    return IsoEvaluation(f"{row.speed_band} r/min, {row.power_band} kW", row.uncertain, row.note, values, tuple(points))


_SEVERITY = ("no limit", "acceptable", "assess", "fail")


def _worst(statuses: list[str]) -> str:
    return max(statuses, key=_SEVERITY.index)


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
            out.append(
                Check(
                    "M101",
                    "static",
                    f"static load of {m.name} vs its rating",
                    m.name,
                    None,
                    "gravity",
                    None,
                    load,
                    m.rated_load,
                    "pass" if load <= m.rated_load else "fail",
                    key,
                    line,
                )
            )
        if m.max_deflection is not None:
            out.append(
                Check(
                    "M102",
                    "static",
                    f"static deflection of {m.name} vs its maximum",
                    m.name,
                    None,
                    "gravity",
                    None,
                    defl,
                    m.max_deflection,
                    "pass" if defl <= m.max_deflection else "fail",
                    key,
                    line,
                )
            )
    limit = machine.criteria.max_level_difference
    out.append(
        Check(
            "M103",
            "static",
            "level difference between mounts",
            "level difference",
            None,
            "gravity",
            None,
            st.level_difference,
            limit,
            "pass" if st.level_difference <= limit else "fail",
            "mounts",
            line_of(lines, ("mounts",)),
        )
    )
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
