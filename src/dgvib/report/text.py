"""The human report of ``dgvib check``: rich on a terminal, plain text in a pipe.

Every amplitude is labelled 0-peak; every number carries its unit.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from typing import IO, Any

from dgvib.analysis.outcome import Outcome, selection_notes, summary_line
from dgvib.analysis.result import (
    ROTOR,
    Check,
    IsoEvaluation,
    MountResult,
    Result,
    Spatial,
    Static,
    closest_check,
    rigid_senses,
    spatial_mode_rows,
    worst_over_tolerance,
)
from dgvib.inert import shown, unforged
from dgvib.io.machine import MAX_BENDING_MODES
from dgvib.physics.criteria import DEFAULT_ISOLATION_RATIO, DEFAULT_SEPARATION
from dgvib.report import wording
from dgvib.report.console import add_row, literal
from dgvib.report.wording import apart

_STATUS_STYLE = {
    "pass": "bold green",
    "fail": "bold red",
    "error": "bold magenta",
    "waived": "bold yellow",
    "warning": "bold yellow",
}
_ISO_UNITS = {"displacement_mm": "mm", "velocity_mm_s": "mm/s", "acceleration_m_s2": "m/s²"}


def render(
    outcomes: Sequence[Outcome],
    file: IO[str],
    *,
    color: bool,
    width: int | None = None,
    concise: bool = False,
    problems: bool = False,
    skipped: Mapping[str, int] | None = None,
    inputs: bool = False,
) -> None:
    """Write the report of every file, then a one-line summary when there are several.

    ``concise``: only one line per finding (``file:line: CODE message``) and the
    summary, for CI logs. ``problems``: every problem of a file that could not be
    evaluated, each at its line (for a report written to a file; on a terminal they
    are on stderr). ``skipped``: what directory searches left out, by kind, for the summary.
    ``inputs``: echo the inputs that produced each result (``--verbose``: the review's record).
    """
    if concise:
        _concise(outcomes, file, problems, skipped)
        return
    from dgvib.report.console import console as make_console

    console = make_console(file, color=color, width=width)
    for i, outcome in enumerate(outcomes):
        if i:
            console.print()
        if outcome.result is not None:
            _result(console, outcome.result, outcome.file)
            if inputs:
                _inputs(console, outcome.result, outcome.sha256)
        elif outcome.error is not None:
            # The one-line message goes to stderr (cli); here a pointer only.
            console.print(
                f"[{_STATUS_STYLE['error']}]ERROR[/] {_escape(outcome.file)}: could not be evaluated [{outcome.error.code}]"
            )
            for p in outcome.error.problems if problems else ():
                where = f"{outcome.file}:{p.line}" if p.line else outcome.file
                what = f"{p.key}: {p.message}" if p.key else p.message
                console.print(f"  {_escape(where)}: {_escape(what)} [{p.code}]")
    if len(outcomes) > 1 or skipped:
        console.print()
        console.print(_escape(summary_line(outcomes, skipped)))


def _concise(
    outcomes: Sequence[Outcome], file: IO[str], problems: bool, skipped: Mapping[str, int] | None = None
) -> None:
    """One line per finding, ``file:line: CODE …``: each starts with the file's name, so each is
    shown inert and is no workflow command (:func:`dgvib.inert.unforged`)."""
    for o in outcomes:
        if o.error is not None and problems:
            file.write("".join(f"{p} [{p.code}]\n" for p in o.error.problems))
        if o.result is None:
            continue
        for c in o.result.failed:
            where = f"{o.file}:{c.line}" if c.line else o.file
            file.write(unforged(f"{shown(where)}: {c.code} {shown(c.name)}: {margin_text(c)}") + "\n")
        for w in o.result.warnings:
            where = f"{o.file}:{w.line}" if w.line else o.file
            what = f"{shown(w.key)}: {shown(w.message)}" if w.key else shown(w.message)
            file.write(unforged(f"{shown(where)}: {w.code} warning: {what}") + "\n")
    for note in selection_notes(outcomes):
        file.write(unforged(f"dgvib: {shown(note)}") + "\n")
    file.write(unforged(f"dgvib: {shown(summary_line(outcomes, skipped))}") + "\n")


def _escape(text: str) -> str:
    """Text from a file, for rich markup: inert and literal (:func:`dgvib.report.console.literal`)."""
    return literal(text)


def _pct(margin: float) -> str:
    return f"{margin:+.0%}"


def _status(status: str, upper: bool = False) -> str:
    return f"[{_STATUS_STYLE[status]}]{status.upper() if upper else status}[/]"


def _result(console: Any, r: Result, file: str) -> None:
    """The full report of one analysed file, section by section."""
    _heading(console, r, file)
    _natural_frequencies(console, r)
    _reduction(console, r, r.criteria.get("separation", DEFAULT_SEPARATION))
    _isolation(console, r)
    _tolerance(console, r)
    _rigid_body(console, r)
    _further_excitations(console, r)
    _forced_response(console, r)
    _harmonic_loads(console, r)
    if r.spatial is not None:
        _spatial_response(console, r.spatial)
    if r.iso8528 is not None:
        _iso8528(console, r.iso8528)
    if r.spatial is not None and r.spatial.static:
        _spatial_static(console, r.spatial)
    elif r.static is not None:
        _static_equilibrium(console, r.static, r.mounts)
    _waivers(console, r)
    _warnings(console, r, file)
    _verdict(console, r)


def _tolerance(console: Any, r: Result) -> None:
    """With stiffness tolerances: each judged frequency's range over them, at its worst excitation."""
    if r.tolerance is None:
        return
    t = r.tolerance
    extra = f" and {t.samples} samples (seed {t.seed})" if t.samples else ""
    spans = sorted({(lo, hi) for lo, hi in zip(t.low, t.high)})
    box = (
        f"× {spans[0][0]:.3g} … {spans[0][1]:.3g}"
        if len(spans) == 1
        else f"each entry within its own (from × {min(t.low):.3g} to × {max(t.high):.3g})"
    )
    table = _table(
        f"Over the mounts' stiffness tolerance: every dynamic stiffness {box} (all soft, all stiff{extra})",
        ("frequency", "left"),
        ("nominal Hz", "right"),
        ("range Hz", "right"),
        ("worst vs", "left"),
        ("margin", "right"),
        ("at", "left"),
        ("code", "left"),
        ("status", "left"),
    )
    for c in worst_over_tolerance(r.checks):
        low, high = c.frequency_range_hz or (0.0, 0.0)
        worth = f"{c.margin:.2f}" if c.kind == "isolation" else _pct(c.margin or 0.0)
        add_row(
            table,
            _escape(c.frequency_name),
            f"{c.nominal_hz or 0.0:.2f}",
            f"{low:.2f}–{high:.2f}",
            _escape(c.excitation),
            worth,
            _escape(c.worst_case or ""),
            c.code,
            _status(c.status),
        )
    console.print(table)
    console.print(
        "  every frequency is non-decreasing in every mount stiffness (Weyl), so all soft and all stiff bound it; "
        "the checks above are judged at the worst stiffness in that range (isolation ratios at the highest frequency)"
    )


def _warnings(console: Any, r: Result, file: str) -> None:
    """The plausibility warnings, each with its key and line; they fail the run only when it is strict."""
    if not r.warnings:
        return
    strict = " (the run is strict: they fail it)" if r.strict else " (they do not fail the run; --strict makes them)"
    console.print(f"[{_STATUS_STYLE['warning']}]Plausibility warnings[/]{strict}")
    for w in r.warnings:
        where = f"{file}:{w.line}" if w.line else file
        what = f"{_escape(w.key)}: {_escape(w.message)}" if w.key else _escape(w.message)
        console.print(f"  {w.code} {_escape(where)}: {what}")


def _heading(console: Any, r: Result, file: str) -> None:
    """Machine, file and status; mass, centre of mass and rotor speed."""
    fe = r.excitation_hz
    console.print(f"[bold]{_escape(r.machine)}[/]  ({_escape(file)})  {_status(r.status, upper=True)}")
    console.print(
        f"  mass {r.mass / 1000:.3g} t, centre of mass at x = {r.centre_of_mass:.3f} m; "
        f"rotor {fe * 60:.0f} rpm = {fe:.2f} Hz"
    )
    review = r.inputs.review if r.inputs is not None else {}
    if review:
        console.print("  " + "; ".join(f"{_REVIEW[k]} {_escape(v)}" for k, v in review.items()))
    note = r.selection.note
    if note is not None:
        console.print(f"  {_escape(note)}")


_REVIEW = {"project": "project", "revision": "revision", "author": "author", "checked_by": "checked by"}
#: The units of ``[rotor]``'s values as the inputs echo them (the file's own).
ROTOR_UNITS = {"speed": "rpm", "x": "m", "y": "m", "z": "m", "mass": "kg", "unbalance": "kg·m", "balance_grade": "mm/s"}


def _inputs(console: Any, r: Result, sha256: str | None) -> None:
    """The inputs that produced the result: the file's SHA-256, key figures, every mount entry, the criteria,
    the model's settings and the selection that applied."""
    if r.inputs is None:
        return
    i = r.inputs
    m = i.machine
    console.print()
    console.print(f"Inputs (SHA-256 of the file {sha256 or r.provenance.get('sha256') or '–'})")
    masses = ", ".join(f"{_escape(x['name'])} {x['mass'] / 1e3:.4g} t at x = {x['x']:g} m" for x in m["lumped_masses"])
    power = "–" if m["power_kw"] is None else f"{m['power_kw']:g} kW"
    console.print(
        f"  frame {m['length']:g} m in {m['sections']} sections, {m['frame_mass'] / 1e3:.4g} t; lumped masses: "
        f"{masses or 'none'}; rated power {power}; {m['analysis']} analysis"
        + (f", service {m['service']}" if m["service"] else ", the file's own load cases")
        + (f", short-circuit factor {m['short_circuit_factor']:g}" if m["short_circuit_factor"] else "")
        + (f", ship length {m['ship_length']:g} m" if m["ship_length"] else "")
    )
    rotor = ", ".join(
        f"{k} {v:g} {ROTOR_UNITS.get(k, '')}".rstrip() if isinstance(v, float) else f"{k} {_escape(str(v))}"
        for k, v in i.rotor.items()
    )
    console.print(f"  rotor: {rotor}")
    table = _table(
        None,
        ("mount", "left"),
        ("type", "left"),
        ("count", "right"),
        ("x, y, z m", "right"),
        ("k, k_lat, k_long kN/mm", "right"),
        ("static kN/mm", "right"),
        ("η", "right"),
        ("incl. °", "right"),
        ("rated, max kN", "right"),
        ("max defl., clearance mm", "right"),
        ("tolerance, factors", "right"),
    )
    for e in i.mounts:
        add_row(
            table,
            _escape(e["name"]),
            _escape(e.get("type", "–")),
            str(e["count"]),
            _listed((e.get("x"), e.get("y"), e.get("z")), 1.0, "{:g}"),
            _listed((e.get("stiffness"), e.get("stiffness_lateral"), e.get("stiffness_longitudinal")), 1e-6, "{:.4g}"),
            _listed((e.get("static_stiffness"),), 1e-6, "{:.4g}"),
            wording.given(e.get("loss_factor", 0.0), 1.0, "{:g}"),
            f"{e.get('inclination', 0.0):g}",
            _listed((e.get("rated_load"), e.get("max_load")), 1e-3, "{:.4g}"),
            _listed((e.get("max_deflection"), e.get("clearance")), 1e3, "{:.4g}"),
            _spread(e),
        )
    console.print(table)
    criteria = ", ".join(f"{k} {v:g}" for k, v in r.criteria.items())
    model = ", ".join(f"{k} {v}" for k, v in i.model.items())
    console.print(f"  criteria: {criteria} (m for the level difference); model: {model}")
    console.print(f"  selection: {_escape(r.selection.note or 'every check')}{'; strict' if r.strict else ''}")
    if r.spatial is not None and r.spatial.static:
        cases = "; ".join(f"{_escape(c.name)}: {_escape(c.definition)}" for c in r.spatial.static)
        console.print(f"  load cases ({_escape(r.spatial.load_cases_from or '')}): {cases}")


def _spread(entry: Mapping[str, Any]) -> str:
    """``±15 % × 0.9, 1.25`` of an entry's stiffness tolerance and factors, ``–`` without either."""
    parts = [f"±{entry['tolerance']:.0%}"] if entry.get("tolerance") is not None else []
    parts += ["× " + ", ".join(f"{f:g}" for f in entry["stiffness_factors"])] if entry.get("stiffness_factors") else []
    return " ".join(parts) or "–"


def _listed(values: Sequence[Any], scale: float, fmt: str) -> str:
    """``a / b / c`` of the values given (scaled), ``–`` for one not given."""
    return " / ".join(wording.given(v, scale, fmt) for v in values)


def _natural_frequencies(console: Any, r: Result) -> None:
    """Every natural frequency against the rotor 1×, with the check that judges it."""
    fe = r.excitation_hz
    sep = r.criteria.get("separation", DEFAULT_SEPARATION)
    table = _table(
        f"Natural frequencies vs rotor 1× ({fe:.2f} Hz), separation ±{sep:.0%} required",
        ("frequency", "left"),
        ("Hz", "right"),
        ("rpm", "right"),
        ("f/f_rotor", "right"),
        ("margin", "right"),
        ("limit", "right"),
        ("code", "left"),
        ("status", "left"),
    )
    for label, hz, check in _frequency_rows(r):
        cells = [_escape(label), f"{hz:.2f}", f"{hz * 60:.0f}", f"{hz / fe:.2f}"]
        if check is None:
            cells += ["", "", "", ""]
        else:
            cells += [_pct(check.margin or 0.0), f"±{check.required:.0%}", check.code, _status(check.status)]
        add_row(table, *cells)
    console.print(table)
    console.print("  coupled modes named by their largest share of kinetic energy")
    if r.frequency_tables is not None:
        console.print(
            "  "
            + wording.tables_note(
                r.frequency_tables.model_at_hz, r.frequency_tables.convergence, r.frequency_tables.stiffness
            )
        )
    if r.tolerance is not None:
        console.print(
            "  the frequencies are nominal; every margin and status is judged over the mounts' stiffness tolerance, at "
            "its worst (the table 'Over the mounts' stiffness tolerance' below)"
        )


def _frequency_rows(r: Result) -> Iterator[tuple[str, float, Check | None]]:
    """(label, Hz, rotor check or None) for each row of the natural-frequency table, in order."""
    f = r.frequencies
    rotor_checks = {(c.code, c.frequency_name): c for c in r.checks if c.excitation == ROTOR}
    # Reversed so that the first check of each code wins.
    by_code = {code: c for (code, _), c in reversed(list(rotor_checks.items()))}
    yield "p_c   free bending, eq. 18", f.free_bending, None
    yield "p     mounted bending, eq. 20", f.mounted_bending, by_code.get("S101")
    yield "p_T1  rigid body, eq. 22", f.rigid[0], by_code.get("S102")
    yield "p_T2  rigid body, eq. 22", f.rigid[1], by_code.get("S103")
    for j, mode in enumerate(r.modes):
        share = mode.shares[mode.name]
        # Coupled modes beyond the third share one code.
        code = f"S20{j + 1}" if j < 3 else "S204"
        check = rotor_checks.get((code, f"coupled mode {j + 1} ({mode.name})"))
        yield f"coupled {j + 1}  {mode.name} {share:.0%}", mode.frequency_hz, check
    for j, hz in enumerate(f.full_fe):
        yield f"full FE {j + 1}  reference", hz, None
    yield f"full FE {len(f.full_fe) + 1}  not in the reduced model", f.next_full_fe, by_code.get("S205")


def _isolation(console: Any, r: Result) -> None:
    """The isolation ratios f_rotor / p_T on one line, when there are isolation checks."""
    iso_checks = [c for c in r.checks if c.kind == "isolation"]
    if not iso_checks:
        return
    iso = r.criteria.get("isolation_ratio", DEFAULT_ISOLATION_RATIO)
    console.print(
        "  isolation f_rotor / p_T (at least "
        f"{iso:g} required): " + ", ".join(f"{c.code} {c.margin:.2f} {_status(c.status)}" for c in iso_checks)
    )


def _rigid_body(console: Any, r: Result) -> None:
    """The six rigid-body modes with their kinetic-energy distribution (spatial analysis), or the note
    that the analysis stayed in the vertical plane."""
    rb = r.rigid_body
    if rb is None:
        hint = _escape("give every [[mounts]] entry a y for the six-degree-of-freedom one")
        console.print(f"  vertical-plane analysis ({hint})")
        return
    coords = ("x", "y", "z", "rx", "ry", "rz")
    table = _table(
        "Rigid-body modes (six degrees of freedom), kinetic energy by coordinate",
        ("mode", "left"),
        ("Hz", "right"),
        *((f"{c} %", "right") for c in coords),
    )
    for k, (f, mode) in enumerate(zip(rb.frequencies_hz, rb.modes)):
        table.add_row(f"{k + 1} {mode['name']}", f"{f:.2f}", *(str(round(100 * mode["shares"][c])) for c in coords))
    console.print(table)
    x, y, z = rb.centre_of_mass
    console.print(f"  centre of mass at ({x:.3f}, {y:.3f}, {z:.3f}) m")
    _frame_in_space(console, r)


def _frame_in_space(console: Any, r: Result) -> None:
    """The spatial coupled modes (rigid body with the frame's vertical and lateral bending and torsion) beside
    the full 3-D FE frame on its mounts, and the partial frequencies of the lateral and twist modes."""
    rb, fs = r.rigid_body, r.frame_in_space
    if rb is None or fs is None:
        return
    table = _table(
        "The set in space with its elastic frame: coupled modes vs the full 3-D FE frame on its mounts",
        ("mode", "left"),
        ("Hz", "right"),
        ("full 3-D FE Hz", "right"),
        ("error", "right"),
        ("closest margin", "right"),
        ("code", "left"),
        ("status", "left"),
    )
    for row in spatial_mode_rows(r):
        check = row.check
        table.add_row(
            f"{row.number} {_escape(row.name)}",
            f"{row.frequency_hz:.2f}",
            f"{row.full_fe_hz:.2f}" if row.full_fe_hz == row.full_fe_hz else "–",
            f"{row.reduction_error:+.1e}" if row.reduction_error == row.reduction_error else "–",
            f"{check.margin:+.0%}" if check else "",
            check.code if check else "",
            _status(check.status) if check else "",
        )
    console.print(table)
    f = r.frequencies
    for family, values in (("lateral", f.lateral_partial), ("torsion", f.torsion_partial)):
        if values:
            parts = []
            for k, hz in enumerate(values):
                check = closest_check(r, f"partial {family} mode {k + 1}")
                verdict = f" {check.code} {check.margin:+.0%} {_status(check.status)}" if check else ""
                parts.append(f"{family} {k + 1} {hz:.2f} Hz{verdict}")
            console.print("  partial frequencies (the mode alone on the mounts): " + "; ".join(parts))
    kept = f"{len(f.spatial_bending)} vertical, {fs.lateral_modes} lateral, {fs.torsion_modes} torsion modes"
    if not fs.lateral_modes or not fs.torsion_modes:
        rigid, missing = rigid_senses(fs)
        kept += _escape(f" (the frame rigid {' and '.join(rigid)}: give [frame] {' and '.join(missing)})")
    left = ", ".join(f"{hz:.2f} Hz" for hz in f.spatial_left_out)
    s315 = [c for c in r.checks if c.code == "S315"]
    verdict = "clear of every excitation" if all(c.status != "fail" for c in s315) else "NOT clear of every excitation"
    console.print(
        f"  reduced model: {kept}; largest error vs the full 3-D FE {max((e for e in fs.reduction_error if e is not None), default=0.0):.1e}; "
        f"modes left out ({left}) {verdict} (S315)"
    )


def _further_excitations(console: Any, r: Result) -> None:
    """For each excitation other than the rotor, the closest natural frequency and its check."""
    others = _other_excitations(r)
    if not others:
        return
    table = _table(
        "Further excitations: closest natural frequency",
        ("excitation", "left"),
        ("Hz", "right"),
        ("closest", "left"),
        ("at Hz", "right"),
        ("margin", "right"),
        ("code", "left"),
        ("status", "left"),
    )
    for c in others:
        add_row(
            table,
            _escape(c.excitation),
            f"{c.excitation_hz:.2f}",
            _escape(c.frequency_name),
            f"{c.frequency_hz:.2f}",
            _pct(c.margin or 0.0),
            c.code,
            _status(c.status),
        )
    console.print(table)


def _forced_response(console: Any, r: Result) -> None:
    """The response to the rotor unbalance: amplitudes and the dynamic force per mount."""
    fe = r.excitation_hz
    resp = r.response
    plane = " in the vertical plane (the response in space follows)" if r.spatial is not None else ""
    console.print(f"Forced response at {fe * 60:.0f} rpm{plane}, amplitudes 0-peak")
    console.print(f"  unbalance force F0 = {resp.force:.4g} N  ({_escape(r.unbalance_basis)})")
    console.print(
        f"  A_φ = {_um(resp.A_phi)}, A_y = {_um(resp.A_y)}, A_α = {resp.A_alpha * 1e6:.3g} µrad; "
        f"largest frame deflection {_um(resp.max_deflection)} at x = {resp.max_deflection_x:.2f} m"
    )
    console.print(
        f"  net force into the seating |ΣF| = {resp.net_hull_force:.4g} N; "
        f"sum of mount force amplitudes Σ|F| = {resp.mount_force_sum:.4g} N (every mount, count included)"
    )
    table = _table(
        None,
        ("mount", "left"),
        ("x m", "right"),
        ("count", "right"),
        ("stiffness kN/mm", "right"),
        ("dynamic force per mount, N 0-peak", "right"),
    )
    for mount, force in zip(r.mounts, resp.mount_forces):
        add_row(
            table,
            _escape(mount.name),
            f"{mount.x:.3f}",
            str(mount.count),
            f"{mount.stiffness / 1e6:.3g}",
            f"{force:.4g}",
        )
    console.print(table)


def _harmonic_loads(console: Any, r: Result) -> None:
    """Every harmonic load solved on its own, when there is more than the rotor unbalance."""
    if len(r.harmonics) <= 1:
        return
    table = _table(
        f"Every harmonic load at {r.excitation_hz * 60:.0f} rpm, amplitudes 0-peak (solved separately"
        + ("; vertical plane)" if r.spatial is not None else ")"),
        ("load", "left"),
        ("kind", "left"),
        ("Hz", "right"),
        ("amplitude", "right"),
        ("largest deflection µm", "right"),
        ("at x m", "right"),
        ("net hull |ΣF| N", "right"),
        ("Σ|F| N", "right"),
    )
    for h in r.harmonics:
        unit = "N·m" if h.kind == "moment" else "N"
        add_row(
            table,
            _escape(h.name),
            _escape(h.kind),
            f"{h.frequency_hz:.2f}",
            f"{h.load:.4g} {unit}",
            f"{h.max_deflection * 1e6:.3g}",
            f"{h.max_deflection_x:.2f}",
            f"{h.net_hull_force:.4g}",
            f"{h.mount_force_sum:.4g}",
        )
    console.print(table)


def _iso8528(console: Any, evaluation: IsoEvaluation) -> None:
    """The ISO 8528-9 row, the largest frame vibration against it, and the value at each point."""
    if evaluation.row is None:
        console.print(
            f"ISO 8528-9: {_escape(evaluation.note)} for this speed and power (largest frame vibration shown, r.m.s.)"
        )
    else:
        flag = " (uncertain row: " + _escape(evaluation.note) + ")" if evaluation.uncertain else ""
        console.print(
            f"ISO 8528-9 row {_escape(evaluation.row)}{flag}; largest frame vibration, overall r.m.s. "
            "(vertical, from the vertical-plane model):"
        )
    for key, v in evaluation.values.items():
        lim = "" if v["value1"] is None else f" (generator value 1 {v['value1']:g}, value 2 {v['value2']:g})"
        eng = "" if v["engine"] is None else f"; engine limit {v['engine']:g}: {v['engine_status']}"
        console.print(
            f"  {_escape(key.split('_')[0])} {v['value']:.3g} {_ISO_UNITS[key]}: {_escape(str(v['generator']))}{lim}{eng}"
        )
    if evaluation.points:
        _iso8528_points(console, evaluation.points)


def _iso8528_points(console: Any, points: Sequence[dict[str, Any]]) -> None:
    """The ISO 8528-9 values at each evaluated point along the frame."""
    table = _table(
        None,
        ("point", "left"),
        ("x m", "right"),
        ("displacement mm", "right"),
        ("velocity mm/s", "right"),
        ("acceleration m/s²", "right"),
        ("generator", "left"),
        ("engine", "left"),
    )
    for p in points:
        add_row(
            table,
            _escape(str(p["name"])),
            f"{p['x']:.2f}",
            f"{p['displacement_mm']:.3g}",
            f"{p['velocity_mm_s']:.3g}",
            f"{p['acceleration_m_s2']:.3g}",
            _escape(str(p["generator"])),
            _escape(str(p["engine_status"])),
        )
    console.print(table)


def _static_equilibrium(console: Any, st: Static, mounts: Sequence[MountResult]) -> None:
    """Sag, tilt and level difference under gravity, and the static load and deflection of each mount."""
    console.print(
        f"Static equilibrium under gravity: sag {st.sag * 1e3:.2f} mm at the centre of mass, tilt {st.tilt * 1e3:.3f} mrad; "
        f"level difference {st.level_difference * 1e3:.2f} mm"
    )
    table = _table(None, ("mount", "left"), ("static load kN", "right"), ("deflection mm", "right"))
    for mount, load, defl in zip(mounts, st.loads, st.deflections):
        add_row(table, _escape(mount.name), f"{load / 1e3:.3g}", f"{defl * 1e3:.2f}")
    console.print(table)


def _spatial_response(console: Any, sp: Spatial) -> None:
    """Each load's response in space (0-peak at the centre of mass and the largest at a mount), and the
    overall r.m.s. motion at the mounts and load into the seating."""
    table = _table(
        "Forced response in space at rated speed (0-peak; every load in its three axes)",
        ("load", "left"),
        ("Hz", "right"),
        ("u_x µm", "right"),
        ("u_y µm", "right"),
        ("u_z µm", "right"),
        ("roll µrad", "right"),
        ("pitch µrad", "right"),
        ("yaw µrad", "right"),
        ("mount z µm", "right"),
        ("mount y µm", "right"),
    )
    for h in sp.harmonics:
        g = h.rigid
        add_row(
            table,
            _escape(h.name),
            f"{h.frequency_hz:.2f}",
            *(f"{g[c] * 1e6:.3g}" for c in ("x", "y", "z", "rx", "ry", "rz")),
            f"{h.largest_vertical * 1e6:.3g}",
            f"{h.largest_lateral * 1e6:.3g}",
        )
    console.print(table)
    fx, fy, fz = (v / 1e3 for v in sp.net_force_rms)
    mx, my, mz = (v / 1e3 for v in sp.net_moment_rms)
    forces = [math.hypot(*f) for f in sp.mount_forces_rms]
    worst = max(range(len(forces)), key=forces.__getitem__) if forces else 0
    console.print(
        f"  overall r.m.s. at the mounts: vertical {sp.largest_vertical_rms * 1e6:.3g} µm, lateral "
        f"{sp.largest_lateral_rms * 1e6:.3g} µm; into the seating: force ({fx:.3g}, {fy:.3g}, {fz:.3g}) kN, "
        f"moment ({mx:.3g}, {my:.3g}, {mz:.3g}) kN·m about the centre of mass"
    )
    if forces:
        console.print(
            f"  largest dynamic mount force {forces[worst] / 1e3:.3g} kN r.m.s. ({_escape(sp.mounts[worst]['name'])})"
        )


def _spatial_static(console: Any, sp: Spatial) -> None:
    """The load cases in space: one line per case (the set's motion, its extreme mount), then per mount its
    load upright and its extremes over the static and the peak cases (JSON and HTML hold every value)."""
    names = [m["name"] for m in sp.mounts]
    console.print(f"Load cases in space, from {_escape(sp.load_cases_from or 'the file')}")
    console.print(
        "  static cases judged against rated_load and max_deflection (M101, M102), peak cases against max_load "
        "(M105; rated_load without one), every case for tension (M104) and for the travel from upright (M106)"
    )
    own = any(case.entry is not None for case in sp.static)
    columns = [("case", "left"), *([("loads", "left")] if own else []), ("kind", "left")]
    table = _table(
        None,
        *columns,
        ("moves mm (x, y, z)", "right"),
        ("largest kN", "right"),
        ("at", "left"),
        ("least kN", "right"),
        ("at", "left"),
    )
    for case in sp.static:
        compression = [load[2] for load in case.loads]
        top, low = (f(range(len(names)), key=compression.__getitem__) for f in (max, min))
        moves = ", ".join(f"{v * 1e3:.2f}" for v in case.displacement)
        add_row(
            table,
            _escape(case.name),
            *([_escape(case.definition)] if own else []),
            "peak" if case.peak else "static",
            f"({moves})",
            f"{compression[top] / 1e3:.1f}",
            _escape(names[top]),
            f"{compression[low] / 1e3:.1f}",
            _escape(names[low]),
        )
    console.print(table)
    if sp.torque_reaction is not None:
        console.print(
            f"  torque reaction T = P/ω = {sp.torque_reaction / 1e3:.3g} kN·m about x, against the shaft's sense of "
            "rotation (the engine block's; on one rigid common frame the generator's cancels it: conservative)"
        )
    _mounts_in_cases(console, sp)


def _mounts_in_cases(console: Any, sp: Spatial) -> None:
    """Per mount its compression upright and its extremes over the static and the peak load cases."""
    names = [m["name"] for m in sp.mounts]
    upright = sp.static[0]
    steady = [c for c in sp.static if not c.peak]
    peaks = [c for c in sp.static if c.peak]
    columns = [("mount", "left"), ("upright kN", "right"), ("static max kN", "right")]
    columns += [("peak max kN", "right")] if peaks else []
    columns += [("least kN", "right"), ("lateral max kN", "right"), ("deflection mm", "right"), ("travel mm", "right")]
    table = _table(None, *columns)
    for j, name in enumerate(names):
        cells = [_escape(name), f"{upright.loads[j][2] / 1e3:.1f}", f"{max(c.loads[j][2] for c in steady) / 1e3:.1f}"]
        cells += [f"{max(c.loads[j][2] for c in peaks) / 1e3:.1f}"] if peaks else []
        travel = max(max(abs(a - b) for a, b in zip(c.deflections[j], upright.deflections[j])) for c in sp.static)
        cells += [
            f"{min(c.loads[j][2] for c in sp.static) / 1e3:.1f}",
            f"{max(abs(c.loads[j][1]) for c in sp.static) / 1e3:.1f}",
            f"{max(math.hypot(*c.deflections[j]) for c in steady) * 1e3:.2f}",
            f"{travel * 1e3:.2f}",
        ]
        add_row(table, *cells)
    console.print(table)
    peak = "its largest in the static and the peak cases" if peaks else "its largest in the static cases"
    console.print(
        f"  per mount in its own axes: compression upright, {peak}, its least "
        "(below 0: tension), the largest lateral load, the longest deflection in the static cases (its three-axis "
        "vector), and the largest travel from upright along one of its axes in any case (against its clearance)"
    )


def _waivers(console: Any, r: Result) -> None:
    """Each waived check, and each failed check whose waiver has expired, with its sign-off."""
    for c in r.checks:
        if c.status == "waived" or (c.waiver and c.status == "fail"):
            w = c.waiver or {}
            state = "waived" if c.status == "waived" else "waiver EXPIRED"
            console.print(
                f"  {c.code} {_escape(c.name)}: {state} until {_escape(str(w.get('expires')))} by {_escape(w.get('approved_by', ''))}: "
                f"{_escape(w.get('reason', ''))}"
            )


def _verdict(console: Any, r: Result) -> None:
    """PASS, or FAIL with every failed check; then what governs the risk."""
    failed = r.failed
    if failed:
        console.print(f"[{_STATUS_STYLE['fail']}]FAIL[/]: {len(failed)} of {len(r.checks)} checks fail")
        for c in failed:
            console.print(f"  {c.code} {_escape(c.name)}: {margin_text(c)}")
    elif r.status == "fail":  # strict: the warnings fail it
        console.print(
            f"[{_STATUS_STYLE['fail']}]FAIL[/]: all {len(r.checks)} checks pass, but {len(r.warnings)} plausibility "
            "warnings fail a strict run"
        )
    else:
        warned = f" ({len(r.warnings)} plausibility warnings above)" if r.warnings else ""
        waived = sum(c.status == "waived" for c in r.checks)
        passed = (
            f"all {len(r.checks)} checks pass"
            if not waived
            else f"{len(r.checks) - waived} checks pass, {waived} waived"
        )
        console.print(f"[{_STATUS_STYLE['pass']}]PASS[/]: {passed}{warned}")
    console.print(f"  risk: {_escape(r.risk.message)}")


def _reduction(console: Any, r: Result, separation: float) -> None:
    """How far the reduced model is from the full FE beam, and whether the paper's N = 1 is enough."""
    f = r.frequencies
    worst = max(r.paper_reduction_error, key=abs)
    console.print(
        "  the paper's 3-DOF model (1 bending mode) vs the full FE beam on springs: "
        + ", ".join(f"{e:+.1e}" for e in r.paper_reduction_error)
        + f" (largest {abs(worst):.1e})"
    )
    console.print(f"  reduced model: {_escape(r.modes_kept)}")
    if r.bending_modes > 1:
        console.print(
            f"  with {r.bending_modes} bending modes ({r.bending_modes + 2} coordinates): largest "
            f"{max(abs(e) for e in r.reduction_error):.1e}"
        )
    s205 = [c for c in r.checks if c.code == "S205"]
    failing = [c for c in s205 if c.status != "pass"]
    left = f.left_out or (f.next_full_fe,)
    span = f"{left[0]:.2f} Hz" if len(left) == 1 else f"{len(left)} modes, {left[0]:.2f}–{left[-1]:.2f} Hz"
    if failing:
        c = failing[0]
        remedy = (
            ""
            if r.bending_modes >= MAX_BENDING_MODES
            else f': set {_escape("[model]")} bending_modes = "auto" or {r.bending_modes + 1} to check it'
        )
        console.print(
            f"  [{_STATUS_STYLE['fail']}]S205[/]: the full FE beam has a mode at {c.frequency_hz:.2f} Hz that the reduced "
            f"model leaves out, within ±{separation:.0%} of {_escape(c.excitation)} ({c.excitation_hz:.2f} Hz){remedy}"
        )
    elif s205:
        console.print(
            f"  the modes left out ({span}, full FE) are clear of every excitation by ±{separation:.0%} (S205)"
        )
    else:
        console.print(f"  the modes left out ({span}, full FE) are not judged: S205 is not selected")


#: Columns of words that may wrap; every other column is a number, a code or a status.
_TEXT_COLUMNS = ("frequency", "excitation", "closest", "mount", "load", "point", "case", "loads", "at", "worst vs")


def _table(title: str | None, *columns: tuple[str, str]) -> Any:
    from dgvib.report.console import table

    return table(title, columns, text=_TEXT_COLUMNS)


def _kn(value: float, beside: Sequence[float]) -> str:
    """A load in kN to 3 digits; round-off (below 1e-9 of the largest ``beside`` it) as 0. [N in]"""
    scale = max((abs(v) for v in beside), default=0.0)
    return "0" if abs(value) <= 1e-9 * scale else f"{value / 1e3:.3g}"


def _um(metres: float) -> str:
    return f"{metres * 1e6:.3g} µm"


def margin_text(c: Check) -> str:
    """What a check found, in words, for any kind of check (with the stiffness tolerance that made it so)."""
    return _found(c) + _over_tolerance(c)


def _over_tolerance(c: Check) -> str:
    if c.frequency_range_hz is None:
        return ""
    low, high = c.frequency_range_hz
    return (
        f" (over the stiffness tolerance: {low:.2f}–{high:.2f} Hz, nominal {c.nominal_hz or 0.0:.2f} Hz; "
        f"judged at {c.worst_case})"
    )


def _found(c: Check) -> str:
    if c.kind == "separation":
        return f"{c.frequency_hz:.2f} Hz is only {_pct(c.margin or 0.0)} from {c.excitation_hz:.2f} Hz; it must lie outside ±{c.required:.0%}"
    if c.kind == "static":
        value = c.value or 0.0
        if c.code == "M104":
            return (
                f"least compression {value / 1e3:.3g} kN (below 0: tension) against a mean of "
                f"{(c.reference or 0.0) / 1e3:.3g} kN"
            )
        kn = c.code in ("M101", "M105")
        shown, limit = apart(value, c.required, 1e-3 if kn else 1e3)
        unit = "kN" if kn else "mm"
        if c.code == "M101":
            return f"static load {shown} kN (rated {limit} kN)"
        if c.code == "M105":
            return f"peak load {shown} kN (at most {limit} kN)"
        return f"{shown} {unit} (at most {limit} {unit})"
    return f"ratio {c.margin:.2f} (at least {c.required:g} required)"


def _other_excitations(r: Result) -> list[Check]:
    """For each further excitation, its separation check with the smallest |margin|."""
    best: dict[str, Check] = {}
    for c in r.checks:
        if c.kind != "separation" or c.excitation == ROTOR:
            continue
        key = c.excitation
        if (
            key not in best
            or abs(c.margin or 0.0) < abs(best[key].margin or 0.0)
            or (math.isclose(abs(c.margin or 0.0), abs(best[key].margin or 0.0)) and c.status == "fail")
        ):
            best[key] = c
    return list(best.values())
