"""Numbers in words that every report writes the same way."""

from __future__ import annotations


def apart(value: float, limit: float, scale: float, digits: int = 3) -> tuple[str, str]:
    """``value`` and ``limit`` times ``scale``, to ``digits`` significant digits or as many more (up to 9) as
    it takes for a value other than its limit to read otherwise: "55.05 kN (rated 55 kN)", not "55 (55)"."""
    a, b = value * scale, limit * scale
    for n in range(digits, 10):
        shown = f"{a:.{n}g}", f"{b:.{n}g}"
        if a == b or shown[0] != shown[1]:
            return shown
    return shown
