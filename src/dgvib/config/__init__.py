"""Config layer: TOML machine descriptions -> validated :class:`Machine` models."""

from dgvib.config.loader import load, loads
from dgvib.config.model import Machine

__all__ = ["Machine", "load", "loads"]
