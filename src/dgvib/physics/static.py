"""Static equilibrium of the set on its mounts under gravity, and the loads of a ship's inclinations and motions.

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


def gravity_in_set(heel: float, trim: float) -> FloatArray:
    """Gravity in the set's axes on a ship heeled by ``heel`` (about x, positive with the +y side down) and
    trimmed by ``trim`` (about y, positive with the +x end down), both [rad]: g·(sin t·cos h, sin h,
    −cos t·cos h), heel taken first. [m/s²]"""
    ch = np.cos(heel)
    return GRAVITY * np.array([np.sin(trim) * ch, np.sin(heel), -np.cos(trim) * ch])


def rigid_load(
    mass: float,
    centre: ArrayLike,
    inertia: ArrayLike,
    gravity: ArrayLike,
    *,
    angular_acceleration: ArrayLike = (0.0, 0.0, 0.0),
    axis_point: ArrayLike | None = None,
    acceleration: ArrayLike = (0.0, 0.0, 0.0),
    moment: ArrayLike = (0.0, 0.0, 0.0),
) -> FloatArray:
    """The load on the rigid set at rest in a moving ship, at its centre of mass in the set's axes (6,):
    force [N] and moment about the centre of mass [N·m], by d'Alembert's principle.

    F = m·g − m·a − m·α × (c − p), M = moment − I_C·α: ``gravity`` (3,) [m/s²] in the set's axes, the
    ship's translational ``acceleration`` at the set (3,) [m/s²] and its ``angular_acceleration`` α (3,)
    [rad/s²] about an axis through ``axis_point`` p (3,) [m] (default: the centre of mass c, no lever);
    ``inertia`` I_C (3, 3) [kg·m²] about c; ``moment`` (3,) [N·m] a couple such as a torque's reaction.
    The ship's angular velocity is zero at the extreme of a roll or pitch, where the load is largest, so
    there is no centripetal term.
    """
    c = np.asarray(centre, dtype=float)
    alpha = np.asarray(angular_acceleration, dtype=float)
    lever = np.zeros(3) if axis_point is None else c - np.asarray(axis_point, dtype=float)
    force = mass * (np.asarray(gravity, dtype=float) - np.asarray(acceleration, dtype=float) - np.cross(alpha, lever))
    couple = np.asarray(moment, dtype=float) - np.asarray(inertia, dtype=float) @ alpha
    return np.concatenate([force, couple])
