"""The rich console every text report writes to: styled on a terminal, plain text elsewhere."""

from __future__ import annotations

from typing import IO, Any


def console(file: IO[str], *, color: bool, width: int | None = None, plain_width: int = 120) -> Any:
    """A rich console for ``file``: colour and the terminal's width when ``color``, else plain at ``plain_width``."""
    from rich.console import Console

    return Console(
        file=file,
        force_terminal=color,
        no_color=not color,
        color_system="auto" if color else None,
        highlight=False,
        width=width or (None if color else plain_width),
        emoji=False,
        soft_wrap=True,
    )
