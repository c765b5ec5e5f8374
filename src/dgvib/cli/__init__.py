"""Command line: ``dgvib check | validate | schema | init | sweep | plot | report | decompose | calibrate | select``.

One module per command family, all registered on the app of
:mod:`dgvib.cli.common`; importing this package registers them, in the order
``dgvib --help`` lists them. The commands read machine files through
:mod:`dgvib.workflow`.
"""

from __future__ import annotations

# Registration order is the order of `dgvib --help`: the check family; sweep,
# plot and report; the measurement commands; select.
from dgvib.cli import check as _check  # noqa: F401  (registers check, validate, schema, init)
from dgvib.cli import pictures as _pictures
from dgvib.cli import sweep as _sweep
from dgvib.cli.common import app, main

app.command("sweep", epilog=_sweep.EPILOG)(_sweep.sweep_command)
app.command("plot", epilog=_pictures.PLOT_EPILOG)(_pictures.plot_command)
app.command("report", epilog=_pictures.REPORT_EPILOG)(_pictures.report_command)

from dgvib.cli import measure as _measure  # noqa: E402, F401  (registers decompose, calibrate)
from dgvib.cli import select as _select  # noqa: E402, F401  (registers select)

__all__ = ["app", "main"]
