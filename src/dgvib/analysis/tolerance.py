"""Stiffness tolerances: the frequency and isolation checks judged over every stiffness the mounts may have.

A ``[[mounts]]`` entry with a ``tolerance`` t (±, manufacturing) and ``stiffness_factors`` F (temperature,
ageing) has its dynamic stiffness, every axis, anywhere in [low, high]·k with low = (1 − t)·min(F ∪ {1})
and high = (1 + t)·max(F ∪ {1}).

Which stiffnesses to try. Every natural frequency dgvib judges is an ordered eigenvalue of K·u = λ·M·u (or,
for p and p_T, of a partial system) with M fixed and K = K_0 + Σ k_i·B_i, each B_i positive semi-definite:
by Weyl's monotonicity theorem (Courant–Fischer) every ordered λ_j is non-decreasing in every k_i. Over the
box of stiffnesses, each frequency therefore runs exactly over [f_j(all low), f_j(all high)], and takes
every value between (the box is connected). Two analyses bound every frequency check: "all soft" and "all
stiff". Mixed corners (the mounts ahead of the centre of mass soft and those behind stiff, port soft and
starboard stiff) turn the mode shapes most, so they change the modes' names and the response, but they
cannot move a frequency outside that range; with ``samples`` > 0, seeded Monte Carlo draws (each entry's
multiplier uniform in its [low, high], independently) show the spread inside it, and are part of the
judgement too. A separation check fails when any stiffness in the box brings its frequency within the
separation of the excitation (an excitation inside the range is a resonance the tolerance allows: margin
−1); an isolation check is judged at the highest frequency. The static checks and the response stay at the
nominal stiffness.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Literal

import numpy as np

from dgvib.analysis.result import Check, Result, Tolerance, risk_of
from dgvib.io.machine import FrequencyTable, Machine, Mount
from dgvib.physics import criteria

#: The stiffness keys a multiplier scales (the dynamic ones: the static stiffness is the statics').
SCALED = ("stiffness", "stiffness_lateral", "stiffness_longitudinal")


def bounds(machine: Machine) -> tuple[np.ndarray, np.ndarray] | None:
    """Per ``[[mounts]]`` entry the lowest and highest multiplier of its dynamic stiffness; None when no entry
    gives a tolerance or stiffness factors."""
    if all(m.tolerance is None and m.stiffness_factors is None for m in machine.mounts):
        return None
    low, high = [], []
    for m in machine.mounts:
        t = float(m.tolerance or 0.0)
        factors = [1.0, *(float(f) for f in m.stiffness_factors or ())]
        low.append((1.0 - t) * min(factors))
        high.append((1.0 + t) * max(factors))
    return np.array(low), np.array(high)


def cases(low: np.ndarray, high: np.ndarray, samples: int = 0, seed: int = 0) -> list[tuple[str, np.ndarray]]:
    """The multipliers to analyse beside the nominal ones: all soft, all stiff, then ``samples`` seeded draws."""
    out = [("all soft", low), ("all stiff", high)]
    rng = np.random.default_rng(seed)
    out += [(f"sample {k + 1}", rng.uniform(low, high)) for k in range(samples)]
    return out


def scaled(machine: Machine, multipliers: Sequence[float] | np.ndarray, nominal: Result) -> Machine:
    """``machine`` with each entry's dynamic stiffnesses times its multiplier, and the reduced model's mode
    counts fixed at the nominal analysis's (so that every case judges the same modes)."""
    mounts = [times(m, float(f)) for m, f in zip(machine.mounts, multipliers)]
    counts = {"bending_modes": nominal.bending_modes}
    freq = nominal.frequencies
    if machine.frame.lateral_bending_stiffness is not None and freq.lateral_partial:
        counts["lateral_modes"] = len(freq.lateral_partial)
    if machine.frame.torsional_stiffness is not None and freq.torsion_partial:
        counts["torsion_modes"] = len(freq.torsion_partial)
    out = machine.model_copy(update={"mounts": mounts, "model": machine.model.model_copy(update=counts)})
    if machine.source is not None:
        out.attach_source(machine.source)
    return out


def times(m: Mount, factor: float) -> Mount:
    """The entry with its dynamic stiffness times ``factor`` (a table: every value)."""
    return m.model_copy(update={k: _scaled(v, factor) for k in SCALED if (v := getattr(m, k)) is not None})


def _scaled(value: float | FrequencyTable, factor: float) -> float | FrequencyTable:
    return value.scaled(factor) if isinstance(value, FrequencyTable) else float(value) * factor


def _key(checks: Sequence[Check]) -> dict[tuple[str, str, int], Check]:
    """Checks by (code, excitation, occurrence): the same check in analyses of the same modes."""
    seen: dict[tuple[str, str], int] = {}
    out = {}
    for c in checks:
        n = seen.get((c.code, c.excitation), 0)
        seen[(c.code, c.excitation)] = n + 1
        out[(c.code, c.excitation, n)] = c
    return out


class Spread:
    """Each frequency check's frequency over the analyses of a tolerance, folded in one at a time (memory does
    not grow with the number of samples): its lowest and highest value, and the one nearest its excitation,
    each with the case that gave it."""

    def __init__(self, nominal: Result) -> None:
        self.nominal = nominal
        self.checks = {k: c for k, c in _key(nominal.checks).items() if _judged(c)}
        self.low = {k: (float(c.frequency_hz or 0.0), "nominal") for k, c in self.checks.items()}
        self.high = dict(self.low)
        self.near = dict(self.low)

    def add(self, name: str, result: Result) -> None:
        """Fold in one more analysis, ``name`` ("all soft", "sample 3" …)."""
        for key, c in _key(result.checks).items():
            if key not in self.checks or c.frequency_hz is None:
                continue
            f, fe = float(c.frequency_hz), float(self.checks[key].excitation_hz or 0.0)
            if f < self.low[key][0]:
                self.low[key] = (f, name)
            if f > self.high[key][0]:
                self.high[key] = (f, name)
            if abs(f - fe) < abs(self.near[key][0] - fe):
                self.near[key] = (f, name)


def _judged(c: Check) -> bool:
    return c.kind != "static" and c.frequency_hz is not None and c.excitation_hz is not None


def judged(spread: Spread, tolerance: Tolerance) -> Result:
    """The nominal result with each frequency and isolation check judged at its worst over the spread: the
    range of its frequency, the case of the worst margin, the status there (pass or fail, before any waiver:
    the caller waives anew); status and risk anew."""
    nominal = spread.nominal
    out = []
    for key, c in _key(nominal.checks).items():
        out.append(_worst(c, spread.low[key], spread.high[key], spread.near[key]) if key in spread.checks else c)
    checks = tuple(out)
    status: Literal["pass", "fail"] = "fail" if any(c.status == "fail" for c in checks) else "pass"
    separation = nominal.criteria.get("separation", criteria.DEFAULT_SEPARATION)
    return replace(nominal, checks=checks, status=status, risk=risk_of(checks, separation), tolerance=tolerance)


def _worst(c: Check, low: tuple[float, str], high: tuple[float, str], near: tuple[float, str]) -> Check:
    """The check at the worst frequency of its range: the highest for isolation, else the excitation itself when
    the range holds it, else the value nearest it; each (Hz, the case that gave it)."""
    fe = float(c.excitation_hz or 0.0)
    lo, hi = low[0], high[0]
    if c.kind == "isolation":
        f, name = high
        margin = fe / f
    else:
        inside = lo <= fe <= hi
        f, name = (fe, "a stiffness between all soft and all stiff") if inside else near
        margin = float(criteria.separation_margin_over(lo, hi, fe))
    judged = criteria.normalised_margin(c.kind, margin, c.required)
    return replace(
        c,
        frequency_hz=f,
        margin=margin,
        status="pass" if judged >= 0 else "fail",
        waiver=None,
        nominal_hz=c.frequency_hz,
        frequency_range_hz=(lo, hi),
        worst_case=name,
    )
