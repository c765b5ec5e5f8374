"""Damped response over a range of shaft speeds (run-up), with its peaks.

Orchestration over :mod:`dgvib.model.mounted` (no I/O, no rendering): every harmonic
load is solved at every speed; values combine over harmonics as overall r.m.s.
(:func:`dgvib.physics.response.overall_rms`). Rendered by :mod:`dgvib.report.runup_tables`,
drawn by :mod:`dgvib.plot.figures`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from dgvib.analysis.result import PlausibilityWarning, modes_kept
from dgvib.errors import ModelError
from dgvib.io.locate import line_of
from dgvib.io.machine import Machine
from dgvib.model import mounted
from dgvib.model.mounted import MountedSet, mounted_set
from dgvib.physics import frame, response

FloatArray = NDArray[np.float64]
#: A progress callback: (speeds solved, speeds in all).
Progress = Callable[[int, int], None]

#: Default top of the range as a multiple of the rated speed (docs/model.md §4.6).
DEFAULT_TOP = 1.25
DEFAULT_POINTS = 91
#: Speeds searched for peaks, whatever the output's resolution, plus a dense
#: cluster around every speed where an order meets a natural frequency.
_SEARCH_POINTS = 2001
_CLUSTER = np.linspace(-0.3, 0.3, 121)
#: Highest speed swept, the bound of [rotor] speed. [rpm]
MAX_RPM = 1e6


@dataclass(frozen=True)
class Peak:
    """A resonance peak of the largest frame amplitude over speed.

    rpm: shaft speed of the peak; amplitude: largest overall r.m.s.
    displacement [m] there, at ``location``; harmonic: the load that dominates
    it, at frequency_hz; mode: the coupled mode nearest that frequency, e.g.
    "coupled 1 (pitch)", at natural_frequency_hz.
    """

    rpm: float
    amplitude: float
    location: str
    harmonic: str
    frequency_hz: float
    mode: str
    natural_frequency_hz: float


@dataclass(frozen=True)
class Sweep:
    """The response of one machine over shaft speed, overall r.m.s. over all harmonic loads.

    Arrays over speeds (k) and locations (frame ends and mounts, ``locations``):
    displacement [m] and velocity [m/s] r.m.s.; largest_displacement [m] and
    largest_x [m]: the largest r.m.s. displacement anywhere along the frame (FE
    nodes, points inside the elements, ends and mounts) and where; mount_forces [N] r.m.s. in ONE
    mount of each ``[[mounts]]`` entry; net_hull_force [N] r.m.s., |Σ F_i|, the net
    force into the seating; mount_force_sum [N] r.m.s., Σ |F_i|, the sum of mount
    force amplitudes; exciting_force [N] r.m.s. of the force loads (couples have
    none); transmissibility = net_hull_force / exciting_force (NaN without force).
    """

    file: str | None
    machine: str
    rated_rpm: float
    separation: float
    rpm: FloatArray
    locations: tuple[tuple[str, float], ...]
    mounts: tuple[str, ...]
    harmonics: tuple[tuple[str, str, float | None, float | None], ...]
    natural_frequencies: tuple[float, ...]
    mode_names: tuple[str, ...]
    displacement: FloatArray
    velocity: FloatArray
    largest_displacement: FloatArray
    largest_x: FloatArray
    mount_forces: FloatArray
    net_hull_force: FloatArray
    mount_force_sum: FloatArray
    exciting_force: FloatArray
    transmissibility: FloatArray
    peaks: tuple[Peak, ...]
    #: Bending modes of the reduced model, and the cut-off that chose them (None: explicit). [Hz]
    bending_modes: int = 1
    mode_cutoff_hz: float | None = None
    #: Plausibility warnings of the machine (as `check` gives them, but W108, which needs the full FE beam).
    warnings: tuple[PlausibilityWarning, ...] = ()

    @property
    def operating_band(self) -> tuple[float, float]:
        """Speeds the natural frequencies must keep clear of: rated × (1 ± separation). [rpm]"""
        return self.rated_rpm * (1.0 - self.separation), self.rated_rpm * (1.0 + self.separation)

    def in_band(self, rpm: float) -> bool:
        """True when ``rpm`` lies inside the operating band (at its edge a frequency check still passes)."""
        lo, hi = self.operating_band
        return lo < rpm < hi

    @property
    def modes_kept(self) -> str:
        """How many bending modes the reduced model has, and why."""
        return modes_kept(self.bending_modes, self.mode_cutoff_hz, self.separation)

    @property
    def largest(self) -> FloatArray:
        """Largest displacement r.m.s. anywhere along the frame at each speed. [m]"""
        return self.largest_displacement


@dataclass(frozen=True)
class _Solved:
    displacement: FloatArray
    velocity: FloatArray
    mount_forces: FloatArray
    net_hull_force: FloatArray
    mount_force_sum: FloatArray
    exciting_force: FloatArray
    per_harmonic: FloatArray  # largest 0-peak displacement of each harmonic alone, (H, k)


#: Speeds solved at once: bounds the complex (loads × speeds × points) arrays to ~10 MB.
_BLOCK = 1000


def _solve_in_blocks(
    ms: MountedSet, rpm: FloatArray, x: FloatArray, named: int, progress: Progress | None = None
) -> tuple[_Solved, FloatArray, FloatArray]:
    """:func:`_solve` over blocks of speeds, keeping the named locations and the largest along the frame.

    Returns the solution at the first ``named`` points, and the largest
    displacement over all points with its position, at every speed.
    """
    kept, largest, where = [], [], []
    for i in range(0, rpm.size, _BLOCK):
        part = _solve(ms, rpm[i : i + _BLOCK], x)
        largest.append(part.displacement.max(axis=1))
        where.append(x[part.displacement.argmax(axis=1)])
        # Copies, not views: a view would keep the whole block alive.
        kept.append(
            replace(part, displacement=part.displacement[:, :named].copy(), velocity=part.velocity[:, :named].copy())
        )
        if progress is not None:
            progress(min(i + _BLOCK, rpm.size), rpm.size)
    fields = _Solved.__dataclass_fields__
    joined = _Solved(
        *(np.concatenate([getattr(p, f) for p in kept], axis=1 if f == "per_harmonic" else 0) for f in fields)
    )
    return joined, np.concatenate(largest), np.concatenate(where)


def _solve(ms: MountedSet, rpm: FloatArray, x: FloatArray) -> _Solved:
    """Every harmonic at every speed, combined as overall r.m.s."""
    freqs, y, fm, hull, total, exc = [], [], [], [], [], []
    for h in ms.harmonics:
        a = ms.amplitudes(h, rpm)
        if not np.all(np.isfinite(a)):
            raise ModelError(
                f"undamped resonance in the speed range ({h.name}): the response is unbounded; give the mounts a loss_factor",
                key="mounts",
            )
        freqs.append(h.frequency_at(rpm))
        y.append(ms.deflection(a, x))
        fm.append(ms.mount_forces(a))
        hull.append(ms.hull_force_phasor(a))
        total.append(ms.mount_force_sum(a))
        exc.append(h.load_at(rpm, ms.rated_rpm) if h.kind != "moment" else np.zeros(rpm.shape))
    f = np.stack(freqs)  # (H, k)
    y_all, fm_all, hull_all, exc_all = np.stack(y), np.stack(fm), np.stack(hull), np.stack(exc)

    groups = mounted.coherent_groups(ms.harmonics)  # the rule of `dgvib check`

    def rms(values: NDArray[np.generic], derivative: int = 0) -> FloatArray:
        return response.overall_rms(values, f, groups, derivative)

    return _Solved(
        displacement=rms(y_all),
        velocity=rms(y_all, 1),
        mount_forces=rms(fm_all),
        net_hull_force=rms(hull_all),
        mount_force_sum=rms(np.stack(total)),
        exciting_force=rms(exc_all),
        per_harmonic=np.abs(y_all).max(axis=2),
    )


def default_top(machine: Machine) -> float:
    """End of the default speed range as a multiple of the rated speed: 1.25, or past the operating band. [-]"""
    return max(DEFAULT_TOP, 1.05 + machine.criteria.separation)


def sweep(
    machine: Machine,
    start: float = 0.0,
    stop: float | None = None,
    points: int = DEFAULT_POINTS,
    *,
    elements: int = frame.DEFAULT_ELEMENTS,
    with_peaks: bool = False,
    progress: Progress | None = None,
) -> Sweep:
    """Damped response of ``machine`` from ``start`` to ``stop`` rpm (default 1.25 × rated, or 5 % of rated past the operating band).

    ``with_peaks`` adds the speed of every peak found to the evenly spaced
    ``points``, so that a curve drawn through them passes through each peak.
    ``progress(done, total)`` is called as the speeds are solved (a progress bar).

    Raises
    ------
    ValueError
        For an empty or negative range or fewer than 2 points.
    ModelError
        For an undamped resonance inside the range.
    """
    rated = machine.rotor.speed
    top = default_top(machine) * rated if stop is None else float(stop)
    if not (np.isfinite(start) and np.isfinite(top)) or start < 0 or top <= start:
        raise ValueError(f"the speed range must satisfy 0 <= from < to, got {start:g} to {top:g} rpm")
    if top > MAX_RPM:
        raise ValueError(f"the speed range must end at or below {MAX_RPM:g} rpm (as [rotor] speed), got {top:g} rpm")
    if points < 2:
        raise ValueError(f"--points must be at least 2, got {points}")
    if all(m.loss_factor == 0 for m in machine.mounts):
        raise ModelError(
            "no mount has a loss_factor, so the response is unbounded at every resonance in the range; "
            "give the mounts a loss_factor (0.05-0.15 is typical of rubber)",
            key="mounts[0].loss_factor",
        )
    # Overflow at absurd magnitudes shows up as a ModelError, not as numpy warnings.
    with np.errstate(all="ignore"):
        try:
            return _sweep(machine, start, top, points, elements, with_peaks, progress)
        except np.linalg.LinAlgError:
            raise ModelError(
                "the response cannot be solved in this speed range (values far outside engineering magnitudes)",
                key="rotor",
            ) from None


def _sweep(
    machine: Machine, start: float, top: float, points: int, elements: int, with_peaks: bool, progress: Progress | None
) -> Sweep:
    rated = machine.rotor.speed
    # "auto" keeps the modes up to the cut-off of the highest excitation at the top of the range.
    ms = mounted_set(machine, elements, top_rpm=top)
    locations = mounted.locations(machine)
    named = len(locations)
    # The named locations first, then the frame's fine points for "largest along the frame".
    x = np.concatenate([[loc for _, loc in locations], mounted.frame_points(ms.modes.model.nodes)])
    point_names = [n for n, _ in locations] + [f"x = {v:.2f} m" for v in x[named:]]
    natural = ms.coupled.p / (2.0 * np.pi)
    mode_names = tuple(f"coupled {j + 1} ({name})" for j, name in enumerate(ms.coupled.names))
    # The peaks do not depend on the table's speeds: they are searched on their own grid.
    peaks = _peaks(ms, start, top, x, point_names, natural, mode_names)
    rpm = np.linspace(start, top, points)
    if with_peaks:
        rpm = np.union1d(rpm, [p.rpm for p in peaks])
    solved, largest, largest_x = _solve_in_blocks(ms, rpm, x, named, progress)
    if not all(np.all(np.isfinite(v)) for v in (largest, solved.velocity, solved.mount_forces, solved.net_hull_force)):
        culprit = ms.harmonics[int(np.argmax(np.nan_to_num(solved.per_harmonic, nan=np.inf).max(axis=1)))]
        raise ModelError(
            f"the response to {culprit.name} overflows floating point (a value far outside engineering magnitudes)",
            key=culprit.where,
            line=line_of(machine.source.lines, culprit.key) if machine.source else None,
        )
    with np.errstate(invalid="ignore", divide="ignore"):
        transmissibility = np.where(solved.exciting_force > 0, solved.net_hull_force / solved.exciting_force, np.nan)
    source = machine.source
    return Sweep(
        file=source.file if source else None,
        machine=machine.machine.name,
        rated_rpm=rated,
        separation=machine.criteria.separation,
        rpm=rpm,
        locations=locations,
        mounts=tuple(m.name for m in machine.mounts),
        harmonics=tuple((h.name, h.kind, h.order, h.frequency) for h in ms.harmonics),
        natural_frequencies=tuple(float(v) for v in natural),
        mode_names=mode_names,
        displacement=solved.displacement,
        velocity=solved.velocity,
        largest_displacement=largest,
        largest_x=largest_x,
        mount_forces=solved.mount_forces,
        net_hull_force=solved.net_hull_force,
        mount_force_sum=solved.mount_force_sum,
        exciting_force=solved.exciting_force,
        transmissibility=transmissibility,
        peaks=peaks,
        bending_modes=ms.modes.count,
        mode_cutoff_hz=ms.cutoff_hz,
        warnings=_warnings(machine, ms),
    )


def _warnings(machine: Machine, ms: MountedSet) -> tuple[PlausibilityWarning, ...]:
    """The plausibility warnings a sweep can give: every one but the reduction error's (W108)."""
    from dgvib.analysis import plausibility

    rigid = mounted.paper_model(ms, machine.rotor.x).rigid
    hz = (rigid[0] / (2.0 * np.pi), rigid[1] / (2.0 * np.pi))
    return plausibility.warnings(machine, ms.modes.m, hz, ())


def _search_grid(ms: MountedSet, start: float, stop: float, natural: FloatArray) -> FloatArray:
    """Evenly spaced speeds, and ±30 % around each speed where an order meets a natural frequency.

    A lightly damped resonance is narrow (half-power width ≈ η·n); the clusters
    find it however wide the range is.
    """
    parts = [np.linspace(start, stop, _SEARCH_POINTS)]
    for h in ms.harmonics:
        if h.order is not None:
            for f in natural:
                local = 60.0 * f / h.order * (1.0 + _CLUSTER)
                parts.append(local[(local > start) & (local < stop)])
    return np.unique(np.concatenate(parts))


def _peaks(
    ms: MountedSet,
    start: float,
    stop: float,
    x: FloatArray,
    names: list[str],
    natural: FloatArray,
    mode_names: tuple[str, ...],
) -> tuple[Peak, ...]:
    """Local maxima of the largest amplitude, found on a fine grid and refined by a bounded 1-D search."""
    from scipy.optimize import minimize_scalar
    from scipy.signal import find_peaks

    grid = _search_grid(ms, start, stop, natural)
    largest = _solve(ms, grid, x).displacement.max(axis=1)
    # Prominence keeps resonances and drops round-off ripples on a flat response.
    found, _ = find_peaks(largest, prominence=1e-3 * float(largest.max(initial=0.0)))
    out = []
    for i in found:
        lo, hi = float(grid[i - 1]), float(grid[i + 1])
        res = minimize_scalar(
            lambda n: -float(_solve(ms, np.array([n]), x).displacement.max()),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-6 * (hi - lo)},
        )
        rpm = float(res.x)
        solved = _solve(ms, np.array([rpm]), x)
        where = int(np.argmax(solved.displacement[0]))
        h = int(np.argmax(solved.per_harmonic[:, 0]))
        harmonic = ms.harmonics[h]
        f = float(harmonic.frequency_at(rpm))
        j = int(np.argmin(np.abs(natural - f)))
        out.append(
            Peak(
                rpm,
                float(solved.displacement[0, where]),
                names[where],
                harmonic.name,
                f,
                mode_names[j],
                float(natural[j]),
            )
        )
    return tuple(out)
