"""Natural frequencies of mounts whose stiffness depends on frequency: each one with the stiffness at itself.

A mount maker measures the dynamic stiffness over frequency (ISO 10846); a ``[[mounts]]`` property given as
a table (:class:`dgvib.io.machine.FrequencyTable`) is that measurement. A natural frequency f_j of the set is
then the solution of f = F_j(f), where F_j(f) is the j-th natural frequency of the set with every table taken
at f: the state the mode vibrates in, where the rubber's stiffness is the one at the mode's own frequency.

Existence and uniqueness. F_j is bounded (a table holds its end values beyond its range, and by Weyl's
monotonicity every ordered eigenvalue lies between its values with all mounts at their softest and at their
stiffest), so f = F_j(f) has a solution. λ_j = (2πF_j)² is homogeneous of degree one in the frame's stiffness
and every mount's, each part positive semi-definite, so Σ_i k_i·∂λ_j/∂k_i ≤ λ_j and
d ln F_j / d ln f ≤ ½·max_i d ln k_i / d ln f. A stiffness table rises more slowly than f² (the machine
file refuses steeper ones, :data:`dgvib.io.machine.MAX_LOG_SLOPE`), so that slope is below 1: the map
ln f → ln F_j(f) is a contraction, its fixed point unique, and the iteration below converges from any start.

The iteration works on x = ln f: fixed-point steps x ← ln F_j(e^x) until two iterates exist, then secant
steps on g(x) = ln F_j(e^x) − x (each one a fixed-point step where the secant is not defined), until
|g| ≤ :data:`TOLERANCE`. Its answer is F_j at the last iterate: the frequency the model gives with the
stiffness at that frequency, self-consistent to that tolerance.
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
    x = math.log(start)
    previous: tuple[float, float] | None = None
    value = start
    for _ in range(MAX_STEPS):
        found = frequency_at(math.exp(x))
        if found is None or not (found > 0 and math.isfinite(found)):
            return value
        value = found
        g = math.log(found) - x
        if abs(g) <= TOLERANCE:
            return value
        step = g  # the fixed-point step
        if previous is not None and g != previous[1]:
            secant = -g * (x - previous[0]) / (g - previous[1])
            # A secant step longer than ten fixed-point steps is round-off in g, not information.
            if math.isfinite(secant) and abs(secant) <= 10.0 * abs(g):
                step = secant
        previous = (x, g)
        x += step
    raise NotConverged(f"not self-consistent after {MAX_STEPS} evaluations (last mismatch {g:.2g})")
