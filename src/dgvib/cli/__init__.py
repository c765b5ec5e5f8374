"""Command line: ``dgvib check | validate | schema | init``.

Thin: parse options, evaluate each file with :func:`evaluate`, hand the
outcomes to a renderer, exit with a stable status. Heavy modules (numpy,
pydantic, rich) are imported inside the commands so that ``--help`` is instant.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import os
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

# dgvib's matrices are a few hundred rows: one BLAS thread is fastest, and
# threads that spin-wait for busy cores made --jobs runs 30× slower. Set before
# numpy is imported; a user's explicit setting wins.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
# dgvib uses no pydantic plugins; looking for them costs importlib.metadata (~25 ms a start).
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")

import typer  # noqa: E402

from dgvib import __version__  # noqa: E402

if TYPE_CHECKING:
    from dgvib.analysis.selection import Objective, Scan, Space
    from dgvib.io.discover import Target
    from dgvib.io.settings import Settings
    from dgvib.report.outcome import Outcome

EXIT_CODES_HELP = "Exit status: 0 every check passes, 1 a check fails, 2 a file could not be evaluated or bad usage."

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
    json_lines = "json-lines"
    junit = "junit"
    github = "github"
    sarif = "sarif"
    markdown = "markdown"


class ValidateFormat(str, Enum):
    """Output formats of ``dgvib validate``."""

    text = "text"
    json = "json"
    github = "github"


@dataclass(frozen=True)
class Options:
    """Per-run choices that every file's evaluation needs (picklable for --jobs)."""

    config: str | None = None
    isolated: bool = False
    select: tuple[str, ...] | None = None
    ignore: tuple[str, ...] | None = None
    stdin: bytes | None = None
    stdin_filename: str = "<stdin>"
    today: dt.date | None = None
    analyse: bool = True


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


def settings_for(path: str, options: Options) -> Settings:
    """The project settings that apply to ``path`` under ``options``."""
    from dgvib.io import settings

    if options.isolated:
        return settings.DEFAULTS
    if options.config is not None:
        return settings.read_settings(options.config)
    return settings.discover(path)


def evaluate(target: Target, options: Options = Options()) -> Outcome:
    """Load, validate and (unless ``options.analyse`` is false) analyse one file.

    Never raises for bad input: the problem becomes the outcome's error.
    """
    from dgvib.analysis.check import analyse
    from dgvib.errors import InputError
    from dgvib.io.discover import STDIN
    from dgvib.io.loader import loads, read_bytes
    from dgvib.io.settings import apply_criteria
    from dgvib.report.outcome import Outcome

    name = options.stdin_filename if target.path == STDIN else target.path
    if target.error is not None:
        return Outcome(name, error=target.error)
    sha = None
    try:
        raw = (options.stdin or b"") if target.path == STDIN else read_bytes(target.path)
        sha = hashlib.sha256(raw).hexdigest()
        machine = loads(raw, file=name)
        if not options.analyse:
            return Outcome(name, sha256=sha, valid=True)
        project = settings_for(name, options)
        machine = apply_criteria(machine, project)
        result = analyse(machine, today=options.today)
        select = options.select if options.select is not None else project.select
        ignore = options.ignore if options.ignore is not None else project.ignore
        if select or ignore:
            result = result.selected(select, ignore)
        return Outcome(name, result=result, sha256=sha)
    except InputError as exc:
        exc.file = exc.file or name
        return Outcome(name, error=exc, sha256=sha)
    except Exception as exc:  # a bug must still not show the user a traceback
        if os.environ.get("DGVIB_DEBUG"):
            raise
        message = f"internal error ({type(exc).__name__}: {exc}); please report it with this file"
        return Outcome(name, error=InputError(message, file=name, code="E900"), sha256=sha)


def check_file(path: str, options: Options = Options()) -> Outcome:
    """Evaluate one named file (the Python-API form of ``dgvib check FILE``)."""
    from dgvib.io.discover import Target

    return evaluate(Target(path), options)


def _evaluate_star(args: tuple[Target, Options]) -> Outcome:
    return evaluate(*args)


def evaluate_all(targets: Sequence[Target], options: Options, jobs: int) -> Iterator[Outcome]:
    """Outcomes in the order of ``targets``, computed on ``jobs`` processes."""
    # Small runs are not worth a pool; large ones fork after the heavy imports
    # so every worker starts warm.
    if jobs <= 1 or len(targets) < 4 * jobs:
        for t in targets:
            yield evaluate(t, options)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    import dgvib.analysis.check  # noqa: F401  (warm the parent before forking)
    import dgvib.io.loader  # noqa: F401

    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else None
    context = multiprocessing.get_context(method)
    chunk = max(1, min(32, len(targets) // (8 * jobs)))
    with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
        yield from pool.map(_evaluate_star, [(t, options) for t in targets], chunksize=chunk)


def _in_ci() -> bool:
    return os.environ.get("CI", "").lower() not in ("", "0", "false", "no")


def _use_color() -> bool:
    return sys.stdout.isatty() and "NO_COLOR" not in os.environ and os.environ.get("TERM") != "dumb"


def _codes(values: list[str] | None) -> tuple[str, ...] | None:
    if values is None:
        return None
    out: list[str] = []
    for v in values:
        out.extend(p.strip().upper() for p in v.split(",") if p.strip())
    return tuple(out)


def _targets(paths: list[str], exclude: list[str], options: Options) -> list[Target]:
    from dgvib.io.discover import targets

    patterns = list(exclude)
    if not options.isolated:
        # Settings' exclude globs apply to directory searches from here.
        start = settings_for(os.path.join(os.getcwd(), "x.toml"), options)
        patterns.extend(start.exclude)
    return targets(paths, patterns)


PathsArg = Annotated[
    list[str],
    typer.Argument(
        metavar="PATH",
        help="Machine files (TOML), directories (searched for *.toml) or - for stdin.",
        show_default=False,
    ),
]
FormatOpt = Annotated[
    Optional[Format],
    typer.Option(
        "--format",
        "-f",
        help="Output format [default: text; github when GITHUB_ACTIONS=true].",
        show_default=False,
    ),
]
OutputOpt = Annotated[
    Optional[Path],
    typer.Option(
        "--output", "-o", metavar="FILE", help="Write the report to this file (atomically) instead of stdout."
    ),
]
ForceOpt = Annotated[bool, typer.Option("--force", help="Allow --output to replace an existing file.")]


@app.command(
    epilog=(
        f"{EXIT_CODES_HELP}\n\n"
        "Examples:\n\n"
        "  dgvib check configs/genset-9l-720.toml\n\n"
        "  dgvib check configs/ --format junit --output dgvib.xml\n\n"
        "  dgvib check . --select S1,I --ignore S103\n\n"
        "  cat ship.toml | dgvib check - --stdin-filename ship.toml"
    )
)
def check(
    paths: PathsArg,
    format: FormatOpt = None,
    output: OutputOpt = None,
    force: ForceOpt = False,
    select: Annotated[
        Optional[list[str]], typer.Option(metavar="CODES", help="Only these check codes or prefixes (e.g. S1,I101).")
    ] = None,
    ignore: Annotated[
        Optional[list[str]], typer.Option(metavar="CODES", help="Skip these check codes or prefixes.")
    ] = None,
    exclude: Annotated[
        list[str], typer.Option(metavar="GLOB", help="Glob excluded from directory searches (repeatable).")
    ] = [],  # noqa: B006
    jobs: Annotated[
        Optional[int], typer.Option("--jobs", "-j", min=1, metavar="N", help="Processes [default: number of cores].")
    ] = None,
    exit_zero: Annotated[
        bool, typer.Option("--exit-zero", help="Exit 0 even when checks fail or files are bad.")
    ] = False,
    quiet: Annotated[
        bool, typer.Option("--quiet", "-q", help="Text: one line per finding and a summary [default in CI].")
    ] = False,
    verbose: Annotated[bool, typer.Option("--verbose", "-v", help="Text: the full report even in CI.")] = False,
    config: Annotated[
        Optional[Path],
        typer.Option(
            metavar="FILE", help="Settings file to use for every machine file (dgvib.toml or pyproject.toml)."
        ),
    ] = None,
    isolated: Annotated[bool, typer.Option("--isolated", help="Ignore all settings files.")] = False,
    stdin_filename: Annotated[
        str, typer.Option(metavar="NAME", help="Name for the file read from stdin (-), for messages and settings.")
    ] = "<stdin>",
    show_settings: Annotated[
        bool, typer.Option("--show-settings", help="Print the settings that apply to each file, and exit.")
    ] = False,
) -> None:
    """Check natural frequencies, isolation and forced response of machine files.

    Every file gets its own result: the paper's partial frequencies (mounted
    bending p, rigid body p_T1, p_T2), the coupled 3-DOF frequencies, the full FE
    beam on the mounts for reference, the response to the rotor unbalance
    (0-peak), and each check with its code, margin and status. One broken file
    never stops the others.
    """
    from dgvib.report.outcome import exit_status

    stdin = sys.stdin.buffer.read() if "-" in paths else None
    options = Options(
        config=os.fspath(config) if config else None,
        isolated=isolated,
        select=_codes(select),
        ignore=_codes(ignore),
        stdin=stdin,
        stdin_filename=stdin_filename,
    )
    from dgvib.errors import InputError

    try:
        targets = _targets(paths, exclude, options)
    except InputError as exc:  # a broken settings file
        typer.echo(f"dgvib: {exc}", err=True)
        raise typer.Exit(2) from None
    if show_settings:
        _show_settings(targets, options)
        raise typer.Exit(0)
    fmt = format or (Format.github if os.environ.get("GITHUB_ACTIONS") == "true" else Format.text)
    jobs = jobs or os.cpu_count() or 1
    outcomes: list[Outcome] = []
    stream = evaluate_all(targets, options, jobs)
    if fmt is Format.json_lines and output is None:
        from dgvib.report import jsonlines

        for o in stream:
            outcomes.append(o)
            sys.stdout.write(jsonlines.line(o))
            sys.stdout.flush()
    else:
        outcomes.extend(stream)
        _report(outcomes, fmt, output, force, quiet=(quiet or _in_ci()) and not verbose)
    status = exit_status(outcomes)
    raise typer.Exit(0 if exit_zero else status)


def _report(outcomes: list[Outcome], fmt: Format, output: Path | None, force: bool, *, quiet: bool) -> None:
    if fmt is not Format.github:
        for o in outcomes:
            if o.error is not None:
                typer.echo(f"dgvib: {o.error} [{o.error.code}]", err=True)  # one line each, for the log
    if fmt is Format.text:
        from dgvib.report import text as text_report

        if output is None:
            text_report.render(outcomes, sys.stdout, color=_use_color(), concise=quiet)
            return
        import io

        buffer = io.StringIO()
        text_report.render(outcomes, buffer, color=False, concise=quiet)
        _emit(buffer.getvalue(), output, force)
        return
    from importlib import import_module

    module = {
        Format.json: "json",
        Format.json_lines: "jsonlines",
        Format.junit: "junit",
        Format.github: "github",
        Format.sarif: "sarif",
        Format.markdown: "markdown",
    }[fmt]
    renderer = import_module(f"dgvib.report.{module}")
    if fmt is Format.json_lines:
        text = "".join(renderer.line(o) for o in outcomes)
    else:
        text = renderer.render(outcomes)
    _emit(text, output, force)


def _show_settings(targets: Sequence[Target], options: Options) -> None:
    from dgvib.errors import InputError
    from dgvib.io import settings
    from dgvib.io.loader import load

    for i, t in enumerate(targets):
        if i:
            typer.echo("")
        name = options.stdin_filename if t.path == "-" else t.path
        try:
            machine = None if t.error or t.path == "-" else load(t.path)
        except InputError:
            machine = None
        try:
            lines = settings.describe(name, settings_for(name, options), machine)
        except InputError as exc:
            typer.echo(f"dgvib: {exc}", err=True)
            raise typer.Exit(2) from None
        typer.echo("\n".join(lines))


def _emit(text: str, output: Path | None, force: bool) -> None:
    if output is None:
        sys.stdout.write(text)
        return
    from dgvib.errors import InputError
    from dgvib.io.atomic import write_atomic

    try:
        write_atomic(output, text, force=force)
    except InputError as exc:
        typer.echo(f"dgvib: {exc}", err=True)
        raise typer.Exit(2) from None


@app.command(epilog="Exit status: 0 every file is valid, 2 a file is not.\n\nExample:\n\n  dgvib validate configs/")
def validate(
    paths: PathsArg,
    format: Annotated[ValidateFormat, typer.Option("--format", "-f", help="Output format.")] = ValidateFormat.text,
    exclude: Annotated[
        list[str], typer.Option(metavar="GLOB", help="Glob excluded from directory searches (repeatable).")
    ] = [],  # noqa: B006
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="Print only invalid files.")] = False,
    stdin_filename: Annotated[
        str, typer.Option(metavar="NAME", help="Name for the file read from stdin (-).")
    ] = "<stdin>",
) -> None:
    """Validate machine files against format 1, without analysing them (fast)."""
    import json

    stdin = sys.stdin.buffer.read() if "-" in paths else None
    options = Options(stdin=stdin, stdin_filename=stdin_filename, analyse=False, isolated=True)
    from dgvib.errors import InputError

    try:
        outcomes = [evaluate(t, options) for t in _targets(paths, exclude, options)]
    except InputError as exc:
        typer.echo(f"dgvib: {exc}", err=True)
        raise typer.Exit(2) from None
    bad = [o for o in outcomes if o.error is not None]
    if format is ValidateFormat.json:
        doc = {
            "dgvib": __version__,
            "results": [
                {
                    "file": o.file,
                    "status": "error" if o.error else "valid",
                    "error": o.error.to_dict() if o.error else None,
                }
                for o in outcomes
            ],
            "summary": {"files": len(outcomes), "valid": len(outcomes) - len(bad), "errors": len(bad)},
        }
        sys.stdout.write(json.dumps(doc, indent=2, ensure_ascii=False) + "\n")
    elif format is ValidateFormat.github:
        from dgvib.report import github

        sys.stdout.write(github.render(outcomes))
    else:
        for o in outcomes:
            if o.error is not None:
                typer.echo(f"{o.error}", err=False)
            elif not quiet:
                typer.echo(f"{o.file}: valid")
        if len(outcomes) > 1 or bad:
            typer.echo(f"{len(outcomes)} files: {len(outcomes) - len(bad)} valid, {len(bad)} invalid")
    raise typer.Exit(2 if bad else 0)


@app.command(
    epilog="Example:\n\n  dgvib schema --output dgvib.schema.json\n\nThen put `#:schema ./dgvib.schema.json` on the first line of a machine file."
)
def schema(output: OutputOpt = None, force: ForceOpt = False) -> None:
    """Print the JSON Schema of the machine description (for editors and check-jsonschema)."""
    from dgvib.io.schema import schema_text

    _emit(schema_text(), output, force)


@app.command(epilog="Example:\n\n  dgvib init ship.toml --name 'MV Example DG1'")
def init(
    path: Annotated[Path, typer.Argument(help="File to write.")] = Path("machine.toml"),
    name: Annotated[str, typer.Option(help="Name of the generating set.")] = "My generating set",
    schema_ref: Annotated[
        Optional[str], typer.Option("--schema", help="Add a '#:schema REF' line for editors.")
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing file.")] = False,
) -> None:
    """Write a commented, valid template machine description."""
    from dgvib.io.template import template

    _emit(template(name, schema=schema_ref), path, force)
    typer.echo(f"wrote {path}; check it with: dgvib check {path}", err=True)


def _register_commands() -> None:
    from dgvib.cli import calibrate as cli_calibrate
    from dgvib.cli import decompose as cli_decompose
    from dgvib.cli import pictures as cli_plot
    from dgvib.cli import sweep as cli_sweep

    app.command("sweep", epilog=cli_sweep.EPILOG)(cli_sweep.sweep_command)
    app.command("plot", epilog=cli_plot.PLOT_EPILOG)(cli_plot.plot_command)
    app.command("report", epilog=cli_plot.REPORT_EPILOG)(cli_plot.report_command)
    app.command("decompose", epilog=cli_decompose.EPILOG)(cli_decompose.decompose_command)
    app.command("calibrate", epilog=cli_calibrate.EPILOG)(cli_calibrate.calibrate_command)


_register_commands()


class SelectFormat(str, Enum):
    """Output formats of ``dgvib select``."""

    text = "text"
    json = "json"
    csv = "csv"


class ObjectiveChoice(str, Enum):
    """What ``dgvib select`` optimises among feasible designs."""

    force = "force"
    margin = "margin"
    cost = "cost"


@app.command(
    epilog=(
        "Exit status: 0 a feasible design was found, 1 none is feasible, 2 bad input, 130 interrupted "
        "(the best designs found so far are printed).\n\n"
        "Examples:\n\n"
        "  dgvib select ship.toml --catalogue configs/catalogues/illustrative-conical.toml\n\n"
        "  dgvib select ship.toml -c makerA.toml -c makerB.toml --objective margin --top 5 --write best.toml"
    )
)
def select(
    machine_file: Annotated[
        Path, typer.Argument(metavar="MACHINE", help='Machine file; [[mounts]] may carry group = "...".')
    ],
    catalogue: Annotated[
        list[Path], typer.Option("--catalogue", "-c", metavar="FILE", help="Mount catalogue (repeatable).")
    ],
    top: Annotated[int, typer.Option(min=1, max=1000, metavar="N", help="How many designs to report.")] = 10,
    objective: Annotated[
        ObjectiveChoice, typer.Option(help="Minimise hull force, maximise margin, or minimise cost.")
    ] = ObjectiveChoice.force,
    format: Annotated[SelectFormat, typer.Option("--format", "-f", help="Output format.")] = SelectFormat.text,
    write: Annotated[
        Optional[Path], typer.Option(metavar="FILE", help="Write the machine file with the best design filled in.")
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Allow --write to replace an existing file.")] = False,
    jobs: Annotated[
        Optional[int], typer.Option("--jobs", "-j", min=1, metavar="N", help="Processes [default: number of cores].")
    ] = None,
    max_candidates: Annotated[int, typer.Option(metavar="N", help="Refuse design spaces larger than this.")] = 10**9,
) -> None:
    """Choose mount types (and positions) from catalogues: every candidate design is checked.

    The candidates are all combinations, over the mount groups, of the allowed
    catalogue types and position options. Each gets the 3-DOF frequencies and
    margins of `dgvib check`, the static loads and deflections on the static
    stiffnesses, and the force into the hull at rotor speed; the feasible ones
    (every check passes) are ranked by the objective.
    """
    import time

    from dgvib.analysis import selection
    from dgvib.errors import InputError
    from dgvib.io.catalogue import load_catalogue, merge
    from dgvib.io.loader import parse, read_bytes, validate
    from dgvib.report import selection_tables as report

    try:
        if write is not None and os.path.exists(write) and not force:
            raise InputError("exists; not overwritten (use --force to replace it)", file=os.fspath(write), code="E001")
        raw = read_bytes(machine_file)
        document, text = parse(raw, os.fspath(machine_file))
        machine = validate(document, text, os.fspath(machine_file))
        from dgvib.io.machine import Source

        machine._source = Source(os.fspath(machine_file), hashlib.sha256(raw).hexdigest(), text)
        types = merge([load_catalogue(c) for c in catalogue])
        space = selection.design_space(machine, types)
        if space.size > max_candidates:
            raise InputError(
                f"the design space has {space.size:,} candidates (more than --max-candidates {max_candidates:,}); "
                "group the mounts, restrict [[select.group]] types, or raise --max-candidates",
                file=os.fspath(machine_file),
                key="mounts",
                code="E003",
            )
    except InputError as exc:
        exc.file = exc.file or os.fspath(machine_file)
        typer.echo(f"dgvib: {exc} [{exc.code}]", err=True)
        raise typer.Exit(2) from None

    obj: Objective = objective.value  # type: ignore[assignment]
    started = time.perf_counter()
    found = _run_search(space, obj, top, jobs or os.cpu_count() or 1)
    searched = time.perf_counter() - started
    indices = found.best if found.feasible else found.closest
    try:
        analysed = [selection.analyse_design(space, document, int(i)) for i in indices]
        if found.feasible:
            designs = sorted(analysed, key=lambda d: selection.design_key(d, obj))
        else:  # closest first: the smallest shortfall of any margin
            designs = sorted(analysed, key=lambda d: (-min(d.margin, d.static_margin), d.index))
        front = [selection.analyse_design(space, document, int(i)) for i in found.front[:50]]
    except InputError as exc:
        typer.echo(f"dgvib: {exc} [{exc.code}]", err=True)
        raise typer.Exit(2) from None
    front.sort(key=lambda d: d.hull_force)
    rep = report.Report(
        machine=machine.machine.name,
        catalogues=tuple(os.fspath(c) for c in catalogue),
        groups=tuple((g.name, len(g.types), len(g.x_options)) for g in space.groups),
        objective=obj,
        evaluated=found.evaluated,
        space=space.size,
        feasible=found.feasible,
        designs=tuple(designs),
        pareto=tuple(front),
        interrupted=found.interrupted,
        search_seconds=searched,
    )
    if format is SelectFormat.json:
        sys.stdout.write(report.render_json(rep))
    elif format is SelectFormat.csv:
        sys.stdout.write(report.render_csv(rep))
    else:
        report.render_text(rep, sys.stdout, color=_use_color())
    if write is not None and found.feasible and designs:
        import tomli_w

        _emit(tomli_w.dumps(designs[0].document), write, force)
        typer.echo(f"wrote {write}: {', '.join(f'{k}: {v}' for k, v in designs[0].assignment.items())}", err=True)
    elif write is not None:
        typer.echo(f"dgvib: no feasible design; {write} not written", err=True)
    if found.interrupted:
        raise typer.Exit(130)
    raise typer.Exit(0 if found.feasible else 1)


def _run_search(space: Space, objective: Objective, top: int, jobs: int) -> Scan:
    """The search, with a progress bar on a terminal (stderr) and silence elsewhere."""
    from dgvib.analysis import selection

    show = sys.stderr.isatty() and not _in_ci()
    if not show:
        return selection.search(space, objective, top, jobs)
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        ProgressColumn,
        Task,
        TextColumn,
        TimeRemainingColumn,
    )
    from rich.text import Text

    class Rate(ProgressColumn):
        def render(self, task: Task) -> Text:
            return Text(f"{task.speed:,.0f}/s" if task.speed else "–/s")

    columns = (
        TextColumn("candidates"),
        BarColumn(),
        MofNCompleteColumn(),
        Rate(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
    )
    from rich.console import Console

    with Progress(*columns, transient=True, console=Console(stderr=True)) as bar:
        task = bar.add_task("select", total=space.size)
        return selection.search(space, objective, top, jobs, lambda n: bar.advance(task, n))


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
