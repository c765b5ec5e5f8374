"""Forced response: unbalance force, hysteretic stiffness, overall r.m.s. of harmonics (paper eq. 23–26).

Amplitudes are complex and 0-peak: y(x, t) = Re(y(x)·e^{iωt}). The reduced
model's harmonic solve is :func:`dgvib.physics.reduced.harmonic_amplitudes`;
:class:`ModalSolve` is its fast form for many speeds, :class:`RmsSum` the overall
r.m.s. of harmonics given a few at a time (memory bounded whatever their number).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def circular_frequency(speed_rpm: ArrayLike) -> FloatArray:
    """ω = 2π·n/60 for a shaft speed n. [rad/s]"""
    return 2.0 * np.pi * np.asarray(speed_rpm, dtype=float) / 60.0


def unbalance_force(unbalance: ArrayLike, omega: ArrayLike) -> FloatArray:
    """Amplitude of the rotating unbalance force, F0 = U·ω² (docs/model.md §4.1).

    Parameters
    ----------
    unbalance : array_like
        U = m_u·e. [kg·m]
    omega : array_like
        Shaft speed. [rad/s]

    Returns
    -------
    ndarray
        F0, 0-peak. [N]
    """
    w = np.asarray(omega, dtype=float)
    return np.asarray(unbalance, dtype=float) * w * w


def complex_stiffness(stiffness: ArrayLike, loss_factor: ArrayLike) -> ComplexArray:
    """Hysteretic mount stiffness C(1 + iη). [N/m]"""
    return np.asarray(stiffness, dtype=float) * (1.0 + 1j * np.asarray(loss_factor, dtype=float))


def solve_symmetric_3x3(
    a11: ArrayLike, a22: ArrayLike, a33: ArrayLike, a12: ArrayLike, a13: ArrayLike, a23: ArrayLike, b: ArrayLike
) -> ComplexArray:
    """Solve many complex symmetric 3×3 systems A·x = b by the adjugate (Cramer's rule).

    For batches of candidate designs where a loop over ``numpy.linalg.solve``
    would cost more than the arithmetic; the dynamic stiffness of eq. (26) is
    3×3 and well conditioned away from undamped resonance.

    Parameters
    ----------
    a11 ... a23 : array_like
        Entries of the symmetric (not Hermitian) matrix, over designs.
    b : array_like, shape (..., 3)
        Right-hand sides.

    Returns
    -------
    ndarray, shape (..., 3)
    """
    m11, m22, m33, m12, m13, m23 = (np.asarray(v) for v in (a11, a22, a33, a12, a13, a23))
    r = np.asarray(b)
    c11 = m22 * m33 - m23 * m23
    c12 = m13 * m23 - m12 * m33
    c13 = m12 * m23 - m13 * m22
    c22 = m11 * m33 - m13 * m13
    c23 = m12 * m13 - m11 * m23
    c33 = m11 * m22 - m12 * m12
    det = m11 * c11 + m12 * c12 + m13 * c13
    x1 = (c11 * r[..., 0] + c12 * r[..., 1] + c13 * r[..., 2]) / det
    x2 = (c12 * r[..., 0] + c22 * r[..., 1] + c23 * r[..., 2]) / det
    x3 = (c13 * r[..., 0] + c23 * r[..., 1] + c33 * r[..., 2]) / det
    return np.stack([x1, x2, x3], axis=-1)


def overall_rms(
    amplitudes: ArrayLike, frequencies_hz: ArrayLike, groups: ArrayLike | None = None, derivative: int = 0
) -> FloatArray:
    """Overall r.m.s. of harmonics given as 0-peak amplitudes, or of their velocity or acceleration.

    The one rule for combining harmonics (docs/model.md §4.5): harmonics of one
    coherent group (the same engine order, or the same fixed frequency: one
    source, phase fixed but unknown) are added in magnitude first, the worst
    case; the group sums are independent and combine as sqrt(Σ (ω^d·A)² / 2),
    which is also the phase-average of two same-frequency sources whose
    relative phase drifts (a fixed-frequency load meeting an engine order).

    Parameters
    ----------
    amplitudes : array_like, shape (H, ...) or (H, k, ...)
        Complex or real 0-peak amplitudes, axis 0 over harmonics.
    frequencies_hz : array_like, shape (H,) or (H, k)
        Frequency of each harmonic (at each of k points). [Hz]
    groups : array_like of int, shape (H,), optional
        Coherent group of each harmonic; harmonics of one group must share their
        frequency. Default: every harmonic its own group.
    derivative : int
        0 the amplitudes themselves, 1 velocity (× ω), 2 acceleration (× ω²).

    Returns
    -------
    ndarray, shape (...) or (k, ...)
        In the unit of the amplitudes (times s⁻ᵈ).

    Raises
    ------
    ValueError
        If the shapes disagree, a frequency is negative or not finite, or one group mixes frequencies.
    """
    a = np.abs(np.asarray(amplitudes))
    f = np.asarray(frequencies_hz, dtype=float)
    g = np.arange(f.shape[0]) if groups is None else np.asarray(groups)
    if f.ndim not in (1, 2) or a.ndim < f.ndim or a.shape[: f.ndim] != f.shape or g.shape != f.shape[:1]:
        raise ValueError(f"amplitudes {a.shape}, frequencies {f.shape} and groups {g.shape} do not match")
    if not np.all(np.isfinite(f)) or np.any(f < 0.0):
        raise ValueError("frequencies must be finite and not negative")
    _, first, which = np.unique(g, return_index=True, return_inverse=True)
    if not np.allclose(f, f[first][which], rtol=1e-12, atol=0.0):
        raise ValueError("harmonics of one coherent group must share their frequency")
    summed = np.zeros((first.size, *a.shape[1:]))
    np.add.at(summed, which.ravel(), a)
    omega = (2.0 * np.pi * f[first]) ** derivative
    summed *= omega.reshape(omega.shape + (1,) * (a.ndim - f.ndim))
    return np.asarray(np.sqrt(np.sum(summed * summed, axis=0) / 2.0), dtype=float)


class RmsSum:
    """:func:`overall_rms` of harmonics given a few at a time: memory of those few, whatever their number.

    The harmonics of one coherent group must come one after another, and the groups
    in increasing group number (``order = sorted(range(H), key=lambda h: (groups[h], h))``):
    then :meth:`result` is what :func:`overall_rms` gives for all of them at once, up to
    round-off (the same sums: Σ over each group's magnitudes, then Σ over groups of the squares).

    Parameters
    ----------
    derivative : int
        0 the amplitudes themselves, 1 velocity (× ω), 2 acceleration (× ω²).
    """

    def __init__(self, derivative: int = 0) -> None:
        self.derivative = derivative
        self._total: FloatArray | None = None
        self._open: tuple[int, FloatArray, FloatArray] | None = None  # group, frequencies, Σ|A| so far

    def add(
        self, amplitudes: ArrayLike, frequencies_hz: ArrayLike, groups: ArrayLike, *, magnitude: bool = False
    ) -> None:
        """Add harmonics: amplitudes (c, k, ...) complex or real 0-peak, frequencies (c, k), groups (c,).

        ``magnitude``: the amplitudes are |amplitudes| already (saves a copy of a large array).

        Raises
        ------
        ValueError
            If the shapes disagree, a frequency is negative or not finite, a group mixes
            frequencies, or the groups do not come in order.
        """
        a = np.asarray(amplitudes) if magnitude else np.abs(np.asarray(amplitudes))
        f = np.asarray(frequencies_hz, dtype=float)
        g = np.atleast_1d(np.asarray(groups))
        if g.ndim != 1 or f.ndim != 2 or f.shape[0] != g.size or a.shape[:2] != f.shape:
            raise ValueError(f"amplitudes {a.shape}, frequencies {f.shape} and groups {g.shape} do not match")
        if not np.all(np.isfinite(f)) or np.any(f < 0.0):
            raise ValueError("frequencies must be finite and not negative")
        if np.any(np.diff(g) < 0) or (self._open is not None and g.size and g[0] < self._open[0]):
            raise ValueError("harmonics must come a coherent group after another, in increasing group number")
        starts = np.flatnonzero(np.r_[True, g[1:] != g[:-1]])
        run = np.cumsum(np.r_[False, g[1:] != g[:-1]])  # run of each harmonic
        if not np.allclose(f, f[starts][run], rtol=1e-12, atol=0.0):
            raise ValueError("harmonics of one coherent group must share their frequency")
        sums = np.add.reduceat(a, starts, axis=0) if g.size else a
        for r in range(starts.size):
            self._extend(int(g[starts[r]]), f[starts[r]], sums[r])

    def _extend(self, group: int, frequency: FloatArray, summed: FloatArray) -> None:
        if self._open is not None and self._open[0] == group:
            if not np.allclose(frequency, self._open[1], rtol=1e-12, atol=0.0):
                raise ValueError("harmonics of one coherent group must share their frequency")
            self._open[2][...] += summed
            return
        self._flush()
        self._open = (group, frequency, np.array(summed, dtype=float))

    def _flush(self) -> None:
        if self._open is None:
            return
        _, frequency, summed = self._open
        if self.derivative:
            omega = (2.0 * np.pi * frequency) ** self.derivative
            summed *= omega.reshape(omega.shape + (1,) * (summed.ndim - omega.ndim))
        summed *= summed
        if self._total is None:
            self._total = summed
        else:
            self._total += summed
        self._open = None

    def squares(self) -> FloatArray:
        """Σ over groups of (ω^d·Σ_group |A|)², of the harmonics added so far; shape of one harmonic."""
        self._flush()
        if self._total is None:
            raise ValueError("no harmonic was added")
        return self._total

    def result(self) -> FloatArray:
        """Overall r.m.s. of the harmonics added, sqrt(Σ_groups (ω^d·Σ_group |A|)² / 2); shape of one harmonic."""
        return np.asarray(np.sqrt(self.squares() / 2.0), dtype=float)


#: Above this bound on the condition number of K − ω²M, :meth:`ModalSolve.solve` leaves a
#: frequency to a factorisation (the modal sum loses digits there, as near 1e13 any solve does).
MODAL_CONDITION = 1e8


@dataclass(frozen=True)
class ModalSolve:
    """(K − ω²·M)·A = Q at many frequencies through the eigenvectors of M^-½·K·M^-½ (M diagonal).

    With M^-½·K·M^-½ = V·Λ·V⁻¹ (K complex symmetric, the hysteretic stiffness),
    A = M^-½·V·(Λ − ω²)⁻¹·V⁻¹·M^-½·Q: O(D²) per frequency and load instead of a
    factorisation and an SVD (:func:`dgvib.physics.reduced.harmonic_amplitudes`,
    which stays the reference). For searching many speeds; equal to a direct solve
    up to round-off times the condition number, which :meth:`solve` bounds:
    cond(K̃ − ω²I) ≤ (‖K̃‖₂ + ω²)·cond(V) / min_j |λ_j − ω²| (Bauer–Fike).
    """

    eigenvalues: ComplexArray  # λ_j [rad²/s²]
    to_amplitudes: ComplexArray  # M^-½·V: A = this · η
    to_modal: ComplexArray  # V⁻¹·M^-½: modal load = this · Q
    norm: float  # ‖M^-½·K·M^-½‖₂
    kappa: float  # cond₂(V)

    @classmethod
    def of(cls, kr: ArrayLike, mr: ArrayLike, max_kappa: float = 1e4) -> ModalSolve | None:
        """The modal form of K, M; None when M is not diagonal and positive, or V is near defective."""
        k = np.asarray(kr, dtype=complex)
        m = np.asarray(mr, dtype=float)
        diag = np.diagonal(m)
        if np.any(m != np.diag(diag)) or not np.all(diag > 0) or not np.all(np.isfinite(k)):
            return None
        d = 1.0 / np.sqrt(diag)
        scaled = d[:, None] * k * d[None, :]
        try:
            lam, v = np.linalg.eig(scaled)
            w = np.linalg.inv(v)
        except np.linalg.LinAlgError:
            return None
        kappa = float(np.linalg.norm(v, 2) * np.linalg.norm(w, 2))
        if not np.isfinite(kappa) or kappa > max_kappa:
            return None
        return cls(lam, d[:, None] * v, w * d[None, :], float(np.linalg.norm(scaled, 2)), kappa)

    def solve(self, omega: ArrayLike, modal_load: ArrayLike) -> tuple[ComplexArray, NDArray[np.bool_]]:
        """Amplitudes at frequencies ω (k,) for modal loads (k, D) (``to_modal @ Q``), and where to solve directly.

        Returns
        -------
        amplitudes : ndarray, shape (k, D)
        unsure : ndarray of bool, shape (k,)
            Where the bound on the condition number exceeds :data:`MODAL_CONDITION`
            (near an undamped or lightly damped resonance): solve those directly.
        """
        w2 = np.asarray(omega, dtype=float) ** 2
        gap = self.eigenvalues[None, :] - w2[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            eta = np.asarray(modal_load, dtype=complex) / gap
            bound = (self.norm + w2) * self.kappa / np.abs(gap).min(axis=1)
        unsure = ~(bound < MODAL_CONDITION)
        return eta @ self.to_amplitudes.T, unsure
