"""Renderers of ``dgvib sweep``: a table for people, JSON and CSV for programs.

JSON and CSV carry SI units (m, m/s, N), the table engineering units (µm, mm/s,
N); every value is an overall r.m.s. over the harmonic loads.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from typing import IO, TYPE_CHECKING, Any

from dgvib import __version__
from dgvib.inert import dumps, shown, spreadsheet, unforged
from dgvib.report.console import add_row, literal

if TYPE_CHECKING:
    from dgvib.analysis.runup import Sweep


def _number(v: float) -> float | None:
    """JSON has no NaN: a missing transmissibility (no exciting force) is null."""
    return float(v) if math.isfinite(v) else None


def to_dict(s: Sweep) -> dict[str, Any]:
    """The JSON record: ``points`` [{rpm, …}] over speed and ``peaks`` [{rpm, mode, amplitude, …}]."""
    names = [n for n, _ in s.locations]
    return {
        "file": s.file,
        "machine": s.machine,
        "rated_rpm": s.rated_rpm,
        "separation": s.separation,
        "units": {
            "rpm": "r/min",
            "displacement_rms": "m",
            "largest_displacement_rms": "m",
            "largest_x": "m",
            "velocity_rms": "m/s",
            "mount_forces_rms": "N (one mount)",
            "net_hull_force_rms": "N (|ΣF| over every mount)",
            "mount_force_sum_rms": "N (Σ|F| over every mount)",
            "exciting_force_rms": "N",
            "transmissibility": "-",
            "amplitude": "m r.m.s.",
        },
        "locations": [{"name": n, "x": x} for n, x in s.locations],
        "harmonics": [{"name": n, "kind": k, "order": o, "frequency_hz": f} for n, k, o, f in s.harmonics],
        "natural_frequencies_hz": [{"mode": m, "frequency_hz": f} for m, f in zip(s.mode_names, s.natural_frequencies)],
        "bending_modes": s.bending_modes,
        "mode_cutoff_hz": s.mode_cutoff_hz,
        "frequency_tables": s.frequency_tables,
        "warnings": [{"code": w.code, "message": w.message, "key": w.key, "line": w.line} for w in s.warnings],
        "points": [
            {
                "rpm": float(s.rpm[i]),
                "largest_displacement_rms": float(s.largest[i]),
                "largest_x": float(s.largest_x[i]),
                "displacement_rms": dict(zip(names, map(float, s.displacement[i]))),
                "velocity_rms": dict(zip(names, map(float, s.velocity[i]))),
                "mount_forces_rms": dict(zip(s.mounts, map(float, s.mount_forces[i]))),
                "net_hull_force_rms": float(s.net_hull_force[i]),
                "mount_force_sum_rms": float(s.mount_force_sum[i]),
                "exciting_force_rms": float(s.exciting_force[i]),
                "transmissibility": _number(float(s.transmissibility[i])),
            }
            for i in range(s.rpm.size)
        ],
        "spatial": _spatial(s),
        "peaks": [
            {
                "rpm": p.rpm,
                "mode": p.mode,
                "amplitude": p.amplitude,
                "location": p.location,
                "harmonic": p.harmonic,
                "frequency_hz": p.frequency_hz,
                "natural_frequency_hz": p.natural_frequency_hz,
            }
            for p in s.peaks
        ],
        "provenance": {"dgvib": __version__},
    }


def _spatial(s: Sweep) -> dict[str, Any] | None:
    """The response in space over the same speeds (null in the vertical plane)."""
    sp = s.spatial
    if sp is None:
        return None
    return {
        "units": {
            "largest_vertical_rms": "m (at a mount)",
            "largest_lateral_rms": "m (at a mount)",
            "largest_mount_force_rms": "N (the longest force vector of one mount)",
            "net_force_rms": "N (x, y, z into the seating)",
            "net_moment_rms": "N·m (about the centre of mass)",
        },
        "natural_frequencies_hz": [
            {"mode": m, "frequency_hz": float(f)} for m, f in zip(sp.mode_names, sp.natural_frequencies)
        ],
        "points": [
            {
                "rpm": float(sp.rpm[i]),
                "largest_vertical_rms": float(sp.largest_vertical[i]),
                "largest_lateral_rms": float(sp.largest_lateral[i]),
                "largest_mount_force_rms": float(sp.largest_mount_force[i]),
                "net_force_rms": [float(v) for v in sp.net_force[i]],
                "net_moment_rms": [float(v) for v in sp.net_moment[i]],
            }
            for i in range(sp.rpm.size)
        ],
    }


def render_json(s: Sweep) -> str:
    """The JSON record as text, ending in a newline."""
    return dumps(to_dict(s), indent=2, ensure_ascii=False) + "\n"


def render_csv(s: Sweep) -> str:
    """One row per speed: rpm, displacement and velocity r.m.s. per location, force per mount, hull forces, transmissibility."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    names = [n for n, _ in s.locations]
    # Names come from the file: inert, and never the start of a spreadsheet formula.
    w.writerow(
        [
            "rpm",
            "largest_displacement_rms_m",
            "largest_x_m",
            *(spreadsheet(f"displacement_rms_m[{shown(n)}]") for n in names),
            *(spreadsheet(f"velocity_rms_m_s[{shown(n)}]") for n in names),
            *(spreadsheet(f"mount_force_rms_N[{shown(m)}]") for m in s.mounts),
            "net_hull_force_rms_N",
            "mount_force_sum_rms_N",
            "exciting_force_rms_N",
            "transmissibility",
            *(_SPATIAL_COLUMNS if s.spatial is not None else ()),
        ]
    )
    for i in range(s.rpm.size):
        t = float(s.transmissibility[i])
        w.writerow(
            [
                f"{s.rpm[i]:.6g}",
                f"{s.largest[i]:.6g}",
                f"{s.largest_x[i]:.6g}",
                *(f"{v:.6g}" for v in s.displacement[i]),
                *(f"{v:.6g}" for v in s.velocity[i]),
                *(f"{v:.6g}" for v in s.mount_forces[i]),
                f"{s.net_hull_force[i]:.6g}",
                f"{s.mount_force_sum[i]:.6g}",
                f"{s.exciting_force[i]:.6g}",
                f"{t:.6g}" if math.isfinite(t) else "",
                *(_spatial_row(s, i) if s.spatial is not None else ()),
            ]
        )
    return unforged(buf.getvalue())


#: The CSV's columns of the response in space (a spatial file).
_SPATIAL_COLUMNS = (
    "space_largest_vertical_rms_m",
    "space_largest_lateral_rms_m",
    "space_largest_mount_force_rms_N",
    "space_net_force_x_rms_N",
    "space_net_force_y_rms_N",
    "space_net_force_z_rms_N",
)


def _spatial_row(s: Sweep, i: int) -> tuple[str, ...]:
    sp = s.spatial
    assert sp is not None
    values = (sp.largest_vertical[i], sp.largest_lateral[i], sp.largest_mount_force[i], *sp.net_force[i])
    return tuple(f"{v:.6g}" for v in values)


def render_text(s: Sweep, file: IO[str], *, color: bool, width: int | None = None) -> None:
    """The table over speed, the natural frequencies and the peaks found."""
    console = _console(file, color=color, width=width)
    _heading(console, s)
    _speed_table(console, s)
    _spatial_table(console, s)
    _peaks(console, s)


def _console(file: IO[str], *, color: bool, width: int | None) -> Any:
    """A rich console: styled on a terminal, plain and 120 wide (unless ``width``) elsewhere."""
    from dgvib.report.console import console

    return console(file, color=color, width=width)


def _table(title: str, columns: Sequence[tuple[str, str]]) -> Any:
    """A report table whose location, load and mode columns may wrap; numbers are never cut."""
    from dgvib.report.console import table

    return table(title, columns, text=("at", "load", "mode", ""))


def _heading(console: Any, s: Sweep) -> None:
    """Machine and file; the speed range, operating band and loads; the natural frequencies."""
    band = s.operating_band
    console.print(f"[bold]{literal(s.machine)}[/]  ({literal(s.file or '<machine>')})")
    console.print(
        f"  damped response {s.rpm[0]:.0f}-{s.rpm[-1]:.0f} rpm, rated {s.rated_rpm:.0f} rpm "
        f"(operating band {band[0]:.0f}-{band[1]:.0f} rpm); loads: " + ", ".join(literal(h[0]) for h in s.harmonics)
    )
    console.print(
        "  natural frequencies: "
        + ", ".join(
            f"{literal(m)} {f:.2f} Hz ({60 * f:.0f} rpm at 1×)" for m, f in zip(s.mode_names, s.natural_frequencies)
        )
    )
    console.print(f"  reduced model: {literal(s.modes_kept)}")
    if s.frequency_tables:
        console.print(
            "  the mounts' tables over frequency: each load at each speed with them at its frequency, each natural "
            "frequency with them at itself"
        )
    for w in s.warnings:
        where = f"line {w.line}, " if w.line else ""
        console.print(f"  [bold yellow]{w.code} warning[/] ({where}{literal(w.key)}): {literal(w.message)}")


def _speed_table(console: Any, s: Sweep) -> None:
    """One row per speed, overall r.m.s. over the loads; speeds in the operating band starred."""
    columns = ("rpm", "largest µm", "at x m", "velocity mm/s", "net hull |ΣF| N", "Σ|F| N", "transmissibility")
    table = _table("Overall r.m.s. over the loads", [(name, "right") for name in columns])
    for i in range(s.rpm.size):
        t = float(s.transmissibility[i])
        in_band = s.in_band(float(s.rpm[i]))
        add_row(
            table,
            f"{s.rpm[i]:.0f}" + (" *" if in_band else ""),
            f"{s.largest[i] * 1e6:.3g}",
            f"{s.largest_x[i]:.2f}",
            f"{s.velocity[i].max() * 1e3:.3g}",
            f"{s.net_hull_force[i]:.4g}",
            f"{s.mount_force_sum[i]:.4g}",
            f"{t:.3g}" if math.isfinite(t) else "–",
        )
    console.print(table)
    console.print("  * inside the operating band rated × (1 ± separation)")


def _spatial_table(console: Any, s: Sweep) -> None:
    """The response in space over speed (a spatial file): the largest motion at a mount, the largest mount force
    and the net force into the seating, overall r.m.s. over the loads."""
    sp = s.spatial
    if sp is None:
        return
    columns = ("rpm", "mount z µm", "mount y µm", "mount |F| N", "ΣF_x N", "ΣF_y N", "ΣF_z N")
    table = _table(
        "In space (every mode of the spatial model), overall r.m.s. over the loads", [(c, "right") for c in columns]
    )
    for i in range(sp.rpm.size):
        add_row(
            table,
            f"{sp.rpm[i]:.0f}" + (" *" if s.in_band(float(sp.rpm[i])) else ""),
            f"{sp.largest_vertical[i] * 1e6:.3g}",
            f"{sp.largest_lateral[i] * 1e6:.3g}",
            f"{sp.largest_mount_force[i]:.4g}",
            *(f"{v:.4g}" for v in sp.net_force[i]),
        )
    console.print(table)


def _peaks(console: Any, s: Sweep) -> None:
    """Each resonance peak crossed, flagged when it lies in the operating band."""
    if not s.peaks:
        console.print("Peaks: none in this range (no resonance crossed)")
        return
    columns = ("rpm", "amplitude µm r.m.s.", "at", "load", "Hz", "mode", "mode Hz", "")
    numeric = ("rpm", "amplitude µm r.m.s.", "Hz", "mode Hz")
    table = _table("Peaks", [(name, "right" if name in numeric else "left") for name in columns])
    for p in s.peaks:
        warn = "[bold red]in operating band[/]" if s.in_band(p.rpm) else ""
        add_row(
            table,
            f"{p.rpm:.0f}",
            f"{p.amplitude * 1e6:.3g}",
            literal(p.location),
            literal(p.harmonic),
            f"{p.frequency_hz:.2f}",
            literal(p.mode),
            f"{p.natural_frequency_hz:.2f}",
            warn,
        )
    console.print(table)
