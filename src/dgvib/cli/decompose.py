"""``dgvib decompose``: split a measured deflection shape into rigid and bending parts.

Written to be registered on the main app with
``app.command("decompose", epilog=EPILOG)(decompose_command)``. Heavy modules
(numpy, pydantic, matplotlib) are imported inside the command, matplotlib only
for ``--plot``.
"""

from __future__ import annotations

import os
import sys
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

EPILOG = (
    "Exit status: 0 the shape was split, 2 bad input, an ill-posed fit, or bad usage.\n\n"
    "Examples:\n\n"
    "  dgvib decompose configs/measurements/paper-720rpm.csv --length 4\n\n"
    "  dgvib decompose survey.csv --machine ship.toml --format json\n\n"
    "  dgvib decompose survey.toml --length 10.8 --plot shape.svg"
)


class UsageError(Exception):
    """Bad usage of the command line: one line on stderr, exit 2."""


class DecomposeFormat(str, Enum):
    """Output formats of ``dgvib decompose``."""

    text = "text"
    json = "json"
    csv = "csv"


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
    format: Annotated[DecomposeFormat, typer.Option("--format", "-f", help="Output format.")] = DecomposeFormat.text,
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

    survey_name = os.fspath(survey)
    try:
        if machine is not None and length is not None:
            raise UsageError("give --machine FILE or --length L, not both")
        span = _length(length) if length is not None else None
        fmt = _plot_format(plot, force) if plot is not None else None
        from dgvib.io.survey import load_survey

        data = load_survey(survey)
        model = None
        if machine is not None:
            from dgvib.io.loader import load

            model = load(machine)
        from dgvib.analysis.decomposition import decompose

        result = decompose(data, model, span, machine_file=os.fspath(machine) if machine is not None else None)
    except UsageError as exc:
        typer.echo(f"dgvib: {exc}", err=True)
        raise typer.Exit(2) from None
    except InputError as exc:
        if exc.file is None and exc.line is not None:
            exc.file = survey_name
        typer.echo(f"dgvib: {exc} [{exc.code}]", err=True)
        raise typer.Exit(2) from None

    from dgvib.io.atomic import write_atomic
    from dgvib.report import decomposition_tables as report

    if plot is not None and fmt is not None:
        try:
            write_atomic(plot, report.render_plot(result, fmt), force=force)
        except InputError as exc:
            typer.echo(f"dgvib: {exc} [{exc.code}]", err=True)
            raise typer.Exit(2) from None
        typer.echo(f"wrote {plot}", err=True)
    if format is DecomposeFormat.json:
        sys.stdout.write(report.render_json(result))
    elif format is DecomposeFormat.csv:
        sys.stdout.write(report.render_csv(result))
    else:
        report.render_text(result, sys.stdout)
    raise typer.Exit(0)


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
    from dgvib.report.decomposition_tables import PLOT_FORMATS

    name = os.fspath(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in PLOT_FORMATS:
        raise UsageError(f"--plot {name}: unknown format {path.suffix or '(no suffix)'!r}; use .png, .svg or .pdf")
    refuse_to_clobber(name, force=force, option="--plot")
    try:
        import matplotlib  # type: ignore[import-not-found]  # noqa: F401  (only for --plot)
    except ImportError:
        raise UsageError("--plot needs matplotlib, which is not installed (pip install matplotlib)") from None
    return fmt
