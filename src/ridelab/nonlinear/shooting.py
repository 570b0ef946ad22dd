"""Shooting: Newton on ``x(T; x₀) − x₀ = 0`` with the compiled kernel and its monodromy
matrix — the second, independent method for every harmonic-balance orbit.

The orbit over ``T = k/f`` is integrated by the kernel's RK4 (the forcing sampled at the RK4
nodes, its clock restarted every forcing period) and the Jacobian ``Φ − I`` comes from the
variational equation integrated beside it (:meth:`ridelab.kernels.Kernel.monodromy`). At a
converged orbit ``Φ`` is the monodromy matrix, so the Floquet multipliers come for free. The
residual is ``max_i |x_i(T) − x_i(0)| / a_i`` with ``a_i`` the oscillation amplitude of state
``i`` (the norm of its harmonics ≥ 1 over the orbit; at least 1e-3 of the largest), so that
positions, rates and internal states count alike. The result's Fourier coefficients are the
DFT of the ``k·steps`` RK4 states of one orbit, truncated to ``harmonics``.

The derivative with respect to the continuation parameter is a central difference of two
orbit integrations (no primitive with respect to the forcing frequency is needed).
"""

from __future__ import annotations

import numpy as np

from ridelab import validation as V
from ridelab.errors import ConvergenceError
from ridelab.model.system import assemble, check_model
from ridelab.nonlinear.aft import Forcing, check_harmonics, fourier_basis, resample
from ridelab.nonlinear.forcing import Excitation, excitation_of, period_samples
from ridelab.nonlinear.problem import (
    DEFAULT_TOL,
    TRANSIENT_PERIODS,
    PeriodicProblem,
    PointData,
    check_orbit,
    solve_from,
    time_domain_coefficients,
)
from ridelab.nonlinear.stability import _sorted, default_steps
from ridelab.threads import with_one_blas_thread

__all__ = ["shooting", "ShootingProblem"]


class ShootingProblem(PeriodicProblem):
    """Shooting as a continuation problem: ``u = x(0)``, ``R = x(T) − x(0)``.

    Parameters
    ----------
    at : callable
        ``p -> Forcing``.
    p0 : float
        A parameter value (sizes the problem).
    subharmonic : int
        Orbit period in forcing periods.
    outputs : tuple of str
        Outputs to record.
    floquet_steps : int or None
        Unused (the shooting steps give the monodromy); kept for the common interface.
    harmonics : int
        Harmonics kept in the orbit's Fourier coefficients.
    steps : int or None
        RK4 steps per forcing period (None: ``|λ|_max·h <= 0.02``, at least 200).
    """

    method = "shooting"

    def __init__(self, at, p0, subharmonic=1, outputs=None, floquet_steps=None, harmonics=16,
                 *, steps=None) -> None:  # fmt: skip
        super().__init__(at, subharmonic, outputs, floquet_steps)
        self.H = harmonics
        self.steps_fixed = steps
        self.nx = at(p0).system.n_x
        self.n = self.nx
        self._memo: dict = {}

    # --- integration, memoized per (u, p) ---------------------------------------------------
    def _setup(self, p):
        forcing = self.at(p)
        f = forcing.frequency_hz
        steps = self.steps_fixed or default_steps(forcing.system, f)
        return forcing, steps, period_samples(forcing.system, forcing.excitation, f, steps)

    def orbit(self, u, p, outputs=None):
        """One orbit period from ``u``: ``(status, x(T), X, Y)``, the samples ``X`` of shape
        (k·steps, n_x) and the outputs ``Y`` of shape (k·steps, n_out)."""
        forcing, steps, (R, RD, L) = self._setup(p)
        k = forcing.system.kernel
        st, _, _, X, Y, _, xl = k.periodic(
            np.asarray(u, float), self.k, steps, 1.0 / forcing.frequency_hz, R, RD, L,
            record_from=0, outputs=outputs,
        )  # fmt: skip
        return st, xl, X, Y.T

    def _amp(self, X):
        b = fourier_basis(min(self.H, (X.shape[0] - 1) // 2), X.shape[0])
        C = b.P @ X
        return np.sqrt(np.sum(C[1:] ** 2, axis=0))

    def _scale(self, amp):
        return np.maximum(amp, max(1e-3 * float(amp.max(initial=0.0)), 1e-12))

    def residual(self, u, p):
        st, xT, X, _ = self.orbit(u, p)
        if st != 0:
            return np.full(self.n, np.inf), False
        self._memo[(p, "amp")] = self._amp(X)
        return xT - np.asarray(u, float), True

    def linearize(self, u, p):
        forcing, steps, (R, RD, L) = self._setup(p)
        from ridelab.nonlinear.stability import monodromy

        st, xT, Phi = monodromy(forcing, u, self.k, steps)
        if st != 0:
            return np.full(self.n, np.inf), np.eye(self.n), False
        st2, _, X, _ = self.orbit(u, p)
        self._memo[(p, "amp")] = self._amp(X)
        return xT - np.asarray(u, float), Phi - np.eye(self.n), True

    def relative(self, R, u, p):
        amp = self._memo.get((p, "amp"))
        if amp is None:
            _, _, X, _ = self.orbit(u, p)
            amp = self._amp(X)
        if len(self._memo) > 16:
            self._memo.clear()
        return float(np.max(np.abs(R) / self._scale(amp)))

    def state_of(self, u, p):
        _, _, X, _ = self.orbit(u, p)
        return self._amp(X)

    def direction_scale(self, du):
        return np.abs(np.asarray(du, float))

    def expand(self, s):
        return np.asarray(s, float)

    def guess(self, p):
        return self.at(p).system.x_static.copy()

    def from_coefficients(self, C, p=None):
        C = np.asarray(C, float)
        return C[0] + C[1::2].sum(axis=0)

    def from_orbit(self, orbit):
        return np.array(orbit.x0, float)

    def doubling_direction(self, bifurcation, p):
        """The half-period orbit's state and the real eigenvector of its multiplier nearest
        −1 (the period-2 Jacobian ``Φ² − I`` is singular along it)."""
        from ridelab.nonlinear.stability import monodromy

        u = np.array(bifurcation.state, float)
        st, _, Phi = monodromy(self.at(p), u, self.k // 2, self._setup(p)[1])
        w, V_ = np.linalg.eig(Phi)
        i = int(np.argmin(np.abs(w + 1.0)))
        return u, np.real(V_[:, i])

    def point(self, u, p, iterations, converged, R_u=None, *, hill=True, stability=True):
        forcing, steps, _ = self._setup(p)
        system = forcing.system
        names = system.outputs(self.outputs)
        st, xT, X, Y = self.orbit(u, p, outputs=names)
        M = X.shape[0]
        b = fourier_basis(min(self.H, (M - 1) // 2), M)
        C = b.P @ X
        Cy = b.P @ Y
        if b.H < self.H:
            C, Cy = resample(C, self.H), resample(Cy, self.H)
        amp = np.sqrt(np.sum(C[1:] ** 2, axis=0))
        res = float(np.max(np.abs(xT - u) / self._scale(amp))) if st == 0 else np.inf
        mu = np.zeros(0, complex)
        fst = st
        if stability and st == 0:
            if R_u is not None and converged:
                mu = _sorted(np.linalg.eigvals(R_u + np.eye(self.n)))
            else:
                from ridelab.nonlinear.stability import floquet

                fst, mu, _ = floquet(forcing, u, self.k, steps)
        T = self.k / forcing.frequency_hz
        t = np.arange(M) * T / M
        return PointData(
            u=np.array(u, float), p=float(p), x0=np.array(u, float), coefficients=C,
            output_coefficients=Cy, t=t, states=X, output_values=Y, residual=res,
            iterations=int(iterations), converged=bool(converged), floquet=mu,
            floquet_status=int(fst), hill=np.zeros(0, complex), return_error=res,
            disagreement=float("nan"),
        )  # fmt: skip


@with_one_blas_thread
def shooting(
    model,
    frequency_hz: float,
    amplitude: float | None = None,
    *,
    excitation: Excitation | None = None,
    subharmonic: int = 1,
    speed: float = 0.0,
    initial_state=None,
    initial_guess=None,
    harmonics: int = 16,
    steps: int | None = None,
    outputs=None,
    tol: float = DEFAULT_TOL,
    max_iter: int = 30,
    raise_on_failure: bool = True,
):
    """The periodic response by shooting (module docstring), with its Floquet multipliers.

    Parameters
    ----------
    model : VehicleModel
        The model.
    frequency_hz : float
        Forcing frequency, Hz (> 0).
    amplitude : float, optional
        Road amplitude, m (or give ``excitation``).
    excitation : HarmonicRoad or HarmonicForce, optional
        The excitation.
    subharmonic : int
        Orbit period in forcing periods.
    speed : float
        Vehicle speed, m/s.
    initial_state : mapping or array, optional
        Start Newton from the state after 300 periods from this state (default: from the
        static equilibrium, then from that time-domain run).
    initial_guess : PeriodicOrbit, optional
        Start from this orbit's ``x0`` (e.g. a harmonic-balance orbit).
    harmonics : int
        Harmonics kept in the result's Fourier coefficients.
    steps : int, optional
        RK4 steps per forcing period (default ``|λ|_max·h <= 0.02``, at least 200).
    outputs : sequence of str, optional
        Outputs to record.
    tol : float
        Converged when ``max_i |x_i(T) − x_i(0)| / a_i <= tol``, -.
    max_iter : int
        Newton iterations per start.
    raise_on_failure : bool
        Raise :class:`~ridelab.errors.ConvergenceError` when Newton fails (default).

    Returns
    -------
    PeriodicOrbit
        ``method = "shooting"``; ``t`` and ``states`` are the RK4 states of one orbit.
    """
    from ridelab.results.orbit import PeriodicOrbit

    check_model(model)
    f = V.real("frequency_hz", frequency_hz, "Hz", "positive")
    exc = excitation_of(excitation, amplitude)
    H, _ = check_harmonics(harmonics, None)
    k = V.integer("subharmonic", subharmonic, minimum=1)
    if steps is not None:
        steps = V.integer("steps", steps, minimum=4)
    system = assemble(model, speed=speed, require_stable=False)
    forcing = Forcing(system, exc, f)
    pb = ShootingProblem(lambda p: forcing, f, k, system.outputs(outputs), None, H, steps=steps)
    starts = []
    if initial_guess is not None:
        check_orbit("initial_guess", initial_guess)
        starts.append(("initial_guess", lambda: pb.from_orbit(initial_guess)))
    x_start = system.initial_state(initial_state)
    if initial_state is None:
        starts.append(("static equilibrium", lambda: x_start.copy()))

    def td():
        C, st = time_domain_coefficients(forcing, x_start, k, 1, periods=TRANSIENT_PERIODS,
                                         steps=steps)  # fmt: skip
        return None if C is None else pb.from_coefficients(C)

    starts.append(("time domain", td))
    best, tried = solve_from(pb, starts, f, tol=tol, max_iter=max_iter)
    if best is None or (not best[3] and raise_on_failure):
        raise ConvergenceError(
            f"shooting at frequency_hz = {f!r}: Newton did not reach tol = {tol:g} "
            f"({'; '.join(tried)}); try initial_state=… or initial_guess=…"
        )
    u, r, it, ok, Ju = best
    _, Ju, _ = pb.linearize(u, f)
    pt = pb.point(u, f, it, ok, Ju)
    return PeriodicOrbit.from_point(pt, system=system, forcing=forcing, subharmonic=k,
                                    harmonics=H, method="shooting",
                                    outputs=pb.outputs)  # fmt: skip
