"""Damped response over a range of shaft speeds (run-up), with its peaks.

Orchestration over :mod:`dgvib.model.mounted` (no I/O, no rendering): every harmonic
load is solved at every speed; values combine over harmonics as overall r.m.s.
(:func:`dgvib.physics.response.overall_rms`). Rendered by :mod:`dgvib.report.runup_tables`,
drawn by :mod:`dgvib.plot.figures`.

Speeds are solved in blocks, the loads a coherent group after another
(:class:`dgvib.physics.response.RmsSum`): beyond the result (speeds × locations) the
working memory is about :data:`BLOCK_BYTES`, whatever the number of loads, bending modes
and frame points (:func:`block_pairs`, :func:`search_speeds`). The peak search, thousands
of speeds when many orders meet many modes, sums the loads of one-load groups as one
quadratic form per speed, with modal amplitudes away from resonance (:meth:`_Solver.search`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from dgvib.analysis.result import PlausibilityWarning, modes_kept
from dgvib.errors import ModelError
from dgvib.io.locate import line_of
from dgvib.io.machine import Machine
from dgvib.model import mounted
from dgvib.model.mounted import MountedSet, mounted_set
from dgvib.model.over_frequency import PlaneOverFrequency, SpaceOverFrequency
from dgvib.model.spatial import SpatialSweep, spatial_set, spatial_sweep
from dgvib.physics import frame, reduced, response

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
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
    #: The response in space at the same speeds (every mount gives y), else None.
    spatial: SpatialSweep | None = None
    #: The mounts give tables over frequency: each load at each speed with them at its frequency, each natural
    #: frequency with them at itself.
    frequency_tables: bool = False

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
    """Every harmonic at some speeds (k), combined as overall r.m.s.; the named locations (n) only, and the largest."""

    displacement: FloatArray  # (k, n)
    velocity: FloatArray  # (k, n)
    mount_forces: FloatArray  # (k, mounts)
    net_hull_force: FloatArray  # (k,)
    mount_force_sum: FloatArray  # (k,)
    exciting_force: FloatArray  # (k,)
    largest: FloatArray  # (k,) largest displacement over every point
    where: NDArray[np.intp]  # (k,) the point of it
    harmonic_peak: FloatArray  # (H,) largest 0-peak displacement of each harmonic alone, NaN counted as inf


#: Bytes of the working arrays of one block: the memory of a sweep beyond its result
#: (the table of speeds × locations) is a small multiple of this, whatever its loads,
#: modes and frame points.
BLOCK_BYTES = 32 * 2**20
#: Most speeds, or (speed, harmonic) pairs, solved at once.
_BLOCK = 1000


def block_pairs(points: int, coordinates: int, mounts: int) -> int:
    """(speed, harmonic) pairs solved at once so that their working arrays take about :data:`BLOCK_BYTES`.

    Per pair (16-byte complex): the dynamic stiffness, its scaled copy and the
    solver's (~6 × D², D coordinates), the deflection at every point and its
    magnitude, the running sums of the speed's coherent group and of squares,
    the same for the mount forces: about 16 × (6·D² + 4·points + 4·mounts) bytes.
    """
    per_pair = 16 * (6 * coordinates * coordinates + 4 * points + 4 * mounts)
    return max(1, min(_BLOCK, BLOCK_BYTES // per_pair))


def search_speeds(points: int, coordinates: int) -> int:
    """Speeds of one block of the peak search: per speed a D × D quadratic form, packed, and the squares at every point."""
    per_speed = 8 * (2 * coordinates * coordinates + 4 * points)
    return max(1, min(_BLOCK, BLOCK_BYTES // per_speed))


class _Solver:
    """Every harmonic load of a mounted set at points x (the ``named`` locations first), in blocks.

    Harmonics are solved a coherent group after another (:class:`dgvib.physics.response.RmsSum`),
    many at once when there are few speeds: a single speed (the peak refinement) costs one
    batched solve, not one per load.
    """

    def __init__(self, ms: MountedSet, x: FloatArray, named: int, over: PlaneOverFrequency | None = None) -> None:
        self.ms = ms
        #: The mounts' tables over frequency (each load solved with its own stiffness), or None.
        self.over = over
        self.named = named
        self.rows = ms.rows(x)  # (points, D), once: not once per load and speed
        self.groups = mounted.coherent_groups(ms.harmonics)
        self.order = sorted(range(len(ms.harmonics)), key=lambda h: (int(self.groups[h]), h))
        # Generalised force of a unit load: ms.load(h, n) is h.load_at(n) times this.
        self.shapes = [ms.load(replace(h, amplitude=1.0, speed_law="constant"), [0.0])[0] for h in ms.harmonics]
        self.pairs = block_pairs(x.size, self.rows.shape[1], ms.mount_x.size)
        self.search_block = search_speeds(x.size, self.rows.shape[1])
        # With tables every frequency has its own stiffness: no one set of eigenvectors serves them all.
        self.modal = response.ModalSolve.of(ms.kr, ms.mr) if over is None else None
        # ψᵀ·Q·ψ = Σ_{d ≤ e} w_de·Q_de·ψ_d·ψ_e (w = 1 on the diagonal, 2 off it): one product per block.
        self.triangle = np.triu_indices(self.rows.shape[1])
        self.point_chunk = max(1, BLOCK_BYTES // (8 * self.triangle[0].size))
        self.packed_rows = self._packed(0, x.size) if self.point_chunk >= x.size else None

    def _amplitudes(self, hs: list[int], rpm: FloatArray, modal: bool = False) -> ComplexArray:
        """Generalised amplitudes of harmonics ``hs`` at speeds ``rpm`` in one solve; shape (len(hs), k, D).

        ``modal``: through the eigenvectors (:class:`dgvib.physics.response.ModalSolve`), solving
        directly only near a resonance; for the peak search.
        """
        ms = self.ms
        harmonics = [ms.harmonics[h] for h in hs]
        omega = np.concatenate([2.0 * np.pi * h.frequency_at(rpm) for h in harmonics])
        load = np.concatenate([h.load_at(rpm, ms.rated_rpm)[:, None] * self.shapes[i] for i, h in zip(hs, harmonics)])
        if modal and self.modal is not None:
            a, unsure = self.modal.solve(omega, load @ self.modal.to_modal.T)
            if np.any(unsure):
                a[unsure] = reduced.harmonic_amplitudes(ms.kr, ms.mr, omega[unsure], load[unsure])
        else:
            kr = ms.kr if self.over is None else self.over.kr(omega / (2.0 * np.pi))
            a = reduced.harmonic_amplitudes(kr, ms.mr, omega, load)
        a = a.reshape(len(hs), rpm.size, -1)
        finite = [bool(np.all(np.isfinite(part))) for part in a]
        if not all(finite):
            h = ms.harmonics[min(i for i, ok in zip(hs, finite) if not ok)]
            raise ModelError(
                f"undamped resonance in the speed range ({h.name}): the response is unbounded; give the mounts a loss_factor",
                key="mounts",
            )
        return a

    def _chunks(
        self, rpm: FloatArray, harmonics: list[int] | None = None, modal: bool = False
    ) -> Iterator[tuple[list[int], ComplexArray, FloatArray]]:
        """(harmonics, amplitudes (c, k, D), |deflection| (c, k, points)), a coherent group after another."""
        order = self.order if harmonics is None else harmonics
        per_chunk = max(1, self.pairs // rpm.size)
        for start in range(0, len(order), per_chunk):
            hs = order[start : start + per_chunk]
            a = self._amplitudes(hs, rpm, modal)
            yield hs, a, np.abs(a.reshape(-1, a.shape[2]) @ self.rows.T).reshape(len(hs), rpm.size, -1)

    def _frequencies(self, hs: list[int], rpm: FloatArray) -> FloatArray:
        return np.stack([self.ms.harmonics[h].frequency_at(rpm) for h in hs])

    def largest(self, rpm: FloatArray) -> tuple[FloatArray, NDArray[np.intp]]:
        """Largest displacement r.m.s. over every point at each speed of one block, and its point."""
        total = response.RmsSum()
        for hs, _, y in self._chunks(rpm):
            total.add(y, self._frequencies(hs, rpm), self.groups[hs], magnitude=True)
        d = total.result()
        return d.max(axis=1), d.argmax(axis=1)

    def _packed(self, start: int, stop: int) -> FloatArray:
        """w_de·ψ_d·ψ_e of points start…stop, d ≤ e; shape (points, D(D + 1)/2)."""
        i, j = self.triangle
        rows = self.rows[start:stop]
        return rows[:, i] * rows[:, j] * np.where(i == j, 1.0, 2.0)

    def _quadratic(self, form: FloatArray) -> FloatArray:
        """ψ(x)ᵀ·Q·ψ(x) at every point for each speed's symmetric Q (k, D, D); shape (k, points)."""
        packed = form[:, self.triangle[0], self.triangle[1]]
        if self.packed_rows is not None:
            return packed @ self.packed_rows.T
        points = self.rows.shape[0]
        out = np.empty((form.shape[0], points))
        for start in range(0, points, self.point_chunk):
            stop = min(start + self.point_chunk, points)
            out[:, start:stop] = packed @ self._packed(start, stop).T
        return out

    def search(self, rpm: FloatArray, modal: bool = True) -> FloatArray:
        """:meth:`largest` for the peak search, the same up to round-off, in a fraction of its time.

        A coherent group of one harmonic adds |ψ(x)·A|² = ψᵀ·Re(A·Aᴴ)·ψ to the sum of
        squares: its harmonics are summed in one D × D matrix per speed, whatever their
        number. Groups of several harmonics add magnitudes, point by point, as in
        :meth:`largest`. ``modal``: amplitudes from :class:`~dgvib.physics.response.ModalSolve`
        (the grid), else from the direct solve (the refinement).
        """
        sizes = np.bincount(self.groups)
        alone = [h for h in self.order if sizes[self.groups[h]] == 1]
        together = [h for h in self.order if sizes[self.groups[h]] > 1]
        d = self.rows.shape[1]
        form = np.zeros((rpm.size, d, d))
        per_chunk = max(1, self.pairs * (self.rows.shape[0] // d + 1) // rpm.size)
        for start in range(0, len(alone), per_chunk):
            a = self._amplitudes(alone[start : start + per_chunk], rpm, modal)
            for part in (a.real, a.imag):  # Re(A·Aᴴ) = Re A·Re Aᵀ + Im A·Im Aᵀ, summed over harmonics
                form += part.transpose(1, 2, 0) @ part.transpose(1, 0, 2)
        squares = self._quadratic(form)
        if together:
            grouped = response.RmsSum()
            for hs, _, y in self._chunks(rpm, together, modal):
                grouped.add(y, self._frequencies(hs, rpm), self.groups[hs], magnitude=True)
            squares += grouped.squares()
        out = np.sqrt(np.maximum(squares.max(axis=1), 0.0) / 2.0)
        return out if np.all(np.isfinite(out)) else self.largest(rpm)[0]

    def solve(self, rpm: FloatArray) -> _Solved:
        """Everything a sweep reports at the speeds of one block."""
        ms = self.ms
        sums = {k: response.RmsSum(1 if k == "velocity" else 0) for k in ("d", "velocity", "fm", "hull", "sum", "exc")}
        peak = np.zeros(len(ms.harmonics))
        for hs, a, y in self._chunks(rpm):
            f, g = self._frequencies(hs, rpm), self.groups[hs]
            peak[hs] = np.nan_to_num(y.max(axis=2), nan=np.inf).max(axis=1)
            if self.over is None:
                fm = ms.mount_forces(a)
            else:  # C_i(1 + iη_i) at each load's frequency
                c = self.over.mount_stiffness(f.ravel()).reshape(*f.shape, -1)
                fm = c * (a @ ms.mount_rows.T)
            exc = np.stack(
                [
                    ms.harmonics[h].load_at(rpm, ms.rated_rpm) if ms.harmonics[h].kind != "moment" else 0 * rpm
                    for h in hs
                ]
            )
            sums["d"].add(y, f, g, magnitude=True)
            sums["velocity"].add(y[:, :, : self.named], f, g, magnitude=True)
            sums["fm"].add(fm, f, g)
            sums["hull"].add(fm @ ms.counts, f, g)
            sums["sum"].add(np.abs(fm) @ ms.counts, f, g, magnitude=True)
            sums["exc"].add(exc, f, g)
        d = sums["d"].result()
        return _Solved(
            displacement=d[:, : self.named].copy(),  # a copy: a view would keep the whole block alive
            velocity=sums["velocity"].result(),
            mount_forces=sums["fm"].result(),
            net_hull_force=sums["hull"].result(),
            mount_force_sum=sums["sum"].result(),
            exciting_force=sums["exc"].result(),
            largest=d.max(axis=1),
            where=d.argmax(axis=1),
            harmonic_peak=peak,
        )


def _solve_in_blocks(solver: _Solver, rpm: FloatArray, progress: Progress | None = None) -> _Solved:
    """:meth:`_Solver.solve` over blocks of speeds, joined; memory of one block beyond the result."""
    parts = []
    for i in range(0, rpm.size, solver.pairs):
        parts.append(solver.solve(rpm[i : i + solver.pairs]))
        if progress is not None:
            progress(min(i + solver.pairs, rpm.size), rpm.size)
    joined = {
        f: np.concatenate([getattr(p, f) for p in parts]) for f in _Solved.__dataclass_fields__ if f != "harmonic_peak"
    }
    return _Solved(**joined, harmonic_peak=np.max([p.harmonic_peak for p in parts], axis=0))


def _search_in_blocks(solver: _Solver, rpm: FloatArray) -> FloatArray:
    """:meth:`_Solver.search` over blocks of speeds: the peak search's grid, in the memory of one block."""
    step = solver.search_block
    return np.concatenate([solver.search(rpm[i : i + step]) for i in range(0, rpm.size, step)])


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
    given, machine = machine, machine.at_frequency(rated / 60.0)
    # "auto" keeps the modes up to the cut-off of the highest excitation at the top of the range.
    ms = mounted_set(machine, elements, top_rpm=top)
    over = PlaneOverFrequency(given, ms) if given.frequency_dependent else None
    locations = mounted.locations(machine)
    named = len(locations)
    # The named locations first, then the frame's fine points for "largest along the frame".
    x = np.concatenate([[loc for _, loc in locations], mounted.frame_points(ms.modes.model.nodes)])
    point_names = [n for n, _ in locations] + [f"x = {v:.2f} m" for v in x[named:]]
    natural = ms.coupled.p / (2.0 * np.pi) if over is None else over.natural_hz()
    mode_names = tuple(f"coupled {j + 1} ({name})" for j, name in enumerate(ms.coupled.names))
    solver = _Solver(ms, x, named, over)
    # The peaks do not depend on the table's speeds: they are searched on their own grid.
    peaks = _peaks(solver, start, top, point_names, natural, mode_names)
    rpm = np.linspace(start, top, points)
    if with_peaks:
        rpm = np.union1d(rpm, [p.rpm for p in peaks])
    solved = _solve_in_blocks(solver, rpm, progress)
    largest, largest_x = solved.largest, x[solved.where]
    if not all(np.all(np.isfinite(v)) for v in (largest, solved.velocity, solved.mount_forces, solved.net_hull_force)):
        culprit = ms.harmonics[int(np.argmax(solved.harmonic_peak))]
        raise ModelError(
            f"the response to {culprit.name} overflows floating point (a value far outside engineering magnitudes)",
            key=culprit.where,
            line=line_of(machine.source.lines, culprit.key) if machine.source else None,
        )
    in_space = _in_space(given, machine, ms, rpm) if machine.spatial else None  # after the plane's overflow check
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
        warnings=_warnings(machine, ms) + _table_reach(given, natural, in_space, ms, start, top),
        frequency_tables=given.frequency_dependent,
        spatial=in_space,
    )


def _table_reach(
    given: Machine, natural: FloatArray, in_space: SpatialSweep | None, ms: MountedSet, start: float, top: float
) -> tuple[PlausibilityWarning, ...]:
    """W118 for a table that does not reach a frequency the sweep takes it at: the natural frequencies, and each
    load's frequencies from the bottom of the range to its top."""
    if not given.frequency_dependent:
        return ()
    from dgvib.analysis import plausibility

    hz = [*natural, *(in_space.natural_frequencies if in_space is not None else ())]
    loads = [float(f) for h in ms.harmonics for f in h.frequency_at([start, top]) if f > 0]
    return plausibility.tables(given, [float(f) for f in hz], loads)


def _in_space(given: Machine, machine: Machine, ms: MountedSet, rpm: FloatArray) -> SpatialSweep:
    """The sweep in space; with the mounts' tables over frequency, each load with its own stiffness."""
    ss = spatial_set(machine, ms)
    if not given.frequency_dependent:
        return spatial_sweep(machine, ss, rpm)
    over = SpaceOverFrequency(given, ss)
    return spatial_sweep(machine, ss, rpm, over=over.stiffness, natural_hz=over.natural_hz())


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
    solver: _Solver,
    start: float,
    stop: float,
    names: list[str],
    natural: FloatArray,
    mode_names: tuple[str, ...],
) -> tuple[Peak, ...]:
    """Local maxima of the largest amplitude, found on a fine grid and refined by a bounded 1-D search."""
    from scipy.optimize import minimize_scalar
    from scipy.signal import find_peaks

    ms = solver.ms
    grid = _search_grid(ms, start, stop, natural)
    largest = _search_in_blocks(solver, grid)
    # Prominence keeps resonances and drops round-off ripples on a flat response.
    found, _ = find_peaks(largest, prominence=1e-3 * float(largest.max(initial=0.0)))
    out = []
    for i in found:
        lo, hi = float(grid[i - 1]), float(grid[i + 1])
        res = minimize_scalar(
            lambda n: -float(solver.search(np.array([n]), modal=False)[0]),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-6 * (hi - lo)},
        )
        rpm = float(res.x)
        solved = solver.solve(np.array([rpm]))
        where = int(solved.where[0])
        harmonic = ms.harmonics[int(np.argmax(solved.harmonic_peak))]
        f = float(harmonic.frequency_at(rpm))
        j = int(np.argmin(np.abs(natural - f)))
        out.append(
            Peak(rpm, float(solved.largest[0]), names[where], harmonic.name, f, mode_names[j], float(natural[j]))
        )
    return tuple(out)
