"""Natural frequencies of mounts whose stiffness depends on frequency: each one with the stiffness at itself.

A mount maker measures the dynamic stiffness over frequency (ISO 10846); a ``[[mounts]]`` property given as
a table (:class:`dgvib.io.machine.FrequencyTable`) is that measurement. A natural frequency f_j of the set is
then the solution of f = F_j(f), where F_j(f) is the j-th natural frequency of the set with every table taken
at f: the state the mode vibrates in, where the rubber's stiffness is the one at the mode's own frequency.

Existence and uniqueness. F_j is bounded (a table holds its end values beyond its range, and by Weyl's
monotonicity every ordered eigenvalue lies between its values with all mounts at their softest and at their
stiffest), so f = F_j(f) has a solution. λ_j = (2πF_j)² is homogeneous of degree one in the frame's stiffness
and every mount's, each part positive semi-definite, so Σ_i k_i·∂λ_j/∂k_i ≤ λ_j and
d ln F_j / d ln f ≤ ½·max_i d ln k_i / d ln f over the tables that rise. A stiffness table rises more slowly
than f² everywhere on its straight segments (the machine file refuses steeper ones,
:data:`dgvib.io.machine.MAX_LOG_SLOPE`), so that slope is below 1, and g(x) = ln F_j(eˣ) − x falls strictly: one root. (A falling table only makes g fall faster.)

The iteration works on x = ln f. Where |d ln F_j / d ln f| < 1 (every rising table, and gently falling ones)
x ↦ ln F_j(eˣ) is a contraction: fixed-point steps, then secant steps on g, converge from any start. A steeply
falling table overshoots instead; g changes sign, and from the first bracket [a, b] with g(a) > 0 > g(b) the
Illinois form of regula falsi (the end kept twice has its g halved) closes it, superlinearly and without fail.
It stops at |g| ≤ :data:`TOLERANCE`; its answer is F_j at the last iterate: the frequency the model gives with
the stiffness at that frequency, self-consistent to that tolerance.
"""

from __future__ import annotations

import math
from collections.abc import Callable

#: Relative mismatch |ln F(f) − ln f| at which a natural frequency counts as self-consistent.
TOLERANCE = 1e-10
#: Most evaluations of one frequency's iteration (contraction rate below ½ for rubber: some 4–8 are needed).
MAX_STEPS = 60


class NotConverged(ArithmeticError):
    """The iteration did not settle within :data:`MAX_STEPS` evaluations."""


def fixed_point(frequency_at: Callable[[float], float | None], start: float) -> float:
    """The solution f of f = F(f) [Hz] from ``start`` [Hz] (the module notes); ``frequency_at(f)`` is F(f), or
    None where the model has no such mode at that stiffness (then the last value found stands).

    Raises
    ------
    NotConverged
        When |ln F(f) − ln f| stays above :data:`TOLERANCE` for :data:`MAX_STEPS` evaluations.
    """
    x, value = math.log(start), start
    previous: tuple[float, float] | None = None
    g = math.inf
    for steps in range(MAX_STEPS):
        found = frequency_at(math.exp(x))
        if found is None or not (found > 0 and math.isfinite(found)):
            return value
        value = found
        g = math.log(found) - x
        if _settled(g, previous, x):
            return value
        if previous is not None and (g > 0) != (previous[1] > 0):  # overshot: the root is bracketed
            return _illinois(frequency_at, previous, (x, g), value, MAX_STEPS - steps - 1)
        step = g  # the fixed-point step
        if previous is not None and g != previous[1]:
            secant = -g * (x - previous[0]) / (g - previous[1])
            # A secant step longer than ten fixed-point steps, or backwards, is round-off in g, not information.
            if math.isfinite(secant) and 0.0 < secant / g <= 10.0:
                step = secant
        previous = (x, g)
        x += step
    raise NotConverged(f"not self-consistent after {MAX_STEPS} evaluations (last mismatch {g:.2g})")


def _settled(g: float, previous: tuple[float, float] | None, x: float) -> bool:
    """|g| small enough that F at the answer, F(eˣ), is self-consistent to :data:`TOLERANCE` too: the answer lies
    g away from x, where ln F changes by s·g (s = 1 + g', estimated from the last two points)."""
    if abs(g) > TOLERANCE:
        return False
    if previous is None or previous[0] == x:
        return True
    s = 1.0 + (g - previous[1]) / (x - previous[0])
    return abs(s * g) <= TOLERANCE or not math.isfinite(s)


def _illinois(
    frequency_at: Callable[[float], float | None],
    one: tuple[float, float],
    other: tuple[float, float],
    value: float,
    steps: int,
) -> float:
    """The root of g(x) = ln F(eˣ) − x between two points (x, g) of opposite sign, by the Illinois form of regula
    falsi: the end kept a second time has its g halved, so that the bracket closes from both sides."""
    (xa, ga), (xb, gb) = one, other
    side = 0
    for _ in range(steps):
        x = xb - gb * (xb - xa) / (gb - ga)
        found = frequency_at(math.exp(x))
        if found is None or not (found > 0 and math.isfinite(found)):
            return value
        value = found
        g = math.log(found) - x
        if _settled(g, (xb, gb), x) or abs(xb - xa) <= 1e-3 * TOLERANCE:
            return value
        if (g > 0) == (gb > 0):  # x replaces b; a is kept
            xb, gb = x, g
            if side == -1:
                ga /= 2.0
            side = -1
        else:  # x replaces a; b is kept
            xa, ga = x, g
            if side == 1:
                gb /= 2.0
            side = 1
    raise NotConverged(f"not self-consistent after {MAX_STEPS} evaluations (last bracket {abs(xb - xa):.2g} in ln f)")
