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
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from dgvib.analysis.result import ROTOR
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


def _legend_place(ax: Axes) -> str:
    return "best" if len(ax.lines) <= BEST_LEGEND_LINES else "upper left"


def draw_interference(data: InterferenceData, figure: Figure | SubFigure | None = None) -> Figure:
    """Campbell diagram: natural frequencies (horizontal), excitation lines, crossings; operating band shaded."""
    fig = target(figure, (11.0, 6.5))
    ax = fig.subplots()
    rpm = data.rpm
    _operating_band(ax, data.rated_rpm, data.separation, data.band_rpm)
    labels: list[Label] = []
    for j, (f, name) in enumerate(zip(data.natural_hz, data.names)):
        ax.plot(rpm, [f, f], color=mode_colour(j), linewidth=1.6)
        labels.append((f, mode_label(j, name, f), mode_colour(j)))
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
    ax.set_title("Interference (Campbell) diagram: natural frequencies vs excitations", fontsize=10, loc="left")
    ax.grid(True, alpha=0.25)
    ax.legend(fontsize=_FONT, loc=_legend_place(ax), framealpha=0.92)
    label_right(ax, labels, fontsize=_FONT)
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
    """Coupled natural frequencies vs the mount-stiffness factor s, with the excitations' keep-clear bands."""
    fig = target(figure, (11.0, 6.5))
    ax = fig.subplots()
    band_labels = _keep_clear_bands(ax, data)
    ax.axhline(
        data.isolation_hz,
        color="k",
        linestyle=(0, (4, 3)),
        linewidth=1.0,
        label=f"isolation: rigid-body modes below f_rotor / {data.isolation_ratio:g} = {data.isolation_hz:.2f} Hz",
    )
    one = _stiffness_curves(ax, data)
    _stiffness_axes(ax, data)
    ax.legend(fontsize=_FONT, loc=_legend_place(ax), framealpha=0.92)
    label_right(ax, band_labels, fontsize=_FONT)
    current = [float(f) for f in data.frequencies_hz[one]]
    label_right(
        ax,
        [(f, f"{f:.2f} Hz", mode_colour(j)) for j, f in enumerate(current)],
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


def _stiffness_curves(ax: Axes, data: StiffnessData) -> int:
    """One curve per coupled mode and this design (s = 1) marked; returns the row of s = 1."""
    for j in range(data.frequencies_hz.shape[1]):
        ax.plot(
            data.scale,
            data.frequencies_hz[:, j],
            color=mode_colour(j),
            linewidth=1.8,
            label=f"coupled {j + 1} ({literal(data.names[j])} at s = 1)",
        )
    one = int(np.argmin(np.abs(data.scale - 1.0)))
    ax.axvline(1.0, color="k", linewidth=1.0, label="s = 1: this design")
    ax.plot(
        np.full(data.frequencies_hz.shape[1], data.scale[one]),
        data.frequencies_hz[one],
        "o",
        color="k",
        markersize=5,
        linestyle="none",
    )
    return one


def _stiffness_axes(ax: Axes, data: StiffnessData) -> None:
    """Log axes with plain 1-2-5 tick labels, limits, titles; a kN/mm axis when every mount is alike."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    fmin = float(data.frequencies_hz.min())
    fmax = max(float(data.frequencies_hz.max()), *(b.high_hz for b in data.bands))
    ax.set_ylim(fmin / 1.3, fmax * 1.3)
    ax.set_xlim(float(data.scale[0]), float(data.scale[-1]))
    ax.set_xlabel("factor s on every mount stiffness [-]")
    ax.set_ylabel("natural frequency [Hz]")
    ax.set_title("Stiffness map: natural frequencies vs mount stiffness (frame unchanged)", fontsize=10, loc="left")
    ax.grid(True, which="both", alpha=0.25)
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    plain = FuncFormatter(lambda v, _: f"{v:g}")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(plain)
        axis.set_minor_formatter(NullFormatter())
    if data.mount_stiffness is not None:
        _stiffness_axis(ax, data.mount_stiffness, plain)


def _stiffness_axis(ax: Axes, mount_stiffness: float, plain: Formatter) -> None:
    """A top axis in kN/mm of one mount: s × ``mount_stiffness`` [N/m]."""
    from matplotlib.ticker import LogLocator, NullFormatter

    k0 = mount_stiffness / 1e6

    def to_stiffness(factor: Any) -> Any:
        return factor * k0

    def to_factor(stiffness: Any) -> Any:
        return stiffness / k0

    sec = ax.secondary_xaxis("top", functions=(to_stiffness, to_factor))
    sec.set_xlabel("dynamic stiffness of one mount [kN/mm]", fontsize=8)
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

    A spatial machine's rigid-body modes stand in a third column beside them, as tall as the four.
    """
    if data.rigid is None:
        fig = new_figure((21.0, 15.0))
        four: Figure | SubFigure = fig
    else:
        fig = new_figure((30.0, 15.0))
        four, side = np.asarray(fig.subfigures(1, 2, width_ratios=[21.0, 9.0], wspace=0.02), dtype=object).ravel()
        draw_rigid(data.rigid, side)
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
    """The four pictures as a four-page PDF (each at a readable size); a spatial machine's rigid-body modes fifth."""
    pages = [
        draw_modes(data.modes),
        draw_interference(data.interference),
        _draw_response_or_note(data),
        draw_stiffness(data.stiffness),
    ]
    if data.rigid is not None:
        pages.append(draw_rigid(data.rigid))
    return pdf_pages(pages)


def svgs(data: Pictures) -> dict[str, str]:
    """Every picture as an inline ``<svg>`` element, by key of :data:`dgvib.report.html.PICTURES`, and "rigid".

    A response that could not be computed is left out (the page gives the reason); "rigid", the
    rigid-body modes, is there for a spatial machine only.
    """
    figures: dict[str, Figure | None] = {
        "modes": draw_modes(data.modes),
        "response": draw_response(data.response) if data.response is not None else None,
        "interference": draw_interference(data.interference),
        "stiffness": draw_stiffness(data.stiffness),
        "rigid": draw_rigid(data.rigid) if data.rigid is not None else None,
    }
    return {key: to_svg(fig, f"dgvib-{key}") for key, fig in figures.items() if fig is not None}
