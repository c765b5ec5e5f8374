"""Writing files the user owns: atomically, and never over an existing file without force."""

from __future__ import annotations

import os
import tempfile

from dgvib.errors import InputError


def write_atomic(path: str | os.PathLike[str], text: str, *, force: bool = False) -> None:
    """Write ``text`` to ``path`` via a temporary file in the same folder and a rename.

    A reader sees the old file or the whole new one, never a half-written one,
    even when the process is killed mid-write.

    Raises
    ------
    InputError
        When ``path`` exists and ``force`` is false, or cannot be written.
    """
    name = os.fspath(path)
    if os.path.isdir(name):
        raise InputError("is a directory; give a file name to write", file=name)
    if os.path.exists(name) and not force:
        raise InputError("exists; not overwritten (use --force to replace it)", file=name)
    folder = os.path.dirname(os.path.abspath(name))
    try:
        fd, tmp = tempfile.mkstemp(prefix=".dgvib-", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise InputError(f"cannot write here ({exc.strerror or exc})", file=name) from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        if not force and os.path.exists(name):
            raise InputError("appeared while writing; not overwritten (use --force)", file=name)
        os.replace(tmp, name)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
