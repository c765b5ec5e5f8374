"""Plausibility warnings W101–W114: inputs a generating set cannot have, most often a unit slip.

``stiffness = 4`` (meant 4 kN/mm) is a valid number of N/m that gives rigid-body
modes at 0.01 Hz and passes every check; positions in millimetres describe a
9 km frame of 40,000 t. A warning names the key and the line and, where a unit
slip is the likely cause, says which (docs/standards.md §5). Warnings never fail
a run unless it is strict. The ranges are in :mod:`dgvib.physics.criteria`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from dgvib.analysis.result import PlausibilityWarning
from dgvib.io.locate import line_of
from dgvib.io.machine import MAX_BENDING_MODES, Machine, scalar
from dgvib.physics import criteria
from dgvib.physics.static import GRAVITY
from dgvib.standards.inclinations import inclinations

#: Standard gravity for the static sag. [m/s²]
G = 9.80665


def _where(machine: Machine, key: tuple[str | int, ...]) -> tuple[str, int | None]:
    text = "".join(f"[{k}]" if isinstance(k, int) else ("." if i else "") + k for i, k in enumerate(key))
    return text, line_of(machine.source.lines, key) if machine.source else None


def _warn(machine: Machine, code: str, key: tuple[str | int, ...], message: str) -> PlausibilityWarning:
    name, line = _where(machine, key)
    return PlausibilityWarning(code=code, message=message, key=name, line=line)


def _outside(value: float, bounds: tuple[float, float]) -> bool:
    return not bounds[0] <= value <= bounds[1]


def _inside(value: float, bounds: tuple[float, float]) -> bool:
    return bounds[0] <= value <= bounds[1]


def warnings(
    machine: Machine,
    mass: float,
    rigid_hz: Sequence[float],
    reduction_error: tuple[float, ...],
    amplitudes: Sequence[tuple[tuple[str | int, ...], float]] = (),
) -> tuple[PlausibilityWarning, ...]:
    """Every plausibility warning of ``machine``, given its total mass [kg], rigid-body frequencies [Hz] (two in
    the vertical plane, and the six in space),
    reduction errors [-] and each load's key with the largest frame deflection it causes [m, 0-peak]
    (the analysis has them)."""
    found = [
        *_weak_criteria(machine),
        *_amplitude(machine, amplitudes),
        *_size(machine, mass),
        *_speed(machine),
        *_sag(machine, mass),
        *_rigid(machine, rigid_hz),
        *_grade(machine),
        *_rotor_share(machine, mass),
        *_loss_factors(machine),
        *_static_ratios(machine),
        *_positions_in_space(machine),
        *_frame_in_space(machine),
        *_class_inclinations(machine),
        *_ratings(machine, mass),
        *_reduction(machine, reduction_error),
    ]
    return tuple(found)


def _weak_criteria(machine: Machine) -> list[PlausibilityWarning]:
    """W111: a separation or isolation ratio so small that its checks pass nearly any design, from the
    file or the project settings (a pull request's dgvib.toml must not switch the gate off unseen)."""
    c = machine.criteria
    out = []
    if c.separation < criteria.WEAKEST_SEPARATION:
        out.append(
            _warn(
                machine,
                "W111",
                ("criteria", "separation"),
                f"separation {c.separation:.3g} is below {criteria.WEAKEST_SEPARATION:g}, half the ±20 % practice: "
                "the frequency checks S1xx/S2xx pass nearly any design",
            )
        )
    if c.isolation_ratio < criteria.WEAKEST_ISOLATION_RATIO:
        out.append(
            _warn(
                machine,
                "W111",
                ("criteria", "isolation_ratio"),
                f"isolation_ratio {c.isolation_ratio:.3g} is below √2, below which mounts isolate nothing: "
                "the isolation checks I1xx pass any design",
            )
        )
    return out


def _amplitude(
    machine: Machine, amplitudes: Sequence[tuple[tuple[str | int, ...], float]]
) -> list[PlausibilityWarning]:
    """W112 for each load that shakes the frame centimetres (an unbalance in g·mm given as kg·m, a couple
    in N·mm as N·m)."""
    return [
        _warn(
            machine,
            "W112",
            key,
            f"makes the frame vibrate {amplitude * 1e3:.3g} mm (0-peak); above {criteria.PLAUSIBLE_AMPLITUDE * 1e3:g} "
            "mm no mounted set runs: check this load's amplitude and unit",
        )
        for key, amplitude in amplitudes
        if amplitude > criteria.PLAUSIBLE_AMPLITUDE
    ]


def _size(machine: Machine, mass: float) -> list[PlausibilityWarning]:
    out = []
    length = float(machine.frame.length)
    millimetres = _millimetres(machine)
    if _outside(length, criteria.PLAUSIBLE_LENGTH):
        hint = f": positions in millimetres? did you mean {length / 1e3:g} m?" if millimetres else ""
        out.append(
            _warn(
                machine, "W102", ("frame", "stations"), f"the frame is {length:g} m long (plausible 0.3 – 40 m){hint}"
            )
        )
    if _outside(mass, criteria.PLAUSIBLE_MASS):
        hint = " (positions in millimetres make every section 1000× too long)" if millimetres else ""
        out.append(
            _warn(
                machine,
                "W101",
                ("frame", "mass_per_length"),
                f"the set's total mass is {mass / 1e3:.6g} t (plausible 0.1 – 2000 t){hint}",
            )
        )
    return out


def _speed(machine: Machine) -> list[PlausibilityWarning]:
    rpm = float(machine.rotor.speed)
    if not _outside(rpm, criteria.PLAUSIBLE_SPEED):
        return []
    hint = f": did you mean {rpm:g} Hz ({rpm * 60:g} rpm)?" if _inside(rpm * 60, criteria.PLAUSIBLE_SPEED) else ""
    return [
        _warn(machine, "W103", ("rotor", "speed"), f"speed = {rpm:g} rpm (plausible for a genset 100 – 4000 rpm){hint}")
    ]


def _sag(machine: Machine, mass: float) -> list[PlausibilityWarning]:
    """Each entry's static sag under an equal share of the weight, on its dynamic stiffness.

    Per entry, not on ΣC only: a unit slip on some of the mounts (``2600`` meant
    as N/mm beside ``"2.6 kN/mm"``) changes ΣC little but one entry a lot.
    """
    if any(m.stiffness is None for m in machine.mounts) or _millimetres(machine):
        return []  # left to `dgvib select`; or the mass is off by the length slip (W101, W102)
    share = mass * G / sum(m.count for m in machine.mounts)  # weight per physical mount [N]
    out = []
    for i, m in enumerate(machine.mounts):
        c = float(scalar(m.stiffness) or 0.0)
        sag = share / c
        if not _outside(sag, criteria.PLAUSIBLE_SAG):
            continue
        if _inside(sag / 1e6, criteria.PLAUSIBLE_SAG):
            hint = f": stiffness = {c:g} N/m; did you mean {c:g} kN/mm?"
        elif _inside(sag / 1e3, criteria.PLAUSIBLE_SAG):
            hint = f": stiffness = {c:g} N/m; did you mean {c:g} N/mm?"
        elif _inside(sag * 1e3, criteria.PLAUSIBLE_SAG):
            hint = f": stiffness = {c:g} N/m; did you mean {c / 1e3:g} N/mm?"
        else:
            hint = ""
        out.append(
            _warn(
                machine,
                "W104",
                ("mounts", i, "stiffness"),
                f"an equal share of the weight ({share / 1e3:.4g} kN per mount) would sag this mount {sag * 1e3:.4g} mm "
                f"on its dynamic stiffness (plausible 0.5 – 50 mm){hint}",
            )
        )
    return out


def _rotor_share(machine: Machine, mass: float) -> list[PlausibilityWarning]:
    """The rotor's mass against the set's: a generator rotor is some 5–30 % of a set."""
    rotor = machine.rotor.mass
    if rotor is None or _millimetres(machine):
        return []  # with positions in millimetres the set's mass is off (W101, W102)
    share = float(rotor) / mass
    if criteria.PLAUSIBLE_ROTOR_SHARE[0] <= share <= criteria.PLAUSIBLE_ROTOR_SHARE[1]:
        return []
    hint = f": did you mean {float(rotor):g} t?" if _inside(share * 1e3, criteria.PLAUSIBLE_ROTOR_SHARE) else ""
    return [
        _warn(
            machine,
            "W109",
            ("rotor", "mass"),
            f"the rotor's mass, {float(rotor):g} kg, is {share:.3g} of the set's {mass / 1e3:.4g} t "
            f"(plausible 1 – 70 %){hint}",
        )
    ]


def _millimetres(machine: Machine) -> bool:
    """True when the positions look like millimetres read as metres (W102's slip)."""
    length = float(machine.frame.length)
    return _outside(length, criteria.PLAUSIBLE_LENGTH) and _inside(length / 1e3, criteria.PLAUSIBLE_LENGTH)


def _rigid(machine: Machine, rigid_hz: Sequence[float]) -> list[PlausibilityWarning]:
    low = [f for f in rigid_hz if np.isfinite(f) and f < criteria.PLAUSIBLE_RIGID_HZ]
    if not low:
        return []
    cause = "the positions in millimetres (W102) first" if _millimetres(machine) else "the mounts' stiffness unit"
    if machine.spatial:
        cause += " (vertical, lateral and longitudinal)"
    return [
        _warn(
            machine,
            "W105",
            ("mounts",),
            f"a rigid-body frequency of {min(low):.3g} Hz (below 1 Hz no resilient genset mount is this soft: check {cause})",
        )
    ]


def _rotor_mass(machine: Machine) -> float | None:
    """The rotor's mass [kg]: ``[rotor] mass``, else the heaviest lumped mass at the rotor's x."""
    rotor = machine.rotor
    if rotor.mass is not None:
        return float(rotor.mass)
    tol = 1e-9 * float(machine.frame.length)
    at = [float(m.mass) for m in machine.frame.masses if abs(m.x - rotor.x) <= tol]
    return max(at) if at else None


def _grade(machine: Machine) -> list[PlausibilityWarning]:
    rotor = machine.rotor
    omega = 2.0 * np.pi * float(rotor.speed) / 60.0
    mass = _rotor_mass(machine)
    if rotor.balance_grade is not None:
        grade, key = float(rotor.balance_grade) * 1e-3, ("rotor", "balance_grade")
        given = f"balance_grade = {float(rotor.balance_grade):g}"
    elif rotor.unbalance is not None and mass is not None and mass > 0:
        grade, key = float(rotor.unbalance) * omega / mass, ("rotor", "unbalance")  # e·ω [m/s]
        given = f"unbalance = {float(rotor.unbalance):g} kg·m on a {mass:g} kg rotor"
    else:
        return []
    if grade <= criteria.PLAUSIBLE_GRADE:
        return []
    slip = " (a unit slip: g·m for kg·m?)" if key[1] == "unbalance" and grade / 1e3 <= criteria.PLAUSIBLE_GRADE else ""
    return [
        _warn(
            machine,
            "W106",
            key,
            f"{given} is balance grade G {grade * 1e3:.4g}, worse than G 40 (a crankshaft's; generator rotors are "
            f"G 2.5 – 6.3){slip}",
        )
    ]


def _loss_factors(machine: Machine) -> list[PlausibilityWarning]:
    places: list[tuple[tuple[str | int, ...], float]] = [(("frame", "loss_factor"), float(machine.frame.loss_factor))]
    places += [
        (("mounts", i, "loss_factor"), float(scalar(m.loss_factor) or 0.0)) for i, m in enumerate(machine.mounts)
    ]
    out = []
    for key, eta in places:
        if eta > criteria.PLAUSIBLE_LOSS_FACTOR:
            hint = f": a percentage? did you mean {eta / 100:g} ({eta:g} %)?" if eta <= 100 else ""
            name, _ = _where(machine, key)
            typical = "a welded steel frame is 0.01 – 0.05" if key[0] == "frame" else "rubber is 0.05 – 0.3"
            out.append(_warn(machine, "W107", key, f"{name} = {eta:g} (above 1: {typical}){hint}"))
    return out


def _static_ratios(machine: Machine) -> list[PlausibilityWarning]:
    """W113: a static stiffness the dynamic one does not bear out (a unit slip: "2 MN/mm" for "2 kN/mm")."""
    lo, hi = criteria.PLAUSIBLE_STATIC_RATIO
    out = []
    for i, m in enumerate(machine.mounts):
        k = scalar(m.stiffness)
        if m.static_stiffness is None or not k:
            continue
        ratio = float(m.static_stiffness) / k
        if not lo <= ratio <= hi:
            message = (
                f"static_stiffness is {ratio:.3g} × the dynamic stiffness (rubber is 1.2 – 1.4 times stiffer "
                "dynamically, so 0.7 – 0.85; check its unit)"
            )
            out.append(_warn(machine, "W113", ("mounts", i, "static_stiffness"), message))
    return out


def _frame_in_space(machine: Machine) -> list[PlausibilityWarning]:
    """W115: a section's lateral or torsional stiffness far from its vertical E·J (a unit slip: "3e4 kN*m^2"
    read right, but "3e4" for 3e10 N·m²), each key once, at its most implausible section."""
    if not machine.spatial:
        return []
    lo, hi = criteria.PLAUSIBLE_FRAME_RATIO
    vertical = np.asarray(machine.frame.bending_stiffness, dtype=float)
    out = []
    for key in ("lateral_bending_stiffness", "torsional_stiffness"):
        values = getattr(machine.frame, key)
        if values is None:
            continue
        ratio = np.asarray(values, dtype=float) / vertical
        worst = int(np.argmax(np.maximum(ratio / hi, lo / ratio)))
        if not lo <= ratio[worst] <= hi:
            message = (
                f"is {ratio[worst]:.3g} × the section's vertical bending stiffness (a frame spans about 0.5 – 10; "
                "check its unit: N·m²)"
            )
            out.append(_warn(machine, "W115", ("frame", key, worst), message))
    return out


def _class_inclinations(machine: Machine) -> list[PlausibilityWarning]:
    """W116: the file's [[load_cases]] (or load_cases = []) replace the class rules' cases and tilt the set
    less than their table asks (auxiliary machinery: 15° heel, 5° trim static; 22.5°, 7.5° dynamic): a gate
    that one line could turn green must say so."""
    cases = machine.load_cases
    if cases is None or not machine.spatial:
        return []
    row = inclinations("auxiliary")
    heel = max((abs(float(c.heel or 0.0) + float(c.roll or 0.0)) for c in cases), default=0.0)
    trim = max((abs(float(c.trim or 0.0) + float(c.pitch or 0.0)) for c in cases), default=0.0)
    if heel >= row.heel and trim >= row.trim:
        return []
    message = (
        f"replace the class rules' cases and tilt the set at most {heel:g}° athwartships and {trim:g}° fore-and-aft; "
        f"the class table asks {row.heel:g}° and {row.trim:g}° static, {row.roll:g}° and {row.pitch:g}° dynamic "
        "for main and auxiliary machinery (leave load_cases out to check them)"
    )
    return [_warn(machine, "W116", ("load_cases",), message)]


def _ratings(machine: Machine, mass: float) -> list[PlausibilityWarning]:
    """W117: a load rating far above the mount's share of the weight, or a travel limit of decimetres: a limit
    no design reaches turns its check off (a unit slip: "60 MN", "20 m")."""
    mounts = sum(m.count for m in machine.mounts)
    share = mass * GRAVITY / max(mounts, 1)
    out = []
    for i, m in enumerate(machine.mounts):
        for key, room in (("rated_load", criteria.IMPLAUSIBLE_RATING), ("max_load", 2 * criteria.IMPLAUSIBLE_RATING)):
            value = getattr(m, key)
            if value is not None and value > room * share:
                message = (
                    f"is {value / share:.3g} × the mount's share of the weight ({share / 1e3:.3g} kN): a limit no design "
                    "reaches (check its unit: N)"
                )
                out.append(_warn(machine, "W117", ("mounts", i, key), message))
        for key in ("max_deflection", "clearance"):
            value = getattr(m, key)
            if value is not None and value > criteria.IMPLAUSIBLE_TRAVEL:
                message = f"is {value:g} m: rubber mounts deflect millimetres to a few centimetres (check its unit: m)"
                out.append(_warn(machine, "W117", ("mounts", i, key), message))
    return out


def _positions_in_space(machine: Machine) -> list[PlausibilityWarning]:
    """W114: a y or z further from the frame's axis than the frame is long (millimetres read as metres)."""
    if not machine.spatial:
        return []
    length = float(machine.frame.length)
    z_f = float(machine.frame.z)
    places: list[tuple[tuple[str | int, ...], float | None, float]] = [(("frame", "z"), machine.frame.z, 0.0)]
    for i, m in enumerate(machine.mounts):
        places += [(("mounts", i, "y"), m.y, 0.0), (("mounts", i, "z"), m.z, z_f)]
    for i, lumped in enumerate(machine.frame.masses):
        places += [(("frame", "masses", i, "y"), lumped.y, 0.0), (("frame", "masses", i, "z"), lumped.z, z_f)]
    places += [(("rotor", "y"), machine.rotor.y, 0.0), (("rotor", "z"), machine.rotor.z, z_f)]
    out = []
    for key, value, axis in places:
        if value is None or abs(float(value) - axis) <= length:
            continue
        v = float(value)
        hint = f"; did you mean {v / 1e3:g} m ({v:g} mm)?" if abs(v / 1e3 - axis) <= length else ""
        message = f"{key[-1]} = {v:g} m lies {abs(v - axis):.3g} m from the frame's axis, more than the frame's length ({length:g} m){hint}"
        out.append(_warn(machine, "W114", key, message))
    return out


def _reduction(machine: Machine, reduction_error: tuple[float, ...]) -> list[PlausibilityWarning]:
    worst = max((abs(e) for e in reduction_error if np.isfinite(e)), default=0.0)
    if worst <= criteria.PLAUSIBLE_REDUCTION_ERROR:
        return []
    if _millimetres(machine):
        cause = "check the positions in millimetres (W102) first"
    elif isinstance(machine.model.bending_modes, int) and machine.model.bending_modes < MAX_BENDING_MODES:
        cause = 'check frame.bending_stiffness (N·m²), or raise [model] bending_modes (or use "auto")'
    else:
        cause = "check frame.bending_stiffness (N·m²)"
    if machine.spatial and (machine.frame.lateral_bending_stiffness or machine.frame.torsional_stiffness):
        cause += (
            " and, in space, lateral_bending_stiffness, torsional_stiffness and [model] lateral_modes, torsion_modes"
        )
    return [
        _warn(
            machine,
            "W108",
            ("frame", "bending_stiffness"),
            f"the reduced model is up to {worst:.3g} (relative) off the full FE model (plausible below 1e-2): the "
            f"frame is far softer than its mounts; {cause}",
        )
    ]


def tables(machine: Machine, natural_hz: Sequence[float], load_hz: Sequence[float]) -> tuple[PlausibilityWarning, ...]:
    """The warnings about the mounts' tables over frequency (the analyses see them taken at a frequency): W118
    (:func:`table_reach`) and W119 (:func:`_falling_tables`)."""
    return (*table_reach(machine, natural_hz, load_hz), *_falling_tables(machine))


def table_reach(
    machine: Machine, natural_hz: Sequence[float], load_hz: Sequence[float]
) -> tuple[PlausibilityWarning, ...]:
    """W118: a table over frequency that does not reach every frequency the check takes it at: a stiffness at the
    natural frequencies it judges and the loads' frequencies, a loss factor at the loads' [Hz] (beyond its ends
    the end value is held). One warning for each property and range, at its first entry."""
    seen: dict[tuple[str, tuple[float, float]], list[int]] = {}
    for i, m in enumerate(machine.mounts):
        for key, table in m.tables.items():
            seen.setdefault((key, table.span), []).append(i)
    out = []
    for (key, (low, high)), entries in seen.items():
        used = set(load_hz) if key == "loss_factor" else {*natural_hz, *load_hz}
        outside = sorted(f for f in used if not low <= f <= high)
        if not outside:
            continue
        which = (
            f"{outside[0]:.4g} Hz"
            if len(outside) == 1
            else f"{len(outside)} frequencies, {outside[0]:.4g} to {outside[-1]:.4g} Hz"
        )
        n = len(entries) - 1
        more = f" (and on {n} more {'entry' if n == 1 else 'entries'} with that range)" if n else ""
        message = (
            f"the table covers {low:g} to {high:g} Hz{more}, and the check takes it at {which}: the value at the "
            "nearer end is held there; extend the table with the maker's data"
        )
        out.append(_warn(machine, "W118", ("mounts", entries[0], key), message))
    return tuple(out)


def _falling_tables(machine: Machine) -> list[PlausibilityWarning]:
    """W119: a dynamic stiffness table whose value at its highest frequency is below the one at its lowest: a
    rubber mount stiffens with frequency (its storage modulus rises), so the columns are likely swapped or
    reversed. (The analysis takes it as given: the natural frequencies are unique either way.)"""
    out = []
    for i, m in enumerate(machine.mounts):
        for key, table in m.tables.items():
            if key == "loss_factor" or not table.value[-1] < table.value[0]:
                continue
            (f0, f1), (v0, v1) = table.span, (table.value[0], table.value[-1])
            message = (
                f"falls from {v0:.4g} N/m at {f0:g} Hz to {v1:.4g} N/m at {f1:g} Hz: a rubber mount stiffens with "
                "frequency; are the values in the order of the frequencies?"
            )
            out.append(_warn(machine, "W119", ("mounts", i, key), message))
    return out
