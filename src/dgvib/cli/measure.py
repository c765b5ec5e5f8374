"""``dgvib decompose | calibrate``: the commands that work from measurements.

``decompose`` splits a measured deflection shape into rigid and bending parts;
``calibrate`` fits mount and frame stiffness factors to measured frequencies
and shapes. Heavy modules (numpy, scipy, pydantic, matplotlib) are imported
inside the commands, matplotlib only for ``decompose --plot``.
"""

from __future__ import annotations

import math
import os
import sys
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, NoReturn, Optional

import typer

from dgvib.cli.common import (
    TableFormat,
    UsageError,
    app,
    emit,
    fail,
    picture_format,
    require_matplotlib,
    say,
    to_stdout,
)
from dgvib.inert import dumps
from dgvib.workflow import load_machine, read_machine

if TYPE_CHECKING:
    from dgvib.analysis.calibration import Calibration
    from dgvib.analysis.decomposition import Decomposition
    from dgvib.errors import InputError

DECOMPOSE_EPILOG = (
    "Exit status: 0 the shape was split, 2 bad input, an ill-posed fit, or bad usage.\n\n"
    "Examples:\n\n"
    "  dgvib decompose configs/measurements/paper-720rpm.csv --length 4\n\n"
    "  dgvib decompose survey.csv --machine ship.toml --format json\n\n"
    "  dgvib decompose survey.toml --length 10.8 --plot shape.svg"
)

CALIBRATE_EPILOG = (
    "Exit status: 0 calibrated, 1 the calibration failed (a factor ended on its bound, or a check that passed "
    "before fails after it; --write then writes nothing unless --force), 2 bad input, a model that cannot be "
    "evaluated, or bad usage.\n\n"
    "Examples:\n\n"
    "  dgvib calibrate ship.toml --frequencies 4.1,4.2,31.5\n\n"
    "  dgvib calibrate ship.toml --survey survey.csv --frequencies 4.1,4.2 --write calibrated.toml\n\n"
    "  dgvib calibrate ship.toml --survey survey.csv --format json"
)


class CalibrateFormat(str, Enum):
    """Output formats of ``dgvib calibrate``."""

    text = "text"
    json = "json"


def _input_error(exc: InputError, survey: str | None) -> NoReturn:
    """Exit 2 for bad input; a survey's errors name a line but not yet the file."""
    if exc.file is None and exc.line is not None and survey is not None:
        exc.file = survey
    fail(exc)


# ---------------------------------------------------------------- decompose


@app.command("decompose", epilog=DECOMPOSE_EPILOG)
def decompose_command(
    survey: Annotated[
        Path, typer.Argument(metavar="SURVEY", help="Measurement file: CSV, or TOML (*.toml).", show_default=False)
    ],
    machine: Annotated[
        Optional[Path],
        typer.Option(
            "--machine", "-m", metavar="FILE", help="Machine file: g from its frame, x about its centre of mass."
        ),
    ] = None,
    length: Annotated[
        Optional[str],
        typer.Option(
            "--length", "-L", metavar="L", help="Frame length [m] of a uniform free-free beam (no --machine)."
        ),
    ] = None,
    format: Annotated[TableFormat, typer.Option("--format", "-f", help="Output format.")] = TableFormat.text,
    plot: Annotated[
        Optional[Path],
        typer.Option(
            "--plot", metavar="FILE", help="Also draw the shape and its parts (.png, .svg or .pdf; needs matplotlib)."
        ),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Allow --plot to replace an existing file.")] = False,
) -> None:
    """Split a measured deflection shape into bounce, pitch and bending (least squares).

    Fits y(x) = g(x)·A_phi + A_y + x·A_alpha to the survey's amplitudes, with g
    the first free-free bending mode of the machine's frame (--machine) or of a
    uniform beam of length L (--length), normalised max|g| = 1, g > 0 at the
    first end, and x about the centre of mass (the midpoint with --length).
    Reports the rigid part (A_y bounce, A_alpha pitch per metre), the bending
    part A_phi, each with its standard error, the residual, R² and the
    condition number of the fit, in the survey's unit and convention. Without
    phases the magnitudes are treated as in phase and signed by continuity
    (a sign change only at a V-shaped minimum of |y|, where it fits better).
    """
    from dgvib.errors import InputError

    try:
        if machine is not None and length is not None:
            raise UsageError("give --machine FILE or --length L, not both")
        span = _length(length) if length is not None else None
        fmt = _plot_format(plot, force) if plot is not None else None
        result = _decompose(survey, machine, span)
    except UsageError as exc:
        fail(exc)
    except InputError as exc:
        _input_error(exc, os.fspath(survey))
    if plot is not None and fmt is not None:
        _write_plot(result, plot, fmt, force)
    _render_decomposition(result, format)
    raise typer.Exit(0)


def _decompose(survey: Path, machine: Path | None, span: float | None) -> Decomposition:
    """The split of the survey's shape with the machine's (else the uniform beam's) bending mode."""
    from dgvib.analysis.decomposition import decompose
    from dgvib.io.survey import load_survey

    data = load_survey(survey)
    model = load_machine(machine) if machine is not None else None
    return decompose(data, model, span, machine_file=os.fspath(machine) if machine is not None else None)


def _write_plot(result: Decomposition, plot: Path, fmt: str, force: bool) -> None:
    from dgvib.analysis.pictures import decomposition_data
    from dgvib.plot.measured_shape import render_decomposition

    emit(render_decomposition(decomposition_data(result), fmt), plot, force)
    if not to_stdout(plot):
        say(f"wrote {plot}")


def _render_decomposition(result: Decomposition, format: TableFormat) -> None:
    from dgvib.report import decomposition_tables as report

    if format is TableFormat.json:
        sys.stdout.write(report.render_json(result))
    elif format is TableFormat.csv:
        sys.stdout.write(report.render_csv(result))
    else:
        report.render_text(result, sys.stdout)


def _length(text: str) -> float:
    """--length as metres: ``10.8``, ``10,8``, ``"10800 mm"``."""
    from dgvib.io.survey import decimal_comma
    from dgvib.io.units import KINDS, convert

    value = decimal_comma(text)
    try:
        span = float(value) if isinstance(value, float) else convert(value, KINDS["length"])
    except ValueError as exc:
        raise UsageError(f"--length: {exc}") from None
    if not (span > 0 and span < float("inf")):
        raise UsageError(f"--length must be a positive length, got {text!r}")
    return span


def _plot_format(path: Path, force: bool) -> str:
    """The plot's format from its suffix; refuse an existing file and a missing matplotlib before any work."""
    from dgvib.io.atomic import refuse_to_clobber

    fmt = picture_format(path, "--plot")
    refuse_to_clobber(os.fspath(path), force=force, option="--plot")
    require_matplotlib("--plot")
    return fmt


# ---------------------------------------------------------------- calibrate


@app.command("calibrate", epilog=CALIBRATE_EPILOG)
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
    scaled stiffnesses (in SI numbers, 7 significant digits) and nothing else
    changed, comments and layout kept; an existing file only with --force.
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
        result = _calibrate(machine, survey, measured)
        # A factor on its bound, or checks the calibration breaks: the file is not written unless forced.
        written = write is not None and (force or not result.failures)
        if written and write is not None:
            _write_calibrated(result, write, force)
    except UsageError as exc:
        fail(exc)
    except InputError as exc:
        _input_error(exc, survey_name)
    if written:
        if not to_stdout(write):
            say(f"wrote {write}")
    elif write is not None:
        say(f"dgvib: the calibration failed; {write} not written (--force writes it anyway)")
    for failure in result.failures:
        say(f"dgvib: calibration failed: {failure}")
    # --write -: the machine file is the output on stdout, so the report goes to stderr (as select's).
    out = sys.stderr if written and write is not None and to_stdout(write) else sys.stdout
    if format is CalibrateFormat.json:
        out.write(_calibration_json(result, write if written else None))
    else:
        from dgvib.report.calibration_tables import render_text

        render_text(result, out)
    raise typer.Exit(1 if result.failures else 0)


def _calibrate(machine: Path, survey: Path | None, measured: list[float]) -> Calibration:
    """The fit, on the machine as ``dgvib check`` reads it; the calibrated document is the file's own."""
    from dgvib.analysis.calibration import calibrate
    from dgvib.io.survey import load_survey

    loaded = read_machine(machine)
    data = load_survey(survey) if survey is not None else None
    return calibrate(loaded.machine, loaded.document, survey=data, frequencies=measured)


def _write_calibrated(result: Calibration, write: Path, force: bool) -> None:
    from dgvib.io.writeback import rewritten

    # Into the file's own text: only the scaled values change, comments and layout stay.
    emit(rewritten(result.source_text, result.values), write, force)


def _calibration_json(result: Calibration, write: Path | None) -> str:
    from dgvib.analysis.calibration import to_dict

    out = to_dict(result)
    out["written"] = os.fspath(write) if write is not None else None
    return dumps(out, indent=2, ensure_ascii=False) + "\n"


#: Measured natural frequencies a mounted set can have [Hz] (those of `[[excitations]] frequency`).
MEASURED_HZ = (0.01, 1e6)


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
        if not (math.isfinite(f) and MEASURED_HZ[0] <= f <= MEASURED_HZ[1]):
            lo, hi = MEASURED_HZ
            raise UsageError(f"--frequencies: {p.strip()!r} is not a natural frequency between {lo:g} and {hi:g} Hz")
        out.append(f)
    return out
