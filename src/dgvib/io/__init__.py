"""Config layer: TOML machine descriptions -> validated :class:`Machine` models."""

from dgvib.io.loader import load, loads
from dgvib.io.machine import Machine

__all__ = ["Machine", "load", "loads"]
