"""``dgvib catalogue import``: a maker's CSV table as a mount catalogue (TOML) for ``dgvib select``.

The parsing is :mod:`dgvib.io.catalogue_csv` (pure: bytes in, a validated catalogue and
its TOML text out); this module reads the file, reports every conversion on stderr and
writes the TOML to stdout or, atomically, to ``--output``. pydantic and pint are imported
inside the command, so ``--help`` stays instant.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer

from dgvib.cli.common import app, emit, fail, say, to_stdout

if TYPE_CHECKING:
    from dgvib.io.catalogue_csv import Imported

catalogue_app = typer.Typer(
    name="catalogue",
    help=(
        "Mount catalogues: import a maker's CSV table as a catalogue for `dgvib select`.\n\n"
        "Example: dgvib catalogue import maker.csv --output maker.toml"
    ),
    no_args_is_help=True,
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)
app.add_typer(catalogue_app, name="catalogue")

IMPORT_EPILOG = (
    "Exit status: 0 imported (the catalogue is valid), 2 bad input (file, line and column named) or bad usage.\n\n"
    "A table such as\n\n"
    "  Type;Kz [kN/mm];tan δ;Rated load [kN];Max. deflection [mm];Price [EUR]\n\n"
    "  C42;2,6;0,10;42;22;420\n\n"
    "becomes [[mount]] name = 'C42', stiffness = 2600000.0 (N/m), loss_factor = 0.1, rated_load = 42000.0 (N), "
    "max_deflection = 0.022 (m), cost = 420.0.\n\n"
    "Header names (any case, spaces and punctuation ignored): name (type, model, designation); stiffness (Kz, "
    "vertical / dynamic stiffness); static stiffness (Kstat); lateral (Ky); longitudinal (Kx); dynamic ratio "
    "(Kdyn/Kstat); loss factor (tan delta, damping, eta); damping ratio (zeta: converted, loss factor = 2 x "
    "damping ratio); rated load (max static load); max deflection; price (cost); description (remarks). Units "
    "as 'Stiffness [kN/mm]', 'stiffness (N/mm)', 'Rated load kN' or 'Max deflection/mm'.\n\n"
    "Examples:\n\n"
    "  dgvib catalogue import configs/catalogues/illustrative-conical.csv\n\n"
    "  dgvib catalogue import maker.csv -o maker.toml --name 'Maker conical 2024' --source 'Maker price list 3/2024'\n\n"
    "  dgvib select ship.toml --catalogue maker.toml"
)


@catalogue_app.command("import", epilog=IMPORT_EPILOG)
def import_command(
    table: Annotated[
        Path,
        typer.Argument(
            metavar="FILE.csv", help="The maker's table (CSV: ';', ',' or tab; '-' reads stdin).", show_default=False
        ),
    ],
    output: Annotated[
        Optional[Path],
        typer.Option("--output", "-o", metavar="OUT.toml", help="Write the catalogue here (atomic) [default: stdout]."),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Allow --output to replace an existing file.")] = False,
    name: Annotated[
        Optional[str], typer.Option(metavar="TEXT", help="[catalogue] name [default: 'Imported from FILE.csv'].")
    ] = None,
    source: Annotated[
        Optional[str],
        typer.Option(
            metavar="TEXT", help="[catalogue] source: maker, document, date [default: the file and its SHA-256]."
        ),
    ] = None,
    description: Annotated[Optional[str], typer.Option(metavar="TEXT", help="[catalogue] description.")] = None,
    strict: Annotated[
        bool, typer.Option("--strict", help="An unknown column is an error (exit 2), not a note.")
    ] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No conversion report on stderr; errors only.")] = False,
) -> None:
    """Turn a maker's CSV table of mount types into a catalogue (TOML), reporting every conversion.

    One row per mount type, one header row naming the columns with their units. Each
    column is matched to a catalogue key, its unit checked against the key's dimension
    and converted to SI (N/m, N, m); decimal commas are read where the delimiter is ';'
    or tab, or the number is quoted. The conversions are reported on stderr and written
    as a comment header into the catalogue, with the table's name and SHA-256. The
    catalogue is validated before it is written, and keeps the rows' order. Unknown
    columns are ignored and reported (--strict: an error). Lines starting with '#' are
    comments.
    """
    from dgvib.errors import InputError
    from dgvib.io.atomic import refuse_to_clobber
    from dgvib.io.catalogue_csv import loads_catalogue_csv, read_table

    file = "<stdin>" if os.fspath(table) == "-" else os.fspath(table)
    try:
        if output is not None and not to_stdout(output):
            refuse_to_clobber(output, force=force, option="--output")
        data = _stdin() if file == "<stdin>" else read_table(file)
        imported = loads_catalogue_csv(data, file, name=name, description=description, source=source, strict=strict)
    except InputError as exc:
        fail(exc)
    if not quiet:
        _report(imported)
    emit(imported.toml, output, force)
    if not quiet and not to_stdout(output):
        say(
            f"wrote {output}: {len(imported.lines)} mount types; use it with: dgvib select MACHINE --catalogue {output}"
        )


def _stdin() -> bytes:
    from dgvib.errors import InputError
    from dgvib.io.catalogue_csv import MAX_BYTES

    data = sys.stdin.buffer.read(MAX_BYTES + 1)
    if len(data) > MAX_BYTES:
        raise InputError(
            f"more than {MAX_BYTES // 2**20} MiB on stdin; CSV tables are limited to that", file="<stdin>", code="E001"
        )
    return data


def _report(imported: Imported) -> None:
    """The conversion of every column and what the designer should know, on stderr (each line inert)."""
    from dgvib.io.catalogue_csv import conversion_table

    delimiter = {";": "';'", ",": "','", "\t": "tab"}[imported.delimiter]
    lines = imported.lines
    say(
        f"dgvib: {imported.file}: {len(lines)} mount types from lines {lines[0]}-{lines[-1]} (delimiter {delimiter}, "
        f"SHA-256 {imported.sha256[:16]}…); conversions:"
    )
    for line in conversion_table(imported.columns):
        say(f"  {line}")
    for note in imported.notes:
        say(f"dgvib: note: {note}")
