"""dgvib: vibration design check for resiliently mounted generating sets.

The frame is an elastic beam on mount springs (first bending mode φ, bounce
y_c, pitch α), after "On the Vibrations of Multi-Cylinder Marine Diesel
Generators". From a notebook::

    import dgvib
    machine = dgvib.load("configs/genset-9l-720.toml")
    result = dgvib.analyse(machine)
    result.frequencies.mounted_bending   # Hz
    result.to_dict()                     # the JSON record of `dgvib check`

:func:`load` reads a file as ``dgvib check`` does, with the project settings
(``dgvib.toml`` or ``[tool.dgvib]``) that apply to it; :func:`loads` reads
TOML text on its own.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

#: The one place the version is written: pyproject.toml reads this line without importing
#: the package ([tool.setuptools.dynamic]); keep it a plain string literal.
__version__ = "0.1.0"
__all__ = ["InputError", "Machine", "Result", "__version__", "analyse", "load", "loads"]

if TYPE_CHECKING:
    import os

    from dgvib.analysis.check import analyse
    from dgvib.analysis.result import Result
    from dgvib.errors import InputError
    from dgvib.io import Machine, loads

_LAZY = {
    "analyse": "dgvib.analysis.check",
    "loads": "dgvib.io",
    "Machine": "dgvib.io",
    "InputError": "dgvib.errors",
    "Result": "dgvib.analysis.result",
}


def load(
    path: str | os.PathLike[str], *, config: str | os.PathLike[str] | None = None, isolated: bool = False
) -> Machine:
    """Read and validate a machine file as ``dgvib check`` reads it.

    The project settings that apply to ``path`` (the closest ``dgvib.toml``, or
    ``pyproject.toml`` with ``[tool.dgvib]``, at or above its folder) fill in
    the ``[criteria]`` the file leaves out, so ``analyse(load(f))`` gives the
    record of ``dgvib check f``. ``config`` names the settings file instead
    (``--config``); ``isolated=True`` ignores settings files (``--isolated``):
    the file alone. The settings' ``select``/``ignore`` choose checks of a
    report, not the machine: apply them with :meth:`Result.selected`.

    Raises
    ------
    InputError
        Naming the file, the key and the line of the first problem, or the broken settings file.
    """
    import os

    from dgvib.workflow import Options, load_machine

    options = Options(config=os.fspath(config) if config is not None else None, isolated=isolated)
    return load_machine(path, options)


def __getattr__(name: str) -> Any:
    # Lazy so that `dgvib --help` does not pay for numpy and pydantic.
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'dgvib' has no attribute {name!r}")
