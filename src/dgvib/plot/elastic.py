"""The elastic-mode picture: the spatial model's coupled modes beyond the six rigid-body ones, as the
motion of the frame's axis.

Draws an :class:`~dgvib.analysis.pictures.ElasticModesData`, one row per mode (the
:data:`MAX_ROWS` lowest): plan (x–y seen from above, port +y up), side elevation (x–z seen from
starboard, z up), both to scale, and the twist θ_x(x) in a small third panel. The axis at rest is a
thin grey line with the mounts ■, the displaced axis is in the mode's colour (that of the stiffness
map's spatial curves). The translations are scaled so the axis's farthest point moves a fraction
of the frame's length; the twist so that θ_x times the mounts' half-spread moves the same.
matplotlib is imported inside the drawing functions only.

:mod:`dgvib.plot.figures` puts it beside the others in the all-pictures figure, the PDF and the
design-review report of a spatial machine.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from dgvib.plot.layout import root, target
from dgvib.plot.output import to_bytes, to_svg
from dgvib.plot.style import GREY, literal

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

    from dgvib.analysis.pictures import ElasticModesData, FloatArray

_FONT = 7.5
#: At most this many modes are drawn, the lowest; the note names the others. [-]
MAX_ROWS = 12
#: The three panels: (name on the right of each, width relative to the plan's). [-]
_PANELS: tuple[tuple[str, float], ...] = (
    ("plan, from above", 1.0),
    ("side elevation, from starboard", 1.0),
    ("twist", 0.42),
)
#: Room around the drawn motion, as a fraction of the largest drawn displacement. [-]
_PAD = 0.25


def mode_title(number: int, name: str, f: float) -> str:
    """Title of the row of coupled mode ``number`` (from 1) named ``name`` at ``f`` [Hz]: "mode 7: bending 1, 32.22 Hz"."""
    return f"mode {number}: {literal(name)}, {f:.2f} Hz"


def draw_elastic(data: ElasticModesData, figure: Figure | SubFigure | None = None) -> Figure:
    """The elastic modes, a row each (at most :data:`MAX_ROWS`): plan, side elevation and twist of the axis."""
    rows = min(data.count, MAX_ROWS)
    fig = target(figure, (11.0, max(3.0, 1.25 * rows + 1.4)))
    if rows == 0:
        _no_modes(fig)
    else:
        axes = np.asarray(
            fig.subplots(rows, 3, squeeze=False, gridspec_kw={"width_ratios": [w for _, w in _PANELS]}),
            dtype=object,
        )
        limits = _limits(data)
        for k in range(rows):
            _draw_row((axes[k, 0], axes[k, 1], axes[k, 2]), data, k, limits, last=k == rows - 1)
    fig.supxlabel(_footer(data, rows), fontsize=_FONT, color=GREY)
    if figure is None:
        fig.suptitle(
            f"{literal(data.machine)}: elastic modes in space, the frame's axis in plan (x–y), "
            "side elevation (x–z) and twist θ_x(x)",
            fontsize=10,
        )
    return root(fig)


def _no_modes(fig: Figure | SubFigure) -> None:
    ax = fig.subplots()
    ax.set_axis_off()
    ax.text(0.5, 0.5, "No coupled mode beyond the six rigid-body ones.", ha="center", va="center", fontsize=9)


def _footer(data: ElasticModesData, rows: int) -> str:
    """The note under the rows: what is grey and coloured, the scales, and the modes left out."""
    text = (
        f"grey: the frame's axis at rest, mounts ■; colour: displaced by the mode shape, its farthest point by "
        f"{data.fraction:.0%} of the frame's {data.length:.2f} m\n"
        f"twist θ_x on the same scale: θ_x × {data.radius:.2f} m (half the mounts' lateral spread) against the "
        "translations u, so a bending mode's twist is drawn as small as it is"
    )
    if data.count > rows:
        left = ", ".join(
            f"{data.numbers[k]} {literal(data.names[k])} {data.frequencies_hz[k]:.1f} Hz"
            for k in range(rows, data.count)
        )
        text += f"\nthe {rows} lowest of {data.count} modes drawn; not drawn: {left}"
    return text


Limits = tuple[tuple[float, float], tuple[float, float], tuple[float, float], tuple[float, float]]


def _limits(data: ElasticModesData) -> Limits:
    """Axis limits [m, m, m, rad], the same in every row: x; plan y; elevation z; twist θ."""
    reach = data.fraction * data.length
    pad = _PAD * reach
    x0, x1 = float(data.x[0]), float(data.x[-1])
    y = np.concatenate([data.lateral.ravel(), data.mounts[:, 1], [-reach, reach]])
    z = np.concatenate(
        [data.frame_z + data.vertical.ravel(), data.mounts[:, 2], data.frame_z + np.array([-reach, reach])]
    )
    turn = max(float(np.max(np.abs(data.twist), initial=0.0)), 1e-300)
    return (
        (x0 - 0.03 * data.length, x1 + 0.03 * data.length),
        (float(y.min()) - pad, float(y.max()) + pad),
        (float(z.min()) - pad, float(z.max()) + pad),
        (-(1.0 + _PAD) * turn, (1.0 + _PAD) * turn),
    )


def _draw_row(axes: tuple[Axes, Axes, Axes], data: ElasticModesData, k: int, limits: Limits, *, last: bool) -> None:
    """One mode: plan (x, u_y), side elevation (x, z_f + u_z), twist (x, θ_x); titles and labels."""
    from dgvib.plot.figures import natural_colour  # the stiffness map's colour of each spatial mode

    colour = natural_colour(6, data.numbers[k] - 1)
    plan, side, twist = axes
    x_lim, y_lim, z_lim, t_lim = limits
    _draw_axis(plan, data.x, 0.0, data.lateral[k], colour)
    _mounts(plan, data.mounts[:, 0], data.mounts[:, 1])
    _draw_axis(side, data.x, data.frame_z, data.vertical[k], colour)
    _mounts(side, data.mounts[:, 0], data.mounts[:, 2])
    _draw_axis(twist, data.x, 0.0, data.twist[k], colour)
    for ax, lim in ((plan, y_lim), (side, z_lim)):
        ax.set_xlim(*x_lim)
        ax.set_ylim(*lim)
        ax.set_aspect("equal", adjustable="box")
    twist.set_xlim(*x_lim)
    twist.set_ylim(*t_lim)
    labels = ("y [m] (port +)", "z [m]", "θ_x [rad], scaled")
    for ax, (view, _), label in zip(axes, _PANELS, labels):
        ax.tick_params(labelsize=_FONT)
        ax.set_ylabel(label, fontsize=_FONT)
        ax.grid(True, alpha=0.2)
        if last:
            ax.set_xlabel("x along the frame [m]", fontsize=_FONT)
        ax.set_title(view, fontsize=_FONT, loc="right", color=GREY)
    plan.set_title(mode_title(data.numbers[k], data.names[k], float(data.frequencies_hz[k])), fontsize=9, loc="left")
    twist.set_title("same scale as u", fontsize=_FONT, loc="left", color=GREY)


def _draw_axis(ax: Axes, x: FloatArray, rest: float, moved: FloatArray, colour: str) -> None:
    """The axis at rest (thin grey, at ``rest``) and displaced by ``moved`` (colour); tagged "at rest", "displaced"."""
    ax.plot(x, np.full_like(x, rest), color="0.6", linewidth=0.8, gid="at rest", zorder=2)
    ax.plot(x, rest + moved, color=colour, linewidth=1.6, gid="displaced", zorder=3)


def _mounts(ax: Axes, along: FloatArray, across: FloatArray) -> None:
    ax.plot(along, across, "s", color="0.45", markersize=3.0, linestyle="none", gid="mounts", zorder=2)


def render_elastic(data: ElasticModesData, fmt: str) -> bytes:
    """The elastic-mode picture as PNG, SVG or PDF bytes (:func:`dgvib.plot.output.to_bytes`)."""
    return to_bytes(draw_elastic(data), fmt)


def elastic_svg(data: ElasticModesData, prefix: str = "dgvib-elastic") -> str:
    """The elastic-mode picture as an inline ``<svg>`` element, ids prefixed (:func:`dgvib.plot.output.to_svg`)."""
    return to_svg(draw_elastic(data), prefix)


# ----------------------------------------------------------------------------- with every other picture
