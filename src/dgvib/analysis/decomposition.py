"""Orchestration of `dgvib decompose`: a validated :class:`Survey` (and machine) in, a :class:`Decomposition` out.

Chooses the bending shape g (the machine frame's first free–free mode as in
``dgvib check``, or the uniform free–free beam of a given length), the reference
x (centre of mass, or the midpoint), signs magnitude-only data, and calls the
pure fit in :mod:`dgvib.physics.shape_fit`. No I/O and no rendering here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from dgvib.analysis import correlation
from dgvib.errors import ModelError
from dgvib.io.machine import Machine
from dgvib.io.survey import Points, Survey
from dgvib.model import mounted
from dgvib.model.mounted import bending_mode
from dgvib.physics import shape_fit as fit

#: Fewest measured points: three amplitudes, and at least one more to judge the fit.
MIN_POINTS = 4
#: A survey's own frame length may differ from the machine's by this fraction (rounding).
LENGTH_TOLERANCE = 1e-3

IN_PHASE_NOTE = "magnitudes only: treated as in phase, signed by continuity"


@dataclass(frozen=True)
class Correlation:
    """The machine model's forced response at the measured frequency, against the measurement.

    Values are in the survey's unit and convention. Without phases the
    magnitudes are compared (the model's phases dropped); with phases, the
    complex shapes (the survey's phase reference is arbitrary, so only |scale|
    and the MAC mean anything across it).

    Attributes
    ----------
    frequency : float
        Frequency of the comparison: the survey's, else the rotor speed. [Hz]
    frequency_from : str
        ``"survey"`` or ``"rotor speed"``.
    compared : str
        ``"magnitudes"`` or ``"complex"``.
    model_amplitudes : ndarray, shape (3,)
        The model's complex (A_φ, A_y, A_α) in the survey's unit. [u, u, u/m]
    model : ndarray, shape (n,)
        The model's prediction at the measured points (complex). [u]
    scale : float or complex
        Least-squares factor, measured ≈ scale · model. [-]
    mac : float
        Modal assurance criterion of the measured and predicted shapes. [-]
    error : ndarray, shape (n,)
        |measured| − |model| at each point (the unscaled model). [u]
    """

    frequency: float
    frequency_from: str
    compared: str
    model_amplitudes: np.ndarray
    model: np.ndarray
    scale: complex | float
    mac: float
    error: np.ndarray


@dataclass(frozen=True)
class Decomposition:
    """A measured shape split into bounce, pitch and bending, eq. (2).

    Amplitudes and point values are in the survey's unit and convention.

    Attributes
    ----------
    file : str
        The survey file.
    survey : Survey
    points : Points
        The measured points, sorted by x.
    shape : str
        Where g comes from, in words.
    machine : str or None
        The machine's name, with ``--machine``.
    machine_file : str or None
    start, length : float
        First end and length of the frame, file coordinates. [m]
    x_ref : float
        Reference of x in eq. (2): the centre of mass, or the midpoint. [m]
    x_ref_is : str
        ``"centre of mass"`` or ``"midpoint"``.
    g : ndarray
        Bending shape at the points, max|g| = 1 over the frame, g > 0 at its first end. [-]
    y : ndarray
        The values fitted: signed reals, or complex with phases. [unit]
    mode : str
        ``"magnitudes"`` (signed by continuity), ``"signed"`` (negative values
        given) or ``"phase"`` (complex fit).
    sign_changes : tuple of int
        Indices into ``points`` where the sign search changed sign.
    note : str
        What was assumed about phase, for the report.
    result : ShapeFit
    shape_at : callable
        g at any positions on the frame (file coordinates), for plots.
    correlation : Correlation or None
        With a machine: the model's forced response against the measurement.
    correlation_note : str or None
        Why there is no correlation, when a machine was given.
    """

    file: str
    survey: Survey
    points: Points
    shape: str
    machine: str | None
    machine_file: str | None
    start: float
    length: float
    x_ref: float
    x_ref_is: str
    g: np.ndarray
    y: np.ndarray
    mode: str
    sign_changes: tuple[int, ...]
    note: str
    result: fit.ShapeFit
    shape_at: Callable[[np.ndarray], np.ndarray]
    correlation: Correlation | None = None
    correlation_note: str | None = None

    @property
    def unit(self) -> str:
        return self.survey.unit_label


def points_on_frame(survey: Survey, start: float, span: float) -> Points:
    """The survey's measured points, each checked to lie on the frame [start, start + span]. [m]"""
    pts = survey.points(span, start)
    slack = 1e-9 * span
    for x, entry in zip(pts.x, pts.entry):
        if not start - slack <= x <= start + span + slack:
            raise survey.error(
                ("x", entry), f"x = {x:g} m is outside the frame, which spans {start:g} m to {start + span:g} m"
            )
    return pts


@dataclass(frozen=True)
class _Frame:
    """Where the bending shape comes from: frame span [m], reference of x [m], g at any x, in words."""

    start: float
    span: float
    x_ref: float
    x_ref_is: str
    shape_at: Callable[[np.ndarray], np.ndarray]
    shape: str


def _machine_frame(survey: Survey, machine: Machine, machine_file: str | None) -> _Frame:
    """The machine frame's first free–free mode, x about its centre of mass."""
    fr = machine.frame
    start, span = float(fr.stations[0]), float(fr.length)
    own = survey.length
    if own is not None and abs(own - span) > LENGTH_TOLERANCE * span:
        raise survey.error(
            ("length",), f"length = {own:g} m, but the frame of {machine_file or 'the machine'} is {span:g} m long"
        )
    # The FE nodes of `dgvib check` (mounts and loads), so g is the one check uses.
    bm = bending_mode(machine, [*(m.x for m in machine.mounts), *(h.x for h in mounted.harmonics(machine))])
    shape = f"first free-free bending mode of the frame of {machine.machine.name} (FE, as in `dgvib check`)"
    return _Frame(start, span, float(bm.model.centre_of_mass), "centre of mass", bm.at, shape)


def _uniform_frame(survey: Survey, length: float | None) -> _Frame:
    """The uniform free–free beam on [0, L], x about the midpoint."""
    own = survey.length
    if length is not None and own is not None and abs(own - length) > LENGTH_TOLERANCE * length:
        raise survey.error(("length",), f"length = {own:g} m in the file, but --length {length:g} m")
    span_or_none = length if length is not None else own
    if span_or_none is None:
        raise survey.error(
            ("x",) if survey.x is not None else ("count",),
            "no frame length for the bending shape: give --length L or --machine FILE (or `length` in the file)",
        )
    span = float(span_or_none)

    def shape_at(x: np.ndarray) -> np.ndarray:
        return fit.uniform_free_free_mode(np.asarray(x, dtype=float), span)

    shape = f"uniform free-free beam, L = {span:g} m (beta = {fit.BETA1}, sigma = {fit.SIGMA1})"
    return _Frame(0.0, span, 0.5 * span, "midpoint", shape_at, shape)


@dataclass(frozen=True)
class _Signed:
    """The values to fit, how they were signed, and what the report says about it."""

    y: np.ndarray
    mode: str
    changes: tuple[int, ...]
    note: str


def _signed(pts: Points, g: np.ndarray, xr: np.ndarray) -> _Signed:
    """Complex values with phases, signed values as given, or magnitudes signed by continuity."""
    if pts.phase is not None:
        y = pts.value * np.exp(1j * np.deg2rad(pts.phase))
        return _Signed(y, "phase", (), "phases given: complex fit; amplitudes as magnitude and phase")
    if np.any(pts.value < 0):
        note = "signed values given: fitted as they are (in phase, no sign search)"
        return _Signed(pts.value.astype(float), "signed", (), note)
    signs = fit.sign_by_continuity(g, xr, pts.value)
    changes = signs.changes
    where = ", ".join(f"{pts.label[i - 1]}-{pts.label[i]}" for i in changes)
    note = f"{IN_PHASE_NOTE} ({f'sign changes between points {where}' if changes else 'no sign change found'})"
    return _Signed(signs.signs * pts.value, "magnitudes", changes, note)


def decompose(
    survey: Survey, machine: Machine | None = None, length: float | None = None, *, machine_file: str | None = None
) -> Decomposition:
    """Split a survey into rigid and bending parts.

    Parameters
    ----------
    survey : Survey
        A validated measurement file (:func:`dgvib.io.survey.load_survey`).
    machine : Machine, optional
        Take g from this machine's frame (FE, meshed as ``dgvib check`` meshes
        it) and x about its centre of mass; positions are on its coordinates.
    length : float, optional
        Without a machine: frame length of a uniform free–free beam on [0, L],
        x about the midpoint. The survey's own ``length`` is used if neither is given. [m]

    Raises
    ------
    InputError
        For a missing or conflicting frame length, points outside the frame, too
        few points; ModelError (E004) when the fit is ill-posed at these points.
    """
    src = survey.source
    file = src.file if src else "<survey>"
    frame = _machine_frame(survey, machine, machine_file) if machine is not None else _uniform_frame(survey, length)
    pts = points_on_frame(survey, frame.start, frame.span)
    if pts.x.size < MIN_POINTS:
        raise survey.error(
            ("value",),
            f"{pts.x.size} measured points; the split needs at least {MIN_POINTS} (3 amplitudes and one more to judge the fit)",
        )
    g = frame.shape_at(np.clip(pts.x, frame.start, frame.start + frame.span))
    xr = pts.x - frame.x_ref
    try:
        signed = _signed(pts, g, xr)
        result = fit.fit_shape(g, xr, signed.y)
    except ValueError as exc:
        raise ModelError(
            f"cannot split the shape: {exc}", file=file, key="x" if survey.x is not None else "count"
        ) from None
    correlation_, why = _correlate(survey, machine, pts) if machine is not None else (None, None)
    return Decomposition(
        file=file,
        survey=survey,
        points=pts,
        shape=frame.shape,
        machine=machine.machine.name if machine is not None else None,
        machine_file=machine_file,
        start=frame.start,
        length=frame.span,
        x_ref=frame.x_ref,
        x_ref_is=frame.x_ref_is,
        g=g,
        y=signed.y,
        mode=signed.mode,
        sign_changes=signed.changes,
        note=signed.note,
        result=result,
        shape_at=frame.shape_at,
        correlation=correlation_,
        correlation_note=why,
    )


def _correlate(survey: Survey, machine: Machine, pts: Points) -> tuple[Correlation | None, str | None]:
    """The model's forced response against the measurement, or why there is none."""
    if any(m.stiffness is None for m in machine.mounts):
        return None, "no model correlation: some mounts have no stiffness (choose them with `dgvib select --write`)"
    try:
        shape = correlation.model_shape(machine, survey, pts.x)
        fit_ = correlation.agreement(pts, shape.values)
    except ModelError as exc:
        return None, f"no model correlation: {exc.message}"
    n = shape.amplitudes.size - 2  # bending modes: the paper's three are φ_1, y_c, α
    return Correlation(
        frequency=shape.frequency,
        frequency_from=shape.frequency_from,
        compared=fit_.how,
        model_amplitudes=shape.amplitudes[[0, n, n + 1]],
        model=shape.values,
        scale=fit_.scale,
        mac=fit_.mac,
        error=np.abs(correlation.compared(pts, shape.values)[0]) - np.abs(shape.values),
    ), None
