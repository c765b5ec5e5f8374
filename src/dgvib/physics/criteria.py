"""Design criteria: frequency separation and vibration isolation.

Every check has a stable code, like a linter's rule code; codes are never
reused for a different meaning. The README lists them (a test keeps it so).

References
----------
.. [1] Separation ±20 %: API 618 practice, common class practice (docs/standards.md §3.1).
.. [2] Isolation f/f_n >= 2.5 transmits <= ~20 % (Wärtsilä 34DF product guide:
   conical genset mounts transmit 10–20 % at f/f_n ≈ 2.5–3.3; docs/standards.md §3.1, §3.4).
.. [3] Level difference between genset mounts <= 2.0 mm, one shim per mount
   (Wärtsilä 34DF product guide; docs/standards.md §3.1).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

DEFAULT_SEPARATION = 0.20
DEFAULT_ISOLATION_RATIO = 2.5
#: Level difference between mounts that one shim per mount can take up. [m]
DEFAULT_LEVEL_DIFFERENCE = 0.002
#: The reduced model keeps every bending mode whose mounted frequency lies below
#: this multiple of (1 + separation) × the highest excitation (docs/model.md §3.7).
CUTOFF_FACTOR = 1.5

Kind = Literal["separation", "isolation", "static", "plausibility", "selection"]


@dataclass(frozen=True)
class Rule:
    """A check's identity: stable code, kind, the frequency it judges, and a summary."""

    code: str
    kind: Kind
    frequency: str
    summary: str


RULES: tuple[Rule, ...] = (
    Rule("S101", "separation", "mounted_bending", "mounted bending frequency p (eq. 20) clear of each excitation"),
    Rule("S102", "separation", "rigid_1", "rigid-body frequency p_T1 (eq. 22) clear of each excitation"),
    Rule("S103", "separation", "rigid_2", "rigid-body frequency p_T2 (eq. 22) clear of each excitation"),
    Rule("S201", "separation", "coupled_1", "coupled 3-DOF frequency 1 clear of each excitation"),
    Rule("S202", "separation", "coupled_2", "coupled 3-DOF frequency 2 clear of each excitation"),
    Rule("S203", "separation", "coupled_3", "coupled 3-DOF frequency 3 clear of each excitation"),
    Rule(
        "S204",
        "separation",
        "coupled_higher",
        "coupled frequencies 4 and above (more than 1 bending mode) clear of each excitation",
    ),
    Rule(
        "S205",
        "separation",
        "left_out",
        "full-FE modes left out of the reduced model (the first, and every further one below f_cut) clear of each excitation",
    ),
    *(
        Rule(
            f"S30{k}",
            "separation",
            f"rigid_body_{k}",
            f"rigid-body mode {k} of 6 (spatial model) clear of each excitation",
        )
        for k in range(1, 7)
    ),
    Rule(
        "S310",
        "separation",
        "spatial_bending",
        "each vertical bending mode of the spatial coupled model (the frame's bending with the six rigid motions) clear of each excitation",
    ),
    Rule(
        "S311",
        "separation",
        "spatial_lateral",
        "each lateral bending mode of the spatial coupled model clear of each excitation",
    ),
    Rule(
        "S312",
        "separation",
        "spatial_torsion",
        "each torsion mode of the spatial coupled model clear of each excitation",
    ),
    Rule(
        "S313",
        "separation",
        "lateral_partial",
        "each lateral bending mode's partial frequency on the mounts (it alone moving) clear of each excitation",
    ),
    Rule(
        "S314",
        "separation",
        "torsion_partial",
        "each torsion mode's partial frequency on the mounts (it alone moving) clear of each excitation",
    ),
    Rule(
        "S315",
        "separation",
        "spatial_left_out",
        "modes of the full 3-D FE frame on its mounts left out of the spatial model (the first, and every further "
        "one below f_cut) clear of each excitation",
    ),
    Rule("I101", "isolation", "rigid_1", "rotor frequency / p_T1 at least the isolation ratio"),
    Rule("I102", "isolation", "rigid_2", "rotor frequency / p_T2 at least the isolation ratio"),
    *(
        Rule(
            f"I20{k}",
            "isolation",
            f"rigid_body_{k}",
            f"rotor frequency / rigid-body mode {k} of 6 at least the isolation ratio",
        )
        for k in range(1, 7)
    ),
    Rule("M101", "static", "load", "static load of each mount at most its rated load"),
    Rule("M102", "static", "deflection", "static deflection of each mount at most its maximum"),
    Rule("M103", "static", "level", "static deflections of all mounts within the level difference one shim takes up"),
    Rule(
        "M104", "static", "tension", "no mount in tension in any load case, unless tension_allowed (spatial analysis)"
    ),
    Rule(
        "M105", "static", "peak_load", "peak load of each mount in the peak load cases at most its max_load (spatial)"
    ),
    Rule("M106", "static", "clearance", "travel of each mount from upright in every load case within its clearance"),
)

RULES_BY_CODE = {rule.code: rule for rule in RULES}

#: Plausibility warnings: an input a generating set cannot have, most often a unit
#: slip. They never fail a run unless it is strict (docs/standards.md §5).
WARNINGS: tuple[Rule, ...] = (
    Rule("W101", "plausibility", "", "total mass outside 100 kg – 2000 t"),
    Rule("W102", "plausibility", "", "frame length outside 0.3 – 40 m"),
    Rule("W103", "plausibility", "", "rotor speed outside 100 – 4000 rpm"),
    Rule(
        "W104",
        "plausibility",
        "",
        "a mount's static sag under an equal share of the weight, on its dynamic stiffness, outside 0.5 – 50 mm",
    ),
    Rule("W105", "plausibility", "", "a rigid-body frequency below 1 Hz"),
    Rule("W106", "plausibility", "", "an unbalance worse than balance grade G 40 for the rotor's mass"),
    Rule("W107", "plausibility", "", "a loss factor above 1"),
    Rule("W108", "plausibility", "", "a reduction error above 1e-2 (reduced model vs full FE beam)"),
    Rule("W109", "plausibility", "", "the rotor's mass outside 1 – 70 % of the set's"),
    Rule("W110", "selection", "", "the project settings leave no check of a family (S, I or M) for this file"),
    Rule("W111", "selection", "", "a criterion weaker than the practice it stands for (separation, isolation ratio)"),
    Rule("W112", "plausibility", "", "a vibration amplitude above 10 mm (0-peak): no mounted set runs so"),
    Rule("W113", "plausibility", "", "a mount's static stiffness outside 0.25 – 1.05 × its dynamic one"),
    Rule(
        "W114",
        "plausibility",
        "",
        "a lateral or vertical position further from the frame's axis than the frame is long",
    ),
    Rule(
        "W115",
        "plausibility",
        "",
        "a section's lateral bending or torsional stiffness outside 0.02 – 50 × its vertical E·J",
    ),
    Rule(
        "W116",
        "plausibility",
        "",
        "the file's load cases replace the class rules' and reach less heel or trim than their table asks",
    ),
    Rule(
        "W117",
        "plausibility",
        "",
        "a mount's rating more than 20 × (max_load 40 ×) its share of the weight, or a travel limit over 0.2 m",
    ),
    Rule(
        "W118",
        "plausibility",
        "",
        "a mount's table over frequency does not reach a frequency the check takes it at: its end value is held",
    ),
    Rule(
        "W119",
        "plausibility",
        "",
        "a mount's dynamic stiffness table falls with frequency: rubber stiffens with frequency (columns swapped?)",
    ),
)

#: A mount's rated_load over its share of the set's weight above which W117 (a unit slip: "60 MN" for kN); a
#: max_load gets twice the room. Genset mounts are chosen near 0.5 – 0.9 of their rating upright. [-]
IMPLAUSIBLE_RATING = 20.0
#: A max_deflection or clearance above which W117: rubber mounts deflect millimetres to a few centimetres. [m]
IMPLAUSIBLE_TRAVEL = 0.2

#: A section's lateral E·J and G·J_t over its vertical E·J: a generating set's frame, a few times wider than it
#: is high with its engine block, spans about 0.5 – 10; outside this range W115 (a unit slip: kN·m² for N·m²). [-]
PLAUSIBLE_FRAME_RATIO = (0.02, 50.0)

#: Static over dynamic stiffness of a mount: rubber is 1.2–1.4 (up to 2–3 for highly damped compounds)
#: times stiffer dynamically, a steel spring alike; outside this range W113 (a unit slip). [-]
PLAUSIBLE_STATIC_RATIO = (0.25, 1.05)

#: Families of checks, by the first letter of their codes (W110 names the one a settings file switched off).
FAMILIES = {"S": "natural frequencies", "I": "isolation", "M": "static mount loads"}

#: Warnings that report on the run, not on the file: no selection removes them, and a strict run does
#: not fail on them (the selection they report is the project's own choice).
RUN_WARNINGS = frozenset({"W110", "W111"})

#: Weakest criteria that still mean what they say (docs/standards.md §3): half the ±20 % separation
#: practice, and √2, below which mounts isolate nothing. Weaker ones warn W111.
WEAKEST_SEPARATION = 0.10
WEAKEST_ISOLATION_RATIO = 2.0**0.5
#: Largest plausible vibration amplitude of a mounted set, 0-peak [m] (ISO 8528-9 limits are ~0.1–1 mm r.m.s.).
PLAUSIBLE_AMPLITUDE = 10e-3

WARNINGS_BY_CODE = {rule.code: rule for rule in WARNINGS}

#: The ranges behind W101–W109 (W111, W112: below).
PLAUSIBLE_MASS = (100.0, 2.0e6)  # kg
PLAUSIBLE_LENGTH = (0.3, 40.0)  # m
PLAUSIBLE_SPEED = (100.0, 4000.0)  # rpm
PLAUSIBLE_SAG = (0.5e-3, 50e-3)  # m
PLAUSIBLE_RIGID_HZ = 1.0
PLAUSIBLE_GRADE = 40e-3  # m/s: G 40
PLAUSIBLE_LOSS_FACTOR = 1.0
PLAUSIBLE_REDUCTION_ERROR = 1e-2
PLAUSIBLE_ROTOR_SHARE = (0.01, 0.7)  # of the set's mass


def mode_cutoff(highest_excitation: ArrayLike, separation: ArrayLike) -> NDArray[np.float64]:
    """f_cut = 1.5·(1 + separation)·f_e,max: modes below it belong in the reduced model. [Hz]

    A mode just above the upper edge of the highest excitation band still
    shapes the response inside it; 1.5 × that edge keeps the modes whose
    quasi-static share of the response is more than a few per cent.
    """
    return np.asarray(CUTOFF_FACTOR * (1.0 + np.asarray(separation, dtype=float)) * np.asarray(highest_excitation))


def separation_margin(frequency: ArrayLike, excitation: ArrayLike) -> NDArray[np.float64]:
    """Signed relative distance (f − f_e)/f_e of a natural frequency from an excitation. [-]"""
    fe = np.asarray(excitation, dtype=float)
    return (np.asarray(frequency, dtype=float) - fe) / fe


def separation_margin_over(low: ArrayLike, high: ArrayLike, excitation: ArrayLike) -> NDArray[np.float64]:
    """:func:`separation_margin` of a frequency anywhere in [low, high] at its worst: 0 when the range holds the
    excitation (a resonance the range allows), else that of the end nearer it. [-]"""
    lo, hi, fe = (np.asarray(v, dtype=float) for v in (low, high, excitation))
    nearer = np.where(np.abs(lo - fe) <= np.abs(hi - fe), lo, hi)
    return np.asarray(np.where((lo <= fe) & (fe <= hi), 0.0, separation_margin(nearer, fe)), dtype=float)


def separation_passes(margin: ArrayLike, required: float) -> NDArray[np.bool_]:
    """A frequency is clear when it lies outside f_e·(1 ± required)."""
    return np.abs(np.asarray(margin, dtype=float)) >= required


def normalised_margin(kind: Kind, value: ArrayLike, required: ArrayLike) -> NDArray[np.float64]:
    """How far a check lies inside its limit, as a fraction of the limit: ≥ 0 passes. [-]

    separation: |f − f_e|/f_e ÷ required − 1; isolation: (f_e/f) ÷ required − 1;
    static: 1 − value ÷ limit (a load or a deflection at most its limit). The one
    measure every command ranks and reports margins by.
    """
    v = np.asarray(value, dtype=float)
    r = np.asarray(required, dtype=float)
    if kind == "separation":
        return np.asarray(np.abs(v) / r - 1.0)
    if kind == "isolation":
        return np.asarray(v / r - 1.0)
    return np.asarray(1.0 - v / r)


def compression_margin(least: ArrayLike, mean: ArrayLike) -> NDArray[np.float64]:
    """M104's normalised margin: the least compression load over the mean one (< 0: a mount in tension). [-]"""
    return np.asarray(np.asarray(least, dtype=float) / np.asarray(mean, dtype=float))


def isolation_ratio(excitation: ArrayLike, frequency: ArrayLike) -> NDArray[np.float64]:
    """Frequency ratio f_e/f_n of the rotor excitation to a rigid-body frequency. [-]"""
    return np.asarray(excitation, dtype=float) / np.asarray(frequency, dtype=float)
