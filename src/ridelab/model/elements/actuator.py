"""Force actuators and the clipped-optimal damper: the elements a controller drives.

An actuator delivers a force ``F`` (N) that pushes its ``top`` port up and its ``bottom`` port
down (tension-positive element force ``f = −F``). It is driven by a *command* ``u`` (N):

- in a linear system (:meth:`ridelab.model.AssembledSystem.linear`) ``u`` is an input beside
  the road (:attr:`~ridelab.model.LinearSystem.actuator_names`, the input matrix
  :meth:`~ridelab.model.LinearSystem.input_matrix`), the channel a controller is designed on;
- closed by a state feedback (:func:`ridelab.control.lqr`, :meth:`StateFeedback.apply
  <ridelab.control.StateFeedback.apply>`) the command is ``u = −(y_s + v_s)``, with the sensor
  signals of the element's two feedback ports: ``y_s = Σ K_j·(port terms)`` of the
  displacement port (from equilibrium) and ``v_s`` of the velocity port. The gains are the
  ports' coefficients, so ``y_s`` and ``v_s`` are forces (N). Without feedback ports an
  actuator delivers no force in the time domain (its open-loop command is zero).

:class:`Actuator` delivers the (saturated) command at once; :class:`LaggedActuator` through a
first-order lag of bandwidth ``bandwidth_hz`` with an optional rate limit (its state, the
delivered force, named ``force``). :class:`ClippedOptimalDamper` is the semi-active
realization of the same command: a variable damper delivers the desired force where it
dissipates and within its damping range, and nothing it cannot (Karnopp's clipped-optimal
control).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ridelab.errors import parameter_error
from ridelab.model.elements.base import (
    Element,
    GaussianStats,
    Linearization,
    MemorylessElement,
    covariance_condition,
    gauss_hermite_2d,
)
from ridelab.model.elements.scalar import maximum, minimum, select
from ridelab.model.params import param
from ridelab.model.ports import Port

__all__ = [
    "Actuator",
    "LaggedActuator",
    "ClippedOptimalDamper",
    "ACTUATOR_TYPES",
    "actuator",
    "actuator_law",
    "lagged_actuator_law",
    "clipped_optimal_law",
    "saturation_statistics",
]


def actuator_law(f_max, d, v, ys, vs):
    """Compiled law of :class:`Actuator` (row ``[f_max]``): ``(f,)``, N — the command
    ``−(ys + vs)`` saturated at ``±f_max``, as a tension-positive force."""
    return (minimum(maximum(ys + vs, -f_max), f_max),)


def lagged_actuator_law(omega, f_max, r_max, k_own, d, v, ys, vs, force):
    """Compiled law of :class:`LaggedActuator` (row ``[ω, f_max, rate_max, k_own]``):
    ``(f, Ḟ)`` — the saturated command ``−(ys + vs + k_own·F)`` reached by ``Ḟ = ω(u − F)``
    within ``±rate_max``."""
    u = minimum(maximum(-(ys + vs + k_own * force), -f_max), f_max)
    rate = minimum(maximum(omega * (u - force), -r_max), r_max)
    return (-force, rate)


def clipped_optimal_law(c_min, c_max, d, v, ys, vs):
    """Compiled law of :class:`ClippedOptimalDamper` (row ``[c_min, c_max]``): ``(f,)``, N —
    the desired tension-positive force ``ys + vs`` realized as ``c·δ̇`` with
    ``c = clip((ys + vs)/δ̇, c_min, c_max)``."""
    vv = select(v != 0.0, v, 1.0)
    c = minimum(maximum((ys + vs) / vv, c_min), c_max)
    return (select(v != 0.0, c * v, 0.0),)


def saturation_statistics(mean: float, std: float, limit: float) -> tuple[float, float]:
    """Gaussian statistical linearization of ``clip(s, −limit, limit)`` for
    ``s ~ N(mean, std²)``: the equivalent gain ``E[clip′(s)] = Φ(a) − Φ(b)`` and the mean
    ``E[clip(s)]``, with ``a = (limit − mean)/std``, ``b = (−limit − mean)/std`` (Booton).

    Parameters
    ----------
    mean, std : float
        Mean and standard deviation of the clipped signal (N).
    limit : float
        The clip level, N (> 0; inf = no clipping).

    Returns
    -------
    gain, mean_output : float
        ``∂E[clip]/∂mean`` (-) and ``E[clip(s)]`` (N).
    """
    from scipy.stats import norm

    if not np.isfinite(limit):
        return 1.0, float(mean)
    if not std > 0.0:
        return (1.0 if abs(mean) < limit else 0.0), float(min(max(mean, -limit), limit))
    a, b = (limit - mean) / std, (-limit - mean) / std
    gain = float(norm.cdf(a) - norm.cdf(b))
    out = mean * gain + std * (norm.pdf(b) - norm.pdf(a)) + limit * (norm.sf(a) - norm.cdf(b))
    return gain, float(out)


def _sensor_sum(stats: GaussianStats, weights) -> tuple[float, float]:
    """Mean and standard deviation of ``Σ wᵢ·xᵢ`` over the element's statistics."""
    w = np.asarray(weights, float)
    mean = float(w @ np.asarray(stats.mean, float))
    var = float(w @ np.asarray(stats.cov, float) @ w)
    return mean, float(np.sqrt(max(var, 0.0)))


def _check_feedback(element: Any) -> None:
    """Each feedback port of an actuated element is a Port or None."""
    for field_name in ("feedback", "velocity_feedback"):
        _check_port(element.name, field_name, getattr(element, field_name))


def _check_port(name: str, field_name: str, port) -> None:
    if port is not None and not isinstance(port, Port):
        raise parameter_error(
            f"{name}.{field_name}", port, "must be a Port (ridelab.model.ports) or None"
        )


@dataclass(frozen=True, kw_only=True)
class _Feedback:
    """The two feedback ports of an actuated element (mixin; see the module docstring)."""

    #: displacement feedback: the command reads ``−Σ K·(port terms − equilibrium)``, N
    feedback: Port | None = None
    #: velocity feedback: the command reads ``−Σ K·(port terms)˙``, N
    velocity_feedback: Port | None = None

    @property
    def sensor_port(self) -> Port | None:
        """The displacement feedback port (its coefficients are gains, N per m or rad)."""
        return self.feedback

    @property
    def velocity_sensor_port(self) -> Port | None:
        """The velocity feedback port (gains in N·s per m or rad)."""
        return self.velocity_feedback

    def _check(self) -> None:
        _check_feedback(self)


@dataclass(frozen=True, kw_only=True)
class Actuator(_Feedback, Element):
    """Ideal force actuator: delivers its command ``u`` (N, pushing ``top`` up) at once,
    saturated at ``±max_force``.

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the force acts between (+force pushes ``top`` up, ``bottom`` down).
    max_force : float or None
        Force limit, N (> 0); None = unlimited.
    feedback, velocity_feedback : Port or None
        State-feedback ports (module docstring); None = open loop (no force in the time
        domain, an input channel in linear systems).
    """

    max_force: float | None = param(None, unit="N", rule="positive", doc="force limit")
    type_code: ClassVar[int] = 11
    passive: ClassVar[bool] = False
    control: ClassVar[bool] = True
    actuated: ClassVar[bool] = True
    sensor_statistics: ClassVar[bool] = True
    law = staticmethod(actuator_law)

    @property
    def bandwidth_hz(self) -> None:
        """None: an ideal actuator has no lag."""
        return None

    def static_force(self, d: float, *, speed: float = 0.0) -> float:
        return 0.0

    def static_stiffness(self, d: float, *, speed: float = 0.0) -> float:
        return 0.0

    def tangent(
        self, d: float, v: float = 0.0, z=None, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        """``f = y_s + v_s − u`` about rest (unsaturated): unit sensor gains, ``∂f/∂u = −1``."""
        return Linearization(k=0.0, c=0.0, f0=0.0, ks=1.0, cs=1.0, ku=-1.0)

    def equivalent_linear(
        self, stats: GaussianStats, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        """The saturation linearized statistically: the command's Gaussian statistics
        (from the sensor rows, ``y_s + v_s``) give the gain ``P(|·| < max_force)``
        (:func:`saturation_statistics`) on both sensors and the command input."""
        if np.size(stats.mean) < 4:  # no sensor statistics: the tangent (sensors at rest)
            return self.tangent(0.0)
        mean, std = _sensor_sum(stats, [0.0, 0.0, 1.0, 1.0])
        limit = np.inf if self.max_force is None else self.max_force
        gain, f0 = saturation_statistics(mean, std, limit)
        return Linearization(k=0.0, c=0.0, f0=f0, ks=gain, cs=gain, ku=-gain)

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        return np.array([np.inf if self.max_force is None else self.max_force])


@dataclass(frozen=True, kw_only=True)
class LaggedActuator(_Feedback, Element):
    """Force actuator with first-order dynamics: ``Ḟ = ω(u − F)``, ``ω = 2π·bandwidth_hz``,
    the command saturated at ``±max_force`` and the force rate limited to ``±max_rate``.

    Its internal state is the delivered force ``F`` (N, state ``<name>.force``, 0 at rest).

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the force acts between (+force pushes ``top`` up, ``bottom`` down).
    bandwidth_hz : float
        Corner frequency of the lag, Hz (> 0).
    max_force : float or None
        Command limit, N (> 0); None = unlimited.
    max_rate : float or None
        Force-rate limit, N/s (> 0); None = unlimited.
    own_gain : float
        Feedback gain on the delivered force, - (the command reads ``−own_gain·F``).
    feedback, velocity_feedback : Port or None
        State-feedback ports (module docstring).
    """

    bandwidth_hz: float = param(unit="Hz", rule="positive", doc="actuator bandwidth")
    max_force: float | None = param(None, unit="N", rule="positive", doc="force limit")
    max_rate: float | None = param(None, unit="N/s", rule="positive", doc="force-rate limit")
    own_gain: float = param(0.0, unit="-", doc="feedback gain on the delivered force")
    n_states: ClassVar[int] = 1
    type_code: ClassVar[int] = 12
    passive: ClassVar[bool] = False
    control: ClassVar[bool] = True
    actuated: ClassVar[bool] = True
    sensor_statistics: ClassVar[bool] = True
    state_names: ClassVar[tuple[str, ...]] = ("force",)
    state_units: ClassVar[tuple[str, ...]] = ("N",)
    law = staticmethod(lagged_actuator_law)

    def state_scale(self) -> tuple[float, ...]:
        """The delivered force, N, diverges at 1000× the limit of a displacement."""
        return (1e3,)

    @property
    def omega(self) -> float:
        """Lag rate ``2π·bandwidth_hz``, 1/s."""
        return 2.0 * np.pi * self.bandwidth_hz

    def static_force(self, d: float, *, speed: float = 0.0) -> float:
        return 0.0

    def static_stiffness(self, d: float, *, speed: float = 0.0) -> float:
        return 0.0

    def tangent(
        self, d: float, v: float = 0.0, z=None, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        """About the delivered force ``F = z[0]`` (0 by default) with the feedback at rest:
        ``f = −F``, ``Ḟ = ω(u − F)`` with ``u = w − y_s − v_s − own_gain·F`` the command
        (``w`` the open-loop input) where neither the force nor the rate limit is active."""
        w = self.omega
        F = 0.0 if z is None else float(np.asarray(z, float).reshape(-1)[0])
        f_max = np.inf if self.max_force is None else self.max_force
        r_max = np.inf if self.max_rate is None else self.max_rate
        cmd = -self.own_gain * F
        slope = 1.0 if abs(cmd) < f_max else 0.0  # ∂u/∂(command) of the saturation
        u = min(max(cmd, -f_max), f_max)
        free = 1.0 if abs(w * (u - F)) < r_max else 0.0  # the rate limit not active
        return Linearization(
            k=0.0,
            c=0.0,
            f0=-F,
            kz=np.array([-1.0]),
            rate_d=np.zeros(1),
            rate_v=np.zeros(1),
            rate_z=np.array([[-w * free * (1.0 + slope * self.own_gain)]]),
            rate_ys=np.array([-w * free * slope]),
            rate_vs=np.array([-w * free * slope]),
            rate_u=np.array([w * free * slope]),
        )

    def equivalent_linear(
        self, stats: GaussianStats, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        """The command saturation linearized statistically (the gain ``P(|u| < max_force)``
        of the command ``−(y_s + v_s + own_gain·F)``, :func:`saturation_statistics`); the
        rate limit is not (its linearization is the lag itself)."""
        if np.size(stats.mean) < 5:  # no sensor statistics: the tangent at the mean force
            return self.tangent(0.0, 0.0, np.asarray(stats.mean, float)[2:3])
        w = self.omega
        k = self.own_gain
        mean, std = _sensor_sum(stats, [0.0, 0.0, k, 1.0, 1.0])
        limit = np.inf if self.max_force is None else self.max_force
        gain, _ = saturation_statistics(mean, std, limit)
        F = float(np.asarray(stats.mean, float)[2])
        return Linearization(
            k=0.0,
            c=0.0,
            f0=-F,
            kz=np.array([-1.0]),
            rate_d=np.zeros(1),
            rate_v=np.zeros(1),
            rate_z=np.array([[-w * (1.0 + gain * k)]]),
            rate_ys=np.array([-w * gain]),
            rate_vs=np.array([-w * gain]),
            rate_u=np.array([w * gain]),
        )

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        return np.array(
            [
                self.omega,
                np.inf if self.max_force is None else self.max_force,
                np.inf if self.max_rate is None else self.max_rate,
                self.own_gain,
            ]
        )


@dataclass(frozen=True, kw_only=True)
class ClippedOptimalDamper(_Feedback, MemorylessElement):
    """Variable damper realizing a state-feedback force where it can (clipped-optimal).

    The desired force is the actuator command of the feedback ports, as a tension-positive
    force ``f* = y_s + v_s`` (N); the damper delivers ``f = c·δ̇`` with
    ``c = clip(f*/δ̇, c_min, c_max)``, so ``f·δ̇ >= 0``: it only dissipates.

    In linear analyses it is the passive damper ``c_min`` (its two-port view with the
    feedback at rest).

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the element joins; it sees ``δ = x_top − x_bottom``, m.
    c_min, c_max : float
        Damping range, N·s/m (0 <= c_min <= c_max).
    feedback, velocity_feedback : Port or None
        The feedback ports of the desired force (module docstring).
    """

    c_min: float = param(0.0, unit="N*s/m", rule="nonnegative", doc="minimum damping")
    c_max: float = param(unit="N*s/m", rule="nonnegative", doc="maximum damping")
    type_code: ClassVar[int] = 13
    control: ClassVar[bool] = True
    law = staticmethod(clipped_optimal_law)

    def _check(self) -> None:
        if self.c_min > self.c_max:
            raise parameter_error(
                f"{self.name}.c_min", self.c_min, f"must be <= c_max = {self.c_max!r} (N*s/m)"
            )
        super()._check()

    sensor_statistics: ClassVar[bool] = True

    def derivatives(self, d, v, *, speed: float = 0.0):
        return np.zeros(np.shape(d)), np.full(np.shape(v), self.c_min)

    def equivalent_linear(
        self, stats: GaussianStats, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        """Gaussian equivalent damping and desired-force gain of ``f(δ̇, f*)``,
        ``f* = y_s + v_s``, by Gauss–Hermite quadrature (Stein's lemma); without sensor
        statistics the passive ``c_min`` damper."""
        mean = np.asarray(stats.mean, float)
        cov = np.asarray(stats.cov, float)
        if mean.size < 4:
            return super().equivalent_linear(stats, speed=speed, static=static)
        T = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0]])  # (δ̇, f*)
        mu, sig = T @ mean, T @ cov @ T.T
        v, fd, w = gauss_hermite_2d(mu, sig)
        f = self.force(np.zeros_like(v), v, y=fd)
        f0 = float(w @ f)
        if covariance_condition(sig) < 1e10:
            grad = np.linalg.solve(sig, np.stack([v - mu[0], fd - mu[1]]) @ (w * (f - f0)))
        else:  # degenerate statistics (at rest): the passive damper
            grad = np.array([self.c_min, 0.0])
        return Linearization(k=0.0, c=float(grad[0]), f0=f0, ks=float(grad[1]),
                             cs=float(grad[1]))  # fmt: skip

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        return np.array([self.c_min, self.c_max])


def actuator(
    name: str,
    top: Port,
    bottom: Port,
    *,
    bandwidth_hz: float | None = None,
    max_force: float | None = None,
    max_rate: float | None = None,
) -> Actuator | LaggedActuator:
    """An actuator between two ports: :class:`Actuator` (ideal) without a bandwidth,
    :class:`LaggedActuator` with one.

    Parameters
    ----------
    name : str
        Element name.
    top, bottom : Port
        The ports the force acts between (+force pushes ``top`` up).
    bandwidth_hz : float or None
        Lag corner frequency, Hz (> 0); None = ideal.
    max_force : float or None
        Force limit, N (> 0).
    max_rate : float or None
        Force-rate limit, N/s (> 0); needs a bandwidth (an ideal actuator has no force state
        to limit the rate of).
    """
    if bandwidth_hz is None:
        if max_rate is not None:
            raise parameter_error(
                f"{name}.max_rate", max_rate, "needs bandwidth_hz (a lagged actuator)"
            )
        return Actuator(name=name, top=top, bottom=bottom, max_force=max_force)
    return LaggedActuator(
        name=name,
        top=top,
        bottom=bottom,
        bandwidth_hz=bandwidth_hz,
        max_force=max_force,
        max_rate=max_rate,
    )


#: the actuator types (the elements with a command input)
ACTUATOR_TYPES = (Actuator, LaggedActuator)
