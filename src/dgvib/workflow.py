"""From a machine file to the model and the check outcome, as every dgvib command sees it.

The one place that reads machine files for the commands and the Python API:
it finds the project settings that apply (``dgvib.toml`` or ``[tool.dgvib]``,
see :mod:`dgvib.io.settings`), fills their criteria in where the file is
silent, and evaluates files one by one or on a process pool. Heavy modules
are imported inside the functions so that ``dgvib --help`` stays instant.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import os
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from dgvib.analysis.outcome import Outcome
    from dgvib.analysis.result import Result
    from dgvib.io.discover import Skipped, Target
    from dgvib.io.machine import Machine
    from dgvib.io.settings import Settings


@dataclass(frozen=True)
class Options:
    """Per-run choices that every file's evaluation needs (picklable for --jobs)."""

    config: str | None = None
    isolated: bool = False
    select: tuple[str, ...] | None = None
    ignore: tuple[str, ...] | None = None
    #: Plausibility warnings fail the run (--strict); None: the project's ``strict``.
    strict: bool | None = None
    stdin: bytes | None = None
    stdin_filename: str = "<stdin>"
    today: dt.date | None = None
    analyse: bool = True
    #: Monte Carlo draws of the mounts' stiffness tolerances (beside all soft and all stiff), and their seed.
    samples: int = 0
    seed: int = 0


@dataclass(frozen=True)
class Loaded:
    """A machine file read as ``dgvib check`` reads it.

    ``machine`` has the project's criteria filled in and its source attached;
    ``document`` is the TOML document as the file has it (for commands that
    write a changed copy); ``settings`` are the project settings applied.
    """

    machine: Machine
    document: dict[str, Any]
    settings: Settings


def settings_for(path: str, options: Options = Options()) -> Settings:
    """The project settings that apply to ``path`` under ``options``."""
    from dgvib.io import settings

    if options.isolated:
        return settings.DEFAULTS
    if options.config is not None:
        return settings.read_settings(options.config)
    return settings.discover(path)


def read(raw: bytes, file: str, options: Options = Options()) -> Loaded:
    """Parse and validate a machine file's bytes and apply the settings that apply to ``file``.

    Raises InputError: first for the file itself, then for a broken settings file.
    """
    from dgvib.io.loader import parse, validate_source
    from dgvib.io.settings import apply_criteria

    document, text = parse(raw, file)
    own = validate_source(document, file=file, raw=raw, text=text)
    project = settings_for(file, options)
    return Loaded(apply_criteria(own, project), document, project)


def read_machine(path: str | os.PathLike[str], options: Options = Options()) -> Loaded:
    """:func:`read` of a named file, or of stdin for ``-`` (InputError if it cannot be read)."""
    from dgvib.io.loader import read_bytes

    name = os.fspath(path)
    if name == "-":
        raw = options.stdin if options.stdin is not None else sys.stdin.buffer.read()
        return read(raw, options.stdin_filename, options)
    return read(read_bytes(name), name, options)


def load_machine(path: str | os.PathLike[str], options: Options = Options()) -> Machine:
    """A machine file with its project's criteria filled in, as ``dgvib check`` sees it (InputError if bad)."""
    return read_machine(path, options).machine


def analyse_machine(path: str | os.PathLike[str], options: Options = Options()) -> tuple[Machine, Result]:
    """A machine file read and analysed as ``dgvib check`` reports it: criteria and select/ignore applied.

    Waivers are judged on ``options.today`` (default: today). Raises InputError
    (ModelError for an ill-posed model).
    """
    from dgvib.analysis.check import analyse

    loaded = read_machine(path, options)
    result = analyse(loaded.machine, today=options.today, samples=options.samples, seed=options.seed)
    return loaded.machine, _selected(result, options, loaded.settings)


def find_targets(
    paths: Sequence[str],
    exclude: Sequence[str],
    options: Options,
    skipped: list[Skipped] | None = None,
    force_exclude: bool = False,
) -> list[Target]:
    """The files to evaluate for ``paths``.

    Directory searches skip what ``exclude`` (relative to each directory searched) and
    the ``exclude`` of the settings that apply to each folder (relative to that settings
    file) leave out, and selection templates when files are analysed (a template named
    on its own gets E006); ``skipped`` receives what they left out.
    """
    from dgvib.io.discover import targets

    config = None
    if options.config:
        from dgvib.errors import InputError

        try:
            config = settings_for("x.toml", options)  # read once, not per folder
        except InputError:
            pass  # reported with each machine file

    def settings_exclude(folder: str) -> tuple[str, Sequence[str]] | None:
        from dgvib.errors import InputError

        try:
            found = config or settings_for(os.path.join(folder, "x.toml"), options)
        except InputError:
            return None  # a broken settings file is each of its machine files' error, in every format
        return (found.source, found.exclude) if found.source and found.exclude else None

    return targets(
        list(paths),
        list(exclude),
        templates=not options.analyse,
        skipped=skipped,
        force_exclude=force_exclude,
        settings_exclude=None if options.isolated else settings_exclude,
    )


def display_name(target: Target, options: Options) -> str:
    """The file name of ``target`` in messages and reports (stdin: ``--stdin-filename``)."""
    from dgvib.io.discover import STDIN

    return options.stdin_filename if target.path == STDIN else target.path


def describe_settings(target: Target, options: Options) -> list[str]:
    """Lines of ``--show-settings`` for one target (InputError for a broken settings file)."""
    from dgvib.errors import InputError
    from dgvib.io import settings
    from dgvib.io.discover import STDIN
    from dgvib.io.loader import load, loads

    name = display_name(target, options)
    try:
        # The file's own criteria, before the project's are filled in, tell each value's origin.
        if target.error:
            machine = None
        elif target.path == STDIN:
            machine = loads(options.stdin or b"", file=name)
        else:
            machine = load(target.path)
    except InputError:
        machine = None
    return settings.describe(name, settings_for(name, options), machine)


def evaluate(target: Target, options: Options = Options()) -> Outcome:
    """Load, validate and (unless ``options.analyse`` is false) analyse one file.

    Never raises for bad input: the problem becomes the outcome's error.
    """
    from dgvib.analysis.outcome import Outcome
    from dgvib.errors import InputError, internal_error

    name = display_name(target, options)
    if target.error is not None:
        return Outcome(name, error=target.error)
    sha = None
    try:
        raw = _raw(target, options)
        sha = hashlib.sha256(raw).hexdigest()
        return _evaluate_bytes(raw, name, sha, options)
    except InputError as exc:
        exc.file = exc.file or name
        return Outcome(name, error=exc, sha256=sha)
    except Exception as exc:  # a bug must still not show the user a traceback
        if os.environ.get("DGVIB_DEBUG"):
            raise
        return Outcome(name, error=internal_error(exc, name), sha256=sha)


def _raw(target: Target, options: Options) -> bytes:
    from dgvib.io.discover import STDIN
    from dgvib.io.loader import read_bytes

    return (options.stdin or b"") if target.path == STDIN else read_bytes(target.path)


def _evaluate_bytes(raw: bytes, name: str, sha: str, options: Options) -> Outcome:
    from dgvib.analysis.check import analyse
    from dgvib.analysis.outcome import Outcome
    from dgvib.io.discover import is_template, template_error

    if not options.analyse:
        _validate_as_what_it_is(raw, name)
        return Outcome(name, sha256=sha, valid=True)
    loaded = read(raw, name, options)
    if is_template(loaded.machine):
        raise template_error(name)
    result = _selected(
        analyse(loaded.machine, today=options.today, samples=options.samples, seed=options.seed),
        options,
        loaded.settings,
    )
    return Outcome(name, result=result, sha256=sha)


def _validate_as_what_it_is(raw: bytes, name: str) -> None:
    """Validate a file as a settings file, a mount catalogue or a machine description, by what it is.

    ``dgvib validate catalogue.toml`` judged a catalogue as a machine file and
    gave a nonsense error; now each kind is validated against its own model.
    """
    from dgvib.io.catalogue import loads_catalogue
    from dgvib.io.discover import SETTINGS_FILES, is_catalogue_text
    from dgvib.io.loader import loads

    if os.path.basename(name) in SETTINGS_FILES:
        from dgvib.io.settings import parse_settings

        parse_settings(raw, name)
    elif is_catalogue_text(raw):
        loads_catalogue(raw, file=name)
    else:
        loads(raw, file=name)


def _selected(result: Result, options: Options, project: Settings) -> Result:
    """The result with the run's (else the project's) check selection and strictness applied."""
    select = options.select if options.select is not None else project.select
    ignore = options.ignore if options.ignore is not None else project.ignore
    strict = options.strict if options.strict is not None else project.strict
    sources = [
        "command line" if given is not None else "settings file"
        for given, chosen in ((options.select, select), (options.ignore, ignore))
        if chosen
    ]
    origin = " and ".join(dict.fromkeys(sources))
    # The settings' criteria that took effect (a file's own [criteria] win over them).
    applied = tuple((k, v) for k, v in sorted(project.criteria.items()) if result.criteria.get(k) == v)
    chosen = result.selected(
        select, ignore, strict=strict, settings_file=project.source, origin=origin, settings_criteria=applied
    )
    if result.checks and not chosen.checks:
        from dgvib.analysis.result import choice_text
        from dgvib.errors import InputError

        where = origin.replace("settings file", f"settings file {project.source}")
        raise InputError(
            f"the selection {choice_text(select, ignore)} ({where}) leaves none of this file's "
            f"{len(result.checks)} checks: a gate that judges nothing passes every design",
            file=result.file,
            code="E005",
        )
    return chosen


def check_file(path: str, options: Options = Options()) -> Outcome:
    """Evaluate one named file (the Python-API form of ``dgvib check FILE``)."""
    from dgvib.io.discover import Target

    return evaluate(Target(path), options)


def _evaluate_star(args: tuple[Target, Options]) -> Outcome:
    return evaluate(*args)


def evaluate_all(targets: Sequence[Target], options: Options, jobs: int) -> Iterator[Outcome]:
    """Outcomes in the order of ``targets``, computed on ``jobs`` processes.

    The workers end with the run: when the caller stops iterating or an exception (Ctrl-C, the
    CLI's SIGTERM) reaches the pool, the work not started is cancelled and the workers are
    terminated; a worker whose parent dies (SIGKILL included) exits by itself.
    """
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
    import dgvib.io.settings  # noqa: F401
    from dgvib.analysis.selection import forking, parent_of_workers

    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else None
    context = multiprocessing.get_context(method)
    chunk = max(1, min(32, len(targets) // (8 * jobs)))
    pool = ProcessPoolExecutor(
        max_workers=jobs, mp_context=context, initializer=_pool_worker, initargs=parent_of_workers()
    )
    try:
        with forking():  # map forks every worker at its first submit
            results = pool.map(_evaluate_star, [(t, options) for t in targets], chunksize=chunk)
        yield from results
    except BaseException:  # GeneratorExit too: nobody wants the rest
        _stop_pool(pool)
        raise
    pool.shutdown()


def _pool_worker(parent: int, death_signal: bool) -> None:
    """A pool worker's start: it ends with its parent, and Ctrl-C is the parent's to handle."""
    from dgvib.analysis.selection import end_with_parent

    end_with_parent(parent, death_signal)


def _stop_pool(pool: Any) -> None:
    """Cancel the work not started and terminate the workers at once (not after their current task)."""
    from dgvib.analysis.selection import end_processes

    # ProcessPoolExecutor has no terminate(): its processes, taken before shutdown() forgets them.
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    end_processes(processes)
