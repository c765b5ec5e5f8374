"""The design-review pictures: mode shapes, run-up response, Campbell diagram, stiffness map.

Each picture is two functions: a pure one that computes the arrays to plot as a
small frozen dataclass (``*_data``; tested against the analysis), and a
``draw_*`` that turns that data into a matplotlib :class:`~matplotlib.figure.Figure`.
matplotlib is imported inside the drawing functions only, with the Agg canvas
and no pyplot state, so ``import dgvib.plot.figures`` needs no matplotlib and no display.

Units in the data are the plotted ones and say so in their names (``_hz``,
``_um``, ``rpm``); positions are file coordinates [m]. Amplitudes of the
response are overall r.m.s. over every harmonic load (:mod:`dgvib.analysis.runup`).
"""

from __future__ import annotations

import io
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from dgvib.analysis.result import ROTOR, Result
from dgvib.errors import ModelError
from dgvib.io.machine import Machine
from dgvib.model.mounted import MountedSet, mounted_set
from dgvib.physics import reduced

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

    from dgvib.analysis.runup import Sweep

FloatArray = NDArray[np.float64]
Kind = Literal["modes", "response", "interference", "stiffness", "all"]
KINDS: tuple[str, ...] = ("modes", "response", "interference", "stiffness", "all")
FORMATS: tuple[str, ...] = ("png", "svg", "pdf")

#: Points along the frame for the mode shapes (FE nodes are added). [-]
MODE_POINTS = 401
#: Shaft speeds of the drawn response curve (peaks are searched finer by the sweep). [-]
SWEEP_POINTS = 361
#: Top of the Campbell diagram's speed axis, as a multiple of the rated speed. [-]
CAMPBELL_TOP = 1.25
#: Mount-stiffness factors of the stiffness map: 0.1 … 10, log-spaced, and exactly 1. [-]
STIFFNESS_SCALES = np.unique(np.append(np.logspace(-1.0, 1.0, 101), 1.0))
#: Resolution of raster output. [dots per inch]
DPI = 150

_TWO_PI = 2.0 * np.pi
_BAND = "#d62728"  # operating band / rotor excitation
_BAND_ALPHA = 0.12
_GREY = "0.45"
_FIXED = "#8e44ad"  # fixed-frequency excitations


# ----------------------------------------------------------------------------- data


@dataclass(frozen=True)
class Mark:
    """Something drawn on the frame: a mount, a lumped mass or a load, at x [m].

    value: stiffness of ONE mount [N/m] (mounts), mass [kg] (masses), or 0;
    count: mounts at that x; kind: "mount", "mass", "force", "unbalance" or
    "moment"; loss_factor: η of a mount [-].
    """

    name: str
    x: float
    value: float
    count: int = 1
    kind: str = "mount"
    loss_factor: float = 0.0


@dataclass(frozen=True)
class ModesData:
    """The frame, its free–free bending modes g_k(x) and the coupled mode shapes y(x).

    x [m] along the frame (file coordinates, FE nodes included); g: (len(x), N)
    free–free bending modes, max|g| = 1 over the FE nodes; bending_hz: their
    free frequencies √(C_k/M_k)/2π [Hz]; nodes: zero crossings of g_1 [m];
    shapes: (len(x), N + 2) coupled shapes y_j(x) = Σ g_k(x)·a_kj + a_yj +
    (x − x_c)·a_αj, each scaled to max|y| = 1 with its largest value positive;
    amplitudes: (N + 2, N + 2), column j the coordinates (a_1 … a_N, a_y [m],
    a_α [rad/m]) of shape j after that scaling; frequencies_hz and names of the
    coupled modes (names from :attr:`Result.modes`), share: each mode's share
    of kinetic energy in its named coordinate [-].
    """

    machine: str
    stations: FloatArray
    centre_of_mass: float
    mounts: tuple[Mark, ...]
    masses: tuple[Mark, ...]
    loads: tuple[Mark, ...]
    x: FloatArray
    g: FloatArray
    bending_hz: FloatArray
    nodes: FloatArray
    g_at_rotor: float
    rotor_x: float
    shapes: FloatArray
    amplitudes: FloatArray
    frequencies_hz: FloatArray
    names: tuple[str, ...]
    share: tuple[float, ...]


@dataclass(frozen=True)
class PeakMark:
    """A resonance peak of the response: rpm, amplitude [µm r.m.s.], mode and load."""

    rpm: float
    amplitude_um: float
    mode: str
    harmonic: str
    location: str


@dataclass(frozen=True)
class ResponseData:
    """Largest frame amplitude over shaft speed, from a :class:`~dgvib.analysis.runup.Sweep`.

    rpm: shaft speeds; largest_um: largest overall r.m.s. displacement along the
    frame [µm]; per_location_um: (len(rpm), locations)
    [µm r.m.s.]; natural_rpm: speed at which 1× meets each coupled natural
    frequency, 60·f [rpm]; band_rpm: rated·(1 ± separation); at_rated_um: the
    largest amplitude at the rated speed, interpolated on the sweep's grid [µm r.m.s.].
    """

    machine: str
    rpm: FloatArray
    largest_um: FloatArray
    per_location_um: FloatArray
    locations: tuple[str, ...]
    natural_hz: tuple[float, ...]
    natural_rpm: tuple[float, ...]
    mode_names: tuple[str, ...]
    rated_rpm: float
    separation: float
    band_rpm: tuple[float, float]
    peaks: tuple[PeakMark, ...]
    harmonics: tuple[str, ...]
    at_rated_um: float


@dataclass(frozen=True)
class ExcitationLine:
    """One line of the Campbell diagram: an order f = order·n/60, or a fixed frequency [Hz].

    name: every excitation drawn by the line (the rotor and a 1st-order couple share one).
    """

    name: str
    order: float | None
    frequency_hz: float | None

    def at(self, rpm: FloatArray) -> FloatArray:
        """Frequency of the line at shaft speeds ``rpm``. [Hz]"""
        if self.order is None:
            return np.full(np.shape(rpm), float(self.frequency_hz or 0.0))
        return self.order * np.asarray(rpm, dtype=float) / 60.0


@dataclass(frozen=True)
class Crossing:
    """Where an order line meets a natural frequency: rpm = 60·f/order.

    in_band: within rated·(1 ± separation), i.e. a resonance in the operating band.
    """

    excitation: str
    order: float
    mode: str
    natural_hz: float
    rpm: float
    in_band: bool


@dataclass(frozen=True)
class InterferenceData:
    """The Campbell (interference) diagram: natural frequencies vs excitation lines over speed.

    rpm: the speed axis [0, 1.25 × rated]; natural_hz: coupled natural
    frequencies [Hz] with mode names; next_full_fe_hz: the first full-FE mode
    outside the reduced model [Hz].
    """

    machine: str
    rpm: FloatArray
    rated_rpm: float
    separation: float
    band_rpm: tuple[float, float]
    natural_hz: tuple[float, ...]
    names: tuple[str, ...]
    next_full_fe_hz: float
    lines: tuple[ExcitationLine, ...]
    crossings: tuple[Crossing, ...]


@dataclass(frozen=True)
class Band:
    """An excitation frequency f_e and its keep-clear band f_e·(1 ± separation). [Hz]"""

    name: str
    frequency_hz: float
    low_hz: float
    high_hz: float


@dataclass(frozen=True)
class StiffnessData:
    """Coupled natural frequencies vs a factor s on every mount stiffness.

    scale: s [-] (includes 1 exactly); frequencies_hz: (len(scale), N + 2),
    ascending in each row [Hz]; names at s = 1; bands: the excitations'
    keep-clear bands; isolation_hz: rotor frequency / isolation ratio, the most a
    rigid-body frequency may be [Hz]; mount_stiffness: the one stiffness [N/m]
    of every mount when they are all alike (for a kN/mm axis), else None.
    """

    machine: str
    scale: FloatArray
    frequencies_hz: FloatArray
    names: tuple[str, ...]
    bands: tuple[Band, ...]
    isolation_hz: float
    isolation_ratio: float
    separation: float
    mount_stiffness: float | None


def _analysed(machine: Machine, result: Result | None) -> Result:
    if result is not None:
        return result
    from dgvib.analysis.check import analyse

    return analyse(machine)


def _mounted(machine: Machine, mounted: MountedSet | None) -> MountedSet:
    return mounted if mounted is not None else mounted_set(machine)


def _zero_crossings(x: FloatArray, y: FloatArray) -> FloatArray:
    """Positions where y changes sign, by linear interpolation. [m]"""
    s = np.sign(y)
    i = np.nonzero(s[:-1] * s[1:] < 0)[0]
    return np.asarray(x[i] - y[i] * (x[i + 1] - x[i]) / (y[i + 1] - y[i]), dtype=float)


def modes_data(
    machine: Machine, result: Result | None = None, *, mounted: MountedSet | None = None, points: int = MODE_POINTS
) -> ModesData:
    """The frame, its bending modes g_k(x) and the N + 2 coupled mode shapes along it.

    Raises
    ------
    ModelError
        When the reduced stiffness is not positive definite.
    """
    r = _analysed(machine, result)
    ms = _mounted(machine, mounted)
    fr = machine.frame
    stations = np.asarray(fr.stations, dtype=float)
    x = np.unique(np.concatenate([np.linspace(stations[0], stations[-1], points), ms.modes.model.nodes]))
    g = ms.modes.at(x)
    freqs, vectors = ms.coupled.p / _TWO_PI, ms.coupled.vectors
    shapes = ms.rows(x) @ vectors
    scale = np.empty(freqs.size)
    for j in range(freqs.size):
        k = int(np.argmax(np.abs(shapes[:, j])))
        scale[j] = 1.0 / shapes[k, j]
    amplitudes = vectors * scale[None, :]
    rotor = machine.rotor
    loads = tuple(Mark(h.name, h.x, 0.0, 1, h.kind) for h in ms.harmonics)
    return ModesData(
        machine=machine.machine.name,
        stations=stations,
        centre_of_mass=ms.centre_of_mass,
        mounts=tuple(
            Mark(m.name, m.x, float(m.stiffness or 0.0), m.count, "mount", m.loss_factor) for m in machine.mounts
        ),
        masses=tuple(Mark(m.name, m.x, m.mass, 1, "mass") for m in fr.masses),
        loads=loads,
        x=x,
        g=g,
        bending_hz=np.sqrt(ms.modes.C / ms.modes.M) / _TWO_PI,
        nodes=_zero_crossings(x, g[:, 0]),
        g_at_rotor=float(ms.modes.at([rotor.x])[0, 0]),
        rotor_x=rotor.x,
        shapes=shapes * scale[None, :],
        amplitudes=amplitudes,
        frequencies_hz=freqs,
        names=tuple(m.name for m in r.modes),
        share=tuple(m.shares[m.name] for m in r.modes),
    )


def response_data(sweep: Sweep) -> ResponseData:
    """The run-up picture's arrays from a sweep (:func:`dgvib.analysis.runup.sweep`), in µm r.m.s."""
    sep = sweep.separation
    return ResponseData(
        machine=sweep.machine,
        rpm=np.asarray(sweep.rpm, dtype=float),
        largest_um=sweep.largest * 1e6,
        per_location_um=np.asarray(sweep.displacement, dtype=float) * 1e6,
        locations=tuple(n for n, _ in sweep.locations),
        natural_hz=sweep.natural_frequencies,
        natural_rpm=tuple(60.0 * f for f in sweep.natural_frequencies),
        mode_names=sweep.mode_names,
        rated_rpm=sweep.rated_rpm,
        separation=sep,
        band_rpm=sweep.operating_band,
        peaks=tuple(PeakMark(p.rpm, p.amplitude * 1e6, p.mode, p.harmonic, p.location) for p in sweep.peaks),
        harmonics=tuple(h[0] for h in sweep.harmonics),
        at_rated_um=float(np.interp(sweep.rated_rpm, sweep.rpm, sweep.largest)) * 1e6,
    )


def excitation_lines(machine: Machine) -> tuple[ExcitationLine, ...]:
    """The rotor 1× and every ``[[excitations]]`` entry as Campbell lines; one line per order or frequency."""
    found: dict[tuple[str, float], list[str]] = {("order", 1.0): [ROTOR]}
    for e in machine.excitations:
        key = ("order", float(e.order)) if e.order is not None else ("fixed", float(e.frequency or 0.0))
        found.setdefault(key, []).append(e.name)
    return tuple(
        ExcitationLine(", ".join(names), value if kind == "order" else None, value if kind == "fixed" else None)
        for (kind, value), names in found.items()
    )


def interference_data(machine: Machine, result: Result | None = None, *, top: float = CAMPBELL_TOP) -> InterferenceData:
    """The Campbell diagram: coupled natural frequencies, excitation lines and their crossings."""
    r = _analysed(machine, result)
    rated = machine.rotor.speed
    sep = machine.criteria.separation
    top_rpm = top * rated
    lines = excitation_lines(machine)
    crossings = []
    for line in lines:
        if line.order is None:
            continue
        for f, mode in zip(r.frequencies.coupled, r.modes):
            n = 60.0 * f / line.order
            if 0.0 < n <= top_rpm:
                crossings.append(Crossing(line.name, line.order, mode.name, f, n, abs(n / rated - 1.0) < sep))
    return InterferenceData(
        machine=r.machine,
        rpm=np.array([0.0, top_rpm]),
        rated_rpm=rated,
        separation=sep,
        band_rpm=(rated * (1.0 - sep), rated * (1.0 + sep)),
        natural_hz=r.frequencies.coupled,
        names=tuple(m.name for m in r.modes),
        next_full_fe_hz=r.frequencies.next_full_fe,
        lines=lines,
        crossings=tuple(sorted(crossings, key=lambda c: c.rpm)),
    )


def stiffness_data(
    machine: Machine,
    result: Result | None = None,
    *,
    mounted: MountedSet | None = None,
    scales: Sequence[float] | FloatArray | None = None,
) -> StiffnessData:
    """Coupled natural frequencies with every mount stiffness scaled by s (the frame unchanged).

    K_r(s) = diag(C_k) + Σ s·C_i·ψ_iψ_iᵀ (:func:`dgvib.physics.reduced.reduced_stiffness`);
    the bending modes g_k do not depend on the mounts, so one FE solve serves every s.
    """
    from dgvib.analysis.check import excitations

    r = _analysed(machine, result)
    ms = _mounted(machine, mounted)
    s = np.asarray(STIFFNESS_SCALES if scales is None else scales, dtype=float)
    if s.ndim != 1 or s.size == 0 or not np.all(np.isfinite(s) & (s > 0)):
        raise ValueError("scales must be positive and finite")
    psi = ms.rows(ms.mount_x)
    c_mount = ms.mount_stiffness.real * ms.counts
    out = np.empty((s.size, ms.mr.shape[0]))
    for i, factor in enumerate(s):
        kr = np.asarray(reduced.reduced_stiffness(ms.modes.C, psi, factor * c_mount), dtype=float)
        try:
            p, _ = reduced.natural_frequencies(kr, ms.mr)
        except np.linalg.LinAlgError:
            raise ModelError(
                "the reduced stiffness matrix is not positive definite: the mounts do not hold the frame", key="mounts"
            ) from None
        out[i] = p / _TWO_PI
    sep = machine.criteria.separation
    bands = tuple(
        Band(e.name, e.frequency, e.frequency * (1.0 - sep), e.frequency * (1.0 + sep)) for e in excitations(machine)
    )
    stiff = {float(m.stiffness or 0.0) for m in machine.mounts}
    return StiffnessData(
        machine=r.machine,
        scale=s,
        frequencies_hz=out,
        names=tuple(m.name for m in r.modes),
        bands=bands,
        isolation_hz=machine.rotor.speed / 60.0 / machine.criteria.isolation_ratio,
        isolation_ratio=machine.criteria.isolation_ratio,
        separation=sep,
        mount_stiffness=stiff.pop() if len(stiff) == 1 else None,
    )


# ----------------------------------------------------------------------------- drawing helpers


def _new_figure(size: tuple[float, float]) -> Figure:
    """A Figure on an Agg canvas (no pyplot, no display), laid out by constrained layout."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained", dpi=100)
    FigureCanvasAgg(fig)
    return fig


def _target(figure: Figure | SubFigure | None, size: tuple[float, float]) -> Figure | SubFigure:
    return figure if figure is not None else _new_figure(size)


def _root(fig: Figure | SubFigure) -> Figure:
    root = fig
    while getattr(root, "figure", root) is not root:
        root = root.figure  # type: ignore[assignment]
    return root  # type: ignore[return-value]


def _mode_label(j: int, name: str, f: float) -> str:
    return f"coupled {j + 1} ({name}), {f:.2f} Hz"


def _mode_colour(j: int) -> str:
    return f"C{j % 10}"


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


def _label_right(
    ax: Axes,
    ys: Sequence[float],
    labels: Sequence[str],
    colours: Sequence[str],
    fontsize: float = 8.0,
    at: float = 1.0,
    offset: float = 0.03,
    lift: float = 0.0,
    boxed: bool = False,
) -> None:
    """Labels beside ``at`` (axes fraction; left of it for a negative ``offset``) at data heights ``ys``.

    Spread so they do not overlap, with leader lines; ``lift`` raises them by
    that many line heights, ``boxed`` puts them on a white box.
    """
    if not ys:
        return
    fig = _root(ax.figure)
    fig.draw_without_rendering()  # final limits and layout, so the spacing is right
    height_pt = ax.get_window_extent().height * 72.0 / fig.dpi
    x_left = ax.get_xlim()[0]
    frac = [float(ax.transAxes.inverted().transform(ax.transData.transform((x_left, y)))[1]) for y in ys]
    gap = 1.25 * fontsize / max(height_pt, 1.0)
    placed = spread([f + lift * gap for f in frac], gap, 0.0, 1.0)
    box = {"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.85} if boxed else None
    for y0, y1, text, colour in zip(frac, placed, labels, colours):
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


def _x_fraction(ax: Axes, x: float) -> float:
    """Axes fraction of data position x (any scale)."""
    return float(ax.transAxes.inverted().transform(ax.transData.transform((x, ax.get_ylim()[0])))[0])


def _rows(ax: Axes, items: Sequence[tuple[float, str]], fontsize: float, pad_px: float = 6.0) -> list[int]:
    """Row of each label centred at x (data) so that labels in one row do not overlap (greedy)."""
    fig = _root(ax.figure)
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    from matplotlib.text import Text

    spans: list[tuple[float, float]] = []
    for x, label in items:
        t = Text(0, 0, label, fontsize=fontsize, figure=fig)
        w = t.get_window_extent(renderer).width
        cx = float(ax.transData.transform((x, 0.0))[0])
        spans.append((cx - w / 2 - pad_px, cx + w / 2 + pad_px))
    rows: list[list[tuple[float, float]]] = []
    out = [0] * len(items)
    for i in sorted(range(len(items)), key=lambda i: items[i][0]):
        lo, hi = spans[i]
        for k, row in enumerate(rows):
            if all(hi <= a or lo >= b for a, b in row):
                row.append((lo, hi))
                out[i] = k
                break
        else:
            rows.append([(lo, hi)])
            out[i] = len(rows) - 1
    return out


def _um(value: float) -> str:
    """An amplitude in µm with sensible digits."""
    return f"{value:.0f} µm" if value >= 100 else f"{value:.3g} µm"


def _kn_per_mm(stiffness: float) -> str:
    return f"{stiffness / 1e6:.3g} kN/mm"


# ----------------------------------------------------------------------------- modes


def draw_modes(data: ModesData, figure: Figure | SubFigure | None = None) -> Figure:
    """The frame to scale with mounts, masses and loads; g_k(x); the coupled mode shapes (µm-free, max|y| = 1)."""
    fig = _target(figure, (11.0, 9.0))
    axes = fig.subplots(3, 1, sharex=True, gridspec_kw={"height_ratios": [1.35, 1.0, 1.45]})
    ax_frame, ax_g, ax_y = axes
    x0, x1 = float(data.stations[0]), float(data.stations[-1])
    length = x1 - x0
    ax_frame.set_xlim(x0 - 0.04 * length, x1 + 0.04 * length)

    # Free–free bending modes.
    for k in range(data.g.shape[1]):
        ax_g.plot(
            data.x,
            data.g[:, k],
            color=f"C{(k + 3) % 10}",
            linewidth=1.8 if k == 0 else 1.2,
            linestyle="-" if k == 0 else "--",
            label=f"g{'' if data.g.shape[1] == 1 else '_' + str(k + 1)}(x): free–free bending mode {k + 1}, p_c = {data.bending_hz[k]:.2f} Hz",
        )
    ax_g.axhline(0.0, color="0.6", linewidth=0.7)
    for n in data.nodes:
        ax_g.plot([n], [0.0], marker="o", markersize=4, color="k", linestyle="none")
        ax_g.annotate(f"node {n:.2f} m", (n, 0.0), xytext=(3, -11), textcoords="offset points", fontsize=7.5)
    ax_g.plot(
        [data.rotor_x],
        [data.g_at_rotor],
        marker="v",
        color=_BAND,
        markersize=6,
        linestyle="none",
        label=f"rotor at x_f = {data.rotor_x:g} m: g(x_f) = {data.g_at_rotor:.2f}",
    )
    ax_g.set_ylabel("g(x) [-]\n(max |g| = 1)")
    ax_g.set_ylim(-1.25, 1.25)
    ax_g.legend(fontsize=7.5, loc="upper center", ncol=1 if data.g.shape[1] > 1 else 2, framealpha=0.9)
    ax_g.set_title(
        "Free–free bending modes of the frame (shape functions of the reduced model)", fontsize=9, loc="left"
    )

    # Coupled mode shapes.
    for j in range(data.shapes.shape[1]):
        ax_y.plot(
            data.x,
            data.shapes[:, j],
            color=_mode_colour(j),
            linewidth=1.6,
            label=f"{_mode_label(j, data.names[j], data.frequencies_hz[j])}, {data.share[j]:.0%} {data.names[j]}",
        )
    ax_y.axhline(0.0, color="0.6", linewidth=0.7)
    ax_y.set_ylim(-1.3, 1.3)
    ax_y.set_ylabel("y(x) [-]\n(max |y| = 1)")
    ax_y.set_xlabel("x along the frame [m]")
    ax_y.legend(fontsize=7.5, loc="lower center", ncol=2 if data.shapes.shape[1] > 3 else 1, framealpha=0.9)
    ax_y.set_title(
        "Coupled mode shapes on the mounts  y(x) = Σ g_k(x)·a_k + a_y + (x − x_c)·a_α", fontsize=9, loc="left"
    )
    for ax in (ax_g, ax_y):
        for m in data.mounts:
            ax.axvline(m.x, color="0.82", linewidth=0.7, zorder=0)
        ax.grid(True, axis="y", alpha=0.3)
    if figure is None:
        fig.suptitle(f"{data.machine}: frame, bending modes and coupled modes", fontsize=10)
    # The frame last, on the final layout, so that its labels are spaced on the real axis width.
    _root(fig).draw_without_rendering()
    _draw_frame(ax_frame, data)
    return _root(fig)


def _draw_frame(ax: Axes, data: ModesData) -> None:
    """Beam rectangle, springs to ground, mass dots sized by mass, load arrows, labels that do not overlap."""
    from matplotlib.patches import FancyArrowPatch, Rectangle

    x0, x1 = float(data.stations[0]), float(data.stations[-1])
    length = x1 - x0
    half = 0.11
    ax.set_ylim(-1.55, 1.55)
    ax.add_patch(
        Rectangle((x0, -half), length, 2 * half, facecolor="#b9c4cf", edgecolor="#34495e", linewidth=1.0, zorder=2)
    )
    for s in data.stations[1:-1]:
        ax.plot([s, s], [-half, half], color="#7f8c8d", linewidth=0.4, zorder=3)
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

    # Springs: a zigzag from the beam to the ground, a hatch line for the ground.
    ground = -0.75
    w = 0.011 * length
    turns = 6
    ys = np.linspace(-half, ground, 2 * turns + 3)
    for m in data.mounts:
        xs = np.full(ys.shape, m.x)
        xs[1:-1:2] += w
        xs[2:-1:2] -= w
        xs[1], xs[-2] = m.x, m.x
        ax.plot(xs, ys, color="#2c3e50", linewidth=0.9, zorder=2)
        ax.plot([m.x - 1.6 * w, m.x + 1.6 * w], [ground, ground], color="#2c3e50", linewidth=1.4)
    ax.axhline(ground, color="0.75", linewidth=0.6, zorder=0, xmin=0.02, xmax=0.98)
    same = len({(m.value, m.count) for m in data.mounts}) == 1
    labels = [m.name if same else f"{m.name}\n{_kn_per_mm(m.value)} ×{m.count}" for m in data.mounts]
    rows = _rows(ax, [(m.x, lab) for m, lab in zip(data.mounts, labels)], 7.5)
    for m, lab, row in zip(data.mounts, labels, rows):
        ax.annotate(
            lab,
            (m.x, ground),
            xytext=(0, -4 - 10 * row * (2 if not same else 1)),
            textcoords="offset points",
            fontsize=7.5,
            ha="center",
            va="top",
        )
    if data.mounts and same:
        m = data.mounts[0]
        damping = f", loss factor η = {m.loss_factor:g}" if len({v.loss_factor for v in data.mounts}) == 1 else ""
        ax.text(
            0.0,
            0.0,
            f"{len(data.mounts)} mount positions × {m.count}: {_kn_per_mm(m.value)} each (dynamic){damping}",
            transform=ax.transAxes,
            fontsize=7.5,
            color=_GREY,
            va="bottom",
        )

    # Lumped masses: area ∝ mass; loads: arrows and couples.
    top_items: list[tuple[float, str, str]] = []
    biggest = max([m.value for m in data.masses], default=1.0)
    for m in data.masses:
        size = 40.0 + 360.0 * m.value / biggest
        ax.scatter([m.x], [half + 0.12], s=size, color="#566573", edgecolor="k", linewidth=0.6, zorder=4)
        top_items.append((m.x, f"{m.name} {m.value / 1e3:.3g} t", "k"))
    for load in data.loads:
        colour = _BAND if load.kind == "unbalance" else "#8e44ad"
        if load.kind == "moment":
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
            top_items.append((load.x, f"couple: {load.name}", colour))
        else:
            ax.annotate(
                "",
                xy=(load.x, half + 0.02),
                xytext=(load.x, 0.85),
                arrowprops={"arrowstyle": "-|>", "color": colour, "linewidth": 1.5},
                zorder=4,
            )
            what = "F0·sin ωt, " + load.name if load.kind == "unbalance" else "force: " + load.name
            top_items.append((load.x, f"{what} (x = {load.x:g} m)", colour))
    rows = _rows(ax, [(x, t) for x, t, _ in top_items], 7.5)
    for (x, text, colour), row in zip(top_items, rows):
        ax.annotate(
            text,
            (x, 0.9),
            xytext=(0, 2 + 10 * row),
            textcoords="offset points",
            fontsize=7.5,
            ha="center",
            va="bottom",
            color=colour,
        )
    ax.set_yticks([])
    ax.tick_params(axis="x", which="both", bottom=False, labelbottom=False)
    for side in ("left", "right", "top", "bottom"):
        ax.spines[side].set_visible(False)
    ax.set_title(f"Frame to scale, {x0:g} … {x1:g} m (lumped masses: area ∝ mass)", fontsize=9, loc="left")


# ----------------------------------------------------------------------------- response


def draw_response(data: ResponseData, figure: Figure | SubFigure | None = None, *, locations: bool = True) -> Figure:
    """Largest frame amplitude [µm r.m.s.] vs shaft speed, natural frequencies at 60·f, the operating band, peaks."""
    fig = _target(figure, (11.0, 5.8))
    ax = fig.subplots()
    lo, hi = data.band_rpm
    ax.axvspan(
        lo,
        hi,
        color=_BAND,
        alpha=_BAND_ALPHA,
        linewidth=0,
        label=f"operating band {data.rated_rpm:.0f} rpm ± {data.separation:.0%}",
    )
    ax.axvline(data.rated_rpm, color=_BAND, linewidth=1.4, label=f"rated speed {data.rated_rpm:.0f} rpm")
    ax.plot(data.rpm, data.largest_um, color="k", linewidth=2.0, label="largest along the frame", zorder=4)
    if locations:
        for i in range(data.per_location_um.shape[1]):
            ax.plot(
                data.rpm,
                data.per_location_um[:, i],
                color="0.55",
                linewidth=0.6,
                alpha=0.7,
                label="each mount and frame end" if i == 0 else None,
            )
    top = float(data.rpm[-1])
    beyond = []
    for j, (f, n, name) in enumerate(zip(data.natural_hz, data.natural_rpm, data.mode_names)):
        if data.rpm[0] <= n <= top:
            ax.axvline(
                n, color=_mode_colour(j), linestyle="--", linewidth=1.0, label=f"{name}: {f:.2f} Hz, 1× at {n:.0f} rpm"
            )
        else:
            beyond.append(f"{name} {f:.2f} Hz (1× at {n:.0f} rpm)")
    ax.set_yscale("log")
    positive = data.largest_um[data.largest_um > 0]
    if positive.size:
        peak = float(positive.max())
        ax.set_ylim(max(float(positive.min()), peak * 1e-3) * 0.8, peak * 4.0)
    ax.set_xlim(float(data.rpm[0]), top)
    for p in data.peaks:
        ax.plot([p.rpm], [p.amplitude_um], marker="o", color="k", markersize=5, linestyle="none", zorder=5)
    if data.rpm[0] <= data.rated_rpm <= top:
        ax.plot(
            [data.rated_rpm],
            [data.at_rated_um],
            marker="D",
            color=_BAND,
            markersize=6,
            markeredgecolor="k",
            linestyle="none",
            zorder=6,
            label=f"at rated speed: {_um(data.at_rated_um)} r.m.s.",
        )
    ax.set_xlabel("shaft speed [rpm]")
    ax.set_ylabel("displacement [µm r.m.s.]\n(overall over all harmonic loads)")
    title = "Run-up response: largest frame displacement vs shaft speed"
    ax.set_title(title, fontsize=10, loc="left")
    note = f"loads: {', '.join(data.harmonics)}"
    if beyond:
        note += "; above the range: " + "; ".join(beyond)
    ax.text(0.0, -0.13, note, transform=ax.transAxes, fontsize=7.5, color=_GREY, va="top", wrap=True)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    if figure is None:
        fig.suptitle(data.machine, fontsize=10)
    _peak_labels(ax, data)  # last: spaced on the final layout
    return _root(fig)


def _peak_labels(ax: Axes, data: ResponseData) -> None:
    """Label every peak with its speed, amplitude and mode, spread horizontally so labels do not collide."""
    if not data.peaks:
        return
    fig = _root(ax.figure)
    fig.draw_without_rendering()
    width_pt = ax.get_window_extent().width * 72.0 / fig.dpi
    xlo, xhi = ax.get_xlim()
    targets = [(p.rpm - xlo) / (xhi - xlo) for p in data.peaks]
    texts = []
    for p in data.peaks:
        load = "" if p.harmonic == ROTOR else f"\n{p.harmonic}"
        texts.append(f"{p.rpm:.0f} rpm, {_um(p.amplitude_um)} r.m.s.\n{p.mode}{load}")
    from matplotlib.text import Text

    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    widest = max(Text(0, 0, t, fontsize=7.5, figure=fig).get_window_extent(renderer).width for t in texts)
    gap = (widest * 72.0 / fig.dpi + 16.0) / max(width_pt, 1.0)
    rows = 1 if gap * len(texts) <= 0.9 else 2  # two staggered rows when one does not fit
    placed = spread(targets, gap / rows, gap / 2, 1.0 - gap / 2)
    order = sorted(range(len(texts)), key=lambda i: placed[i])
    height = {i: 0.97 - 0.17 * (k % rows) for k, i in enumerate(order)}
    for i, (p, text, xf) in enumerate(zip(data.peaks, texts, placed)):
        ax.annotate(
            text,
            xy=(p.rpm, p.amplitude_um),
            xytext=(xf, height[i]),
            textcoords="axes fraction",
            fontsize=7.5,
            ha="center",
            va="top",
            bbox={"boxstyle": "round,pad=0.25", "facecolor": "white", "edgecolor": "0.6", "linewidth": 0.6},
            arrowprops={"arrowstyle": "-", "color": "0.4", "linewidth": 0.6, "shrinkB": 3},
        )


def draw_no_response(message: str, figure: Figure | SubFigure | None = None) -> Figure:
    """The response panel when there is no finite response to draw (undamped mounts)."""
    fig = _target(figure, (11.0, 5.8))
    ax = fig.subplots()
    ax.set_axis_off()
    import textwrap

    ax.text(
        0.5,
        0.5,
        textwrap.fill("No run-up response: " + message, 70),
        ha="center",
        va="center",
        fontsize=9,
        transform=ax.transAxes,
    )
    return _root(fig)


# ----------------------------------------------------------------------------- interference


def draw_interference(data: InterferenceData, figure: Figure | SubFigure | None = None) -> Figure:
    """Campbell diagram: natural frequencies (horizontal), excitation lines, crossings; operating band shaded."""
    fig = _target(figure, (11.0, 6.5))
    ax = fig.subplots()
    rpm = data.rpm
    lo, hi = data.band_rpm
    ax.axvspan(
        lo,
        hi,
        color=_BAND,
        alpha=_BAND_ALPHA,
        linewidth=0,
        label=f"operating band {data.rated_rpm:.0f} rpm ± {data.separation:.0%}",
    )
    ax.axvline(data.rated_rpm, color=_BAND, linewidth=1.4, label=f"rated speed {data.rated_rpm:.0f} rpm")
    labels: list[tuple[float, str, str]] = []
    for j, (f, name) in enumerate(zip(data.natural_hz, data.names)):
        ax.plot(rpm, [f, f], color=_mode_colour(j), linewidth=1.6)
        labels.append((f, _mode_label(j, name, f), _mode_colour(j)))
    styles = ["-", "--", "-.", ":"]
    for i, line in enumerate(data.lines):
        style = styles[i % len(styles)]
        if line.order is None:
            f = float(line.frequency_hz or 0.0)
            ax.plot(rpm, line.at(rpm), color=_FIXED, linewidth=1.2, linestyle=(0, (6, 2, 1, 2, 1, 2)))
            labels.append((f, f"{line.name}: {f:g} Hz (fixed)", _FIXED))
        else:
            ax.plot(rpm, line.at(rpm), color="k", linewidth=1.0, linestyle=style, label=f"{line.order:g}×: {line.name}")
    crossing = [c for c in data.crossings if not c.in_band]
    ax.plot(
        [c.rpm for c in crossing],
        [c.natural_hz for c in crossing],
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
        color=_BAND,
        markersize=11,
        markeredgecolor="k",
        linestyle="none",
        label="crossing IN the operating band (resonance)" if danger else "crossing in the operating band: none",
    )
    for k, c in enumerate(danger):
        ax.annotate(
            f"{c.mode} {c.natural_hz:.2f} Hz meets {c.order:g}× at {c.rpm:.0f} rpm\n"
            f"({c.rpm / data.rated_rpm - 1.0:+.1%} of rated; ±{data.separation:.0%} required)",
            (c.rpm, c.natural_hz),
            xytext=(-12, 22 + 26 * k),
            textcoords="offset points",
            fontsize=8,
            color=_BAND,
            fontweight="bold",
            ha="right",
            va="bottom",
            bbox={"boxstyle": "round,pad=0.25", "facecolor": "white", "edgecolor": _BAND, "linewidth": 0.8},
            arrowprops={"arrowstyle": "-", "color": _BAND, "linewidth": 0.8},
        )
    ceiling = max(
        [
            *data.natural_hz,
            *(line.frequency_hz or 0.0 for line in data.lines if line.order is None),
            *(float(line.at(np.array([data.rated_rpm]))[0]) for line in data.lines if line.order is not None),
        ]
    )
    ytop = 1.15 * ceiling
    if data.next_full_fe_hz < ytop:
        ax.plot(rpm, [data.next_full_fe_hz] * 2, color=_GREY, linewidth=1.0, linestyle=":")
        labels.append(
            (data.next_full_fe_hz, f"full FE mode outside the reduced model, {data.next_full_fe_hz:.1f} Hz", _GREY)
        )
    ax.set_xlim(float(rpm[0]), float(rpm[-1]))
    ax.set_ylim(0.0, ytop)
    ax.set_xlabel("shaft speed [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Interference (Campbell) diagram: natural frequencies vs excitations", fontsize=10, loc="left")
    ax.grid(True, alpha=0.25)
    ax.legend(fontsize=7.5, loc="best", framealpha=0.92)
    _label_right(ax, [y for y, _, _ in labels], [t for _, t, _ in labels], [c for _, _, c in labels], fontsize=7.5)
    if figure is None:
        fig.suptitle(data.machine, fontsize=10)
    return _root(fig)


# ----------------------------------------------------------------------------- stiffness map


def draw_stiffness(data: StiffnessData, figure: Figure | SubFigure | None = None) -> Figure:
    """Coupled natural frequencies vs the mount-stiffness factor s, with the excitations' keep-clear bands."""
    fig = _target(figure, (11.0, 6.5))
    ax = fig.subplots()
    tints = ["#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"]
    band_labels: list[tuple[float, str, str]] = []
    for i, b in enumerate(data.bands):
        colour = tints[i % len(tints)]
        ax.axhspan(b.low_hz, b.high_hz, color=colour, alpha=0.13, linewidth=0)
        ax.axhline(b.frequency_hz, color=colour, linewidth=0.8, alpha=0.8)
        band_labels.append((b.frequency_hz, f"{b.name} {b.frequency_hz:.3g} Hz ± {data.separation:.0%}", colour))
    ax.axhline(
        data.isolation_hz,
        color="k",
        linestyle=(0, (4, 3)),
        linewidth=1.0,
        label=f"isolation: rigid-body modes below f_rotor / {data.isolation_ratio:g} = {data.isolation_hz:.2f} Hz",
    )
    for j in range(data.frequencies_hz.shape[1]):
        ax.plot(
            data.scale,
            data.frequencies_hz[:, j],
            color=_mode_colour(j),
            linewidth=1.8,
            label=f"coupled {j + 1} ({data.names[j]} at s = 1)",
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
        k0 = data.mount_stiffness / 1e6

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
    ax.legend(fontsize=7.5, loc="best", framealpha=0.92)
    _label_right(
        ax, [y for y, _, _ in band_labels], [t for _, t, _ in band_labels], [c for _, _, c in band_labels], fontsize=7.5
    )
    current = [float(f) for f in data.frequencies_hz[one]]
    _label_right(
        ax,
        current,
        [f"{f:.2f} Hz" for f in current],
        [_mode_colour(j) for j in range(len(current))],
        fontsize=7.5,
        at=_x_fraction(ax, 1.0),
        offset=-0.02,
        lift=1.0,
        boxed=True,
    )
    if figure is None:
        fig.suptitle(data.machine, fontsize=10)
    return _root(fig)


# ----------------------------------------------------------------------------- all together


@dataclass(frozen=True)
class Pictures:
    """The data of every picture of one machine; ``response`` is None with ``response_note`` when undamped."""

    modes: ModesData
    response: ResponseData | None
    response_note: str
    interference: InterferenceData
    stiffness: StiffnessData


def pictures(
    machine: Machine, result: Result | None = None, *, sweep: Sweep | None = None, sweep_points: int = SWEEP_POINTS
) -> Pictures:
    """Every picture's data. Computes the analysis and the sweep when not given.

    A sweep that is impossible (no mount damping: unbounded resonances) gives
    ``response = None`` and the reason in ``response_note``.
    """
    r = _analysed(machine, result)
    ms = mounted_set(machine)
    note = ""
    resp = None
    if sweep is None:
        from dgvib.analysis.runup import sweep as run_sweep

        try:
            sweep = run_sweep(machine, points=sweep_points)
        except ModelError as exc:
            note = exc.message
    if sweep is not None:
        resp = response_data(sweep)
    return Pictures(
        modes=modes_data(machine, r, mounted=ms),
        response=resp,
        response_note=note,
        interference=interference_data(machine, r),
        stiffness=stiffness_data(machine, r, mounted=ms),
    )


def draw_all(data: Pictures) -> Figure:
    """One figure with all four pictures (2 × 2)."""
    fig = _new_figure((21.0, 15.0))
    a, b, c, d = np.asarray(fig.subfigures(2, 2, hspace=0.02, wspace=0.02), dtype=object).ravel()
    draw_modes(data.modes, a)
    draw_interference(data.interference, b)
    if data.response is not None:
        draw_response(data.response, c)
    else:
        draw_no_response(data.response_note, c)
    draw_stiffness(data.stiffness, d)
    fig.suptitle(f"{data.modes.machine}: design review pictures", fontsize=12)
    return fig


def figure(machine: Machine, kind: Kind = "all", *, result: Result | None = None, sweep: Sweep | None = None) -> Figure:
    """The figure of one kind of picture of ``machine`` ("all": the four in one 2 × 2 figure).

    Raises
    ------
    ModelError
        For an ill-posed model, and for "response" when the mounts have no damping.
    """
    r = _analysed(machine, result)
    if kind == "modes":
        return draw_modes(modes_data(machine, r))
    if kind == "interference":
        return draw_interference(interference_data(machine, r))
    if kind == "stiffness":
        return draw_stiffness(stiffness_data(machine, r))
    if kind == "response":
        if sweep is None:
            from dgvib.analysis.runup import sweep as run_sweep

            sweep = run_sweep(machine, points=SWEEP_POINTS)
        return draw_response(response_data(sweep))
    if kind == "all":
        return draw_all(pictures(machine, r, sweep=sweep))
    raise ValueError(f"unknown kind {kind!r}; use one of {', '.join(KINDS)}")


def to_bytes(fig: Figure, fmt: str) -> bytes:
    """The figure as PNG, SVG or PDF bytes, without creation dates (same input, same file)."""
    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}; use one of {', '.join(FORMATS)}")
    from matplotlib import rc_context

    buffer = io.BytesIO()
    with rc_context({"svg.hashsalt": "dgvib"}):
        fig.savefig(buffer, format=fmt, dpi=DPI, metadata=without_dates(fmt))
    return buffer.getvalue()


def render(
    machine: Machine, kind: Kind, fmt: str, *, result: Result | None = None, sweep: Sweep | None = None
) -> bytes:
    """One picture (or all) of ``machine`` as file bytes; "all" as PDF is one page per picture.

    Raises
    ------
    ModelError
        As :func:`figure`.
    """
    if kind == "all" and fmt == "pdf":
        return _pdf_pages(pictures(machine, result, sweep=sweep))
    return to_bytes(figure(machine, kind, result=result, sweep=sweep), fmt)


def _pdf_pages(data: Pictures) -> bytes:
    """The four pictures as a four-page PDF (each at a readable size)."""
    from matplotlib.backends.backend_pdf import PdfPages

    figures = [
        draw_modes(data.modes),
        draw_interference(data.interference),
        draw_response(data.response) if data.response is not None else draw_no_response(data.response_note),
        draw_stiffness(data.stiffness),
    ]
    buffer = io.BytesIO()
    with PdfPages(buffer, metadata={"CreationDate": None, "Creator": "dgvib"}) as pdf:
        for fig in figures:
            pdf.savefig(fig)
    return buffer.getvalue()


def without_dates(fmt: str) -> dict[str, Any]:
    """No creation dates, so the same input writes the same file."""
    if fmt == "svg":
        return {"Date": None}
    if fmt == "pdf":
        return {"CreationDate": None}
    return {}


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
