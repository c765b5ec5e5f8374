"""Split a measured deflection shape into rigid-body and bending parts.

The paper's experiment measured the 1× vibration at equally spaced points along
the frame and split it into the bending oscillation and the rigid-body
oscillation (its Figs. 4, 5-a and 5-b). With the paper's kinematics, eq. (2),

    y(x) = g(x)·A_φ + A_y + x·A_α,

x measured from the centre of mass, the split of measured amplitudes y_i at
positions x_i is a linear least-squares problem in (A_φ, A_y, A_α) once the
bending shape g is known. Pure functions over numpy arrays; the amplitudes are in
whatever unit the measurement is in (the fit is linear, so converting units
before or after gives the same numbers).

References
----------
.. [1] "On the Vibrations of Multi-Cylinder Marine Diesel Generators", eq. (1)-(2)
   and the experimental results, Figs. 4-5.
.. [2] The dgvib model notes, docs/model.md §1 and §6.3 (uniform free–free mode).
.. [3] D. A. Belsley, E. Kuh, R. E. Welsch, *Regression Diagnostics*, Wiley, 1980,
   ch. 3 (condition number of the column-scaled design matrix).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

#: First root of cosh βL·cos βL = 1 and the mode's σ for the uniform free–free
#: beam (docs/model.md §6.3; Blevins, *Formulas for Natural Frequency*, table 8-1).
BETA1 = 4.730040745
SIGMA1 = 0.982502215


def uniform_free_free_mode(x: ArrayLike, length: float) -> FloatArray:
    """First bending mode of a uniform free–free beam, normalised as in ``dgvib check``.

    g(ξ) = cosh βξ + cos βξ − σ(sinh βξ + sin βξ) with ξ = x / L, scaled so that
    max|g| = 1 over the beam (its ends) and g(0) > 0. For a uniform beam it is
    orthogonal to 1 and to x about the midpoint (paper eq. 12).

    Parameters
    ----------
    x : array_like
        Positions along the beam, 0 ≤ x ≤ L. [m]
    length : float
        Beam length L. [m]

    Returns
    -------
    ndarray
        g at ``x``. [-]

    Raises
    ------
    ValueError
        For a non-positive length or positions outside the beam.

    References
    ----------
    .. [1] docs/model.md §6.3; paper eq. (1).
    """
    if not length > 0:
        raise ValueError(f"beam length must be positive, got {length!r}")
    xi = np.asarray(x, dtype=float) / float(length)
    if np.any(~np.isfinite(xi)) or np.any(xi < -1e-12) or np.any(xi > 1.0 + 1e-12):
        raise ValueError("positions must lie on the beam, 0 <= x <= L")
    xi = np.clip(xi, 0.0, 1.0)
    raw = _uniform_raw(xi)
    # |g| is largest at the ends (raw value 2; the centre is about −1.21).
    ends = _uniform_raw(np.array([0.0, 1.0]))
    return raw / float(np.max(np.abs(ends)))


def _uniform_raw(xi: FloatArray) -> FloatArray:
    b, s = BETA1, SIGMA1
    return np.cosh(b * xi) + np.cos(b * xi) - s * (np.sinh(b * xi) + np.sin(b * xi))


def design_matrix(g: ArrayLike, x: ArrayLike) -> FloatArray:
    """Columns (g, 1, x) of the shape fit, eq. (2).

    Parameters
    ----------
    g : array_like, shape (n,)
        Bending shape at the measurement points. [-]
    x : array_like, shape (n,)
        Positions from the centre of mass. [m]

    Returns
    -------
    ndarray, shape (n, 3)
        Columns for (A_φ, A_y, A_α). [-, -, m]
    """
    gg = np.asarray(g, dtype=float).ravel()
    xx = np.asarray(x, dtype=float).ravel()
    if gg.shape != xx.shape:
        raise ValueError(f"g has {gg.size} values and x {xx.size}")
    return np.column_stack([gg, np.ones_like(xx), xx])


@dataclass(frozen=True)
class ShapeFit:
    """Least-squares split of a measured shape, eq. (2).

    Amplitudes are in the measurement's unit u (A_α in u per metre); they are
    complex when the measurement has phases.

    Attributes
    ----------
    amplitudes : ndarray, shape (3,)
        (A_φ, A_y, A_α). [u, u, u/m]
    standard_errors : ndarray, shape (3,)
        sqrt(s²·[(AᵀA)⁻¹]_kk), s² = Σ|r|² / (n − 3); NaN when n = 3. [u, u, u/m]
    fitted, rigid, bending, residuals : ndarray, shape (n,)
        Fitted total, its rigid part A_y + x·A_α, its bending part g·A_φ, and
        measured − fitted at each point. [u]
    r2 : float
        Coefficient of determination 1 − Σ|r|² / Σ|y − ȳ|² (NaN for a constant
        measurement that the fit does not reproduce). [-]
    rms_residual : float
        sqrt(Σ|r|² / n). [u]
    condition : float
        2-norm condition number of the design matrix with each column scaled
        to unit length (independent of the length unit) [3]. [-]
    dof : int
        Degrees of freedom n − 3.
    """

    amplitudes: np.ndarray
    standard_errors: np.ndarray
    fitted: np.ndarray
    rigid: np.ndarray
    bending: np.ndarray
    residuals: np.ndarray
    r2: float
    rms_residual: float
    condition: float
    dof: int


def fit_shape(g: ArrayLike, x: ArrayLike, y: ArrayLike) -> ShapeFit:
    """Fit y(x) = g(x)·A_φ + A_y + x·A_α to measured amplitudes.

    Solved through the SVD of the design matrix (no normal equations).

    Parameters
    ----------
    g : array_like, shape (n,)
        Bending shape at the points, normalised max|g| = 1. [-]
    x : array_like, shape (n,)
        Positions from the centre of mass. [m]
    y : array_like, shape (n,)
        Measured amplitudes, signed reals or complex (magnitude and phase);
        any unit u. [u]

    Returns
    -------
    ShapeFit

    Raises
    ------
    ValueError
        For fewer than 3 points, non-finite input, or a design matrix of rank
        below 3 (e.g. all points at one or two positions).

    References
    ----------
    .. [1] Paper eq. (2); Figs. 5-a, 5-b.
    """
    a = design_matrix(g, x)
    yy = np.asarray(y).ravel()
    yy = yy.astype(complex if np.iscomplexobj(yy) else float)
    n = a.shape[0]
    if yy.size != n:
        raise ValueError(f"{yy.size} amplitudes for {n} positions")
    if n < 3:
        raise ValueError(f"{n} points cannot determine the 3 amplitudes (A_phi, A_y, A_alpha); need at least 3")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(yy))):
        raise ValueError("positions, shape and amplitudes must be finite")
    norms = np.linalg.norm(a, axis=0)
    if np.any(norms == 0):
        raise ValueError("the bending shape is zero at every point: A_phi cannot be determined")
    s_scaled = np.linalg.svd(a / norms, compute_uv=False)
    condition = float(s_scaled[0] / s_scaled[-1]) if s_scaled[-1] > 0 else float("inf")
    if not condition < 1.0 / (n * np.finfo(float).eps):
        raise ValueError(
            "the design matrix (g, 1, x) is rank deficient at these points: "
            "bending, bounce and pitch cannot be told apart (points at too few positions?)"
        )
    u, s, vt = np.linalg.svd(a, full_matrices=False)
    coef = vt.T @ ((u.T @ yy) / s)
    fitted = a @ coef
    bending = a[:, 0] * coef[0]
    rigid = a[:, 1:] @ coef[1:]
    r = yy - fitted
    rss = float(np.sum(np.abs(r) ** 2))
    tss = float(np.sum(np.abs(yy - yy.mean()) ** 2))
    dof = n - 3
    if dof > 0:
        cov_diag = np.sum((vt.T / s) ** 2, axis=1)  # diag((AᵀA)⁻¹) = diag(V S⁻² Vᵀ)
        se = np.sqrt(rss / dof * cov_diag)
    else:
        se = np.full(3, np.nan)
    if tss > 0:
        r2 = 1.0 - rss / tss
    else:
        r2 = 1.0 if rss <= 1e-30 * max(1.0, float(np.sum(np.abs(yy) ** 2))) else float("nan")
    return ShapeFit(
        amplitudes=coef,
        standard_errors=se,
        fitted=fitted,
        rigid=rigid,
        bending=bending,
        residuals=r,
        r2=float(r2),
        rms_residual=float(np.sqrt(rss / n)),
        condition=condition,
        dof=dof,
    )


@dataclass(frozen=True)
class Signs:
    """Signs given to measured magnitudes.

    Attributes
    ----------
    signs : ndarray of {+1.0, −1.0}, shape (n,)
        Sign of each point; the first point is positive.
    changes : tuple of int
        Indices i where the sign changes between point i − 1 and point i.
    """

    signs: np.ndarray
    changes: tuple[int, ...]


#: Interior minima of |y| deeper than this fraction of max|y| are candidate sign changes.
CANDIDATE_DEPTH = 0.5
#: At most this many candidate minima (the deepest) are tried: 3^4 = 81 fits.
MAX_CANDIDATES = 4
#: A pattern with more sign changes must lower the residual sum of squares below
#: this fraction of the best pattern with fewer changes to be preferred.
PARSIMONY = 0.9


def sign_by_continuity(g: ArrayLike, x: ArrayLike, magnitude: ArrayLike) -> Signs:
    """Signs for magnitude-only amplitudes, assuming every point vibrates in phase.

    Without phases, |y_i| is known but not the sign of y_i. A smooth shape
    (eq. 2) passes through zero where |y| has a V-shaped interior minimum, so a
    sign change can only sit at such a minimum, just before or just after its
    point. Candidates are the interior local minima of |y| below
    ``CANDIDATE_DEPTH``·max|y| (the ``MAX_CANDIDATES`` deepest); every
    combination of (no change, change before, change after) at each is fitted with
    :func:`fit_shape`, and the sign pattern with the smallest residual wins.
    More sign changes are taken only if they lower the residual sum of squares
    below ``PARSIMONY`` times that of the best pattern with fewer. Without
    candidates all points keep the positive sign. A sign change exactly at a
    frame end, or between two points whose magnitudes are both large, cannot be
    detected.

    Parameters
    ----------
    g : array_like, shape (n,)
        Bending shape at the points. [-]
    x : array_like, shape (n,)
        Positions from the centre of mass, increasing. [m]
    magnitude : array_like, shape (n,)
        Measured magnitudes |y_i| ≥ 0. [u]

    Returns
    -------
    Signs
    """
    m = np.abs(np.asarray(magnitude, dtype=float).ravel())
    xx = np.asarray(x, dtype=float).ravel()
    n = m.size
    if n and np.any(np.diff(xx) <= 0):
        raise ValueError("positions must be strictly increasing for the sign search")
    interior = [
        i
        for i in range(1, n - 1)
        if m[i] <= m[i - 1] and m[i] <= m[i + 1] and m[i] < m[i - 1] + m[i + 1] and m[i] < CANDIDATE_DEPTH * m.max()
    ]
    candidates = sorted(sorted(interior, key=lambda i: m[i])[:MAX_CANDIDATES])
    best: dict[int, tuple[float, tuple[int, ...]]] = {}
    if n < 4 or not candidates:
        return Signs(np.ones(n), ())
    # Each candidate: 0 no change, 1 change before its point, 2 change after it.
    for choice in np.ndindex(*(3,) * len(candidates)):
        changes = tuple(sorted({c + d - 1 for c, d in zip(candidates, choice) if d}))
        signs = _signs(n, changes)
        rss = float(np.sum(fit_shape(g, xx, signs * m).residuals ** 2))
        k = len(changes)
        if k not in best or rss < best[k][0]:
            best[k] = (rss, changes)
    chosen = best[0]
    for k in sorted(best)[1:]:
        if best[k][0] < PARSIMONY * chosen[0]:
            chosen = best[k]
    return Signs(_signs(n, chosen[1]), chosen[1])


def _signs(n: int, changes: tuple[int, ...]) -> FloatArray:
    s = np.ones(n)
    for c in changes:
        s[c:] *= -1.0
    return s


def modal_assurance(a: ArrayLike, b: ArrayLike) -> float:
    """Modal assurance criterion of two shapes, MAC = |aᴴb|² / ((aᴴa)(bᴴb)).

    1 for shapes that differ only by a (complex) factor, 0 for orthogonal ones;
    independent of either shape's scale and of a common phase.

    Parameters
    ----------
    a, b : array_like, shape (n,)
        Shapes at the same points, real or complex, any units. [-]

    Returns
    -------
    float
        MAC. [-]

    References
    ----------
    .. [1] R. J. Allemang, D. L. Brown, "A correlation coefficient for modal vector
       analysis", Proc. 1st International Modal Analysis Conference, 1982, 110-116.
    """
    aa = np.asarray(a).ravel()
    bb = np.asarray(b).ravel()
    den = float(np.real(np.vdot(aa, aa)) * np.real(np.vdot(bb, bb)))
    if not den > 0:
        raise ValueError("MAC of a zero shape")
    return float(abs(np.vdot(aa, bb)) ** 2 / den)


def scale_factor(measured: ArrayLike, model: ArrayLike) -> complex | float:
    """Least-squares factor s with measured ≈ s·model: s = modelᴴ·measured / modelᴴ·model.

    Parameters
    ----------
    measured, model : array_like, shape (n,)
        Shapes at the same points in one unit, real or complex. [u]

    Returns
    -------
    float or complex
        s (complex when either shape is). [-]
    """
    y = np.asarray(measured).ravel()
    p = np.asarray(model).ravel()
    den = float(np.real(np.vdot(p, p)))
    if not den > 0:
        raise ValueError("the model's shape is zero at every point")
    s = np.vdot(p, y) / den
    return complex(s) if np.iscomplexobj(s) else float(s)
