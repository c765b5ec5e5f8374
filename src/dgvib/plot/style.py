"""Colours, number formats and label text shared by the design-review pictures (no matplotlib needed)."""

from __future__ import annotations

from dgvib.inert import shown

#: Operating band and rotor excitation.
BAND = "#d62728"
#: Opacity of the shaded operating band. [-]
BAND_ALPHA = 0.12
#: Notes and secondary lines.
GREY = "0.45"
#: Fixed-frequency excitations and loads other than the rotor.
FIXED = "#8e44ad"


def literal(text: object) -> str:
    """Text from a file (a name, a file name) for a matplotlib label or title: shown inert
    (:func:`dgvib.inert.shown`: one line, no control character) and every ``$`` escaped, so that
    ``$\\frac{`` in a name is printed as it is, not parsed as mathtext (which would fail the picture)."""
    return shown(str(text)).replace("$", "\\$")


def mode_label(j: int, name: str, f: float) -> str:
    """Legend text of coupled mode ``j`` (from 0) named ``name`` at ``f`` [Hz]."""
    return f"coupled {j + 1} ({literal(name)}), {f:.2f} Hz"


def mode_colour(j: int) -> str:
    """The colour of coupled mode ``j``: the same in every picture."""
    return f"C{j % 10}"


def um(value: float) -> str:
    """An amplitude given in µm, with sensible digits."""
    return f"{value:.0f} µm" if value >= 100 else f"{value:.3g} µm"


def kn_per_mm(stiffness: float) -> str:
    """A stiffness given in N/m, as kN/mm."""
    return f"{stiffness / 1e6:.3g} kN/mm"
