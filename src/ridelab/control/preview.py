"""Full-information and preview LQ control: the road model and the augmented Riccati solution.

The road under the wheels is the output of the road's first-order shaping filter
(:func:`ridelab.road.shaping_filter`, white noise ``n`` of intensity ``W``) seen through
delay chains (cascades of Padé sections, :func:`ridelab.spectral.pade_cascade`): the road
model ``ṡ = A_s s + B_s n``, ``r = C_r s`` (``r`` the elevation under each wheel, m). Its
rate ``ṙ = C_r A_s s + C_r B_s n`` drives the design coordinates of :mod:`ridelab.control.lqr`
(``ξ̇ = A ξ + Bw w + E ṙ``), so the augmented plant is

    ``d/dt [ξ; s] = [[A, F], [0, A_s]] [ξ; s] + [Bw; 0] w + [G; B_s] n``,
    ``F = E C_r A_s``, ``G = E C_r B_s``,

with the cost of the plain design (``y = Cy ξ + Dw w``, nothing on ``s``). The road states are
uncontrollable and stable, and the Riccati solution is block triangular (the LQ separation
property): its ``ξ`` block is the plain design's ``S`` (the gain on the vehicle states does
not depend on the disturbance model), the coupling block solves the Sylvester equation
``(A − Bw K)ᵀ S₁₂ + S₁₂ A_s + S F = 0`` (:func:`scipy.linalg.solve_sylvester`), the road
gain is ``K_s = R⁻¹ Bwᵀ S₁₂`` and the road block solves the Lyapunov equation
``A_sᵀ S₂₂ + S₂₂ A_s + Fᵀ S₁₂ + S₁₂ᵀ F − K_sᵀ R K_s = 0``. The H2 cost (the mean of the
weighted outputs² on that road) is ``J = tr(B_nᵀ S_a B_n W)``, ``B_n = [G; B_s]``.

Preview: the filter sits ``horizon_m`` ahead of each track's leading wheel, and a delay chain
of ``horizon_m / v`` carries its output to that wheel, a further one of ``wheelbase / v`` to
the rear wheel (``wheelbase=True``: the rear axle knows the front road). The controller reads
every chain state: the finite-dimensional LQ preview on the delay chain. Without the wheelbase
link (``preview=None``, or ``wheelbase=False``) every wheel has a road filter of its own, as
if the tracks were independent.

Road invariance: the vehicle part still acts on ``ξ``, but the road-state gain reads the
filter and chain states, which are road elevations (the filter's output is its state): on a
hill held longer than the filter's time constant ``1/(2π n_min v)`` the filter model expects
the road to come back down, and ``K_s s`` is a persistent force (2.75 kN/m of elevation for
the quarter car of the tests at ``n_min`` = 0.011 cycles/m and 20 m/s). That is the road
model's low-frequency cut, not a defect of the solution; the force falls with the corner
(about in proportion: 289 N/m at ``n_min`` = 0.001, 29 N/m at 1e-4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ridelab.errors import ControlError, parameter_error
from ridelab.road import ISO8608Road, shaping_filter
from ridelab.spectral.lyapunov import default_pade_sections, pade_cascade
from ridelab.spectral.roads import FilteredISORoad
from ridelab.threads import one_blas_thread, with_one_blas_thread

__all__ = [
    "Preview",
    "RoadModel",
    "ClosedLoopSystem",
    "as_preview",
    "road_model",
    "full_information",
    "FullInformation",
    "closed_loop",
]

#: default order of each Padé section of a preview chain
DEFAULT_PREVIEW_ORDER = 4


@dataclass(frozen=True)
class Preview:
    """What the controller knows of the road ahead (see the module docstring).

    Parameters
    ----------
    horizon_m : float
        Look-ahead distance ahead of each track's leading wheel, m (>= 0): the road is known
        ``horizon_m`` ahead (a look-ahead sensor).
    wheelbase : bool
        True: the rear wheels see their track's front road delayed by the wheelbase over the
        speed, and the controller knows it (wheelbase preview). False: every wheel has a road
        filter of its own (independent tracks).
    pade_order : int
        Order of each Padé section of a delay chain (>= 1).
    sections : int or None
        Padé sections per delay; None: :func:`ridelab.spectral.default_pade_sections`
        (each section covers ``ω τ/N <= order/2`` up to twice the fastest vehicle mode).
    """

    horizon_m: float = 0.0
    wheelbase: bool = True
    pade_order: int = DEFAULT_PREVIEW_ORDER
    sections: int | None = None

    def __post_init__(self) -> None:
        h = self.horizon_m
        if isinstance(h, bool) or not isinstance(h, (int, float)) or not math.isfinite(h) or h < 0:
            raise parameter_error("preview.horizon_m", h, "must be a finite number >= 0 (m)")
        if not isinstance(self.wheelbase, bool):
            raise parameter_error("preview.wheelbase", self.wheelbase, "must be True or False")
        for name, low in (("pade_order", 1), ("sections", 1)):
            v = getattr(self, name)
            if name == "sections" and v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise parameter_error(f"preview.{name}", v, f"must be an int >= {low}")


def as_preview(preview) -> Preview | None:
    """``preview`` as a :class:`Preview`: None stays None, a number is a horizon in m.

    Parameters
    ----------
    preview : Preview, float or None
        The preview asked for (a number: the look-ahead horizon, m, with wheelbase preview).
    """
    if preview is None or isinstance(preview, Preview):
        return preview
    if isinstance(preview, (int, float)) and not isinstance(preview, bool):
        return Preview(horizon_m=float(preview))
    raise parameter_error(
        "preview", preview, "must be None, a look-ahead horizon in m, or a Preview(...)"
    )


@dataclass(frozen=True)
class RoadModel:
    """The road under the wheels as a linear system driven by white noise.

    ``ṡ = A s + B n``, ``E[n(t) n(t + τ)ᵀ] = W δ(τ)``; the elevation under wheel ``j`` is
    ``r_j = (C s)_j`` (m), its rate ``ṙ = C A s + C B n``.

    Attributes
    ----------
    A : ndarray, shape (n_s, n_s)
        State matrix, 1/s (Hurwitz).
    B : ndarray, shape (n_s, n_tracks)
        Noise input.
    C : ndarray, shape (n_road, n_s)
        Elevation under each wheel per state (m per state unit).
    W : ndarray, shape (n_tracks, n_tracks)
        Noise intensity (two-sided PSD per Hz).
    state_names : tuple of str
        ``"road_filter[<wheel>]"`` (the filter of a group led by that wheel, at the look-ahead
        point) and ``"delay[<wheel>].<k>"`` (the chain that ends under that wheel).
    delays : tuple of (str, float, int)
        Each delay chain: the wheel it ends under, its delay (s) and its Padé sections.
    pade_order : int
        Order of each Padé section.
    description : str
        The shaping filter used.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    W: np.ndarray
    state_names: tuple[str, ...]
    delays: tuple[tuple[str, float, int], ...] = ()
    pade_order: int = DEFAULT_PREVIEW_ORDER
    description: str = ""


def _filter(road, speed: float):
    if isinstance(road, FilteredISORoad):
        return shaping_filter(road.as_iso(), speed, n_cut=road.n_cut)
    if isinstance(road, ISO8608Road) and road.w == 2.0 and road.n_min > 0:
        return shaping_filter(road, speed)
    raise ControlError(
        f"road = {road!r}: a full-information design needs a road with a stable rational "
        "shaping filter: an ISO 8608 road with w = 2 and n_min > 0 (rl.road.iso8608(...)) or "
        "ridelab.spectral.filtered_iso8608(...)"
    )


def road_model(
    road,
    *,
    speed: float,
    offsets: np.ndarray,
    tracks: np.ndarray,
    road_names: tuple[str, ...],
    preview: Preview | None,
    A_vehicle: np.ndarray,
) -> RoadModel:
    """The road model of a design (module docstring).

    Parameters
    ----------
    road : SpectralRoad
        ISO 8608 (w = 2, n_min > 0: filter corner at ``n_min``) or a filtered ISO road.
    speed : float
        Vehicle speed, m/s (> 0).
    offsets : ndarray, shape (n_road,)
        Distance of each wheel behind the first one, m.
    tracks : ndarray of int, shape (n_road,)
        Track of each wheel.
    road_names : tuple of str
        Names of the wheels' road inputs.
    preview : Preview or None
        The preview (None: each wheel has a filter of its own, no look-ahead).
    A_vehicle : ndarray
        The vehicle's state matrix (its fastest mode sets the default number of sections).
    """
    if not (isinstance(speed, (int, float)) and speed > 0):
        raise parameter_error("speed", speed, "must be > 0 (m/s) for a road filter design")
    flt = _filter(road, float(speed))
    p = preview or Preview(wheelbase=False)
    offsets = np.asarray(offsets, float)
    tracks = np.asarray(tracks, np.int64)
    if p.wheelbase:
        groups = [np.flatnonzero(tracks == t) for t in sorted(set(tracks.tolist()))]
    else:
        groups = [np.array([j]) for j in range(offsets.size)]
    names: list[str] = []
    C: list[np.ndarray] = [np.zeros(0)] * offsets.size
    delays = []
    n = 0
    # (first state, state block, its input from the states before it, its noise column or -1)
    blocks: list[tuple[int, np.ndarray, np.ndarray, int]] = []
    for g, wheels in enumerate(groups):
        wheels = wheels[np.argsort(offsets[wheels], kind="stable")]
        lead = road_names[wheels[0]]
        start = n
        blocks.append((start, flt.A, np.zeros((flt.A.shape[0], 0)), g))
        names.append(f"road_filter[{lead}]")
        n += flt.A.shape[0]
        here = np.zeros(n)
        here[start : start + flt.A.shape[0]] = flt.C[0]  # elevation at the look-ahead point
        point = offsets[wheels[0]] - p.horizon_m
        for j in wheels:
            tau = (offsets[j] - point) / speed
            if tau > 0:
                nsec = p.sections or default_pade_sections(tau, A_vehicle, order=p.pade_order)
                ch = pade_cascade(float(tau), int(p.pade_order), int(nsec))
                m = ch.A.shape[0]
                blocks.append((n, ch.A, ch.B @ here[None, :], -1))
                names += [f"delay[{road_names[j]}].{k}" for k in range(m)]
                new = np.zeros(n + m)
                new[:n] = ch.D[0, 0] * here
                new[n:] = ch.C[0]
                here = new
                n += m
                delays.append((road_names[j], float(tau), int(nsec)))
            C[j] = here
            point = offsets[j]
    A = np.zeros((n, n))
    B = np.zeros((n, len(groups)))
    for start, a, coupling, col in blocks:
        m = a.shape[0]
        A[start : start + m, start : start + m] = a
        A[start : start + m, : coupling.shape[1]] += coupling
        if col >= 0:
            B[start : start + m, col] = flt.B[:, 0]
    Cr = np.zeros((offsets.size, n))
    for row, c in enumerate(C):
        Cr[row, : c.size] = c
    return RoadModel(
        A=A,
        B=B,
        C=Cr,
        W=flt.intensity * np.eye(len(groups)),
        state_names=tuple(names),
        delays=tuple(delays),
        pade_order=int(p.pade_order),
        description=flt.description,
    )


@dataclass(frozen=True)
class ClosedLoopSystem:
    """The closed loop of a full-information design on its road model, driven by white noise.

    ``Ẋ = A X + B n`` with ``X = [ξ, s]`` (vehicle design coordinates, then road states),
    ``E[n(t) n(t + τ)ᵀ] = W δ(τ)``; the weighted outputs give the cost integrand ``Xᵀ Q X``.

    Attributes
    ----------
    A : ndarray, shape (n_a, n_a)
        Closed-loop state matrix, 1/s.
    B : ndarray, shape (n_a, n_tracks)
        Noise input.
    W : ndarray, shape (n_tracks, n_tracks)
        Noise intensity (two-sided PSD per Hz).
    Q : ndarray, shape (n_a, n_a)
        Cost weight of the closed loop (``[I; −K_a]ᵀ [[Q, N], [Nᵀ, R]] [I; −K_a]``).
    K : ndarray, shape (n_actuators, n_a)
        The whole gain ``K_a = [K, K_s]`` (command ``w = −K_a X``), N per state unit.
    state_names : tuple of str
        Names of ``X``.
    """

    A: np.ndarray
    B: np.ndarray
    W: np.ndarray
    Q: np.ndarray = field(repr=False)
    K: np.ndarray = field(repr=False)
    state_names: tuple[str, ...] = ()

    def covariance(self) -> np.ndarray:
        """Stationary covariance of ``X`` (:func:`scipy.linalg.solve_continuous_lyapunov`)."""
        from scipy.linalg import solve_continuous_lyapunov

        with one_blas_thread():  # small matrices: threaded BLAS is slower
            X = solve_continuous_lyapunov(self.A, -self.B @ self.W @ self.B.T)
        return 0.5 * (X + X.T)

    def h2_cost(self) -> float:
        """The mean cost ``E[yᵀ W_y y + wᵀ R_w w] = tr(Q X)`` from the Lyapunov solution,
        units of the weighted outputs²."""
        return float(np.trace(self.Q @ self.covariance()))


@dataclass(frozen=True)
class FullInformation:
    """The road part of a full-information design (module docstring)."""

    K_road: np.ndarray
    riccati: np.ndarray
    cost: float
    plain_cost: float


@with_one_blas_thread
def full_information(A, Bw, E, Q, R, N, K, S, road: RoadModel) -> FullInformation:
    """The road gain, augmented Riccati solution and H2 costs (module docstring).

    Parameters
    ----------
    A, Bw, E : ndarray
        Plant of the design coordinates (:func:`ridelab.control.design_matrices`).
    Q, R, N : ndarray
        Cost weights of the plain design.
    K, S : ndarray
        The plain design's gain (N per state unit) and Riccati solution.
    road : RoadModel
        The road model.

    Returns
    -------
    FullInformation
        ``K_road`` (N per road-state unit), the augmented ``S_a``, the optimal cost ``J`` and
        the plain gain's cost on the same road (``J_plain − J = tr(B_sᵀ X B_s W) >= 0`` with
        ``A_sᵀ X + X A_s + K_sᵀ R K_s = 0``).
    """
    from scipy.linalg import solve_continuous_lyapunov, solve_sylvester

    lam = np.linalg.eigvals(road.A)
    if lam.size and not np.all(lam.real < 0):
        raise ControlError(
            f"the road model is not stable (eigenvalue {lam[np.argmax(lam.real)]:.4g} 1/s): "
            "a full-information design needs a road filter with a low-frequency cut"
        )
    F = E @ road.C @ road.A
    G = E @ road.C @ road.B
    Acl = A - Bw @ K
    S12 = solve_sylvester(Acl.T, road.A, -S @ F)
    Ks = np.linalg.solve(R, Bw.T @ S12)
    rhs = F.T @ S12 + S12.T @ F
    S22 = solve_continuous_lyapunov(road.A.T, -(rhs - Ks.T @ R @ Ks))
    S22 = 0.5 * (S22 + S22.T)
    Sa = np.block([[S, S12], [S12.T, S22]])
    Bn = np.vstack([G, road.B])
    cost = float(np.trace(Bn.T @ Sa @ Bn @ road.W))
    X = solve_continuous_lyapunov(road.A.T, -Ks.T @ R @ Ks)
    gap = float(np.trace(road.B.T @ X @ road.B @ road.W))
    return FullInformation(K_road=Ks, riccati=Sa, cost=cost, plain_cost=cost + gap)


def closed_loop(A, Bw, E, Q, R, N, K, K_road, road: RoadModel, names) -> ClosedLoopSystem:
    """The closed loop ``[ξ, s]`` of a gain ``[K, K_road]`` on the road model.

    Parameters
    ----------
    A, Bw, E : ndarray
        Plant of the design coordinates.
    Q, R, N : ndarray
        Cost weights.
    K, K_road : ndarray
        Gains on the vehicle and the road states, N per state unit.
    road : RoadModel
        The road model.
    names : tuple of str
        Names of ``ξ``.
    """
    ns = road.A.shape[0]
    F = E @ road.C @ road.A
    Aa = np.block([[A, F], [np.zeros((ns, A.shape[0])), road.A]])
    Ba = np.vstack([Bw, np.zeros((ns, Bw.shape[1]))])
    Ka = np.hstack([K, K_road])
    Na = np.vstack([N, np.zeros((ns, N.shape[1]))])
    Qa = np.zeros_like(Aa)
    Qa[: A.shape[0], : A.shape[0]] = Q
    Qcl = Qa - Na @ Ka - Ka.T @ Na.T + Ka.T @ R @ Ka
    return ClosedLoopSystem(
        A=Aa - Ba @ Ka,
        B=np.vstack([E @ road.C @ road.B, road.B]),
        W=road.W,
        Q=0.5 * (Qcl + Qcl.T),
        K=Ka,
        state_names=(*names, *road.state_names),
    )
