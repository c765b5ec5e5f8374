"""Renderers of `dgvib select`: text, JSON and CSV.

Frequencies in Hz, forces 0-peak in N, static loads in N, deflections in m
(text: kN and mm).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import IO, TYPE_CHECKING, Any

from dgvib import __version__
from dgvib.inert import dumps, shown, spreadsheet, unforged

if TYPE_CHECKING:
    from dgvib.analysis.selection import Design


@dataclass(frozen=True)
class Report:
    """What `dgvib select` found, ready to render."""

    machine: str
    catalogues: tuple[str, ...]
    groups: tuple[tuple[str, int, int], ...]  # (name, types, position options)
    objective: str
    evaluated: int
    space: int
    feasible: int
    designs: tuple[Design, ...]  # best first; the closest candidates when none is feasible
    pareto: tuple[Design, ...]
    interrupted: bool
    search_seconds: float
    #: The search judged the frequency margins over the mounts' stiffness tolerance (all soft … all stiff).
    over_tolerance: bool = False

    @property
    def confirmed(self) -> int:
        """Reported designs that pass every check of `dgvib check` (the search's model has one bending mode)."""
        return sum(d.feasible for d in self.designs)


def design_record(d: Design, rank: int) -> dict[str, Any]:
    """One design in the JSON report: the numbers of `dgvib check` on the filled-in file."""
    r = d.result.to_dict()
    static = r["static"]
    return {
        "rank": rank,
        "assignment": d.assignment,
        "positions": d.positions,
        "status": "pass" if d.feasible else "fail",
        "mount_force_sum": d.mount_force_sum,
        "net_hull_force": d.net_hull_force,
        "margin": d.margin,
        "static_margin": d.static_margin if math.isfinite(d.static_margin) else None,
        "cost": d.cost,
        "frequencies_hz": r["frequencies_hz"],
        "static": {
            "loads": static["loads"],
            "deflections": static["deflections"],
            "level_difference": static["level_difference"],
        }
        if static
        else None,
        "checks": r["checks"],
        "failed": sorted({c["code"] for c in r["checks"] if c["status"] == "fail"}),
    }


def document(rep: Report) -> dict[str, Any]:
    """The JSON document: ``{"evaluated", "feasible", "designs", ...}``, best first."""
    return {
        "dgvib": __version__,
        "machine": rep.machine,
        "catalogues": list(rep.catalogues),
        "objective": rep.objective,
        "space": rep.space,
        "evaluated": rep.evaluated,
        "feasible": rep.feasible,
        "confirmed": rep.confirmed,
        "interrupted": rep.interrupted,
        "margins_over_tolerance": rep.over_tolerance,
        "groups": [{"name": n, "types": t, "position_options": x} for n, t, x in rep.groups],
        "designs": [design_record(d, i + 1) for i, d in enumerate(rep.designs)],
        "pareto": [
            {
                "assignment": d.assignment,
                "positions": d.positions,
                "margin": d.margin,
                "mount_force_sum": d.mount_force_sum,
                "net_hull_force": d.net_hull_force,
            }
            for d in rep.pareto
        ],
    }


def render_json(rep: Report) -> str:
    """The JSON document as text, ending in a newline."""
    return dumps(document(rep), indent=2, ensure_ascii=False, allow_nan=False) + "\n"


CSV_COLUMNS = (
    "rank",
    "status",
    "assignment",
    "positions",
    "mount_force_sum_n",
    "net_hull_force_n",
    "margin",
    "static_margin",
    "cost",
    "mounted_bending_hz",
    "rigid_1_hz",
    "rigid_2_hz",
    "coupled_1_hz",
    "coupled_2_hz",
    "coupled_3_hz",
    "max_static_load_n",
    "max_static_deflection_m",
    "level_difference_m",
    "failed",
    # spatial analysis only (empty in the vertical plane): the six rigid-body modes, ascending
    *(f"rigid_body_{k}_hz" for k in range(1, 7)),
)


def render_csv(rep: Report) -> str:
    """One row per design, best first."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for i, d in enumerate(rep.designs):
        rec = design_record(d, i + 1)
        f = rec["frequencies_hz"]
        st = rec["static"] or {"loads": [math.nan], "deflections": [math.nan], "level_difference": math.nan}
        w.writerow(
            [
                i + 1,
                rec["status"],
                # Group and mount-type names come from the files: inert, never a formula.
                spreadsheet(";".join(f"{k}={v}" for k, v in d.assignment.items())),
                spreadsheet(";".join(f"{k}={'/'.join(f'{x:g}' for x in v)}" for k, v in d.positions.items())),
                f"{d.mount_force_sum:.6g}",
                f"{d.net_hull_force:.6g}",
                f"{d.margin:.6g}",
                f"{d.static_margin:.6g}",
                "" if d.cost is None else f"{d.cost:g}",
                f"{f['mounted_bending']:.6g}",
                f"{f['rigid'][0]:.6g}",
                f"{f['rigid'][1]:.6g}",
                *(f"{v:.6g}" for v in f["coupled"]),
                f"{max(st['loads']):.6g}",
                f"{max(st['deflections']):.6g}",
                f"{st['level_difference']:.6g}",
                " ".join(rec["failed"]),
                *([f"{v:.6g}" for v in f["rigid_body"]] if f["rigid_body"] else [""] * 6),
            ]
        )
    return unforged(out.getvalue())


def render_text(rep: Report, file: IO[str], *, color: bool) -> None:
    """The human report: counts, the best designs, the Pareto front, or the closest misses."""
    from dgvib.report.console import console as make_console

    # Wider than the other reports when piped: the design table has many columns.
    console = make_console(file, color=color, plain_width=140)
    _heading(console, rep)
    _designs(console, rep)
    _pareto_front(console, rep)
    if rep.over_tolerance:
        console.print(
            "  ranked over the stiffness tolerance: each frequency anywhere between all soft and all stiff (the wider of "
            "each entry's and each type's tolerance and their factors), as `dgvib check` judges the written design"
        )
    console.print(
        "  margin: smallest frequency margin over all checks, as a fraction of the required one (0 = at the limit); "
        "static load and deflection: the largest of one mount in the static load cases (the peak cases' loads are "
        "judged by M105, in the fails column)"
    )


#: Columns of the design table; the text columns are left-aligned, the numbers right-aligned.
_DESIGN_COLUMNS = (
    "#",
    "mount types",
    "p Hz",
    "p_T1 Hz",
    "p_T2 Hz",
    "margin",
    "static load kN",
    "static defl mm",
    "level mm",
    "Σ|F| N",
    "net |ΣF| N",
    "cost",
    "fails",
)


#: The design table of a spatial search: the six rigid-body modes' range in place of p_T1, p_T2.
_SPATIAL_COLUMNS = tuple(c for c in _DESIGN_COLUMNS if c not in ("p_T1 Hz", "p_T2 Hz"))
_SPATIAL_COLUMNS = (*_SPATIAL_COLUMNS[:3], "6 rigid-body Hz", *_SPATIAL_COLUMNS[3:])


def _heading(console: Any, rep: Report) -> None:
    """Machine and catalogues, the mount groups, and how much of the design space was searched."""
    from dgvib.report.console import literal as escape

    console.print(
        f"[bold]{escape(rep.machine)}[/]: mount selection from {', '.join(escape(c) for c in rep.catalogues)}"
    )
    console.print("  groups: " + "; ".join(f"{escape(n)} ({t} types × {x} positions)" for n, t, x in rep.groups))
    rate = rep.evaluated / rep.search_seconds if rep.search_seconds > 0 else float("inf")
    done = "INTERRUPTED: " if rep.interrupted else ""
    console.print(
        f"  {done}{rep.evaluated:,} of {rep.space:,} candidate designs evaluated in {rep.search_seconds:.2f} s "
        f"({rate:,.0f}/s); {rep.feasible:,} feasible; objective: {rep.objective}"
    )
    if rep.feasible and rep.confirmed < len(rep.designs):
        console.print(
            f"  note: {len(rep.designs) - rep.confirmed} of the {len(rep.designs)} designs below fail `dgvib check` "
            "(the search uses one bending mode, the re-analysis the file's [model] bending_modes; see each "
            "design's failing checks; --top N for more)",
            markup=False,
        )


def _designs(console: Any, rep: Report) -> None:
    """The best designs, or the closest candidates and what fails when none is feasible."""
    from dgvib.report.console import add_row
    from dgvib.report.console import table as make_table

    if rep.feasible:
        title = f"Best {len(rep.designs)} designs (numbers of `dgvib check` on each; forces 0-peak)"
    else:
        title = f"No feasible design: the {len(rep.designs)} closest candidates and what fails"
    # The mount types may wrap; every other column is kept whole.
    in_space = any(d.result.rigid_body is not None for d in rep.designs)
    names = _SPATIAL_COLUMNS if in_space else _DESIGN_COLUMNS
    columns = [(col, "left" if col in ("mount types", "fails") else "right") for col in names]
    table = make_table(title, columns, text=("mount types",))
    for i, d in enumerate(rep.designs):
        add_row(table, *_design_row(i + 1, d, in_space))
    console.print(table)


def _design_row(rank: int, d: Design, in_space: bool = False) -> list[str]:
    """The cells of one design in the design table; ``in_space``: the six rigid-body modes' range in place
    of the paper's two."""
    from dgvib.report.console import literal as escape

    f = d.result.frequencies
    st = d.result.static
    fails = " ".join(sorted({c.code for c in d.result.checks if c.status == "fail"}))
    if in_space:
        rigid = [f"{min(f.rigid_body):.2f}–{max(f.rigid_body):.2f}" if f.rigid_body else ""]
    else:
        rigid = [f"{f.rigid[0]:.2f}", f"{f.rigid[1]:.2f}"]
    return [
        str(rank),
        escape(_placement(d, "; ")),
        f"{f.mounted_bending:.2f}",
        *rigid,
        f"{d.margin:+.0%}",
        f"{max(st.loads) / 1e3:.1f}" if st else "",
        f"{max(st.deflections) * 1e3:.1f}" if st else "",
        f"{st.level_difference * 1e3:.2f}" if st else "",
        f"{d.mount_force_sum:.4g}",
        f"{d.net_hull_force:.4g}",
        "" if d.cost is None else f"{d.cost:g}",
        fails or "–",
    ]


def _pareto_front(console: Any, rep: Report) -> None:
    """The designs no other design beats on both frequency margin and sum of mount forces."""
    from dgvib.report.console import literal as escape

    if not rep.pareto:
        return
    console.print("Pareto front, frequency margin vs sum of mount forces Σ|F| (no design beats these on both):")
    for d in rep.pareto:
        console.print(
            f"  margin {d.margin:+.1%}  Σ|F| {d.mount_force_sum:.4g} N  net |ΣF| {d.net_hull_force:.4g} N  "
            f"{escape(_placement(d, ', '))}"
        )


def _placement(d: Design, separator: str) -> str:
    """Each group's mount type, with its positions where the design chose them: ``group: type @ x1/x2``."""
    return separator.join(
        f"{k}: {v}" + (f" @ {'/'.join(f'{x:g}' for x in d.positions[k])}" if k in d.positions else "")
        for k, v in d.assignment.items()
    )


def best_lines(designs: Sequence[Design]) -> list[str]:
    """Short lines naming designs, for messages (shown inert: the names come from the files)."""
    return [shown(", ".join(f"{k}: {v}" for k, v in d.assignment.items())) for d in designs]
