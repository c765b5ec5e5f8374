"""Command line: ``dgvib check | validate | schema | init | sweep | plot | report | decompose | calibrate | select |
catalogue import``.

One module per command family, all registered on the app of
:mod:`dgvib.cli.common`; importing this package registers them, in the order
``dgvib --help`` lists them. The commands read machine files through
:mod:`dgvib.workflow`.
"""

from __future__ import annotations

from importlib import import_module

from dgvib.cli.common import app, main

# Importing a family's module registers its commands; the order here is the
# order of `dgvib --help`: check, validate, schema, init; sweep, plot, report;
# decompose, calibrate; select; catalogue import.
for _family in ("check", "runup", "measure", "select", "catalogue"):
    import_module(f"dgvib.cli.{_family}")

__all__ = ["app", "main"]
