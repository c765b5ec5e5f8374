"""The design-review report of ``dgvib report``: one self-contained HTML page.

Inline CSS, the pictures as inline SVG (:func:`dgvib.plot.figures.svgs`), no
scripts, no links, no network: the file can be mailed, archived and opened
offline. Every string that comes from the machine file or its name (names,
descriptions, waiver reasons, the file name) is shown inert
(:func:`dgvib.inert.shown`: no control character, NUL included, no bidi override,
no lone surrogate) and escaped with :func:`html.escape`. Amplitudes at the rated
speed are 0-peak (as in ``dgvib check``); the run-up response and ISO 8528-9
values are overall r.m.s.

:func:`render` only renders: it is given the analysis, the sweep and the
pictures, and computes nothing of its own.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Iterable, Mapping, Sequence
from html import escape
from typing import TYPE_CHECKING, Any

from dgvib.analysis.result import (
    ROTOR,
    Check,
    Frequencies,
    Result,
    Spatial,
    closest_check,
    rigid_senses,
    spatial_mode_rows,
    worst_over_tolerance,
)
from dgvib.inert import markup_lines, shown
from dgvib.report.wording import apart, sentence, tables_note
from dgvib.report.wording import given as as_given

if TYPE_CHECKING:
    from dgvib.analysis.runup import Sweep

#: The pictures of the report, in page order: (key, caption).
PICTURES: tuple[tuple[str, str], ...] = (
    ("modes", "Frame, free–free bending modes and coupled mode shapes"),
    ("response", "Run-up response: largest frame displacement vs shaft speed (overall r.m.s.)"),
    ("interference", "Interference (Campbell) diagram"),
    ("stiffness", "Stiffness map: natural frequencies vs a factor on every mount stiffness"),
    ("rigid", "Rigid-body modes in plan (x–y, from above) and end elevation (y–z, from +x)"),
    ("elastic", "The frame's modes in space: its axis in plan (x–y), side elevation (x–z) and twist θ_x along x"),
)

_CSS = """
:root { --fail: #b71c1c; --fail-bg: #fdecea; --pass: #1b5e20; --pass-bg: #e8f5e9; --waived: #8a6d00; --waived-bg: #fff8e1;
        --rule: #d0d7de; --muted: #57606a; }
* { box-sizing: border-box; }
body { font-family: "DejaVu Sans", "Segoe UI", Helvetica, Arial, sans-serif; font-size: 14px; line-height: 1.45;
       color: #1f2328; margin: 0 auto; max-width: 1200px; padding: 24px 32px 48px; }
h1 { font-size: 22px; margin: 0 0 4px; }
h2 { font-size: 17px; margin: 32px 0 8px; padding-bottom: 4px; border-bottom: 1px solid var(--rule); }
h3 { font-size: 14px; margin: 18px 0 6px; }
p { margin: 6px 0; }
.muted { color: var(--muted); }
.badge { display: inline-block; padding: 2px 10px; border-radius: 12px; font-weight: bold; letter-spacing: 0.04em; }
.badge.pass { color: var(--pass); background: var(--pass-bg); border: 1px solid var(--pass); }
.badge.fail { color: var(--fail); background: var(--fail-bg); border: 1px solid var(--fail); }
table { border-collapse: collapse; margin: 6px 0 10px; font-size: 13px; }
th, td { border-bottom: 1px solid var(--rule); padding: 3px 10px 3px 0; text-align: left; vertical-align: top; }
th { font-weight: 600; border-bottom: 2px solid #8c959f; white-space: nowrap; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.code { font-family: "DejaVu Sans Mono", Consolas, monospace; white-space: nowrap; }
tr.fail td { background: var(--fail-bg); }
tr.fail td.status { color: var(--fail); font-weight: bold; }
tr.waived td { background: var(--waived-bg); }
tr.waived td.status { color: var(--waived); font-weight: bold; }
td.status { white-space: nowrap; }
table.kv th { border-bottom: 1px solid var(--rule); font-weight: 600; padding-right: 16px; }
td.hash { font-family: "DejaVu Sans Mono", Consolas, monospace; font-size: 12px; word-break: break-all; }
.risk { padding: 8px 12px; border-left: 4px solid #8c959f; background: #f6f8fa; margin: 10px 0; }
.risk.fail { border-left-color: var(--fail); background: var(--fail-bg); }
figure { margin: 12px 0 20px; }
figure svg { max-width: 100%; height: auto; display: block; }
figcaption { color: var(--muted); font-size: 12px; margin-top: 4px; }
footer { margin-top: 40px; color: var(--muted); font-size: 12px; border-top: 1px solid var(--rule); padding-top: 8px; }
@media print { body { max-width: none; padding: 0; font-size: 11px; } h2 { break-after: avoid; }
               figure, table { break-inside: avoid; } }
"""


def _e(value: object) -> str:
    """Any value for HTML text or attribute: shown inert, then HTML-escaped."""
    return escape(shown(str(value)), quote=True)


def _load(value: float, unit: str) -> str:
    """A force [N] or couple [N·m], in k… above 10 000."""
    return f"{value / 1e3:.4g} k{unit}" if abs(value) >= 1e4 else f"{value:.4g} {unit}"


def _num(value: float | None, fmt: str = ".4g", unit: str = "") -> str:
    if value is None:
        return "–"
    text = format(value, fmt)
    return f"{text} {unit}".rstrip()


Cell = str | tuple[str, str]


def _table(head: Sequence[tuple[str, bool]], rows: Iterable[tuple[str, Sequence[Cell]]], cls: str = "") -> str:
    """A table: ``head`` (label, numeric) and rows (row class, cells already escaped, or (cell class, cell))."""
    out = [f'<table class="{cls}">' if cls else "<table>", "<thead><tr>"]
    out += [f'<th class="num">{_e(h)}</th>' if numeric else f"<th>{_e(h)}</th>" for h, numeric in head]
    out.append("</tr></thead><tbody>")
    for row_cls, cells in rows:
        out.append(f'<tr class="{row_cls}">' if row_cls else "<tr>")
        for (_, numeric), cell in zip(head, cells):
            cell_cls, text = cell if isinstance(cell, tuple) else ("num" if numeric else "", cell)
            out.append(f'<td class="{cell_cls}">{text}</td>' if cell_cls else f"<td>{text}</td>")
        out.append("</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def _kv(rows: Iterable[tuple[str, str]], cls: str = "kv") -> str:
    """A two-column key/value table; values already escaped."""
    body = "".join(f"<tr><th>{_e(k)}</th><td>{v}</td></tr>" for k, v in rows)
    return f'<table class="{cls}"><tbody>{body}</tbody></table>'


# ----------------------------------------------------------------------------- sections


def margin_text(c: Check) -> tuple[str, str]:
    """The margin and the requirement of a check, in words with units."""
    if c.kind == "separation":
        return f"{c.margin:+.1%}", f"outside ±{c.required:.0%}"
    if c.kind == "isolation":
        return f"{c.margin:.2f}", f"≥ {c.required:g}"
    if c.code == "M104":
        return f"least {(c.value or 0.0) / 1e3:.3g} kN", "≥ 0 kN (no tension)"
    kn = c.code in ("M101", "M105")
    value, limit = apart(c.value or 0.0, c.required, 1e-3 if kn else 1e3)
    unit = "kN" if kn else "mm"
    return f"{value} {unit}", f"≤ {limit} {unit}"


def _warnings(r: Result) -> str:
    """The plausibility warnings W1xx, with key and line (empty when there are none)."""
    if not r.warnings:
        return ""
    rows = [("", [w.code, _e(w.key), str(w.line) if w.line is not None else "–", _e(w.message)]) for w in r.warnings]
    note = "they fail this strict run" if r.strict else "they do not fail the run"
    head = [("code", False), ("key", False), ("line", True), ("warning", False)]
    return f"<h3>Plausibility warnings ({note})</h3>" + _table(head, rows)


def _checks(r: Result) -> str:
    head = [
        ("code", False),
        ("check", False),
        ("frequency", True),
        ("excitation", False),
        ("margin", True),
        ("required", True),
        ("status", False),
        ("note", False),
    ]
    rows: list[tuple[str, Sequence[Cell]]] = []
    for c in r.checks:
        margin, required = margin_text(c)
        freq = "–" if c.frequency_hz is None else f"{c.frequency_hz:.2f} Hz"
        exc = _e(c.excitation) + ("" if c.excitation_hz is None else f" ({c.excitation_hz:.4g} Hz)")
        note = ""
        if c.waiver:
            w = c.waiver
            state = "waiver EXPIRED" if c.status == "fail" else "waived"
            note = (
                f"{state} until {_e(w.get('expires', ''))} by {_e(w.get('approved_by', ''))}: {_e(w.get('reason', ''))}"
            )
        where = f" (line {c.line})" if c.line else ""
        cells: list[Cell] = [
            ("code", _e(c.code)),
            _e(c.name) + f'<span class="muted">{_e(where)}</span>',
            freq,
            exc,
            _e(margin),
            _e(required),
            ("status", _e(c.status.upper())),
            note,
        ]
        rows.append((c.status if c.status != "pass" else "", cells))
    table = _table(head, rows)
    failed = len(r.failed)
    waived = sum(c.status == "waived" for c in r.checks)
    summary = f"{len(r.checks)} checks: {failed} fail" + (f", {waived} waived" if waived else "")
    return f"<p>{_e(summary)}. Failed rows are highlighted.</p>{table}"


def _frequencies(r: Result) -> str:
    """The partial systems' and the coupled modes' tables, with the reduction error."""
    worst = max((abs(e) for e in r.reduction_error), default=0.0)
    return (
        f"<h3>Partial systems (the paper's design rule)</h3>{_partial_systems(r.frequencies, r.excitation_hz)}"
        f"<h3>Coupled modes of the reduced model ({r.bending_modes} bending mode{'s' if r.bending_modes > 1 else ''}"
        " + bounce + pitch) against the full FE beam on the mounts</h3>"
        f'{_coupled_modes(r)}<p class="muted">Reduction error = reduced / full FE − 1 (a Ritz reduction is never lower); '
        f"largest {worst:.1e}. Paper 3-DOF error: the paper's model with one bending mode.</p>"
        + (
            f"<p>{_e(sentence(tables_note(t.model_at_hz, t.convergence, t.stiffness)))}</p>"
            if (t := r.frequency_tables) is not None
            else ""
        )
    )


def _partial_systems(f: Frequencies, fe: float) -> str:
    """p_c, p, p_T1 and p_T2 in Hz, rpm and as a multiple of the rotor frequency ``fe`` [Hz]."""
    return _table(
        [("", False), ("frequency", False), ("Hz", True), ("rpm", True), ("f / f_rotor", True)],
        [
            ("", [symbol, _e(label), f"{hz:.3f}", f"{hz * 60:.0f}", f"{hz / fe:.2f}"])
            for symbol, label, hz in (
                ("p<sub>c</sub>", "free–free bending, eq. (18)", f.free_bending),
                ("p", "mounted bending (partial system), eq. (20)", f.mounted_bending),
                ("p<sub>T1</sub>", "rigid body on the mounts (partial system), eq. (22)", f.rigid[0]),
                ("p<sub>T2</sub>", "rigid body on the mounts (partial system), eq. (22)", f.rigid[1]),
            )
        ],
    )


def _coupled_modes(r: Result) -> str:
    """Each coupled mode against the full FE beam, and the first full-FE mode the reduced model leaves out."""
    f = r.frequencies
    rows: list[tuple[str, Sequence[Cell]]] = []
    for j, mode in enumerate(r.modes):
        full = f.full_fe[j] if j < len(f.full_fe) else None
        err = r.reduction_error[j] if j < len(r.reduction_error) else None
        paper = r.paper_reduction_error[j] if j < len(r.paper_reduction_error) else None
        shares = ", ".join(f"{_e(k)} {v:.0%}" for k, v in mode.shares.items())
        rows.append(
            (
                "",
                [
                    f"coupled {j + 1}: {_e(mode.name)}",
                    f"{mode.frequency_hz:.3f}",
                    f"{mode.frequency_hz * 60:.0f}",
                    _num(full, ".3f"),
                    _num(err, "+.1e"),
                    _num(paper, "+.1e"),
                    shares,
                ],
            )
        )
    rows.append(
        (
            "",
            [
                f"full FE mode {len(r.modes) + 1}: first outside the reduced model",
                "–",
                f"{f.next_full_fe * 60:.0f}",
                f"{f.next_full_fe:.3f}",
                "–",
                "–",
                "left out of the reduced model (S205 holds it clear of every excitation)",
            ],
        )
    )
    return _table(
        [
            ("mode", False),
            ("reduced model Hz", True),
            ("rpm", True),
            ("full FE Hz", True),
            ("reduction error", True),
            ("paper 3-DOF error", True),
            ("share of kinetic energy", False),
        ],
        rows,
    )


def _harmonics(r: Result) -> str:
    resp = r.response
    out = [
        f"<p>Rotor unbalance: F0 = {resp.force:.4g} N 0-peak ({_e(r.unbalance_basis)}). "
        f"A_φ = {resp.A_phi * 1e6:.3g} µm, A_y = {resp.A_y * 1e6:.3g} µm, A_α = {resp.A_alpha * 1e6:.3g} µrad (0-peak).</p>"
    ]
    rows: list[tuple[str, Sequence[Cell]]] = [
        (
            "",
            [
                _e(h.name),
                _e(h.kind),
                f"{h.frequency_hz:.4g}",
                _load(h.load, "N·m" if h.kind == "moment" else "N"),
                f"{h.max_deflection * 1e6:.3g}",
                f"{h.max_deflection_x:.2f}",
                f"{h.net_hull_force:.4g}",
                f"{h.mount_force_sum:.4g}",
            ],
        )
        for h in r.harmonics
    ]
    out.append(
        _table(
            [
                ("load", False),
                ("kind", False),
                ("Hz", True),
                ("amplitude 0-peak", True),
                ("largest deflection µm 0-peak", True),
                ("at x m", True),
                ("net force into the seating |ΣF| N 0-peak", True),
                ("sum of mount forces Σ|F| N 0-peak", True),
            ],
            rows,
        )
    )
    head = [("mount", False), ("x m", True), ("count", True), ("stiffness kN/mm", True)]
    head += [(f"{h.name}: N 0-peak", True) for h in r.harmonics]
    mrows = []
    for i, m in enumerate(r.mounts):
        cells = [_e(m.name), f"{m.x:.3f}", str(m.count), f"{m.stiffness / 1e6:.3g}"]
        cells += [f"{h.mount_forces[i]:.4g}" for h in r.harmonics]
        mrows.append(("", cells))
    out.append("<h3>Dynamic force in ONE mount of each entry, per load</h3>")
    out.append(_table(head, mrows))
    return "".join(out)


_ISO_UNITS = {
    "displacement_mm": ("displacement", "mm"),
    "velocity_mm_s": ("velocity", "mm/s"),
    "acceleration_m_s2": ("acceleration", "m/s²"),
}


def _iso(r: Result) -> str:
    """The ISO 8528-9 row, the largest values against its limits, and the values at the frame ends and mounts."""
    evaluation = r.iso8528
    if evaluation is None:
        return "<p>Not evaluated: give <code>[machine] power</code> (kW) to select the ISO 8528-9 row.</p>"
    if evaluation.row is None:
        head = f"<p>{_e(evaluation.note)} for this speed and power; the largest frame vibration is shown (overall r.m.s.).</p>"
    else:
        flag = f" (uncertain row: {_e(evaluation.note)})" if evaluation.uncertain else ""
        head = (
            f"<p>Row {_e(evaluation.row)}{flag}. Largest along the frame, overall r.m.s. over all harmonic loads "
            "(vertical, from the vertical-plane model):</p>"
        )
    points = _iso_points(evaluation.points)
    return (
        head
        + _iso_values(evaluation.values)
        + ("<h3>At the frame ends and mounts (overall r.m.s.)</h3>" + points if points else "")
    )


def _worst(v: Mapping[str, Any]) -> str:
    """Row class "fail" when the generator or the engine fails its limit."""
    return "fail" if "fail" in (v.get("generator"), v.get("engine_status")) else ""


def _iso_values(values: Mapping[str, Mapping[str, Any]]) -> str:
    """The largest displacement, velocity and acceleration [r.m.s.] against the row's limits."""
    rows: list[tuple[str, Sequence[Cell]]] = []
    for key, v in values.items():
        name, unit = _ISO_UNITS.get(key, (key, ""))
        rows.append(
            (
                _worst(v),
                [
                    _e(name),
                    f"{v['value']:.3g} {_e(unit)}",
                    _num(v.get("value1"), "g"),
                    _num(v.get("value2"), "g"),
                    _e(v.get("generator", "")),
                    _num(v.get("engine"), "g"),
                    _e(v.get("engine_status", "")),
                ],
            )
        )
    return _table(
        [
            ("quantity", False),
            ("value r.m.s.", True),
            ("generator value 1", True),
            ("value 2", True),
            ("generator", False),
            ("engine limit", True),
            ("engine", False),
        ],
        rows,
    )


def _iso_points(points: Sequence[Mapping[str, Any]]) -> str:
    """The values [r.m.s.] at each frame end and mount with their verdicts; "" when there are none."""
    rows: list[tuple[str, Sequence[Cell]]] = [
        (
            _worst(p),
            [
                _e(p.get("name", "")),
                f"{p.get('x', 0.0):.3f}",
                f"{p.get('displacement_mm', 0.0):.3g}",
                f"{p.get('velocity_mm_s', 0.0):.3g}",
                f"{p.get('acceleration_m_s2', 0.0):.3g}",
                _e(p.get("generator", "")),
                _e(p.get("engine_status", "")),
            ],
        )
        for p in points
    ]
    if not rows:
        return ""
    return _table(
        [
            ("point", False),
            ("x m", True),
            ("displacement mm", True),
            ("velocity mm/s", True),
            ("acceleration m/s²", True),
            ("generator", False),
            ("engine", False),
        ],
        rows,
    )


def _static(r: Result) -> str:
    st = r.static
    if st is None or r.spatial is not None:  # in space: every mount and case under "In space"
        return ""
    rows = [
        ("", [_e(m.name), f"{load / 1e3:.3g}", f"{d * 1e3:.2f}"])
        for m, load, d in zip(r.mounts, st.loads, st.deflections)
    ]
    return (
        "<h2>Static equilibrium under gravity</h2>"
        f"<p>Sag {st.sag * 1e3:.2f} mm at the centre of mass, tilt {st.tilt * 1e3:.3f} mrad, "
        f"level difference {st.level_difference * 1e3:.2f} mm.</p>"
        + _table([("mount", False), ("static load kN (one mount)", True), ("deflection mm", True)], rows)
    )


_COORDINATES = ("x", "y", "z", "rx", "ry", "rz")


def _in_space(r: Result, svgs: Mapping[str, str]) -> str:
    """The spatial analysis: rigid-body modes with their kinetic-energy table, the coupled modes, each
    load's response in space and the static cases (empty in a vertical-plane analysis)."""
    rb, sp = r.rigid_body, r.spatial
    if rb is None or sp is None:
        return "<p>Vertical-plane analysis: give every [[mounts]] entry a y for the six-degree-of-freedom one.</p>"
    modes = _table(
        [("mode", False), ("Hz", True), ("rpm", True), *((f"{c} %", True) for c in _COORDINATES)],
        [
            (
                "",
                [
                    f"{k + 1} {_e(m['name'])}",
                    f"{f:.3f}",
                    f"{f * 60:.0f}",
                    *(str(round(100 * m["shares"][c])) for c in _COORDINATES),  # an int: no "-0"
                ],
            )
            for k, (f, m) in enumerate(zip(rb.frequencies_hz, rb.modes))
        ],
    )
    x, y, z = rb.centre_of_mass
    loads = _table(
        [
            ("load", False),
            ("Hz", True),
            *((f"|{c}| µ{'m' if c in ('x', 'y', 'z') else 'rad'}", True) for c in _COORDINATES),
            ("mount z µm", True),
            ("mount y µm", True),
        ],
        [
            (
                "",
                [
                    _e(h.name),
                    f"{h.frequency_hz:.2f}",
                    *(f"{h.rigid[c] * 1e6:.3g}" for c in _COORDINATES),
                    f"{h.largest_vertical * 1e6:.3g}",
                    f"{h.largest_lateral * 1e6:.3g}",
                ],
            )
            for h in sp.harmonics
        ],
    )
    fx, fy, fz = sp.net_force_rms
    mx, my, mz = sp.net_moment_rms
    return (
        "<h3>Rigid-body modes (six degrees of freedom), kinetic energy by coordinate</h3>"
        + modes
        + f"<p>Centre of mass at ({x:.3f}, {y:.3f}, {z:.3f}) m.</p>"
        + _figure(svgs, "rigid")
        + _elastic_frame(r)
        + _figure(svgs, "elastic")
        + "<h3>Forced response in space at rated speed (0-peak)</h3>"
        + loads
        + f"<p>Overall r.m.s. at the mounts: vertical {sp.largest_vertical_rms * 1e6:.3g} µm, lateral "
        f"{sp.largest_lateral_rms * 1e6:.3g} µm. Into the seating: force ({fx:.4g}, {fy:.4g}, {fz:.4g}) N, moment "
        f"({mx:.4g}, {my:.4g}, {mz:.4g}) N·m about the centre of mass.</p>" + _mount_forces(sp) + _static_in_space(sp)
    )


def _elastic_frame(r: Result) -> str:
    """The spatial coupled modes beside the full 3-D FE frame on its mounts, the partial frequencies of the
    lateral and twist modes, and the modes the reduced model leaves out (S315)."""
    fs = r.frame_in_space
    if fs is None:
        return ""
    rows = []
    for row in spatial_mode_rows(r):
        c = row.check
        rows.append(
            (
                c.status if c and c.status != "pass" else "",
                [
                    f"{row.number} {_e(row.name)}",
                    f"{row.frequency_hz:.2f}",
                    f"{row.full_fe_hz:.2f}" if row.full_fe_hz == row.full_fe_hz else "–",
                    f"{row.reduction_error:+.1e}" if row.reduction_error == row.reduction_error else "–",
                    f"{c.margin:+.0%}" if c else "",
                    _e(c.code) if c else "",
                    ("status", _e(c.status.upper())) if c else "",
                ],
            )
        )
    table = _table(
        [
            ("mode", False),
            ("Hz", True),
            ("full 3-D FE Hz", True),
            ("error", True),
            ("closest margin", True),
            ("code", False),
            ("status", False),
        ],
        rows,
    )
    f = r.frequencies
    partial = []
    for family, values in (("lateral", f.lateral_partial), ("torsion", f.torsion_partial)):
        for k, hz in enumerate(values):
            c = closest_check(r, f"partial {family} mode {k + 1}")
            verdict = f" ({_e(c.code)} {c.margin:+.0%} {_e(c.status)})" if c else ""
            partial.append(f"{family} {k + 1}: {hz:.2f} Hz{verdict}")
    rigid, missing = rigid_senses(fs)
    note = f" The frame is rigid {' and '.join(rigid)} (give [frame] {' and '.join(missing)})." if rigid else ""
    left = ", ".join(f"{hz:.2f} Hz" for hz in f.spatial_left_out)
    return (
        "<h3>The set in space with its elastic frame: coupled modes vs the full 3-D FE frame on its mounts</h3>"
        + table
        + (f"<p>Partial frequencies (each mode alone on the mounts): {'; '.join(partial)}.</p>" if partial else "")
        + f"<p>Reduced model: {len(f.spatial_bending)} vertical, {fs.lateral_modes} lateral and {fs.torsion_modes} "
        f"torsion modes; largest error vs the full 3-D FE {max((e for e in fs.reduction_error if e is not None), default=0.0):.1e}; modes left "
        f"out: {left} (S315).{_e(note)}</p>"
    )


def _mount_forces(sp: Spatial) -> str:
    """Each physical mount's position and overall r.m.s. dynamic force into its seating in x, y, z."""
    return _table(
        [
            ("mount", False),
            ("x m", True),
            ("y m", True),
            ("z m", True),
            ("F_x N r.m.s.", True),
            ("F_y N r.m.s.", True),
            ("F_z N r.m.s.", True),
        ],
        [
            ("", [_e(m["name"]), *(f"{v:.3f}" for v in m["position"]), *(f"{v:.4g}" for v in f)])
            for m, f in zip(sp.mounts, sp.mount_forces_rms)
        ],
    )


def _small(value: float, beside: Sequence[float], unit: float, fmt: str) -> str:
    """``value`` × ``unit`` in ``fmt``; round-off (below 1e-9 of the largest ``beside`` it) as 0."""
    scale = max((abs(v) for v in beside), default=0.0)
    return "0" if abs(value) <= 1e-9 * scale else format(value * unit, fmt)


def _static_in_space(sp: Spatial) -> str:
    """Each static case: the set's motion and each mount's loads and deflections in its own axes."""
    if not sp.static:
        return "<p>No static cases: give every [[mounts]] entry a static_stiffness.</p>"
    out = [
        f"<p>Load cases from {_e(sp.load_cases_from or 'the file')}: static cases judged against each mount's "
        "rated_load, peak cases against its max_load (its rated_load where it gives none).</p>"
    ]
    for case in sp.static:
        ux, uy, uz = (v * 1e3 for v in case.displacement)
        rows = [
            (
                "",
                [
                    _e(m["name"]),
                    *(_small(v, load, 1e-3, ".3g") for v in load),
                    *(_small(v, defl, 1e3, ".2f") for v in defl),
                ],
            )
            for m, load, defl in zip(sp.mounts, case.loads, case.deflections)
        ]
        head = [
            ("mount", False),
            ("longitudinal kN", True),
            ("lateral kN", True),
            ("compression kN", True),
            ("longitudinal mm", True),
            ("lateral mm", True),
            ("compression mm", True),
        ]
        out.append(
            f"<h3>Load case ({'peak' if case.peak else 'static'}): {_e(case.name)}</h3>"
            f"<p>Loads: {_e(case.definition)}. The centre of mass moves ({ux:.2f}, {uy:.2f}, {uz:.2f}) mm; "
            f"the set on its mounts turns {_e(case.tilt_words)}; "
            f"level difference {case.level_difference * 1e3:.2f} mm. Loads and deflections in "
            "each mount's own axes.</p>" + _table(head, rows)
        )
    if sp.torque_reaction is not None:
        out.append(
            f"<p>Torque reaction T = P/ω = {sp.torque_reaction / 1e3:.4g} kN·m about x, against the shaft's sense of "
            "rotation: the engine block's. On one rigid common frame the generator's stator takes the opposite "
            "reaction and the two cancel, so this case is conservative.</p>"
        )
    return "".join(out)


def _peaks(sweep: Sweep | None, note: str) -> str:
    if sweep is None:
        return f"<p>No run-up response: {_e(note)}</p>" if note else ""
    lo, hi = sweep.operating_band
    if not sweep.peaks:
        return "<p>No resonance peak in the speed range.</p>"
    rows = []
    for p in sweep.peaks:
        inside = sweep.in_band(p.rpm)
        rows.append(
            (
                "fail" if inside else "",
                [
                    f"{p.rpm:.1f}",
                    f"{p.amplitude * 1e6:.3g}",
                    _e(p.location),
                    _e(p.harmonic),
                    f"{p.frequency_hz:.3f}",
                    _e(p.mode),
                    f"{p.natural_frequency_hz:.3f}",
                    "IN the operating band" if inside else "outside",
                ],
            )
        )
    return (
        f"<h3>Resonance peaks, {sweep.rpm[0]:.0f}–{sweep.rpm[-1]:.0f} rpm (operating band {lo:.0f}–{hi:.0f} rpm)</h3>"
        + _table(
            [
                ("rpm", True),
                ("amplitude µm r.m.s.", True),
                ("where", False),
                ("dominant load", False),
                ("load Hz", True),
                ("nearest mode", False),
                ("mode Hz", True),
                ("band", False),
            ],
            rows,
        )
    )


def _figure(svgs: Mapping[str, str], key: str) -> str:
    svg = svgs.get(key)
    if not svg:
        return ""
    caption = dict(PICTURES)[key]
    return f"<figure>{svg}<figcaption>{_e(caption)}</figcaption></figure>"


def _provenance(r: Result, judged_on: dt.date | None) -> str:
    p = dict(r.provenance)
    rows = [
        ("machine file", _e(r.file or "(not from a file)")),
        ("SHA-256", f'<span class="hash">{_e(p.pop("sha256", None) or "–")}</span>'),
        ("dgvib version", _e(p.pop("dgvib", "–"))),
        ("result format", _e(p.pop("format", "–"))),
    ]
    rows += [(str(k), _e(v)) for k, v in p.items()]
    if judged_on is not None:
        rows.append(("waivers judged on", _e(judged_on.isoformat())))
    return _kv(rows)


def _tolerance(r: Result) -> str:
    """With stiffness tolerances: each judged frequency's range over them, at its worst excitation."""
    if r.tolerance is None:
        return ""
    t = r.tolerance
    rows = []
    for c in worst_over_tolerance(r.checks):
        low, high = c.frequency_range_hz or (0.0, 0.0)
        worth = f"{c.margin:.2f}" if c.kind == "isolation" else f"{c.margin or 0.0:+.0%}"
        cells = [
            _e(c.frequency_name),
            f"{c.nominal_hz or 0.0:.2f}",
            f"{low:.2f}–{high:.2f}",
            _e(c.excitation),
            worth,
            _e(c.worst_case or ""),
            _e(c.code),
            _e(c.status),
        ]
        rows.append((c.status, cells))
    head = [
        ("frequency", False),
        ("nominal Hz", True),
        ("range Hz", True),
        ("worst against", False),
        ("margin", True),
        ("at", False),
        ("code", False),
        ("status", False),
    ]
    samples = f" and {t.samples} Monte Carlo samples (seed {t.seed})" if t.samples else ""
    return (
        f"<h3>Over the mounts' stiffness tolerance</h3><p>Each entry's dynamic stiffness within its own range "
        f"(from × {min(t.low):.3g} to × {max(t.high):.3g} over the entries): all soft, all stiff{samples}. Every frequency is non-decreasing in every mount "
        "stiffness (Weyl's monotonicity theorem), so all soft and all stiff bound it; each check is judged at the "
        "worst stiffness in that range.</p>" + _table(head, rows)
    )


def _review(r: Result) -> str:
    """``[review]`` project, revision, author and checker, for the header (empty without any)."""
    review = r.inputs.review if r.inputs is not None else {}
    words = {"project": "Project", "revision": "Revision", "author": "Author", "checked_by": "Checked by"}
    if not review:
        return ""
    return "<p>" + " · ".join(f"{words[k]}: <strong>{_e(v)}</strong>" for k, v in review.items()) + "</p>"


def _inputs(r: Result) -> str:
    """The inputs that produced the result: every mount entry as the file gives it, the rotor, the model's
    settings and the criteria."""
    if r.inputs is None:
        return ""
    i = r.inputs
    m = i.machine

    def given(e: Mapping[str, Any], key: str, scale: float, fmt: str = ".4g") -> str:
        return as_given(e.get(key), scale, "{:" + fmt + "}")

    keys = [
        ("x", 1.0, "g", "x m"),
        ("y", 1.0, "g", "y m"),
        ("z", 1.0, "g", "z m"),
        ("stiffness", 1e-6, ".4g", "k kN/mm"),
        ("stiffness_lateral", 1e-6, ".4g", "k lateral kN/mm"),
        ("stiffness_longitudinal", 1e-6, ".4g", "k longitudinal kN/mm"),
        ("static_stiffness", 1e-6, ".4g", "static kN/mm"),
        ("loss_factor", 1.0, "g", "η"),
        ("inclination", 1.0, "g", "inclination °"),
        ("rated_load", 1e-3, ".4g", "rated load kN"),
        ("max_load", 1e-3, ".4g", "max load kN"),
        ("max_deflection", 1e3, ".4g", "max deflection mm"),
        ("clearance", 1e3, ".4g", "clearance mm"),
        ("tolerance", 100.0, ".3g", "tolerance ±%"),
        ("stiffness_factors", 1.0, "g", "factors"),
    ]
    rows = [
        ("", [_e(e["name"]), _e(e.get("type", "–")), str(e["count"]), *(given(e, k, sc, f) for k, sc, f, _ in keys)])
        for e in i.mounts
    ]
    head = [("mount", False), ("type", False), ("count", True), *((label, True) for *_, label in keys)]
    masses = ", ".join(f"{_e(x['name'])} {x['mass'] / 1e3:.4g} t at x = {x['x']:g} m" for x in m["lumped_masses"])
    rotor = ", ".join(f"{_e(k)} {_e(v)}" for k, v in i.rotor.items())
    facts = _kv(
        [
            ("frame", f"{m['length']:g} m in {m['sections']} sections, {m['frame_mass'] / 1e3:.4g} t"),
            ("lumped masses", masses or "none"),
            ("rated power", "–" if m["power_kw"] is None else f"{m['power_kw']:g} kW"),
            (
                "analysis",
                f"{_e(m['analysis'])}, " + (f"service {_e(m['service'])}" if m["service"] else "own load cases"),
            ),
            ("short-circuit factor", "–" if m["short_circuit_factor"] is None else f"{m['short_circuit_factor']:g}"),
            ("ship length", "–" if m["ship_length"] is None else f"{m['ship_length']:g} m"),
            ("rotor", rotor),
            ("model", ", ".join(f"{_e(k)} = {_e(v)}" for k, v in i.model.items())),
            ("criteria", ", ".join(f"{_e(k)} = {v:g}" for k, v in r.criteria.items())),
        ]
    )
    return "<h3>Inputs</h3>" + facts + "<p>Every [[mounts]] entry as the file gives it:</p>" + _table(head, rows)


# ----------------------------------------------------------------------------- page


def _machine(r: Result, excitations: Sequence[tuple[str, float]]) -> str:
    """The machine's key figures, the reduced model and the project settings that applied."""
    fe = r.excitation_hz
    note = r.selection.note
    return _kv(
        [
            ("mass", f"{r.mass / 1e3:.4g} t"),
            ("centre of mass", f"x = {r.centre_of_mass:.3f} m"),
            ("rated speed", f"{fe * 60:.0f} rpm = {fe:.3f} Hz"),
            ("excitations checked", ", ".join(f"{_e(n)} ({hz:.4g} Hz)" for n, hz in excitations)),
            ("reduced model", f"{_e(r.modes_kept)} + bounce + pitch"),
            *([("project settings", _e(note))] if note else []),
        ]
    )


def render(
    result: Result,
    *,
    svgs: Mapping[str, str] | None = None,
    sweep: Sweep | None = None,
    sweep_note: str = "",
    description: str | None = None,
    judged_on: dt.date | None = None,
) -> str:
    """The HTML page of one analysed machine, from the analysis, the run-up and the drawn pictures.

    Parameters
    ----------
    result : Result
        The analysis (:func:`dgvib.analyse`).
    svgs : mapping, optional
        Inline ``<svg>`` elements by picture key (:data:`PICTURES`), from :func:`dgvib.plot.figures.svgs`.
    sweep : Sweep, optional
        The run-up (:func:`dgvib.analysis.pictures.pictures` gives it as ``sweep``), for the peaks
        table; ``sweep_note`` says why there is none.
    description : str, optional
        ``[machine] description``.
    judged_on : datetime.date, optional
        The date the waivers were judged on (printed).
    """
    svgs = svgs or {}
    r = result
    fe = r.excitation_hz
    status = r.status
    badge = f'<span class="badge {status}">{status.upper()}</span>'
    risk_cls = "risk fail" if status == "fail" else "risk"
    excitations = sorted(
        {(c.excitation, c.excitation_hz) for c in r.checks if c.excitation_hz is not None},
        key=lambda e: (e[0] != ROTOR, e[1] or 0.0),
    )
    summary = _machine(r, excitations)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_e(r.machine)}: dgvib design review</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<header><h1>{_e(r.machine)}</h1>",
        f'<p class="muted">{_e(description)}</p>' if description else "",
        f"<p>Vibration design review {badge}</p>{_review(r)}</header>",
        f'<div class="{risk_cls}"><strong>Risk:</strong> {_e(r.risk.message)}</div>',
        "<h2>Provenance</h2>",
        _provenance(r, judged_on),
        "<h2>Machine</h2>",
        summary,
        _inputs(r),
        "<h2>Checks</h2>",
        _checks(r),
        _warnings(r),
        "<h2>Natural frequencies</h2>",
        _frequencies(r),
        _tolerance(r),
        _figure(svgs, "modes"),
        f"<h2>Forced response at {fe * 60:.0f} rpm (0-peak)</h2>",
        _harmonics(r),
        "<h2>ISO 8528-9 evaluation</h2>",
        _iso(r),
        _static(r),
        "<h2>In space (six degrees of freedom)</h2>",
        _in_space(r, svgs),
        "<h2>Run-up response</h2>",
        _figure(svgs, "response"),
        _peaks(sweep, sweep_note),
        "<h2>Interference diagram</h2>",
        _figure(svgs, "interference"),
        "<h2>Stiffness map</h2>",
        "<p>Every mount stiffness multiplied by s; the frame as it is. Choose s so that no curve enters a shaded "
        "band and the rigid-body modes stay below the isolation limit.</p>",
        _figure(svgs, "stiffness"),
        f"<footer>dgvib {_e(r.provenance.get('dgvib', ''))}, result format {_e(r.provenance.get('format', ''))}. "
        "Model after “On the Vibrations of Multi-Cylinder Marine Diesel Generators”: the frame is an elastic beam "
        "on the mounts (bending modes, bounce, pitch). Amplitudes at rated speed are 0-peak; run-up and ISO 8528-9 "
        "values are overall r.m.s.</footer>",
        "</body></html>",
    ]
    return markup_lines("\n".join(p for p in parts if p)) + "\n"
