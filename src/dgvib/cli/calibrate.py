"""``dgvib calibrate``: fit mount and frame stiffness factors to measurements.

Written to be registered on the main app with
``app.command("calibrate", epilog=EPILOG)(calibrate_command)``. Heavy modules
(numpy, scipy, pydantic) are imported inside the command.
"""

from __future__ import annotations

import json
import math
import os
import sys
from enum import Enum
from pathlib import Path
from typing import IO, TYPE_CHECKING, Annotated, Optional

import typer

from dgvib.cli.decompose import UsageError  # one usage error for the measurement commands

if TYPE_CHECKING:
    from dgvib.analysis.calibration import Calibration

EPILOG = (
    "Exit status: 0 calibrated, 2 bad input, a model that cannot be evaluated, or bad usage.\n\n"
    "Examples:\n\n"
    "  dgvib calibrate ship.toml --frequencies 4.1,4.2,31.5\n\n"
    "  dgvib calibrate ship.toml --survey survey.csv --frequencies 4.1,4.2 --write calibrated.toml\n\n"
    "  dgvib calibrate ship.toml --survey survey.csv --format json"
)


class CalibrateFormat(str, Enum):
    """Output formats of ``dgvib calibrate``."""

    text = "text"
    json = "json"


def calibrate_command(
    machine: Annotated[Path, typer.Argument(metavar="MACHINE", help="Machine file (TOML).", show_default=False)],
    survey: Annotated[
        Optional[Path],
        typer.Option("--survey", "-s", metavar="FILE", help="Measured deflection shape: CSV, or TOML (*.toml)."),
    ] = None,
    frequencies: Annotated[
        Optional[str],
        typer.Option(
            "--frequencies", metavar="F1,F2,...", help="Measured natural frequencies [Hz], ascending, at most 3."
        ),
    ] = None,
    write: Annotated[
        Optional[Path],
        typer.Option("--write", "-w", metavar="FILE", help="Write the calibrated machine file here."),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Allow --write to replace an existing file.")] = False,
    format: Annotated[CalibrateFormat, typer.Option("--format", "-f", help="Output format.")] = CalibrateFormat.text,
) -> None:
    """Fit a mount stiffness factor s_c and a frame bending stiffness factor s_ej to measurements.

    Every [[mounts]] stiffness is multiplied by s_c and every
    frame.bending_stiffness by s_ej (bounded to 0.1 ... 10, bounded least
    squares in log space). Measured frequencies (--frequencies, Hz, ascending)
    are matched in order to the lowest mounted frequencies of the full FE model;
    a survey (--survey) is matched by the model's forced-response shape at the
    survey's frequency (else the rotor speed) at the measured points, after the
    best scale factor. Reports the factors with standard errors from the
    Jacobian at the solution (covariance s²·(JᵀJ)⁻¹), the residual, and the
    frequencies before and after. --write writes the machine file with the
    scaled stiffnesses (in SI numbers), every other key as it was (comments are
    not kept); an existing file only with --force.
    """
    from dgvib.errors import InputError
    from dgvib.io.atomic import refuse_to_clobber

    survey_name = os.fspath(survey) if survey is not None else None
    try:
        measured = _frequencies(frequencies) if frequencies is not None else []
        if survey is None and not measured:
            raise UsageError("give --survey FILE and/or --frequencies F1,F2,...")
        if write is not None:
            refuse_to_clobber(write, force=force, option="--write")
        from dgvib.io.loader import parse, read_bytes, validate

        name = os.fspath(machine)
        raw = read_bytes(name)
        document, text = parse(raw, name)
        model = validate(document, text, name)
        import hashlib

        from dgvib.io.machine import Source

        model._source = Source(name, hashlib.sha256(raw).hexdigest(), text)
        data = None
        if survey is not None:
            from dgvib.io.survey import load_survey

            data = load_survey(survey)
        from dgvib.analysis.calibration import calibrate

        result = calibrate(model, document, survey=data, frequencies=measured)
        if write is not None:
            import tomli_w

            from dgvib.io.atomic import write_atomic

            write_atomic(write, tomli_w.dumps(result.document), force=force)
    except UsageError as exc:
        typer.echo(f"dgvib: {exc}", err=True)
        raise typer.Exit(2) from None
    except InputError as exc:
        if exc.file is None and exc.line is not None and survey_name is not None:
            exc.file = survey_name
        typer.echo(f"dgvib: {exc} [{exc.code}]", err=True)
        raise typer.Exit(2) from None

    if write is not None:
        typer.echo(f"wrote {write}", err=True)
    if format is CalibrateFormat.json:
        from dgvib.analysis.calibration import to_dict

        out = to_dict(result)
        out["written"] = os.fspath(write) if write is not None else None
        sys.stdout.write(json.dumps(out, indent=2, ensure_ascii=False) + "\n")
    else:
        render_text(result, sys.stdout)
    raise typer.Exit(0)


def _frequencies(text: str) -> list[float]:
    """``4.1,4.2,31.5`` (or separated by ``;`` or spaces) -> Hz."""
    parts = [p for p in text.replace(";", ",").replace(" ", ",").split(",") if p.strip()]
    if not parts:
        raise UsageError(f"--frequencies: no values in {text!r}")
    out = []
    for p in parts:
        try:
            f = float(p)
        except ValueError:
            raise UsageError(
                f"--frequencies: cannot read {p.strip()!r} as a number (Hz, separated by commas)"
            ) from None
        if not (math.isfinite(f) and f > 0):
            raise UsageError(f"--frequencies: {p.strip()!r} is not a positive frequency")
        out.append(f)
    return out


def _sigma(v: float) -> str:
    return f"{v:.3g}" if math.isfinite(v) else "n/a"


def render_text(cal: Calibration, out: IO[str]) -> None:
    """A short human-readable report."""
    from dgvib.analysis.calibration import BOUNDS, FREQUENCIES_NOTE

    w = out.write
    w(f"Calibration of {cal.machine}" + (f" ({cal.file})" if cal.file else "") + "\n")
    if cal.survey_file:
        w(f"survey: {cal.survey_file}\n")
    w(f"factors (bounds {BOUNDS[0]:g} ... {BOUNDS[1]:g}; ± one standard error):\n")
    for f in (cal.mount_factor, cal.frame_factor):
        flag = "  (at a bound)" if f.at_bound else ""
        w(f"  {f.name:<24} {f.value:.5g} ± {_sigma(f.sigma)}{flag}\n")
    if math.isfinite(cal.correlation):
        w(f"  correlation of the two estimates: {cal.correlation:+.3f}\n")
    w(
        f"residual ‖r‖: {cal.residual:.4g} (before {cal.residual_before:.4g}); {cal.residuals} residuals, {cal.dof} degrees of freedom\n"
    )
    if cal.measured:
        w(f"frequencies [Hz], {FREQUENCIES_NOTE}:\n")
        w(f"  {'measured':>10} {'before':>10} {'after':>10}\n")
        for m, b, a in zip(cal.measured, cal.before, cal.after):
            w(f"  {m:>10.4g} {b:>10.4g} {a:>10.4g}\n")
    ff_b, ff_a = cal.result_before.frequencies.full_fe, cal.result_after.frequencies.full_fe
    w(
        "full FE mounted frequencies [Hz]: before "
        + ", ".join(f"{v:.4g}" for v in ff_b)
        + "; after "
        + ", ".join(f"{v:.4g}" for v in ff_a)
        + "\n"
    )
    if cal.shape_before is not None and cal.shape_after is not None:
        sb, sa = cal.shape_before, cal.shape_after
        w(
            f"shape at {sa.frequency:.4g} Hz ({sa.frequency_from}; {sa.compared}): "
            f"MAC {sb.mac:.4f} -> {sa.mac:.4f}, misfit {sb.misfit:.4g} -> {sa.misfit:.4g}, "
            f"scale |s| {abs(sb.scale):.4g} -> {abs(sa.scale):.4g}\n"
        )
    for note in cal.notes:
        w(f"note: {note}\n")
