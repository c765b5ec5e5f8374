"""What every ``dgvib`` command shares: the typer app, the usage error, output helpers, ``main()``.

Command modules import this module (and non-CLI dgvib modules), never each
other. Heavy modules (numpy, pydantic, rich) are imported inside functions so
that ``--help`` is instant.
"""

from __future__ import annotations

import os
import sys
import types
from enum import Enum
from pathlib import Path
from typing import Annotated, NoReturn, Optional

# dgvib's matrices are a few hundred rows: one BLAS thread is fastest, and
# threads that spin-wait for busy cores made --jobs runs 30× slower. Set before
# numpy is imported; a user's explicit setting wins.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
# dgvib uses no pydantic plugins. The setting alone does not save the look: pydantic imports its plugin
# loader, and with it importlib.metadata (email, socket, …: 25–50 ms of every start), before it reads the
# setting. Where plugins are off (the default here) the CLI gives it a loader that finds none, as it would.
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
if os.environ["PYDANTIC_DISABLE_PLUGINS"] == "__all__" and "pydantic" not in sys.modules:
    _no_plugins = types.ModuleType("pydantic.plugin._loader")
    _no_plugins.get_plugins = lambda *args, **kwargs: ()  # type: ignore[attr-defined]
    sys.modules.setdefault("pydantic.plugin._loader", _no_plugins)

import typer  # noqa: E402

from dgvib import __version__  # noqa: E402
from dgvib.inert import shown, unforged  # noqa: E402

EXIT_CODES_HELP = (
    "Exit status: 0 every check passes, 1 a check fails (or a warning, with --strict), "
    "2 a file could not be evaluated or bad usage; 130 Ctrl-C, 143 SIGTERM, 129 SIGHUP."
)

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
    add_completion=True,
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


class TableFormat(str, Enum):
    """Output formats of the commands that print tables: sweep, select, decompose."""

    text = "text"
    json = "json"
    csv = "csv"


NEEDS_MATPLOTLIB = "needs matplotlib, which is not installed: install the plot extra"


def plot_extra_hint(package: Path | None = None) -> str:
    """How to install the plot extra for the dgvib at ``package`` (default: this one).

    Run from a clone (``src/dgvib`` next to ``pyproject.toml``: an editable install or
    ``PYTHONPATH=src``), the extra comes from the clone; an installed package gets it by name.
    """
    package = (package or Path(__file__).resolve().parents[1]).resolve()
    root = package.parent.parent
    if package.parent.name == "src" and (root / "pyproject.toml").is_file():
        return f'{NEEDS_MATPLOTLIB}: pip install -e ".[plot]" in the clone {os.fspath(root)}'
    return f'{NEEDS_MATPLOTLIB}: pip install "dgvib[plot]"'


def picture_format(path: Path, option: str) -> str:
    """The picture format a file name's suffix asks for (png, svg, pdf; ``-``: SVG on stdout, text that a
    pipe or terminal takes); UsageError for any other."""
    from dgvib.plot.output import FORMATS

    if os.fspath(path) == "-":
        return "svg"
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise UsageError(
            f"{option} {os.fspath(path)}: unknown format {path.suffix or '(no suffix)'!r}; use .png, .svg or .pdf"
        )
    return fmt


def require_matplotlib(what: str) -> None:
    """UsageError naming ``what`` when matplotlib is missing (checked before any work)."""
    try:
        import matplotlib  # type: ignore[import-not-found]  # noqa: F401
    except ImportError:
        raise UsageError(f"{what} {plot_extra_hint()}") from None


class UsageError(Exception):
    """Bad usage of the command line: one line on stderr, exit 2."""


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


def fail(message: object) -> NoReturn:
    """``dgvib: MESSAGE`` on stderr and exit 2 (bad input or usage); an InputError with all its problems.

    The message is shown inert (:func:`dgvib.inert.shown`, :func:`dgvib.inert.unforged`): a file name
    or a value from a file in it cannot break the line, colour the terminal or forge a CI log command."""
    from dgvib.errors import InputError

    typer.echo(
        message.report() if isinstance(message, InputError) else unforged(f"dgvib: {shown(str(message))}"), err=True
    )
    raise typer.Exit(2) from None


def say(message: object) -> None:
    """One line on stderr (``wrote FILE``, ``dgvib: skipped …``), shown inert as :func:`fail` shows it."""
    typer.echo(unforged(shown(str(message))), err=True)


def in_ci() -> bool:
    """True on a CI runner (``CI`` set to anything but false)."""
    return os.environ.get("CI", "").lower() not in ("", "0", "false", "no")


def use_color(stream: object = None) -> bool:
    """Colour on ``stream`` (stdout): off for a non-empty ``NO_COLOR``, on for a non-empty ``FORCE_COLOR``,
    else on a terminal that is not ``TERM=dumb`` (no-color.org, force-color.org: an empty value is unset)."""
    if os.environ.get("NO_COLOR"):
        return False
    if os.environ.get("FORCE_COLOR"):
        return True
    out = sys.stdout if stream is None else stream
    return bool(getattr(out, "isatty", lambda: False)()) and os.environ.get("TERM") != "dumb"


def show_progress() -> bool:
    """A progress bar on stderr: on a terminal, not in CI (a CI log and a pipe stay quiet)."""
    return sys.stderr.isatty() and not in_ci() and os.environ.get("TERM") != "dumb"


def read_stdin(paths: list[str]) -> bytes | None:
    """All of stdin when ``-`` is among the paths, else None (stdin untouched)."""
    return sys.stdin.buffer.read() if "-" in paths else None


def to_stdout(output: Path | str | None) -> bool:
    """True when ``output`` means standard output: not given, or ``-``."""
    return output is None or os.fspath(output) == "-"


def emit(text: str | bytes, output: Path | None, force: bool) -> None:
    """Write ``text`` to stdout (``output`` None or ``-``), or atomically to ``output`` (an existing file only with ``force``)."""
    if to_stdout(output):
        if isinstance(text, bytes):
            sys.stdout.flush()
            sys.stdout.buffer.write(text)
            sys.stdout.buffer.flush()
        else:
            sys.stdout.write(text)
        return
    from dgvib.errors import InputError
    from dgvib.io.atomic import write_atomic

    assert output is not None
    try:
        write_atomic(output, text, force=force)
    except InputError as exc:
        fail(exc)


class Terminated(BaseException):
    """A SIGTERM or SIGHUP to ``main()``: raised in the main thread so that every ``finally`` and ``with``
    block runs (worker pools end, temporary files go) before the exit with status 128 + the signal number."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


#: The process that installed the handlers (a forked worker inherits them until it sets its own).
_main_pid = 0
#: The first SIGTERM/SIGHUP received (0: none): later ones are ignored while the run ends.
_terminating = 0


def _on_terminate(signum: int, frame: object) -> None:
    """The SIGTERM/SIGHUP handler of ``main()``: raise :class:`Terminated` once."""
    import signal

    global _terminating
    if os.getpid() != _main_pid:  # a forked worker that has not reset its handlers yet: end as by default
        signal.signal(signum, signal.SIG_DFL)
        os.kill(os.getpid(), signum)
        return
    if _terminating:
        return  # already ending: let the cleanup finish (SIGKILL still ends the run at once)
    _terminating = signum
    raise Terminated(signum)


def _handle_termination() -> list[tuple[int, object]]:
    """Install the SIGTERM/SIGHUP handler (main thread only; a signal ignored at start, as under
    ``nohup``, stays ignored); returns the handlers it replaced."""
    import signal
    import threading

    global _main_pid, _terminating
    if threading.current_thread() is not threading.main_thread():
        return []
    _main_pid, _terminating = os.getpid(), 0
    replaced: list[tuple[int, object]] = []
    for name in ("SIGTERM", "SIGHUP"):
        signum = getattr(signal, name, None)
        if signum is not None and signal.getsignal(signum) is not signal.SIG_IGN:
            replaced.append((int(signum), signal.signal(signum, _on_terminate)))
    return replaced


def _restore_handlers(replaced: list[tuple[int, object]]) -> None:
    import signal

    for signum, handler in replaced:
        signal.signal(signum, handler)  # type: ignore[arg-type]


def end_children() -> None:
    """End the worker processes of this process that still run (e.g. of a pool left suspended by a signal)."""
    mp = sys.modules.get("multiprocessing")
    if mp is None:
        return  # no worker was ever started
    from dgvib.analysis.selection import end_processes

    end_processes(mp.active_children())


def _terminated(signum: int) -> NoReturn:
    """``dgvib: terminated (SIGTERM)`` on stderr, the workers ended, exit 128 + ``signum``."""
    import signal

    end_children()
    try:
        name = signal.Signals(signum).name
    except ValueError:
        name = f"signal {signum}"
    sys.stderr.write(f"dgvib: terminated ({name})\n")
    sys.exit(128 + signum)


def main() -> None:
    """Console-script entry point.

    Exit 130 on SIGINT (Ctrl-C), 143 on SIGTERM, 129 on SIGHUP: each ends every worker process
    first, and leaves no half-written output file behind.
    """
    global _terminating
    replaced = _handle_termination()
    try:
        try:
            _run()
        except Terminated as exc:
            _terminated(exc.signum)
        finally:
            _terminating = _terminating or -1  # ending anyway: a signal now raises nothing more
            _restore_handlers(replaced)
            end_children()
    except SystemExit as exc:
        if exc.code in (130, 128 + 1, 128 + 15):
            _exit_now(int(exc.code))
        raise


def _exit_now(code: int) -> NoReturn:
    """Exit a stopped run at once, its clean-up done: interpreter shutdown would join the threads of a
    pool broken by the signal, which print tracebacks of their closed pipes ("Exception ignored")."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(code)


def _ctrl_c(exc: BaseException) -> bool:
    """Whether ``exc`` comes of a KeyboardInterrupt (its cause or context, a few levels deep)."""
    seen: BaseException | None = exc
    for _ in range(8):
        if seen is None:
            return False
        if isinstance(seen, KeyboardInterrupt):
            return True
        seen = seen.__cause__ or seen.__context__
    return False


def _run() -> None:
    """The app, with a one-line message and an exit status for Ctrl-C and for a bug."""
    try:
        app()
    except KeyboardInterrupt:
        sys.stderr.write("dgvib: interrupted\n")
        sys.exit(130)
    except SystemExit as exc:
        if _ctrl_c(exc):  # typer turns a KeyboardInterrupt into a silent exit 130
            sys.stderr.write("dgvib: interrupted\n")
        raise
    except Exception as exc:  # never a traceback for the user; DGVIB_DEBUG=1 shows it
        if _terminating > 0:  # e.g. a pool broken by the same SIGHUP (a closed terminal's reaches every worker)
            raise Terminated(_terminating) from None
        if os.environ.get("DGVIB_DEBUG"):
            raise
        from dgvib.errors import internal_error

        bug = internal_error(exc)
        sys.stderr.write(f"dgvib: {bug} [{bug.code}]\n")
        sys.exit(2)
