"""Writing files the user owns: atomically, and never over an existing file without force."""

from __future__ import annotations

import contextlib
import os
import signal
import tempfile
from collections.abc import Iterator

from dgvib.errors import InputError


def refuse_to_clobber(path: str | os.PathLike[str], *, force: bool, option: str | None = None) -> None:
    """Raise InputError for a directory, or an existing file unless ``force``; commands call it before any work.

    ``option`` names the command-line option the path came from, for the message.
    """
    if os.fspath(path) == "-":
        return  # standard output: nothing to clobber
    name = os.fspath(path)
    if os.path.isdir(name):
        where = f"for {option}" if option else "to write"
        raise InputError(f"is a directory; give a file name {where}", file=name, code="E001")
    if os.path.islink(name):
        # A rename would replace the link itself (a dangling one too), not what it points to.
        raise InputError("is a symbolic link; not replaced (give the file it points to)", file=name, code="E001")
    if os.path.lexists(name) and not os.path.isfile(name):
        # A device (/dev/null), a FIFO or a socket: a rename would put an ordinary file in its place.
        raise InputError("is not a regular file (a device, a pipe); not replaced", file=name, code="E001")
    if os.path.exists(name) and not force:
        raise InputError("exists; not overwritten (use --force to replace it)", file=name, code="E001")


def write_atomic(path: str | os.PathLike[str], text: str | bytes, *, force: bool = False) -> None:
    """Write ``text`` (or bytes) to ``path`` via a temporary file in the same folder and a rename.

    A reader sees the old file or the whole new one, never a half-written one,
    even when the process is killed mid-write. The temporary file (``.dgvib-*.tmp``)
    is removed on every way out Python sees: an error, Ctrl-C, or the exception a
    signal handler raises (``dgvib``'s SIGTERM/SIGHUP); only SIGKILL can leave it.

    Raises
    ------
    InputError
        When ``path`` exists and ``force`` is false, or cannot be written.
    """
    name = os.fspath(path)
    refuse_to_clobber(name, force=force)
    folder = os.path.dirname(os.path.abspath(name))
    data = text.encode("utf-8") if isinstance(text, str) else text
    tmp: str | None = None
    try:
        with _signals_held():  # a signal's exception cannot fall between creating the file and knowing its name
            fd, tmp = _create(folder, name)
            fh = os.fdopen(fd, "wb")
        with fh:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; the result is an ordinary file
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        if not force and os.path.lexists(name):
            raise InputError("appeared while writing; not overwritten (use --force)", file=name, code="E001")
        refuse_to_clobber(name, force=True)  # and nothing but a regular file took its place meanwhile
        os.replace(tmp, name)
    except BaseException:
        if tmp is not None:
            with _signals_held():  # nor between the error and the file's removal
                _remove(tmp)
        raise


def _create(folder: str, name: str) -> tuple[int, str]:
    """A new temporary file next to ``name`` (InputError when the folder takes none)."""
    try:
        return tempfile.mkstemp(prefix=".dgvib-", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise InputError(f"cannot write here ({exc.strerror or exc})", file=name, code="E001") from None


def _remove(tmp: str) -> None:
    try:
        os.unlink(tmp)
    except OSError:
        pass


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Hold SIGINT, SIGTERM and SIGHUP back (their handlers run when it ends) where the platform can."""
    mask = getattr(signal, "pthread_sigmask", None)
    if mask is None:
        yield
        return
    wanted = {getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n)}
    previous = mask(signal.SIG_BLOCK, wanted)
    try:
        yield
    finally:
        mask(signal.SIG_SETMASK, previous)
