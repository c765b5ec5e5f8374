"""The design-review pictures drawn with matplotlib: mode shapes, run-up response, Campbell diagram, stiffness map,
and the rigid-body modes of a spatial machine (:mod:`dgvib.plot.rigid`).

Every ``draw_*`` turns one data object of :mod:`dgvib.analysis.pictures` into a
matplotlib :class:`~matplotlib.figure.Figure` and starts no analysis: the
data, and the analysis behind it, come from the caller. matplotlib is
imported inside the drawing functions only, with the Agg canvas and no pyplot
state, so ``import dgvib.plot.figures`` needs no matplotlib and no display.

The data are in SI units (speeds in rpm); the pictures show amplitudes in µm.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Literal, cast

import numpy as np

from dgvib.analysis.result import ROTOR
from dgvib.plot.elastic import draw_elastic
from dgvib.plot.layout import Label, label_right, new_figure, root, settle, spread, target, x_fraction
from dgvib.plot.modes import draw_modes
from dgvib.plot.output import DPI, FORMATS, pdf_pages, to_bytes, to_svg, without_dates
from dgvib.plot.rigid import draw_rigid
from dgvib.plot.style import BAND, BAND_ALPHA, FIXED, GREY, literal, mode_colour, mode_label, um

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure
    from matplotlib.ticker import Formatter

    from dgvib.analysis.pictures import (
        FloatArray,
        InterferenceData,
        PictureData,
        Pictures,
        ResponseData,
        StiffnessData,
    )

__all__ = [
    "DPI",
    "FORMATS",
    "draw",
    "draw_all",
    "draw_interference",
    "draw_modes",
    "draw_no_response",
    "draw_response",
    "draw_rigid",
    "draw_elastic",
    "draw_stiffness",
    "render",
    "svgs",
    "to_bytes",
    "to_svg",
    "without_dates",
]

_FONT = 7.5
_UM = 1e6  # m -> µm: the pictures show amplitudes in µm


def _operating_band(ax: Axes, rated_rpm: float, separation: float, band_rpm: tuple[float, float]) -> None:
    """The operating band rated·(1 ± separation) shaded, and the rated speed as a line (speeds in rpm)."""
    lo, hi = band_rpm
    ax.axvspan(
        lo,
        hi,
        color=BAND,
        alpha=BAND_ALPHA,
        linewidth=0,
        label=f"operating band {rated_rpm:.0f} rpm ± {separation:.0%}",
    )
    ax.axvline(rated_rpm, color=BAND, linewidth=1.4, label=f"rated speed {rated_rpm:.0f} rpm")


# ----------------------------------------------------------------------------- response


def draw_response(data: ResponseData, figure: Figure | SubFigure | None = None, *, locations: bool = True) -> Figure:
    """Largest frame amplitude [µm r.m.s.] vs shaft speed, natural frequencies at 60·f, the operating band, peaks.

    ``locations``: also draw the curve of every mount and frame end.
    """
    fig = target(figure, (11.0, 5.8))
    ax = fig.subplots()
    _operating_band(ax, data.rated_rpm, data.separation, data.band_rpm)
    largest_um = data.largest * _UM
    ax.plot(data.rpm, largest_um, color="k", linewidth=2.0, label="largest along the frame", zorder=4)
    if locations:
        per_location_um = data.per_location * _UM
        for i in range(per_location_um.shape[1]):
            ax.plot(
                data.rpm,
                per_location_um[:, i],
                color="0.55",
                linewidth=0.6,
                alpha=0.7,
                label="each mount and frame end" if i == 0 else None,
            )
    beyond = _natural_speeds(ax, data)
    _response_axes(ax, data, largest_um)
    note = f"loads: {', '.join(literal(h) for h in data.harmonics)}"
    if beyond:
        note += "; above the range: " + "; ".join(beyond)
    ax.text(0.0, -0.13, note, transform=ax.transAxes, fontsize=_FONT, color=GREY, va="top", wrap=True)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=_FONT, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    if figure is None:
        fig.suptitle(literal(data.machine), fontsize=10)
    _peak_labels(ax, data)  # last: spaced on the final layout
    return root(fig)


def _natural_speeds(ax: Axes, data: ResponseData) -> list[str]:
    """A dashed line at 60·f for each natural frequency in the speed range; the others as text for a note."""
    top = float(data.rpm[-1])
    beyond = []
    for j, (f, n, name) in enumerate(zip(data.natural_hz, data.natural_rpm, data.mode_names)):
        if data.rpm[0] <= n <= top:
            ax.axvline(
                n,
                color=mode_colour(j),
                linestyle="--",
                linewidth=1.0,
                label=f"{literal(name)}: {f:.2f} Hz, 1× at {n:.0f} rpm",
            )
        else:
            beyond.append(f"{literal(name)} {f:.2f} Hz (1× at {n:.0f} rpm)")
    return beyond


def _response_axes(ax: Axes, data: ResponseData, largest_um: FloatArray) -> None:
    """Log scale and limits [µm], the peaks and the amplitude at rated speed, axis labels and title."""
    top = float(data.rpm[-1])
    ax.set_yscale("log")
    positive = largest_um[largest_um > 0]
    if positive.size:
        peak = float(positive.max())
        ax.set_ylim(max(float(positive.min()), peak * 1e-3) * 0.8, peak * 4.0)
    ax.set_xlim(float(data.rpm[0]), top)
    for p in data.peaks:
        ax.plot([p.rpm], [p.amplitude * _UM], marker="o", color="k", markersize=5, linestyle="none", zorder=5)
    if data.rpm[0] <= data.rated_rpm <= top:
        at_rated_um = data.at_rated * _UM
        ax.plot(
            [data.rated_rpm],
            [at_rated_um],
            marker="D",
            color=BAND,
            markersize=6,
            markeredgecolor="k",
            linestyle="none",
            zorder=6,
            label=f"at rated speed: {um(at_rated_um)} r.m.s.",
        )
    ax.set_xlabel("shaft speed [rpm]")
    ax.set_ylabel("displacement [µm r.m.s.]\n(overall over all harmonic loads)")
    ax.set_title("Run-up response: largest frame displacement vs shaft speed", fontsize=10, loc="left")


def _peak_labels(ax: Axes, data: ResponseData) -> None:
    """Label every peak with its speed, amplitude and mode, spread horizontally so labels do not collide."""
    if not data.peaks:
        return
    fig = root(ax.figure)
    settle(fig)
    width_pt = ax.get_window_extent().width * 72.0 / fig.dpi
    xlo, xhi = ax.get_xlim()
    targets = [(p.rpm - xlo) / (xhi - xlo) for p in data.peaks]
    texts = []
    for p in data.peaks:
        load = "" if p.harmonic == ROTOR else f"\n{literal(p.harmonic)}"
        texts.append(f"{p.rpm:.0f} rpm, {um(p.amplitude * _UM)} r.m.s.\n{literal(p.mode)}{load}")
    from matplotlib.text import Text

    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    widest = max(Text(0, 0, t, fontsize=_FONT, figure=fig).get_window_extent(renderer).width for t in texts)
    gap = (widest * 72.0 / fig.dpi + 16.0) / max(width_pt, 1.0)
    rows = 1 if gap * len(texts) <= 0.9 else 2  # two staggered rows when one does not fit
    placed = spread(targets, gap / rows, gap / 2, 1.0 - gap / 2)
    order = sorted(range(len(texts)), key=lambda i: placed[i])
    height = {i: 0.97 - 0.17 * (k % rows) for k, i in enumerate(order)}
    for i, (p, text, xf) in enumerate(zip(data.peaks, texts, placed)):
        ax.annotate(
            text,
            xy=(p.rpm, p.amplitude * _UM),
            xytext=(xf, height[i]),
            textcoords="axes fraction",
            fontsize=_FONT,
            ha="center",
            va="top",
            bbox={"boxstyle": "round,pad=0.25", "facecolor": "white", "edgecolor": "0.6", "linewidth": 0.6},
            arrowprops={"arrowstyle": "-", "color": "0.4", "linewidth": 0.6, "shrinkB": 3},
        )


def draw_no_response(message: str, figure: Figure | SubFigure | None = None) -> Figure:
    """The response panel when there is no finite response to draw (undamped mounts): ``message`` says why."""
    fig = target(figure, (11.0, 5.8))
    ax = fig.subplots()
    ax.set_axis_off()
    import textwrap

    ax.text(
        0.5,
        0.5,
        textwrap.fill("No run-up response: " + literal(message), 70),
        ha="center",
        va="center",
        fontsize=9,
        transform=ax.transAxes,
    )
    return root(fig)


# ----------------------------------------------------------------------------- interference


#: Lines beyond which a legend goes to a fixed corner: matplotlib's "best" weighs every point of
#: every line, seconds for a file with dozens of loads.
BEST_LEGEND_LINES = 24


def _legend_place(ax: Axes) -> Literal["best", "upper left"]:
    return "best" if len(ax.lines) <= BEST_LEGEND_LINES else "upper left"


#: Colours of the spatial model's bending modes; its six rigid-body modes take the rigid-body picture's.
SPATIAL_BENDING_COLOURS = ("C6", "C8", "C9", "#393b79", "#8c6d31", "#843c39", "#637939", "#7b4173")
#: The vertical-plane model's curves where the spatial model's are drawn in colour.
PLANE_COLOUR = "0.55"


def natural_colour(rigid_count: int, j: int) -> str:
    """Colour of natural frequency ``j`` (from 0) of a list whose first ``rigid_count`` are rigid-body modes.

    In the vertical plane (0) the coupled mode's colour of every picture; in space the rigid-body
    modes take the rigid-body picture's colours and the bending modes :data:`SPATIAL_BENDING_COLOURS`.
    """
    if j < rigid_count or rigid_count == 0:
        return mode_colour(j)
    return SPATIAL_BENDING_COLOURS[(j - rigid_count) % len(SPATIAL_BENDING_COLOURS)]


def natural_name(rigid_count: int, j: int, name: str) -> str:
    """The name of natural frequency ``j`` (from 0; the first ``rigid_count`` are rigid-body modes) in the
    words of the checks: "coupled 3 (bending)", in space "rigid-body mode 6 (roll)" and "spatial coupled
    mode 7 (bending 1)"."""
    if rigid_count == 0:
        return f"coupled {j + 1} ({literal(name)})"
    kind = "rigid-body mode" if j < rigid_count else "spatial coupled mode"
    return f"{kind} {j + 1} ({literal(name)})"


def natural_label(rigid_count: int, j: int, name: str, f: float) -> str:
    """Label of natural frequency ``j`` at ``f`` [Hz] (:func:`natural_name`; :func:`mode_label` in the plane)."""
    return mode_label(j, name, f) if rigid_count == 0 else f"{natural_name(rigid_count, j, name)}, {f:.2f} Hz"


#: Title of the Campbell diagram in the vertical plane (False) and in space (True).
_INTERFERENCE_TITLES = {
    False: "Interference (Campbell) diagram: natural frequencies vs excitations",
    True: "Interference (Campbell) diagram in space: natural frequencies vs excitations\n"
    "the spatial model's rigid-body modes and the frame's (S301–S306, S310–S312) replace the vertical-plane coupled modes",
}


def draw_interference(data: InterferenceData, figure: Figure | SubFigure | None = None) -> Figure:
    """Campbell diagram: natural frequencies (horizontal), excitation lines, crossings; operating band shaded."""
    fig = target(figure, (11.0, 6.5))
    ax = fig.subplots()
    rpm = data.rpm
    _operating_band(ax, data.rated_rpm, data.separation, data.band_rpm)
    labels: list[Label] = []
    for j, (f, name) in enumerate(zip(data.natural_hz, data.names)):
        colour = natural_colour(data.rigid_count, j)
        ax.plot(rpm, [f, f], color=colour, linewidth=1.6)
        labels.append((f, natural_label(data.rigid_count, j, name, f), colour))
    labels += _excitation_lines(ax, data)
    _crossings(ax, data)
    ytop = 1.15 * _highest_line(data)
    if data.next_full_fe_hz < ytop:
        ax.plot(rpm, [data.next_full_fe_hz] * 2, color=GREY, linewidth=1.0, linestyle=":")
        labels.append(
            (data.next_full_fe_hz, f"full FE mode outside the reduced model, {data.next_full_fe_hz:.1f} Hz", GREY)
        )
    ax.set_xlim(float(rpm[0]), float(rpm[-1]))
    ax.set_ylim(0.0, ytop)
    ax.set_xlabel("shaft speed [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(_INTERFERENCE_TITLES[data.spatial], fontsize=10, loc="left")
    ax.grid(True, alpha=0.25)
    ax.legend(fontsize=_FONT, loc=_legend_place(ax), framealpha=0.92)
    # Highest first, each on a white box in space: the leader lines of the higher labels, which
    # cross the lower ones when a cluster of rigid-body modes is spread upward, pass under them.
    label_right(ax, sorted(labels, key=lambda lab: -lab[0]), fontsize=_FONT, boxed=data.spatial)
    if figure is None:
        fig.suptitle(literal(data.machine), fontsize=10)
    return root(fig)


def _excitation_lines(ax: Axes, data: InterferenceData) -> list[Label]:
    """The order lines (in the legend) and fixed frequencies (labelled at the right, returned)."""
    labels: list[Label] = []
    styles = ["-", "--", "-.", ":"]
    for i, line in enumerate(data.lines):
        style = styles[i % len(styles)]
        if line.order is None:
            f = float(line.frequency_hz or 0.0)
            ax.plot(data.rpm, line.at(data.rpm), color=FIXED, linewidth=1.2, linestyle=(0, (6, 2, 1, 2, 1, 2)))
            labels.append((f, f"{literal(line.name)}: {f:g} Hz (fixed)", FIXED))
        else:
            ax.plot(
                data.rpm,
                line.at(data.rpm),
                color="k",
                linewidth=1.0,
                linestyle=style,
                label=f"{line.order:g}×: {literal(line.name)}",
            )
    return labels


def _crossings(ax: Axes, data: InterferenceData) -> None:
    """Crossings as dots; those in the operating band large, red and explained."""
    outside = [c for c in data.crossings if not c.in_band]
    ax.plot(
        [c.rpm for c in outside],
        [c.natural_hz for c in outside],
        "o",
        color="k",
        markersize=5,
        linestyle="none",
        label="crossing outside the operating band",
    )
    danger = [c for c in data.crossings if c.in_band]
    ax.plot(
        [c.rpm for c in danger],
        [c.natural_hz for c in danger],
        "o",
        color=BAND,
        markersize=11,
        markeredgecolor="k",
        linestyle="none",
        label="crossing IN the operating band (resonance)" if danger else "crossing in the operating band: none",
    )
    for k, c in enumerate(danger):
        ax.annotate(
            f"{literal(c.mode)} {c.natural_hz:.2f} Hz meets {c.order:g}× at {c.rpm:.0f} rpm\n"
            f"({c.rpm / data.rated_rpm - 1.0:+.1%} of rated; ±{data.separation:.0%} required)",
            (c.rpm, c.natural_hz),
            xytext=(-12, 22 + 26 * k),
            textcoords="offset points",
            fontsize=8,
            color=BAND,
            fontweight="bold",
            ha="right",
            va="bottom",
            bbox={"boxstyle": "round,pad=0.25", "facecolor": "white", "edgecolor": BAND, "linewidth": 0.8},
            arrowprops={"arrowstyle": "-", "color": BAND, "linewidth": 0.8},
        )


def _highest_line(data: InterferenceData) -> float:
    """The highest natural frequency, fixed frequency or order line at rated speed. [Hz]"""
    return max(
        [
            *data.natural_hz,
            *(line.frequency_hz or 0.0 for line in data.lines if line.order is None),
            *(float(line.at(np.array([data.rated_rpm]))[0]) for line in data.lines if line.order is not None),
        ]
    )


# ----------------------------------------------------------------------------- stiffness map


def draw_stiffness(data: StiffnessData, figure: Figure | SubFigure | None = None) -> Figure:
    """Natural frequencies vs the mount-stiffness factor s, with the excitations' keep-clear bands.

    In the vertical plane the coupled modes; in space the six rigid-body modes and the spatial
    bending modes in colour, the vertical-plane model's coupled modes thin, dashed and grey.
    """
    fig = target(figure, (11.0, 7.5 if data.spatial else 6.5))
    ax = fig.subplots()
    band_labels = _keep_clear_bands(ax, data)
    isolation = ax.axhline(
        data.isolation_hz,
        color="k",
        linestyle=(0, (4, 3)),
        linewidth=1.0,
        label=f"isolation: rigid-body modes below f_rotor / {data.isolation_ratio:g} = {data.isolation_hz:.2f} Hz",
    )
    one, handles, values = _stiffness_curves(ax, data)
    _stiffness_axes(ax, data)
    # In space a dozen curves: the legend below the axes, off them.
    place: dict[str, Any] = (
        {"loc": "upper center", "bbox_to_anchor": (0.5, -0.09), "ncol": 2}
        if data.spatial
        else {"loc": _legend_place(ax)}
    )
    ax.legend(handles=[isolation, *handles], fontsize=_FONT, framealpha=0.92, **place)
    label_right(ax, band_labels, fontsize=_FONT)
    label_right(
        ax,
        [(f, f"{f:.2f} Hz", colour) for f, colour in values],
        fontsize=_FONT,
        at=x_fraction(ax, 1.0),
        offset=-0.02,
        lift=1.0,
        boxed=True,
    )
    if figure is None:
        fig.suptitle(literal(data.machine), fontsize=10)
    return root(fig)


def _keep_clear_bands(ax: Axes, data: StiffnessData) -> list[Label]:
    """Each excitation's band f_e·(1 ± separation) shaded, in its own tint; returns their labels."""
    tints = ["#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"]
    labels: list[Label] = []
    for i, b in enumerate(data.bands):
        colour = tints[i % len(tints)]
        ax.axhspan(b.low_hz, b.high_hz, color=colour, alpha=0.13, linewidth=0)
        ax.axhline(b.frequency_hz, color=colour, linewidth=0.8, alpha=0.8)
        labels.append((b.frequency_hz, f"{literal(b.name)} {b.frequency_hz:.3g} Hz ± {data.separation:.0%}", colour))
    return labels


def _stiffness_curves(ax: Axes, data: StiffnessData) -> tuple[int, list[Any], list[tuple[float, str]]]:
    """One curve per mode and this design (s = 1) marked.

    Returns the row of s = 1, the legend's handles and the (frequency at s = 1 [Hz], colour) of
    every curve drawn in colour.
    """
    one = int(np.argmin(np.abs(data.scale - 1.0)))
    plane = []
    for j in range(data.frequencies_hz.shape[1]):
        style: dict[str, Any] = (
            {"color": PLANE_COLOUR, "linewidth": 0.9, "linestyle": "--"}
            if data.spatial
            else {"color": mode_colour(j), "linewidth": 1.8}
        )
        (line,) = ax.plot(
            data.scale, data.frequencies_hz[:, j], label=f"coupled {j + 1} ({literal(data.names[j])} at s = 1)", **style
        )
        plane.append(line)
    curves = (
        _spatial_curves(ax, data) if data.spatial else [(ln, data.frequencies_hz[:, j]) for j, ln in enumerate(plane)]
    )
    handles = [line for line, _ in curves]
    if data.spatial:
        from matplotlib.lines import Line2D

        at_one = ", ".join(f"{f:.2f}" for f in data.frequencies_hz[one])
        label = f"vertical-plane model, coupled 1–{len(plane)}:\n{at_one} Hz at s = 1"
        handles.append(Line2D([], [], color=PLANE_COLOUR, linewidth=0.9, linestyle="--", label=label))
    handles.append(ax.axvline(1.0, color="k", linewidth=1.0, label="s = 1: this design"))
    values = [(float(f[one]), str(line.get_color())) for line, f in curves]
    ax.plot(
        np.full(len(values), data.scale[one]),
        [f for f, _ in values],
        "o",
        color="k",
        markersize=5,
        linestyle="none",
    )
    return one, handles, values


def _spatial_curves(ax: Axes, data: StiffnessData) -> list[tuple[Any, FloatArray]]:
    """The six rigid-body modes and the spatial bending modes (7 on) vs s; (line, frequencies [Hz]) each."""
    rigid = np.asarray(data.rigid_body_hz)
    coupled = np.asarray(data.spatial_hz)
    columns = [(rigid[:, k], data.rigid_body_names[k], "") for k in range(rigid.shape[1])]
    columns += [(coupled[:, j], data.spatial_names[j], " at s = 1") for j in range(rigid.shape[1], coupled.shape[1])]
    out = []
    for j, (f, name, when) in enumerate(columns):
        (line,) = ax.plot(
            data.scale,
            f,
            color=natural_colour(rigid.shape[1], j),
            linewidth=1.8,
            label=natural_name(rigid.shape[1], j, f"{name}{when}"),
        )
        out.append((line, f))
    return out


def _drawn_hz(data: StiffnessData) -> list[FloatArray]:
    """Every drawn frequency curve's values [Hz]: the vertical plane's, and in space the spatial model's."""
    return [data.frequencies_hz, *(a for a in (data.rigid_body_hz, data.spatial_hz) if a is not None)]


#: Title and x label of the stiffness map in the vertical plane (False) and in space (True).
_STIFFNESS_TEXT = {
    False: (
        "Stiffness map: natural frequencies vs mount stiffness (frame unchanged)",
        "factor s on every mount stiffness [-]",
    ),
    True: (
        "Stiffness map in space: natural frequencies vs mount stiffness (frame unchanged)\n"
        "the spatial model's rigid-body modes and the frame's (I201–I206, S301–S306, S310–S312) in colour; "
        "grey dashed: the vertical-plane model",
        "factor s on every mount's three stiffnesses (vertical, lateral, longitudinal) [-]",
    ),
}


def _stiffness_axes(ax: Axes, data: StiffnessData) -> None:
    """Log axes with plain 1-2-5 tick labels, limits, titles; a kN/mm axis when every mount is alike."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    drawn = _drawn_hz(data)
    fmin = min(float(a.min()) for a in drawn)
    fmax = max(*(float(a.max()) for a in drawn), *(b.high_hz for b in data.bands))
    ax.set_ylim(fmin / 1.3, fmax * 1.3)
    ax.set_xlim(float(data.scale[0]), float(data.scale[-1]))
    title, xlabel = _STIFFNESS_TEXT[data.spatial]
    ax.set_xlabel(xlabel)
    ax.set_ylabel("natural frequency [Hz]")
    ax.set_title(title, fontsize=10, loc="left")
    ax.grid(True, which="both", alpha=0.25)
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    plain = FuncFormatter(lambda v, _: f"{v:g}")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(plain)
        axis.set_minor_formatter(NullFormatter())
    if data.mount_stiffness is not None:
        _stiffness_axis(ax, data.mount_stiffness, plain, vertical=data.spatial)


def _stiffness_axis(ax: Axes, mount_stiffness: float, plain: Formatter, *, vertical: bool = False) -> None:
    """A top axis in kN/mm of one mount: s × ``mount_stiffness`` [N/m] (``vertical``: named the vertical one)."""
    from matplotlib.ticker import LogLocator, NullFormatter

    k0 = mount_stiffness / 1e6

    def to_stiffness(factor: Any) -> Any:
        return factor * k0

    def to_factor(stiffness: Any) -> Any:
        return stiffness / k0

    sec = ax.secondary_xaxis("top", functions=(to_stiffness, to_factor))
    which = "vertical dynamic stiffness of one mount [kN/mm], the lateral and longitudinal in proportion"
    sec.set_xlabel(which if vertical else "dynamic stiffness of one mount [kN/mm]", fontsize=8)
    sec.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    sec.xaxis.set_major_formatter(plain)
    sec.xaxis.set_minor_formatter(NullFormatter())
    sec.tick_params(labelsize=8)


# ----------------------------------------------------------------------------- all together, files


def _draw_response_or_note(data: Pictures, figure: Figure | SubFigure | None = None) -> Figure:
    if data.response is not None:
        return draw_response(data.response, figure)
    return draw_no_response(data.response_note, figure)


def draw_all(data: Pictures) -> Figure:
    """One figure with all four pictures (2 × 2); a note in place of a response that could not be computed.

    A spatial machine's rigid-body modes and its elastic modes stand in columns beside them, as tall as the four.
    """
    sides = [
        (draw, part, width)
        for draw, part, width in ((draw_rigid, data.rigid, 9.0), (draw_elastic, data.elastic, 11.0))
        if part is not None
    ]
    if not sides:
        fig = new_figure((21.0, 15.0))
        four: Figure | SubFigure = fig
    else:
        ratios = [21.0, *(width for _, _, width in sides)]
        fig = new_figure((sum(ratios), 15.0))
        columns = np.asarray(fig.subfigures(1, len(ratios), width_ratios=ratios, wspace=0.02), dtype=object).ravel()
        four = columns[0]
        for (draw, part, _), column in zip(sides, columns[1:]):
            draw(part, column)  # type: ignore[arg-type]  # each draw gets its own part (the pairs above)
    a, b, c, d = np.asarray(four.subfigures(2, 2, hspace=0.02, wspace=0.02), dtype=object).ravel()
    draw_modes(data.modes, a)
    draw_interference(data.interference, b)
    _draw_response_or_note(data, c)
    draw_stiffness(data.stiffness, d)
    fig.suptitle(f"{literal(data.modes.machine)}: design review pictures", fontsize=12)
    return fig


#: The drawing function of each picture, by the data's ``picture`` tag.
_DRAW: dict[str, Callable[[Any], Figure]] = {
    "modes": draw_modes,
    "response": draw_response,
    "interference": draw_interference,
    "stiffness": draw_stiffness,
    "rigid": draw_rigid,
    "elastic": draw_elastic,
    "all": draw_all,
}


def draw(data: PictureData) -> Figure:
    """The figure of any picture's data (:func:`dgvib.analysis.pictures.picture`); :class:`Pictures`: all of them.

    Raises
    ------
    TypeError
        For anything that is not a picture's data.
    """
    drawer = _DRAW.get(getattr(type(data), "picture", ""))
    if drawer is None:
        raise TypeError(f"not the data of a picture: {type(data).__name__}")
    return drawer(data)


def render(data: PictureData, fmt: str) -> bytes:
    """A picture as PNG, SVG or PDF bytes; :class:`Pictures` as PDF is one page per picture.

    Raises
    ------
    ValueError
        For a format other than :data:`FORMATS`.
    """
    if data.picture == "all" and fmt == "pdf":
        return _pages(cast("Pictures", data))
    return to_bytes(draw(data), fmt)


def _pages(data: Pictures) -> bytes:
    """The four pictures as a four-page PDF (each at a readable size); a spatial machine's rigid-body modes fifth
    and its elastic modes sixth."""
    pages = [
        draw_modes(data.modes),
        draw_interference(data.interference),
        _draw_response_or_note(data),
        draw_stiffness(data.stiffness),
    ]
    if data.rigid is not None:
        pages.append(draw_rigid(data.rigid))
    if data.elastic is not None:
        pages.append(draw_elastic(data.elastic))
    return pdf_pages(pages)


def svgs(data: Pictures) -> dict[str, str]:
    """Every picture as an inline ``<svg>`` element, by key of :data:`dgvib.report.html.PICTURES`, "rigid" and
    "elastic".

    A response that could not be computed is left out (the page gives the reason); "rigid", the
    rigid-body modes, and "elastic", the frame's modes in space, are there for a spatial machine only.
    """
    figures: dict[str, Figure | None] = {
        "modes": draw_modes(data.modes),
        "response": draw_response(data.response) if data.response is not None else None,
        "interference": draw_interference(data.interference),
        "stiffness": draw_stiffness(data.stiffness),
        "rigid": draw_rigid(data.rigid) if data.rigid is not None else None,
        "elastic": draw_elastic(data.elastic) if data.elastic is not None else None,
    }
    return {key: to_svg(fig, f"dgvib-{key}") for key, fig in figures.items() if fig is not None}
