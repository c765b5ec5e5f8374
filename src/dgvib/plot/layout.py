"""Figures on an Agg canvas and labels that do not overlap.

matplotlib is imported inside the functions only, so importing this module
needs neither matplotlib nor a display.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

#: A label beside a plot: (height in data units, text, colour).
Label = tuple[float, str, str]


def new_figure(size: tuple[float, float]) -> Figure:
    """A Figure of ``size`` [inch] on an Agg canvas (no pyplot, no display), laid out by constrained layout."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained", dpi=100)
    FigureCanvasAgg(fig)
    return fig


def target(figure: Figure | SubFigure | None, size: tuple[float, float]) -> Figure | SubFigure:
    """Where to draw: the given (sub)figure, else a new figure of ``size`` [inch]."""
    return figure if figure is not None else new_figure(size)


def settle(fig: Figure) -> None:
    """Lay ``fig`` out without rendering it, so labels can be spaced on the final axes.

    A crowded figure (dozens of loads) makes constrained layout give up for one pass with a
    UserWarning; the figure is still drawn, so the warning is not the user's to read.
    """
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="constrained_layout not applied", category=UserWarning)
        fig.draw_without_rendering()


def root(fig: Figure | SubFigure) -> Figure:
    """The top-level Figure of a (sub)figure."""
    top = fig
    while getattr(top, "figure", top) is not top:
        top = top.figure  # type: ignore[assignment]
    return top  # type: ignore[return-value]


def spread(targets: Sequence[float], gap: float, low: float = 0.0, high: float = 1.0) -> list[float]:
    """Positions near ``targets`` at least ``gap`` apart within [low, high] (label de-overlap, 1-D).

    Clusters of labels that would collide are centred on their targets' mean.
    """
    if not targets:
        return []
    order = sorted(range(len(targets)), key=lambda i: targets[i])
    clusters: list[list[int]] = []
    centres: list[float] = []
    for i in order:
        clusters.append([i])
        centres.append(targets[i])
        while len(clusters) > 1:
            a, b = clusters[-2], clusters[-1]
            top_a = centres[-2] + (len(a) - 1) * gap / 2
            bottom_b = centres[-1] - (len(b) - 1) * gap / 2
            if bottom_b - top_a >= gap:
                break
            merged = a + b
            clusters[-2:] = [merged]
            centres[-2:] = [float(np.mean([targets[k] for k in merged]))]
    out = [0.0] * len(targets)
    for members, centre in zip(clusters, centres):
        start = centre - (len(members) - 1) * gap / 2
        for k, i in enumerate(members):
            out[i] = start + k * gap
    # Keep inside the range: shift everything that sticks out, then re-separate.
    shift_low = max(0.0, low - min(out))
    shift_high = min(0.0, high - max(out))
    return [v + shift_low + shift_high for v in out]


def label_right(
    ax: Axes,
    labels: Sequence[Label],
    *,
    fontsize: float = 8.0,
    at: float = 1.0,
    offset: float = 0.03,
    lift: float = 0.0,
    boxed: bool = False,
) -> None:
    """Labels (height, text, colour) beside ``at`` (axes fraction; left of it for a negative ``offset``).

    Spread so they do not overlap, with leader lines; ``lift`` raises them by
    that many line heights, ``boxed`` puts them on a white box. ``fontsize`` [pt].
    """
    if not labels:
        return
    fig = root(ax.figure)
    settle(fig)  # final limits and layout, so the spacing is right
    height_pt = ax.get_window_extent().height * 72.0 / fig.dpi
    x_left = ax.get_xlim()[0]
    frac = [float(ax.transAxes.inverted().transform(ax.transData.transform((x_left, y)))[1]) for y, _, _ in labels]
    gap = 1.25 * fontsize / max(height_pt, 1.0)
    placed = spread([f + lift * gap for f in frac], gap, 0.0, 1.0)
    box = {"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.85} if boxed else None
    for y0, y1, (_, text, colour) in zip(frac, placed, labels):
        ax.annotate(
            text,
            xy=(at, y0),
            xycoords="axes fraction",
            xytext=(at + offset, y1),
            textcoords="axes fraction",
            fontsize=fontsize,
            color=colour,
            va="center",
            ha="left" if offset >= 0 else "right",
            annotation_clip=False,
            bbox=box,
            arrowprops={"arrowstyle": "-", "color": colour, "linewidth": 0.6, "shrinkA": 0, "shrinkB": 0},
        )


def x_fraction(ax: Axes, x: float) -> float:
    """Axes fraction of data position x (any scale)."""
    return float(ax.transAxes.inverted().transform(ax.transData.transform((x, ax.get_ylim()[0])))[0])


def rows(ax: Axes, items: Sequence[tuple[float, str]], fontsize: float, pad_px: float = 6.0) -> list[int]:
    """Row of each label (x in data units, text) so that labels in one row do not overlap (greedy).

    ``fontsize`` [pt], ``pad_px``: space kept on each side of a label [pixel].
    """
    fig = root(ax.figure)
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    from matplotlib.text import Text

    spans: list[tuple[float, float]] = []
    for x, label in items:
        t = Text(0, 0, label, fontsize=fontsize, figure=fig)
        w = t.get_window_extent(renderer).width
        cx = float(ax.transData.transform((x, 0.0))[0])
        spans.append((cx - w / 2 - pad_px, cx + w / 2 + pad_px))
    taken: list[list[tuple[float, float]]] = []
    out = [0] * len(items)
    for i in sorted(range(len(items)), key=lambda i: items[i][0]):
        lo, hi = spans[i]
        for k, row in enumerate(taken):
            if all(hi <= a or lo >= b for a, b in row):
                row.append((lo, hi))
                out[i] = k
                break
        else:
            taken.append([(lo, hi)])
            out[i] = len(taken) - 1
    return out
