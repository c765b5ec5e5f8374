"""The human report of ``dgvib calibrate``: the fitted factors, the residual, and what changed.

Text from the files (names, file names, notes naming checks) is shown inert (:func:`dgvib.inert.shown`).

The JSON form is :func:`dgvib.analysis.calibration.to_dict`.
"""

from __future__ import annotations

import math
from typing import IO, TYPE_CHECKING

from dgvib.inert import shown, unforged

if TYPE_CHECKING:
    from dgvib.analysis.calibration import Calibration


def render_text(cal: Calibration, out: IO[str]) -> None:
    """A short human-readable report of a calibration (no line of it a workflow command)."""
    import io

    text = io.StringIO()
    _heading(text, cal)
    _factors(text, cal)
    _residual(text, cal)
    _frequencies(text, cal)
    _shape(text, cal)
    for note in cal.notes:
        text.write(f"note: {shown(note)}\n")
    for failure in cal.failures:
        text.write(f"FAILED: {shown(failure)}\n")
    out.write(unforged(text.getvalue()))


def _sigma(v: float) -> str:
    """A standard error, or n/a where the data do not determine it (NaN)."""
    return f"{v:.3g}" if math.isfinite(v) else "n/a"


def _heading(out: IO[str], cal: Calibration) -> None:
    """The machine and its file, and the survey file if there was one."""
    out.write(f"Calibration of {shown(cal.machine)}" + (f" ({shown(cal.file)})" if cal.file else "") + "\n")
    if cal.survey_file:
        out.write(f"survey: {shown(cal.survey_file)}\n")


def _factors(out: IO[str], cal: Calibration) -> None:
    """Each stiffness factor with its standard error, and how strongly the two estimates are correlated."""

    out.write(f"factors (bounds {cal.bounds[0]:g} ... {cal.bounds[1]:g}; ± one standard error):\n")
    for f in (cal.mount_factor, cal.frame_factor):
        flag = "  (at a bound)" if f.at_bound else ""
        out.write(f"  {shown(f.name):<24} {f.value:.5g} ± {_sigma(f.sigma)}{flag}\n")
    if math.isfinite(cal.correlation):
        out.write(f"  correlation of the two estimates: {cal.correlation:+.3f}\n")


def _residual(out: IO[str], cal: Calibration) -> None:
    """The residual norm after and before the fit, and the degrees of freedom."""
    out.write(
        f"residual ‖r‖: {cal.residual:.4g} (before {cal.residual_before:.4g}); {cal.residuals} residuals, {cal.dof} degrees of freedom\n"
    )


def _frequencies(out: IO[str], cal: Calibration) -> None:
    """The measured frequencies against the model's before and after, then every full FE frequency."""

    if cal.measured:
        out.write(f"frequencies [Hz], {shown(cal.frequencies_note)}:\n")
        out.write(f"  {'measured':>10} {'before':>10} {'after':>10}\n")
        for m, b, a in zip(cal.measured, cal.before, cal.after):
            out.write(f"  {m:>10.4g} {b:>10.4g} {a:>10.4g}\n")
    ff_b, ff_a = cal.result_before.frequencies.full_fe, cal.result_after.frequencies.full_fe
    out.write(
        "full FE mounted frequencies [Hz]: before "
        + ", ".join(f"{v:.4g}" for v in ff_b)
        + "; after "
        + ", ".join(f"{v:.4g}" for v in ff_a)
        + "\n"
    )


def _shape(out: IO[str], cal: Calibration) -> None:
    """How well the model's shape matches the survey before and after, when a survey was given."""
    if cal.shape_before is None or cal.shape_after is None:
        return
    sb, sa = cal.shape_before, cal.shape_after
    out.write(
        f"shape at {sa.frequency:.4g} Hz ({shown(sa.frequency_from)}; {shown(sa.compared)}): "
        f"MAC {sb.mac:.4f} -> {sa.mac:.4f}, misfit {sb.misfit:.4g} -> {sa.misfit:.4g}, "
        f"scale |s| {abs(sb.scale):.4g} -> {abs(sa.scale):.4g}\n"
    )
