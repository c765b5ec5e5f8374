"""``dgvib check --format github``: GitHub Actions workflow commands that annotate the pull request.

One command per finding::

    ::error file=configs/a.toml,line=45,title=S101::mounted bending p vs rotor 1×: ...
    ::error file=configs/b.toml,line=3,title=E002::TOML syntax error: ...
    ::notice file=configs/c.toml,line=45,title=S101::... waived: reason (approved_by, expires)
    ::warning file=configs/d.toml,line=12,title=W104::mounts[0].stiffness: ... did you mean 4 kN/mm?

``line`` is left out where it is not known. Text from a machine file or its name
is first shown inert (:func:`dgvib.inert.shown`: a newline is written ``\\n``, an
ESC ``\\x1b``, a bidi override ``\\u202e``), then escaped by the runner's rules
(``%``, CR, LF in the message; additionally ``,`` and ``:`` in property values),
so nothing from a machine file can end a command early, start a new one
(``::add-mask::``, ``::error``), colour the log or reorder what a reviewer reads.
The output ends with one ``::notice`` summary line and nothing else.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from dgvib.analysis.outcome import Outcome, selection_notes, summary_line
from dgvib.inert import shown, unforged
from dgvib.report.text import margin_text


def escape_data(text: str) -> str:
    """Escape a command's message: ``%`` → ``%25``, CR → ``%0D``, LF → ``%0A``."""
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def escape_property(text: str) -> str:
    """Escape a property value: as :func:`escape_data`, and ``:`` → ``%3A``, ``,`` → ``%2C``."""
    return escape_data(text).replace(":", "%3A").replace(",", "%2C")


def command(name: str, message: str, **properties: str | int | None) -> str:
    """One workflow command line (without the newline); properties that are None are left out.

    The message and the property values are shown inert, then escaped: one line, always. The
    message also holds no ``##[`` (:func:`dgvib.inert.unforged`): the runner reads this line as
    the command it is, but another reader of the log might take the legacy form anywhere."""
    # A property holds no "##[" either (a file or folder may be named so): "[" written %5B, which the
    # runner does not decode, so such a file's annotation names it wrongly but forges nothing.
    props = ",".join(
        f"{k}={escape_property(shown(str(v))).replace('##[', '##%5B')}" for k, v in properties.items() if v is not None
    )
    return f"::{name}{' ' + props if props else ''}::{escape_data(unforged(shown(message)))}"


def _path(file: str) -> str:
    """The file as GitHub matches it against the repository: forward slashes, no leading ``./``."""
    path = file.replace("\\", "/")
    while path.startswith("./"):
        path = path[2:]
    return path


def commands(outcomes: Sequence[Outcome], skipped: Mapping[str, int] | None = None) -> list[str]:
    """Every command, in file order then check order, and the summary notice last."""
    out: list[str] = []
    for o in outcomes:
        path = _path(o.file)
        if o.error is not None:
            for e in o.error.problems:  # every problem of the file, each at its line
                what = f"{e.key}: {e.message}" if e.key else e.message
                out.append(command("error", what, file=path, line=e.line, title=e.code))
            continue
        if o.result is None:  # validated only (``dgvib validate``): nothing to report
            continue
        for c in o.result.checks:
            if c.status == "fail":
                message = f"{c.name}: {margin_text(c)}"
                if c.waiver:
                    message += (
                        f" (waiver expired on {c.waiver.get('expires')}, "
                        f"approved by {c.waiver.get('approved_by')}: {c.waiver.get('reason')})"
                    )
                out.append(command("error", message, file=path, line=c.line, title=c.code))
            elif c.status == "waived":
                w = c.waiver or {}
                message = (
                    f"{c.name}: {margin_text(c)}; waived: {w.get('reason', '')} "
                    f"({w.get('approved_by', '')}, {w.get('expires', '')})"
                )
                out.append(command("notice", message, file=path, line=c.line, title=c.code))
        level = "error" if o.result.strict else "warning"
        out.extend(
            command(level, f"{w.key}: {w.message}" if w.key else w.message, file=path, line=w.line, title=w.code)
            for w in o.result.warnings
        )
    out.append(command("notice", _summary(outcomes, skipped), title="dgvib"))
    return out


def _summary(outcomes: Sequence[Outcome], skipped: Mapping[str, int] | None = None) -> str:
    if any(o.result is None and o.error is None for o in outcomes):  # dgvib validate
        bad = sum(o.error is not None for o in outcomes)
        return f"{len(outcomes)} files: {len(outcomes) - bad} valid, {bad} invalid"
    return "; ".join([summary_line(outcomes, skipped), *selection_notes(outcomes)])


def render(outcomes: Sequence[Outcome], skipped: Mapping[str, int] | None = None) -> str:
    """The workflow commands, one per line."""
    return "".join(line + "\n" for line in commands(outcomes, skipped))
