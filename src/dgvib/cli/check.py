"""``dgvib check | validate | schema | init``: the design check and the machine-file tools.

Thin: parse options, evaluate each file with :func:`dgvib.workflow.evaluate`,
hand the outcomes to a renderer, exit with a stable status.
"""

from __future__ import annotations

import dataclasses
import os
import sys
from collections.abc import Iterable, Iterator, Sequence
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer

from dgvib import __version__
from dgvib.cli.common import EXIT_CODES_HELP, app, emit, fail, in_ci, read_stdin, say, to_stdout, use_color
from dgvib.inert import dumps, shown, unforged
from dgvib.workflow import Options, describe_settings, evaluate, evaluate_all, find_targets

if TYPE_CHECKING:
    from dgvib.analysis.outcome import Outcome
    from dgvib.io.discover import Skipped, Target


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


#: Report modules (under dgvib.report) of the formats other than text.
RENDERERS = {
    Format.json: "json",
    Format.json_lines: "jsonlines",
    Format.junit: "junit",
    Format.github: "github",
    Format.sarif: "sarif",
    Format.markdown: "markdown",
}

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
ForceExcludeOpt = Annotated[
    bool,
    typer.Option(
        "--force-exclude",
        help="Skip named files by the rules of a directory search too (catalogues, templates, settings, "
        "other TOML, --exclude, .gitignore): what pre-commit needs, as ruff's --force-exclude.",
    ),
]
ExcludeOpt = Annotated[
    list[str],
    typer.Option(
        metavar="PATTERN",
        help="gitignore pattern, relative to each directory searched, excluded from its search (repeatable).",
    ),
]

CHECK_EPILOG = (
    f"{EXIT_CODES_HELP}\n\n"
    "Examples:\n\n"
    "  dgvib check configs/genset-9l-720.toml\n\n"
    "  dgvib check configs/ --format junit --output dgvib.xml\n\n"
    "  dgvib check . --select S1,I --ignore S103\n\n"
    "  cat ship.toml | dgvib check - --stdin-filename ship.toml"
)


@app.command(epilog=CHECK_EPILOG)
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
    strict: Annotated[
        bool, typer.Option("--strict", help="Plausibility warnings (W1xx) fail the run [settings: strict = true].")
    ] = False,
    exclude: ExcludeOpt = [],  # noqa: B006
    force_exclude: ForceExcludeOpt = False,
    jobs: Annotated[
        Optional[int], typer.Option("--jobs", "-j", min=1, metavar="N", help="Processes [default: number of cores].")
    ] = None,
    exit_zero: Annotated[
        bool, typer.Option("--exit-zero", help="Exit 0 even when checks fail or files are bad.")
    ] = False,
    quiet: Annotated[
        bool, typer.Option("--quiet", "-q", help="Text: one line per finding and a summary [default in CI].")
    ] = False,
    verbose: Annotated[
        bool,
        typer.Option("--verbose", "-v", help="Text: the full report even in CI; list the files searches skipped."),
    ] = False,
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
    samples: Annotated[
        int,
        typer.Option(
            min=0,
            max=10_000,
            metavar="N",
            help="Monte Carlo draws of the mounts' stiffness tolerances, beside all soft and all stiff.",
        ),
    ] = 0,
    seed: Annotated[int, typer.Option(min=0, metavar="S", help="Seed of the --samples draws.")] = 0,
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
    from dgvib.analysis.outcome import exit_status

    options = Options(
        config=os.fspath(config) if config else None,
        isolated=isolated,
        select=_codes(select),
        ignore=_codes(ignore),
        strict=True if strict else None,
        stdin=read_stdin(paths),
        stdin_filename=stdin_filename,
        samples=samples,
        seed=seed,
    )
    skipped: list[Skipped] = []
    _refuse_empty_selection(options)
    targets = _targets(paths, exclude, options, skipped, force_exclude)
    for s in skipped if verbose else ():
        say(f"dgvib: skipped {s.path}: {s.reason}")
    if show_settings:
        _show_settings(targets, options)
        raise typer.Exit(0)
    fmt = format or (Format.github if os.environ.get("GITHUB_ACTIONS") == "true" else Format.text)
    stream = evaluate_all(targets, options, jobs or os.cpu_count() or 1)
    if samples:
        stream = _sampled(stream, samples)
    if fmt is Format.json_lines and output is None:
        outcomes = _stream_json_lines(stream)
    else:
        outcomes = _collect(stream, len(targets))
        left_out = _skipped_by_kind(skipped)
        _report(
            outcomes, fmt, output, force, quiet=(quiet or in_ci()) and not verbose, skipped=left_out, inputs=verbose
        )
    raise typer.Exit(0 if exit_zero else exit_status(outcomes))


def _sampled(stream: Iterable[Outcome], samples: int) -> Iterator[Outcome]:
    """The outcomes; on stderr, for each analysed file whose mounts give no tolerance, that --samples drew nothing."""
    for o in stream:
        if o.result is not None and o.result.tolerance is None:
            say(f"dgvib: {o.file}: --samples {samples}: no mount gives a tolerance or stiffness_factors; nothing drawn")
        yield o


def _skipped_by_kind(skipped: Sequence[Skipped]) -> dict[str, int]:
    """How many files and folders the searches left out, by kind; hidden folders (.git …) are not counted."""
    counts: dict[str, int] = {}
    for s in skipped:
        if s.kind != "hidden":
            counts[s.kind] = counts.get(s.kind, 0) + 1
    return counts


def _collect(stream: Iterable[Outcome], total: int) -> list[Outcome]:
    """Every outcome; with a progress bar on stderr when many files are checked on a terminal (never in CI)."""
    from dgvib.cli.common import show_progress

    if total < PROGRESS_FILES or not show_progress():
        return list(stream)
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    outcomes: list[Outcome] = []
    columns = ("checking", BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, transient=True, console=Console(stderr=True)) as bar:
        task = bar.add_task("files", total=total)
        for o in stream:
            outcomes.append(o)
            bar.advance(task)
    return outcomes


#: Files from which `dgvib check` shows a progress bar on a terminal (with start-up, about a second).
PROGRESS_FILES = 50


def _codes(values: list[str] | None) -> tuple[str, ...] | None:
    """``--select S1,I --select M`` -> ``("S1", "I", "M")``; None when not given."""
    if values is None:
        return None
    from dgvib.io.settings import unknown_selector

    out: list[str] = []
    for v in values:
        parts = v.split(",")
        if not all(p.strip() for p in parts):
            fail(f"an empty check code selects nothing: {v!r}")
        out.extend(p.strip().upper() for p in parts if p.strip())
    problem = unknown_selector(out)
    if problem is not None:
        fail(problem)
    return tuple(out)


def _refuse_empty_selection(options: Options) -> None:
    """Exit 2 when --select and --ignore together leave no check or warning (a gate turned off)."""
    from dgvib.io.settings import empty_selection

    if options.select is not None or options.ignore is not None:
        problem = empty_selection(options.select or (), options.ignore or ())
        if problem is not None:
            fail(problem)


def _targets(
    paths: list[str],
    exclude: list[str],
    options: Options,
    skipped: list[Skipped] | None = None,
    force_exclude: bool = False,
) -> list[Target]:
    """The files to evaluate (``skipped``: what directory searches left out); exit 2 for an input error met while finding them."""
    from dgvib.errors import InputError

    try:
        return find_targets(paths, exclude, options, skipped, force_exclude)
    except InputError as exc:
        fail(exc)


def _stream_json_lines(stream: Iterable[Outcome]) -> list[Outcome]:
    """Write each outcome's line as soon as it is known, so a pipeline sees progress."""
    from dgvib.report import jsonlines

    outcomes: list[Outcome] = []
    for o in stream:
        outcomes.append(o)
        sys.stdout.write(jsonlines.line(o))
        sys.stdout.flush()
        if o.error is not None:  # one line on stderr for the log, as every other format gives
            typer.echo(o.error.report(), err=True)
    return outcomes


def _report(
    outcomes: list[Outcome],
    fmt: Format,
    output: Path | None,
    force: bool,
    *,
    quiet: bool,
    skipped: dict[str, int] | None = None,
    inputs: bool = False,
) -> None:
    # Each problem on stderr, one line each, for the log (a text report written to a file
    # carries them too: the file must stand on its own).
    if fmt is not Format.github:
        for o in outcomes:
            if o.error is not None:
                typer.echo(o.error.report(), err=True)
    if fmt is Format.text:
        _text_report(outcomes, output, force, quiet=quiet, skipped=skipped, inputs=inputs)
        return
    from importlib import import_module

    renderer = import_module(f"dgvib.report.{RENDERERS[fmt]}")
    if fmt is Format.json_lines:
        text = "".join(renderer.line(o) for o in outcomes)
    else:
        text = renderer.render(outcomes, skipped=skipped)
    emit(text, output, force)


def _text_report(
    outcomes: list[Outcome],
    output: Path | None,
    force: bool,
    *,
    quiet: bool,
    skipped: dict[str, int] | None = None,
    inputs: bool = False,
) -> None:
    import io

    from dgvib.report import text as text_report

    if to_stdout(output):
        # The problems of a bad file are on stderr already: not twice on a terminal.
        text_report.render(outcomes, sys.stdout, color=use_color(), concise=quiet, skipped=skipped, inputs=inputs)
        return
    buffer = io.StringIO()
    text_report.render(outcomes, buffer, color=False, concise=quiet, problems=True, skipped=skipped, inputs=inputs)
    emit(buffer.getvalue(), output, force)


def _show_settings(targets: Sequence[Target], options: Options) -> None:
    from dgvib.errors import InputError

    for i, t in enumerate(targets):
        if i:
            typer.echo("")
        try:
            lines = describe_settings(t, options)
        except InputError as exc:
            fail(exc)
        typer.echo(unforged("\n".join(shown(line) for line in lines)))


@app.command(epilog="Exit status: 0 every file is valid, 2 a file is not.\n\nExample:\n\n  dgvib validate configs/")
def validate(
    paths: PathsArg,
    format: Annotated[ValidateFormat, typer.Option("--format", "-f", help="Output format.")] = ValidateFormat.text,
    exclude: ExcludeOpt = [],  # noqa: B006
    force_exclude: ForceExcludeOpt = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="Print only invalid files.")] = False,
    stdin_filename: Annotated[
        str, typer.Option(metavar="NAME", help="Name for the file read from stdin (-).")
    ] = "<stdin>",
) -> None:
    """Validate machine files against format 1, without analysing them (fast)."""
    options = Options(stdin=read_stdin(paths), stdin_filename=stdin_filename, analyse=False, isolated=True)
    # Settings are not applied to a validation, but their exclude patterns choose the files, as for check.
    found = _targets(paths, exclude, dataclasses.replace(options, isolated=False), None, force_exclude)
    outcomes = [evaluate(t, options) for t in found]
    if format is ValidateFormat.json:
        sys.stdout.write(_validation_json(outcomes))
    elif format is ValidateFormat.github:
        from dgvib.report import github

        sys.stdout.write(github.render(outcomes))
    else:
        _validation_text(outcomes, quiet=quiet)
    raise typer.Exit(2 if any(o.error is not None for o in outcomes) else 0)


def _validation_json(outcomes: list[Outcome]) -> str:
    bad = sum(o.error is not None for o in outcomes)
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
        "summary": {"files": len(outcomes), "valid": len(outcomes) - bad, "errors": bad},
    }
    return dumps(doc, indent=2, ensure_ascii=False) + "\n"


def _validation_text(outcomes: list[Outcome], *, quiet: bool) -> None:
    bad = sum(o.error is not None for o in outcomes)
    for o in outcomes:
        if o.error is not None:
            typer.echo("\n".join(str(p) for p in o.error.problems), err=False)  # each inert (InputError.__str__)
        elif not quiet:
            typer.echo(unforged(f"{shown(o.file)}: valid"))
    if len(outcomes) > 1 or bad:
        typer.echo(f"{len(outcomes)} files: {len(outcomes) - bad} valid, {bad} invalid")


class FileKind(str, Enum):
    """What ``dgvib schema`` describes."""

    machine = "machine"
    catalogue = "catalogue"
    settings = "settings"


@app.command(
    epilog="Example:\n\n  dgvib schema --output dgvib.schema.json\n  dgvib schema --kind catalogue -o catalogue.schema.json\n\nThen put `#:schema ./dgvib.schema.json` on the first line of a machine file."
)
def schema(
    output: OutputOpt = None,
    force: ForceOpt = False,
    kind: Annotated[
        FileKind, typer.Option("--kind", "-k", help="Which file: machine description, mount catalogue or settings.")
    ] = FileKind.machine,
) -> None:
    """Print the JSON Schema of a machine description, a mount catalogue or a settings file (for editors and check-jsonschema)."""
    from dgvib.io.schema import schema_text

    emit(schema_text(kind.value), output, force)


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

    try:
        text = template(name, schema=schema_ref)
    except ValueError as exc:  # a name or --schema the format refuses: bad usage, not a bug
        fail(exc)
    emit(text, path, force)
    say(f"wrote {path}; check it with: dgvib check {path}")
