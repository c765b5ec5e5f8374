"""dgvib: vibration design check for resiliently mounted generating sets.

The frame is an elastic beam on mount springs (first bending mode φ, bounce
y_c, pitch α), after "On the Vibrations of Multi-Cylinder Marine Diesel
Generators". From a notebook::

    import dgvib
    machine = dgvib.load("configs/genset-9l-720.toml")
    result = dgvib.analyse(machine)
    result.frequencies.mounted_bending   # Hz
    result.to_dict()                     # the JSON record of `dgvib check`
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"
__all__ = ["InputError", "Machine", "Result", "__version__", "analyse", "load", "loads"]

if TYPE_CHECKING:
    from dgvib.analysis.check import analyse
    from dgvib.analysis.result import Result
    from dgvib.errors import InputError
    from dgvib.io import Machine, load, loads

_LAZY = {
    "analyse": "dgvib.analysis.check",
    "load": "dgvib.io",
    "loads": "dgvib.io",
    "Machine": "dgvib.io",
    "InputError": "dgvib.errors",
    "Result": "dgvib.analysis.result",
}


def __getattr__(name: str) -> Any:
    # Lazy so that `dgvib --help` does not pay for numpy and pydantic.
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'dgvib' has no attribute {name!r}")
