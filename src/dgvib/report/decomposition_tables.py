"""Renderers of `dgvib decompose`: text, JSON, CSV (the ``--plot`` picture: :mod:`dgvib.plot.measured_shape`).

Every amplitude is in the survey's unit and convention (A_alpha per metre);
``displacement_0pk`` restates A_phi, A_y (m) and A_alpha (rad) as 0-peak SI
displacement, comparable with the ``response`` of ``dgvib check``.
"""

from __future__ import annotations

import csv
import io
import math
from typing import IO, TYPE_CHECKING, Any

import numpy as np

from dgvib import __version__
from dgvib.inert import dumps, shown, spreadsheet, unforged

if TYPE_CHECKING:
    from dgvib.analysis.decomposition import Decomposition

PART_NAMES = {"A_phi": "bending", "A_y": "bounce", "A_alpha": "pitch"}

#: Names of the fitted amplitudes (bending, bounce, pitch) in the JSON and CSV output.
PARAMETERS = ("A_phi", "A_y", "A_alpha")


def _finite(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def _real(d: Decomposition, z: complex | float) -> float:
    """Signed value (no phase) or magnitude (with phase)."""
    return float(abs(z)) if d.mode == "phase" else float(np.real(z))


def _phase(z: complex) -> float:
    return float(np.degrees(np.angle(z)))


def _rms(v: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.abs(v) ** 2)))


def document(d: Decomposition) -> dict[str, Any]:
    """The JSON document of one decomposition."""
    r, s, p = d.result, d.survey, d.points
    unit = d.unit
    amps = dict(zip(PARAMETERS, r.amplitudes))
    factor = s.displacement_factor()
    doc: dict[str, Any] = {
        "dgvib": __version__,
        "file": d.file,
        "quantity": s.quantity,
        "unit": unit,
        "convention": s.convention,
        "frequency_hz": s.frequency,
        "shape": d.shape,
        "machine": d.machine,
        "machine_file": d.machine_file,
        "frame": {"start": d.start, "length": d.length},
        "x_ref": d.x_ref,
        "x_ref_is": d.x_ref_is,
        "points_measured": int(p.x.size),
        "points_missing": list(p.missing),
        "mode": d.mode,
        "note": d.note,
        "A_phi": _real(d, amps["A_phi"]),
        "A_y": _real(d, amps["A_y"]),
        "A_alpha": _real(d, amps["A_alpha"]),
        "units": {"A_phi": unit, "A_y": unit, "A_alpha": f"{unit}/m"},
        "phase_deg": {k: _phase(v) for k, v in amps.items()} if d.mode == "phase" else None,
        "standard_error": {k: _finite(v) for k, v in zip(PARAMETERS, r.standard_errors)},
        "r2": _finite(r.r2),
        "residual": r.rms_residual,
        "residual_is": "root mean square of measured - fitted over the points",
        "condition": _finite(r.condition),
        "dof": r.dof,
        "rms": {"measured": _rms(d.y), "rigid": _rms(r.rigid), "bending": _rms(r.bending), "residual": r.rms_residual},
        "displacement_0pk": None
        if factor is None
        else {k: _real(d, v) * factor for k, v in amps.items()}
        | {"units": {"A_phi": "m", "A_y": "m", "A_alpha": "rad"}},
        "points": [],
        "correlation": _correlation(d),
        "correlation_note": d.correlation_note,
    }
    for i in range(p.x.size):
        rec: dict[str, Any] = {
            "point": p.label[i],
            "x": float(p.x[i]),
            "x_about_ref": float(p.x[i] - d.x_ref),
            "g": float(d.g[i]),
        }
        values = {
            "measured": d.y[i],
            "fitted": r.fitted[i],
            "rigid": r.rigid[i],
            "bending": r.bending[i],
            "residual": r.residuals[i],
        }
        rec.update({k: _real(d, v) for k, v in values.items()})
        if d.mode == "phase":
            rec["phase_deg"] = {k: _phase(v) for k, v in values.items()}
        doc["points"].append(rec)
    return doc


def _correlation(d: Decomposition) -> dict[str, Any] | None:
    c = d.correlation
    if c is None:
        return None
    scale = c.scale
    return {
        "frequency_hz": c.frequency,
        "frequency_from": c.frequency_from,
        "compared": c.compared,
        "scale": float(abs(scale)) if isinstance(scale, complex) else float(scale),
        "scale_phase_deg": _phase(scale) if isinstance(scale, complex) else None,
        "scale_is": "measured ≈ scale × model (least squares)",
        "mac": c.mac,
        "model_A": {k: float(abs(v)) for k, v in zip(PARAMETERS, c.model_amplitudes)},
        "model_phase_deg": {k: _phase(v) for k, v in zip(PARAMETERS, c.model_amplitudes)},
        "rms_error": _rms(c.error),
        "points": [
            {
                "point": d.points.label[i],
                "measured": float(abs(d.points.value[i])),
                "model": float(abs(c.model[i])),
                "error": float(c.error[i]),
            }
            for i in range(d.points.x.size)
        ],
    }


def render_json(d: Decomposition) -> str:
    """The JSON document as text (valid UTF-8 even for a file name that is not), ending in a newline."""
    return dumps(document(d), indent=2, ensure_ascii=False, allow_nan=False) + "\n"


CSV_COLUMNS = ("point", "x", "x_about_ref", "g", "measured", "fitted", "rigid", "bending", "residual")


def render_csv(d: Decomposition) -> str:
    """One row per measured point, after ``# name = value`` lines with the fit (the survey format's header style)."""
    doc = document(d)
    out = io.StringIO()
    _csv_header(out, d, doc)
    _csv_points(out, d, doc)
    return unforged(out.getvalue())


def _csv_header(out: IO[str], d: Decomposition, doc: dict[str, Any]) -> None:
    """The ``# name = value`` lines: the survey's settings, the three parts, the fit quality and the model."""
    out.write(
        f"# file = {shown(d.file)}\n# quantity = {shown(doc['quantity'])}\n# unit = {shown(doc['unit'])}\n"
        f"# convention = {shown(doc['convention'])}\n"
    )
    out.write(f"# note = {shown(d.note)}\n# x_ref = {d.x_ref:.6g} m ({shown(d.x_ref_is)})\n")
    for k in PARAMETERS:
        se = doc["standard_error"][k]
        out.write(f"# {k} = {doc[k]:.6g} {shown(doc['units'][k])}" + (f" +- {se:.3g}" if se is not None else "") + "\n")
    r2 = doc["r2"]
    out.write(f"# r2 = {'' if r2 is None else f'{r2:.6f}'}\n# residual = {doc['residual']:.6g} {shown(d.unit)} (rms)\n")
    out.write(f"# condition = {doc['condition']:.4g}\n")
    corr = doc["correlation"]
    if corr is not None:
        out.write(
            f"# model_mac = {corr['mac']:.6f}\n# model_scale = {corr['scale']:.6g}\n"
            f"# model_frequency = {corr['frequency_hz']:g} Hz ({shown(corr['frequency_from'])})\n"
        )


def _csv_points(out: IO[str], d: Decomposition, doc: dict[str, Any]) -> None:
    """The column names, then one row per measured point (with phases and the model when there are any)."""
    w = csv.writer(out, lineterminator="\n")
    corr = doc["correlation"]
    columns = CSV_COLUMNS + (("measured_phase_deg", "fitted_phase_deg") if d.mode == "phase" else ())
    columns += ("model", "model_error") if corr is not None else ()
    w.writerow(columns)
    for i, rec in enumerate(doc["points"]):
        row = [spreadsheet(str(rec["point"])), *(f"{rec[c]:.6g}" for c in CSV_COLUMNS[1:])]
        if d.mode == "phase":
            row += [f"{rec['phase_deg']['measured']:.6g}", f"{rec['phase_deg']['fitted']:.6g}"]
        if corr is not None:
            row += [f"{corr['points'][i]['model']:.6g}", f"{corr['points'][i]['error']:.6g}"]
        w.writerow(row)


def render_text(d: Decomposition, file: IO[str]) -> None:
    """The human report: what was assumed, the three amplitudes, the fit quality, and the points.

    Text from the files is shown inert, and no line is a workflow command (:mod:`dgvib.inert`)."""
    doc = document(d)
    out = io.StringIO()
    _assumptions(out, d)
    _parts(out, d, doc)
    _fit_quality(out, d, doc)
    _model_comparison(out, d, doc)
    _points(out, d, doc)
    file.write(unforged(out.getvalue()))


def _assumptions(file: IO[str], d: Decomposition) -> None:
    """The survey (points, quantity, unit, frequency, what is missing), the shape g and where x is measured from."""
    s, p, unit = d.survey, d.points, shown(d.unit)
    w = file.write
    freq = f" at {s.frequency:g} Hz" if s.frequency is not None else ""
    missing = f"; not measured: {shown(', '.join(map(str, p.missing)))}" if p.missing else ""
    w(f"{shown(d.file)}: {p.x.size} points, {shown(s.quantity)} {shown(s.convention)} [{unit}]{freq}{missing}\n")
    w(f"  shape g: {shown(d.shape)}\n")
    w(f"  x about the {shown(d.x_ref_is)} at x = {d.x_ref:.4g} m (frame {d.start:g} to {d.start + d.length:g} m)\n")
    w(f"  {shown(d.note)}\n\n")


def _parts(file: IO[str], d: Decomposition, doc: dict[str, Any]) -> None:
    """The three amplitudes (bending, bounce, pitch) with their standard errors."""
    w = file.write
    w(f"  {'part':<16} {'amplitude':>12}  {'std. error':>10}  unit\n")
    for k in PARAMETERS:
        se = doc["standard_error"][k]
        phase = f"  phase {doc['phase_deg'][k]:+.1f} deg" if d.mode == "phase" else ""
        label = f"{k} ({PART_NAMES[k]})"
        w(
            f"  {label:<16} {doc[k]:>12.4g}  {'n/a' if se is None else f'{se:.2g}':>10}  "
            f"{shown(doc['units'][k])} {shown(d.survey.convention)}{phase}\n"
        )


def _fit_quality(file: IO[str], d: Decomposition, doc: dict[str, Any]) -> None:
    """R², residual and condition; the r.m.s. of each part; the parts as 0-peak displacement when known."""
    unit = shown(d.unit)
    w = file.write
    r2 = doc["r2"]
    w(
        f"\n  R² = {'n/a' if r2 is None else f'{r2:.4f}'}, residual {doc['residual']:.3g} {unit} r.m.s. over the points, "
        f"condition {doc['condition']:.3g}, {d.result.dof} degrees of freedom\n"
    )
    rms = doc["rms"]
    w(
        f"  r.m.s. over the points: measured {rms['measured']:.3g}, rigid part {rms['rigid']:.3g}, "
        f"bending part {rms['bending']:.3g} {unit}\n"
    )
    disp = doc["displacement_0pk"]
    if disp is not None:
        w(
            f"  as 0-peak displacement: A_phi {disp['A_phi']:.3g} m, A_y {disp['A_y']:.3g} m, A_alpha {disp['A_alpha']:.3g} rad\n"
        )


def _model_comparison(file: IO[str], d: Decomposition, doc: dict[str, Any]) -> None:
    """How the measured shape compares with the machine model's, or why it was not compared."""
    unit = shown(d.unit)
    w = file.write
    corr = doc["correlation"]
    if corr is not None:
        model_a = ", ".join(f"{k} {corr['model_A'][k]:.3g}" for k in PARAMETERS)
        w(
            f"\n  model of {shown(str(d.machine))} at {corr['frequency_hz']:g} Hz ({shown(corr['frequency_from'])}), "
            f"{shown(corr['compared'])} compared:\n"
        )
        w(
            f"    MAC {corr['mac']:.3f}; measured ≈ {corr['scale']:.3g} × model; model {model_a} "
            f"({unit}, {unit}/m; {shown(d.survey.convention)})\n"
        )
        w(f"    r.m.s. error |measured| − |model| {corr['rms_error']:.3g} {unit}\n")
    elif d.correlation_note:
        w(f"\n  {shown(d.correlation_note)}\n")


def _points(file: IO[str], d: Decomposition, doc: dict[str, Any]) -> None:
    """One line per measured point: position, g, measured, fitted and each part (and the model's value)."""
    w = file.write
    corr = doc["correlation"]
    extra = f" {'model':>9} {'error':>9}" if corr is not None else ""
    w(
        f"\n  {'point':>5} {'x m':>8} {'g':>7} {'measured':>9} {'fitted':>9} {'rigid':>9} {'bending':>9} {'residual':>9}{extra}\n"
    )
    for i, rec in enumerate(doc["points"]):
        more = f" {corr['points'][i]['model']:>9.4g} {corr['points'][i]['error']:>9.3g}" if corr is not None else ""
        w(
            f"  {shown(str(rec['point'])):>5} {rec['x']:>8.4g} {rec['g']:>7.3f} {rec['measured']:>9.4g} {rec['fitted']:>9.4g} "
            f"{rec['rigid']:>9.4g} {rec['bending']:>9.4g} {rec['residual']:>9.3g}{more}\n"
        )
    if d.mode == "phase":
        w("  (values with phases: magnitudes shown; the JSON has the phases)\n")
