"""Numbers in words that every report writes the same way."""

from __future__ import annotations

from typing import Any


def apart(value: float, limit: float, scale: float, digits: int = 3) -> tuple[str, str]:
    """``value`` and ``limit`` times ``scale``, to ``digits`` significant digits or as many more (up to 9) as
    it takes for a value other than its limit to read otherwise: "55.05 kN (rated 55 kN)", not "55 (55)"."""
    a, b = value * scale, limit * scale
    for n in range(digits, 10):
        shown = f"{a:.{n}g}", f"{b:.{n}g}"
        if a == b or shown[0] != shown[1]:
            return shown
    return shown


def given(value: Any, scale: float, fmt: str = "{:.4g}") -> str:
    """A mount property as the file gives it (JSON ``inputs``), scaled: a number, ``–`` when absent, a list as its
    numbers, or a table over frequency as its range, ``2.3–2.9 @ 1–30 Hz``."""
    if value is None:
        return "–"
    if isinstance(value, (list, tuple)):  # stiffness factors
        return ", ".join(fmt.format(float(v) * scale) for v in value)
    if isinstance(value, dict):
        values, hz = value["value"], value["frequency"]
        return f"{fmt.format(min(values) * scale)}–{fmt.format(max(values) * scale)} @ {hz[0]:g}–{hz[-1]:g} Hz"
    return fmt.format(float(value) * scale)


def tables_note(model_at_hz: float, convergence: float, stiffness: bool = True) -> str:
    """How a check took the mounts' tables over frequency (:class:`dgvib.analysis.result.FrequencyTables`)."""
    if not stiffness:
        return (
            "the mounts' loss factor is a table over frequency: each load's response takes it at the load's "
            f"frequency; the mount table shows it at {model_at_hz:.2f} Hz (the rotor's)"
        )
    return (
        "the mounts' stiffness is a table over frequency: each natural frequency is solved with the stiffness at "
        f"itself (self-consistent to {convergence:.0e}), each load's response with the stiffness at the load's "
        f"frequency; the mode shapes, the static cases and the mount stiffnesses shown are at {model_at_hz:.2f} Hz "
        "(the rotor's)"
    )


def sentence(words: str) -> str:
    """``words`` as a sentence: its first letter capital (the rest as written: units keep their case), a full stop."""
    return words[:1].upper() + words[1:] + ("" if words.endswith(".") else ".")
