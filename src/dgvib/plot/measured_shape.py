"""The picture of ``dgvib decompose --plot``: a measured shape and its rigid and bending parts.

Draws a :class:`~dgvib.analysis.pictures.DecompositionData` (as the paper's
Figs. 4-5); matplotlib is imported inside the functions only, with the Agg
canvas and no pyplot state.
"""

from __future__ import annotations

import io
import math
from typing import TYPE_CHECKING

from dgvib.inert import markup_lines
from dgvib.plot.output import without_dates
from dgvib.plot.style import literal

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from dgvib.analysis.pictures import DecompositionData


def draw_decomposition(data: DecompositionData) -> Figure:
    """Measured points, fitted total, rigid and bending parts along the frame, in the survey's unit.

    Raises
    ------
    ImportError
        When matplotlib is not installed.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 4.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.plot(data.x, data.total, color="C0", label="fitted total")
    ax.plot(data.x, data.rigid, color="C1", linestyle="--", label="rigid part (bounce + pitch)")
    ax.plot(data.x, data.bending, color="C2", linestyle="-.", label="bending part g·A_φ")
    ax.plot(data.measured_x, data.measured, "o", color="k", markersize=4, label="measured")
    ax.axhline(0.0, color="0.7", linewidth=0.8)
    ax.axvline(data.x_ref, color="0.7", linewidth=0.8, linestyle=":")
    ax.set_xlabel("x along the frame [m]")
    ax.set_ylabel(
        f"{literal(data.quantity)}, {literal(data.convention)} [{literal(data.unit)}] ({literal(data.values)})"
    )
    r2 = f"R² = {data.r2:.3f}" if math.isfinite(data.r2) else "R² n/a"
    ax.set_title(f"{literal(data.file)}: {r2}; dotted line: {literal(data.x_ref_is)}", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def render_decomposition(data: DecompositionData, fmt: str) -> bytes:
    """The picture as ``fmt`` (png, svg or pdf) bytes, without creation dates.

    Raises
    ------
    ImportError
        When matplotlib is not installed.
    """
    fig = draw_decomposition(data)
    buffer = io.BytesIO()
    fig.savefig(buffer, format=fmt, metadata=without_dates(fmt))
    if fmt == "svg":  # as dgvib.plot.output.to_bytes: no workflow command in a label
        return markup_lines(buffer.getvalue().decode("utf-8")).encode("utf-8")
    return buffer.getvalue()
