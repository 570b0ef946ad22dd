"""Stationary covariance by the Lyapunov equation: shaping filter + Padé cascade of the delays.

The road elevation of each track is the output of the first-order shaping filter of
:func:`ridelab.road.shaping_filter` driven by white noise; each wheel behind the first one of its
track sees it through a Padé approximant of its delay (:func:`ridelab.road.pade_delay`). The
filter, delay and vehicle states form one linear system

    ẋ_a = A_a x_a + B_w w,     E[w(t) w(t + s)ᵀ] = W δ(s),

whose stationary covariance solves ``A_a P + P A_aᵀ + B_w W B_wᵀ = 0``
(``scipy.linalg.solve_continuous_lyapunov``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ridelab.errors import ParameterError, parameter_error
from ridelab.model.assembly import LinearSystem
from ridelab.road.filters import StateSpace, pade_delay, shaping_filter
from ridelab.road.spectral import ISO8608Road, SpectralRoad
from ridelab.spectral.roads import FilteredISORoad

__all__ = ["AugmentedSystem", "augmented_system", "default_pade_sections", "pade_cascade"]


@dataclass(frozen=True)
class AugmentedSystem:
    """Vehicle + road filter + delay states driven by white noise.

    Attributes
    ----------
    A : ndarray, shape (n_a, n_a)
        ``[[A_vehicle, B·U_s], [0, A_s]]``, 1/s; the vehicle states come first.
    Bw : ndarray, shape (n_a, n_tracks)
        White-noise input matrix.
    W : ndarray, shape (n_tracks, n_tracks)
        Noise intensity (two-sided PSD per Hz).
    Us, Uw : ndarray
        ``u = [r; ṙ] = Us·s + Uw·w`` with ``s`` the road states.
    n_vehicle : int
        Number of vehicle states.
    pade_order : int
        Order of each Padé section of the delays (0 when there is no delay).
    pade_sections : int
        Sections in the longest delay's cascade.
    description : str
        What the road filter approximates.
    """

    A: np.ndarray
    Bw: np.ndarray
    W: np.ndarray
    Us: np.ndarray
    Uw: np.ndarray
    n_vehicle: int
    pade_order: int
    pade_sections: int
    description: str
    filter_response: Callable[[np.ndarray], np.ndarray] | None = None
    wheel_delays: tuple = ()
    track_of_wheel: tuple = ()

    def input_pseudo_excitations(self, f: np.ndarray) -> np.ndarray:
        """Pseudo-excitations of the wheel inputs of the *approximated* road, (n_f, n_r, n_tr).

        ``p_jk(f) = sqrt(2 W_kk)·H_filter(f)·H_delay,j(f)`` for wheel j on track k, where
        ``H_delay,j`` is the wheel's Padé cascade (one section's response to the power N).
        """
        f = np.asarray(f, float)
        if self.filter_response is None:  # calling None was a TypeError too
            raise TypeError("AugmentedSystem: no filter_response, no pseudo-excitations")
        hf = self.filter_response(f)
        ntr = self.W.shape[0]
        P = np.zeros((f.size, len(self.track_of_wheel), ntr), complex)
        for j, (k, delay) in enumerate(zip(self.track_of_wheel, self.wheel_delays, strict=True)):
            h = np.sqrt(2.0 * self.W[k, k]) * hf
            if delay is not None:
                section, n = delay
                h = h * section.frequency_response(f) ** n
            P[:, j, k] = h
        return P

    def output_matrices(self, Cy: np.ndarray, Dy: np.ndarray, names) -> np.ndarray:
        """``C_a`` with ``y = C_a x_a`` for vehicle outputs ``y = Cy x + Dy u``.

        Raises
        ------
        ParameterError
            When an output has direct white-noise feedthrough (``Dy·Uw ≠ 0``): its variance is
            infinite under the shaping filter (e.g. an acceleration driven by tyre damping
            times road velocity).
        """
        feed = Dy @ self.Uw
        scale = np.abs(Dy).max(initial=0.0) * max(np.abs(self.Uw).max(initial=0.0), 1.0)
        bad = np.flatnonzero(np.abs(feed).max(axis=1, initial=0.0) > 1e-12 * max(scale, 1e-300))
        if bad.size:
            raise ParameterError(
                f"outputs {[names[i] for i in bad]}: directly driven by the road-velocity white "
                "noise of the shaping filter (infinite variance with method='lyapunov', e.g. "
                "through tyre damping); use method='pem' with a finite frequency grid"
            )
        return np.hstack([Cy, Dy @ self.Us])

    def covariance(self) -> np.ndarray:
        """Stationary covariance ``P`` of all augmented states."""
        from scipy.linalg import solve_continuous_lyapunov

        Q = self.Bw @ self.W @ self.Bw.T
        P = solve_continuous_lyapunov(self.A, -Q)
        return 0.5 * (P + P.T)


#: order of each Padé section of a delay cascade
DEFAULT_SECTION_ORDER = 4


def default_pade_sections(tau: float, A: np.ndarray, *, order: int = DEFAULT_SECTION_ORDER) -> int:
    """Sections of a delay cascade: each ``[order/order]`` section covers ``ω τ/N ≤ order/2``.

    ``ω_c`` is twice the largest modulus of the vehicle's oscillatory eigenvalues (the band
    that carries the response), so ``N = ceil(2 ω_c τ / order)`` (1…200).
    """
    if tau <= 0:
        return 0
    lam = np.linalg.eigvals(A)
    osc = lam[np.abs(lam.imag) > 1e-9]
    wc = 2.0 * float(np.abs(osc).max()) if osc.size else float(np.abs(lam).max(initial=1.0))
    return int(min(200, max(1, math.ceil(2.0 * wc * tau / order))))


def pade_cascade(tau: float, order: int, sections: int) -> StateSpace:
    """``exp(−sτ) ≈ [P(sτ/N)]^N``: a cascade of ``N`` Padé ``[order/order]`` sections.

    Each section is :func:`ridelab.road.pade_delay` of ``τ/N``; the cascade stays well
    conditioned where one high-order approximant would not, and its phase error is ``N`` times
    that of one section at ``ωτ/N``.
    """
    p = pade_delay(tau / sections, int(order))
    m = p.A.shape[0]
    n = m * sections
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    for k in range(sections):
        i = k * m
        A[i : i + m, i : i + m] = p.A
        if k == 0:
            B[i : i + m] = p.B
        else:  # input of section k = output of section k − 1 = C x_{k−1} + D u_{k−1}
            j = (k - 1) * m
            A[i : i + m, j : j + m] = p.B @ p.C
            # the D-terms of the earlier sections feed through
            for q in range(k - 1):
                jj = q * m
                A[i : i + m, jj : jj + m] += p.B @ (p.D[0, 0] ** (k - 1 - q) * p.C)
            B[i : i + m] = p.B * p.D[0, 0] ** k
    C = np.zeros((1, n))
    for k in range(sections):
        C[0, k * m : (k + 1) * m] = p.D[0, 0] ** (sections - 1 - k) * p.C[0]
    D = np.array([[p.D[0, 0] ** sections]])
    return StateSpace(A, B, C, D)


def _track_filter(road: SpectralRoad, speed: float, n_cut: float | None):
    if isinstance(road, FilteredISORoad):
        if n_cut is not None and n_cut != road.n_cut:
            raise parameter_error(
                "n_cut", n_cut, f"must be None or the road's own n_cut = {road.n_cut!r} cycles/m"
            )
        return shaping_filter(road.as_iso(), speed, n_cut=road.n_cut)
    if isinstance(road, ISO8608Road) and road.w == 2.0:
        return shaping_filter(road, speed, n_cut=n_cut)
    raise ParameterError(
        f"road = {road!r}: method='lyapunov' needs a road with a rational shaping filter "
        "(an ISO 8608 road with w = 2, or ridelab.spectral.filtered_iso8608); use method='pem'"
    )


def augmented_system(
    sys: LinearSystem,
    road: SpectralRoad,
    *,
    speed: float,
    offsets: np.ndarray,
    tracks: np.ndarray,
    coherence=None,
    pade_order: int | None = None,
    pade_sections: int | None = None,
    n_cut: float | None = None,
) -> AugmentedSystem:
    """Append the road's shaping filter (one per track) and the delays' Padé cascades.

    Parameters
    ----------
    sys : LinearSystem
        Vehicle system; its inputs are the wheels' road elevations.
    road : SpectralRoad
        ISO 8608 with w = 2 (approximated: first-order roll-off at ``n_cut``, default the
        road's ``n_min``, no upper band limit) or a :class:`FilteredISORoad` (exact).
    speed : float
        m/s.
    offsets : ndarray
        Wheel distances behind the first wheel, m.
    tracks : ndarray of int
        Track of each wheel.
    coherence : None
        Tracks must be independent (None); a coherence raises.
    pade_order : int, optional
        Order of each Padé section (default 4).
    pade_sections : int, optional
        Number of sections in each delay's cascade; default :func:`default_pade_sections`.
    n_cut : float, optional
        Roll-off of the ISO filter, cycles/m.
    """
    if coherence is not None:
        raise ParameterError(
            f"coherence = {coherence!r}: method='lyapunov' supports independent tracks only "
            "(coherence=None); use method='pem'"
        )
    A, B = sys.state_space()
    nx, nr = A.shape[0], sys.n_inputs
    flt = _track_filter(road, speed, n_cut)
    taus = np.asarray(offsets, float) / speed
    track_ids = sorted(set(int(t) for t in tracks))
    if pade_order is None:
        pade_order = DEFAULT_SECTION_ORDER

    def n_sections(tau):
        if pade_sections is not None:
            return int(pade_sections)
        return default_pade_sections(tau, A, order=pade_order)

    pos = 0
    s_of_track = {}  # first road state of each track's filter
    for t in track_ids:
        s_of_track[t] = pos
        pos += flt.A.shape[0]
    # delays: each wheel relative to the first wheel of its track
    delay_blocks = []
    wheel_delay: list = [None] * nr
    for j in range(nr):
        t = int(tracks[j])
        tau = taus[j] - taus[tracks == t].min()
        if tau > 0:
            nsec = n_sections(float(tau))
            p = pade_cascade(float(tau), pade_order, nsec)
            delay_blocks.append((j, t, p, pos))
            wheel_delay[j] = (pade_delay(float(tau) / nsec, int(pade_order)), nsec)
            pos += p.A.shape[0]
    n_s = pos
    As = np.zeros((n_s, n_s))
    Bs = np.zeros((n_s, len(track_ids)))
    Cr = np.zeros((nr, n_s))
    for k, t in enumerate(track_ids):
        i0 = s_of_track[t]
        m = flt.A.shape[0]
        As[i0 : i0 + m, i0 : i0 + m] = flt.A
        Bs[i0 : i0 + m, k] = flt.B[:, 0]
    for j in range(nr):
        t = int(tracks[j])
        i0 = s_of_track[t]
        Cr[j, i0 : i0 + flt.A.shape[0]] = flt.C[0]  # undelayed elevation of the track
    for j, t, p, p0 in delay_blocks:
        i0 = s_of_track[t]
        m = p.A.shape[0]
        cf = np.zeros(n_s)
        cf[i0 : i0 + flt.A.shape[0]] = flt.C[0]
        As[p0 : p0 + m, p0 : p0 + m] = p.A
        As[p0 : p0 + m, :] += np.outer(p.B[:, 0], cf)
        Cr[j] = p.D[0, 0] * cf
        Cr[j, p0 : p0 + m] += p.C[0]
    Us = np.vstack([Cr, Cr @ As])
    Uw = np.vstack([np.zeros((nr, len(track_ids))), Cr @ Bs])
    Aa = np.zeros((nx + n_s, nx + n_s))
    Aa[:nx, :nx] = A
    Aa[:nx, nx:] = B @ Us
    Aa[nx:, nx:] = As
    Bw = np.vstack([B @ Uw, Bs])
    W = flt.intensity * np.eye(len(track_ids))
    return AugmentedSystem(
        A=Aa,
        Bw=Bw,
        W=W,
        Us=Us,
        Uw=Uw,
        n_vehicle=nx,
        pade_order=int(pade_order) if delay_blocks else 0,
        pade_sections=max((b[2].A.shape[0] for b in delay_blocks), default=0)
        // max(int(pade_order), 1),
        description=flt.description,
        filter_response=flt.state_space.frequency_response,
        wheel_delays=tuple(wheel_delay),
        track_of_wheel=tuple(track_ids.index(int(t)) for t in tracks),
    )
