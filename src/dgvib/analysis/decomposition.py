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

from dgvib.analysis.check import BendingMode, bending_mode
from dgvib.errors import ModelError
from dgvib.io.machine import Machine
from dgvib.io.survey import Points, Survey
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
    own = survey.length
    shape_at: Callable[[np.ndarray], np.ndarray]
    bm = None
    if machine is not None:
        fr = machine.frame
        start, span = float(fr.stations[0]), float(fr.length)
        if own is not None and abs(own - span) > LENGTH_TOLERANCE * span:
            raise survey.error(
                ("length",), f"length = {own:g} m, but the frame of {machine_file or 'the machine'} is {span:g} m long"
            )
        # The same FE nodes as `dgvib check` (mounts and rotor), so g is normalised identically.
        bm = bending_mode(machine, [*(m.x for m in machine.mounts), machine.rotor.x])
        x_ref, x_ref_is = float(bm.model.centre_of_mass), "centre of mass"
        shape_at = bm.at
        shape = f"first free-free bending mode of the frame of {machine.machine.name} (FE, as in `dgvib check`)"
    else:
        if length is not None and own is not None and abs(own - length) > LENGTH_TOLERANCE * length:
            raise survey.error(("length",), f"length = {own:g} m in the file, but --length {length:g} m")
        span_or_none = length if length is not None else own
        if span_or_none is None:
            raise survey.error(
                ("x",) if survey.x is not None else ("count",),
                "no frame length for the bending shape: give --length L or --machine FILE (or `length` in the file)",
            )
        start, span = 0.0, float(span_or_none)
        x_ref, x_ref_is = 0.5 * span, "midpoint"

        def shape_at(x: np.ndarray) -> np.ndarray:
            return fit.uniform_free_free_mode(np.asarray(x, dtype=float) - start, span)

        shape = f"uniform free-free beam, L = {span:g} m (beta = {fit.BETA1}, sigma = {fit.SIGMA1})"
    pts = points_on_frame(survey, start, span)
    if pts.x.size < MIN_POINTS:
        raise survey.error(
            ("value",),
            f"{pts.x.size} measured points; the split needs at least {MIN_POINTS} (3 amplitudes and one more to judge the fit)",
        )
    g = shape_at(np.clip(pts.x, start, start + span))
    xr = pts.x - x_ref
    changes: tuple[int, ...] = ()
    try:
        if pts.phase is not None:
            y = pts.value * np.exp(1j * np.deg2rad(pts.phase))
            mode, note = "phase", "phases given: complex fit; amplitudes as magnitude and phase"
        elif np.any(pts.value < 0):
            y = pts.value.astype(float)
            mode, note = "signed", "signed values given: fitted as they are (in phase, no sign search)"
        else:
            signs = fit.sign_by_continuity(g, xr, pts.value)
            y, changes, mode = signs.signs * pts.value, signs.changes, "magnitudes"
            where = ", ".join(f"{pts.label[i - 1]}-{pts.label[i]}" for i in changes)
            note = f"{IN_PHASE_NOTE} ({f'sign changes between points {where}' if changes else 'no sign change found'})"
        result = fit.fit_shape(g, xr, y)
    except ValueError as exc:
        raise ModelError(
            f"cannot split the shape: {exc}", file=file, key="x" if survey.x is not None else "count"
        ) from None
    correlation, why = (None, None)
    if machine is not None and bm is not None:
        correlation, why = _correlate(survey, machine, bm, pts, xr, g)
    return Decomposition(
        file=file,
        survey=survey,
        points=pts,
        shape=shape,
        machine=machine.machine.name if machine is not None else None,
        machine_file=machine_file,
        start=start,
        length=span,
        x_ref=x_ref,
        x_ref_is=x_ref_is,
        g=g,
        y=y,
        mode=mode,
        sign_changes=changes,
        note=note,
        result=result,
        shape_at=shape_at,
        correlation=correlation,
        correlation_note=why,
    )


def model_response(machine: Machine, bm: BendingMode, frequency: float) -> np.ndarray:
    """Complex 0-peak amplitudes (A_φ [m], A_y [m], A_α [rad]) of the 3-DOF model at ``frequency`` [Hz].

    As ``dgvib check`` computes them at the rotor speed (eq. 26 with hysteretic
    mounts): the unbalance U is the file's (or the ISO 21940-11 grade's at the
    rotor speed) and F0 = U·ω² at the given frequency.

    Raises
    ------
    ModelError
        For an undamped resonance at ``frequency``.
    """
    from dgvib.physics import modal, response

    mounts, rotor = machine.mounts, machine.rotor
    x_c = bm.model.centre_of_mass
    x_mount = np.array([m.x for m in mounts])
    c_mount = np.array([float(m.stiffness or 0.0) * m.count for m in mounts])
    eta = np.array([m.loss_factor for m in mounts])
    g_mount = bm.at(x_mount)
    g_xf = float(bm.at([rotor.x])[0])
    if rotor.unbalance is not None:
        unbalance = float(rotor.unbalance)
    else:
        omega_rotor = float(response.circular_frequency(rotor.speed))
        unbalance = float(
            response.grade_unbalance(float(rotor.mass or 0.0), float(rotor.balance_grade or 0.0) * 1e-3, omega_rotor)
        )
    omega = 2.0 * np.pi * frequency
    f0 = float(response.unbalance_force(unbalance, omega))
    s0, sx, sk, sg2, s2, s3 = modal.mount_sums(response.complex_stiffness(c_mount, eta), x_mount - x_c, g_mount)
    kr, mr = modal.reduced_matrices(bm.M, bm.m, bm.J, bm.C + sg2, s2, s3, s0, sx, sk)
    try:
        return response.forced_amplitudes(kr, mr, omega, response.unbalance_load(f0, g_xf, rotor.x - x_c))
    except np.linalg.LinAlgError:
        raise ModelError(
            f"undamped resonance at {frequency:g} Hz: give the mounts a loss_factor", key="mounts"
        ) from None


def _correlate(
    survey: Survey, machine: Machine, bm: BendingMode, pts: Points, xr: np.ndarray, g: np.ndarray
) -> tuple[Correlation | None, str | None]:
    if any(m.stiffness is None for m in machine.mounts):
        return None, "no model correlation: some mounts have no stiffness (choose them with `dgvib select --write`)"
    frequency, source = (
        (float(survey.frequency), "survey")
        if survey.frequency is not None
        else (machine.rotor.speed / 60.0, "rotor speed")
    )
    factor = survey.displacement_factor(frequency)
    if factor is None:  # not reached: the frequency is always known here
        return None, "no model correlation: the survey's quantity needs a frequency"
    try:
        with np.errstate(all="ignore"):
            amp = model_response(machine, bm, frequency) / factor
    except ModelError as exc:
        return None, f"no model correlation: {exc.message}"
    model = g * amp[0] + amp[1] + xr * amp[2]
    if pts.phase is not None:
        measured = pts.value * np.exp(1j * np.deg2rad(pts.phase))
        compared, mod = "complex", model
    else:
        measured, compared, mod = np.abs(pts.value), "magnitudes", np.abs(model)
    if not (np.all(np.isfinite(mod)) and np.any(mod != 0)):
        return None, "no model correlation: the model predicts no motion at the measured points"
    return Correlation(
        frequency=frequency,
        frequency_from=source,
        compared=compared,
        model_amplitudes=amp,
        model=model,
        scale=fit.scale_factor(measured, mod),
        mac=fit.modal_assurance(measured, mod),
        error=np.abs(measured) - np.abs(model),
    ), None
