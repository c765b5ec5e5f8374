"""Static equilibrium of the set on its mounts under gravity.

The set is taken as rigid here (the frame's sag under its own weight is not the
mounts' concern), positions from the centre of mass, deflection positive
downward. Functions broadcast over leading axes (batches of candidate designs).

References
----------
.. [1] docs/model.md §10: [[ΣCs_i, ΣCs_i x_i], [ΣCs_i x_i, ΣCs_i x_i²]]·(y, α)
   = (m·g, 0); deflection y + x_i·α, load Cs_i·(y + x_i·α).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

#: Standard gravity. [m/s²]
GRAVITY = 9.80665


def equilibrium(mass: ArrayLike, total_static: ArrayLike, x: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Static sag y and tilt α of the rigid set.

    Parameters
    ----------
    mass : array_like
        Total mass m. [kg]
    total_static : array_like, shape (..., n)
        Static stiffness at each mount position, count × one mount. [N/m]
    x : array_like, shape (..., n)
        Mount positions from the centre of mass. [m]

    Returns
    -------
    (y, alpha) : ndarray
        Sag of the centre of mass [m] (downward) and tilt [rad].
    """
    cs = np.asarray(total_static, dtype=float)
    xx = np.asarray(x, dtype=float)
    s0 = cs.sum(axis=-1)
    sx = (cs * xx).sum(axis=-1)
    sk = (cs * xx * xx).sum(axis=-1)
    weight = np.asarray(mass, dtype=float) * GRAVITY
    det = s0 * sk - sx * sx
    return weight * sk / det, -weight * sx / det


def deflections(y: ArrayLike, alpha: ArrayLike, x: ArrayLike) -> FloatArray:
    """Static deflection y + x·α at each mount position (downward). [m]"""
    return np.asarray(y, dtype=float)[..., None] + np.asarray(alpha, dtype=float)[..., None] * np.asarray(
        x, dtype=float
    )


def loads(static_stiffness: ArrayLike, deflection: ArrayLike) -> FloatArray:
    """Static load of ONE mount, Cs·d. [N]"""
    return np.asarray(static_stiffness, dtype=float) * np.asarray(deflection, dtype=float)
