"""The one exception users see: bad input, reported as file, line, key and message."""

from __future__ import annotations

from typing import Any

from dgvib.inert import shown, unforged

#: Stable codes of the problems that stop a file from being evaluated.
ERROR_CODES = {
    "E001": "the file cannot be read (missing, unreadable, a directory, too large, binary, not UTF-8, empty)",
    "E002": "TOML syntax error",
    "E003": "invalid machine description (unknown key, wrong type, value out of range, inconsistent tables)",
    "E004": "ill-posed model (no pitch stiffness, reduced stiffness not positive definite, undamped resonance)",
    "E005": "invalid project settings (dgvib.toml or [tool.dgvib] in pyproject.toml)",
    "E006": "a selection template (every mount a group without stiffness) named for a check: run `dgvib select` on it",
    "E900": "internal error in dgvib (a bug: please report it)",
}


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
    code : str
        One of :data:`ERROR_CODES`.
    others : tuple of InputError
        Further problems of the same file (all problems are :attr:`problems`).
    """

    default_code = "E003"

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        key: str | None = None,
        line: int | None = None,
        code: str | None = None,
        others: tuple[InputError, ...] = (),
    ) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.key = key
        self.line = line
        self.code = code or self.default_code
        self.others = tuple(others)

    @property
    def problems(self) -> tuple[InputError, ...]:
        """This problem and every other one found in the same file, in the order reported."""
        return (self, *self.others)

    def __reduce__(self) -> tuple[Any, ...]:
        # Keep every attribute across process boundaries (check --jobs).
        return (_rebuild, (type(self), self.message, self.file, self.key, self.line, self.code, self.others))

    def __str__(self) -> str:
        # For people (stderr, text reports, CI logs): file, key and message may come from a machine
        # file or its name, so each is made inert (one line, no control characters), and the line
        # is no workflow command (it may start a line of a report: a file named "::error …").
        where = ":".join(shown(str(p)) for p in (self.file, self.line) if p is not None)
        what = f"{shown(self.key)}: {shown(self.message)}" if self.key else shown(self.message)
        return unforged(f"{where}: {what}" if where else what)

    def report(self) -> str:
        """Every problem on its own line, ``dgvib: file:line: key: message [CODE]``, for stderr.

        Text from the file (names, keys, values quoted in the message) and the file's name are
        shown inert (:func:`dgvib.inert.shown`): a problem is always exactly one line."""
        return "\n".join(f"dgvib: {p} [{shown(p.code)}]" for p in self.problems)

    def to_dict(self) -> dict[str, Any]:
        """``{code, message, key, line, problems}`` as in the JSON report; ``problems`` lists every
        problem of the file (this one first), each ``{code, message, key, line}``."""
        record = self._fields()
        record["problems"] = [p._fields() for p in self.problems]
        return record

    def _fields(self) -> dict[str, Any]:
        return {"code": self.code, "message": self.message, "key": self.key, "line": self.line}


class ModelError(InputError):
    """A valid file describing a model that has no meaningful answer (ill-posed)."""

    default_code = "E004"


def _rebuild(
    cls: type[InputError],
    message: str,
    file: str | None,
    key: str | None,
    line: int | None,
    code: str,
    others: tuple[InputError, ...] = (),
) -> InputError:
    return cls(message, file=file, key=key, line=line, code=code, others=others)


def internal_error(exc: BaseException, file: str | None = None) -> InputError:
    """A bug in dgvib as the E900 error users see: one line, with the file it happened on."""
    where = "with this file" if file is not None else "with the command line"
    return InputError(f"internal error ({type(exc).__name__}: {exc}); please report it {where}", file=file, code="E900")
