"""The machine model against a measured deflection shape: one comparison for decompose and calibrate.

The model's prediction is the forced response to the rotor unbalance of the
mounted set exactly as ``dgvib check`` builds it (``[model] bending_modes``
modes, hysteretic mounts, the same unbalance U), at the survey's frequency
(else the rotor speed), converted to the survey's quantity, unit and
convention. Without phases the magnitudes are compared; with phases the complex
shapes (the survey's phase reference is arbitrary, so only |scale| and the MAC
carry across it). No I/O here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dgvib.errors import ModelError
from dgvib.io.machine import Machine
from dgvib.io.survey import Points, Survey
from dgvib.model import mounted
from dgvib.physics import shape_fit


def comparison_frequency(survey: Survey, machine: Machine) -> tuple[float, str]:
    """The frequency [Hz] the model is compared at, and where it comes from (``survey`` or ``rotor speed``)."""
    if survey.frequency is not None:
        return float(survey.frequency), "survey"
    return machine.rotor.speed / 60.0, "rotor speed"


def rotor_response(ms: mounted.MountedSet, frequency: float) -> np.ndarray:
    """Generalised amplitudes (φ_1 … φ_N [m], y_c [m], α [rad]) under the rotor unbalance at ``frequency`` [Hz].

    The unbalance is the rotor's (:func:`dgvib.model.mounted.rotor_unbalance`),
    F0 = U·ω² at that frequency; complex, 0-peak.

    Raises
    ------
    ModelError
        For an undamped resonance at ``frequency``.
    """
    rotor = ms.rotor
    amp = ms.amplitudes(rotor, [60.0 * frequency / float(rotor.order or 1.0)])[0]
    if not np.all(np.isfinite(amp)):
        raise ModelError(f"undamped resonance at {frequency:g} Hz: give the mounts a loss_factor", key="mounts")
    return amp


@dataclass(frozen=True)
class ModelShape:
    """The model's prediction at the measured points, in the survey's unit (complex, survey convention).

    frequency [Hz] and frequency_from as :func:`comparison_frequency`;
    amplitudes: the generalised amplitudes in the survey's unit (per metre for α).
    """

    frequency: float
    frequency_from: str
    amplitudes: np.ndarray
    values: np.ndarray


def model_shape(machine: Machine, survey: Survey, x: np.ndarray) -> ModelShape:
    """The model's forced response at positions ``x`` [m, file coordinates], in the survey's unit.

    Raises
    ------
    ModelError
        For an undamped resonance at the comparison frequency.
    InputError
        For a mount without stiffness.
    """
    frequency, source = comparison_frequency(survey, machine)
    factor = survey.displacement_factor(frequency)
    if factor is None:  # pragma: no cover - the frequency is always known here
        raise ModelError("the survey's quantity needs a frequency", key="frequency")
    # The mounts' tables over frequency, if any, at the frequency the survey is compared at.
    ms = mounted.mounted_set(machine.at_frequency(frequency))
    with np.errstate(all="ignore"):
        amp = rotor_response(ms, frequency) / factor
        values = ms.deflection(amp, x)
    return ModelShape(frequency, source, amp, values)


def compared(pts: Points, model: np.ndarray) -> tuple[np.ndarray, np.ndarray, str]:
    """(measured, predicted, how): complex shapes with phases, else magnitudes."""
    if pts.phase is not None:
        return pts.value * np.exp(1j * np.deg2rad(pts.phase)), model, "complex"
    return np.abs(pts.value), np.abs(model), "magnitudes"


@dataclass(frozen=True)
class Agreement:
    """How a model shape agrees with the measured one.

    how: ``"complex"`` or ``"magnitudes"``; scale: least-squares factor,
    measured ≈ scale · predicted [-]; mac: modal assurance criterion [-];
    misfit: ‖measured − scale·predicted‖ / ‖measured‖ [-].
    """

    how: str
    scale: complex | float
    mac: float
    misfit: float


def agreement(pts: Points, model: np.ndarray) -> Agreement:
    """Scale factor, MAC and misfit of a model shape against the measured points.

    Raises
    ------
    ModelError
        When the model predicts no motion at the measured points.
    """
    measured, predicted, how = compared(pts, model)
    if not (np.all(np.isfinite(predicted)) and np.any(predicted != 0)):
        raise ModelError("the model predicts no motion at the measured points", key="rotor")
    scale = shape_fit.scale_factor(measured, predicted)
    misfit = float(np.linalg.norm(measured - scale * predicted) / np.linalg.norm(measured))
    return Agreement(how, scale, shape_fit.modal_assurance(measured, predicted), misfit)
