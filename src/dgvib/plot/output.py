"""Figures as file bytes (PNG, SVG, PDF) and as inline SVG, without dates: same input, same file.

matplotlib is imported inside the functions only.
"""

from __future__ import annotations

import io
import re
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from dgvib.inert import markup_lines

if TYPE_CHECKING:
    from matplotlib.figure import Figure

FORMATS: tuple[str, ...] = ("png", "svg", "pdf")
#: Resolution of raster output. [dots per inch]
DPI = 150


def without_dates(fmt: str) -> dict[str, Any]:
    """Metadata for ``savefig`` with no creation dates, so the same input writes the same file."""
    if fmt == "svg":
        return {"Date": None}
    if fmt == "pdf":
        return {"CreationDate": None}
    return {}


def to_bytes(fig: Figure, fmt: str) -> bytes:
    """The figure as PNG, SVG or PDF bytes, without creation dates (same input, same file).

    Raises
    ------
    ValueError
        For a format other than :data:`FORMATS`.
    """
    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}; use one of {', '.join(FORMATS)}")
    import warnings

    from matplotlib import rc_context

    buffer = io.BytesIO()
    # A fixed salt makes the SVG ids, and so the file, the same on every run. matplotlib's
    # layout warnings (extreme axis ranges) would reach the user as a raw Python warning
    # naming a source path: the picture is still drawn, so they are kept out of the output.
    with rc_context({"svg.hashsalt": "dgvib"}), warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        fig.savefig(buffer, format=fmt, dpi=DPI, metadata=without_dates(fmt))
    if fmt == "svg":  # text a CI log may show (``--out -``): no workflow command in a label
        return markup_lines(buffer.getvalue().decode("utf-8")).encode("utf-8")
    return buffer.getvalue()


def pdf_pages(figures: Iterable[Figure]) -> bytes:
    """The figures as one PDF, a page each (each at its own size)."""
    import warnings

    from matplotlib.backends.backend_pdf import PdfPages

    buffer = io.BytesIO()
    with PdfPages(buffer, metadata={"CreationDate": None, "Creator": "dgvib"}) as pdf, warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # as in to_bytes
        for fig in figures:
            pdf.savefig(fig)
    return buffer.getvalue()


def to_svg(fig: Figure, prefix: str) -> str:
    """The figure as an ``<svg>`` element for inline HTML: no XML prolog or DOCTYPE, ids prefixed.

    Several SVGs in one page share one id space; ``prefix`` keeps their ids
    (clip paths, glyphs) apart.
    """
    text = to_bytes(fig, "svg").decode("utf-8")
    text = text[text.index("<svg") :]
    text = re.sub(r"<metadata>.*?</metadata>", "", text, flags=re.S)
    text = re.sub(r'\bid="([^"]+)"', rf'id="{prefix}-\1"', text)
    text = re.sub(r'(xlink:href|href)="#([^"]+)"', rf'\1="#{prefix}-\2"', text)
    text = re.sub(r"url\(#([^)]+)\)", rf"url(#{prefix}-\1)", text)
    # Scope matplotlib's global "*{stroke-…}" rule to this picture.
    text = text.replace("<svg ", f'<svg class="{prefix}" ', 1).replace(
        '<style type="text/css">*{', f'<style type="text/css">svg.{prefix} *{{', 1
    )
    return text
