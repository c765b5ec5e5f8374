"""Command line: ``dgvib check FILE...``.

Thin: parse options, run :func:`check_file` on each file, hand the outcomes to
a renderer, exit with a stable status. Heavy modules (numpy, pydantic, rich)
are imported inside the commands so that ``--help`` is instant.
"""

from __future__ import annotations

import os
import sys
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer

from dgvib import __version__

if TYPE_CHECKING:
    from dgvib.report.outcome import Outcome

EXIT_CODES_HELP = "Exit status: 0 every check passes, 1 a check fails, 2 bad input or usage."

app = typer.Typer(
    name="dgvib",
    help=(
        "Vibration design check for resiliently mounted generating sets.\n\n"
        "The frame is an elastic beam on the mounts (first bending mode, bounce, pitch): "
        "dgvib computes its natural frequencies and forced response to the rotor unbalance "
        "and checks them against the excitations.\n\n"
        f"{EXIT_CODES_HELP}"
    ),
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


class Format(str, Enum):
    """Output formats of ``dgvib check``."""

    text = "text"
    json = "json"


def _version(value: bool) -> None:
    if value:
        typer.echo(f"dgvib {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        Optional[bool],
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit."),
    ] = None,
) -> None:
    """Vibration design check for resiliently mounted generating sets."""


def check_file(path: str) -> Outcome:
    """Load, validate and analyse one machine file; never raises for bad input."""
    from dgvib.analysis import analyse
    from dgvib.config.loader import load
    from dgvib.errors import InputError
    from dgvib.report.outcome import Outcome

    try:
        machine = load(path)
    except InputError as exc:
        return Outcome(path, error=exc)
    sha = machine.source.sha256 if machine.source else None
    try:
        return Outcome(path, result=analyse(machine), sha256=sha)
    except InputError as exc:
        exc.file = exc.file or path
        return Outcome(path, error=exc, sha256=sha)
    except Exception as exc:  # a bug must still not show the user a traceback
        if os.environ.get("DGVIB_DEBUG"):
            raise
        message = f"internal error ({type(exc).__name__}: {exc}); please report it with this file"
        return Outcome(path, error=InputError(message, file=path), sha256=sha)


def _use_color() -> bool:
    return sys.stdout.isatty() and "NO_COLOR" not in os.environ and os.environ.get("TERM") != "dumb"


@app.command(epilog=f"{EXIT_CODES_HELP}\n\nExamples:\n\n  dgvib check configs/genset-9l-720.toml\n\n  dgvib check --format json configs/*.toml > results.json")
def check(
    files: Annotated[list[Path], typer.Argument(help="Machine description files (TOML).", show_default=False)],
    format: Annotated[Format, typer.Option("--format", "-f", help="Output format.")] = Format.text,
    output: Annotated[
        Optional[Path], typer.Option("--output", "-o", help="Write the report to this file (atomically) instead of stdout.")
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Allow --output to replace an existing file.")] = False,
) -> None:
    """Check natural frequencies, isolation and forced response of each machine file.

    Every file gets its own result: the partial frequencies of the paper (mounted
    bending p, rigid body p_T1, p_T2), the coupled 3-DOF frequencies, the full FE
    beam on the mounts for reference, the response to the rotor unbalance
    (0-peak), and each check with its code, margin and status.
    """
    from dgvib.report.outcome import exit_status

    outcomes = [check_file(os.fspath(f)) for f in files]
    for o in outcomes:
        if o.error is not None and (format is not Format.text or output is not None):
            # Machine formats carry the error; stderr still gets one line for the log.
            typer.echo(f"dgvib: {o.error}", err=True)
    if format is Format.json:
        from dgvib.report import json as json_report

        text = json_report.render(outcomes)
        _emit(text, output, force)
    else:
        import io

        from dgvib.report import text as text_report

        if output is None:
            text_report.render(outcomes, sys.stdout, color=_use_color())
        else:
            buffer = io.StringIO()
            text_report.render(outcomes, buffer, color=False)
            _emit(buffer.getvalue(), output, force)
    raise typer.Exit(exit_status(outcomes))


def _emit(text: str, output: Path | None, force: bool) -> None:
    if output is None:
        sys.stdout.write(text)
        return
    from dgvib.errors import InputError
    from dgvib.fileio import write_atomic

    try:
        write_atomic(output, text, force=force)
    except InputError as exc:
        typer.echo(f"dgvib: {exc}", err=True)
        raise typer.Exit(2) from None


def main() -> None:
    """Console-script entry point."""
    try:
        app()
    except KeyboardInterrupt:
        sys.stderr.write("dgvib: interrupted\n")
        sys.exit(130)
    except Exception as exc:  # never a traceback for the user; DGVIB_DEBUG=1 shows it
        if os.environ.get("DGVIB_DEBUG"):
            raise
        sys.stderr.write(f"dgvib: internal error ({type(exc).__name__}: {exc}); please report it\n")
        sys.exit(2)
