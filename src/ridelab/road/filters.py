"""State-space shaping filters of the road PSD and Padé approximants of wheel delays.

These feed the Lyapunov (covariance) path: the road elevation is the output of a rational
filter driven by white noise, and the rear wheels see it through a rational delay.

White-noise convention (used by every filter here): ``w(t)`` is zero-mean Gaussian white noise
with ``E[w(t) w(t + s)] = W δ(s)``; ``W`` is the *intensity* (the two-sided PSD per Hz, so the
one-sided PSD per Hz of ``w`` is ``2W``). For ``ẋ = A x + B w``, ``y = C x + D w`` the
stationary state covariance solves ``A P + P Aᵀ + B W Bᵀ = 0``
(``scipy.linalg.solve_continuous_lyapunov(A, -B W Bᵀ)``), and the one-sided output PSD per Hz is
``G_y(f) = 2 W |C (i2πf I − A)⁻¹ B + D|²``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ridelab.road._validate import positive, road_error
from ridelab.road.spectral import ISO8608Road

__all__ = ["StateSpace", "ShapingFilter", "shaping_filter", "pade_delay"]


@dataclass(frozen=True, eq=False)
class StateSpace:
    """Continuous-time state space ``ẋ = A x + B u``, ``y = C x + D u``; unpacks as
    ``A, B, C, D = ss``.

    Parameters
    ----------
    A, B, C, D : numpy.ndarray
        Shapes (n, n), (n, 1), (1, n), (1, 1); time in s.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray

    def __iter__(self):
        return iter((self.A, self.B, self.C, self.D))

    def frequency_response(self, f) -> np.ndarray:
        """Complex gain ``C (i2πf I − A)⁻¹ B + D`` at frequencies ``f`` (Hz), shape (n_f,)."""
        f = np.atleast_1d(np.asarray(f, dtype=float))
        n = self.A.shape[0]
        s = 2j * np.pi * f
        if n == 0:
            return np.full(f.shape, complex(self.D[0, 0]))
        m = s[:, None, None] * np.eye(n) - self.A[None]
        x = np.linalg.solve(m, np.broadcast_to(self.B, (f.size, n, 1)).astype(complex))
        return (self.C[None] @ x)[:, 0, 0] + self.D[0, 0]


@dataclass(frozen=True, eq=False)
class ShapingFilter:
    """Rational filter whose output, driven by white noise of intensity ``intensity``, has the
    target road PSD (see the module docstring for the convention). Unpacks as
    ``A, B, C, D, W = flt``.

    Parameters
    ----------
    A, B, C, D : numpy.ndarray
        State space (time in s; the output is the elevation, m).
    intensity : float
        White-noise intensity ``W`` (two-sided PSD per Hz of ``w``).
    f_cut : float
        Low-frequency corner, Hz.
    description : str
        What it approximates.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    intensity: float
    f_cut: float
    description: str = ""

    def __iter__(self):
        return iter((self.A, self.B, self.C, self.D, self.intensity))

    @property
    def state_space(self) -> StateSpace:
        """The (A, B, C, D) part as a :class:`StateSpace`."""
        return StateSpace(self.A, self.B, self.C, self.D)

    def psd(self, f) -> np.ndarray:
        """One-sided output PSD ``2W|H(i2πf)|²`` at ``f`` (Hz), m²/Hz."""
        return 2.0 * self.intensity * np.abs(self.state_space.frequency_response(f)) ** 2

    def variance(self) -> float:
        """Stationary output variance from the Lyapunov equation, m²."""
        from scipy.linalg import solve_continuous_lyapunov

        p = solve_continuous_lyapunov(self.A, -self.intensity * (self.B @ self.B.T))
        return float((self.C @ p @ self.C.T)[0, 0])


def shaping_filter(road: ISO8608Road, speed: float, *, n_cut: float | None = None) -> ShapingFilter:
    """First-order shaping filter of an ISO 8608 road (w = 2) with a low-frequency cut.

    ``ż = −2π f_c z + b w``, ``y = z``, with ``f_c = n_cut·v`` (Hz),
    ``b = π n0 sqrt(2 Gd(n0) v)`` and unit intensity ``W = 1`` (``E[w(t)w(t+s)] = δ(s)``).

    Parameters
    ----------
    road : ISO8608Road
        Must have ``w == 2``.
    speed : float
        m/s (> 0).
    n_cut : float, optional
        Low-frequency cut, cycles/m (default: ``road.n_min``).

    Returns
    -------
    ShapingFilter

    Notes
    -----
    Output one-sided PSD per Hz:

        G_y(f) = Gd(n0)·n0²·v / (f² + f_c²),

    i.e. the ISO temporal PSD ``Gd(n0) n0² v / f²`` (w = 2, per Hz) with its ``1/f²`` growth
    stopped below ``f_c``: the relative error against the ISO PSD is ``−f_c²/(f² + f_c²)``
    (−1 % at ``f = 10 f_c``), and there is no cut at ``n_max·v`` (the filter's tail above the band
    holds ``Gd(n0) n0²/n_max`` of variance). Its variance is ``Gd(n0) n0² π / (2 n_cut)``
    (v-independent), which is ``π/2`` times the band-limited ISO variance
    ``≈ Gd(n0) n0²/n_min``; pass ``n_cut = (π/2)·n_min`` to match that variance instead of the
    corner.
    """
    if not isinstance(road, ISO8608Road):
        raise road_error("road", road, "must be an ISO8608Road (rl.road.iso8608(...))")
    if road.w != 2.0:
        raise road_error(
            "road.w", road.w, "must be 2: only the w = 2 ISO PSD has a first-order rational filter"
        )
    v = positive("speed", speed, "m/s")
    nc = road.n_min if n_cut is None else positive("n_cut", n_cut, "cycles/m")
    fc = nc * v
    b = math.pi * road.n0 * math.sqrt(2.0 * road.gd_n0 * v)
    return ShapingFilter(
        A=np.array([[-2.0 * math.pi * fc]]),
        B=np.array([[b]]),
        C=np.array([[1.0]]),
        D=np.array([[0.0]]),
        intensity=1.0,
        f_cut=fc,
        description=f"first-order ISO 8608 filter of {road!r} at {v:g} m/s, f_cut = {fc:g} Hz",
    )


def pade_delay(tau: float, order: int = 4) -> StateSpace:
    """Padé ``[order/order]`` approximant of the pure delay ``exp(−s τ)`` as a state space.

    Parameters
    ----------
    tau : float
        Delay, s (≥ 0); ``tau = 0`` gives the identity (no states).
    order : int
        Degree of numerator and denominator, ≥ 1.

    Returns
    -------
    StateSpace
        SISO, ``order`` states; all-pass (``|H| = 1`` to rounding). The phase error against
        ``−ωτ`` grows as ``2 (m!)² / ((2m)! (2m+1)!) · (ωτ)^(2m+1)``; at ``ωτ = m`` it is about
        0.03 rad (m = 2), 6e-3 (m = 4), 1e-3 (m = 6), 2e-4 rad (m = 8).

    Notes
    -----
    ``exp(−sτ) ≈ N(sτ)/N(−sτ)``, ``N(x) = Σ_k c_k (−x)^k``,
    ``c_k = (2m − k)! m! / ((2m)! k! (m − k)!)``. The state space is the controllable canonical
    form of ``scipy.signal.tf2ss`` in the scaled time ``s τ``, then rescaled, so high orders
    remain well-conditioned for any τ.
    """
    from scipy.signal import tf2ss

    tau = positive("tau", tau, "s", allow_zero=True)
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
        raise road_error("order", order, "must be an int >= 1")
    m = int(order)
    if tau == 0.0:
        return StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1)))
    k = np.arange(m + 1)
    c = np.array(
        [
            math.factorial(2 * m - i)
            * math.factorial(m)
            / (math.factorial(2 * m) * math.factorial(i) * math.factorial(m - i))
            for i in k
        ]
    )
    num = (c * (-1.0) ** k)[::-1]  # coefficients of (sτ)^m ... (sτ)^0
    den = c[::-1]
    a, b, cc, d = tf2ss(num, den)  # in the variable p = s τ
    return StateSpace(a / tau, b / tau, cc, d)
