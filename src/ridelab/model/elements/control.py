"""Semi-active and active force laws: skyhook/groundhook damper and PID actuator.

These elements need a measurement besides their own deflection: the *sensor port* (a port whose
motion the controller reads, by default the element's ``top`` port). Their time-domain laws take
the sensor signals as keywords, ``force(d, v, z, speed=, y=, ydot=)``, with ``y`` the sensor
port's displacement from static equilibrium (m) and ``ydot`` its absolute velocity (m/s); the
compiled kernels of :mod:`ridelab.kernels` resolve the sensor port into DOF and road
coefficients and feed them. Everything else follows the element contract of
:mod:`ridelab.model.elements.base`.

Linear and equivalent-linear analyses (modes, FRFs, PEM) see the semi-active dampers through
the two-port contract only, with the sensor signals at zero: the semi-active damper as its
passive damping ``clip(c_ground, c_min, c_max)``. The PID actuator is linear in its sensor
where it does not saturate, and its tangent carries the sensor gains (``ks = kp``,
``cs = kd``, the integral driven by the sensor), so linear analyses see its closed loop. Use
:func:`ridelab.simulate` for the switching laws' closed-loop behaviour.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ridelab.errors import parameter_error
from ridelab.model.elements.base import Element, GaussianStats, Linearization, MemorylessElement
from ridelab.model.elements.mr import SpencerParameters, spencer_core
from ridelab.model.elements.scalar import maximum, minimum, select
from ridelab.model.params import param
from ridelab.model.ports import Port

__all__ = [
    "SemiActiveDamper",
    "PIDActuator",
    "SemiActiveMRDamper",
    "CONTROL_ELEMENT_TYPES",
    "semi_active_law",
    "pid_law",
    "semi_active_mr_law",
]


def semi_active_law(c_min, c_max, c_sky, c_ground, on_off, d, v, ys, vs):
    """Compiled law of :class:`SemiActiveDamper` (row ``[c_min, c_max, c_sky, c_ground,
    on_off]``; ``vs`` the absolute velocity of the top port, the bottom's is ``vs − v``):
    ``(f,)``, N."""
    fdes = c_sky * vs - c_ground * (vs - v)
    vv = select(v != 0.0, v, 1.0)
    if on_off != 0.0:
        c = select(fdes * v > 0.0, c_max, c_min)
    else:
        c = minimum(maximum(fdes / vv, c_min), c_max)
    return (select(v != 0.0, c * v, 0.0),)


def pid_law(kp, ki, kd, f_max, d, v, ys, vs, integral):
    """Compiled law of :class:`PIDActuator` (row ``[kp, ki, kd, f_max]``): ``(f, ∫y rate)`` in
    N and m."""
    f = kp * ys + ki * integral + kd * vs
    return (minimum(maximum(f, -f_max), f_max), ys)


def semi_active_mr_law(
    al_a, al_b, c0a, c0b, c1a, c1b, k0, k1, x0, beta, gamma, A, n, v_max, eta, c_sky,
    d, v, ys, vs, zz, y, u,
):  # fmt: skip
    """Compiled law of :class:`SemiActiveMRDamper` (row ``[αa, αb, c0a, c0b, c1a, c1b, k0, k1,
    x0, β, γ, A, n, v_max, η, c_sky]``, force coefficients scaled): ``(f, ż, ẏ, u̇)``."""
    al = al_a + al_b * u
    c0 = c0a + c0b * u
    c1 = c1a + c1b * u
    fd, zd, yd = spencer_core(al, c0, c1, k0, beta, gamma, A, n, d, v, zz, y)
    vcmd = select((c_sky * vs - fd) * fd > 0.0, v_max, 0.0)
    return (fd + k1 * (d - x0), zd, yd, -eta * (u - vcmd))


@dataclass(frozen=True, kw_only=True)
class SemiActiveDamper(MemorylessElement):
    """Semi-active damper with skyhook, groundhook or hybrid control (seed 004's semi-active
    case; css = 35441 N·s/m there).

    The controller asks for the tension-positive force
    ``f* = c_sky·ẏ_top − c_ground·ẏ_bottom`` — the ideal skyhook force ``−c_sky·ẏ_top`` on the
    body (``top``) and groundhook force ``−c_ground·ẏ_bottom`` on the wheel (``bottom``), with
    ``ẏ`` absolute velocities (m/s) and ``ẏ_bottom = ẏ_top − δ̇``. A damper can only dissipate,
    so it realizes ``f = c·δ̇`` with

    - continuous law (default): ``c = clip(f*/δ̇, c_min, c_max)``;
    - on–off law (``on_off=True``): ``c = c_max`` when ``f*·δ̇ > 0``, else ``c_min``.

    The sensor is the ``top`` port (its absolute velocity ``ydot``) unless ``sensor`` is given.

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the element joins; it sees ``δ = x_top − x_bottom``, m.
    c_min, c_max : float
        Damping range, N·s/m (0 <= c_min <= c_max).
    c_sky : float
        Skyhook gain, N·s/m (>= 0).
    c_ground : float
        Groundhook gain, N·s/m (>= 0).
    on_off : bool
        On–off instead of continuous modulation.
    sensor : Port or None
        Port whose absolute velocity is ``ẏ_top``; None = ``top``.
    """

    c_min: float = param(0.0, unit="N*s/m", rule="nonnegative", doc="minimum damping")
    c_max: float = param(unit="N*s/m", rule="nonnegative", doc="maximum damping")
    c_sky: float = param(0.0, unit="N*s/m", rule="nonnegative", doc="skyhook gain")
    c_ground: float = param(0.0, unit="N*s/m", rule="nonnegative", doc="groundhook gain")
    on_off: bool = False
    sensor: Port | None = None
    type_code: ClassVar[int] = 8
    control: ClassVar[bool] = True
    law = staticmethod(semi_active_law)

    def _check(self) -> None:
        if self.c_min > self.c_max:
            raise parameter_error(
                f"{self.name}.c_min", self.c_min, f"must be <= c_max = {self.c_max!r} (N*s/m)"
            )

    @property
    def sensor_port(self) -> Port:
        """The port the controller measures (``top`` by default)."""
        return self.top if self.sensor is None else self.sensor

    def derivatives(self, d, v, *, speed: float = 0.0):
        c0 = min(max(self.c_ground, self.c_min), self.c_max)
        if self.on_off:
            c0 = self.c_max if self.c_ground > 0 else self.c_min
        return np.zeros(np.shape(d)), np.full(np.shape(v), c0)

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        return np.array([self.c_min, self.c_max, self.c_sky, self.c_ground, float(self.on_off)])


@dataclass(frozen=True, kw_only=True)
class PIDActuator(Element):
    """Active actuator with a PID law on a measured displacement, saturated at ``f_max``.

    ``f = sat(kp·y + ki·∫y dt + kd·ẏ)`` (tension positive: a positive force pulls ``top``
    towards ``bottom``), with ``y`` the sensor port's displacement from static equilibrium (m)
    and ``ẏ`` its velocity (m/s). The internal state is ``∫y dt`` (m·s), 0 at rest. With the
    sensor on the body above the actuator (the default, ``top``) positive gains push the body
    back to its equilibrium (``kd`` alone is an active skyhook). The actuator carries no static
    load.

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the element joins; it sees ``δ = x_top − x_bottom``, m.
    kp : float
        Proportional gain, N/m.
    ki : float
        Integral gain, N/(m·s).
    kd : float
        Derivative gain, N·s/m.
    f_max : float or None
        Force limit, N (> 0); None = unlimited.
    sensor : Port or None
        Measured port; None = ``top``.
    """

    kp: float = param(0.0, unit="N/m", doc="proportional gain")
    ki: float = param(0.0, unit="N/(m*s)", doc="integral gain")
    kd: float = param(0.0, unit="N*s/m", doc="derivative gain")
    f_max: float | None = param(None, unit="N", rule="positive", doc="force limit")
    sensor: Port | None = None
    n_states: ClassVar[int] = 1
    type_code: ClassVar[int] = 9
    passive: ClassVar[bool] = False
    control: ClassVar[bool] = True
    state_names: ClassVar[tuple[str, ...]] = ("integral",)
    state_units: ClassVar[tuple[str, ...]] = ("m*s",)
    law = staticmethod(pid_law)

    @property
    def sensor_port(self) -> Port:
        """The port the controller measures (``top`` by default)."""
        return self.top if self.sensor is None else self.sensor

    def _limit(self) -> float:
        return np.inf if self.f_max is None else self.f_max

    def static_force(self, d: float, *, speed: float = 0.0) -> float:
        return 0.0

    def static_stiffness(self, d: float, *, speed: float = 0.0) -> float:
        return 0.0

    def tangent(
        self, d: float, v: float = 0.0, z=None, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        """About the state with the sensor at rest: the force does not depend on the
        element's own deflection; it reads the sensor (``ks = kp``, ``cs = kd``) and its
        integral (``kz = ki``), which the sensor drives (``rate_ys = 1``), where the force
        limit is not active."""
        f0 = float(self.force(np.float64(d), np.float64(v), z))
        free = 1.0 if abs(f0) < self._limit() else 0.0
        return Linearization(
            k=0.0,
            c=0.0,
            f0=f0,
            kz=np.array([free * self.ki]),
            rate_d=np.zeros(1),
            rate_v=np.zeros(1),
            rate_z=np.zeros((1, 1)),
            ks=free * self.kp,
            cs=free * self.kd,
            rate_ys=np.ones(1),
        )

    def equivalent_linear(
        self, stats: GaussianStats, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        mean = np.asarray(stats.mean, float)
        return self.tangent(mean[0], mean[1], mean[2:])

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        return np.array([self.kp, self.ki, self.kd, self._limit()])


@dataclass(frozen=True, kw_only=True)
class SemiActiveMRDamper(SpencerParameters):
    """MR damper (Spencer et al. 1997 phenomenological model) with a command voltage from a
    clipped-optimal skyhook law (Dyke et al. 1996) — the semi-active MR suspension.

    Internal states ``z`` (m), ``y`` (m, internal displacement) and the applied voltage ``u``
    (V). With ``x = δ``::

        α = αa + αb·u,   c0 = c0a + c0b·u,   c1 = c1a + c1b·u       (all × scale)
        ẏ = (α·z + c0·ẋ + k0·(x − y)) / (c0 + c1)
        ż = −γ·|ẋ − ẏ|·z·|z|^(n−1) − β·(ẋ − ẏ)·|z|^n + A·(ẋ − ẏ)
        f = c1·ẏ + k1·(x − x0)                                  (tension positive)
        u̇ = −η·(u − v_cmd),   v_cmd = v_max·H((f* − f_d)·f_d)

    with the damping force ``f_d = c1·ẏ``, the desired skyhook force ``f* = c_sky·ẏ_top``
    (tension positive: ``−c_sky·ẏ_top`` on the body, ``ẏ_top`` the absolute velocity of the
    sensor port, default ``top``) and H the Heaviside step. Defaults as
    :class:`~ridelab.model.elements.SpencerMRDamper` and Spencer's η = 190 1/s.

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the element joins; it sees ``δ = x_top − x_bottom``, m.
    c0a, c0b : float
        Viscous coefficients, N·s/m and N·s/(m·V).
    k0 : float
        Stiffness of the Bouc–Wen branch, N/m.
    c1a, c1b : float
        Low-velocity roll-off damping, N·s/m and N·s/(m·V).
    k1 : float
        Accumulator stiffness, N/m.
    x0 : float
        Accumulator initial displacement, m.
    alpha_a, alpha_b : float
        Bouc–Wen force coefficient, N/m and N/(m·V).
    beta, gamma : float
        Loop shape, 1/mⁿ.
    A : float
        Bouc–Wen A, -.
    n : float
        Exponent, -.
    scale : float
        Force scale factor applied to c0, c1, k0, k1, α, -.
    v_max : float
        Largest command voltage, V (>= 0).
    eta : float
        Rate of the first-order voltage (current driver) dynamics, 1/s (> 0).
    c_sky : float
        Skyhook gain of the desired force, N·s/m (>= 0).
    sensor : Port or None
        Port whose absolute velocity the controller reads; None = ``top``.
    """

    v_max: float = param(2.25, unit="V", rule="nonnegative", doc="largest command voltage")
    eta: float = param(190.0, unit="1/s", rule="positive", doc="voltage dynamics rate")
    c_sky: float = param(2000.0, unit="N*s/m", rule="nonnegative", doc="skyhook gain")
    sensor: Port | None = None
    n_states: ClassVar[int] = 3
    type_code: ClassVar[int] = 10
    passive: ClassVar[bool] = True
    control: ClassVar[bool] = True
    state_names: ClassVar[tuple[str, ...]] = ("z", "y", "u")
    state_units: ClassVar[tuple[str, ...]] = ("m", "m", "V")
    law = staticmethod(semi_active_mr_law)

    @property
    def sensor_port(self) -> Port:
        """The port the controller measures (``top`` by default)."""
        return self.top if self.sensor is None else self.sensor

    def rest_states(self, d) -> np.ndarray:
        d = np.asarray(d, float)
        return np.stack([np.zeros(d.shape), d, np.zeros(d.shape)], axis=-1)

    def static_force(self, d: float, *, speed: float = 0.0) -> float:
        return float(self.scale * self.k1 * (d - self.x0))

    def static_stiffness(self, d: float, *, speed: float = 0.0) -> float:
        return float(self.scale * self.k1)

    def equivalent_linear(
        self, stats: GaussianStats, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        """The tangent at the mean state (no Gaussian closure for the switching law); the
        inherited tangent has the sensor at rest, so the command law holds 0 V: the
        passive-off damper."""
        mean = np.asarray(stats.mean, float)
        return self.tangent(mean[0], mean[1], mean[2:])

    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0):
        s = self.scale
        return np.array(
            [
                s * self.alpha_a,
                s * self.alpha_b,
                s * self.c0a,
                s * self.c0b,
                s * self.c1a,
                s * self.c1b,
                s * self.k0,
                s * self.k1,
                self.x0,
                self.beta,
                self.gamma,
                self.A,
                self.n,
                self.v_max,
                self.eta,
                self.c_sky,
            ]
        )


#: the control element types (codes 8+), for contract tests
CONTROL_ELEMENT_TYPES = (SemiActiveDamper, PIDActuator, SemiActiveMRDamper)
