"""The element contract.

An element joins two ports, ``top`` and ``bottom``, and sees the relative displacement
``δ = x_top − x_bottom`` (m) and velocity ``δ̇`` (m/s). Its force ``f(δ, δ̇, z)`` (N) is
*tension-positive*: it pulls the two ports together when positive, and enters the equations of
motion as ``−g f`` on the top side (virtual work). Elements with internal states ``z`` also give
``ż = φ(δ, δ̇, z)``.

Each element law is written once, as the element's scalar *compiled law* (``law``, a plain
function numba compiles; see :mod:`ridelab.model.elements.registry`); everything else reads it.
Every element type has the same operations, which one shared contract test checks:

``force(d, v, z, speed, static)`` and ``state_rate(d, v, z)``
    time-domain force (N) and internal-state derivative (shape ``(..., n_states)``), vectorized
    over arrays: the compiled law evaluated by :meth:`Element.law_values` (the reference the
    compiled kernels are checked against; it cannot drift from them);
``tangent(d, v, z, speed)``
    the linear coefficients about a state (for modes and FRFs), a :class:`Linearization`;
``equivalent_linear(stats, speed)``
    Gaussian equivalent-linear coefficients given means and covariances of ``(δ, δ̇, z…)``;
``describing_function(amplitude, omega, mean, speed)``
    first-harmonic complex gain for ``δ = mean + amplitude·cos(ωt)``, computed once for every
    type by alternating frequency–time on the law (never overridden).

Recipe for a new element type (copy :mod:`ridelab.model.elements.linear`, or
:mod:`ridelab.model.elements.boucwen` for one with internal states):

1. write its compiled law ``law(p…, d, v, ys, vs, z…) -> (f, ż…)``: scalar code that also runs
   on arrays, so with :func:`~ridelab.model.elements.scalar.select`, ``minimum`` and
   ``maximum`` where it would branch on ``(d, v, ys, vs, z)`` (a branch on a parameter is
   fine); a piece shared with another law goes in a
   :func:`~ridelab.model.elements.scalar.scalar_helper`;
2. subclass :class:`Element` (or :class:`MemorylessElement` for a law in ``(δ, δ̇)`` only)
   with the parameters as :func:`~ridelab.model.params.param` fields, ``law =
   staticmethod(<law>)``, a unique ``type_code``, ``n_states``/``state_names``/
   ``state_units``, and :meth:`Element.parameter_row` in the order the law reads;
3. give ``tangent`` and ``equivalent_linear`` (``derivatives`` for a memoryless element), and
   ``rest_states`` where the rest state is not zero;
4. add an ``ElementKind`` to ``ELEMENT_KINDS`` in :mod:`ridelab.model.elements.registry` and a
   sample to ``tests/model/test_element_contract.py``.

``static`` is the element's static deflection δ_s (m) at the reference state of the assembled
system (:func:`ridelab.model.assemble`). Laws written about the static equilibrium (the
Bouc–Wen spring) read it; every other element ignores it. It is an argument, never a parameter:
the model stays the same value whatever its equilibrium.
"""

from __future__ import annotations

import functools
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ridelab.errors import ConvergenceError, ParameterError
from ridelab.model.params import validate_fields
from ridelab.model.ports import Port

__all__ = [
    "Element",
    "Linearization",
    "GaussianStats",
    "MemorylessElement",
    "gauss_hermite_2d",
    "covariance_condition",
]

#: phases of one period sampled by the describing function (alternating frequency–time)
_AFT_SAMPLES = 256


def _full(x, shape: tuple[int, ...]) -> np.ndarray:
    """``x`` as a float array of ``shape`` (a fresh array where it had to be broadcast)."""
    x = np.asarray(x, float)
    return x if x.shape == shape else np.broadcast_to(x, shape).copy()


def covariance_condition(cov: np.ndarray) -> float:
    """Condition number ``λ_max/λ_min`` of a symmetric covariance matrix (the 2-norm condition
    number where it is positive definite; inf where it is singular or indefinite). Closed form
    for 2×2 (the equivalent linearization asks for it every iteration)."""
    cov = np.asarray(cov, float)
    if cov.shape == (2, 2):
        a, b, d = float(cov[0, 0]), 0.5 * float(cov[0, 1] + cov[1, 0]), float(cov[1, 1])
        half = 0.5 * (a + d)
        r = float(np.hypot(0.5 * (a - d), b))
        lo, hi = half - r, half + r
    else:
        lam = np.linalg.eigvalsh(0.5 * (cov + cov.T))
        lo, hi = float(lam[0]), float(lam[-1])
    if not lo > 0.0:
        return float("inf")
    return hi / lo


@dataclass(frozen=True)
class Linearization:
    """Linear coefficients of an element about a state (or in the Gaussian-equivalent sense).

    ``f ≈ f0 + k·δ' + c·δ̇' + kz·z'`` and ``ż ≈ rate_d·δ' + rate_v·δ̇' + rate_z·z'`` where primes are
    deviations from the linearization point.

    Attributes
    ----------
    k : float
        Stiffness, N/m.
    c : float
        Damping, N·s/m.
    f0 : float
        Force at the linearization point (or mean force), N.
    kz : ndarray, shape (n_states,)
        Force per unit internal state, N per state unit.
    rate_d, rate_v : ndarray, shape (n_states,)
        Internal-state rate per unit displacement (1/s per m) and per unit velocity (per m).
    rate_z : ndarray, shape (n_states, n_states)
        Internal-state rate per unit internal state, 1/s.
    ks, cs : float
        Force per unit sensor displacement and per unit sensor velocity of a control element
        (``y_s``, ``v_s``; units per their sensor ports, 1 for an actuator's feedback ports).
    rate_ys, rate_vs : ndarray, shape (n_states,) or None
        Internal-state rates per unit sensor displacement and velocity; None = zeros.
    ku : float
        Force per unit command of an actuated element (−1 for an ideal actuator: the command
        pushes ``top`` up), N/N.
    rate_u : ndarray, shape (n_states,) or None
        Internal-state rates per unit command; None = zeros.
    """

    k: float
    c: float
    f0: float = 0.0
    kz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rate_d: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rate_v: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rate_z: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    ks: float = 0.0
    cs: float = 0.0
    rate_ys: np.ndarray | None = None
    rate_vs: np.ndarray | None = None
    ku: float = 0.0
    rate_u: np.ndarray | None = None

    @property
    def n_states(self) -> int:
        return len(self.kz)

    def sensor_rates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(rate_ys, rate_vs, rate_u)`` with None as zeros, each shape (n_states,)."""
        ns = self.n_states

        def full(a):
            return np.zeros(ns) if a is None else np.asarray(a, float)

        return full(self.rate_ys), full(self.rate_vs), full(self.rate_u)

    def as_vector(self) -> np.ndarray:
        """All coefficients in one vector (for convergence checks of iterations)."""
        return np.concatenate(
            [[self.k, self.c], self.kz, self.rate_d, self.rate_v, self.rate_z.ravel()]
        )


@dataclass(frozen=True)
class GaussianStats:
    """Gaussian statistics of an element's kinematic variables ``(δ, δ̇, z_1, …)`` (and its
    sensor signals ``(y_s, v_s)`` last, for an element with ``sensor_statistics``).

    Attributes
    ----------
    mean : ndarray, shape (2 + n_states,)
        Means, in m, m/s and the state units.
    cov : ndarray, shape (2 + n_states, 2 + n_states)
        Covariance matrix.
    """

    mean: np.ndarray
    cov: np.ndarray

    @property
    def std(self) -> np.ndarray:
        return np.sqrt(np.clip(np.diag(self.cov), 0.0, None))


@functools.lru_cache(maxsize=16)
def standard_gauss_hermite(order: int, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """The tensor Gauss–Hermite rule of a standard normal vector in ``dim`` dimensions
    (cached, read-only): nodes of shape (dim, order**dim) and weights summing to 1."""
    t, wt = np.polynomial.hermite_e.hermegauss(order)
    wt = wt / wt.sum()
    pts = np.stack([g.ravel() for g in np.meshgrid(*([t] * dim), indexing="ij")])
    w = np.prod(np.meshgrid(*([wt] * dim), indexing="ij"), axis=0).ravel()
    pts.setflags(write=False)
    w.setflags(write=False)
    return pts, w


def gauss_hermite_2d(mean: np.ndarray, cov: np.ndarray, order: int = 24):
    """Nodes and weights for E[g(x)] with x ~ N(mean, cov) in two dimensions.

    Returns
    -------
    x1, x2, w : ndarray
        Flattened node coordinates and weights summing to 1.
    """
    pts, w = standard_gauss_hermite(order, 2)
    cov = np.asarray(cov, float) + 1e-300 * np.eye(2)
    # eigen-factor tolerates a singular covariance (e.g. a zero-velocity state)
    lam, vec = np.linalg.eigh(cov)
    L = vec * np.sqrt(np.clip(lam, 0.0, None))
    x = np.asarray(mean, float)[:, None] + L @ pts
    return x[0], x[1], w


@dataclass(frozen=True, kw_only=True)
class Element(ABC):
    """Abstract element joining ``top`` and ``bottom``; subclasses add parameter fields.

    Parameters
    ----------
    name : str
        Element name (parameter paths are ``"name.parameter"``).
    top, bottom : Port
        The ports the element joins; it sees ``δ = x_top − x_bottom``, m.
    """

    name: str
    top: Port
    bottom: Port
    n_states: ClassVar[int] = 0
    type_code: ClassVar[int]
    #: True when the element cannot generate energy (dissipation test of the contract)
    passive: ClassVar[bool] = True
    #: True when the element is linear in (δ, δ̇) with constant coefficients
    is_linear: ClassVar[bool] = False
    #: names of the internal states, e.g. ("z",) (state ``<element>.z`` of the assembled system)
    state_names: ClassVar[tuple[str, ...]] = ()
    #: SI unit of each internal state, e.g. ("m",)
    state_units: ClassVar[tuple[str, ...]] = ()
    #: True for a road-contact element whose contact load is ``−force`` (a tyre)
    contact: ClassVar[bool] = False
    #: True for a control element: its law also reads the sensor port's motion (``y``, ``ydot``)
    control: ClassVar[bool] = False
    #: True for an element driven by a command (an actuator: an input of linear systems)
    actuated: ClassVar[bool] = False
    #: True when the element's Gaussian statistics (:class:`GaussianStats`) also hold its
    #: sensor signals ``(y_s, v_s)`` as their last two variables (statistical linearization
    #: of a law in its sensors: an actuator's saturation)
    sensor_statistics: ClassVar[bool] = False
    #: the compiled law (:mod:`ridelab.model.elements.registry`), ``staticmethod(<law>)``
    law: ClassVar[Callable[..., tuple]]

    def __post_init__(self) -> None:
        validate_fields(self)
        self._check()

    def _check(self) -> None:  # noqa: B027 - optional hook, most elements have no such rule
        """Cross-parameter rules (override)."""

    @property
    def port(self) -> Port:
        """The relative-displacement port ``top − bottom``."""
        return self.top - self.bottom

    @property
    def sensor_port(self) -> Port | None:
        """The port a control element measures; None for passive elements."""
        return None

    @property
    def velocity_sensor_port(self) -> Port | None:
        """The port whose velocity a control element reads (``ydot``): :attr:`sensor_port`
        unless the element separates them (an actuator's velocity feedback)."""
        return self.sensor_port

    # --- time domain -----------------------------------------------------------------------
    def law_values(
        self, d, v, z=None, *, speed: float = 0.0, static: float = 0.0, y=0.0, ydot=0.0
    ) -> tuple[np.ndarray, np.ndarray]:
        """The compiled law ``law`` evaluated over arrays: the reference time-domain law.

        Parameters
        ----------
        d, v : array_like
            Deflection (m) and its rate (m/s).
        z : array_like or None, shape (..., n_states)
            Internal states; None = :meth:`rest_states` of ``d``.
        speed : float
            Vehicle speed, m/s.
        static : float
            Static deflection, m.
        y, ydot : array_like
            The sensor port's displacement from equilibrium (m) and absolute velocity (m/s);
            read by control elements only.

        Returns
        -------
        f : ndarray
            Tension-positive force, N, of the broadcast shape of the inputs.
        rate : ndarray, shape (..., n_states)
            Internal-state rates.
        """
        d = np.asarray(d, float)
        v = np.asarray(v, float)
        z = self.rest_states(d) if z is None else np.asarray(z, float)
        ns = self.n_states
        zs = [z[..., i] for i in range(ns)]
        arrays = [d, v, *zs]
        sens: list = [0.0, 0.0]
        if self.control:
            sens = [np.asarray(y, float), np.asarray(ydot, float)]
            arrays += sens
        shape = d.shape
        if any(a.shape != shape for a in arrays):
            shape = np.broadcast_shapes(*(a.shape for a in arrays))
        out = type(self).law(*self.parameter_row(speed=speed, static=static), d, v, *sens, *zs)
        f = _full(out[0], shape)
        if not ns:
            return f, np.zeros(shape + (0,))
        return f, np.stack([_full(r, shape) for r in out[1:]], axis=-1)

    def force(
        self, d, v=0.0, z=None, *, speed: float = 0.0, static: float = 0.0, y=0.0, ydot=0.0
    ) -> np.ndarray:
        """Tension-positive force, N, for deflection ``d`` (m) and rate ``v`` (m/s) (the
        compiled law, :meth:`law_values`)."""
        return self.law_values(d, v, z, speed=speed, static=static, y=y, ydot=ydot)[0]

    def state_rate(self, d, v, z, *, y=0.0, ydot=0.0) -> np.ndarray:
        """Internal-state derivative, shape ``(..., n_states)`` (the compiled law,
        :meth:`law_values`); empty for stateless elements."""
        if not self.n_states:
            return np.zeros(np.shape(d) + (0,))
        return self.law_values(d, v, z, y=y, ydot=ydot)[1]

    def state_scale(self) -> tuple[float, ...]:
        """Scale of each internal state against the integrators' divergence limit (a limit
        of 1000 is 1000 state units times this): 1 by default, where a state's size is
        that of a displacement or velocity."""
        return (1.0,) * self.n_states

    def rest_states(self, d) -> np.ndarray:
        """Internal states at rest with deflection ``d`` (m, a scalar or an array), shape
        ``np.shape(d) + (n_states,)`` (zeros by default)."""
        return np.zeros(np.shape(d) + (self.n_states,))

    def static_force(self, d: float, *, speed: float = 0.0) -> float:
        """Force at rest with deflection ``d`` (used by the static-equilibrium solver), N."""
        return float(
            self.force(np.float64(d), np.float64(0.0), self.rest_states(d), speed=speed, static=d)
        )

    def static_stiffness(self, d: float, *, speed: float = 0.0) -> float:
        """d(static_force)/d(deflection) at ``d``, N/m (central difference by default)."""
        h = 1e-7 * max(1.0, abs(d))
        return (self.static_force(d + h, speed=speed) - self.static_force(d - h, speed=speed)) / (
            2 * h
        )

    # --- linear and equivalent-linear ------------------------------------------------------
    @abstractmethod
    def tangent(
        self, d: float, v: float = 0.0, z=None, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        """Linear coefficients about the state ``(d, v, z)``."""

    @abstractmethod
    def equivalent_linear(
        self, stats: GaussianStats, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        """Gaussian equivalent-linear coefficients (statistical linearization)."""

    def describing_function(
        self,
        amplitude: float,
        omega: float,
        mean: float = 0.0,
        *,
        speed: float = 0.0,
        static: float = 0.0,
    ) -> complex:
        """First-harmonic gain ``N`` of the force for ``δ = mean + amplitude·cos(ωt)``, by
        alternating frequency–time on the compiled law.

        The force's fundamental is ``Re(N·amplitude·e^{iωt})``, so ``Re N`` is the equivalent
        stiffness (N/m) and ``Im N / ω`` the equivalent damping (N·s/m); ``π·amplitude²·Im N``
        is the energy the element dissipates per cycle (J). The law is sampled at 256 phases of
        one period; internal states are first brought to their periodic steady state
        (:meth:`periodic_states`). Control elements are seen with their sensor at rest.

        Parameters
        ----------
        amplitude : float
            Deflection amplitude, m (> 0).
        omega : float
            Angular frequency, rad/s (> 0).
        mean : float
            Mean deflection, m.
        speed : float
            Vehicle speed, m/s.
        static : float
            Static deflection, m.
        """
        if not amplitude > 0:
            raise ParameterError(f"amplitude = {amplitude!r}: must be > 0 (m)")
        if not omega > 0:
            raise ParameterError(f"omega = {omega!r}: must be > 0 (rad/s)")
        phi = 2 * np.pi * np.arange(_AFT_SAMPLES) / _AFT_SAMPLES
        d = mean + amplitude * np.cos(phi)
        v = -amplitude * omega * np.sin(phi)
        z = None
        if self.n_states:
            z = self.periodic_states(amplitude, omega, mean, speed=speed, static=static)
        f = self.law_values(d, v, z, speed=speed, static=static)[0]
        return complex(2.0 * np.mean(f * np.exp(-1j * phi)) / amplitude)

    def periodic_states(
        self,
        amplitude: float,
        omega: float,
        mean: float = 0.0,
        *,
        speed: float = 0.0,
        static: float = 0.0,
    ) -> np.ndarray:
        """Internal states on their periodic steady state under ``δ = mean + amplitude·cos(ωt)``
        at the 256 phases ``2πk/256`` (shape (256, n_states)): LSODA over the phase (the MR
        laws are stiff) from the rest state for two periods, then Newton on the period map
        (finite-difference monodromy, least squares where a state is neutral, e.g. an
        integrator) to a residual below 1e-9 of the state scale.

        Raises
        ------
        ConvergenceError
            Where the period map does not converge in 30 Newton steps.
        """
        from scipy.integrate import solve_ivp

        ns = self.n_states
        law = type(self).law
        row = self.parameter_row(speed=speed, static=static).tolist()

        def rhs(th, s):
            d = mean + amplitude * np.cos(th)
            v = -amplitude * omega * np.sin(th)
            return np.array(law(*row, d, v, 0.0, 0.0, *s)[1:]) / omega

        def period(s0, t_eval=None):
            sol = solve_ivp(rhs, (0.0, 2 * np.pi), s0, method="LSODA", t_eval=t_eval,
                            rtol=1e-10, atol=1e-12 * amplitude)  # fmt: skip
            if not sol.success:
                raise ConvergenceError(f"periodic_states of {self.name!r}: {sol.message}")
            return sol.y

        s = np.asarray(self.rest_states(mean), float)
        for _ in range(2):
            s = period(s)[:, -1]
        for _ in range(30):
            end = period(s)[:, -1]
            res = end - s
            scale = max(float(np.max(np.abs(s))), amplitude)
            if np.max(np.abs(res)) <= 1e-9 * scale:
                break
            jac = np.empty((ns, ns))
            for j in range(ns):
                h = 1e-7 * max(abs(s[j]), scale)
                sp = s.copy()
                sp[j] += h
                jac[:, j] = (period(sp)[:, -1] - end) / h
            step = np.linalg.lstsq(jac - np.eye(ns), -res, rcond=1e-10)[0]
            s = s + step
        else:
            raise ConvergenceError(
                f"periodic_states of {self.name!r}: the period map did not converge "
                f"(residual {np.max(np.abs(res)):.3g}) for amplitude = {amplitude!r} m, "
                f"omega = {omega!r} rad/s"
            )
        phi = 2 * np.pi * np.arange(_AFT_SAMPLES) / _AFT_SAMPLES
        return period(s, t_eval=phi).T

    # --- flat table ------------------------------------------------------------------------
    @abstractmethod
    def parameter_row(self, *, speed: float = 0.0, static: float = 0.0) -> np.ndarray:
        """Parameters in the order the element's compiled ``law`` reads them."""


class MemorylessElement(Element):
    """Element whose force depends only on ``(δ, δ̇)``: tangent by derivatives, equivalent
    linearization by Gauss–Hermite quadrature (Stein's lemma form, robust for kinks)."""

    @abstractmethod
    def derivatives(self, d, v, *, speed: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """``(∂f/∂δ, ∂f/∂δ̇)`` at arrays of states."""

    def tangent(
        self, d: float, v: float = 0.0, z=None, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        k, c = self.derivatives(np.float64(d), np.float64(v), speed=speed)
        f0 = self.force(np.float64(d), np.float64(v), speed=speed)
        return Linearization(k=float(k), c=float(c), f0=float(f0))

    def equivalent_linear(
        self, stats: GaussianStats, *, speed: float = 0.0, static: float = 0.0
    ) -> Linearization:
        mean = np.asarray(stats.mean, float)[:2]
        cov = np.asarray(stats.cov, float)[:2, :2]
        d, v, w = gauss_hermite_2d(mean, cov)
        f = self.force(d, v, speed=speed)
        f0 = float(w @ f)
        if self.is_linear:
            kk, cc = self.derivatives(np.float64(0.0), np.float64(0.0), speed=speed)
            return Linearization(k=float(kk), c=float(cc), f0=f0)
        # E[∇f] = Σ⁻¹ E[(x − μ) f] (Stein's lemma) where Σ is regular; tangent average otherwise
        std = np.sqrt(np.clip(np.diag(cov), 0, None))
        dk, dc = self.derivatives(d, v, speed=speed)
        grad = np.array([w @ dk, w @ dc])
        ok = std > 1e-300
        if ok.all() and covariance_condition(cov) < 1e10:
            xm = np.stack([d - mean[0], v - mean[1]])
            grad = np.linalg.solve(cov, xm @ (w * (f - f0)))
        return Linearization(k=float(grad[0]), c=float(grad[1]), f0=f0)
