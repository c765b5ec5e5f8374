"""``dgvib select``: choose mount types (and positions) from catalogues.

The machine file is read through :mod:`dgvib.workflow`, so the project's
criteria apply to every candidate exactly as ``dgvib check`` applies them.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Optional

import typer

from dgvib.cli.common import TableFormat, app, emit, fail, in_ci, say, to_stdout, use_color
from dgvib.workflow import read_machine

#: Largest design space searched unless --max-candidates raises it.
MAX_CANDIDATES = 10**9

if TYPE_CHECKING:
    import numpy as np

    from dgvib.analysis.selection import Design, Objective, Scan, Space
    from dgvib.report.selection_tables import Report
    from dgvib.workflow import Loaded


class ObjectiveChoice(str, Enum):
    """What ``dgvib select`` optimises among feasible designs."""

    force = "force"
    margin = "margin"
    cost = "cost"


SELECT_EPILOG = (
    "Exit status: 0 a feasible design was found (one that `dgvib check` passes), 1 none is feasible, "
    "2 bad input, 130 interrupted "
    "(the best designs found so far are printed), 143/129 terminated by SIGTERM/SIGHUP (nothing printed).\n\n"
    "Examples:\n\n"
    "  dgvib select ship.toml --catalogue configs/catalogues/illustrative-conical.toml\n\n"
    "  dgvib select ship.toml -c makerA.toml -c makerB.toml --objective margin --top 5 --write best.toml"
)


@dataclass(frozen=True)
class Problem:
    """A machine file read for selection and its design space."""

    loaded: Loaded
    space: Space


@dataclass(frozen=True)
class Found:
    """The search's outcome and the re-analysed designs it points at."""

    scan: Scan
    seconds: float
    designs: tuple[Design, ...]  # best first; the closest candidates when none is feasible
    front: tuple[Design, ...]  # the Pareto front, by sum of mount forces


@app.command(epilog=SELECT_EPILOG)
def select(
    machine_file: Annotated[
        Path, typer.Argument(metavar="MACHINE", help='Machine file; [[mounts]] may carry group = "...".')
    ],
    catalogue: Annotated[
        list[Path], typer.Option("--catalogue", "-c", metavar="FILE", help="Mount catalogue (repeatable).")
    ],
    top: Annotated[int, typer.Option(min=1, max=1000, metavar="N", help="How many designs to report.")] = 10,
    objective: Annotated[
        ObjectiveChoice,
        typer.Option(help="Minimise the sum of mount forces Σ|F|, maximise the margin, or minimise cost."),
    ] = ObjectiveChoice.force,
    format: Annotated[TableFormat, typer.Option("--format", "-f", help="Output format.")] = TableFormat.text,
    write: Annotated[
        Optional[Path], typer.Option(metavar="FILE", help="Write the machine file with the best design filled in.")
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Allow --write to replace an existing file.")] = False,
    jobs: Annotated[
        Optional[int], typer.Option("--jobs", "-j", min=1, metavar="N", help="Processes [default: number of cores].")
    ] = None,
    max_candidates: Annotated[
        int, typer.Option(metavar="N", help="Refuse design spaces larger than this.")
    ] = MAX_CANDIDATES,
) -> None:
    """Choose mount types (and positions) from catalogues: every candidate design is checked.

    The candidates are all combinations, over the mount groups, of the allowed
    catalogue types and position options. Each gets the paper's 3-DOF
    frequencies and margins, the static loads and deflections on the static
    stiffnesses, and the sum of mount forces Σ|F| at rotor speed; a machine
    analysed in space (every mount gives y) also the six rigid-body modes and
    the statics in space, so every type its groups may get needs
    stiffness_lateral and stiffness_longitudinal. The feasible ones are ranked
    by the objective, and the best are re-analysed exactly as `dgvib check`
    analyses the written file (with the file's bending modes).
    """
    problem = _prepare(machine_file, catalogue, write, force, max_candidates)
    obj: Objective = objective.value  # type: ignore[assignment]
    found = _search(problem, obj, top, jobs or os.cpu_count() or 1)
    # --write -: the machine file is the output, so the report goes to stderr.
    _render(
        _summary(problem, catalogue, obj, found),
        format,
        sys.stderr if write is not None and to_stdout(write) else sys.stdout,
    )
    _write_best(problem, found, write, force)
    if found.scan.interrupted:
        raise typer.Exit(130)
    confirmed = any(d.feasible for d in found.designs)
    raise typer.Exit(0 if found.scan.feasible and confirmed else 1)


def _prepare(machine_file: Path, catalogue: list[Path], write: Path | None, force: bool, limit: int) -> Problem:
    """Read the machine (with its project settings) and the catalogues; exit 2 for bad input."""
    from dgvib.analysis import selection
    from dgvib.errors import InputError
    from dgvib.io.catalogue import load_catalogue, merge

    name = os.fspath(machine_file)
    try:
        if write is not None and os.path.exists(write) and not force:
            raise InputError("exists; not overwritten (use --force to replace it)", file=os.fspath(write), code="E001")
        loaded = read_machine(name)
        types = merge([load_catalogue(c) for c in catalogue])
        space = selection.design_space(loaded.machine, types)
        if space.size > limit:
            raise InputError(
                f"the design space has {space.size:,} candidates (more than --max-candidates {limit:,}); "
                "group the mounts, restrict [[select.group]] types, or raise --max-candidates",
                file=name,
                key="mounts",
                code="E003",
            )
    except InputError as exc:
        exc.file = exc.file or name
        fail(exc)
    return Problem(loaded, space)


def _search(problem: Problem, objective: Objective, top: int, jobs: int) -> Found:
    """Search the space, then analyse the designs to report exactly as ``dgvib check`` would."""
    import time

    from dgvib.analysis import selection

    started = time.perf_counter()
    scan = _run_search(problem.space, objective, top, jobs)
    seconds = time.perf_counter() - started
    analysed = _analysed(problem, _indices(scan))
    front = _analysed(problem, scan.front[:50])
    if scan.feasible:  # designs that `dgvib check` passes first
        analysed.sort(key=lambda d: (not d.feasible, *selection.design_key(d, objective)))
    else:  # closest first: the smallest shortfall of any margin
        analysed.sort(key=lambda d: (-min(d.margin, d.static_margin), d.index))
    front.sort(key=lambda d: d.mount_force_sum)
    return Found(scan, seconds, tuple(analysed), tuple(front))


def _analysed(problem: Problem, indices: Any) -> list[Design]:
    """Each candidate re-analysed as `dgvib check` would; an ill-posed one is named on stderr and left out."""
    from dgvib.analysis import selection
    from dgvib.errors import InputError

    document = problem.loaded.document
    out = []
    for i in indices:
        try:
            out.append(selection.analyse_design(problem.space, document, int(i)))
        except InputError as exc:  # ModelError too: e.g. every mount at one x for this choice of positions
            options = problem.space.options(int(i))
            types, where = selection.assignment(problem.space, options), selection.positions(problem.space, options)
            say(f"dgvib: candidate {types} at {where} left out: {exc.message} [{exc.code}]")
    return out


def _indices(scan: Scan) -> np.ndarray:
    """The candidates to report: the best feasible, else the closest infeasible."""
    return scan.best if scan.feasible else scan.closest


def _summary(problem: Problem, catalogue: list[Path], objective: Objective, found: Found) -> Report:
    """What the search found, ready to render."""
    from dgvib.report.selection_tables import Report

    space = problem.space
    return Report(
        machine=problem.loaded.machine.machine.name,
        catalogues=tuple(os.fspath(c) for c in catalogue),
        groups=tuple((g.name, len(g.types), len(g.x_options)) for g in space.groups),
        objective=objective,
        evaluated=found.scan.evaluated,
        space=space.size,
        feasible=found.scan.feasible,
        designs=found.designs,
        pareto=found.front,
        interrupted=found.scan.interrupted,
        search_seconds=found.seconds,
        over_tolerance=space.spread is not None,
    )


def _render(rep: Report, format: TableFormat, stream: Any) -> None:
    from dgvib.report import selection_tables as report

    if format is TableFormat.json:
        stream.write(report.render_json(rep))
    elif format is TableFormat.csv:
        stream.write(report.render_csv(rep))
    else:
        report.render_text(rep, stream, color=use_color(stream))


def _write_best(problem: Problem, found: Found, write: Path | None, force: bool) -> None:
    """``--write``: the machine file as written, with the best design's mounts filled in."""
    if write is None:
        return
    if not (found.scan.feasible and found.designs and found.designs[0].feasible):
        say(f"dgvib: no feasible design; {write} not written")
        return
    from dgvib.analysis.selection import filled_values
    from dgvib.io.writeback import rewritten

    best = found.designs[0]
    # Into the file's own text: comments and layout stay, the project's criteria stay in its settings.
    source = problem.loaded.machine.source
    text = source.text if source is not None else ""
    emit(rewritten(text, filled_values(problem.space, best.options)), write, force)
    if not to_stdout(write):
        say(f"wrote {write}: {', '.join(f'{k}: {v}' for k, v in best.assignment.items())}")


def _run_search(space: Space, objective: Objective, top: int, jobs: int) -> Scan:
    """The search, with a progress bar on a terminal (stderr) and silence elsewhere."""
    from dgvib.analysis import selection

    if not (sys.stderr.isatty() and not in_ci()):
        return selection.search(space, objective, top, jobs)
    from rich.console import Console
    from rich.progress import Progress

    with Progress(*_progress_columns(), transient=True, console=Console(stderr=True)) as bar:
        task = bar.add_task("select", total=space.size)
        return selection.search(space, objective, top, jobs, lambda n: bar.advance(task, n))


def _progress_columns() -> tuple[Any, ...]:
    """Candidates, a bar, done/total, the rate and the time remaining."""
    from rich.progress import BarColumn, MofNCompleteColumn, ProgressColumn, Task, TextColumn, TimeRemainingColumn
    from rich.text import Text

    class Rate(ProgressColumn):
        def render(self, task: Task) -> Text:
            return Text(f"{task.speed:,.0f}/s" if task.speed else "–/s")

    return (
        TextColumn("candidates"),
        BarColumn(),
        MofNCompleteColumn(),
        Rate(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
    )
