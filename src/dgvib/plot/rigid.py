"""The rigid-body picture: the six rigid-body modes of a spatial machine, each in plan and in end elevation.

Draws a :class:`~dgvib.analysis.pictures.RigidModesData`: the set as a box, at
rest in grey with its mounts, and displaced by each scaled mode shape in the
mode's colour. Plan: x–y seen from above (x to the right, port +y up); end
elevation: y–z seen from +x (port +y to the right, z up). Both to scale;
matplotlib is imported inside the drawing functions only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from dgvib.plot.layout import root, target
from dgvib.plot.style import GREY, literal, mode_colour

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

    from dgvib.analysis.pictures import FloatArray, RigidModesData

_FONT = 7.5
#: The two views: (name, the drawn coordinates as indices of (x, y, z), the depth coordinate toward the viewer).
_VIEWS: tuple[tuple[str, tuple[int, int], int], ...] = (
    ("plan, from above", (0, 1), 2),
    ("end, from +x", (1, 2), 0),
)
#: Axis labels of each drawn coordinate.
_AXIS = ("x along the frame [m]", "y [m] (port +)", "z [m]")
#: Bit of each coordinate in a corner's index (corner i is (x_a, y_b, z_c) with i = 4a + 2b + c).
_BIT = (4, 2, 1)
#: Least width of the end elevation's column, as a fraction of the plan's (room for the titles). [-]
_END_WIDTH = 0.33


def draw_rigid(data: RigidModesData, figure: Figure | SubFigure | None = None) -> Figure:
    """The six rigid-body modes, a row each: plan (x–y) and end elevation (y–z), at rest and displaced."""
    fig = target(figure, (11.0, 12.0))
    limits = [_limits(data, axes) for _, axes, _ in _VIEWS]
    plan_width, end_width = (hi - lo for (lo, hi), _ in limits)
    widths = [plan_width, max(end_width, _END_WIDTH * plan_width)]
    count = data.frequencies_hz.size
    axes = np.asarray(fig.subplots(count, 2, squeeze=False, gridspec_kw={"width_ratios": widths}), dtype=object)
    for k in range(count):
        for v, (view, coords, depth) in enumerate(_VIEWS):
            ax = axes[k, v]
            _draw_view(ax, data, k, coords, depth)
            (x_lo, x_hi), (y_lo, y_hi) = limits[v]
            # The same view in every row, to scale: the limits widen to the axes' shape (fixed limits would not).
            ax.update_datalim([(x_lo, y_lo), (x_hi, y_hi)])
            ax.margins(0.0)
            ax.set_aspect("equal", adjustable="datalim")
            ax.tick_params(labelsize=_FONT)
            ax.set_ylabel(_AXIS[coords[1]], fontsize=_FONT)
            if k == count - 1:
                ax.set_xlabel(_AXIS[coords[0]], fontsize=_FONT)
            ax.set_title(mode_title(k, data.names[k], float(data.frequencies_hz[k])), fontsize=9, loc="left")
            ax.set_title(view, fontsize=_FONT, loc="right", color=GREY)
    fig.supxlabel(
        f"grey: at rest, mounts ■, centre of mass +; colour: displaced by the mode shape, the farthest corner "
        f"by {data.fraction:.0%} of the set's {data.size:.2f} m across\n"
        "solid: the top (plan) or the end at +x (end elevation); dashed: the bottom or the end at −x",
        fontsize=_FONT,
        color=GREY,
    )
    if figure is None:
        fig.suptitle(f"{literal(data.machine)}: rigid-body modes in plan (x–y) and end elevation (y–z)", fontsize=10)
    return root(fig)


def mode_title(k: int, name: str, f: float) -> str:
    """Title of rigid-body mode ``k`` (from 0) named ``name`` at ``f`` [Hz]: "1 sway 2.52 Hz"."""
    return f"{k + 1} {literal(name)} {f:.2f} Hz"


def _limits(data: RigidModesData, coords: tuple[int, int]) -> tuple[tuple[float, float], tuple[float, float]]:
    """Axis limits of one view [m], the same in every row: every drawn point with a margin."""
    points = np.concatenate(
        [data.corners, data.mounts, data.displaced_corners.reshape(-1, 3), data.displaced_mounts.reshape(-1, 3)]
    )
    out = []
    for c in coords:
        lo, hi = float(points[:, c].min()), float(points[:, c].max())
        pad = 0.06 * max(hi - lo, data.size)
        out.append((lo - pad, hi + pad))
    return out[0], out[1]


def _edges(data: RigidModesData, depth: int) -> list[tuple[tuple[int, int], str, float]]:
    """Each edge of the box with its line style and width in a view whose depth coordinate is ``depth``.

    The face nearer the viewer solid, the farther one dashed, the edges between them thin.
    """
    bit = _BIT[depth]
    out = []
    for i, j in data.edges:
        if (i ^ j) == bit:
            out.append(((i, j), "-", 0.8))
        elif i & bit:
            out.append(((i, j), "-", 1.6))
        else:
            out.append(((i, j), "--", 1.1))
    return out


def _draw_view(ax: Axes, data: RigidModesData, k: int, coords: tuple[int, int], depth: int) -> None:
    """One panel: the box at rest (grey) and displaced by mode ``k`` (colour), its mounts and centre of mass."""
    a, b = coords
    colour = mode_colour(k)
    _draw_box(ax, data.corners, data, depth, coords, "0.6", "at rest")
    ax.plot(data.mounts[:, a], data.mounts[:, b], "s", color="0.45", markersize=3.5, linestyle="none", gid="mounts")
    ax.plot([data.centre[a]], [data.centre[b]], "+", color="0.3", markersize=7, markeredgewidth=1.2)
    _draw_box(ax, data.displaced_corners[k], data, depth, coords, colour, "displaced")
    moved = data.displaced_mounts[k]
    ax.plot(moved[:, a], moved[:, b], "o", color=colour, markersize=2.5, linestyle="none", gid="displaced mounts")
    centre = data.displaced_centre[k]
    ax.plot([centre[a]], [centre[b]], "+", color=colour, markersize=8, markeredgewidth=1.6)
    ax.grid(True, alpha=0.2)


def _draw_box(
    ax: Axes,
    corners: FloatArray,
    data: RigidModesData,
    depth: int,
    coords: tuple[int, int],
    colour: str,
    gid: str,
) -> None:
    """The box's 12 edges projected on ``coords`` (indices of x, y, z); ``gid`` tags the lines."""
    a, b = coords
    for (i, j), style, width in _edges(data, depth):
        ax.plot(
            [corners[i, a], corners[j, a]],
            [corners[i, b], corners[j, b]],
            color=colour,
            linestyle=style,
            linewidth=width,
            gid=gid,
            zorder=3 if gid == "displaced" else 2,
        )
