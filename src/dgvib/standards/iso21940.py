"""ISO 21940-11 balance quality grades: the permissible residual unbalance of a rotor.

A grade G is the product e·Ω of the permissible specific unbalance e and the
maximum service angular speed Ω, as a speed (G 6.3 = 6.3 mm/s), so that
U_per = m·e = m·G/Ω and the rotating force at Ω is F0 = U·Ω² = m·G·Ω
(docs/standards.md §2).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Highest maximum rated speed for which an electric machine rotor defaults to G 6.3. [rpm]
G6_3_UP_TO_RPM = 950.0


def default_balance_grade(speed_rpm: float) -> float:
    """Balance grade of an electric machine rotor when none is given. [mm/s]

    G 6.3 for maximum rated speeds up to 950 r/min, G 2.5 above (generators with
    shaft height >= 80 mm; docs/standards.md §2).
    """
    return 6.3 if speed_rpm <= G6_3_UP_TO_RPM else 2.5


def permissible_unbalance(rotor_mass: ArrayLike, balance_grade: ArrayLike, omega: ArrayLike) -> NDArray[np.float64]:
    """Permissible residual unbalance U = m_r·G/Ω.

    Parameters
    ----------
    rotor_mass : array_like
        Rotor mass m_r. [kg]
    balance_grade : array_like
        Grade G as a speed. [m/s] (G 6.3 = 6.3e-3 m/s)
    omega : array_like
        Maximum service speed Ω. [rad/s]

    Returns
    -------
    ndarray
        U. [kg·m]

    References
    ----------
    .. [1] ISO 21940-11:2016, e_per = G/Ω, U_per = m·e_per (docs/standards.md §2).
    """
    return np.asarray(rotor_mass, dtype=float) * np.asarray(balance_grade, dtype=float) / np.asarray(omega, dtype=float)
