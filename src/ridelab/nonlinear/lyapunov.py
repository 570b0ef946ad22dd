"""Lyapunov exponents of a periodically forced system.

A forced system ``ẋ = F(x, t)``, ``F(x, t + T) = F(x, t)``, is autonomous once the forcing
phase ``θ = 2πt/T`` is a state; that extra direction carries the exponent 0 exactly and is left
out here, which is the same as working on the stroboscopic map ``P: x(kT) ↦ x((k+1)T)``: the
exponents reported are ``(1/T)·`` those of ``P`` (1/s), the ``n_x`` non-trivial exponents of the
extended flow.

Tangent dynamics
----------------
The variational equation ``v̇ = J(x, t)·v`` is integrated by the same RK4 steps as the state,
with each stage's ``J·v`` a directional finite difference of the compiled right-hand side (the
elements' own laws, no second model) — :meth:`ridelab.kernels.Kernel.periodic` for the largest
exponent (one vector, renormalized every step: Benettin et al. 1980), and the monodromy matrix
of every period (:meth:`ridelab.kernels.Kernel.monodromy`, central differences) re-orthonormalized
by a QR factorization each period for the whole spectrum (Shimada & Nagashima 1979;
Benettin et al. 1980).

Non-smooth points. A tyre that lifts off (``lift_off=True``), a bump stop or an asymmetric
damper has a force that is continuous with a kink: the vector field is continuous and only its
Jacobian jumps. The tangent flow then needs no saltation (the saltation matrix of a continuous
vector field is the identity), so the exponents are those of the piecewise-smooth flow; the
finite difference across the kink takes the one-sided slope of the side ``x + ε·v`` lands on,
an ``O(ε)`` error on the steps that straddle it. Discontinuous forces (dry friction) would
need saltation matrices and are not modelled.

Confidence intervals: :mod:`ridelab.nonlinear.exponents` (a batch-means Student-t interval per
exponent over ``lle_batches`` blocks of the per-period log growths).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ridelab import validation as V
from ridelab.errors import IntegrationError
from ridelab.nonlinear.exponents import lle_estimate
from ridelab.nonlinear.forcing import HarmonicForce, HarmonicRoad
from ridelab.nonlinear.periodic import Problem, prepare
from ridelab.options import PeriodicOptions, moved_keywords, options_of
from ridelab.progress import Progress, Reporter, reporter

__all__ = ["lle_estimate", "lyapunov_spectrum", "LyapunovSpectrum", "DEFAULT_OPTIONS"]

#: the default settings of :func:`lyapunov_spectrum` (2000 periods averaged)
DEFAULT_OPTIONS = PeriodicOptions(record_periods=2000)


@dataclass(frozen=True)
class LyapunovSpectrum:
    """The Lyapunov spectrum of a forced steady state (the stroboscopic map's exponents / T).

    Attributes
    ----------
    exponents : ndarray, shape (n_x,)
        Exponents in descending order, 1/s.
    ci : ndarray, shape (n_x, 2)
        Batch-means confidence interval of each, 1/s.
    total : float
        Their sum, 1/s: the time average of ``trace J`` along the orbit (``−c/m`` for a
        linearly damped single-DOF oscillator).
    kaplan_yorke_dimension : float
        ``j + Σ_{i≤j} λ_i / |λ_{j+1}|`` of the map plus one for the forcing phase, -.
    frequency_hz : float
        Forcing frequency, Hz.
    periods : int
        Periods averaged.
    state_names : tuple of str
    """

    exponents: np.ndarray
    ci: np.ndarray
    total: float
    kaplan_yorke_dimension: float
    frequency_hz: float
    periods: int
    state_names: tuple[str, ...]

    def summary(self) -> dict:
        """JSON-friendly scalars."""
        return {
            "analysis": "lyapunov_spectrum",
            "frequency_hz": self.frequency_hz,
            "periods": self.periods,
            "exponents_1_s": self.exponents.tolist(),
            "ci_1_s": self.ci.tolist(),
            "sum_1_s": self.total,
            "kaplan_yorke_dimension": self.kaplan_yorke_dimension,
        }


def _kaplan_yorke(lam: np.ndarray) -> float:
    c = np.cumsum(lam)
    if c[0] < 0:
        return 1.0  # a stable periodic orbit: the curve in the extended phase space
    j = int(np.flatnonzero(c >= 0)[-1])
    if j == lam.size - 1:
        return float(lam.size + 1)
    return float(j + 1 + c[j] / abs(lam[j + 1]) + 1)


def _qr_logs(prob: Problem, x: np.ndarray, report: Reporter) -> np.ndarray:
    """Log of the diagonal of R of the QR re-orthonormalization of every period's monodromy
    matrix from ``x`` on, shape (record_periods, n_x)."""
    opt = prob.options
    k = prob.system.kernel
    R, RD, LOAD = prob.samples
    T = prob.period_s
    nx = prob.system.n_x
    Q = np.eye(nx)
    logs = np.empty((opt.record_periods, nx))
    for p in range(opt.record_periods):
        st, xT, phi = k.monodromy(x, opt.steps_per_period, T, R, RD, LOAD,
                                  limit=opt.divergence_limit)  # fmt: skip
        if st:
            raise prob.failure(st, opt.transient_periods + p, xT)
        Q, Rm = np.linalg.qr(phi @ Q)
        d = np.diag(Rm)
        sign = np.sign(d)
        sign[sign == 0] = 1.0
        Q = Q * sign
        logs[p] = np.log(np.abs(d))
        x = xT
        report(p + 1)
    if not np.all(np.isfinite(logs)):
        raise IntegrationError("lyapunov_spectrum: a tangent vector collapsed (log of 0)")
    return logs


@moved_keywords(PeriodicOptions, renamed={"periods": "record_periods", "n_batches": "lle_batches"})
def lyapunov_spectrum(
    model,
    frequency_hz: float,
    amplitude: float | None = None,
    *,
    excitation: HarmonicRoad | HarmonicForce | None = None,
    speed: float = 0.0,
    initial_state: Mapping[str, float] | Sequence[float] | None = None,
    options: PeriodicOptions | Mapping | None = None,
    progress: Progress = None,
) -> LyapunovSpectrum:
    """The whole Lyapunov spectrum of a forced steady state by QR re-orthonormalization of the
    monodromy matrix of every period (module docstring).

    Parameters
    ----------
    model : VehicleModel
        The model.
    frequency_hz : float
        Forcing frequency f, Hz (> 0).
    amplitude : float, optional
        Harmonic road amplitude, m (>= 0), unless ``excitation`` is given.
    excitation : HarmonicRoad or HarmonicForce, optional
        The forcing (:mod:`ridelab.nonlinear.forcing`).
    speed : float
        Vehicle speed, m/s (wheel delays).
    initial_state : mapping or array_like, optional
        Start (default the static equilibrium), as in :func:`~ridelab.periodic_response`.
    options : PeriodicOptions or dict, optional
        Read here: ``transient_periods`` (periods before the averaging starts),
        ``record_periods`` (periods averaged, >= 10), ``steps_per_period``, ``lle_batches``
        (blocks of each exponent's interval) and ``divergence_limit``. Default
        :data:`DEFAULT_OPTIONS` (``PeriodicOptions(record_periods=2000)``); a dict changes
        fields of it.
    progress : None, bool or callable
        ``True`` a bar or plain lines, a callable one :class:`~ridelab.progress.ProgressEvent`
        per averaged period (:mod:`ridelab.progress`).

    Returns
    -------
    LyapunovSpectrum

    Raises
    ------
    IntegrationError
        The trajectory diverged.

    Examples
    --------
    Duffing–Holmes ``x'' + 0.2x' − x + x³ = 0.3 cos t``: one positive exponent, and the two
    sum to the trace ``−c/m``:

    >>> import numpy as np, ridelab as rl
    >>> from ridelab.model import at
    >>> from ridelab.model.builders import forced_oscillator
    >>> osc = forced_oscillator("duffing-holmes", k1=-1.0, k3=1.0, c=0.2)
    >>> ls = lyapunov_spectrum(osc, 1 / (2 * np.pi), excitation=rl.HarmonicForce(at("mass"),
    ...     0.3, np.pi / 2), initial_state={"mass.z": 1.0},
    ...     options={"transient_periods": 50, "record_periods": 200})
    >>> bool(ls.exponents[0] > 0), round(ls.total, 6)
    (True, -0.2)
    """
    opt = options_of(PeriodicOptions, options, default=DEFAULT_OPTIONS)
    if opt.record_periods < 10:
        V.integer("options.record_periods", opt.record_periods, 10)
    prob = prepare(model, frequency_hz, amplitude, excitation=excitation, speed=speed,
                   initial_state=initial_state, options=opt)  # fmt: skip
    x = prob.x0
    if opt.transient_periods:
        R, RD, LOAD = prob.samples
        st, kf, _, _, _, _, x = prob.system.kernel.periodic(
            x, opt.transient_periods, opt.steps_per_period, prob.period_s, R, RD, LOAD,
            record_from=opt.transient_periods, limit=opt.divergence_limit)  # fmt: skip
        if st:
            raise prob.failure(st, kf, x)
    with reporter(progress, "lyapunov_spectrum", total=opt.record_periods,
                  unit="periods") as report:  # fmt: skip
        logs = _qr_logs(prob, x, report)
    nx = prob.system.n_x
    lam = np.empty(nx)
    ci = np.empty((nx, 2))
    for i in range(nx):
        lam[i], (ci[i, 0], ci[i, 1]) = lle_estimate(logs[:, i], prob.period_s,
                                                    n_batches=opt.lle_batches)  # fmt: skip
    order = np.argsort(lam)[::-1]
    lam, ci = lam[order], ci[order]
    return LyapunovSpectrum(
        exponents=lam,
        ci=ci,
        total=float(lam.sum()),
        kaplan_yorke_dimension=_kaplan_yorke(lam),
        frequency_hz=prob.frequency_hz,
        periods=int(opt.record_periods),
        state_names=prob.system.state_names,
    )
