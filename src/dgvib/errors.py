"""The one exception users see: bad input, reported as file, line, key and message."""

from __future__ import annotations

from typing import Any


class InputError(Exception):
    """A machine description that cannot be evaluated.

    Attributes
    ----------
    message : str
        What is wrong, in the user's terms.
    file : str or None
        The file, as the user named it.
    key : str or None
        Dotted key path, e.g. ``mounts[2].stiffness`` (array indices count from 0).
    line : int or None
        1-based line of the key, where it can be found.
    """

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None, line: int | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.key = key
        self.line = line

    def __str__(self) -> str:
        where = ":".join(str(p) for p in (self.file, self.line) if p is not None)
        what = f"{self.key}: {self.message}" if self.key else self.message
        return f"{where}: {what}" if where else what

    def to_dict(self) -> dict[str, Any]:
        """``{message, key, line}`` as in the JSON report."""
        return {"message": self.message, "key": self.key, "line": self.line}


class ModelError(InputError):
    """A valid file describing a model that has no meaningful answer (ill-posed)."""
