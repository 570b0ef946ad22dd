"""Quasi-periodic responses by two-frequency harmonic balance: the invariant torus of a forced
self-excited model (:func:`quasi_periodic`) and its convergence in the harmonics
(:func:`quasi_periodic_convergence`).

A quasi-periodic steady state has two incommensurate base frequencies: the forcing one ``f₁``
(fixed) and a self-excited one ``f₂`` (e.g. the limit cycle of seed 002's van der Pol damper
below its Neimark–Sacker point). Its state is ``x(t) = X(ω₁t, ω₂t)`` with ``X`` a function on
the torus ``(θ₁, θ₂) ∈ [0, 2π)²`` written in the two-frequency Fourier basis of
:mod:`ridelab.nonlinear.torus` (wave vectors ``(k₁, k₂)`` of a box ``|k₁| <= H₁``,
``|k₂| <= H₂`` by default, or a diamond). The road input depends on ``θ₁`` only. The unknowns
are the torus coefficients ``C`` and ``ω₂``; the equations are the Galerkin residual of the
AFT on the ``N₁ × N₂`` grid (the compiled kernel evaluates all samples in one call) and one
phase condition fixing the free origin of ``θ₂``: the sine coefficient of ``k = (0, 1)`` of
the state with the largest ``(0, 1)`` amplitude (the *phase state*) is zero::

    (ω₁ D₁ + ω₂ D₂) C − P f(G C) = 0,        b_{(0,1), phase state} = 0

solved by the damped Newton method of :func:`ridelab.nonlinear.problem.newton` with the
bordered Jacobian ``[[∂R/∂C, D₂C], [e_phaseᵀ, 0]]`` (the Galerkin matrix of the kernel's
sampled tangents, :meth:`ridelab.kernels.Kernel.jacobian`).

First guess: an RK4 run of the compiled kernel (transient, then recorded forcing periods,
from the static equilibrium or ``initial_state``); ``f₂`` is the largest off-harmonic peak of
its Hann-windowed spectrum (:func:`ridelab.results.quasi_periodic.second_frequency`), refined
with the torus coefficients by variable projection (the least-squares fit of the record onto
the torus basis at ``θ = (ω₁t, ω₂t)``, minimized over ``ω₂`` within one FFT bin,
:func:`scipy.optimize.minimize_scalar`). A torus the time-domain run reaches is attracting;
its transverse Lyapunov exponents are :func:`ridelab.nonlinear.torus_stability`
(``orbit.stability()``), and :func:`ridelab.nonlinear.continue_torus` follows it over a
parameter (also unstable tori, from a Neimark–Sacker point or by Newton from
``initial_guess``).

The second base frequency is defined only up to the generators of the same torus: ``f₂`` and
``|k₁f₁ ± f₂|`` describe one motion. The solver takes the strongest off-harmonic line as
``k = (0, 1)``; near a low-order resonance (``f₁ ≈ 2f₂``: the lines ``f₂`` and ``f₁ − f₂``
nearly coincide) either may be chosen, and a truncation set centred on the weaker one needs
more harmonics. The Newton residual is zero at every converged ``(H₁, H₂)``: the truncation
error is :attr:`~ridelab.results.quasi_periodic.QuasiPeriodicOrbit.defect` (the ODE defect
of the series on a finer grid), which :func:`quasi_periodic_convergence` follows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from pydantic import Field

from ridelab import validation as V
from ridelab.errors import ConvergenceError, ParameterTypeError
from ridelab.model.system import assemble, check_model
from ridelab.nonlinear.aft import Forcing
from ridelab.nonlinear.forcing import Excitation, excitation_of, period_samples
from ridelab.nonlinear.problem import DEFAULT_TOL, newton
from ridelab.nonlinear.torus import TorusAFT, TorusBasis, check_torus_harmonics, torus_basis
from ridelab.options import Options, options_of
from ridelab.threads import with_one_blas_thread

__all__ = ["quasi_periodic", "quasi_periodic_convergence", "QuasiPeriodicOptions",
           "TorusProblem", "TorusContext"]  # fmt: skip


@dataclass(frozen=True)
class TorusContext:
    """What a :class:`~ridelab.results.quasi_periodic.QuasiPeriodicOrbit` keeps of its solve
    to be analysed further (:func:`~ridelab.nonlinear.torus_stability`,
    :func:`~ridelab.nonlinear.continue_torus`): the model, the excitation object and the
    speed (m/s)."""

    model: Any
    excitation: Any
    speed: float

    def stability(self, orbit, **kwargs):
        """:func:`ridelab.nonlinear.torus_stability.torus_stability` of ``orbit``."""
        from ridelab.nonlinear.torus_stability import torus_stability

        return torus_stability(orbit, **kwargs)


class QuasiPeriodicOptions(Options):
    """Numerical settings of one quasi-periodic torus (:func:`quasi_periodic`).

    Parameters
    ----------
    n_time : tuple of int, optional
        Torus grid ``(N₁, N₂)``, - (``N_i > 2H_i``; None: the smallest powers of two > 4H).
    truncation : str
        ``"box"`` (``|k₁| <= H₁, |k₂| <= H₂``) or ``"diamond"``
        (``|k₁|/H₁ + |k₂|/H₂ <= 1``).
    tol : float
        Converged when ``‖R‖ / ‖(ω₁D₁ + ω₂D₂) C‖ <= tol``, -.
    max_iter : int
        Newton iterations, -.
    transient_periods, record_periods : int
        Forcing periods of the first-guess RK4 run discarded and recorded, - (64 samples per
        recorded period).
    steps_per_period : int, optional
        RK4 steps per forcing period of that run, - (rounded up to a multiple of 64; None:
        ``|λ|_max·h <= 0.02``, >= 200).
    defect_refine : int
        Grid refinement of the defect check (:meth:`ridelab.nonlinear.torus.TorusAFT.defect`),
        -.
    """

    n_time: tuple[int, int] | None = Field(
        None, description="torus grid (N1, N2), N_i > 2 H_i; None: powers of two > 4 H_i, -"
    )
    truncation: Literal["box", "diamond"] = Field("box", description="wave-vector set")
    tol: float = Field(DEFAULT_TOL, gt=0, description="relative residual of convergence, -")
    max_iter: int = Field(40, ge=1, description="Newton iterations, -")
    transient_periods: int = Field(200, ge=0, description="first-guess periods discarded, -")
    record_periods: int = Field(200, ge=20, description="first-guess periods recorded, -")
    steps_per_period: int | None = Field(None, ge=16, description="RK4 steps per period, -")
    defect_refine: int = Field(2, ge=1, le=8, description="defect grid refinement, -")


class TorusProblem:
    """The bordered torus equations in ``u = [C.ravel(), ω₂]`` at a fixed forcing, solved by
    :func:`~ridelab.nonlinear.problem.newton` (``p`` is the forcing frequency, not varied
    here): the residual, Jacobian and scaled residual Newton reads
    (:class:`~ridelab.nonlinear.problem.NewtonProblem`); continued over a parameter by
    :class:`~ridelab.nonlinear.torus_continuation.TorusContinuationProblem`.

    Parameters
    ----------
    aft : TorusAFT
        The AFT equations.
    phase_state : int
        Index of the state whose ``(0, 1)`` sine coefficient is held at zero.
    """

    def __init__(self, aft: TorusAFT, phase_state: int) -> None:
        self.aft = aft
        self.basis = aft.basis
        self.nx = aft.n
        self.phase_state = int(phase_state)
        self.row = 2 * self.basis.index_of(0, 1)  # the b row of (0, 1)
        self.n = self.basis.m * self.nx + 1

    def split(self, u) -> tuple[np.ndarray, float]:
        """``(C, ω₂)`` of the unknowns."""
        u = np.asarray(u, float)
        return u[:-1].reshape(self.basis.m, self.nx), float(u[-1])

    def _phase(self, C, w2) -> float:
        return w2 * C[self.row, self.phase_state]  # a rate, like the other equations

    def residual(self, u, p=None):
        C, w2 = self.split(u)
        R, ok = self.aft.residual(C, w2)
        return np.append(R.ravel(), self._phase(C, w2)), ok

    def linearize(self, u, p=None):
        C, w2 = self.split(u)
        R, Ju, Jw, ok = self.aft.linearize(C, w2)
        n = self.n
        J = np.zeros((n, n))
        J[:-1, :-1] = Ju
        J[:-1, -1] = Jw
        J[-1, self.row * self.nx + self.phase_state] = w2
        J[-1, -1] = C[self.row, self.phase_state]
        return np.append(R.ravel(), self._phase(C, w2)), J, ok

    def relative(self, R, u, p=None) -> float:
        C, w2 = self.split(u)
        return float(np.linalg.norm(R)) / self.aft.scale(C, w2)


# --- first guess ------------------------------------------------------------------------------
#: recorded samples per forcing period of the first-guess run
_SAMPLES = 64


def _time_record(forcing: Forcing, x0, opts: QuasiPeriodicOptions):
    """``(t, X)``: the recorded periods of an RK4 run from ``x0`` (t from the record start,
    a whole number of forcing periods after the start, s)."""
    from ridelab.nonlinear.stability import default_steps

    s, f = forcing.system, forcing.frequency_hz
    steps = opts.steps_per_period or default_steps(s, f)
    steps = -(-steps // _SAMPLES) * _SAMPLES  # recorded samples uniform in time
    R, RD, L = period_samples(s, forcing.excitation, f, steps)
    n_tr, n_rec = opts.transient_periods, opts.record_periods
    every = steps // _SAMPLES
    st, k, _, X, _, _, _ = s.kernel.periodic(
        np.asarray(x0, float), n_tr + n_rec, steps, 1.0 / f, R, RD, L, record_from=n_tr,
        out_every=every,
    )  # fmt: skip
    if st != 0:
        raise ConvergenceError(
            f"quasi_periodic at frequency_hz = {f!r}: the first-guess RK4 run diverged in "
            f"forcing period {k} (kernel status {st}); try initial_state=… or another "
            "frequency/amplitude"
        )
    t = np.arange(X.shape[0]) / (_SAMPLES * f)
    return t, X


def _fit(basis: TorusBasis, t, X, w1, w2):
    """Least-squares torus coefficients of a record at ``θ = (ω₁t, ω₂t)``: ``(C, rss)``."""
    G = basis.synthesis(w1 * t, w2 * t)
    C, *_ = np.linalg.lstsq(G, X, rcond=None)
    return C, float(np.sum((X - G @ C) ** 2))


def first_guess(aft: TorusAFT, t, X) -> tuple[np.ndarray, float, int, float]:
    """``(C, ω₂, phase_state, f_peak)``: the torus fitted to a time record ``(t, X)``, the
    second frequency refined from the spectral peak ``f_peak`` (Hz), the phase state, and the
    coefficients rotated in ``θ₂`` so that the phase condition holds."""
    from scipy.optimize import minimize_scalar

    from ridelab.results.quasi_periodic import second_frequency

    f1 = aft.forcing.frequency_hz
    scale = np.maximum(X.std(axis=0), 1e-300)
    f_peak, a_peak, df, _ = second_frequency(t, X, f1)
    if not np.isfinite(f_peak) or a_peak <= _COLLAPSED:
        raise ConvergenceError(
            f"quasi_periodic at frequency_hz = {f1!r}: the time-domain response has no line "
            "off the harmonics of the forcing (it is periodic, not quasi-periodic); try "
            "initial_state=…, or rl.harmonic_balance for the periodic orbit"
        )
    w1, basis = aft.omega1, aft.basis
    Xs = X / scale
    w_lo, w_hi = 2 * np.pi * (f_peak - df), 2 * np.pi * (f_peak + df)
    res = minimize_scalar(lambda w: _fit(basis, t, Xs, w1, w)[1], bounds=(w_lo, w_hi),
                          method="bounded", options={"xatol": 1e-9 * w_hi})  # fmt: skip
    w2 = float(res.x)
    C, _ = _fit(basis, t, X, w1, w2)
    j = basis.index_of(0, 1)
    amp = np.hypot(C[2 * j - 1], C[2 * j]) / scale
    ps = int(np.argmax(amp))
    phi = -np.angle(C[2 * j - 1, ps] - 1j * C[2 * j, ps])
    return basis.shift_theta2(C, phi), w2, ps, f_peak


#: a torus whose lines with k₂ ≠ 0 hold less than this fraction of the motion is a periodic orbit
_COLLAPSED = 1e-6


def _self_excited_fraction(basis: TorusBasis, C) -> float:
    """The largest over the states of the RMS of the lines with ``k₂ ≠ 0`` over the RMS of
    every line, -: 0 on a periodic orbit (where ``ω₂`` is undetermined)."""
    amp = basis.amplitudes(C)[1:]
    on = basis.k[1:, 1] != 0
    tot = np.sqrt(np.sum(amp**2, axis=0))
    part = np.sqrt(np.sum(amp[on] ** 2, axis=0))
    return float(np.max(part / np.maximum(tot, 1e-300)))


# --- public entry points ----------------------------------------------------------------------
@with_one_blas_thread
def quasi_periodic(
    model,
    frequency_hz: float,
    amplitude: float | None = None,
    *,
    harmonics=(4, 4),
    excitation: Excitation | None = None,
    speed: float = 0.0,
    initial_state=None,
    initial_guess=None,
    outputs=None,
    options: QuasiPeriodicOptions | dict | None = None,
    raise_on_failure: bool = True,
):
    """The quasi-periodic response of a forced self-excited model: its invariant torus by
    two-frequency harmonic balance (AFT on the torus grid, module docstring).

    Parameters
    ----------
    model : VehicleModel
        The model (assembled at ``speed`` about its static equilibrium).
    frequency_hz : float
        Forcing frequency f₁, Hz (> 0).
    amplitude : float, optional
        Road amplitude A, m (``r_j = A·sin(2πf₁(t − τ_j))``); give it or ``excitation``.
    harmonics : pair of int
        ``(H₁, H₂)``: harmonics of the forcing and of the self-excited frequency (each >= 1).
    excitation : HarmonicRoad or HarmonicForce, optional
        The excitation instead of ``amplitude``.
    speed : float
        Vehicle speed, m/s (wheel delays).
    initial_state : mapping or array, optional
        Start the first-guess RK4 run from this state (default the static equilibrium).
    initial_guess : QuasiPeriodicOrbit, optional
        Start Newton from this torus instead (its coefficients moved to ``harmonics``).
    outputs : sequence of str, optional
        Outputs to record (default all of the model).
    options : QuasiPeriodicOptions or dict, optional
        Numerical settings (:class:`QuasiPeriodicOptions`).
    raise_on_failure : bool
        Raise :class:`~ridelab.errors.ConvergenceError` when Newton fails (default); else
        return the last iterate with ``converged = False``.

    Returns
    -------
    QuasiPeriodicOrbit
        ``frequencies_hz`` ``(f₁, f₂)``, the coefficients and ``amplitudes`` on the
        ``(k₁, k₂)`` grid, ``residual`` and ``defect``, ``evaluate(t)``.

    Raises
    ------
    ParameterError, ParameterTypeError
        Bad arguments (named).
    ConvergenceError
        The first-guess run diverged or Newton did not converge.

    Examples
    --------
    >>> import ridelab as rl
    >>> qc = rl.preset("bifurcation-quarter-car")
    >>> qp = rl.nonlinear.quasi_periodic(qc, 3.5, 0.01, harmonics=(3, 3))
    >>> round(qp.frequencies_hz[1], 2)
    3.97
    """
    from ridelab.results.quasi_periodic import QuasiPeriodicOrbit

    check_model(model)
    f = V.real("frequency_hz", frequency_hz, "Hz", "positive")
    exc = excitation_of(excitation, amplitude)
    opts = options_of(QuasiPeriodicOptions, options, name="options")
    H, N = check_torus_harmonics(harmonics, opts.n_time)
    system = assemble(model, speed=speed, require_stable=False)
    forcing = Forcing(system, exc, f)
    aft = TorusAFT(forcing, torus_basis(H, N, opts.truncation))
    names = system.outputs(outputs)
    if initial_guess is not None:
        if not isinstance(initial_guess, QuasiPeriodicOrbit):
            raise ParameterTypeError(
                f"initial_guess = {V.short(initial_guess)!r} ({type(initial_guess).__name__}): "
                "expected a QuasiPeriodicOrbit (an rl.nonlinear.quasi_periodic result)"
            )
        C0 = aft.basis.resample(np.asarray(initial_guess.coefficients), initial_guess.wave_numbers)
        w2, ps = 2 * np.pi * initial_guess.frequencies_hz[1], initial_guess.phase_state
        f_peak = initial_guess.spectral_estimate_hz
    else:
        t, X = _time_record(forcing, system.initial_state(initial_state), opts)
        C0, w2, ps, f_peak = first_guess(aft, t, X)
    problem = TorusProblem(aft, ps)
    u, r, it, ok, _ = newton(problem, np.append(C0.ravel(), w2), f, tol=opts.tol,
                             max_iter=opts.max_iter)  # fmt: skip
    C, w2 = problem.split(u)
    torus_part = _self_excited_fraction(aft.basis, C)
    if ok and torus_part < _COLLAPSED:
        ok = False
        if raise_on_failure:
            raise ConvergenceError(
                f"quasi_periodic at frequency_hz = {f!r}: Newton converged to a periodic orbit "
                f"(the lines with k2 != 0 hold a fraction {torus_part:.2g} of the motion), not "
                "a torus; check with rl.periodic_response that the response is quasi-periodic "
                "there, or try initial_state=…"
            )
    if not ok and raise_on_failure:
        raise ConvergenceError(
            f"quasi_periodic at frequency_hz = {f!r}, harmonics = {H}: Newton reached a "
            f"relative residual {r:.3g} > tol = {opts.tol:g} after {it} iterations (second "
            f"frequency guess {f_peak:.6g} Hz); try other harmonics, initial_state=…, or check "
            "with rl.periodic_response that the response is quasi-periodic there"
        )
    Y = aft.signals(C, names)
    om = system.output_map(names)
    return QuasiPeriodicOrbit(
        frequencies_hz=(f, w2 / (2 * np.pi)), harmonics=H, truncation=opts.truncation,
        n_time=N, wave_numbers=aft.basis.k, state_names=system.state_names,
        state_units=system.state_units, coefficients=C, outputs=om.names,
        units={o: om.units[o] for o in om.names}, output_coefficients=aft.basis.P @ Y,
        residual=r, defect=aft.defect(C, w2, opts.defect_refine), converged=bool(ok),
        iterations=int(it), phase_state=ps, spectral_estimate_hz=float(f_peak),
        model_name=model.name, speed=system.speed, excitation=exc.describe(),
        context=TorusContext(model, exc, float(system.speed)),
    )  # fmt: skip


def quasi_periodic_convergence(model, frequency_hz: float, amplitude: float | None = None, *,
                               harmonics=((2, 2), (3, 3), (4, 4)), **kwargs):  # fmt: skip
    """The convergence of one torus in ``(H₁, H₂)``: solved with each pair in turn, each from
    the previous one.

    Parameters
    ----------
    model, frequency_hz, amplitude
        As :func:`quasi_periodic` (Hz, m).
    harmonics : sequence of pairs of int
        The ``(H₁, H₂)`` to try, growing.
    **kwargs
        Passed to :func:`quasi_periodic` (``excitation``, ``options``, ``initial_state`` …).

    Returns
    -------
    pandas.DataFrame
        One row per ``(H₁, H₂)`` (index ``"H1"``, ``"H2"``): ``unknowns``, ``residual`` (-,
        Newton's), ``defect`` (-, the ODE defect of the truncated series, which falls with
        the harmonics), ``f2_hz`` (Hz) and ``f2_change_hz`` (Hz, from the previous row).
    """
    import pandas as pd

    rows, guess = [], kwargs.pop("initial_guess", None)
    prev = np.nan
    for hh in harmonics:
        qp = quasi_periodic(model, frequency_hz, amplitude, harmonics=hh, initial_guess=guess,
                            **kwargs)  # fmt: skip
        f2 = qp.frequencies_hz[1]
        rows.append({"H1": qp.harmonics[0], "H2": qp.harmonics[1],
                     "unknowns": qp.coefficients.size + 1, "residual": qp.residual,
                     "defect": qp.defect, "f2_hz": f2, "f2_change_hz": abs(f2 - prev)})  # fmt: skip
        prev, guess = f2, qp
    return pd.DataFrame(rows).set_index(["H1", "H2"])
