"""Orchestration of `dgvib calibrate`: fit a mount stiffness factor and a frame EJ factor to measurements.

The model is the machine file with every ``[[mounts]]`` ``stiffness`` (and, in a spatial
file, ``stiffness_lateral`` and ``stiffness_longitudinal``) multiplied by ``s_c`` and every ``frame.bending_stiffness`` multiplied by ``s_ej`` (nothing else
changes: static stiffness, masses, loss factors stay as given). The two factors
are found by bounded least squares (:func:`scipy.optimize.least_squares`, in
log space) on dimensionless residuals:

- measured natural frequencies f_i, matched in ascending order to the lowest
  mounted frequencies of the full FE model (``Result.frequencies.full_fe``):
  r_i = f_model,i / f_i − 1;
- a measured deflection shape (a survey): the model's forced response at the
  survey's frequency (else the rotor speed) at the measured points, after the
  best scale factor (complex with phases; real on magnitudes without), against
  the measured values: r_k = (y_k − s·p_k) / rms(y) (real and imaginary parts
  with phases).

All residuals carry unit weight. The factors' covariance is s²·(JᵀJ)⁻¹ at the
solution, with s² = Σr² / (m − 2) (m residuals) and J the Jacobian in log
factors; the standard errors given are of the factors themselves (σ_s = s·σ_ln s).
No I/O here apart from what the caller passes in.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dgvib.analysis import correlation
from dgvib.analysis.result import Result
from dgvib.errors import InputError
from dgvib.io.machine import Machine, scalar
from dgvib.io.survey import Points, Survey
from dgvib.model import mounted

#: Bounds of both factors. [-]
BOUNDS = (0.1, 10.0)
#: Most measured frequencies: the full FE model reports its three lowest mounted modes.
MAX_FREQUENCIES = 3
#: Fewest measured points of a shape (a scale factor and at least two more to judge the shape).
MIN_SHAPE_POINTS = 3
#: A factor this close (relative, in log space) to a bound is reported as at the bound.
AT_BOUND = 1e-3
FREQUENCIES_FROM = "full_fe"
FREQUENCIES_NOTE = "matched in ascending order to the lowest mounted frequencies of the full FE model (full_fe)"


@dataclass(frozen=True)
class ShapeMatch:
    """The model's forced-response shape at the survey's points against the measurement.

    Attributes
    ----------
    frequency : float
        Frequency of the comparison. [Hz]
    frequency_from : str
        ``"survey"`` or ``"rotor speed"``.
    compared : str
        ``"complex"`` (phases given) or ``"magnitudes"``.
    scale : complex or float
        Best factor, measured ≈ scale · model (model in the survey's unit). [-]
    mac : float
        Modal assurance criterion of measured and predicted shapes. [-]
    misfit : float
        ‖y − s·p‖ / ‖y‖ after the best scale. [-]
    model : ndarray
        The model's prediction at the points, survey's unit (complex). [u]
    """

    frequency: float
    frequency_from: str
    compared: str
    scale: complex | float
    mac: float
    misfit: float
    model: np.ndarray


@dataclass(frozen=True)
class Factor:
    """One fitted factor with its standard error (NaN when not determined). [-]"""

    name: str
    value: float
    sigma: float
    at_bound: bool


@dataclass(frozen=True)
class Calibration:
    """The result of `dgvib calibrate`.

    Attributes
    ----------
    machine : str
        The machine's name.
    file : str or None
        The machine file.
    survey_file : str or None
    mount_factor, frame_factor : Factor
        s_c (all mount stiffnesses) and s_ej (all bending stiffnesses).
    correlation : float
        Correlation coefficient of the two factors' estimates (NaN if not determined). [-]
    measured : tuple of float
        Measured frequencies. [Hz]
    before, after : tuple of float
        The matched model frequencies of the original and of the calibrated machine. [Hz]
    shape_before, shape_after : ShapeMatch or None
        With a survey.
    residual : float
        ‖r‖ at the solution (dimensionless residuals). [-]
    residual_before : float
        ‖r‖ of the original machine. [-]
    residuals : int
        Number of residuals m.
    dof : int
        m − 2.
    converged : bool
        least_squares' success flag.
    message : str
        least_squares' status message.
    evaluations : int
        Model evaluations of the fit.
    notes : tuple of str
    result_before, result_after : Result
        Full analyses of the original and calibrated machines.
    document : dict
        The calibrated machine file's TOML document.
    """

    machine: str
    file: str | None
    survey_file: str | None
    mount_factor: Factor
    frame_factor: Factor
    correlation: float
    measured: tuple[float, ...]
    before: tuple[float, ...]
    after: tuple[float, ...]
    shape_before: ShapeMatch | None
    shape_after: ShapeMatch | None
    residual: float
    residual_before: float
    residuals: int
    dof: int
    converged: bool
    message: str
    evaluations: int
    notes: tuple[str, ...]
    result_before: Result
    result_after: Result
    document: dict[str, Any]
    #: The keys the calibration sets, as written (key path -> value; :mod:`dgvib.io.writeback`).
    values: dict[tuple[str | int, ...], Any] = field(default_factory=dict)
    #: The machine file's text, into which :attr:`values` are written back.
    source_text: str = ""
    #: Bounds of both factors, and how measured frequencies were matched (for the report).
    bounds: tuple[float, float] = BOUNDS
    frequencies_note: str = FREQUENCIES_NOTE

    @property
    def failures(self) -> tuple[str, ...]:
        """Why the calibration is not to be trusted: a factor on its bound, or checks it breaks.

        Empty when the fit stayed inside the bounds and every check that passed
        on the original machine still passes on the calibrated one.
        """
        lo, hi = self.bounds
        out = [
            f"the {f.name} factor {f.value:.5g} ended on a bound ({lo:g} ... {hi:g}): the data or the model do not fit"
            for f in (self.mount_factor, self.frame_factor)
            if f.at_bound
        ]
        passed = {(c.code, c.name) for c in self.result_before.checks if c.status != "fail"}
        out += [
            f"{c.code} {c.name} passed before calibration and fails after it"
            for c in self.result_after.checks
            if c.status == "fail" and (c.code, c.name) in passed
        ]
        return tuple(out)


def scaled_values(
    machine: Machine, mount_factor: float, frame_factor: float, *, written: bool = False
) -> dict[tuple[str | int, ...], Any]:
    """The keys a calibration sets (key path -> value): every mount's ``stiffness`` (and, in a spatial
    file, its ``stiffness_lateral`` and ``stiffness_longitudinal``) × s_c and every ``bending_stiffness``
    × s_ej, in SI (N/m, N·m²) from the validated machine.

    ``written``: the numbers as the written file will hold them (:func:`dgvib.io.writeback.rounded`);
    the fit itself works on the exact products, which a rounding would make piecewise constant.

    Raises
    ------
    InputError
        For a mount without a stiffness (to be chosen with `dgvib select --write` first).
    """
    from dgvib.io.writeback import rounded

    keep = rounded if written else float
    values: dict[tuple[str | int, ...], Any] = {}
    for i, mount in enumerate(machine.mounts):
        if mount.stiffness is None:
            raise InputError(
                f"no stiffness: group {mount.group!r} is to be chosen from a catalogue with `dgvib select --write` before calibrating",
                file=machine.source.file if machine.source else None,
                key=f"mounts[{i}].stiffness",
            )
        values[("mounts", i, "stiffness")] = keep(float(scalar(mount.stiffness) or 0.0) * float(mount_factor))
        # The rubber's stiffness in every direction: a spatial file keeps its mounts' proportions.
        for key in ("stiffness_lateral", "stiffness_longitudinal"):
            if getattr(mount, key) is not None:
                values[("mounts", i, key)] = keep(float(getattr(mount, key)) * float(mount_factor))
    values[("frame", "bending_stiffness")] = [
        keep(float(v) * float(frame_factor)) for v in machine.frame.bending_stiffness
    ]
    return values


def scaled_document(
    document: dict[str, Any], machine: Machine, mount_factor: float, frame_factor: float, *, written: bool = False
) -> dict[str, Any]:
    """The machine file's TOML document with the values of :func:`scaled_values`; every other key as it was.

    A quantity string such as ``"2.6 kN/mm"`` becomes a number (SI).
    """
    doc = copy.deepcopy(document)
    for path, value in scaled_values(machine, mount_factor, frame_factor, written=written).items():
        if path[0] == "mounts":
            doc["mounts"][path[1]][path[2]] = value
        else:
            doc["frame"]["bending_stiffness"] = value
    return doc


def _validated(document: dict[str, Any], file: str) -> Machine:
    from dgvib.io.loader import validate

    return validate(document, "", file)


def _shape(machine: Machine, survey: Survey, pts: Points) -> ShapeMatch:
    """The model's forced response at the survey's points, compared with the measurement."""
    shape = correlation.model_shape(machine, survey, pts.x)
    fit = correlation.agreement(pts, shape.values)
    return ShapeMatch(shape.frequency, shape.frequency_from, fit.how, fit.scale, fit.mac, fit.misfit, shape.values)


def _shape_residuals(match: ShapeMatch, pts: Points) -> np.ndarray:
    measured, predicted, _ = correlation.compared(pts, match.model)
    rms = float(np.linalg.norm(measured)) / math.sqrt(measured.size)
    r = (measured - match.scale * predicted) / rms
    return np.concatenate([r.real, r.imag]) if np.iscomplexobj(r) else np.asarray(r, dtype=float)


def survey_points(survey: Survey, machine: Machine) -> Points:
    """The survey's points on the machine's frame, checked to lie on it."""
    from dgvib.analysis.decomposition import LENGTH_TOLERANCE, points_on_frame

    fr = machine.frame
    start, span = float(fr.stations[0]), float(fr.length)
    if survey.length is not None and abs(survey.length - span) > LENGTH_TOLERANCE * span:
        raise survey.error(("length",), f"length = {survey.length:g} m, but the machine's frame is {span:g} m long")
    pts = points_on_frame(survey, start, span)
    if pts.x.size < MIN_SHAPE_POINTS:
        raise survey.error(("value",), f"{pts.x.size} measured points; a shape needs at least {MIN_SHAPE_POINTS}")
    return pts


def _measured_frequencies(frequencies: list[float] | tuple[float, ...]) -> tuple[float, ...]:
    """The measured frequencies, checked: at most three, positive, finite, ascending. [Hz]"""
    measured = tuple(float(f) for f in frequencies)
    if len(measured) > MAX_FREQUENCIES:
        raise InputError(
            f"{len(measured)} frequencies given; the model has {MAX_FREQUENCIES} to match them to", code="E003"
        )
    if any(not (math.isfinite(f) and f > 0) for f in measured):
        raise InputError("frequencies must be positive and finite", code="E003")
    if any(b <= a for a, b in zip(measured, measured[1:])):
        raise InputError(
            "frequencies must be given in ascending order (they are matched to the model's lowest, in order)",
            code="E003",
        )
    return measured


def _data_notes(measured: tuple[float, ...], pts: Points | None) -> list[str]:
    """What the data leave out, for the report."""
    notes: list[str] = []
    if pts is None:
        notes.append("no shape fitted: frequencies only")
    if not measured:
        notes.append("no frequencies given: the shape alone may not separate mount and frame stiffness")
    if pts is not None and pts.phase is None:
        notes.append("survey without phases: magnitudes compared")
    return notes


Evaluation = tuple[np.ndarray, Result | None, ShapeMatch | None]


@dataclass
class _Model:
    """The residuals of the scaled machine as a function of the log factors, each evaluation cached."""

    machine: Machine
    document: dict[str, Any]
    measured: tuple[float, ...]
    survey: Survey | None
    pts: Points | None
    evaluations: int = 0
    cache: dict[tuple[float, float], Evaluation] = field(default_factory=dict)

    def scaled(
        self, mount_factor: float, frame_factor: float, *, written: bool = False
    ) -> tuple[dict[str, Any], Machine]:
        """The calibrated document and its validated machine (``written``: numbers as the file will hold them)."""
        file = self.machine.source.file if self.machine.source else "<machine>"
        doc = scaled_document(self.document, self.machine, mount_factor, frame_factor, written=written)
        # The machine's criteria, project settings included: scaling stiffnesses changes no criterion.
        return doc, _validated(doc, file).model_copy(update={"criteria": self.machine.criteria})

    def __call__(self, q: np.ndarray) -> Evaluation:
        from dgvib.analysis.check import analyse

        key = (float(q[0]), float(q[1]))
        if key not in self.cache:
            self.evaluations += 1
            _, mach = self.scaled(math.exp(key[0]), math.exp(key[1]))
            parts: list[np.ndarray] = []
            result = match = None
            if self.measured:
                result = analyse(mach)
                parts.append(np.array(result.frequencies.full_fe[: len(self.measured)]) / np.array(self.measured) - 1.0)
            if self.pts is not None and self.survey is not None:
                match = _shape(mach, self.survey, self.pts)
                parts.append(_shape_residuals(match, self.pts))
            self.cache[key] = (np.concatenate(parts), result, match)
        return self.cache[key]


def _covariance(r: np.ndarray, jac: np.ndarray, dof: int, notes: list[str]) -> np.ndarray:
    """s²·(JᵀJ)⁻¹ of the log factors, NaN (with a note) where the data do not determine it."""
    if dof <= 0:
        notes.append("as many data as factors: the fit is exact and gives no uncertainty")
        return np.full((2, 2), np.nan)
    jtj = jac.T @ jac
    if np.linalg.matrix_rank(jtj) == 2 and np.linalg.cond(jtj) < 1e14:
        return float(r @ r) / dof * np.linalg.inv(jtj)
    notes.append("the data do not determine both factors (JᵀJ singular): no uncertainty")
    return np.full((2, 2), np.nan)


def _at_bounds(q: np.ndarray, notes: list[str]) -> list[bool]:
    """Which log factors ended on a bound (with a note for each)."""
    lo, hi = math.log(BOUNDS[0]), math.log(BOUNDS[1])
    at_bound = [bool(min(abs(v - lo), abs(v - hi)) < AT_BOUND * (hi - lo)) for v in q]
    for name, flag in zip(("mount stiffness", "frame bending stiffness"), at_bound):
        if flag:
            notes.append(f"the {name} factor is at a bound {BOUNDS}: the data or the model do not fit within them")
    return at_bound


def _least_squares(model: _Model) -> Any:
    """Bounded least squares in log factors from (1, 1)."""
    from scipy.optimize import least_squares  # type: ignore[import-untyped]

    lo, hi = math.log(BOUNDS[0]), math.log(BOUNDS[1])
    return least_squares(
        lambda q: model(q)[0],
        np.zeros(2),
        bounds=([lo, lo], [hi, hi]),
        method="trf",
        x_scale=1.0,
        xtol=1e-12,
        ftol=1e-12,
        gtol=1e-12,
        max_nfev=200,
    )


def calibrate(
    machine: Machine,
    document: dict[str, Any],
    *,
    survey: Survey | None = None,
    frequencies: list[float] | tuple[float, ...] = (),
    use_shape: bool = True,
) -> Calibration:
    """Fit s_c (mount stiffness) and s_ej (frame bending stiffness) to measured frequencies and/or a shape.

    Parameters
    ----------
    machine : Machine
        The validated machine file.
    document : dict
        Its TOML document (as parsed), for the calibrated file.
    survey : Survey, optional
        A measured deflection shape.
    frequencies : sequence of float
        Measured natural frequencies, ascending, at most three. [Hz]
    use_shape : bool
        Fit the survey's shape (else the survey is not used).

    Raises
    ------
    InputError
        Too few data for two factors, too many frequencies, a survey off the frame,
        a mount without stiffness.
    ModelError
        When the model cannot be evaluated (e.g. undamped resonance at the survey's frequency).
    """
    from dgvib.analysis.check import analyse

    stiffness = ("stiffness", "stiffness_lateral", "stiffness_longitudinal")
    mounted.require_numbers(machine, "`dgvib calibrate` (it scales one stiffness per mount)", stiffness)
    measured = _measured_frequencies(frequencies)
    pts = survey_points(survey, machine) if survey is not None and use_shape else None
    m = len(measured) + (0 if pts is None else pts.x.size * (2 if pts.phase is not None else 1))
    if m < 2:
        raise InputError("two factors need at least two data: give two or more --frequencies, or a survey", code="E003")
    notes = _data_notes(measured, pts)
    scaled_document(document, machine, 1.0, 1.0)  # refuses mounts without stiffness before any work
    model = _Model(machine, document, measured, survey, pts)
    r0, _, shape0 = model(np.zeros(2))
    fit = _least_squares(model)
    q, r = np.asarray(fit.x, dtype=float), np.asarray(fit.fun, dtype=float)
    dof = m - 2
    cov = _covariance(r, np.asarray(fit.jac, dtype=float), dof, notes)
    values = np.exp(q)
    sigma = values * np.sqrt(np.diag(cov))
    spread = math.sqrt(cov[0, 0] * cov[1, 1]) if np.all(np.isfinite(cov)) else 0.0
    corr = float(cov[0, 1] / spread) if spread > 0 else float("nan")  # an exact fit has no spread
    at_bound = _at_bounds(q, notes)
    if not fit.success:
        notes.append(f"the fit did not converge: {fit.message}")
    # The result after is that of the file as written: its numbers rounded as the file holds them.
    document_after, after_machine = model.scaled(float(values[0]), float(values[1]), written=True)
    result_before = analyse(machine)
    result_after = analyse(after_machine)
    shape_after = _shape(after_machine, survey, pts) if pts is not None and survey is not None else None
    evaluations = model.evaluations
    return Calibration(
        machine=machine.machine.name,
        file=machine.source.file if machine.source else None,
        survey_file=survey.source.file if survey is not None and survey.source else None,
        mount_factor=Factor("mount stiffness", float(values[0]), float(sigma[0]), at_bound[0]),
        frame_factor=Factor("frame bending stiffness", float(values[1]), float(sigma[1]), at_bound[1]),
        correlation=corr,
        measured=measured,
        before=tuple(result_before.frequencies.full_fe[: len(measured)]),
        after=tuple(result_after.frequencies.full_fe[: len(measured)]),
        shape_before=shape0,
        shape_after=shape_after,
        residual=float(np.linalg.norm(r)),
        residual_before=float(np.linalg.norm(r0)),
        residuals=m,
        dof=dof,
        converged=bool(fit.success),
        message=str(fit.message),
        evaluations=evaluations,
        notes=tuple(notes),
        result_before=result_before,
        result_after=result_after,
        document=document_after,
        values=scaled_values(machine, float(values[0]), float(values[1]), written=True),
        source_text=machine.source.text if machine.source else "",
    )


def to_dict(cal: Calibration) -> dict[str, Any]:
    """The JSON view of a calibration (NaN as null)."""

    def num(v: float) -> float | None:
        return float(v) if math.isfinite(v) else None

    def factor(f: Factor) -> dict[str, Any]:
        return {"value": f.value, "sigma": num(f.sigma), "at_bound": f.at_bound}

    def shape(s: ShapeMatch | None) -> dict[str, Any] | None:
        if s is None:
            return None
        return {
            "frequency": s.frequency,
            "frequency_from": s.frequency_from,
            "compared": s.compared,
            "scale": abs(s.scale),
            "mac": s.mac,
            "misfit": s.misfit,
        }

    return {
        "machine": cal.machine,
        "file": cal.file,
        "survey": cal.survey_file,
        "mount_stiffness_factor": factor(cal.mount_factor),
        "bending_stiffness_factor": factor(cal.frame_factor),
        "correlation": num(cal.correlation),
        "bounds": list(BOUNDS),
        "frequencies": {
            "matched_to": FREQUENCIES_FROM,
            "measured": list(cal.measured),
            "before": list(cal.before),
            "after": list(cal.after),
            "full_fe_before": list(cal.result_before.frequencies.full_fe),
            "full_fe_after": list(cal.result_after.frequencies.full_fe),
        },
        "shape_before": shape(cal.shape_before),
        "shape_after": shape(cal.shape_after),
        "residual": cal.residual,
        "residual_before": cal.residual_before,
        "residuals": cal.residuals,
        "dof": cal.dof,
        "converged": cal.converged,
        "evaluations": cal.evaluations,
        "notes": list(cal.notes),
        "failures": list(cal.failures),
    }
