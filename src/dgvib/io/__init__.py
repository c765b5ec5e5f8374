"""Files in, validated records out: machine descriptions, catalogues, surveys, settings, discovery, writes.

:func:`load` validates one file as it is; :func:`dgvib.load` (:mod:`dgvib.workflow`)
also applies the project settings that `dgvib check` applies.
"""

from dgvib.io.loader import load, loads
from dgvib.io.machine import Machine

__all__ = ["Machine", "load", "loads"]
