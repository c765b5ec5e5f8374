"""``dgvib sweep``, ``dgvib plot`` and ``dgvib report``: the response over speed, its pictures, the review page.

numpy, pydantic and matplotlib are imported inside the commands, so ``--help``
stays instant and a missing matplotlib is one clear message.
"""

from __future__ import annotations

import datetime as dt
import os
from collections.abc import Callable
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional, TypeVar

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
    show_progress,
    to_stdout,
    use_color,
)

if TYPE_CHECKING:
    from dgvib.analysis.result import Result
    from dgvib.io.machine import Machine


REPORT_SUFFIXES = (".html", ".htm")
T = TypeVar("T")

SWEEP_EPILOG = (
    "Exit status: 0 no peak in the operating band, 1 a resonance peak lies inside rated × (1 ± separation), "
    "2 bad input or bad usage.\n\n"
    "Examples:\n\n"
    "  dgvib sweep configs/genset-9l-720.toml\n\n"
    "  dgvib sweep ship.toml --from 500 --to 900 --points 81 --format csv > runup.csv\n\n"
    "  dgvib sweep ship.toml --format json | jq '.peaks'"
)

PLOT_EPILOG = (
    "Kinds: modes (the frame to scale with mounts, masses and loads; the bending modes g(x); the coupled mode "
    "shapes), response (largest frame amplitude vs shaft speed, r.m.s., with the operating band and the peaks), "
    "interference (Campbell diagram: natural frequencies vs excitation orders, crossings in the operating band "
    "highlighted), stiffness (natural frequencies vs a factor on every mount stiffness, with the excitations' "
    "keep-clear bands), rigid (the six rigid-body modes of a spatial machine, every mount with y: each in plan x–y "
    "and end elevation y–z, at rest and displaced), elastic (the spatial coupled modes beyond the six rigid-body "
    "ones, the frame's vertical bending, lateral bending and torsion: each as the frame axis's lateral displacement "
    "in plan x–y, its vertical displacement in side elevation x–z and its twist θ_x along x, at rest and "
    "displaced), all (the four, and rigid and elastic for a spatial machine, in one figure; as PDF one page "
    "each).\n\n"
    "Exit status: 0 the file was written, 2 bad input, an ill-posed model (or --kind rigid or --kind elastic for a "
    "machine analysed in the vertical plane), or bad usage.\n\n"
    "Examples:\n\n"
    "  dgvib plot configs/genset-9l-720.toml --out genset.png\n\n"
    "  dgvib plot ship.toml --out campbell.svg --kind interference\n\n"
    "  dgvib plot ship.toml --out rigid.svg --kind rigid\n\n"
    "  dgvib plot ship.toml --out elastic.svg --kind elastic\n\n"
    "  dgvib plot ship.toml --out review.pdf --force"
)

REPORT_EPILOG = (
    "The page holds the provenance (file, SHA-256, dgvib version), every check with its margin, the natural "
    "frequencies and reduction error, the forced response to every harmonic load, the ISO 8528-9 evaluation, "
    "the run-up peaks and the pictures of `dgvib plot` (the rigid-body modes too for a spatial machine). It is one file with inline SVG and CSS: no "
    "scripts, no links, opens offline.\n\n"
    "Exit status: 0 the report was written (whether the design passes or not: see `dgvib check`), "
    "2 bad input, an ill-posed model, or bad usage.\n\n"
    "Examples:\n\n"
    "  dgvib report configs/genset-9l-720.toml --out genset-review.html\n\n"
    "  dgvib report ship.toml --out review.html --force"
)


class PlotKind(str, Enum):
    """Pictures of ``dgvib plot``."""

    modes = "modes"
    response = "response"
    interference = "interference"
    stiffness = "stiffness"
    rigid = "rigid"
    elastic = "elastic"
    all = "all"


MachineArg = Annotated[Path, typer.Argument(metavar="MACHINE", help="Machine file (TOML).", show_default=False)]


@app.command("sweep", epilog=SWEEP_EPILOG)
def sweep_command(
    machine: Annotated[Path, typer.Argument(metavar="MACHINE", help="Machine file (TOML).", show_default=False)],
    start: Annotated[
        str, typer.Option("--from", metavar="RPM", help="Lowest shaft speed, rpm (or with a unit: '10 Hz').")
    ] = "0",
    stop: Annotated[
        Optional[str],
        typer.Option(
            "--to",
            metavar="RPM",
            help="Highest shaft speed [default: 1.25 × rated, or past the operating band when it reaches further].",
            show_default=False,
        ),
    ] = None,
    points: Annotated[
        int, typer.Option("--points", "-n", min=2, max=100_000, help="Speeds in the table, evenly spaced.")
    ] = 91,
    format: Annotated[TableFormat, typer.Option("--format", "-f", help="Output format.")] = TableFormat.text,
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
    try:  # the options first: a bad --from is the command line's fault, not the file's
        low = _speed(start, "--from")
        high = _speed(stop, "--to") if stop is not None else None
    except UsageError as exc:
        fail(str(exc))
    try:
        from dgvib.workflow import load_machine

        model = load_machine(machine)
        from dgvib.analysis.runup import sweep

        try:
            result = _with_progress(lambda tick: sweep(model, low, high, points, progress=tick))
        except ValueError as exc:
            fail(f"{name}: {exc}")
    except InputError as exc:
        exc.file = exc.file or name
        typer.echo(exc.report(), err=True)
        raise typer.Exit(2) from None

    from dgvib.report import runup_tables as report

    if format is TableFormat.json:
        text = report.render_json(result)
    elif format is TableFormat.csv:
        text = report.render_csv(result)
    else:
        import io

        buf = io.StringIO()
        report.render_text(result, buf, color=output is None and use_color())
        text = buf.getvalue()
    emit(text, output, force)
    resonant = any(result.in_band(p.rpm) for p in result.peaks)
    raise typer.Exit(1 if resonant and not exit_zero else 0)


def _speed(text: str, option: str) -> float:
    """A speed option in rpm: ``720``, ``720,5``, ``"12 Hz"``."""
    from dgvib.io.survey import decimal_comma
    from dgvib.io.units import KINDS, convert

    value = decimal_comma(text)
    try:
        rpm = float(value) if isinstance(value, float) else convert(value, KINDS["speed"])
    except ValueError as exc:
        raise UsageError(f"{option}: {exc}") from None
    if not (0 <= rpm < float("inf")):
        raise UsageError(f"{option} must be a speed >= 0 rpm, got {text!r}")
    return rpm


@app.command("plot", epilog=PLOT_EPILOG)
def plot_command(
    machine: MachineArg,
    out: Annotated[
        Path,
        typer.Option(
            "--out",
            "-o",
            metavar="FILE",
            help="Picture to write: .png, .svg or .pdf (the suffix sets the format).",
            show_default=False,
        ),
    ],
    kind: Annotated[PlotKind, typer.Option("--kind", "-k", help="Which picture.")] = PlotKind.all,
    force: Annotated[bool, typer.Option("--force", help="Allow --out to replace an existing file.")] = False,
) -> None:
    """Draw the design-review pictures of a machine: mode shapes, run-up, Campbell diagram, stiffness map.

    The numbers are those of `dgvib check` (the project's criteria apply):
    coupled natural frequencies of the reduced model (N bending modes, bounce,
    pitch), the damped response over the default range of `dgvib sweep` (overall r.m.s. of
    every harmonic load; needs mount loss factors), and the natural frequencies
    with every mount stiffness scaled by 0.1 ... 10. A spatial machine (every
    mount gives y) adds its six rigid-body modes in plan and end elevation, and
    its elastic modes (the frame's bending and torsion in space) along the frame.
    """

    def work() -> bytes:
        from dgvib.io.atomic import refuse_to_clobber

        fmt = picture_format(out, "--out")
        refuse_to_clobber(out, force=force, option="--out")
        require_matplotlib("plot")
        from dgvib.analysis import pictures
        from dgvib.plot import figures as plots

        model, result = _analysed(machine, dt.date.today())
        data = pictures.picture(model, kind.value, result=result)  # type: ignore[arg-type]
        return plots.render(data, fmt)

    _run(machine, out, force, work)


@app.command("report", epilog=REPORT_EPILOG)
def report_command(
    machine: MachineArg,
    out: Annotated[
        Path,
        typer.Option("--out", "-o", metavar="FILE", help="HTML file to write (.html).", show_default=False),
    ],
    force: Annotated[bool, typer.Option("--force", help="Allow --out to replace an existing file.")] = False,
) -> None:
    """Write a self-contained HTML design-review report of a machine: checks, frequencies, response, pictures.

    The numbers are those of `dgvib check` (the project's criteria and
    select/ignore settings apply; waivers are judged on today's date, which the
    report prints).
    """

    def work() -> bytes:
        from dgvib.io.atomic import refuse_to_clobber

        if os.fspath(out) != "-":
            if out.suffix.lower() not in REPORT_SUFFIXES:
                raise UsageError(f"--out {os.fspath(out)}: the report is HTML; give a file name ending in .html, or -")
            refuse_to_clobber(out, force=force, option="--out")
        require_matplotlib("report")
        from dgvib.analysis import pictures
        from dgvib.plot import figures as plots
        from dgvib.report import html

        today = dt.date.today()
        model, result = _analysed(machine, today)
        data = pictures.pictures(model, result)
        page = html.render(
            result,
            svgs=plots.svgs(data),
            sweep=data.sweep,
            sweep_note=data.response_note,
            description=model.machine.description,
            judged_on=today,
        )
        return page.encode("utf-8")

    _run(machine, out, force, work)


# ----------------------------------------------------------------------------- shared steps


def _with_progress(work: Callable[[Callable[[int, int], None] | None], T]) -> T:
    """Run ``work(tick)`` with a progress bar on stderr on a terminal (none in CI or a pipe)."""
    if not show_progress():
        return work(None)
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TaskProgressColumn, TimeRemainingColumn

    columns = ("solving speeds", BarColumn(), TaskProgressColumn(), TimeRemainingColumn())
    with Progress(*columns, transient=True, console=Console(stderr=True)) as bar:
        task = bar.add_task("sweep", total=None)

        def tick(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)

        return work(tick)


def _run(machine: Path, out: Path, force: bool, work: Callable[[], bytes]) -> None:
    """Do the work, write --out atomically, and exit: 0 written, 2 with one line on stderr."""
    from dgvib.errors import InputError

    name = os.fspath(machine)
    try:
        data = work()
        emit(data, out, force)
    except UsageError as exc:
        say(f"dgvib: {exc}")
        raise typer.Exit(2) from None
    except InputError as exc:  # ModelError too; errors about --out name that file
        exc.file = exc.file or name
        typer.echo(exc.report(), err=True)
        raise typer.Exit(2) from None
    except typer.Exit:  # a usage error already reported (fail() raises it): not a bug
        raise
    except Exception as exc:  # a bug must still not show the user a traceback
        if os.environ.get("DGVIB_DEBUG"):
            raise
        from dgvib.errors import internal_error

        bug = internal_error(exc, name)
        say(f"dgvib: {bug} [{bug.code}]")
        raise typer.Exit(2) from None
    if not to_stdout(out):
        say(f"wrote {out}")
    raise typer.Exit(0)


def _analysed(path: Path, today: dt.date) -> tuple[Machine, Result]:
    """The machine and its analysis as ``dgvib check`` reports them (project criteria, select/ignore)."""
    from dgvib.workflow import Options, analyse_machine

    return analyse_machine(path, Options(today=today))
