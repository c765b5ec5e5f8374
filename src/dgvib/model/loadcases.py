"""The load cases of the set at rest on its mounts in space: the file's ``[[load_cases]]``, or the class rules'.

Gravity on an upright ship comes first, always (the levels, M103, are judged on it). Then the file's
cases, or by default (no ``load_cases`` key) the inclinations of the classification societies' common
table for ``[machine] service`` (:mod:`dgvib.standards.inclinations`): the static heel with the static
trim and the dynamic roll with the dynamic pitch, each in the four combinations of their signs (the
table has them occur at the same time, and a set is rarely symmetric); with ``[machine] power`` the
rated torque's reaction, and with ``short_circuit_factor`` the short-circuit torque's. A case is static
(judged against the mounts' rated_load) or a peak (dynamic angles, accelerations, the short-circuit
torque: judged against max_load). docs/model.md §10 "Load cases".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dgvib.io.machine import LoadCase, Machine
from dgvib.physics import static
from dgvib.standards.inclinations import inclinations

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CaseSpec:
    """One load case as the physics takes it: angles [deg] (heel and trim static, roll and pitch dynamic
    amplitudes with their periods [s] and axes [m]), the ship's acceleration at the set (3,) [g], the torque
    reaction as a multiple of the rated torque, and where it comes from (``entry``: its index in
    ``[[load_cases]]``, None for gravity and the class rules' cases)."""

    name: str
    peak: bool
    heel: float = 0.0
    trim: float = 0.0
    roll: float = 0.0
    roll_period: float | None = None
    roll_axis_z: float | None = None
    pitch: float = 0.0
    pitch_period: float | None = None
    pitch_axis_x: float | None = None
    pitch_axis_z: float | None = None
    acceleration: tuple[float, float, float] = (0.0, 0.0, 0.0)
    torque: float = 0.0
    entry: int | None = None


GRAVITY_CASE = CaseSpec("gravity", peak=False)


def _side(angle: float, positive: str, negative: str) -> str:
    return f"{abs(angle):.3g}° {positive if angle >= 0 else negative}"


def class_cases(machine: Machine) -> tuple[CaseSpec, ...]:
    """The default cases: the class table's row for ``[machine] service`` in the four sign combinations of
    heel and trim (static) and of roll and pitch (peak), each with the rated torque when ``[machine] power``
    gives it (the set runs at rated load on a heeled ship), and the short-circuit torque on an upright ship
    with ``short_circuit_factor``."""
    info = machine.machine
    row = inclinations(info.service or "auxiliary", None if info.ship_length is None else float(info.ship_length))
    rated = 1.0 if info.power is not None else 0.0
    with_torque = ", rated torque" if rated else ""
    out: list[CaseSpec] = []
    for dynamic in (False, True):
        a, b = (row.roll, row.pitch) if dynamic else (row.heel, row.trim)
        for sa in (1.0, -1.0):
            for sb in (1.0, -1.0):
                words = ("roll", "pitch") if dynamic else ("heel", "trim")
                name = (
                    f"{words[0]} {_side(sa * a, 'port down', 'starboard down')}, "
                    f"{words[1]} {_side(sb * b, '+x end down', '-x end down')}{with_torque}"
                )
                if dynamic:
                    out.append(CaseSpec(name, peak=True, roll=sa * a, pitch=sb * b, torque=rated))
                else:
                    out.append(CaseSpec(name, peak=False, heel=sa * a, trim=sb * b, torque=rated))
    if info.power is not None:
        if info.short_circuit_factor is not None:
            factor = float(info.short_circuit_factor)
            out.append(CaseSpec(f"short-circuit torque ({factor:g} × rated)", peak=True, torque=factor))
    return tuple(out)


def _from_file(j: int, case: LoadCase, machine: Machine) -> CaseSpec:
    def value(v: object) -> float:
        return 0.0 if v is None else float(v)  # type: ignore[arg-type]

    torque = {"rated": 1.0, "short_circuit": value(machine.machine.short_circuit_factor)}.get(case.torque or "", 0.0)
    return CaseSpec(
        case.name,
        peak=case.peak,
        heel=value(case.heel),
        trim=value(case.trim),
        roll=value(case.roll),
        roll_period=None if case.roll_period is None else float(case.roll_period),
        roll_axis_z=None if case.roll_axis_z is None else float(case.roll_axis_z),
        pitch=value(case.pitch),
        pitch_period=None if case.pitch_period is None else float(case.pitch_period),
        pitch_axis_x=None if case.pitch_axis_x is None else float(case.pitch_axis_x),
        pitch_axis_z=None if case.pitch_axis_z is None else float(case.pitch_axis_z),
        acceleration=(
            value(case.acceleration_longitudinal),
            value(case.acceleration_transverse),
            value(case.acceleration_vertical),
        ),
        torque=torque,
        entry=j,
    )


def describe(spec: CaseSpec) -> str:
    """What a case loads the set with, in words: "heel 15°, roll 22.5° (period 10 s, axis at z = 4 m), …"."""
    parts = [f"{k} {v:.4g}°" for k, v in (("heel", spec.heel), ("trim", spec.trim)) if v]
    for name, angle, period, axis in (
        ("roll", spec.roll, spec.roll_period, None if spec.roll_axis_z is None else f"z = {spec.roll_axis_z:g} m"),
        ("pitch", spec.pitch, spec.pitch_period, _pitch_axis(spec)),
    ):
        if angle:
            extra = "" if period is None else f" (period {period:g} s, axis {axis or 'through the centre of mass'})"
            parts.append(f"{name} {angle:.4g}°{extra}")
    parts += [
        f"{word} acceleration {a:+.3g} g"
        for word, a in zip(("longitudinal", "transverse", "vertical"), spec.acceleration)
        if a
    ]
    if spec.torque:
        parts.append("rated torque" if spec.torque == 1.0 else f"{spec.torque:g} × rated torque")
    return ", ".join(parts) or "gravity alone"


def _pitch_axis(spec: CaseSpec) -> str | None:
    if spec.pitch_axis_x is None and spec.pitch_axis_z is None:
        return None
    x = "the centre's x" if spec.pitch_axis_x is None else f"x = {spec.pitch_axis_x:g} m"
    z = "the centre's z" if spec.pitch_axis_z is None else f"z = {spec.pitch_axis_z:g} m"
    return f"{x}, {z}"


def source_words(machine: Machine) -> str:
    """Where the cases come from, in words for the reports."""
    if machine.load_cases == []:
        return "the file's load_cases = [] (gravity alone)"
    if machine.load_cases is not None:
        return "the file's [[load_cases]]"
    service = machine.machine.service or "auxiliary"
    row = inclinations(service, None if machine.machine.ship_length is None else float(machine.machine.ship_length))
    what = "an emergency generating set" if service == "emergency" else f"{service} machinery"
    return (
        f"the class rules for {what} ({row.heel:g}° heel with {row.trim:.3g}° trim, static; {row.roll:g}° roll "
        f"with {row.pitch:g}° pitch, peak)"
    )


def case_specs(machine: Machine) -> tuple[CaseSpec, ...]:
    """Gravity, then the file's ``[[load_cases]]`` in file order, or the class rules' (:func:`class_cases`)."""
    if machine.load_cases is None:
        return (GRAVITY_CASE, *class_cases(machine))
    return (GRAVITY_CASE, *(_from_file(j, c, machine) for j, c in enumerate(machine.load_cases)))


def case_load(
    spec: CaseSpec, mass: float, centre: ArrayLike, inertia: ArrayLike, rated_torque_reaction: float
) -> FloatArray:
    """The load of one case at the centre of mass (6,) [N, N·m] (:func:`dgvib.physics.static.rigid_load`).

    At the extreme of a roll of amplitude φ and period T the ship is tilted by heel + φ and accelerates back,
    θ̈_x = +φ·(2π/T)² (φ > 0 has the port side down: θ_x = −φ); a pitch ψ gives θ_y = +ψ and θ̈_y = −ψ·(2π/T)².
    The roll axis lies along x at y = 0 and z = roll_axis_z, the pitch axis along y at x = pitch_axis_x,
    z = pitch_axis_z; an axis not given passes through the centre of mass. ``rated_torque_reaction``: the
    moment about +x of the rated torque's reaction [N·m] (−σ·P/ω).
    """
    c = np.asarray(centre, dtype=float)
    gravity = static.gravity_in_set(math.radians(spec.heel + spec.roll), math.radians(spec.trim + spec.pitch))
    alpha = np.zeros(3)
    if spec.roll_period is not None:
        alpha[0] = math.radians(spec.roll) * (2.0 * math.pi / spec.roll_period) ** 2
    if spec.pitch_period is not None:
        alpha[1] = -math.radians(spec.pitch) * (2.0 * math.pi / spec.pitch_period) ** 2
    # Each rotation about its own axis: the lever of each is the centre's offset from that axis.
    roll_point = c if spec.roll_axis_z is None else np.array([c[0], 0.0, spec.roll_axis_z])
    pitch_point = c
    if spec.pitch_axis_x is not None or spec.pitch_axis_z is not None:
        x = c[0] if spec.pitch_axis_x is None else spec.pitch_axis_x
        pitch_point = np.array([x, c[1], c[2] if spec.pitch_axis_z is None else spec.pitch_axis_z])
    g_acc = static.GRAVITY * np.asarray(spec.acceleration, dtype=float)
    moment = np.array([spec.torque * rated_torque_reaction, 0.0, 0.0])
    with_roll = static.rigid_load(
        mass,
        c,
        inertia,
        gravity,
        angular_acceleration=(alpha[0], 0.0, 0.0),
        axis_point=roll_point,
        acceleration=g_acc,
        moment=moment,
    )
    pitching = static.rigid_load(
        mass, c, inertia, np.zeros(3), angular_acceleration=(0.0, alpha[1], 0.0), axis_point=pitch_point
    )
    return np.asarray(with_roll + pitching, dtype=float)


def case_loads(
    machine: Machine, mass: float, centre: ArrayLike, inertia: ArrayLike, rated_torque_reaction: float
) -> tuple[tuple[CaseSpec, ...], FloatArray]:
    """Every case (:func:`case_specs`) and its load at the centre of mass, (cases, 6) [N, N·m]."""
    specs = case_specs(machine)
    return specs, np.stack([case_load(s, mass, centre, inertia, rated_torque_reaction) for s in specs])
