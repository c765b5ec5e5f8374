"""The modes picture: the frame to scale, the free–free bending modes g_k(x) and the coupled mode shapes.

Draws a :class:`~dgvib.analysis.pictures.ModesData`; matplotlib is imported
inside the drawing functions only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from dgvib.plot.layout import root, rows, settle, target
from dgvib.plot.style import BAND, FIXED, GREY, kn_per_mm, literal, mode_colour, mode_label

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

    from dgvib.analysis.pictures import Mark, ModesData

#: Half the drawn depth of the beam, and the height of the ground line (frame axes units). [-]
_HALF = 0.11
_GROUND = -0.75
_FONT = 7.5


def draw_modes(data: ModesData, figure: Figure | SubFigure | None = None) -> Figure:
    """The frame to scale with mounts, masses and loads; g_k(x); the coupled mode shapes (max|y| = 1)."""
    fig = target(figure, (11.0, 9.0))
    axes = fig.subplots(3, 1, sharex=True, gridspec_kw={"height_ratios": [1.35, 1.0, 1.45]})
    ax_frame, ax_g, ax_y = axes
    x0, x1 = float(data.stations[0]), float(data.stations[-1])
    length = x1 - x0
    ax_frame.set_xlim(x0 - 0.04 * length, x1 + 0.04 * length)
    _draw_bending(ax_g, data)
    _draw_shapes(ax_y, data)
    for ax in (ax_g, ax_y):
        for m in data.mounts:
            ax.axvline(m.x, color="0.82", linewidth=0.7, zorder=0)
        ax.grid(True, axis="y", alpha=0.3)
    if figure is None:
        fig.suptitle(f"{literal(data.machine)}: frame, bending modes and coupled modes", fontsize=10)
    # The frame last, on the final layout, so that its labels are spaced on the real axis width.
    settle(root(fig))
    _draw_frame(ax_frame, data)
    return root(fig)


def _draw_bending(ax: Axes, data: ModesData) -> None:
    """The free–free bending modes g_k(x), the nodes of g_1 and g at the rotor."""
    several = data.g.shape[1] > 1
    for k in range(data.g.shape[1]):
        name = f"g_{k + 1}" if several else "g"
        ax.plot(
            data.x,
            data.g[:, k],
            color=f"C{(k + 3) % 10}",
            linewidth=1.8 if k == 0 else 1.2,
            linestyle="-" if k == 0 else "--",
            label=f"{name}(x): free–free bending mode {k + 1}, p_c = {data.bending_hz[k]:.2f} Hz",
        )
    ax.axhline(0.0, color="0.6", linewidth=0.7)
    for n in data.nodes:
        ax.plot([n], [0.0], marker="o", markersize=4, color="k", linestyle="none")
        ax.annotate(f"node {n:.2f} m", (n, 0.0), xytext=(3, -11), textcoords="offset points", fontsize=_FONT)
    ax.plot(
        [data.rotor_x],
        [data.g_at_rotor],
        marker="v",
        color=BAND,
        markersize=6,
        linestyle="none",
        label=f"rotor at x_f = {data.rotor_x:g} m: g(x_f) = {data.g_at_rotor:.2f}",
    )
    ax.set_ylabel("g(x) [-]\n(max |g| = 1)")
    ax.set_ylim(-1.25, 1.25)
    ax.legend(fontsize=_FONT, loc="upper center", ncol=1 if several else 2, framealpha=0.9)
    ax.set_title("Free–free bending modes of the frame (shape functions of the reduced model)", fontsize=9, loc="left")


def _draw_shapes(ax: Axes, data: ModesData) -> None:
    """The coupled mode shapes y_j(x), each with its frequency and energy share."""
    for j in range(data.shapes.shape[1]):
        ax.plot(
            data.x,
            data.shapes[:, j],
            color=mode_colour(j),
            linewidth=1.6,
            label=f"{mode_label(j, data.names[j], data.frequencies_hz[j])}, {data.share[j]:.0%} {literal(data.names[j])}",
        )
    ax.axhline(0.0, color="0.6", linewidth=0.7)
    ax.set_ylim(-1.3, 1.3)
    ax.set_ylabel("y(x) [-]\n(max |y| = 1)")
    ax.set_xlabel("x along the frame [m]")
    ax.legend(fontsize=_FONT, loc="lower center", ncol=2 if data.shapes.shape[1] > 3 else 1, framealpha=0.9)
    ax.set_title("Coupled mode shapes on the mounts  y(x) = Σ g_k(x)·a_k + a_y + (x − x_c)·a_α", fontsize=9, loc="left")


# ----------------------------------------------------------------------------- the frame to scale


def _draw_frame(ax: Axes, data: ModesData) -> None:
    """Beam rectangle, springs to ground, mass dots sized by mass, load arrows, labels that do not overlap."""
    x0, x1 = float(data.stations[0]), float(data.stations[-1])
    length = x1 - x0
    ax.set_ylim(-1.55, 1.55)
    _draw_beam(ax, data, x0, length)
    _draw_mounts(ax, data, length)
    items = _draw_masses(ax, data)
    items += [_draw_load(ax, load, length) for load in data.loads]
    for (x, text, colour), row in zip(items, rows(ax, [(x, t) for x, t, _ in items], _FONT)):
        ax.annotate(
            text,
            (x, 0.9),
            xytext=(0, 2 + 10 * row),
            textcoords="offset points",
            fontsize=_FONT,
            ha="center",
            va="bottom",
            color=colour,
        )
    ax.set_yticks([])
    ax.tick_params(axis="x", which="both", bottom=False, labelbottom=False)
    for side in ("left", "right", "top", "bottom"):
        ax.spines[side].set_visible(False)
    ax.set_title(f"Frame to scale, {x0:g} … {x1:g} m (lumped masses: area ∝ mass)", fontsize=9, loc="left")


def _draw_beam(ax: Axes, data: ModesData, x0: float, length: float) -> None:
    """The beam as a rectangle from x0 [m] over ``length`` [m], its stations and the centre of mass."""
    from matplotlib.patches import Rectangle

    ax.add_patch(
        Rectangle((x0, -_HALF), length, 2 * _HALF, facecolor="#b9c4cf", edgecolor="#34495e", linewidth=1.0, zorder=2)
    )
    for s in data.stations[1:-1]:
        ax.plot([s, s], [-_HALF, _HALF], color="#7f8c8d", linewidth=0.4, zorder=3)
    ax.plot([data.centre_of_mass], [0.0], marker="+", markersize=8, markeredgewidth=1.4, color="k", zorder=5)
    ax.annotate(
        f"centre of mass x_c = {data.centre_of_mass:.2f} m",
        (data.centre_of_mass, 0.0),
        xytext=(6, 0),
        textcoords="offset points",
        fontsize=6.5,
        ha="left",
        va="center",
        zorder=5,
        color="k",
        bbox={"boxstyle": "square,pad=0.1", "facecolor": "#b9c4cf", "edgecolor": "none"},
    )


def _draw_mounts(ax: Axes, data: ModesData, length: float) -> None:
    """Each mount as a zigzag spring from the beam to the ground, with its name (and stiffness when they differ)."""
    w = 0.011 * length
    turns = 6
    ys = np.linspace(-_HALF, _GROUND, 2 * turns + 3)
    for m in data.mounts:
        xs = np.full(ys.shape, m.x)
        xs[1:-1:2] += w
        xs[2:-1:2] -= w
        xs[1], xs[-2] = m.x, m.x
        ax.plot(xs, ys, color="#2c3e50", linewidth=0.9, zorder=2)
        ax.plot([m.x - 1.6 * w, m.x + 1.6 * w], [_GROUND, _GROUND], color="#2c3e50", linewidth=1.4)
    ax.axhline(_GROUND, color="0.75", linewidth=0.6, zorder=0, xmin=0.02, xmax=0.98)
    same = len({(m.value, m.count) for m in data.mounts}) == 1
    labels = [literal(m.name) if same else f"{literal(m.name)}\n{kn_per_mm(m.value)} ×{m.count}" for m in data.mounts]
    placed = rows(ax, [(m.x, lab) for m, lab in zip(data.mounts, labels)], _FONT)
    for m, lab, row in zip(data.mounts, labels, placed):
        ax.annotate(
            lab,
            (m.x, _GROUND),
            xytext=(0, -4 - 10 * row * (2 if not same else 1)),
            textcoords="offset points",
            fontsize=_FONT,
            ha="center",
            va="top",
        )
    if data.mounts and same:
        _mount_note(ax, data.mounts)


def _mount_note(ax: Axes, mounts: tuple[Mark, ...]) -> None:
    """One line under the frame for mounts that are all alike: count, stiffness and loss factor."""
    m = mounts[0]
    damping = f", loss factor η = {m.loss_factor:g}" if len({v.loss_factor for v in mounts}) == 1 else ""
    ax.text(
        0.0,
        0.0,
        f"{len(mounts)} mount positions × {m.count}: {kn_per_mm(m.value)} each (dynamic){damping}",
        transform=ax.transAxes,
        fontsize=_FONT,
        color=GREY,
        va="bottom",
    )


def _draw_masses(ax: Axes, data: ModesData) -> list[tuple[float, str, str]]:
    """Lumped masses as dots on the beam, area ∝ mass; returns their labels (x [m], text, colour)."""
    items: list[tuple[float, str, str]] = []
    biggest = max([m.value for m in data.masses], default=1.0)
    for m in data.masses:
        size = 40.0 + 360.0 * m.value / biggest
        ax.scatter([m.x], [_HALF + 0.12], s=size, color="#566573", edgecolor="k", linewidth=0.6, zorder=4)
        items.append((m.x, f"{literal(m.name)} {m.value / 1e3:.3g} t", "k"))
    return items


def _draw_load(ax: Axes, load: Mark, length: float) -> tuple[float, str, str]:
    """A couple as a curved arrow, a force as a straight one; returns its label (x [m], text, colour)."""
    colour = BAND if load.kind == "unbalance" else FIXED
    if load.kind == "moment":
        from matplotlib.patches import FancyArrowPatch

        ax.add_patch(
            FancyArrowPatch(
                (load.x - 0.025 * length, 0.55),
                (load.x + 0.025 * length, 0.55),
                connectionstyle="arc3,rad=-0.9",
                arrowstyle="-|>",
                mutation_scale=9,
                color=colour,
                linewidth=1.2,
                zorder=4,
            )
        )
        return load.x, f"couple: {literal(load.name)}", colour
    ax.annotate(
        "",
        xy=(load.x, _HALF + 0.02),
        xytext=(load.x, 0.85),
        arrowprops={"arrowstyle": "-|>", "color": colour, "linewidth": 1.5},
        zorder=4,
    )
    what = "F0·sin ωt, " + literal(load.name) if load.kind == "unbalance" else "force: " + literal(load.name)
    return load.x, f"{what} (x = {load.x:g} m)", colour
