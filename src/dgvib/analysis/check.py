"""The design check: a validated :class:`Machine` in, a :class:`Result` out.

Builds the mounted set (:mod:`dgvib.model.mounted`), judges its frequencies
against every excitation, solves every harmonic load at the rated speed, the
static equilibrium and the ISO 8528-9 evaluation, and packages the numbers.
No I/O and no rendering here.
"""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import Callable
from dataclasses import dataclass, fields, is_dataclass, replace
from functools import partial
from typing import Any, Literal, TypeVar

import numpy as np

from dgvib import __version__
from dgvib.analysis import plausibility
from dgvib.analysis.result import (
    FORMAT_VERSION,
    Check,
    CheckStatus,
    FrameInSpace,
    Frequencies,
    FrequencyTables,
    HarmonicResponse,
    Inputs,
    IsoEvaluation,
    Mode,
    MountResult,
    Response,
    Result,
    RigidBody,
    Spatial,
    SpatialHarmonic,
    Static,
    StaticCase,
    Tolerance,
    risk_of,
)
from dgvib.errors import ModelError
from dgvib.io.locate import line_of
from dgvib.io.machine import Machine, scalar
from dgvib.model import loadcases, mounted, spatial
from dgvib.physics import criteria, frame, frame3d, response, rigid, static
from dgvib.standards import iso8528

TWO_PI = 2.0 * np.pi


def analyse(
    machine: Machine,
    *,
    elements: int = frame.DEFAULT_ELEMENTS,
    today: dt.date | None = None,
    samples: int = 0,
    seed: int = 0,
) -> Result:
    """The design check of one machine: frequencies, margins, forced response, static loads.

    Parameters
    ----------
    machine : Machine
        A validated machine description (:func:`dgvib.load`).
    elements : int
        Target number of finite elements along the frame.
    today : datetime.date, optional
        The date waivers are judged on (default: today).
    samples, seed : int
        With stiffness tolerances on the mounts, Monte Carlo draws beside the all-soft and all-stiff
        analyses that bound every frequency (:mod:`dgvib.analysis.tolerance`), and their seed.

    Raises
    ------
    ModelError
        For an ill-posed model (no pitch stiffness, non-positive-definite
        reduced stiffness, undamped resonance at the rotor speed).
    """
    # Overflow shows up as a clear ModelError below, not as numpy warnings.
    with np.errstate(all="ignore"):
        result = _analyse(machine, elements, today)
    _require_finite(result)
    _require_meaningful(result, machine)
    if any(m.tolerance is not None or m.stiffness_factors is not None for m in machine.mounts):
        result = _over_tolerance(machine, result, samples, seed, elements, today)
    return _with_table_reach(machine, result) if machine.frequency_dependent else result


#: Most Monte Carlo draws of the stiffness tolerance one check may ask for (README, limits).
MAX_SAMPLES = 10_000


def _over_tolerance(
    machine: Machine,
    nominal: Result,
    samples: int,
    seed: int,
    elements: int,
    today: dt.date | None,
) -> Result:
    """The frequency and isolation checks judged over the mounts' stiffness tolerances (the module notes of
    :mod:`dgvib.analysis.tolerance`), waived anew."""
    from dgvib.analysis import tolerance  # only a file with tolerances needs it

    found = tolerance.bounds(machine)
    if found is None:
        return nominal
    low, high = found
    runs = tolerance.cases(low, high, min(max(samples, 0), MAX_SAMPLES), seed)
    spread = tolerance.Spread(nominal)
    for name, multipliers in runs:  # each analysis folded in and dropped: memory does not grow with samples
        try:
            with np.errstate(all="ignore"):
                spread.add(name, _analyse(tolerance.scaled(machine, multipliers, nominal), elements, today))
        except ModelError as exc:
            raise ModelError(
                f"with the mounts' stiffness tolerance, {name}: {exc.message}", key=exc.key, line=exc.line
            ) from None
    record = Tolerance(tuple(low), tuple(high), tuple(name for name, _ in runs), samples=len(runs) - 2, seed=seed)
    result = tolerance.judged(spread, record)
    checks = _waive(machine, result.checks, today or dt.date.today())
    status: Literal["pass", "fail"] = "fail" if any(c.status == "fail" for c in checks) else "pass"
    return replace(result, checks=checks, status=status, risk=risk_of(checks, machine.criteria.separation))


#: Lowest rigid-body frequency with a meaning: below it the mounts carry nothing. [Hz]
MIN_RIGID_HZ = mounted.MIN_RIGID_HZ


def _require_meaningful(result: Result, machine: Machine) -> None:
    """Refuse answers that a linear vibration model cannot give: a rigid-body mode with no stiffness
    behind it, or a vibration amplitude larger than the frame."""
    f = result.frequencies
    slowest = min(*f.rigid, *f.coupled)
    if slowest < MIN_RIGID_HZ and min(f.rigid) >= MIN_RIGID_HZ:
        # The rigid body is held: the slow mode is the frame's own.
        raise ModelError(
            f"a bending mode of the mounted frame has a natural frequency of {slowest:.2g} Hz, below "
            f"{MIN_RIGID_HZ:g} Hz: the frame has almost no bending stiffness for its length; check "
            "frame.bending_stiffness and its unit (N·m²)",
            key="frame",
        )
    if slowest < MIN_RIGID_HZ:
        raise ModelError(
            f"a rigid-body mode has a natural frequency of {slowest:.2g} Hz, below {MIN_RIGID_HZ:g} Hz: the mounts "
            "hardly restrain it (mounts almost at one position, or almost no stiffness); check mounts' x and stiffness",
            key="mounts",
        )
    rb = result.rigid_body
    soft = [(f, n) for f, n in (rb.frame_modes if rb else ()) if f < MIN_RIGID_HZ]
    if soft:
        lowest, name = soft[0]
        key = {"bending": "bending_stiffness", "lateral": "lateral_bending_stiffness", "torsion": "torsional_stiffness"}
        which = key[name.split()[0]]
        raise ModelError(
            f"the frame's mode {name!r} in space has a natural frequency of {lowest:.2g} Hz, below {MIN_RIGID_HZ:g} Hz: "
            f"part of the frame has almost no stiffness in that sense (one section far softer than the rest?); check "
            f"frame.{which} and its unit (N·m²)",
            key=f"frame.{which}",
        )
    length = machine.frame.stations[-1] - machine.frame.stations[0]
    for sh in result.spatial.harmonics if result.spatial is not None else ():
        largest = max(sh.largest_vertical, sh.largest_lateral)
        if largest > length:
            raise ModelError(
                f"{sh.name!r} makes the mounts move {largest:.2g} m in space, more than the frame's length "
                f"({length:g} m): a linear vibration model has no meaning there; check the load's amplitude and unit "
                "and the mounts' lateral and longitudinal stiffness",
                key="rotor" if sh.kind == "unbalance" else "excitations",
            )
    for h in result.harmonics:
        if h.max_deflection > length:
            raise ModelError(
                f"{h.name!r} makes the frame vibrate {h.max_deflection:.2g} m, more than its length ({length:g} m): "
                "a linear vibration model has no meaning there; check the load's amplitude and unit",
                key="rotor" if h.kind == "unbalance" else "excitations",
            )


def _require_spatial_scales(machine: Machine, rb: RigidBody) -> None:
    """Refuse spatial modes a linear model cannot mean: a rigid-body mode the mounts hardly restrain, or
    frequencies so far above the rotor's that the model loses its digits (as the vertical plane does)."""
    if min(rb.frequencies_hz) < MIN_RIGID_HZ:
        k = min(range(6), key=lambda j: rb.frequencies_hz[j])
        raise ModelError(
            f"the rigid-body mode {rb.modes[k]['name']} has a natural frequency of {rb.frequencies_hz[k]:.2g} Hz, "
            f"below {MIN_RIGID_HZ:g} Hz: the mounts hardly restrain it; check mounts' stiffness_lateral, "
            "stiffness_longitudinal and y, and their units (N/m)",
            key="mounts",
        )
    ratio = max(rb.coupled_hz) / (machine.rotor.speed / 60.0)
    if not ratio <= mounted.MAX_FREQUENCY_RATIO:
        raise ModelError(
            f"a mode of the spatial model lies {ratio:.2g} times above the rotor excitation, beyond "
            f"{mounted.MAX_FREQUENCY_RATIO:.0e}: the model cannot hold both scales; check mounts' stiffness_lateral, "
            "stiffness_longitudinal, the positions y and z, and their units",
            key="mounts",
        )


def _require_finite(result: Result) -> None:
    """Refuse results that floating point could not represent (absurd magnitudes in the file)."""
    f, r = result.frequencies, result.response
    numbers = [
        result.mass,
        result.centre_of_mass,
        f.free_bending,
        f.mounted_bending,
        *f.rigid,
        *f.coupled,
        *f.full_fe,
        *vars(result.modal).values(),
        r.force,
        r.A_phi,
        r.A_y,
        r.A_alpha,
        r.max_deflection,
        *r.mount_forces,
        *(c.normalised_margin for c in result.checks),
        *_spatial_numbers(result),
    ]
    if not np.all(np.isfinite(numbers)):
        raise ModelError(
            "the analysis overflows floating point (a value in the file is far outside engineering magnitudes)",
            key="frame",
        )


def _spatial_numbers(result: Result) -> list[float]:
    """Every number of the spatial analysis (none in the vertical plane)."""
    rb, sp = result.rigid_body, result.spatial
    if rb is None or sp is None:
        return []
    out = [*rb.frequencies_hz, *rb.coupled_hz, *sp.net_force_rms, *sp.net_moment_rms]
    if result.frame_in_space is not None:
        fs = result.frame_in_space  # None: a coupled mode far above the modes solved has no counterpart
        out += [v for v in (*fs.full_fe_hz, *fs.reduction_error) if v is not None]
    out += [
        v
        for h in sp.harmonics
        for v in (*h.rigid.values(), *h.bending, *h.lateral, *h.torsion, h.largest_vertical, h.largest_lateral)
    ]
    out += [v for f in sp.mount_forces_rms for v in f]
    out += [v for c in sp.static for v in (*c.displacement, *c.rotation, *(x for load in c.loads for x in load))]
    return out


def _analyse(given: Machine, elements: int, today: dt.date | None) -> Result:
    """Run the design check on one machine (see :func:`analyse`).

    A machine whose mounts give tables over frequency is modelled with them at the rotor's frequency, its
    natural frequencies each with the stiffness at itself (:mod:`dgvib.physics.self_consistent`) and the
    response to each load with the stiffness at the load's frequency.
    """
    machine = given.at_frequency(given.rotor.speed / 60.0)
    ms = mounted.mounted_set(machine, elements)
    cutoff = mounted.mode_cutoff_hz(machine, machine.rotor.speed)
    paper, full, freq = _in_plane(machine, ms, cutoff)
    ss = spatial.spatial_set(machine, ms) if machine.spatial else None
    freq, rigid_body, frame_in_space = _in_space(machine, ss, freq, cutoff)
    at = _Stiffened(given, machine, ms, ss)
    if given.frequency_dependent:
        freq, rigid_body, frame_in_space = _self_consistent(at, cutoff, freq, rigid_body, frame_in_space)
    in_space = _spatial(machine, ss, at.in_space if given.frequency_dependent else None) if ss is not None else None
    modes = _modes(ms, freq)
    solved = [_solve_harmonic(*at.plane(float(h.frequency_at(machine.rotor.speed))), h) for h in ms.harmonics]
    static_result, static_checks = _statics(machine, paper.constants.m, ms, in_space)
    checks = _checks(machine, freq, modes) + static_checks
    checks = _waive(machine, checks, today or dt.date.today())
    source = machine.source
    reduction_error = _relative_errors(np.array(freq.coupled), np.array(freq.full_fe))
    return Result(
        file=source.file if source else None,
        machine=machine.machine.name,
        status="fail" if any(c.status == "fail" for c in checks) else "pass",
        excitation_hz=machine.rotor.speed / 60.0,
        mass=paper.constants.m,
        centre_of_mass=ms.centre_of_mass,
        frequencies=freq,
        modal=paper.constants,
        modes=modes,
        reduction_error=reduction_error,
        response=_rotor_response(ms, solved[0]),
        static=static_result,
        iso8528=_iso8528(machine, ms, solved),
        mounts=tuple(MountResult(m.name, m.x, m.count, float(scalar(m.stiffness) or 0.0)) for m in machine.mounts),
        checks=checks,
        risk=risk_of(checks, machine.criteria.separation),
        unbalance_basis=mounted.rotor_unbalance(machine)[1],
        provenance={"dgvib": __version__, "format": FORMAT_VERSION, "sha256": source.sha256 if source else None},
        bending_modes=ms.modes.count,
        mode_cutoff_hz=ms.cutoff_hz,
        excitations={e.name: e.frequency for e in mounted.excitations(machine)},
        criteria={k: float(v) for k, v in machine.criteria.model_dump().items()},
        paper_reduction_error=_three(_relative_errors(paper.coupled, full)),
        harmonics=tuple(s.response for s in solved),
        rigid_body=rigid_body,
        spatial=in_space,
        frame_in_space=frame_in_space,
        inputs=_inputs(given, paper.constants.m),
        warnings=plausibility.warnings(
            machine,
            paper.constants.m,
            (*freq.rigid, *freq.rigid_body),
            (*reduction_error, *_errors_below(frame_in_space, rigid_body, cutoff)),
            _amplitudes(machine, solved),
        ),
        frequency_tables=_tables(at) if given.frequency_dependent else None,
    )


def _tables(at: _Stiffened) -> FrequencyTables:
    from dgvib.physics import self_consistent

    stiffness = any(k != "loss_factor" for m in at.given.mounts for k in m.tables)
    return FrequencyTables(model_at_hz=at.rotor_hz, convergence=self_consistent.TOLERANCE, stiffness=stiffness)


def _with_table_reach(machine: Machine, result: Result) -> Result:
    """``result`` with the warnings about its tables: W118 for every one that does not reach a frequency the check
    took it at (each natural frequency it judged, over a stiffness tolerance both ends of its range, and each
    load's), W119 for a stiffness falling with frequency."""
    judged: list[float] = []
    for c in result.checks:
        if c.kind != "static" and c.frequency_hz is not None:
            judged += [c.frequency_hz, *(c.frequency_range_hz or ())]
    loads = [h.frequency_hz for h in result.harmonics]
    return replace(result, warnings=result.warnings + plausibility.tables(machine, judged, loads))


def _in_plane(
    machine: Machine, ms: mounted.MountedSet, cutoff_hz: float, full_fe: bool = True
) -> tuple[mounted.PaperModel, np.ndarray, Frequencies]:
    """The vertical-plane model's natural frequencies: the paper's model, the full FE beam's [rad/s], and both
    with the reduced model's as :class:`Frequencies` (``full_fe`` False: the full FE's left NaN, not solved)."""
    paper = mounted.paper_model(ms, machine.rotor.x)
    full = _full_fe(ms, cutoff_hz) if full_fe else np.full(ms.coupled.p.size + 1, np.nan)
    return paper, full, _frequencies(paper, ms.coupled.p, full, cutoff_hz)


def _in_space(
    machine: Machine, ss: spatial.SpatialSet | None, freq: Frequencies, cutoff_hz: float, full_fe: bool = True
) -> tuple[Frequencies, RigidBody | None, FrameInSpace | None]:
    """``freq`` with the spatial model's natural frequencies, its rigid-body modes and its full 3-D FE reference
    (unchanged, None, None in the vertical plane; ``full_fe`` False: the reference left NaN, not solved)."""
    if ss is None:
        return freq, None, None
    rigid_body = _rigid_body(ss)
    _require_spatial_scales(machine, rigid_body)
    full_space = _full_fe_in_space(ss, cutoff_hz) if full_fe else _FullInSpace(np.full(ss.mr.shape[0], np.nan), ())
    return _with_rigid_body(freq, rigid_body, ss, full_space, cutoff_hz), rigid_body, _frame_in_space(ss, full_space)


class _Stiffened:
    """A machine's models with its mounts' tables taken at a frequency: :func:`mounted.restiffened` and
    :func:`spatial.restiffened` of the models at the rotor's frequency (no eigen-solve), each built once.
    Without tables every frequency gives those models themselves."""

    def __init__(self, given: Machine, machine: Machine, ms: mounted.MountedSet, ss: spatial.SpatialSet | None) -> None:
        self.given, self.machine, self.ms, self.ss = given, machine, ms, ss
        self.rotor_hz = given.rotor.speed / 60.0
        self._built: dict[float, tuple[Machine, mounted.MountedSet, spatial.SpatialSet | None]] = {}

    def models(self, f: float) -> tuple[Machine, mounted.MountedSet, spatial.SpatialSet | None]:
        """The machine and its models with the tables at ``f`` [Hz]."""
        if not self.given.frequency_dependent or f == self.rotor_hz:
            return self.machine, self.ms, self.ss
        if f not in self._built:
            self._built[f] = self.build(f)
        return self._built[f]

    def build(self, f: float) -> tuple[Machine, mounted.MountedSet, spatial.SpatialSet | None]:
        """:meth:`models` at ``f`` built anew, not kept."""
        machine = self.given.at_frequency(f)
        ms = mounted.restiffened(self.ms, machine)
        return machine, ms, None if self.ss is None else spatial.restiffened(self.ss, machine, ms)

    def plane(self, f: float) -> tuple[Machine, mounted.MountedSet]:
        machine, ms, _ = self.models(f)
        return machine, ms

    def in_space(self, f: float) -> spatial.SpatialSet:
        ss = self.models(f)[2]
        assert ss is not None
        return ss


#: The numbers of each record of :func:`_in_space` that are natural frequencies with the mounts' stiffness in them.
_NATURAL = {
    "freq": tuple(f.name for f in fields(Frequencies) if not f.name.endswith(("_names", "_modes"))),
    "rigid_body": ("frequencies_hz", "coupled_hz"),
    "frame_in_space": ("full_fe_hz", "next_full_fe_hz"),
}
#: Which solve gives a number: the plane's full FE, the full 3-D FE, or the reduced models (the rest).
_FROM_FULL_FE = {
    ("freq", "full_fe"): "plane",
    ("freq", "next_full_fe"): "plane",
    ("freq", "left_out"): "plane",
    ("freq", "spatial_left_out"): "space",
    ("freq", "spatial_unresolved"): "space",
    ("frame_in_space", "full_fe_hz"): "space",
    ("frame_in_space", "next_full_fe_hz"): "space",
}


def _self_consistent(
    at: _Stiffened,
    cutoff_hz: float,
    freq: Frequencies,
    rigid_body: RigidBody | None,
    frame_in_space: FrameInSpace | None,
) -> tuple[Frequencies, RigidBody | None, FrameInSpace | None]:
    """Every natural frequency with the mounts' tables at itself (:mod:`dgvib.physics.self_consistent`),
    from the values at the rotor's frequency; the full 3-D FE reduction errors anew from those.

    Each evaluation solves only what the number needs: the reduced models' frequencies (small dense
    eigenproblems), the plane's full FE or the full 3-D FE, each on the models restiffened at that frequency."""
    from dgvib.physics import self_consistent as sc

    Key = tuple[str, _Slot]
    records = {"freq": freq, "rigid_body": rigid_body, "frame_in_space": frame_in_space}

    def flat(parts: dict[str, Any]) -> dict[Key, float]:
        return {(n, slot): v for n, r in parts.items() if r is not None for slot, v in _numbers(r, _NATURAL[n]).items()}

    start = flat(records)
    found: dict[tuple[str, float], dict[Key, float]] = {}

    def numbers_at(solve: str, f: float) -> dict[Key, float]:
        if (solve, f) not in found:  # the models at f are not kept: only their numbers
            machine, ms, ss = at.build(f)
            _, _, plane = _in_plane(machine, ms, cutoff_hz, full_fe=solve == "plane")
            found[(solve, f)] = flat(
                dict(zip(records, _in_space(machine, ss, plane, cutoff_hz, full_fe=solve == "space")))
            )
        return found[(solve, f)]

    solved: dict[Key, float] = {}
    for key, value in start.items():
        if not value > 0:
            continue
        solve = _FROM_FULL_FE.get((key[0], key[1][0]), "reduced")
        try:
            solved[key] = sc.fixed_point(partial(_slot_at, partial(numbers_at, solve), key), value)
        except sc.NotConverged as exc:
            where, line = _first_table(at.given)
            raise ModelError(
                f"the natural frequency {key[1][0]} (near {value:.4g} Hz with the tables at the rotor's frequency) "
                f"with the mounts' stiffness tables at its own frequency: {exc}",
                key=where,
                line=line,
            ) from None
    out = {
        n: _with_numbers(r, {slot: v for (p, slot), v in solved.items() if p == n}) if r is not None else None
        for n, r in records.items()
    }
    fs, rb = out["frame_in_space"], out["rigid_body"]
    if isinstance(fs, FrameInSpace) and isinstance(rb, RigidBody):
        matched = np.array([np.nan if f is None else f for f in fs.full_fe_hz])
        errors = _relative_errors(np.array(rb.coupled_hz), matched)
        fs = replace(fs, reduction_error=tuple(None if np.isnan(e) else e for e in errors))
    assert isinstance(out["freq"], Frequencies)
    return out["freq"], rb if isinstance(rb, RigidBody) else None, fs if isinstance(fs, FrameInSpace) else None


#: Where a number sits in a result record: (field, index within a tuple field, or -1 for a plain number).
_Slot = tuple[str, int]
_T = TypeVar("_T")


def _numbers(record: Any, names: tuple[str, ...]) -> dict[_Slot, float]:
    """The floats of a dataclass's fields ``names``: plain ones, and each float within a tuple (None and NaN left
    out: a mode without a counterpart, a number not solved)."""
    out: dict[_Slot, float] = {}
    for name in names:
        value = getattr(record, name)
        if isinstance(value, float) and not math.isnan(value):
            out[(name, -1)] = value
        elif isinstance(value, tuple):
            for i, v in enumerate(value):
                if isinstance(v, float) and not math.isnan(v):
                    out[(name, i)] = v
    return out


def _with_numbers(record: _T, values: dict[_Slot, float]) -> _T:
    """``record`` with the numbers at the given slots replaced (the inverse of :func:`_numbers`)."""
    assert is_dataclass(record) and not isinstance(record, type)
    changes: dict[str, Any] = {}
    for (name, index), v in values.items():
        if index < 0:
            changes[name] = v
        else:
            current = list(changes.get(name, getattr(record, name)))
            current[index] = v
            changes[name] = tuple(current)
    return replace(record, **changes)  # type: ignore[type-var]


def _first_table(machine: Machine) -> tuple[str, int | None]:
    """The key and line of the first mount table over frequency (the one a message about them names)."""
    for i, m in enumerate(machine.mounts):
        for key in m.tables:
            return f"mounts[{i}].{key}", line_of(machine.source.lines, ("mounts", i, key)) if machine.source else None
    return "mounts", None


def _slot_at(numbers_at: Callable[[float], dict[Any, float]], key: Any, f: float) -> float | None:
    return numbers_at(f).get(key)


def _with_rigid_body(
    freq: Frequencies, rigid_body: RigidBody, ss: spatial.SpatialSet, full: _FullInSpace, cutoff_hz: float
) -> Frequencies:
    """The frequencies with the spatial model's six rigid-body modes, its coupled modes of each family of the
    frame (by name), the lateral and twist modes' partial frequencies, and the full 3-D FE modes it leaves out."""

    def named(word: str) -> tuple[tuple[float, ...], tuple[str, ...]]:
        pairs = [(f, n) for f, n in zip(rigid_body.coupled_hz, rigid_body.coupled_names) if n.startswith(word)]
        return tuple(f for f, _ in pairs), tuple(n for _, n in pairs)

    bending, lateral, twist = named("bending"), named("lateral"), named("torsion")
    first_lateral = 6 + ss.bending
    first_torsion = first_lateral + ss.lateral_count
    left_out = full.left_out_hz
    judged = [0, *(k for k in range(1, len(left_out)) if left_out[k] < cutoff_hz)] if left_out else []
    return replace(
        freq,
        rigid_body=rigid_body.frequencies_hz,
        rigid_body_names=tuple(m["name"] for m in rigid_body.modes),
        spatial_coupled_names=rigid_body.coupled_names,
        spatial_bending=bending[0],
        spatial_bending_names=bending[1],
        spatial_lateral=lateral[0],
        spatial_lateral_names=lateral[1],
        spatial_torsion=twist[0],
        spatial_torsion_names=twist[1],
        lateral_partial=tuple(float(f) for f in ss.partial_hz[first_lateral:first_torsion]),
        torsion_partial=tuple(float(f) for f in ss.partial_hz[first_torsion:]),
        spatial_left_out=tuple(left_out[k] for k in judged),
        spatial_left_out_modes=tuple(full.left_out_numbers[k] for k in judged),
        spatial_unresolved=() if full.unresolved_above_hz is None else (full.unresolved_above_hz,),
    )


#: Residual at which the full FE solves (in the plane and in space) stop: their frequencies are then good to
#: ~1e-10 (the error is about the residual's square), far below the reduction errors they measure.
FULL_FE_TOL = 1e-5


@dataclass(frozen=True)
class _FullInSpace:
    """The full 3-D FE modes beside the spatial model's: for each coupled mode its counterpart's frequency [Hz],
    and the full modes no coupled mode is (left out), ascending [Hz]."""

    matched_hz: np.ndarray
    left_out_hz: tuple[float, ...]
    #: Each left-out mode's number in the full model's ascending list (1 …).
    left_out_numbers: tuple[int, ...] = ()
    #: The highest full mode solved when more lie below f_cut than the solve takes (S315 then fails), else None. [Hz]
    unresolved_above_hz: float | None = None


def _full_fe_in_space(ss: spatial.SpatialSet, cutoff_hz: float) -> _FullInSpace:
    """The full 3-D FE frame on its three-axis mounts, its modes matched to the spatial model's.

    A family cut off below another's kept modes leaves full modes among the kept ones, so the two lists are not
    matched by rank: each coupled mode (its Ritz vector R·c) takes the full mode it is most like, by the modal
    assurance criterion in the mass inner product |φᵀ·M·R·c|², all at once (the largest total, an assignment
    problem). The solve goes on (doubling the count) until the last full mode lies above ``cutoff_hz``, so that
    every mode left out below f_cut is there; coupled modes far above the last have no counterpart (NaN).

    Raises
    ------
    ModelError
        When more than :data:`MAX_FULL_FE` (or the reduced model's count + 2) full modes lie below f_cut: S315
        could not judge them all.
    """
    n = ss.mr.shape[0]
    count = n + 2
    ritz = ss.basis @ ss.coupled.shapes
    start = np.hstack([ritz, ss.spare if ss.spare is not None else ss.basis[:, :0]])
    top = cutoff_hz
    most = max(MAX_FULL_FE, n + 2)
    try:
        while True:
            lam, shapes = frame3d.mounted_modes(
                ss.model, ss.positions, ss.stiffnesses, count, start=start, tol=FULL_FE_TOL
            )
            f = np.sqrt(np.maximum(lam, 0.0)) / TWO_PI
            if f[-1] >= top or count >= ss.model.size:
                break
            if count >= most:
                break  # not every mode below f_cut solved: S315 fails (_unresolved), whatever the rest
            count = min(2 * count, most)
    except np.linalg.LinAlgError:
        raise ModelError(
            "the full FE model of the frame in space on its mounts has a mode without stiffness: the mounts do not "
            "hold the frame",
            key="mounts",
        ) from None
    # The coupled modes whose counterparts were solved: those up to a little above the highest full mode.
    within = np.flatnonzero(ss.coupled.frequencies_hz <= 1.05 * f[-1])
    mac = (ritz[:, within].T @ ss.model.mass_times(shapes)) ** 2  # both M-normalised: 1 for the same shape
    weights = np.zeros((f.size, f.size))
    weights[: within.size] = mac
    rows, cols = rigid.largest_assignment(weights)
    matched = np.full(n, np.nan)
    taken: set[int] = set()
    for r_, c_ in zip(rows, cols):
        if r_ < within.size:
            matched[within[r_]] = f[c_]
            taken.add(int(c_))
    unmatched = [k for k in range(f.size) if k not in taken]
    unresolved = float(f[-1]) if f[-1] < top and f.size < ss.model.size else None
    return _FullInSpace(
        matched, tuple(float(f[k]) for k in unmatched), tuple(k + 1 for k in unmatched), unresolved_above_hz=unresolved
    )


def _errors_below(fs: FrameInSpace | None, rb: RigidBody | None, cutoff_hz: float) -> tuple[float, ...]:
    """The spatial model's reduction errors of the modes below f_cut (W108 judges them with the plane's)."""
    if fs is None or rb is None:
        return ()
    return tuple(e for e, f in zip(fs.reduction_error, rb.coupled_hz) if f < cutoff_hz and e is not None)


def _frame_in_space(ss: spatial.SpatialSet, full: _FullInSpace) -> FrameInSpace:
    """The frame's lateral and twist modes and the full 3-D FE reference of the spatial model."""
    coupled = ss.coupled.frequencies_hz
    return FrameInSpace(
        lateral_modes=ss.lateral_count,
        torsion_modes=ss.torsion_count,
        lateral_free_hz=tuple(float(f) for f in (ss.lateral.free_hz if ss.lateral is not None else ())),
        torsion_free_hz=tuple(float(f) for f in (ss.torsion.free_hz if ss.torsion is not None else ())),
        full_fe_hz=tuple(None if np.isnan(f) else float(f) for f in full.matched_hz),
        reduction_error=tuple(None if np.isnan(e) else e for e in _relative_errors(coupled, full.matched_hz)),
        next_full_fe_hz=full.left_out_hz[0] if full.left_out_hz else None,
    )


def _statics(
    machine: Machine, mass: float, ms: mounted.MountedSet, in_space: Spatial | None
) -> tuple[Static | None, tuple[Check, ...]]:
    """The static equilibrium and its checks: in space when the analysis is spatial, else in the plane."""
    if in_space is not None:
        return _static_in_space(machine, in_space), _static_checks_in_space(machine, in_space)
    plane = _static(machine, mass, ms.mount_x - ms.centre_of_mass)
    return plane, _static_checks(machine, plane)


def _amplitudes(machine: Machine, solved: list[_Solved]) -> list[tuple[tuple[str | int, ...], float]]:
    """(key of the load in the file, the largest frame deflection it causes [m, 0-peak]) for each load."""
    index = {e.name: i for i, e in enumerate(machine.excitations)}
    out: list[tuple[tuple[str | int, ...], float]] = []
    for s in solved:
        r = s.response
        if r.kind == "unbalance":
            key: tuple[str | int, ...] = ("rotor", "unbalance" if machine.rotor.unbalance is not None else "mass")
        else:
            key = ("excitations", index.get(r.name, 0), r.kind)
        out.append((key, r.max_deflection))
    return out


def _rigid_body(ss: spatial.SpatialSet) -> RigidBody:
    """The spatial model's six rigid-body modes with their kinetic-energy shares, and its coupled modes."""
    from dgvib.physics.rigid import COORDINATES

    rb, coupled = ss.rigid_body, ss.coupled
    modes = tuple(
        {"name": rb.names[k], "shares": {c: float(rb.shares[j, k]) for j, c in enumerate(COORDINATES)}}
        for k in range(6)
    )
    return RigidBody(
        frequencies_hz=tuple(float(f) for f in rb.frequencies_hz),
        modes=modes,
        inertia=tuple(tuple(float(v) for v in row) for row in ss.inertia),  # type: ignore[misc]
        centre_of_mass=tuple(float(v) for v in ss.centre),  # type: ignore[arg-type]
        coupled_hz=tuple(float(f) for f in coupled.frequencies_hz),
        coupled_names=coupled.names,
    )


def _spatial(
    machine: Machine, ss: spatial.SpatialSet, at: Callable[[float], spatial.SpatialSet] | None = None
) -> Spatial:
    """The spatial model's forced response to every load at the rated speed (``at``: the model with the mounts'
    tables at a load's frequency), and its static cases."""
    forced = spatial.spatial_response(machine, ss, at=at)
    physical = spatial.physical_mounts(machine)
    harmonics = tuple(
        SpatialHarmonic(
            name=r.load.name,
            kind=r.load.kind,
            frequency_hz=r.load.frequency_hz,
            load=r.load.amplitude,
            rigid={c: float(abs(a)) for c, a in zip(spatial.RIGID, r.amplitudes[:6])},
            bending=tuple(float(abs(a)) for a in r.amplitudes[6 : 6 + ss.bending]),
            lateral=tuple(float(abs(a)) for a in r.amplitudes[6 + ss.bending : 6 + ss.bending + ss.lateral_count]),
            torsion=tuple(float(abs(a)) for a in r.amplitudes[6 + ss.bending + ss.lateral_count :]),
            largest_vertical=r.largest_vertical,
            largest_lateral=r.largest_lateral,
            mount_forces=tuple(_triple(np.abs(f)) for f in r.mount_forces),
        )
        for r in forced.responses
    )
    static_cases = tuple(
        StaticCase(
            name=c.name,
            displacement=_triple(c.q[:3]),
            rotation=_triple(c.q[3:]),
            loads=tuple(_triple(v) for v in c.loads),
            deflections=tuple(_triple(v) for v in c.deflections),
            vertical=tuple(float(v) for v in c.vertical),
            peak=c.peak,
            entry=c.entry,
            definition=c.definition,
            torque=c.torque,
        )
        for c in spatial.static_cases(machine, ss)
    )
    return Spatial(
        mounts=tuple(
            {"name": name, "entry": i, "position": _triple(p)}
            for name, i, p in zip(physical.names, physical.entries, ss.positions)
        ),
        static=static_cases,
        harmonics=harmonics,
        mount_forces_rms=tuple(_triple(v) for v in forced.mount_forces_rms),
        net_force_rms=_triple(forced.net_force_rms),
        net_moment_rms=_triple(forced.net_moment_rms),
        largest_vertical_rms=forced.largest_vertical_rms,
        largest_lateral_rms=forced.largest_lateral_rms,
        torque_reaction=spatial.rated_torque(machine) if any(c.torque for c in static_cases) else None,
        load_cases_from=loadcases.source_words(machine) if static_cases else None,
    )


def _inputs(machine: Machine, mass: float) -> Inputs:
    """The inputs a design review reads beside the result: the key figures and every mount entry as given."""
    fr, rotor = machine.frame, machine.rotor
    return Inputs(
        review=machine.review.model_dump(exclude_none=True),
        machine={
            "length": fr.length,
            "sections": len(fr.stations) - 1,
            "frame_mass": mass - sum(float(m.mass) for m in fr.masses),
            "lumped_masses": [{"name": m.name, "x": float(m.x), "mass": float(m.mass)} for m in fr.masses],
            "power_kw": None if machine.machine.power is None else float(machine.machine.power),
            # The class rules' row the default load cases take; None when the file gives its own cases.
            "service": (machine.machine.service or "auxiliary") if machine.load_cases is None else None,
            "short_circuit_factor": _or_none(machine.machine.short_circuit_factor),
            "ship_length": _or_none(machine.machine.ship_length),
            "analysis": "spatial" if machine.spatial else "vertical plane",
        },
        rotor={k: v for k, v in rotor.model_dump(exclude_none=True).items() if not isinstance(v, dict)},
        mounts=tuple(m.model_dump(exclude_none=True) for m in machine.mounts),
        model=machine.model.model_dump(),
    )


def _or_none(value: object) -> float | None:
    return None if value is None else float(value)  # type: ignore[arg-type]


def _triple(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


#: Most full-FE frequencies solved to find the modes the reduced model leaves out below f_cut.
MAX_FULL_FE = 64


def _full_fe(ms: mounted.MountedSet, cutoff_hz: float) -> np.ndarray:
    """The lowest natural frequencies of the full FE beam on the mount springs [rad/s]: N + 3 at least,
    and on until one lies above ``cutoff_hz`` (so that S205 sees every mode left out below it)."""
    count = ms.modes.count + 3
    try:
        while True:
            c = ms.mount_stiffness.real * ms.counts
            p = np.sqrt(frame.mounted_modes(ms.modes.model, ms.mount_x, c, count, tol=FULL_FE_TOL))
            if p[-1] >= TWO_PI * cutoff_hz or count >= MAX_FULL_FE:
                return p
            count = min(2 * count, MAX_FULL_FE)
    except np.linalg.LinAlgError:
        raise ModelError(
            "the full FE model of the frame on its mounts has a mode without stiffness: the mounts do not hold the frame",
            key="mounts",
        ) from None


def _three(errors: tuple[float, ...]) -> tuple[float, float, float]:
    """The paper's 3-DOF model's three errors (its three frequencies)."""
    return (errors[0], errors[1], errors[2])


def _relative_errors(reduced: np.ndarray, full: np.ndarray) -> tuple[float, ...]:
    """Reduced-model frequencies relative to the full FE ones, minus 1 (≥ 0: a Ritz model is stiffer)."""
    return tuple(float(a / b - 1.0) for a, b in zip(reduced, full))


def _frequencies(paper: mounted.PaperModel, coupled: np.ndarray, full: np.ndarray, cutoff_hz: float) -> Frequencies:
    n = coupled.size
    left_out = [float(p) / TWO_PI for p in full[n:]]
    return Frequencies(
        free_bending=paper.free_bending / TWO_PI,
        mounted_bending=paper.mounted_bending / TWO_PI,
        rigid=(paper.rigid[0] / TWO_PI, paper.rigid[1] / TWO_PI),
        coupled=tuple(float(p) / TWO_PI for p in coupled),
        full_fe=tuple(float(p) / TWO_PI for p in full[:n]),
        next_full_fe=left_out[0],
        # The first left out, and every further one below f_cut: S205 judges each.
        left_out=(left_out[0], *(f for f in left_out[1:] if f < cutoff_hz)),
    )


def _modes(ms: mounted.MountedSet, freq: Frequencies) -> tuple[Mode, ...]:
    """The coupled modes, each named by its dominant share of modal kinetic energy."""
    coupled, names = ms.coupled, mounted.coordinate_names(ms.modes.count)
    return tuple(
        Mode(
            frequency_hz=freq.coupled[j],
            name=coupled.names[j],
            shares={name: float(coupled.shares[i, j]) for i, name in enumerate(names)},
        )
        for j in range(len(names))
    )


@dataclass(frozen=True)
class _Solved:
    """One harmonic load solved at the rated speed: its generalised amplitudes and summary."""

    harmonic: mounted.Harmonic
    amplitudes: np.ndarray
    response: HarmonicResponse


def _solve_harmonic(machine: Machine, ms: mounted.MountedSet, h: mounted.Harmonic) -> _Solved:
    """Forced response of one harmonic at the rated speed, hysteretic damping, eq. (26)."""
    speed = machine.rotor.speed
    amp = ms.amplitudes(h, [speed])[0]
    if not np.all(np.isfinite(amp)):
        raise ModelError(
            f"undamped resonance at the rotor speed ({h.name}): the response is unbounded; give the mounts a loss_factor",
            key="mounts",
        )
    x_fine = ms.frame_points
    y_fine = ms.deflection(amp, x_fine)
    if not np.all(np.isfinite(y_fine)):
        raise ModelError(
            f"the response to {h.name} overflows floating point (a value far outside engineering magnitudes)",
            key=h.where,
            line=line_of(machine.source.lines, h.key) if machine.source else None,
        )
    worst = int(np.argmax(np.abs(y_fine)))
    summary = HarmonicResponse(
        name=h.name,
        kind=h.kind,
        frequency_hz=float(h.frequency_at(speed)),
        load=float(h.load_at(speed, speed)),
        max_deflection=float(abs(y_fine[worst])),
        max_deflection_x=float(x_fine[worst]),
        mount_forces=tuple(float(v) for v in np.abs(ms.mount_forces(amp))),
        net_hull_force=float(ms.net_hull_force(amp)),
        mount_force_sum=float(ms.mount_force_sum(amp)),
    )
    return _Solved(h, amp, summary)


def _rotor_response(ms: mounted.MountedSet, rotor: _Solved) -> Response:
    """The rotor unbalance's response in the paper's terms: F0 and |A_φ|, |A_y|, |A_α|."""
    amp, r, n = rotor.amplitudes, rotor.response, ms.modes.count
    return Response(
        force=r.load,
        A_phi=float(abs(amp[0])),
        A_y=float(abs(amp[n])),
        A_alpha=float(abs(amp[n + 1])),
        max_deflection=r.max_deflection,
        max_deflection_x=r.max_deflection_x,
        mount_forces=r.mount_forces,
        net_hull_force=r.net_hull_force,
        mount_force_sum=r.mount_force_sum,
    )


_LABELS = {
    "mounted_bending": "mounted bending p",
    "rigid_1": "rigid-body p_T1",
    "rigid_2": "rigid-body p_T2",
}


def _frequency_of(rule: criteria.Rule, freq: Frequencies, modes: tuple[Mode, ...]) -> tuple[float, str]:
    name = rule.frequency
    if name == "mounted_bending":
        return freq.mounted_bending, _LABELS[name]
    if name.startswith("left_out_"):
        k = int(name.split("_")[-1])
        return freq.left_out[k], f"full-FE mode {len(freq.full_fe) + k + 1} (left out)"
    for family in ("bending", "lateral", "torsion"):
        if name.startswith(f"spatial_{family}_"):
            j = int(name.split("_")[-1])
            values, names = getattr(freq, f"spatial_{family}"), getattr(freq, f"spatial_{family}_names")
            return values[j], f"spatial coupled mode {freq.spatial_coupled_names.index(names[j]) + 1} ({names[j]})"
        if name.startswith(f"{family}_partial_"):
            j = int(name.split("_")[-1])
            return getattr(freq, f"{family}_partial")[j], f"partial {family} mode {j + 1}"
    if name.startswith("spatial_left_out_"):
        k = int(name.split("_")[-1])
        return freq.spatial_left_out[k], f"3-D FE mode {freq.spatial_left_out_modes[k]} (left out)"
    if name.startswith("rigid_body_"):
        k = int(name[-1])
        return freq.rigid_body[k - 1], f"rigid-body mode {k} ({freq.rigid_body_names[k - 1]})"
    if name.startswith("rigid_"):
        return freq.rigid[int(name[-1]) - 1], _LABELS[name]
    j = int(name.split("_")[-1]) - 1
    return freq.coupled[j], f"coupled mode {j + 1} ({modes[j].name})"


def _judged(rule: criteria.Rule, freq: Frequencies, modes: tuple[Mode, ...]) -> list[criteria.Rule]:
    """The rule; for S204 one rule per coupled mode beyond the third (bending_modes > 1), for S205 one per
    full-FE mode left out (the first, and every further one below f_cut)."""
    if rule.frequency == "left_out":
        return [replace(rule, frequency=f"left_out_{k}") for k in range(len(freq.left_out))]
    for many in ("spatial_bending", "spatial_lateral", "spatial_torsion", "lateral_partial", "torsion_partial"):
        if rule.frequency == many:
            return [replace(rule, frequency=f"{many}_{j}") for j in range(len(getattr(freq, many)))]
    if rule.frequency == "spatial_left_out":
        return [replace(rule, frequency=f"spatial_left_out_{k}") for k in range(len(freq.spatial_left_out))]
    if rule.frequency.startswith("rigid_body_"):
        return [rule] if len(freq.rigid_body) >= int(rule.frequency[-1]) else []  # the spatial model only
    if rule.frequency != "coupled_higher":
        return [rule]
    return [replace(rule, frequency=f"coupled_{j + 1}") for j in range(3, len(modes))]


def _checks(machine: Machine, freq: Frequencies, modes: tuple[Mode, ...]) -> tuple[Check, ...]:
    exc = mounted.excitations(machine)
    source = machine.source
    lines = source.tables if source else {}
    out: list[Check] = []
    for rule in criteria.RULES:
        if rule.kind == "static":
            continue  # _static_checks
        out.extend(_judge(machine, rule, freq, modes, exc, lines))
    out.extend(_unresolved(machine, highest, lines) for highest in freq.spatial_unresolved)
    return tuple(out)


def _unresolved(machine: Machine, highest_hz: float, lines: dict[tuple[str | int, ...], int]) -> Check:
    """S315 failing: more modes of the full 3-D FE frame lie below f_cut than the solve takes (a frame far softer
    than a generating set's, or a unit slip), so the modes above the highest solved go unjudged."""
    cutoff = mounted.mode_cutoff_hz(machine, machine.rotor.speed)
    label = f"3-D FE modes above {highest_hz:.4g} Hz (not solved: more than {MAX_FULL_FE} below f_cut)"
    return Check(
        code="S315",
        kind="separation",
        name=f"{label} vs f_cut",
        frequency_name=label,
        frequency_hz=highest_hz,
        excitation="f_cut",
        excitation_hz=cutoff,
        margin=(highest_hz - cutoff) / cutoff,
        required=machine.criteria.separation,
        status="fail",
        key="frame",
        line=line_of(lines, ("frame",)),
    )


def _judge(
    machine: Machine,
    general: criteria.Rule,
    freq: Frequencies,
    modes: tuple[Mode, ...],
    exc: list[mounted.Excitation],
    lines: dict[tuple[str | int, ...], int],
) -> list[Check]:
    crit = machine.criteria
    out: list[Check] = []
    for rule in _judged(general, freq, modes):
        f, label = _frequency_of(rule, freq, modes)
        # Where to look in the file: the frame for bending, the mounts for rigid-body motion,
        # [model] bending_modes for a mode the reduced model leaves out.
        bending = rule.frequency == "mounted_bending" or (rule.frequency.startswith("coupled_") and "bending" in label)
        bending = bending or rule.frequency.startswith(("spatial_bending", "spatial_lateral", "spatial_torsion"))
        bending = bending or rule.frequency.startswith(("lateral_partial", "torsion_partial"))
        key = "frame" if bending else "mounts"
        line = line_of(lines, ("frame",) if bending else ("mounts", 0))
        if rule.frequency.startswith("left_out"):
            key, line = "model.bending_modes", line_of(lines, ("model",)) or line_of(lines, ("frame",))
        elif rule.frequency.startswith("spatial_left_out"):
            key, line = "model", line_of(lines, ("model",))  # where the mode counts go, if the file has one
        if rule.kind == "separation":
            for e in exc:
                margin = float(criteria.separation_margin(f, e.frequency))
                ok = bool(criteria.separation_passes(margin, crit.separation))
                out.append(
                    Check(
                        code=rule.code,
                        kind="separation",
                        name=f"{label} vs {e.name}",
                        frequency_name=label,
                        frequency_hz=f,
                        excitation=e.name,
                        excitation_hz=e.frequency,
                        margin=margin,
                        required=crit.separation,
                        status="pass" if ok else "fail",
                        key=key,
                        line=line,
                    )
                )
        else:
            rotor = exc[0]
            ratio = float(criteria.isolation_ratio(rotor.frequency, f))
            out.append(
                Check(
                    code=rule.code,
                    kind="isolation",
                    name=f"isolation of {label} from {rotor.name}",
                    frequency_name=label,
                    frequency_hz=f,
                    excitation=rotor.name,
                    excitation_hz=rotor.frequency,
                    margin=ratio,
                    required=crit.isolation_ratio,
                    status="pass" if ratio >= crit.isolation_ratio else "fail",
                    key=key,
                    line=line,
                )
            )
    return out


_ISO_QUANTITIES = ("displacement_mm", "velocity_mm_s", "acceleration_m_s2")


def _iso8528(machine: Machine, ms: mounted.MountedSet, solved: list[_Solved]) -> IsoEvaluation | None:
    """Frame vibration at rated speed against ISO 8528-9, when the rated power is given.

    Overall r.m.s. over every harmonic load (:func:`dgvib.physics.response.overall_rms`),
    the largest along the frame and at the frame ends and mounts.
    """
    power = machine.machine.power
    if power is None:
        return None
    speed = machine.rotor.speed
    named = mounted.locations(machine)
    x_fine = ms.frame_points
    measured = _overall_vibration(machine, ms, solved, np.concatenate([x_fine, [x for _, x in named]]))
    row = iso8528.limit_row(speed, power)
    limits = (row.displacement, row.velocity, row.acceleration) if row is not None else (None, None, None)
    values = {
        key: _iso_value(float(measured[q, : x_fine.size].max()), limits[q]) for q, key in enumerate(_ISO_QUANTITIES)
    }
    points = tuple(_iso_point(name, x, measured[:, x_fine.size + j], limits) for j, (name, x) in enumerate(named))
    if row is None:
        return IsoEvaluation(row=None, uncertain=False, note=iso8528.NO_ROW, values=values, points=points)
    band = f"{row.speed_band} r/min, {row.power_band} kW"
    return IsoEvaluation(row=band, uncertain=row.uncertain, note=row.note, values=values, points=points)


def _overall_vibration(machine: Machine, ms: mounted.MountedSet, solved: list[_Solved], x: np.ndarray) -> np.ndarray:
    """Overall r.m.s. displacement [mm], velocity [mm/s] and acceleration [m/s²] at points x; shape (3, len(x))."""
    speed = machine.rotor.speed
    y = np.stack([ms.deflection(s.amplitudes, x) for s in solved])
    f = np.array([float(s.harmonic.frequency_at(speed)) for s in solved])
    groups = mounted.coherent_groups([s.harmonic for s in solved])
    measured = np.stack([response.overall_rms(y, f, groups, d) * scale for d, scale in ((0, 1e3), (1, 1e3), (2, 1.0))])
    if not np.all(np.isfinite(measured)):
        culprit = solved[int(np.argmax(np.abs(y).max(axis=1)))].harmonic
        raise ModelError(
            f"the vibration under {culprit.name} overflows floating point (a value far outside engineering magnitudes)",
            key=culprit.where,
            line=line_of(machine.source.lines, culprit.key) if machine.source else None,
        )
    return measured


def _iso_verdicts(value: float, limit: iso8528.Limits | None) -> tuple[str, str]:
    """The generator verdict (value 1 / value 2) and the engine verdict of one value."""
    if limit is None:
        return "not given", "not given"
    engine = iso8528.evaluate(value, limit.engine, limit.engine) if limit.engine is not None else "not given"
    return iso8528.evaluate(value, limit.value1, limit.value2), engine


def _iso_value(value: float, limit: iso8528.Limits | None) -> dict[str, object]:
    generator, engine = _iso_verdicts(value, limit)
    return {
        "value": value,
        "engine": limit.engine if limit is not None else None,
        "value1": limit.value1 if limit is not None else None,
        "value2": limit.value2 if limit is not None else None,
        "generator": generator,
        "engine_status": engine,
    }


def _iso_point(
    name: str, x: float, measured: np.ndarray, limits: tuple[iso8528.Limits | None, ...]
) -> dict[str, object]:
    """One frame end or mount: its three overall values and the worst verdicts among them."""
    point: dict[str, object] = {"name": name, "x": float(x)}
    found = []
    for q, key in enumerate(_ISO_QUANTITIES):
        point[key] = float(measured[q])
        found.append(_iso_verdicts(float(measured[q]), limits[q]))
    point["generator"] = _worst([g for g, _ in found])
    point["engine_status"] = _worst([e for _, e in found])
    return point


_SEVERITY = ("not given", "acceptable", "assess", "fail")


def _worst(statuses: list[str]) -> str:
    return max(statuses, key=_SEVERITY.index)


def _static(machine: Machine, mass: float, x: np.ndarray) -> Static | None:
    """Static equilibrium when every mount has a static stiffness, else None."""
    mounts = machine.mounts
    if any(m.static_stiffness is None for m in mounts):
        return None
    cs = np.array([float(m.static_stiffness or 0.0) for m in mounts])
    count = np.array([m.count for m in mounts])
    y, alpha = static.equilibrium(mass, cs * count, x)
    d = static.deflections(y, alpha, x)
    return Static(
        sag=float(y),
        tilt=float(alpha),
        loads=tuple(float(v) for v in static.loads(cs, d)),
        deflections=tuple(float(v) for v in d),
        level_difference=float(d.max() - d.min()),
    )


def _static_check(
    code: str, name: str, what: str, value: float, limit: float, key: str, line: int | None, case: str = "gravity"
) -> Check:
    """A static check under ``case``: ``value`` (a load [N] or deflection [m]) at most ``limit``."""
    return Check(
        code=code,
        kind="static",
        name=name,
        frequency_name=what,
        frequency_hz=None,
        excitation=case,
        excitation_hz=None,
        value=value,
        required=limit,
        status="pass" if value <= limit else "fail",
        key=key,
        line=line,
    )


def _static_checks(machine: Machine, st: Static | None) -> tuple[Check, ...]:
    """M101 load vs rated and M102 deflection vs maximum per mount entry; M103 level difference."""
    if st is None:
        return ()
    lines = machine.source.tables if machine.source else {}
    out: list[Check] = []
    for i, (m, load, defl) in enumerate(zip(machine.mounts, st.loads, st.deflections)):
        key, line = f"mounts[{i}]", line_of(lines, ("mounts", i))
        if m.rated_load is not None:
            out.append(
                _static_check("M101", f"static load of {m.name} vs its rating", m.name, load, m.rated_load, key, line)
            )
        if m.max_deflection is not None:
            name = f"static deflection of {m.name} vs its maximum"
            out.append(_static_check("M102", name, m.name, defl, m.max_deflection, key, line))
    limit = machine.criteria.max_level_difference
    where = line_of(lines, ("mounts",))
    out.append(
        _static_check(
            "M103", "level difference between mounts", "level difference", st.level_difference, limit, "mounts", where
        )
    )
    return tuple(out)


@dataclass(frozen=True)
class _Worst:
    """One ``[[mounts]]`` entry's extremes over its physical mounts and the load cases, each with the case it
    comes from (None where no case of that kind exists): the largest compression [N] in the static cases
    (M101) and in the peak ones (M105), the longest three-axis deflection [m] in the static cases (M102),
    the least compression [N] in any case (M104) and the largest travel from the upright position along
    one of the mount's own axes [m] in any case (M106)."""

    load: tuple[float, str]
    peak_load: tuple[float, str] | None
    deflection: tuple[float, str]
    least: tuple[float, str]
    travel: tuple[float, str]


def _worst_by_entry(machine: Machine, sp: Spatial) -> list[_Worst]:
    entries = [m["entry"] for m in sp.mounts]
    upright = sp.static[0].deflections
    steady = [c for c in sp.static if not c.peak]
    peaks = [c for c in sp.static if c.peak]
    out = []
    for i in range(len(machine.mounts)):
        mine = [j for j, e in enumerate(entries) if e == i]
        out.append(
            _Worst(
                load=max((c.loads[j][2], c.name) for c in steady for j in mine),
                peak_load=max((c.loads[j][2], c.name) for c in peaks for j in mine) if peaks else None,
                deflection=max((float(np.linalg.norm(c.deflections[j])), c.name) for c in steady for j in mine),
                least=min((c.loads[j][2], c.name) for c in sp.static for j in mine),
                travel=max(
                    (float(np.max(np.abs(np.subtract(c.deflections[j], upright[j])))), c.name)
                    for c in sp.static
                    for j in mine
                ),
            )
        )
    return out


def _static_in_space(machine: Machine, sp: Spatial) -> Static | None:
    """The one-line summary of the spatial statics: sag and pitch of the centre of mass and the level
    difference under gravity, and per ``[[mounts]]`` entry what M101 and M102 judge: the largest compression
    load and the longest three-axis deflection of its mounts over the static cases."""
    if not sp.static:
        return None
    gravity = sp.static[0]
    worst = _worst_by_entry(machine, sp)
    return Static(
        sag=-gravity.displacement[2],
        tilt=gravity.rotation[1],
        loads=tuple(w.load[0] for w in worst),
        deflections=tuple(w.deflection[0] for w in worst),
        level_difference=gravity.level_difference,
    )


def _static_checks_in_space(machine: Machine, sp: Spatial) -> tuple[Check, ...]:
    """M101–M106 on the three-axis statics of the load cases, each entry judged by its worst mount in the
    worst case: M101 the compression vs rated_load in the static cases, M105 in the peak cases vs max_load
    (vs rated_load where the mount gives no max_load: a peak is never left unjudged), M102 the deflection's
    length in its three axes vs max_deflection in the static cases, M103 the levels under gravity, M104 no
    mount in tension in any case (unless tension_allowed), M106 the travel from upright along each of the
    mount's own axes vs its clearance in any case."""
    if not sp.static:
        return ()
    lines = machine.source.tables if machine.source else {}
    mean = float(np.mean([load[2] for load in sp.static[0].loads]))
    out: list[Check] = []
    for i, (m, worst) in enumerate(zip(machine.mounts, _worst_by_entry(machine, sp))):
        key, line = f"mounts[{i}]", line_of(lines, ("mounts", i))
        if m.rated_load is not None:
            load, case = worst.load
            name = f"static load of {m.name} vs its rating ({case})"
            out.append(_static_check("M101", name, m.name, load, m.rated_load, key, line, case))
        if m.max_deflection is not None:
            defl, case = worst.deflection
            name = f"static deflection of {m.name} vs its maximum ({case})"
            out.append(_static_check("M102", name, m.name, defl, m.max_deflection, key, line, case))
        if worst.peak_load is not None and (m.max_load is not None or m.rated_load is not None):
            load, case = worst.peak_load
            limit, what = (m.max_load, "max_load") if m.max_load is not None else (m.rated_load, "rated_load")
            name = f"peak load of {m.name} vs its {what} ({case})"
            out.append(_static_check("M105", name, m.name, load, float(limit or 0.0), key, line, case))
        if m.clearance is not None:
            travel, case = worst.travel
            name = f"travel of {m.name} from upright vs its clearance ({case})"
            out.append(_static_check("M106", name, m.name, travel, m.clearance, key, line, case))
        if not m.tension_allowed:
            least, case = worst.least
            tension = _static_check("M104", f"{m.name} in compression ({case})", m.name, least, 0.0, key, line, case)
            out.append(replace(tension, status="pass" if least >= 0.0 else "fail", reference=mean))
    level = sp.static[0].level_difference
    limit = machine.criteria.max_level_difference
    where = line_of(lines, ("mounts",))
    out.append(
        _static_check("M103", "level difference between mounts", "level difference", level, limit, "mounts", where)
    )
    return tuple(out)


def _waive(machine: Machine, checks: tuple[Check, ...], today: dt.date) -> tuple[Check, ...]:
    """Mark failed checks covered by a waiver: "waived" while it holds, still "fail" once expired."""
    out = []
    for c in checks:
        match = [w for w in machine.waivers if w.code == c.code and w.excitation in (None, c.excitation)]
        if c.status != "fail" or not match:
            out.append(c)
            continue
        w = max(match, key=lambda w: w.expires)
        info = {"reason": w.reason, "approved_by": w.approved_by, "expires": w.expires.isoformat()}
        status: CheckStatus = "waived" if w.expires >= today else "fail"
        if status == "fail":
            info["expired"] = "true"
        out.append(replace(c, status=status, waiver=info))
    return tuple(out)
