"""One periodic steady state under harmonic forcing: :func:`periodic_response`.

The building blocks here (:func:`prepare`, :func:`steady_state`; their settings are
:class:`ridelab.options.PeriodicOptions`) are shared by the sweeps
(:mod:`ridelab.nonlinear.sweep`), the regime maps, the basins and the Lyapunov spectrum; every
integration runs in the compiled stroboscopic primitive
(:meth:`ridelab.kernels.Kernel.periodic`) of the assembled system — the forcing is sampled once
at the RK4 nodes of one period and reused every period, so the forcing clock restarts exactly
at ``t = kT`` however long the run.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ridelab import validation as V
from ridelab.errors import DivergenceError, IntegrationError, ParameterError
from ridelab.guards import check_cost
from ridelab.integrators import RK4
from ridelab.kernels import STATUS
from ridelab.model.system import AssembledSystem, assemble, check_model
from ridelab.nonlinear.classify import classify
from ridelab.nonlinear.exponents import lle_estimate
from ridelab.nonlinear.forcing import (
    Excitation,
    HarmonicForce,
    HarmonicRoad,
    _force_vector,
    excitation_of,
    period_samples,
)
from ridelab.options import PeriodicOptions, moved_keywords, options_of
from ridelab.results.periodic import PeriodicResult

__all__ = ["periodic_response", "PeriodicOptions", "prepare", "steady_state", "Problem",
           "SteadyState"]  # fmt: skip


@dataclass(frozen=True, eq=False)
class Problem:
    """A system, its forcing and a start: what one steady-state integration needs."""

    system: AssembledSystem
    excitation: Excitation
    frequency_hz: float
    x0: np.ndarray
    options: PeriodicOptions
    outputs: tuple[str, ...]
    samples: tuple = field(repr=False, default=())

    @property
    def period_s(self) -> float:
        return 1.0 / self.frequency_hz

    def with_start(self, x0) -> Problem:
        return Problem(self.system, self.excitation, self.frequency_hz, np.asarray(x0, float),
                       self.options, self.outputs, self.samples)  # fmt: skip

    def failure(self, status: int, period: int, x) -> IntegrationError:
        """The exception of a failed integration, with the time and the state."""
        T = self.period_s
        what = STATUS.get(int(status), "failure")
        pairs = ", ".join(f"{n} = {v:.4g}" for n, v in
                          zip(self.system.state_names, np.asarray(x), strict=False))  # fmt: skip
        cls = DivergenceError if status in (1, 2) else IntegrationError
        err = cls(
            f"periodic response of {self.system.model.name!r} at f = {self.frequency_hz:g} Hz "
            f"({self.excitation.describe()}): {what} in period {period} "
            f"(t = {period * T:.6g} … {(period + 1) * T:.6g} s, divergence limit "
            f"{self.options.divergence_limit:g}); state: {pairs}. The motion escapes (e.g. "
            "over a softening spring's barrier): a smaller amplitude or another initial state; "
            "or steps_per_period too small"
        )
        err.t = period * T
        err.period = int(period)
        err.state = dict(zip(self.system.state_names, map(float, np.asarray(x)), strict=False))
        return err


def check_frequency(name: str, value) -> float:
    return V.real(name, value, "Hz", "positive")


def check_steps(system: AssembledSystem, frequency_hz: float, steps: int) -> None:
    """Raise unless RK4 with ``h = 1/(f·steps)`` is stable for the system's fastest linearized
    mode (``h·|λ|max <= 2.5``)."""
    lam = system.highest_rate()
    h = 1.0 / (frequency_hz * steps)
    if h > RK4.max_stable_step(lam):
        need = int(np.ceil(lam / (RK4.STABILITY * frequency_hz)))
        raise ParameterError(
            f"steps_per_period = {steps!r}: too few at f = {frequency_hz:g} Hz for model "
            f"{system.model.name!r} — its fastest linearized mode has |λ| = {lam:.4g} 1/s and "
            f"RK4 is unstable above h·|λ| = {RK4.STABILITY}; use steps_per_period >= {need} "
            f"(about {int(np.ceil(8 * need))} for accuracy)"
        )


def prepare(
    model,
    frequency_hz,
    amplitude=None,
    *,
    excitation=None,
    phase: float = 0.0,
    speed: float = 0.0,
    initial_state=None,
    outputs=None,
    options: PeriodicOptions,
    system: AssembledSystem | None = None,
) -> Problem:
    """Validate the arguments of one steady state and sample its forcing."""
    if system is None:
        check_model(model)
        system = assemble(model, speed=V.real("speed", speed, "m/s", "nonnegative"),
                          require_stable=False)  # fmt: skip
    f = check_frequency("frequency_hz", frequency_hz)
    if excitation is not None and amplitude is not None:
        raise ParameterError(
            f"amplitude = {amplitude!r} and excitation = {excitation!r}: give one of them (the "
            "amplitude belongs to the excitation)"
        )
    if excitation is not None and phase != 0.0:
        raise ParameterError(
            f"phase = {phase!r} with excitation = {excitation!r}: give the phase in the "
            "excitation"
        )
    if excitation is None and amplitude is not None:
        excitation = HarmonicRoad(V.real("amplitude", amplitude, "m", "nonnegative"),
                                  V.real("phase", phase, "rad"))  # fmt: skip
    exc = excitation_of(excitation, amplitude)
    if isinstance(exc, HarmonicForce):
        _force_vector(system, exc)  # the port must exist and not involve the road
    names = system.outputs(outputs)
    x0 = system.initial_state(initial_state)
    check_steps(system, f, options.steps_per_period)
    samples = period_samples(system, exc, f, options.steps_per_period)
    return Problem(system, exc, f, x0, options, names, samples)


@dataclass(frozen=True, eq=False)
class SteadyState:
    """The raw outcome of one steady-state integration (arrays, not yet a result)."""

    status: int
    failed_period: int
    sections: np.ndarray
    X: np.ndarray
    Y: np.ndarray
    growth: np.ndarray
    x_last: np.ndarray
    lle: float
    lle_ci: tuple[float, float]
    regime: str
    period: int
    section_spread: np.ndarray
    line_fraction: float
    notes: tuple[str, ...]
    harmonics: np.ndarray  # (n_q, n_h + 1): index 0 the mean, then amplitudes at i·f/k
    phases: np.ndarray  # (n_q, n_h + 1), rad (cosine phases)
    equivalent_rms: np.ndarray  # (n_q,)
    mean: np.ndarray
    minimum: np.ndarray
    maximum: np.ndarray
    #: periods of the record the exponent and the regime come from (more than
    #: ``record_periods`` where it was lengthened; the arrays above hold its last
    #: ``record_periods``), and the periods integrated after the transient before it began
    record_used: int = 0
    record_offset: int = 0

    @property
    def ok(self) -> bool:
        return self.status == 0


def _statistics(Zt: np.ndarray, k: int, n_rec: int, spp: int, n_h: int):
    """Mean, amplitudes and cosine phases at multiples of f/k and √2·std of the record ``Zt``
    (rows = quantities, columns = samples, ``spp`` per period).

    The harmonics come from the last whole orbits (``⌊n_rec/k⌋·k`` periods) folded onto one
    orbit and averaged — the same numbers as the discrete Fourier transform of the whole window
    at those lines, at a fraction of the cost."""
    kk = max(k, 1)
    m = (n_rec // kk) * kk
    W = Zt[:, -m * spp :]
    orbit = W.reshape(W.shape[0], m // kk, kk * spp).mean(axis=1)
    c = np.fft.rfft(orbit, axis=1) / orbit.shape[1]
    nh = int(min(n_h, c.shape[1] - 2))
    amp = np.full((Zt.shape[0], n_h + 1), np.nan)
    ph = np.full((Zt.shape[0], n_h + 1), np.nan)
    amp[:, : nh + 1] = 2.0 * np.abs(c[:, : nh + 1])
    amp[:, 0] = c[:, 0].real
    ph[:, : nh + 1] = np.angle(c[:, : nh + 1])
    ph[:, 0] = 0.0
    D = W - W[:, :1]
    md = D.mean(axis=1)
    var = np.maximum(np.einsum("ij,ij->i", D, D) / D.shape[1] - md * md, 0.0)
    return amp, ph, np.sqrt(2.0 * var), amp[:, 0].copy()


def steady_state(prob: Problem) -> SteadyState:
    """Integrate one steady state and analyse it (never raises on divergence: the status says).

    When the largest Lyapunov exponent's interval straddles an edge of the zero band, the
    record is lengthened (:func:`_lengthened`) up to ``lle_max_record_periods``; an
    interval that still straddles it there makes the regime ``"undecided"``."""
    opt = prob.options
    k = prob.system.kernel
    R, RD, LOAD = prob.samples
    T = prob.period_s
    st, kf, P, X, Y, g, xl = k.periodic(
        prob.x0, opt.n_periods, opt.steps_per_period, T, R, RD, LOAD,
        record_from=opt.transient_periods, out_every=opt.out_every, outputs=prob.outputs,
        lyapunov=opt.lyapunov, limit=opt.divergence_limit,
    )  # fmt: skip
    nq = len(prob.outputs) + prob.system.n_x
    if st != 0:
        nan = np.full(nq, np.nan)
        return SteadyState(
            st, kf, P, X, Y, g, xl, np.nan, (np.nan, np.nan), "diverged", 0,
            np.full(opt.max_period, np.nan), np.nan, (), np.full((nq, opt.n_harmonics + 1),
            np.nan), np.full((nq, opt.n_harmonics + 1), np.nan), nan, nan, nan, nan,
        )  # fmt: skip
    rec = _Record(P, X, Y, g, xl)
    c, lle, ci = _classified(prob, rec)
    if opt.lyapunov and c.band == "straddles":
        c, lle, ci = _lengthened(prob, rec, c, lle, ci)
    # the last record_periods periods keep the shapes every caller expects (sweeps stack
    # them); the exponent and the regime are those of the whole (lengthened) record
    n_used, keep = rec.P.shape[0], opt.record_periods
    P, X, Y, xl = rec.P[-keep:], rec.X[-keep * opt.recorded_per_period :], rec.Y[
        :, -keep * opt.recorded_per_period :], rec.x_last  # fmt: skip
    no = Y.shape[0]
    Zt = np.empty((nq, X.shape[0]))
    Zt[:no] = Y
    Zt[no:] = X.T
    lo, hi = Zt.min(axis=1), Zt.max(axis=1)
    # a period found only in a lengthened record may exceed the window kept: lines of f then
    k_stat = c.period if c.period <= opt.record_periods else 0
    amp, ph, eq, mean = _statistics(Zt, k_stat, opt.record_periods,
                                    opt.recorded_per_period, opt.n_harmonics)  # fmt: skip
    return SteadyState(
        st, kf, P, X, Y, rec.growth, xl, lle, ci, c.regime, c.period, c.section_spread,
        c.line_fraction, c.notes, amp, ph, eq, mean, lo, hi, n_used, rec.offset,
    )  # fmt: skip


@dataclass
class _Record:
    """The record a steady state is judged on: sections, samples, outputs, the tangent
    vector's per-period log growths, the last state, and the periods integrated after the
    transient before it began (a lengthened record starts where the shorter one ended)."""

    P: np.ndarray
    X: np.ndarray
    Y: np.ndarray
    growth: np.ndarray
    x_last: np.ndarray
    offset: int = 0


def _classified(prob: Problem, rec: _Record, confidence: float = 0.95):
    """``(classification, lle, ci)`` of the record (the interval at ``confidence``)."""
    opt = prob.options
    T = prob.period_s
    if opt.lyapunov:
        lle, ci = lle_estimate(rec.growth, T, n_batches=opt.lle_batches,
                               confidence=confidence)  # fmt: skip
    else:
        lle, ci = np.nan, (np.nan, np.nan)
    Xr = rec.X
    c = classify(rec.P, Xr, T, lle if opt.lyapunov else None, ci if opt.lyapunov else None,
                 max_period=opt.max_period, section_tol=opt.section_tol,
                 lle_zero=opt.lle_zero, ranges=Xr.max(axis=0) - Xr.min(axis=0))  # fmt: skip
    return c, lle, ci


def _lengthened(prob: Problem, rec: _Record, c, lle, ci):
    """While the exponent's interval straddles an edge of the zero band and the record is
    shorter than ``lle_max_record_periods``: a record twice as long, integrated on from the
    last state (the forcing clock continuing, one tangent vector over the whole record: a
    restarted tangent vector would add its own end effects), replaces it. Returns the
    classification of the longest record, with a note of its length (``rec`` is replaced in
    place). The record is looked at up to ``L = 1 + ⌈log2(max/record)⌉`` times, so the
    longer records are judged by intervals at the level ``1 − 0.05/L`` (Bonferroni: the
    chance of a confident wrong label over all looks stays about that of one 95 % look)."""
    opt = prob.options
    k = prob.system.kernel
    R, RD, LOAD = prob.samples
    n0 = rec.P.shape[0]
    looks = 1 + int(np.ceil(np.log2(max(opt.lle_max_record_periods / n0, 1.0))))
    level = 1.0 - 0.05 / looks
    while c.band == "straddles" and rec.P.shape[0] < opt.lle_max_record_periods:
        n = min(2 * rec.P.shape[0], opt.lle_max_record_periods)
        st, _, P2, X2, Y2, g2, xl2 = k.periodic(
            rec.x_last, n, opt.steps_per_period, prob.period_s, R, RD, LOAD,
            record_from=0, out_every=opt.out_every, outputs=prob.outputs, lyapunov=True,
            limit=opt.divergence_limit,
        )  # fmt: skip
        if st != 0:  # the longer record failed: keep what was decided (undecided)
            break
        offset = rec.offset + rec.P.shape[0]
        rec.P, rec.X, rec.Y, rec.growth, rec.x_last, rec.offset = P2, X2, Y2, g2, xl2, offset
        c, lle, ci = _classified(prob, rec, level)
    n = rec.P.shape[0]
    if n > n0:
        note = (f"record lengthened from {n0} to {n} periods: the LLE interval straddled an "
                f"edge of the zero band ±{opt.lle_zero:g}/T (the interval now at "
                f"{100 * level:.4g} %)")  # fmt: skip
        c = replace(c, notes=(*c.notes, note))
    return c, lle, ci


@moved_keywords(PeriodicOptions)
def periodic_response(
    model,
    frequency_hz: float,
    amplitude: float | None = None,
    *,
    excitation: HarmonicRoad | HarmonicForce | None = None,
    phase: float = 0.0,
    speed: float = 0.0,
    initial_state: Mapping[str, float] | Sequence[float] | None = None,
    outputs: Sequence[str] | None = None,
    options: PeriodicOptions | Mapping | None = None,
) -> PeriodicResult:
    """The steady state of a model under harmonic forcing: Poincaré section, regime, largest
    Lyapunov exponent, harmonics and statistics.

    Parameters
    ----------
    model : VehicleModel
        Any model (``rl.preset(...)`` or built from elements).
    frequency_hz : float
        Forcing frequency f, Hz (> 0); period ``T = 1/f``.
    amplitude : float, optional
        Road amplitude A, m (>= 0): ``r_j(t) = A·sin(2πf(t − τ_j) + phase)`` under every wheel
        ``j`` (delay ``τ_j`` = its distance behind the first wheel / ``speed``). Not needed when
        ``excitation`` is given.
    excitation : HarmonicRoad or HarmonicForce, optional
        The forcing instead of ``amplitude``: ``rl.HarmonicForce(at("body"), F0, phase)`` for a
        shaker, a wheel imbalance or the classic forced oscillators (a cosine is phase π/2).
    phase : float
        Road phase at the first wheel, rad (with ``amplitude``).
    speed : float
        Vehicle speed, m/s (>= 0; sets the wheel delays; 0: every wheel in phase, a rig).
    initial_state : mapping or array_like, optional
        ``{state_name: value}`` (the others keep the static equilibrium) or a full state in the
        order of ``result.state_names`` (``body.z``, ``wheel.z``, ``body.z_dot``,
        ``wheel.z_dot``, then internal states such as ``front_suspension.z``); displacements
        in the model's own coordinates, gravity included (m, rad, m/s, …). Default: at rest
        in the static equilibrium.
    outputs : sequence of str, optional
        Outputs recorded and analysed (default all outputs of the model); the states are
        always analysed too.
    options : PeriodicOptions or dict, optional
        The numerical settings (:class:`~ridelab.options.PeriodicOptions`: transient and
        recorded periods, RK4 steps and recorded samples per period, the Lyapunov exponent and
        its interval, the classification tolerances, the harmonics, the divergence limit);
        a dict changes fields of the default ``PeriodicOptions()``.

    Returns
    -------
    PeriodicResult
        ``.poincare`` (record_periods × n_states, the section at ``t = kT``: forcing phase
        ``phase``), ``.regime`` (``"period-1"``, ``"period-2"``, …, ``"quasi-periodic"``,
        ``"chaotic"``, ``"undecided"``: the LLE interval still straddles an edge of the zero
        band at ``lle_max_record_periods``), ``.period`` (k or 0), ``.lle`` and ``.lle_ci``
        (1/s, a Student-t batch-means interval; the record is lengthened while it straddles
        an edge of the zero band, ``.options["record_periods_used"]``), per output and
        per state ``.harmonics`` (index 0 the mean, index i the amplitude at ``i·f/k``; ``f``
        for non-periodic motion), ``.equivalent_rms`` (seed 002 eq. 10, ``sqrt(Σ A_i²)`` over
        every line = √2·std), ``.mean``, ``.min``, ``.max``, ``.final_state``, the recorded
        ``.t``, ``.states``, ``.outputs``; ``.plot()``.

    Raises
    ------
    ParameterError, ParameterTypeError
        Frequency <= 0, amplitude < 0, too few ``steps_per_period`` for RK4 at this
        frequency, an unknown state or output name, an unknown option, … (a keyword that
        moved into ``options`` says so: ``transient_periods=60 is now
        options=PeriodicOptions(transient_periods=60)``)
    IntegrationError
        The motion diverged (:class:`~ridelab.errors.DivergenceError`, with ``.t``, ``.period``
        and ``.state``).

    Notes
    -----
    RK4 with ``h = T/steps_per_period``; the forcing at the RK4 nodes of one period is computed
    once and reused every period (an exact forcing clock). The harmonics are the discrete
    Fourier coefficients over the last whole orbits (``⌊record/k⌋·k`` periods), exact for a
    period-k orbit; for non-periodic motion over the whole record (lines at multiples of f
    only: see ``.spectrum()`` for all of them). The largest Lyapunov exponent is that of the
    stroboscopic map over T (Benettin renormalization of a tangent vector every step, the
    tangent from the elements' compiled laws by directional finite differences); at the kinks
    of non-smooth elements (tyre lift-off, bump stops) no saltation is needed because the
    forces stay continuous — :mod:`ridelab.nonlinear.lyapunov`. Regime rules:
    :mod:`ridelab.nonlinear.classify`.

    Examples
    --------
    >>> import ridelab as rl
    >>> qc = rl.preset("bifurcation-quarter-car")
    >>> pr = rl.periodic_response(qc, 4.0, 0.2, initial_state={"body.z": -0.4737,
    ...     "body.z_dot": -2.2901, "wheel.z": -0.0728, "wheel.z_dot": 5.1517})
    >>> pr.regime, round(pr.equivalent_rms["body.z"], 3)
    ('period-1', 0.5)

    The numerical settings in one object (or a dict of the fields that change):

    >>> pr = rl.periodic_response(qc, 4.0, 0.2, options=rl.nonlinear.PeriodicOptions(
    ...     transient_periods=100, record_periods=20, lyapunov=False))
    >>> pr.poincare.shape, pr.options["transient_periods"]
    ((20, 4), 100)
    """
    opt = options_of(PeriodicOptions, options)
    prob = prepare(model, frequency_hz, amplitude, excitation=excitation, phase=phase,
                   speed=speed, initial_state=initial_state, outputs=outputs,
                   options=opt)  # fmt: skip
    check_cost(f"periodic_response at {prob.frequency_hz:g} Hz",
               opt.record_bytes(len(prob.outputs) + prob.system.n_x, prob.system.n_x),
               detail="fewer record_periods or a larger out_every")  # fmt: skip
    ss = steady_state(prob)
    if not ss.ok:
        raise prob.failure(ss.status, ss.failed_period, ss.x_last)
    return result_of(prob, ss)


def result_of(prob: Problem, ss: SteadyState) -> PeriodicResult:
    """The :class:`PeriodicResult` of a converged steady state."""
    s = prob.system
    opt = prob.options
    T = prob.period_s
    om = s.output_map(prob.outputs)
    quantities = (*prob.outputs, *s.state_names)
    units = {**dict(om.units), **dict(zip(s.state_names, s.state_units, strict=True))}
    spp = opt.recorded_per_period
    # the window kept starts after the shorter records and the head of the longest one
    skipped = ss.record_offset + max(ss.record_used - ss.sections.shape[0], 0)
    t = (opt.transient_periods + skipped + np.arange(ss.X.shape[0]) / spp) * T
    base = prob.frequency_hz / max(ss.period, 1)
    return PeriodicResult(
        model_name=s.model.name,
        speed=s.speed,
        frequency_hz=prob.frequency_hz,
        excitation=prob.excitation.describe(),
        state_names=s.state_names,
        state_units=s.state_units,
        outputs=prob.outputs,
        units=units,
        poincare=ss.sections,
        regime=ss.regime,
        period=ss.period,
        lle=ss.lle,
        lle_ci=ss.lle_ci,
        growth=ss.growth if opt.lyapunov else np.zeros(0),
        harmonic_frequencies_hz=base * np.arange(opt.n_harmonics + 1),
        harmonics=dict(zip(quantities, ss.harmonics, strict=True)),
        harmonic_phases=dict(zip(quantities, ss.phases, strict=True)),
        equivalent_rms=dict(zip(quantities, ss.equivalent_rms.tolist(), strict=True)),
        mean=dict(zip(quantities, ss.mean.tolist(), strict=True)),
        min=dict(zip(quantities, ss.minimum.tolist(), strict=True)),
        max=dict(zip(quantities, ss.maximum.tolist(), strict=True)),
        final_state=dict(zip(s.state_names, ss.x_last.tolist(), strict=True)),
        t=t,
        states=ss.X,
        output_values=ss.Y,
        section_spread=ss.section_spread,
        line_fraction=ss.line_fraction,
        notes=ss.notes,
        options={
            "transient_periods": opt.transient_periods,
            "record_periods": opt.record_periods,
            "record_periods_used": int(max(ss.record_used, ss.sections.shape[0])),
            "steps_per_period": opt.steps_per_period,
            "samples_per_period": spp,
            "max_period": opt.max_period,
            "section_tol": opt.section_tol,
            "lle_zero": opt.lle_zero,
        },
    )
