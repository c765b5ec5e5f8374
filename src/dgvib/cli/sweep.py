"""``dgvib sweep``: damped response over shaft speed, with the resonance peaks.

Registered on the main app with ``app.command("sweep", epilog=EPILOG)(sweep_command)``;
numpy, scipy and pydantic are imported inside the command.
"""

from __future__ import annotations

import os
import sys
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

EPILOG = (
    "Exit status: 0 no peak in the operating band, 1 a resonance peak lies inside rated × (1 ± separation), "
    "2 bad input or bad usage.\n\n"
    "Examples:\n\n"
    "  dgvib sweep configs/genset-9l-720.toml\n\n"
    "  dgvib sweep ship.toml --from 500 --to 900 --points 81 --format csv > runup.csv\n\n"
    "  dgvib sweep ship.toml --format json | jq '.peaks'"
)


class SweepFormat(str, Enum):
    """Output formats of ``dgvib sweep``."""

    text = "text"
    json = "json"
    csv = "csv"


def sweep_command(
    machine: Annotated[Path, typer.Argument(metavar="MACHINE", help="Machine file (TOML).", show_default=False)],
    start: Annotated[
        str, typer.Option("--from", metavar="RPM", help="Lowest shaft speed, rpm (or with a unit: '10 Hz').")
    ] = "0",
    stop: Annotated[
        Optional[str],
        typer.Option("--to", metavar="RPM", help="Highest shaft speed [default: 1.25 × rated].", show_default=False),
    ] = None,
    points: Annotated[
        int, typer.Option("--points", "-n", min=2, max=100_000, help="Speeds in the table, evenly spaced.")
    ] = 91,
    format: Annotated[SweepFormat, typer.Option("--format", "-f", help="Output format.")] = SweepFormat.text,
    output: Annotated[
        Optional[Path],
        typer.Option("--output", "-o", metavar="FILE", help="Write the output to FILE instead of stdout."),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Allow --output to replace an existing file.")] = False,
    exit_zero: Annotated[
        bool, typer.Option("--exit-zero", help="Exit 0 even when a peak lies in the operating band.")
    ] = False,
) -> None:
    """Damped response over shaft speed (run-up): amplitudes, mount forces, hull force, peaks.

    Solves every harmonic load (rotor unbalance, [[excitations]] forces and
    couples) at each speed with the mounts' loss factors, and combines them as
    overall r.m.s. Reports the amplitude at each mount and frame end, the force
    per mount, the net force into the hull and the transmissibility (hull force
    / exciting force), and the resonance peaks found (speed, amplitude, load and
    mode). Peaks are searched on a fine grid whatever --points is.
    """
    from dgvib.errors import InputError

    name = os.fspath(machine)
    try:
        from dgvib.workflow import load_machine

        model = load_machine(machine)
        low = _speed(start, "--from")
        high = _speed(stop, "--to") if stop is not None else None
        from dgvib.analysis.runup import sweep

        try:
            result = sweep(model, low, high, points)
        except ValueError as exc:
            typer.echo(f"dgvib: {exc}", err=True)
            raise typer.Exit(2) from None
    except InputError as exc:
        exc.file = exc.file or name
        typer.echo(f"dgvib: {exc} [{exc.code}]", err=True)
        raise typer.Exit(2) from None

    from dgvib.report import runup_tables as report

    if format is SweepFormat.json:
        text = report.render_json(result)
    elif format is SweepFormat.csv:
        text = report.render_csv(result)
    else:
        import io

        buf = io.StringIO()
        to_terminal = output is None and sys.stdout.isatty() and not os.environ.get("NO_COLOR")
        report.render_text(result, buf, color=to_terminal)
        text = buf.getvalue()
    if output is None:
        sys.stdout.write(text)
    else:
        from dgvib.io.atomic import write_atomic

        try:
            write_atomic(output, text, force=force)
        except InputError as exc:
            typer.echo(f"dgvib: {exc} [{exc.code}]", err=True)
            raise typer.Exit(2) from None
    resonant = any(result.in_band(p.rpm) for p in result.peaks)
    raise typer.Exit(1 if resonant and not exit_zero else 0)


def _speed(text: str, option: str) -> float:
    """A speed option in rpm: ``720``, ``720,5``, ``"12 Hz"``."""
    from dgvib.errors import InputError
    from dgvib.io.survey import decimal_comma
    from dgvib.io.units import KINDS, convert

    value = decimal_comma(text)
    try:
        rpm = float(value) if isinstance(value, float) else convert(value, KINDS["speed"])
    except ValueError as exc:
        raise InputError(f"{option}: {exc}", code="E003") from None
    if not (0 <= rpm < float("inf")):
        raise InputError(f"{option} must be a speed >= 0 rpm, got {text!r}", code="E003")
    return rpm
