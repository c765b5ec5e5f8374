"""The data behind the design-review pictures: mode shapes, run-up response, Campbell diagram, stiffness map,
and the six rigid-body modes of a spatial machine.

For a machine analysed in space (every mount gives y) the Campbell diagram and the stiffness map
carry the frequencies the spatial checks judge: the six rigid-body modes and the frame's bending in
space (:class:`InterferenceData`, :class:`StiffnessData`).

Each picture has a function that computes what is drawn as a small frozen
dataclass of numpy arrays (``*_data``; tested against the analysis);
:mod:`dgvib.plot.figures` turns that data into matplotlib figures and starts
no analysis of its own. This module needs no matplotlib; each data class
names its picture in ``picture``, which :func:`dgvib.plot.figures.draw` reads.

Units are SI except speeds, which are in rpm as in :class:`~dgvib.analysis.runup.Sweep`
and the machine file; names say the unit where it is not the base one (``_hz``,
``rpm``). Positions are file coordinates [m]. Amplitudes of the response are
overall r.m.s. over every harmonic load (:mod:`dgvib.analysis.runup`).

>>> from dgvib.analysis import pictures
>>> from dgvib.plot import figures
>>> data = pictures.stiffness_data(machine)  # doctest: +SKIP
>>> fig = figures.draw(pictures.picture(machine, "interference"))  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, ClassVar, Literal, TypeVar

import numpy as np
from numpy.typing import NDArray

from dgvib.analysis.result import ROTOR, Result
from dgvib.errors import ModelError
from dgvib.io.machine import Machine, scalar
from dgvib.model.mounted import NOT_HELD, MountedSet, mounted_set
from dgvib.model.spatial import SpatialSet, point_maps, spatial_set
from dgvib.physics import reduced, rigid

if TYPE_CHECKING:
    from dgvib.analysis.decomposition import Decomposition
    from dgvib.analysis.runup import Sweep

FloatArray = NDArray[np.float64]
Kind = Literal["modes", "response", "interference", "stiffness", "rigid", "elastic", "all"]
KINDS: tuple[str, ...] = ("modes", "response", "interference", "stiffness", "rigid", "elastic", "all")

#: Points along the frame for the mode shapes (FE nodes are added). [-]
MODE_POINTS = 401
#: Shaft speeds of the drawn response curve (peaks are searched finer by the sweep). [-]
SWEEP_POINTS = 361
#: Mount-stiffness factors of the stiffness map: 0.1 … 10, log-spaced, and exactly 1. [-]
STIFFNESS_SCALES = np.unique(np.append(np.logspace(-1.0, 1.0, 101), 1.0))
#: Points along the frame for the fitted curves of a decomposition. [-]
DECOMPOSITION_POINTS = 241
#: The rigid-body picture moves the farthest outline corner by this fraction of the set's size across. [-]
RIGID_DISPLACEMENT = 0.2

#: Why there is no rigid-body picture of a machine analysed in the vertical plane.
NOT_SPATIAL = (
    "the rigid-body mode picture is of the spatial model, and no mount gives y: give every [[mounts]] entry "
    "its lateral position y (m), with stiffness_lateral and stiffness_longitudinal"
)

_TWO_PI = 2.0 * np.pi


# ----------------------------------------------------------------------------- data classes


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
    amplitudes: (N + 2, N + 2), column j the coordinates (a_1 … a_N, a_y [-],
    a_α [1/m]) of shape j after that scaling; frequencies_hz and names of the
    coupled modes (names from :attr:`Result.modes`), share: each mode's share
    of kinetic energy in its named coordinate [-].
    """

    picture: ClassVar[str] = "modes"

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
    """A resonance peak of the response: speed [rpm], amplitude [m r.m.s.], mode and load."""

    rpm: float
    amplitude: float
    mode: str
    harmonic: str
    location: str


@dataclass(frozen=True)
class ResponseData:
    """Largest frame amplitude over shaft speed, from a :class:`~dgvib.analysis.runup.Sweep`.

    rpm: shaft speeds [rpm]; largest: largest overall r.m.s. displacement along
    the frame [m]; per_location: (len(rpm), locations) [m r.m.s.];
    natural_rpm: speed at which 1× meets each coupled natural frequency, 60·f
    [rpm]; band_rpm: rated·(1 ± separation) [rpm]; at_rated: the largest
    amplitude at the rated speed, interpolated on the sweep's grid [m r.m.s.].
    """

    picture: ClassVar[str] = "response"

    machine: str
    rpm: FloatArray
    largest: FloatArray
    per_location: FloatArray
    locations: tuple[str, ...]
    natural_hz: tuple[float, ...]
    natural_rpm: tuple[float, ...]
    mode_names: tuple[str, ...]
    rated_rpm: float
    separation: float
    band_rpm: tuple[float, float]
    peaks: tuple[PeakMark, ...]
    harmonics: tuple[str, ...]
    at_rated: float


@dataclass(frozen=True)
class ExcitationLine:
    """One line of the Campbell diagram: an order f = order·n/60, or a fixed frequency [Hz].

    name: every excitation drawn by the line (the rotor and a 1st-order couple share one).
    """

    name: str
    order: float | None
    frequency_hz: float | None

    def at(self, rpm: FloatArray) -> FloatArray:
        """Frequency of the line at shaft speeds ``rpm`` [rpm]. [Hz]"""
        if self.order is None:
            return np.full(np.shape(rpm), float(self.frequency_hz or 0.0))
        return self.order * np.asarray(rpm, dtype=float) / 60.0


@dataclass(frozen=True)
class Crossing:
    """Where an order line meets a natural frequency [Hz]: rpm = 60·f/order [rpm].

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

    rpm: the speed axis [0, top × rated] [rpm]; natural_hz: the drawn natural
    frequencies [Hz] with mode names, and the crossings are theirs; next_full_fe_hz:
    the first full-FE mode outside the reduced model [Hz].

    In the vertical plane natural_hz are the reduced model's N + 2 coupled modes
    (:attr:`Result.frequencies.coupled`) and ``rigid_count`` is 0. For a machine
    analysed in space (every mount gives y) they are what the spatial checks judge:
    the six rigid-body modes (``Result.frequencies.rigid_body``: S301–S306, I201–I206),
    then the frame's modes in space, the spatial coupled modes named by its vertical or lateral
    bending or torsion, in ascending order (S310–S312); ``rigid_count`` is 6. They
    replace the vertical-plane model's coupled modes, which are not drawn: its bounce
    and pitch lie on the spatial ones and its bending lines a few per cent off them,
    each with its own label and crossings, would crowd the diagram.
    """

    picture: ClassVar[str] = "interference"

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
    rigid_count: int = 0

    @property
    def spatial(self) -> bool:
        """Whether natural_hz are the spatial model's modes (six rigid-body modes, then bending in space)."""
        return self.rigid_count > 0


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

    scale: s [-] (includes 1 exactly); frequencies_hz: (len(scale), N + 2) the
    vertical-plane model's coupled modes, ascending in each row [Hz]; names at
    s = 1; bands: the excitations' keep-clear bands; isolation_hz: rotor frequency /
    isolation ratio, the most a rigid-body frequency may be [Hz]; mount_stiffness:
    the one (vertical) stiffness [N/m] of every mount when they are all alike (for a
    kN/mm axis), else None.

    A machine analysed in space (every mount gives y) adds the spatial model with
    every mount's three stiffnesses (vertical, lateral, longitudinal) times s:
    rigid_body_hz (len(scale), 6), the six rigid-body modes with the frame held
    rigid (:attr:`~dgvib.model.spatial.SpatialSet.rigid_body`, what S301–S306 and
    I201–I206 judge), and spatial_hz (len(scale), 6 + N), the spatial coupled modes
    (:attr:`~dgvib.model.spatial.SpatialSet.coupled`), ascending in each row, of
    which modes 7 on, the frame's bending in space, are what S310 judges; their names
    at s = 1. The picture draws those six and those bending modes in colour and keeps
    the vertical-plane model's curves, thin, dashed and grey, for comparison (on the
    log axes they stay apart from the spatial ones). None and () in the vertical plane.
    """

    picture: ClassVar[str] = "stiffness"

    machine: str
    scale: FloatArray
    frequencies_hz: FloatArray
    names: tuple[str, ...]
    bands: tuple[Band, ...]
    isolation_hz: float
    isolation_ratio: float
    separation: float
    mount_stiffness: float | None
    rigid_body_hz: FloatArray | None = None
    rigid_body_names: tuple[str, ...] = ()
    spatial_hz: FloatArray | None = None
    spatial_names: tuple[str, ...] = ()

    @property
    def spatial(self) -> bool:
        """Whether the spatial model's frequencies are there (a machine analysed in space)."""
        return self.spatial_hz is not None


@dataclass(frozen=True)
class RigidModesData:
    """The six rigid-body modes of a spatial machine, for a plan (x–y) and an end (y–z) view.

    frequencies_hz (6,) ascending [Hz], names ("sway", "roll", …) and shapes (6, 6): column k the
    M-normalised shape of mode k over (u_x, u_y, u_z, θ_x, θ_y, θ_z) at the centre of mass
    (:attr:`dgvib.model.spatial.SpatialSet.rigid_body`). The set is drawn as a box x_range ×
    (−half_width, half_width) × z_range [m]: the frame's stations, the mounts' largest |y| and from
    the lowest mount to as high again above the centre of mass; corners (8, 3) [m], joined by
    ``edges`` (pairs of corner indices). centre (3,) [m]: the centre of mass; mounts (n, 3) [m]: every
    physical mount. size [m]: the box's larger dimension across (width or height); scale (6,): the
    factor on each shape that moves the farthest corner by fraction × size. displaced_corners (6, 8, 3),
    displaced_mounts (6, n, 3), displaced_centre (6, 3) [m]: the points in each scaled mode,
    r + u + θ × (r − C) (:func:`rigid_motion`).
    """

    picture: ClassVar[str] = "rigid"

    machine: str
    frequencies_hz: FloatArray
    names: tuple[str, ...]
    shapes: FloatArray
    x_range: tuple[float, float]
    half_width: float
    z_range: tuple[float, float]
    centre: FloatArray
    mounts: FloatArray
    corners: FloatArray
    edges: tuple[tuple[int, int], ...]
    size: float
    fraction: float
    scale: FloatArray
    displaced_corners: FloatArray
    displaced_mounts: FloatArray
    displaced_centre: FloatArray


@dataclass(frozen=True)
class ElasticModesData:
    """The spatial model's coupled modes beyond the six rigid-body ones, as the motion of the frame's axis.

    x (n,) [m]: stations along the axis, evenly over the frame (``length`` [m] from its first station),
    the axis at (x, 0, frame_z [m]). Per drawn mode (rows, ascending frequency): numbers, the coupled
    mode's number from 1 (7 on, as the checks count them); frequencies_hz [Hz]; names ("bending 1",
    "lateral 1", "torsion 1", …); shapes (6 + N + L + T, modes): the M-normalised mode vectors
    (:attr:`~dgvib.model.spatial.SpatialSet.coupled`), signs kept. lateral and vertical (modes, n) [m]:
    the axis's displacement u_y(x) and u_z(x), the shape times ``scale`` (modes,); twist (modes, n) [rad]:
    the section's rotation θ_x(x) times ``twist_scale``, equal to ``scale``: one factor per mode, so that
    the larger of its largest |u_y|, |u_z| and its largest |θ_x|·radius is fraction × length; radius [m]:
    half the mounts' lateral spread (0.1 × length when every mount is on the centre line).
    mounts (n, 3) [m]: every physical mount, drawn at rest for reference.
    """

    picture: ClassVar[str] = "elastic"

    machine: str
    x: FloatArray
    length: float
    frame_z: float
    numbers: tuple[int, ...]
    frequencies_hz: FloatArray
    names: tuple[str, ...]
    shapes: FloatArray
    lateral: FloatArray
    vertical: FloatArray
    twist: FloatArray
    scale: FloatArray
    fraction: float
    radius: float
    mounts: FloatArray

    @property
    def count(self) -> int:
        """The number of drawn modes."""
        return len(self.names)

    @property
    def twist_scale(self) -> FloatArray:
        """The twist's factor per mode: the translations' (``scale``), one scale for the whole mode. [-]"""
        return self.scale

    @property
    def relative_twist(self) -> FloatArray:
        """twist_scale / scale per mode: 1, the twist drawn on the translations' scale. [-]"""
        return np.asarray(self.twist_scale / self.scale, dtype=float)


@dataclass(frozen=True)
class Pictures:
    """The data of every picture of one machine, and the sweep behind the response.

    ``response`` and ``sweep`` are None, with the reason in ``response_note``,
    when the response cannot be computed (mounts without damping); ``rigid`` and
    ``elastic`` are None for a machine analysed in the vertical plane.
    """

    picture: ClassVar[str] = "all"

    modes: ModesData
    response: ResponseData | None
    response_note: str
    interference: InterferenceData
    stiffness: StiffnessData
    sweep: Sweep | None = None
    rigid: RigidModesData | None = None
    elastic: ElasticModesData | None = None


@dataclass(frozen=True)
class DecompositionData:
    """A measured deflection shape and its fitted parts along the frame (``dgvib decompose --plot``).

    x [m] along the frame; total, rigid (bounce + pitch) and bending g·A_φ: the
    fitted curves, and measured at measured_x [m]: the survey's values, all in
    the survey's unit and convention (``unit``), shown as ``values``:
    "magnitude" (fit with phases), "signed (in phase)" or "signed". x_ref [m]:
    the reference of x in the fit (``x_ref_is``); r2: R² of the fit [-], NaN
    when undefined.
    """

    picture: ClassVar[str] = "decomposition"

    file: str
    x: FloatArray
    total: FloatArray
    rigid: FloatArray
    bending: FloatArray
    measured_x: FloatArray
    measured: FloatArray
    x_ref: float
    x_ref_is: str
    values: str
    quantity: str
    convention: str
    unit: str
    r2: float


PictureData = ModesData | ResponseData | InterferenceData | StiffnessData | RigidModesData | ElasticModesData | Pictures


# ----------------------------------------------------------------------------- shared steps


def _analysed(machine: Machine, result: Result | None) -> Result:
    if result is not None:
        return result
    from dgvib.analysis.check import analyse

    return analyse(machine)


def _mounted(machine: Machine, mounted: MountedSet | None) -> MountedSet:
    return mounted if mounted is not None else mounted_set(_at_rotor(machine))


def run_sweep(machine: Machine, points: int = SWEEP_POINTS) -> Sweep:
    """The run-up of the response picture: the default range of `dgvib sweep` at ``points`` speeds.

    Raises
    ------
    ModelError
        When the mounts have no damping (unbounded resonances).
    """
    from dgvib.analysis.runup import sweep

    # The peaks' speeds join the curve's, so each marker lies on the drawn curve.
    return sweep(machine, points=points, with_peaks=True)


def _at_rotor(machine: Machine) -> Machine:
    """The machine with its mounts' tables at the rotor's frequency: the models whose mode shapes the pictures
    draw (the check's natural frequencies each take the stiffness at their own frequency)."""
    return machine.at_frequency(machine.rotor.speed / 60.0)


def sweep_or_note(machine: Machine, points: int = SWEEP_POINTS) -> tuple[Sweep | None, str]:
    """The run-up, or None and the reason why it is impossible (:func:`run_sweep`)."""
    try:
        return run_sweep(machine, points), ""
    except ModelError as exc:
        return None, exc.message


def _zero_crossings(x: FloatArray, y: FloatArray) -> FloatArray:
    """Positions where y changes sign, by linear interpolation. [m]"""
    s = np.sign(y)
    i = np.nonzero(s[:-1] * s[1:] < 0)[0]
    return np.asarray(x[i] - y[i] * (x[i + 1] - x[i]) / (y[i + 1] - y[i]), dtype=float)


# ----------------------------------------------------------------------------- one picture each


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
    # Scale each shape by its largest value, so that max|y| = 1 and that value is positive.
    scale = np.empty(freqs.size)
    for j in range(freqs.size):
        k = int(np.argmax(np.abs(shapes[:, j])))
        scale[j] = 1.0 / shapes[k, j]
    rotor = machine.rotor
    return ModesData(
        machine=machine.machine.name,
        stations=stations,
        centre_of_mass=ms.centre_of_mass,
        mounts=tuple(
            Mark(m.name, m.x, float(scalar(m.stiffness) or 0.0), m.count, "mount", float(scalar(m.loss_factor) or 0.0))
            for m in machine.mounts
        ),
        masses=tuple(Mark(m.name, m.x, m.mass, 1, "mass") for m in fr.masses),
        loads=tuple(Mark(h.name, h.x, 0.0, 1, h.kind) for h in ms.harmonics),
        x=x,
        g=g,
        bending_hz=np.sqrt(ms.modes.C / ms.modes.M) / _TWO_PI,
        nodes=_zero_crossings(x, g[:, 0]),
        g_at_rotor=float(ms.modes.at([rotor.x])[0, 0]),
        rotor_x=rotor.x,
        shapes=shapes * scale[None, :],
        amplitudes=vectors * scale[None, :],
        frequencies_hz=freqs,
        names=tuple(m.name for m in r.modes),
        share=tuple(m.shares[m.name] for m in r.modes),
    )


def response_data(sweep: Sweep) -> ResponseData:
    """The run-up picture's arrays from a sweep (:func:`dgvib.analysis.runup.sweep`), in m r.m.s."""
    return ResponseData(
        machine=sweep.machine,
        rpm=np.asarray(sweep.rpm, dtype=float),
        largest=sweep.largest,
        per_location=np.asarray(sweep.displacement, dtype=float),
        locations=tuple(n for n, _ in sweep.locations),
        natural_hz=sweep.natural_frequencies,
        natural_rpm=tuple(60.0 * f for f in sweep.natural_frequencies),
        mode_names=sweep.mode_names,
        rated_rpm=sweep.rated_rpm,
        separation=sweep.separation,
        band_rpm=sweep.operating_band,
        peaks=tuple(PeakMark(p.rpm, p.amplitude, p.mode, p.harmonic, p.location) for p in sweep.peaks),
        harmonics=tuple(h[0] for h in sweep.harmonics),
        at_rated=float(np.interp(sweep.rated_rpm, sweep.rpm, sweep.largest)),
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


def interference_data(machine: Machine, result: Result | None = None, *, top: float | None = None) -> InterferenceData:
    """The Campbell diagram: natural frequencies, excitation lines and their crossings.

    The vertical-plane model's coupled modes, or for a machine analysed in space the six
    rigid-body modes and the spatial bending modes that the spatial checks judge
    (:class:`InterferenceData`). ``top``: end of the speed axis as a multiple of the rated
    speed [-]; default that of :func:`dgvib.analysis.runup.default_top` (1.25, or past the
    operating band).
    """
    from dgvib.analysis.runup import default_top

    top = default_top(machine) if top is None else top
    r = _analysed(machine, result)
    rated = machine.rotor.speed
    sep = machine.criteria.separation
    top_rpm = top * rated
    freq = r.frequencies
    if freq.rigid_body and r.rigid_body is not None:  # in space: the rigid-body modes, then the frame's (coupled)
        rb = r.rigid_body
        frame_modes = rb.frame_modes
        natural = (*freq.rigid_body, *(f for f, _ in frame_modes))
        names = (*freq.rigid_body_names, *(n for _, n in frame_modes))
    else:
        natural, names = freq.coupled, tuple(m.name for m in r.modes)
    lines = excitation_lines(machine)
    return InterferenceData(
        machine=r.machine,
        rpm=np.array([0.0, top_rpm]),
        rated_rpm=rated,
        separation=sep,
        band_rpm=(rated * (1.0 - sep), rated * (1.0 + sep)),
        natural_hz=natural,
        names=names,
        next_full_fe_hz=freq.next_full_fe,
        lines=lines,
        crossings=_crossings(lines, natural, names, rated, sep, top_rpm),
        rigid_count=len(freq.rigid_body),
    )


def _crossings(
    lines: Sequence[ExcitationLine],
    natural_hz: Sequence[float],
    names: Sequence[str],
    rated: float,
    separation: float,
    top_rpm: float,
) -> tuple[Crossing, ...]:
    """Where each order line meets each natural frequency up to ``top_rpm`` [rpm], by speed."""
    out = []
    for line in lines:
        if line.order is None:
            continue
        for f, name in zip(natural_hz, names):
            n = 60.0 * f / line.order
            if 0.0 < n <= top_rpm:
                out.append(Crossing(line.name, line.order, name, f, n, abs(n / rated - 1.0) < separation))
    return tuple(sorted(out, key=lambda c: c.rpm))


def _scaled_frequencies(ms: MountedSet, s: FloatArray) -> FloatArray:
    """Coupled natural frequencies with every mount stiffness times s[i], one row per factor. [Hz]"""
    psi = ms.mount_rows
    c_mount = ms.mount_stiffness.real * ms.counts
    out = np.empty((s.size, ms.mr.shape[0]))
    for i, factor in enumerate(s):
        kr = np.asarray(reduced.reduced_stiffness(ms.modes.C, psi, factor * c_mount), dtype=float)
        try:
            p, _ = reduced.natural_frequencies(kr, ms.mr)
        except np.linalg.LinAlgError:
            raise ModelError(NOT_HELD, key="mounts") from None
        out[i] = p / _TWO_PI
    return out


#: Factors of the stiffness map of a machine whose mounts give tables over frequency: fewer, each frequency on
#: it being a self-consistent solve of its own (the curves are smooth).
TABLE_STIFFNESS_SCALES = np.unique(np.append(np.logspace(-1.0, 1.0, 25), 1.0))


def _tables_scaled_frequencies(
    machine: Machine, ms: MountedSet, ss: SpatialSet | None, s: FloatArray
) -> tuple[FloatArray, FloatArray | None, FloatArray | None]:
    """:func:`_scaled_frequencies` and :func:`_spatial_scaled_frequencies` of a machine whose mounts give tables
    over frequency: with every table (and number) times s[i], each frequency with the scaled tables at itself
    (:mod:`dgvib.model.over_frequency`), each factor's solve started from the previous factor's answer."""
    from dgvib.analysis.tolerance import times
    from dgvib.model.over_frequency import PlaneOverFrequency, SpaceOverFrequency

    plane = np.empty((s.size, ms.mr.shape[0]))
    rigid_hz = np.empty((s.size, 6)) if ss is not None else None
    coupled_hz = np.empty((s.size, ss.mr.shape[0])) if ss is not None else None
    starts: list[FloatArray | None] = [None, None, None]
    try:
        for i, factor in enumerate(s):
            scaled = machine.model_copy(update={"mounts": [times(m, float(factor)) for m in machine.mounts]})
            plane[i] = starts[0] = PlaneOverFrequency(scaled, ms).natural_hz(starts[0])
            if ss is not None and rigid_hz is not None and coupled_hz is not None:
                space = SpaceOverFrequency(scaled, ss)
                rigid_hz[i] = starts[1] = space.natural_hz(starts[1], rigid=True)
                coupled_hz[i] = starts[2] = space.natural_hz(starts[2])
    except np.linalg.LinAlgError:
        raise ModelError(NOT_HELD, key="mounts") from None
    return plane, rigid_hz, coupled_hz


def _spatial_scaled_frequencies(ss: SpatialSet, s: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The six rigid-body and the 6 + N spatial coupled frequencies with every mount's three stiffnesses
    times s[i], one row per factor. [Hz]

    K(s) = K_frame + s·K_mounts with K_mounts = Σ_i Φ_iᵀ k_i Φ_i over every physical mount and
    K_frame = diag(0, C_k) over every family's modes (:func:`dgvib.model.spatial.spatial_set`); the rigid body's, the frame held
    rigid, is s·K_mounts[:6, :6], the frame having no stiffness in the rigid coordinates.
    """
    phi = ss.mount_maps()
    k_mounts = np.einsum("nai,nab,nbj->ij", phi, ss.stiffnesses, phi)
    k_mounts = 0.5 * (k_mounts + k_mounts.T)
    k_frame = np.diag(ss.frame_stiffness)
    rigid_hz = np.empty((s.size, 6))
    coupled_hz = np.empty((s.size, k_mounts.shape[0]))
    for i, factor in enumerate(s):
        try:
            rigid_hz[i] = rigid.rigid_body_modes(ss.mr[:6, :6], factor * k_mounts[:6, :6])[0]
            coupled_hz[i] = rigid.rigid_body_modes(ss.mr, k_frame + factor * k_mounts)[0]
        except np.linalg.LinAlgError:
            raise ModelError(NOT_HELD, key="mounts") from None
    return rigid_hz, coupled_hz


def stiffness_data(
    machine: Machine,
    result: Result | None = None,
    *,
    mounted: MountedSet | None = None,
    spatial: SpatialSet | None = None,
    scales: Sequence[float] | FloatArray | None = None,
) -> StiffnessData:
    """Coupled natural frequencies with every mount stiffness scaled by s (the frame unchanged).

    K_r(s) = diag(C_k) + Σ s·C_i·ψ_iψ_iᵀ (:func:`dgvib.physics.reduced.reduced_stiffness`);
    the bending modes g_k do not depend on the mounts, so one FE solve serves every s. A machine
    analysed in space adds the spatial model's six rigid-body and 6 + N coupled frequencies with
    all three stiffnesses of every mount times s (:func:`_spatial_scaled_frequencies`); ``spatial``:
    its :class:`~dgvib.model.spatial.SpatialSet` (built when not given).

    Raises
    ------
    ValueError
        When a factor in ``scales`` is not positive and finite.
    ModelError
        When the mounts do not hold the frame at some factor.
    """
    from dgvib.model.mounted import excitations

    r = _analysed(machine, result)
    ms = _mounted(machine, mounted)
    s = np.asarray(STIFFNESS_SCALES if scales is None else scales, dtype=float)
    if s.ndim != 1 or s.size == 0 or not np.all(np.isfinite(s) & (s > 0)):
        raise ValueError("scales must be positive and finite")
    ss = (spatial if spatial is not None else spatial_set(_at_rotor(machine), ms)) if machine.spatial else None
    rigid_hz = coupled_hz = None
    if machine.frequency_dependent:  # each frequency with the scaled tables at itself, as check's
        s = s if scales is not None else TABLE_STIFFNESS_SCALES
        out, rigid_hz, coupled_hz = _tables_scaled_frequencies(machine, ms, ss, s)
    else:
        out = _scaled_frequencies(ms, s)
        if ss is not None:
            rigid_hz, coupled_hz = _spatial_scaled_frequencies(ss, s)
    sep = machine.criteria.separation
    bands = tuple(
        Band(e.name, e.frequency, e.frequency * (1.0 - sep), e.frequency * (1.0 + sep)) for e in excitations(machine)
    )
    stiff = {m.stiffness if isinstance(m.stiffness, float) else None for m in machine.mounts}  # a table: none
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
        rigid_body_hz=rigid_hz,
        rigid_body_names=tuple(ss.rigid_body.names) if ss is not None else (),
        spatial_hz=coupled_hz,
        spatial_names=tuple(ss.coupled.names) if ss is not None else (),
    )


def rigid_motion(q: FloatArray, points: FloatArray, centre: FloatArray) -> FloatArray:
    """Motion u + θ × (r − C) of ``points`` (n, 3) [m] of the rigid body in q = (u [m], θ [rad]) at C. [m], (n, 3)"""
    return rigid.mount_deflections(q, points, centre)


def box_edges() -> tuple[tuple[int, int], ...]:
    """The 12 edges of a box whose corner i is (x_a, y_b, z_c) with i = 4a + 2b + c: corners one bit apart."""
    return tuple((i, i | bit) for bit in (4, 2, 1) for i in range(8) if not i & bit)


def _outline(
    stations: FloatArray, mounts: FloatArray, centre: FloatArray
) -> tuple[tuple[float, float], float, tuple[float, float]]:
    """The box drawn for the set: x range [m], lateral half-width [m], z range [m] (see :class:`RigidModesData`)."""
    x_range = (float(stations[0]), float(stations[-1]))
    length = x_range[1] - x_range[0]
    # Mounts all on the centre line (held by their inclination) still give the box a width.
    half_width = float(np.max(np.abs(mounts[:, 1]))) or 0.1 * length
    bottom = float(mounts[:, 2].min())
    top = max(float(mounts[:, 2].max()), 2.0 * float(centre[2]) - bottom)
    if top <= bottom:  # the centre of mass in the mount plane: a box as high as it is wide
        top = bottom + 2.0 * half_width
    return x_range, half_width, (bottom, top)


def rigid_modes_data(
    machine: Machine,
    *,
    mounted: MountedSet | None = None,
    spatial: SpatialSet | None = None,
    fraction: float = RIGID_DISPLACEMENT,
) -> RigidModesData | None:
    """The six rigid-body modes in space, each scaled so its farthest outline corner moves fraction × size.

    None for a machine analysed in the vertical plane (no mount gives y).

    Raises
    ------
    ModelError
        When the mounts do not hold the set (:attr:`~dgvib.model.spatial.SpatialSet.rigid_body`).
    """
    if not machine.spatial:
        return None
    ss = spatial if spatial is not None else spatial_set(machine, _mounted(machine, mounted))
    modes = ss.rigid_body
    centre = np.asarray(ss.centre, dtype=float)
    mounts = np.asarray(ss.positions, dtype=float)
    x_range, half_width, z_range = _outline(np.asarray(machine.frame.stations, dtype=float), mounts, centre)
    corners = np.array(
        [(x, y, z) for x in x_range for y in (-half_width, half_width) for z in z_range],
        dtype=float,
    )
    size = max(2.0 * half_width, z_range[1] - z_range[0])
    count = modes.frequencies_hz.size
    scale = np.empty(count)
    moved_corners = np.empty((count, *corners.shape))
    moved_mounts = np.empty((count, *mounts.shape))
    moved_centre = np.empty((count, 3))
    for k in range(count):
        farthest = float(np.max(np.linalg.norm(rigid_motion(modes.shapes[:, k], corners, centre), axis=1)))
        scale[k] = fraction * size / farthest
        q = scale[k] * modes.shapes[:, k]
        moved_corners[k] = corners + rigid_motion(q, corners, centre)
        moved_mounts[k] = mounts + rigid_motion(q, mounts, centre)
        moved_centre[k] = centre + q[:3]
    return RigidModesData(
        machine=machine.machine.name,
        frequencies_hz=np.asarray(modes.frequencies_hz, dtype=float),
        names=tuple(modes.names),
        shapes=np.asarray(modes.shapes, dtype=float),
        x_range=x_range,
        half_width=half_width,
        z_range=z_range,
        centre=centre,
        mounts=mounts,
        corners=corners,
        edges=box_edges(),
        size=size,
        fraction=fraction,
        scale=scale,
        displaced_corners=moved_corners,
        displaced_mounts=moved_mounts,
        displaced_centre=moved_centre,
    )


def decomposition_data(d: Decomposition, points: int = DECOMPOSITION_POINTS) -> DecompositionData:
    """The fitted shape y(x) = g(x)·A_φ + A_y + (x − x_ref)·A_α and its parts at ``points`` positions.

    With phases the magnitudes are shown, otherwise the signed real values.
    """
    a_phi, a_y, a_alpha = d.result.amplitudes
    x = np.linspace(d.start, d.start + d.length, points)
    g = d.shape_at(x)
    total = g * a_phi + a_y + (x - d.x_ref) * a_alpha
    rigid = a_y + (x - d.x_ref) * a_alpha
    bending = g * a_phi
    show = np.abs if d.mode == "phase" else np.real
    values = "magnitude" if d.mode == "phase" else "signed (in phase)" if d.mode == "magnitudes" else "signed"
    return DecompositionData(
        file=d.file,
        x=x,
        total=show(total),
        rigid=show(rigid),
        bending=show(bending),
        measured_x=d.points.x,
        measured=show(d.y),
        x_ref=d.x_ref,
        x_ref_is=d.x_ref_is,
        values=values,
        quantity=d.survey.quantity,
        convention=d.survey.convention,
        unit=d.unit,
        r2=float(d.result.r2),
    )


# ----------------------------------------------------------------------------- every picture


def pictures(
    machine: Machine, result: Result | None = None, *, sweep: Sweep | None = None, sweep_points: int = SWEEP_POINTS
) -> Pictures:
    """Every picture's data. Computes the analysis and the sweep when not given.

    A sweep that is impossible (no mount damping: unbounded resonances) gives
    ``response = None`` and the reason in ``response_note``; a machine analysed in
    the vertical plane gives ``rigid = None``. A machine whose mounts give tables over
    frequency has its mode shapes drawn from the models at the rotor's frequency and
    labelled with the check's frequencies, each with the tables at itself.
    """
    r = _analysed(machine, result)
    note = ""
    if sweep is None:
        sweep, note = sweep_or_note(machine, sweep_points)
    model = _at_rotor(machine)
    ms = mounted_set(model)
    ss = spatial_set(model, ms) if model.spatial else None
    return Pictures(
        modes=_labelled(machine, r, modes_data(model, r, mounted=ms)),
        response=response_data(sweep) if sweep is not None else None,
        response_note=note,
        interference=interference_data(model, r),
        stiffness=stiffness_data(machine, r, mounted=ms, spatial=ss),
        sweep=sweep,
        rigid=_labelled(machine, r, rigid_modes_data(model, mounted=ms, spatial=ss)),
        elastic=_labelled(machine, r, elastic_modes_data(model, mounted=ms, spatial=ss)),
    )


_Labelled = TypeVar("_Labelled", bound="ModesData | RigidModesData | ElasticModesData | None")


def _labelled(machine: Machine, r: Result, data: _Labelled) -> _Labelled:
    """``data`` labelled with the check's frequencies where the mounts give tables over frequency (its shapes
    are the models' at the rotor's frequency, its own frequencies theirs too); else as it is."""
    if data is None or not machine.frequency_dependent:
        return data
    if isinstance(data, ModesData):
        return replace(data, frequencies_hz=np.asarray(r.frequencies.coupled, dtype=float))
    assert r.rigid_body is not None
    if isinstance(data, RigidModesData):
        return replace(data, frequencies_hz=np.asarray(r.rigid_body.frequencies_hz, dtype=float))
    coupled = np.asarray(r.rigid_body.coupled_hz, dtype=float)
    return replace(data, frequencies_hz=coupled[np.asarray(data.numbers, dtype=int) - 1])


def picture(
    machine: Machine, kind: Kind = "all", *, result: Result | None = None, sweep: Sweep | None = None
) -> PictureData:
    """The data of one kind of picture of ``machine``; "all": :class:`Pictures`.

    Raises
    ------
    ModelError
        For an ill-posed model, for "response" when the mounts have no damping, and for
        "rigid" when the machine is analysed in the vertical plane.
    ValueError
        For an unknown ``kind``.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r}; use one of {', '.join(KINDS)}")
    if kind == "response":
        return response_data(sweep if sweep is not None else run_sweep(machine))
    model = _at_rotor(machine)
    if kind in ("rigid", "elastic"):
        data: RigidModesData | ElasticModesData | None = (
            rigid_modes_data(model) if kind == "rigid" else elastic_modes_data(model)
        )
        if data is None:
            raise ModelError(NOT_SPATIAL if kind == "rigid" else NOT_SPATIAL_ELASTIC, key="mounts")
        # Labelled with the check's frequencies where the tables make them differ from the model's.
        return _labelled(machine, _analysed(machine, result), data) if machine.frequency_dependent else data
    r = _analysed(machine, result)
    if kind == "modes":
        return _labelled(machine, r, modes_data(model, r))
    if kind == "interference":
        return interference_data(model, r)
    if kind == "stiffness":
        return stiffness_data(machine, r)
    return pictures(machine, r, sweep=sweep)


# ----------------------------------------------------------------------------- the elastic modes in space

#: Points along the frame's axis of the elastic-mode picture, evenly spaced over the frame. [-]
ELASTIC_POINTS = 201
#: The elastic-mode picture moves the axis's farthest point by this fraction of the frame's length. [-]
ELASTIC_DISPLACEMENT = 0.08
#: The names of the six rigid-body modes (:data:`dgvib.physics.rigid.MODE_NAMES`): every other coupled
#: mode is one of the frame's (bending k, lateral k, torsion k).
RIGID_BODY_NAMES = frozenset(rigid.MODE_NAMES)

#: Why there is no elastic-mode picture of a machine analysed in the vertical plane.
NOT_SPATIAL_ELASTIC = (
    "the elastic mode picture is of the spatial model, and no mount gives y: give every [[mounts]] entry "
    "its lateral position y (m), with stiffness_lateral and stiffness_longitudinal"
)


def elastic_modes(ss: SpatialSet) -> NDArray[np.int64]:
    """Indices (from 0, ascending frequency) of the coupled modes that are not rigid-body modes: those
    whose name is not one of the six rigid-body words (in practice modes 7 on)."""
    return np.array([j for j, name in enumerate(ss.coupled.names) if name not in RIGID_BODY_NAMES], dtype=np.int64)


def axis_motion(ss: SpatialSet, x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Maps (len(x), 6 + N + L + T) from the reduced coordinates to the frame axis's lateral u_y [m],
    vertical u_z [m] and twist θ_x [rad] at stations ``x`` [m] (:func:`~dgvib.model.spatial.point_maps`
    at (x, 0, z_f), row 0 of :func:`~dgvib.model.spatial.rotation_map` at every x)."""
    points = np.column_stack([x, np.zeros_like(x), np.full_like(x, ss.frame_z)])
    maps = point_maps(ss, points)
    twist = ss.model.rotations(x)[:, 0, :] @ ss.basis  # every station at once
    return maps[:, 1, :], maps[:, 2, :], twist


def twist_radius(positions: FloatArray, length: float) -> float:
    """The twist's lever arm [m]: half the mounts' lateral spread, (max y − min y)/2, or 0.1 × length
    when every mount is on the centre line."""
    half = 0.5 * float(np.ptp(positions[:, 1])) if positions.size else 0.0
    return half if half > 0.0 else 0.1 * length


def elastic_modes_data(
    machine: Machine,
    *,
    mounted: MountedSet | None = None,
    spatial: SpatialSet | None = None,
    fraction: float = ELASTIC_DISPLACEMENT,
    points: int = ELASTIC_POINTS,
) -> ElasticModesData | None:
    """The spatial coupled modes beyond the six rigid-body ones as the frame axis's lateral and vertical
    displacement and twist along x, scaled to fraction × the frame's length (:class:`ElasticModesData`).

    None for a machine analysed in the vertical plane (no mount gives y). ``spatial``: its
    :class:`~dgvib.model.spatial.SpatialSet` (built when not given); ``points``: stations along the axis.

    Raises
    ------
    ModelError
        When the mounts do not hold the set (:attr:`~dgvib.model.spatial.SpatialSet.coupled`).
    """
    if not machine.spatial:
        return None
    ss = spatial if spatial is not None else spatial_set(machine, _mounted(machine, mounted))
    stations = np.asarray(machine.frame.stations, dtype=float)
    length = float(stations[-1] - stations[0])
    x = np.linspace(float(stations[0]), float(stations[-1]), points)
    chosen = elastic_modes(ss)
    shapes = np.asarray(ss.coupled.shapes, dtype=float)[:, chosen]
    lateral_map, vertical_map, twist_map = axis_motion(ss, x)
    lateral, vertical, twist = lateral_map @ shapes, vertical_map @ shapes, twist_map @ shapes
    radius = twist_radius(np.asarray(ss.positions, dtype=float), length)
    # One factor per mode for translations and twist: the larger of its largest |u| and |θ|·radius goes to the
    # target, so a bending mode's twist is drawn as small as it is (the attacker probe misread "×262").
    reach = np.max(np.concatenate([np.abs(lateral), np.abs(vertical), np.abs(twist) * radius]), axis=0, initial=0.0)
    scale = fraction * length / np.maximum(reach, 1e-300)
    return ElasticModesData(
        machine=machine.machine.name,
        x=x,
        length=length,
        frame_z=float(ss.frame_z),
        numbers=tuple(int(j) + 1 for j in chosen),
        frequencies_hz=np.asarray(ss.coupled.frequencies_hz, dtype=float)[chosen],
        names=tuple(ss.coupled.names[int(j)] for j in chosen),
        shapes=shapes,
        lateral=(lateral * scale).T,
        vertical=(vertical * scale).T,
        twist=(twist * scale).T,
        scale=scale,
        fraction=fraction,
        radius=radius,
        mounts=np.asarray(ss.positions, dtype=float),
    )


def elastic_picture(machine: Machine, *, spatial: SpatialSet | None = None) -> ElasticModesData:
    """:func:`elastic_modes_data`, refused for a machine analysed in the vertical plane.

    Raises
    ------
    ModelError
        When no mount gives y (:data:`NOT_SPATIAL_ELASTIC`), or the mounts do not hold the set.
    """
    data = elastic_modes_data(machine, spatial=spatial)
    if data is None:
        raise ModelError(NOT_SPATIAL_ELASTIC, key="mounts")
    return data
