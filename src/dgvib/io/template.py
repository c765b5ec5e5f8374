"""The commented template machine description that ``dgvib init`` writes.

The data are written with tomli-w (strings are escaped properly, whatever the
name); the comments around them explain every key with its unit and its rule,
as the README's format reference does. The numbers are illustrative, not a real
machine, and chosen so that the template passes ``dgvib check``:

    uniform 8 m frame, 4 sections, 5000 kg/m, E*J = 2e9 N*m^2, generator rotor
    6 t lumped at x = 6.5 m; 4 mount positions x 2 mounts of 3 kN/mm, eta = 0.1;
    720 rpm, rotor 6 t balanced to G 6.3; orders 2 and 4.5.
    -> rigid-body 3.5 and 4.2 Hz (12 Hz / 4.2 = 2.8 >= 2.5), mounted bending
       34.6 Hz (+44 % from 24 Hz, -36 % from 54 Hz).
"""

from __future__ import annotations

from typing import Any

import tomli_w

__all__ = ["template"]

# (key, comment lines) per table, in the order they are written. Each comment says
# the unit and the rule; the values come from _DATA.
_HEADER = """\
# dgvib machine description, format 1 -- written by `dgvib init`.
#
# Check it with `dgvib check FILE`; validate the input only with `dgvib validate FILE`.
# The numbers below are ILLUSTRATIVE (a uniform 8 m frame on 8 mounts): replace them
# with your machine's. They pass every check as written.
#
# Numbers are in the unit shown in the comment. Any quantity, also an element of an
# array, may instead be a string with its unit: "720 rpm", "12 Hz", "4.5 kN/mm",
# "12 t", "3 t/m", "2 GN*m^2", "400 g*m", "2500 mm". A shaft speed of "12 Hz" is
# 720 rpm (12 revolutions per second). A wrong dimension is an error, and so is any
# key not listed here (a typo such as `stifness` is never silently ignored).
# Positions x may use any origin; they must lie on the frame (stations[0] ... stations[-1]).
"""

_COMMENTS: dict[str, dict[str, str]] = {
    "": {
        "format": "Format version of this file: 1 (optional).",
    },
    "machine": {
        "": "[machine] What the set is.",
        "name": "Name of the generating set (required string).",
        "description": "Free text (optional).",
        "power": "kW. Rated power at cos phi = 0.8 (optional): selects the ISO 8528-9 limit row.",
    },
    "frame": {
        "": "[frame] The common frame with engine and generator, as a beam of sections.",
        "stations": "m. Section boundaries along the frame: >= 2 values, strictly increasing, any origin.",
        "mass_per_length": "kg/m. Mass per length of each section, one per section (len(stations) - 1), > 0.",
        "bending_stiffness": "N*m^2. Bending stiffness E*J of each section (2.0e9 here), one per section, > 0.",
        "loss_factor": (
            "Structural loss factor eta >= 0 of the frame, E*J*(1 + i*eta) (optional; default 0, the\n"
            "paper's undamped frame). A welded steel frame carrying engine and generator: about 0.01-0.05."
        ),
    },
    "frame.masses": {
        "": (
            "[[frame.masses]] Optional lumped masses on the frame (generator rotor, flywheel,\n"
            "turbocharger ...); repeat the table for each one."
        ),
        "name": "Name of the mass.",
        "x": "m. Position of its centre, on the frame.",
        "mass": "kg. > 0.",
        "inertia": "kg*m^2. Pitch inertia about its own centre, >= 0 (optional, default 0).",
    },
    "mounts": {
        "": (
            "[[mounts]] Resilient mounts: at least one entry, one per position along the frame.\n"
            "The mounts must not all stand at one x (nothing would restrain pitch).\n"
            "Further optional keys of an entry are listed at the end of this file."
        ),
        "name": "Name of the mount position.",
        "x": "m. Position, on the frame.",
        "stiffness": 'N/m. Vertical dynamic stiffness of ONE mount, > 0 (3.0e6 N/m = "3 kN/mm").',
        "count": "Integer >= 1: identical mounts at this x, e.g. port + starboard (optional, default 1).",
        "loss_factor": "Loss factor eta >= 0 of the rubber, stiffness C*(1 + i*eta) (optional, default 0).",
    },
    "rotor": {
        "": (
            "[rotor] The generator rotor whose unbalance excites the set. Give the unbalance in\n"
            "exactly one form: `unbalance`, OR `mass` and `balance_grade` together."
        ),
        "speed": "rpm. Shaft speed, > 0.",
        "x": "m. Where the unbalance force acts (x_f), on the frame.",
        "unbalance": "kg*m. Residual unbalance U = m_u * e, > 0.",
        "mass": "kg. Rotor mass, > 0, with balance_grade.",
        "balance_grade": "mm/s. ISO 21940-11 balance grade G (6.3 for G 6.3), > 0, with mass.",
    },
    "excitations": {
        "": (
            "[[excitations]] Optional further excitations, checked for separation like the rotor\n"
            "speed. Each has a name and exactly one of: `order` (a multiple of the shaft speed,\n"
            "e.g. 2, or 4.5 for the firing order of a 9-cylinder four-stroke) or `frequency`\n"
            "(Hz, a fixed frequency, e.g. 120 for twice the line frequency of a 60 Hz grid)."
        ),
        "name": "Name of the excitation.",
        "order": "Multiple of the shaft speed, > 0.",
        "frequency": "Hz. Fixed frequency, > 0.",
        "force": "N. Optional: a vertical force of this amplitude (0-peak) at x, solved like the unbalance.",
        "moment": "N*m. Optional: a pitching couple M0 (0-peak), e.g. an engine free couple, at x.",
        "x": "m. Where the force or couple acts (with force or moment).",
        "speed_law": '"constant" (default) or "quadratic": amplitude ~ speed^2 in `dgvib sweep` (inertia forces).',
    },
    "criteria": {
        "": "[criteria] Acceptance criteria (optional table; these are the defaults).",
        "separation": (
            "0 < separation < 1, default 0.20: every natural frequency must lie outside\n"
            "f_e * (1 +- separation) for every excitation f_e."
        ),
        "isolation_ratio": (
            "> 0, default 2.5: f_rotor / p_T >= isolation_ratio for both rigid-body\n"
            "frequencies p_T1 and p_T2 (the mounts then transmit <= ~20 %)."
        ),
        "max_level_difference": (
            "m, default 0.002: static deflections of all mounts within 2 mm (one shim each);\n"
            "checked when every mount has a static_stiffness."
        ),
    },
}

_FOOTER = """\
# Optional keys of a [[mounts]] entry:
# group = "A"                  # entries of one group get the same type in `dgvib select`
#                              # (and may then leave out stiffness)
# type = "CM-45"               # catalogue type name (informational)
# static_stiffness = 2.3e6     # N/m, ONE mount: with it on every entry, static loads
#                              # and deflections are reported
# rated_load = 40e3            # N, rated static load of ONE mount (check M101)
# max_deflection = 0.012       # m, largest static deflection (check M102)
# tolerance = 0.15             # +-15 % on the dynamic stiffness: the frequency checks are
#                              # judged over it (all soft ... all stiff)
# stiffness_factors = [0.85, 1.2]  # further multipliers to cover (temperature, ageing)

# A further excitation at a fixed frequency, e.g.:
# [[excitations]]
# name = "twice line frequency (60 Hz grid)"
# frequency = 120          # Hz

# An excitation may also be a load (force, N, or moment, N*m, 0-peak at rated
# speed, at x), solved like the unbalance and combined with it as r.m.s.; e.g. the
# free 1st-order couple of an in-line engine, which grows with speed squared:
# [[excitations]]
# name = "1st-order free couple"
# order = 1
# moment = 20e3            # N*m
# x = 3.5                  # m, crankshaft centre
# speed_law = "quadratic"  # constant (default) or quadratic

# [model] How the frame is reduced: bending_modes = "auto" (default) keeps every
# free-free bending mode whose mounted frequency lies below 1.5 x (1 + separation)
# x the highest excitation; N keeps N (1 is the paper's 3-DOF model). The checks
# S204 judge modes 4 and above, S205 the first full-FE mode left out.
# [model]
# bending_modes = 1

# [[waivers]] An engineering sign-off that accepts a failing check until a date:
# code (a check code, e.g. "S101"), reason (required, why the failure is
# acceptable), approved_by, expires (a TOML date: the last day the waiver holds),
# excitation (optional: only checks against the excitation of that name). E.g.:
# [[waivers]]
# code = "S101"
# reason = "bending resonance accepted after a shop test, report R-123"
# approved_by = "A. Engineer"
# expires = 2027-06-30
# excitation = "2nd order"

# [review] Who made and who checked the design (optional), shown in the report's header:
# [review]
# project = "Hull 1234, auxiliary genset 2"
# revision = "B"
# author = "A. Designer"
# checked_by = "C. Checker"

# The design space of `dgvib select` (optional), one [[select.group]] per group:
# [select]
# [[select.group]] The design space of `dgvib select` for one group of mounts:
# name (the group), types (catalogue types allowed; default all), x_options
# (alternative positions: each a list with one x per entry of the group). E.g.:
# [[select.group]]
# name = "A"
# types = ["CM-30", "CM-45"]
# x_options = [[0.5, 2.5], [0.7, 2.7]]

# The spatial analysis (optional): give EVERY [[mounts]] entry a lateral position y and
# the set is analysed in space instead of in the vertical plane. Axes: x along the frame,
# y lateral (positive to port), z up. Without y anywhere, the keys only the spatial
# analysis uses (lateral stiffness, a mount's z or inclination, torque, a yaw couple)
# are refused, so that nothing is silently ignored. Keys of a [[mounts]] entry:
# y = 0.6                          # m, elastic centre; count = 1: one mount at y,
#                                  # count = 2: a mirror pair at +y and -y (then y > 0)
# z = -0.05                        # m, height of the elastic centre (default 0, the mount plane)
# stiffness_lateral = 1.0e6        # N/m, ONE mount along its own y axis (required)
# stiffness_longitudinal = 1.2e6   # N/m, ONE mount along its own x axis (required)
#                                  # (a group entry left to `dgvib select` may leave both out)
# inclination = 30                 # deg, its axes turned about x, -90 < angle < 90 (default 0);
#                                  # a pair is mirrored: +30 at +y, -30 at -y (a V-arrangement)
# Keys of [frame]:
# z = 0.4                          # m, height of the frame's axis and its mass (default 0)
# roll_inertia_per_length = [300]  # kg*m^2/m about the frame's axis: one per section, or one for all
# lateral_bending_stiffness = [3.0e10]  # N*m^2, E*J about the vertical axis, one per section
#                                  # (without it the frame is rigid laterally)
# torsional_stiffness = [5.0e9]    # N*m^2, G*J_t, one per section (needs roll_inertia_per_length;
#                                  # without it the frame is rigid in torsion)
# Keys of [model]: lateral_modes and torsion_modes, "auto" (default: the cut-off rule) or N,
# with the stiffness above (checks S311-S315)
# Keys of a [[frame.masses]] entry (inertia stays the pitch inertia):
# y = 0.0                          # m, lateral position of its centre (default 0)
# z = 0.9                          # m, height of its centre (default: the frame's z)
# inertia_roll = 800.0             # kg*m^2, about its own x axis (default 0)
# inertia_yaw = 1500.0             # kg*m^2, about its own z axis (default 0)
# Keys of [rotor]: y and z, the shaft axis (m; defaults 0 and the frame's z), and
# rotation = "counterclockwise"    # (default) or "clockwise", seen from +x looking toward -x
# Keys of an [[excitations]] entry:
# torque = 8e3                     # N*m, a roll moment about the shaft axis (the torque
#                                  # fluctuation reaction), 0-peak; x optional
# moment_axis = "yaw"              # with moment: "pitch" (default) or "yaw" (a free couple about z)
# Load cases in space (with static_stiffness on every mount): without [[load_cases]] the
# class rules' inclinations are checked (auxiliary machinery: 15 deg heel with 5 deg trim,
# static, vs rated_load; 22.5 deg roll with 7.5 deg pitch, peak, vs max_load), and with
# power the rated torque. Keys of [machine]:
# service = "auxiliary"            # or "main"; "emergency": 22.5 deg heel, 10 deg trim
# short_circuit_factor = 7         # the generator's short-circuit / rated torque (a peak case)
# ship_length = 120                # m; above 100 m the static trim is 500/L degrees
# Keys of a [[mounts]] entry:
# max_load = 60e3                  # N, peak compression of ONE mount (check M105)
# clearance = 0.015                # m, free travel to its snubber from upright (check M106)
# tension_allowed = false          # true: bonded and rated to be pulled (no M104)
# Cases of your own replace the defaults; every key of a case acts at once, with gravity:
# [[load_cases]]
# name = "roll in a seaway"
# heel = 0                         # deg, static, port (+y) side down
# trim = 0                         # deg, static, +x end down
# roll = 22.5                      # deg, dynamic amplitude (a peak case)
# roll_period = 10                 # s: adds the roll's angular acceleration
# roll_axis_z = 4.0                # m, height of the ship's roll axis (default: the centre of mass)
# pitch = 7.5                      # deg, dynamic amplitude (a peak case)
# pitch_period = 6                 # s
# pitch_axis_x = 30.0              # m, the ship's pitch axis (default: the centre of mass)
# pitch_axis_z = 4.0               # m
# acceleration_vertical = 0.3      # g, the ship's, up: the set weighs 1.3 x its weight
# acceleration_transverse = 0.0    # g, to port
# acceleration_longitudinal = 0.0  # g, along +x
# torque = "rated"                 # or "short_circuit" (short_circuit_factor x rated)
"""


def _data(name: str) -> dict[str, Any]:
    return {
        "format": 1,
        "machine": {
            "name": name,
            "description": "Template from `dgvib init`: illustrative numbers, replace them with the machine's.",
            "power": 1500.0,
        },
        "frame": {
            "stations": [0.0, 2.0, 4.0, 6.0, 8.0],
            "mass_per_length": [5000.0, 5000.0, 5000.0, 5000.0],
            "bending_stiffness": [2.0e9, 2.0e9, 2.0e9, 2.0e9],
            "loss_factor": 0.02,
            "masses": [{"name": "generator rotor", "x": 6.5, "mass": 6000.0, "inertia": 1500.0}],
        },
        "mounts": [
            {"name": f"M{i}", "x": x, "stiffness": 3.0e6, "count": 2, "loss_factor": 0.1}
            for i, x in enumerate((0.5, 2.8, 5.2, 7.5), start=1)
        ],
        "rotor": {"speed": 720.0, "x": 6.5, "mass": 6000.0, "balance_grade": 6.3},
        "excitations": [
            {"name": "2nd order", "order": 2.0},
            {"name": "firing order (9-cylinder four-stroke)", "order": 4.5},
        ],
        "criteria": {"separation": 0.2, "isolation_ratio": 2.5, "max_level_difference": 0.002},
    }


def _dump(key: str, value: Any) -> str:
    """``key = value`` by tomli-w; a short array of numbers on one line."""
    if isinstance(value, list) and all(isinstance(v, (int, float)) for v in value):
        items = ", ".join(tomli_w.dumps({"v": v}).split("=", 1)[1].strip() for v in value)
        return f"{key} = [{items}]\n"
    return tomli_w.dumps({key: value})


def _comment(text: str) -> str:
    return "".join(f"# {line}".rstrip() + "\n" for line in text.splitlines())


def _keys(table: dict[str, Any], comments: dict[str, str], shown: dict[str, str] | None = None) -> str:
    """``key = value`` lines (tomli-w), each under its comment.

    Keys of ``comments`` missing from ``table`` (the other unbalance form...) are
    written commented out, as ``shown`` gives them, or left out.
    """
    shown = shown or {}
    out = []
    for key, text in comments.items():
        if not key:
            continue
        if key in table:
            out.append(_comment(text) + _dump(key, table[key]))
        elif key in shown:
            out.append(_comment(text) + f"# {shown[key]}\n")
    return "".join(out)


def template(name: str = "My generating set", schema: str | None = None) -> str:
    """A commented, valid machine description (format 1) to start from.

    Parameters
    ----------
    name : str
        ``[machine] name`` of the new file.
    schema : str, optional
        Where editors find the JSON Schema (``dgvib schema``), e.g.
        ``./dgvib.schema.json``: written as a first ``#:schema`` line, which
        Taplo / Even Better TOML reads for completion and inline errors.

    Raises
    ------
    ValueError
        For a name the format refuses (empty or over 200 characters), or a
        schema location with a line break.
    """
    if not name.strip() or len(name) > 200:
        raise ValueError("the machine name must be 1 to 200 characters")
    if schema is not None and (not schema.strip() or any(c in schema for c in "\r\n")):
        raise ValueError("the schema location must be one non-empty line")
    data = _data(name)
    c = _COMMENTS
    parts = []
    if schema is not None:
        parts.append(f"#:schema {schema.strip()}\n")
    parts.append(_HEADER)
    parts.append("\n" + _keys(data, c[""]))
    parts.append("\n" + _comment(c["machine"][""]) + "[machine]\n" + _keys(data["machine"], c["machine"]))
    frame = {k: v for k, v in data["frame"].items() if k != "masses"}
    parts.append("\n" + _comment(c["frame"][""]) + "[frame]\n" + _keys(frame, c["frame"]))
    for i, mass in enumerate(data["frame"]["masses"]):
        head = _comment(c["frame.masses"][""]) if i == 0 else ""
        parts.append("\n" + head + "[[frame.masses]]\n" + _keys(mass, c["frame.masses"]))
    for i, mount in enumerate(data["mounts"]):
        head = _comment(c["mounts"][""]) if i == 0 else ""
        keys = _keys(mount, c["mounts"]) if i == 0 else tomli_w.dumps(mount)
        parts.append("\n" + head + "[[mounts]]\n" + keys)
    parts.append(
        "\n"
        + _comment(c["rotor"][""])
        + "[rotor]\n"
        + _keys(
            data["rotor"], c["rotor"], shown={"unbalance": "unbalance = 0.2        # instead of mass and balance_grade"}
        )
    )
    for i, excitation in enumerate(data["excitations"]):
        head = _comment(c["excitations"][""]) if i == 0 else ""
        keys = (
            _keys(excitation, c["excitations"], shown={"frequency": "frequency = 120       # instead of order"})
            if i == 0
            else tomli_w.dumps(excitation)
        )
        parts.append("\n" + head + "[[excitations]]\n" + keys)
    parts.append("\n" + _comment(c["criteria"][""]) + "[criteria]\n" + _keys(data["criteria"], c["criteria"]))
    parts.append("\n" + _FOOTER)
    return "".join(parts)
