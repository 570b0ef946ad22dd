"""The assembled system: the one seam between a model and every analysis.

:func:`assemble` turns a :class:`~ridelab.model.vehicle.VehicleModel` at a speed into an
:class:`AssembledSystem`: the static equilibrium, the labelled first-order state
``x = [q, q̇, z]``, the element and sensor maps, the one output map, the linear system, a
Python reference right-hand side and the compiled kernel. Analyses consume it and nothing else
of the model; it is built once per (model, speed) and cached (models are immutable values).

State vector and names
----------------------
``q`` are the DOFs measured from the zero-deflection reference (gravity included, m or rad —
``body.z``, ``body.theta``, ``wheel.z``), ``q̇`` their rates (``body.z_dot`` …) and ``z`` the
elements' internal states in element order (``front_suspension.z`` for a Bouc–Wen spring,
``front_mr_damper.y`` …). Outputs are deviations from the static equilibrium except absolute
tyre contact forces.

Signals and outputs
-------------------
Every output is a fixed linear map ``y = S·s + y0`` of the signal vector
``s = [q − q_s, q̇, q̈, f − f_s, r, ṙ]`` (``f`` the element forces, ``r`` the road inputs):
the compiled kernels evaluate it during integration and the linear output matrices are
``S·Tx``, ``S·Tu`` (:meth:`~ridelab.model.assembly.LinearSystem.signal_matrices`).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

import numpy as np

from ridelab import validation as V
from ridelab.errors import ModelError, ParameterError, ParameterTypeError, parameter_error
from ridelab.model.assembly import (
    Equilibrium,
    LinearSystem,
    _element_vectors,
    _gravity_forces,
    _masses,
    build_linear,
    resolve_port,
    static_equilibrium,
    wheel_offsets,
)
from ridelab.model.elements.base import Linearization
from ridelab.model.elements.registry import kind_of
from ridelab.model.vehicle import VehicleModel

__all__ = ["AssembledSystem", "OutputMap", "assemble", "output_map", "check_model"]


def _frozen(a, dtype=float) -> np.ndarray:
    a = np.array(a, dtype=dtype)
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class OutputMap:
    """Outputs as linear maps of the signal vector ``s = [q − q_s, q̇, q̈, f − f_s, r, ṙ]``.

    Attributes
    ----------
    names : tuple of str
        Output names.
    S : ndarray, shape (n_out, 3 n_dof + n_el + 2 n_road)
        ``y = S s + y0``.
    y0 : ndarray, shape (n_out,)
        Constant part (the static contact force of absolute contact-force outputs), N.
    units, kinds : mapping of str to str
        SI unit and kind (:data:`ridelab.model.OUTPUT_KINDS`) of each output.
    elements : mapping of str to str
        The element behind each force output.
    """

    names: tuple[str, ...]
    S: np.ndarray
    y0: np.ndarray
    units: Mapping[str, str]
    kinds: Mapping[str, str]
    elements: Mapping[str, str]


def output_map(
    model: VehicleModel, outputs: Sequence[str], static_forces: np.ndarray | None = None
) -> OutputMap:
    """The output map of the named outputs of a model (unknown names raise
    :class:`~ridelab.errors.UnknownOutputError` listing the available ones).

    Parameters
    ----------
    model : VehicleModel
        The model.
    outputs : sequence of str
        Output names.
    static_forces : ndarray, optional
        Static element forces, N (the constant of absolute contact-force outputs; 0 if None).
    """
    n = len(model.dof_names)
    names = [e.name for e in model.elements]
    n_el, nr = len(names), len(model.road_inputs)
    S = np.zeros((len(outputs), 3 * n + n_el + 2 * nr))
    y0 = np.zeros(len(outputs))
    units, kinds, elements = {}, {}, {}
    sig_r = 3 * n + n_el
    for i, name in enumerate(outputs):
        o = model.output(name)
        units[name], kinds[name] = o.unit, o.kind
        if o.kind in ("acceleration", "displacement", "velocity"):
            g, h = resolve_port(model, o.port)
            if o.kind == "displacement":
                S[i, :n], S[i, sig_r : sig_r + nr] = g, h
            elif o.kind == "velocity":
                S[i, n : 2 * n], S[i, sig_r + nr :] = g, h
            else:
                if np.any(h):
                    raise ModelError(
                        f"output {name!r}: accelerations of road ports are not available"
                    )
                S[i, 2 * n : 3 * n] = g
        else:
            if o.element is None:  # a ValueError (None is not in names) before
                raise ModelError(f"output {name!r}: a {o.kind} output needs an element")
            e = names.index(o.element)
            elements[name] = o.element
            S[i, 3 * n + e] = 1.0 if o.kind == "element_force" else -1.0
            if o.kind == "contact_force" and static_forces is not None:
                y0[i] = -static_forces[e]
    return OutputMap(
        names=tuple(outputs),
        S=_frozen(S),
        y0=_frozen(y0),
        units=MappingProxyType(units),
        kinds=MappingProxyType(kinds),
        elements=MappingProxyType(elements),
    )


def check_model(model: Any) -> VehicleModel:
    """Raise :class:`ParameterTypeError` unless ``model`` is a :class:`VehicleModel`."""
    if not isinstance(model, VehicleModel):
        raise ParameterTypeError(
            f"model = {model!r} ({type(model).__name__}): expected a ridelab VehicleModel "
            "(e.g. rl.preset('seed000-calibrated-half-car'))"
        )
    return model


@dataclass(frozen=True, eq=False)
class AssembledSystem:
    """A model at a speed, assembled about its static equilibrium (build it with
    :func:`assemble`).

    Attributes
    ----------
    model : VehicleModel
        The model.
    speed : float
        Vehicle speed, m/s.
    equilibrium : Equilibrium
        Static equilibrium: DOFs, element deflections, forces, tyre loads, settled internal
        states.
    dof_names, state_names : tuple of str
        DOF names (``body.z`` …) and the names of the first-order state ``[q, q̇, z]``.
    state_units : tuple of str
        SI unit of each state.
    road_names : tuple of str
        Road-input (wheel) names.
    offsets : ndarray, shape (n_road,)
        Distance of each wheel behind the first one, m (delays ``offsets / speed``).
    tracks : ndarray of int, shape (n_road,)
        Track of each wheel (0 left/only, 1 right).
    G, H : ndarray, shapes (n_el, n_dof), (n_el, n_road)
        Each element's deflection ``δ = G q + H r``.
    GS, HS : ndarray, same shapes
        Each control element's sensor port (zero rows for passive elements).
    sensor_elements : ndarray of int
        Indices of the elements with a sensor.
    type_codes : ndarray of int, shape (n_el,)
        Registry type code of each element.
    params : tuple of ndarray
        Each element's parameter row at this speed and equilibrium (its law's ``p``).
    state_offset, n_states : ndarray of int, shape (n_el,)
        Each element's first internal state (index into ``z``) and their number.
    mass : ndarray, shape (n_dof,)
        Mass or inertia of each DOF at equilibrium, kg or kg·m².
    mass_poly : ndarray, shape (n_dof, 2)
        ``(m1, m2)`` of ``m(r) = mass + m1·r + m2·r²``, r the DOF's deviation.
    gravity_force : ndarray, shape (n_dof,)
        Gravity generalized forces, N.
    static_deflection, static_force : ndarray, shape (n_el,)
        Static element deflections (m) and forces (N).
    x_static : ndarray, shape (n_x,)
        The state at rest in equilibrium.
    sensor_static : ndarray, shape (n_el,)
        Sensor-port displacement at equilibrium, m.
    """

    model: VehicleModel
    speed: float
    equilibrium: Equilibrium
    dof_names: tuple[str, ...]
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    road_names: tuple[str, ...]
    offsets: np.ndarray
    tracks: np.ndarray
    G: np.ndarray
    H: np.ndarray
    GS: np.ndarray
    HS: np.ndarray
    sensor_elements: np.ndarray
    type_codes: np.ndarray
    params: tuple[np.ndarray, ...]
    state_offset: np.ndarray
    n_states: np.ndarray
    mass: np.ndarray
    mass_poly: np.ndarray
    gravity_force: np.ndarray
    static_deflection: np.ndarray
    static_force: np.ndarray
    x_static: np.ndarray
    sensor_static: np.ndarray
    _cache: dict = field(default_factory=dict, repr=False)

    # --- sizes and labels -------------------------------------------------------------------
    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    @property
    def n_x(self) -> int:
        """Length of the first-order state."""
        return len(self.state_names)

    @property
    def n_elements(self) -> int:
        return len(self.model.elements)

    @property
    def n_road(self) -> int:
        return len(self.road_names)

    @property
    def element_names(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.model.elements)

    @property
    def delays(self) -> np.ndarray:
        """Delay of each wheel behind the first one, s (0 at standstill)."""
        return self.offsets / self.speed if self.speed > 0 else np.zeros_like(self.offsets)

    # --- outputs ----------------------------------------------------------------------------
    def outputs(self, names: Sequence[str] | None = None) -> tuple[str, ...]:
        """Validated output names (default: every output of the model)."""
        if names is None:
            return self.model.output_names
        if isinstance(names, str):
            names = [names]
        names = tuple(names)
        if not names:
            raise ParameterError("outputs = (): give at least one output name (or None for all)")
        for o in names:
            self.model.output(o)  # UnknownOutputError naming the available outputs
        if len(set(names)) != len(names):
            raise parameter_error("outputs", names, "must not repeat a name")
        return names

    def output_map(self, names: Sequence[str] | None = None) -> OutputMap:
        """The output map of the named outputs (default all), cached."""
        names = self.outputs(names)
        key = ("output_map", names)
        if key not in self._cache:
            self._cache[key] = output_map(self.model, names, self.static_force)
        return self._cache[key]

    # --- linear system ----------------------------------------------------------------------
    def linear(
        self,
        coefficients: Mapping[str, Linearization] | None = None,
        *,
        about: Literal["equilibrium", "origin"] = "equilibrium",
    ) -> LinearSystem:
        """The linear system about the equilibrium (tangents, or the given per-element
        ``coefficients``), or its linear part about the origin (``about="origin"``).

        Without ``coefficients`` the result is cached.
        """
        if about not in ("equilibrium", "origin"):
            raise parameter_error("about", about, "must be 'equilibrium' or 'origin'")
        key = ("linear", about)
        if coefficients is None and key in self._cache:
            return self._cache[key]
        eq = self.equilibrium if about == "equilibrium" else None
        lin = build_linear(
            self.model,
            G=self.G,
            H=self.H,
            q0=self.equilibrium.q if eq is not None else np.zeros(self.n_dof),
            speed=self.speed,
            about=about,
            coefficients=None if coefficients is None else dict(coefficients),
            equilibrium=eq,
            assembled=self,
        )
        if coefficients is None:
            self._cache[key] = lin
        return lin

    def highest_rate(self) -> float:
        """Largest ``|λ|`` (1/s) of the system linearized about its equilibrium, cached."""
        if "highest_rate" not in self._cache:
            A, _ = self.linear().state_space()
            lam = np.abs(np.linalg.eigvals(A)) if A.size else np.zeros(1)
            self._cache["highest_rate"] = float(lam.max(initial=0.0))
        return self._cache["highest_rate"]

    # --- states -----------------------------------------------------------------------------
    def initial_state(self, spec=None) -> np.ndarray:
        """A full state vector from ``spec``.

        Parameters
        ----------
        spec : None, mapping of str to float, or array_like
            None: the static equilibrium at rest. A mapping ``{state_name: value}`` sets
            those states (SI units, displacements from the zero-deflection reference, gravity
            included); the others keep their equilibrium values. An array gives every state
            in the order of :attr:`state_names`.

        Returns
        -------
        ndarray, shape (n_x,)
        """
        x = self.x_static.copy()
        if spec is None:
            return x
        if isinstance(spec, Mapping):
            index = {n: i for i, n in enumerate(self.state_names)}
            for name, value in spec.items():
                if name not in index:
                    raise ParameterError(
                        f"initial_state[{name!r}]: model {self.model.name!r} has no state "
                        f"{name!r} (states: {', '.join(self.state_names)})"
                    )
                x[index[name]] = V.real(f"initial_state[{name!r}]", value)
            return x
        arr = V.real_array("initial_state", spec)  # a mapping was handled above
        if arr.shape != (self.n_x,):
            raise ParameterError(
                f"initial_state has shape {arr.shape}: expected ({self.n_x},), one value per "
                f"state in the order {', '.join(self.state_names)}"
            )
        return arr

    # --- reference right-hand side ----------------------------------------------------------
    def forces(self, x, r, rd):
        """Element forces (N, tension positive) and internal-state rates at states ``x``
        (shape (..., n_x)) with road inputs ``r``, ``rd`` (shape (..., n_road)), from the
        elements' Python laws — the reference implementation.

        Returns
        -------
        f : ndarray, shape (..., n_el)
        zdot : ndarray, shape (..., n_z)
        """
        x = np.asarray(x, float)
        r = np.asarray(r, float)
        rd = np.asarray(rd, float)
        n = self.n_dof
        q, qd, z = x[..., :n], x[..., n : 2 * n], x[..., 2 * n :]
        d = q @ self.G.T + r @ self.H.T
        v = qd @ self.G.T + rd @ self.H.T
        f = np.empty(d.shape)
        zdot = np.empty(z.shape)
        for e, el in enumerate(self.model.elements):
            o, ns = self.state_offset[e], self.n_states[e]
            ze = z[..., o : o + ns] if ns else None
            kw = {}
            if el.sensor_port is not None:
                kw["y"] = q @ self.GS[e] + r @ self.HS[e] - self.sensor_static[e]
                kw["ydot"] = qd @ self.GS[e] + rd @ self.HS[e]
            static = self.static_deflection[e]
            f[..., e] = el.force(d[..., e], v[..., e], ze, speed=self.speed, static=static, **kw)
            if ns:
                zdot[..., o : o + ns] = el.state_rate(d[..., e], v[..., e], ze, **kw)
        return f, zdot

    def rhs(self, t, x, r, rd, load=None) -> np.ndarray:
        """``ẋ`` at states ``x`` (shape (..., n_x)) with road inputs ``r``, ``rd`` — the Python
        reference right-hand side of ``M(q) q̈ = −Gᵀ f + F_g + load``, ``ż = φ(δ, δ̇, z)``.

        Parameters
        ----------
        t : float
            Time, s (unused: the excitation enters through ``r``, ``rd`` and ``load``).
        x : array_like, shape (..., n_x)
            States.
        r, rd : array_like, shape (..., n_road)
            Road elevation (m) and rate (m/s) under each wheel.
        load : array_like, shape (..., n_dof), optional
            External generalized forces, N or N·m.
        """
        x = np.asarray(x, float)
        n = self.n_dof
        f, zdot = self.forces(x, r, rd)
        gen = self.gravity_force - f @ self.G
        if load is not None:
            gen = gen + np.asarray(load, float)
        dq = x[..., :n] - self.equilibrium.q
        m = self.mass + dq * (self.mass_poly[:, 0] + dq * self.mass_poly[:, 1])
        return np.concatenate([x[..., n : 2 * n], gen / m, zdot], axis=-1)

    # --- compiled backend -------------------------------------------------------------------
    @property
    def kernel(self):
        """The compiled kernel of this system (:class:`ridelab.kernels.Kernel`), built on
        first use and cached."""
        if "kernel" not in self._cache:
            from ridelab.kernels import Kernel

            self._cache["kernel"] = Kernel(self)
        return self._cache["kernel"]

    def __repr__(self) -> str:
        return (
            f"AssembledSystem({self.model.name!r}, speed={self.speed:g} m/s, "
            f"states={list(self.state_names)})"
        )


def assemble(
    model: VehicleModel, *, speed: float = 0.0, require_stable: bool = True
) -> AssembledSystem:
    """Assemble a model at a speed about its static equilibrium (cached per (model, speed)).

    Parameters
    ----------
    model : VehicleModel
        The model (immutable; the result is cached on it).
    speed : float
        Vehicle speed, m/s (>= 0): speed-dependent tyres and the wheels' delays.
    require_stable : bool
        Raise :class:`~ridelab.errors.EquilibriumError` when the static equilibrium is
        unstable (default). The nonlinear periodic analyses pass False: a bistable oscillator's
        saddle is a valid reference for states given explicitly.

    Returns
    -------
    AssembledSystem

    Raises
    ------
    ParameterTypeError
        ``model`` is not a :class:`VehicleModel`, or ``speed`` not a number.
    ParameterError
        Negative or non-finite speed.
    EquilibriumError
        No stable static equilibrium.

    Examples
    --------
    >>> import ridelab as rl
    >>> sys = rl.assemble(rl.preset("bifurcation-quarter-car"), speed=0.0)
    >>> sys.state_names
    ('body.z', 'wheel.z', 'body.z_dot', 'wheel.z_dot')
    """
    check_model(model)
    speed = V.real("speed", speed, "m/s", "nonnegative")
    try:
        system = _assemble_cached(model, speed)
    except TypeError:  # an unhashable hand-built model: assemble without caching
        system = _assemble(model, speed)
    if require_stable:
        static_equilibrium(model, speed=speed)  # memoized: raises if it is not stable
    return system


@functools.lru_cache(maxsize=64)
def _assemble_cached(model: VehicleModel, speed: float) -> AssembledSystem:
    return _assemble(model, speed)


def _assemble(model: VehicleModel, speed: float) -> AssembledSystem:
    eq = static_equilibrium(model, speed=speed, require_stable=False)
    els = model.elements
    kinds = [kind_of(e) for e in els]
    G, H = _element_vectors(model)
    n_el, n = G.shape
    nr = H.shape[1]
    GS, HS = np.zeros((n_el, n)), np.zeros((n_el, nr))
    for i, e in enumerate(els):
        if e.sensor_port is not None:
            GS[i], HS[i] = resolve_port(model, e.sensor_port)
    ns = np.array([k.n_states for k in kinds], dtype=np.int64)
    defl = np.array([eq.deflections[e.name] for e in els])
    rows = tuple(
        _frozen(e.parameter_row(speed=speed, static=float(defl[i]))) for i, e in enumerate(els)
    )
    for k, row in zip(kinds, rows, strict=True):
        if row.size != k.n_params:  # pragma: no cover - a programming error
            raise ModelError(
                f"{k.name}: parameter row of {row.size} values, its law reads {k.n_params}"
            )
    names, units = [], []
    for b in model.bodies:
        names += list(b.dofs)
        units += list(b.dof_units())
    names += [f"{d}_dot" for d in model.dof_names]
    units += [f"{u}/s" for u in units[:n]]
    x0 = [eq.q, np.zeros(n)]
    for e in els:
        if e.n_states:
            labels = e.state_names or tuple(f"z{j}" for j in range(e.n_states))
            names += [f"{e.name}.{lab}" for lab in labels]
            units += list(e.state_units or ("-",) * e.n_states)
            x0.append(eq.states[e.name])
    poly = [c for b in model.bodies for c in b.mass_polynomials()]
    return AssembledSystem(
        model=model,
        speed=speed,
        equilibrium=eq,
        dof_names=model.dof_names,
        state_names=tuple(names),
        state_units=tuple(units),
        road_names=tuple(r.name for r in model.road_inputs),
        offsets=_frozen(wheel_offsets(model)),
        tracks=_frozen([r.track for r in model.road_inputs], dtype=np.int64),
        G=_frozen(G),
        H=_frozen(H),
        GS=_frozen(GS),
        HS=_frozen(HS),
        sensor_elements=_frozen([i for i, k in enumerate(kinds) if k.control], dtype=np.int64),
        type_codes=_frozen([k.code for k in kinds], dtype=np.int64),
        params=rows,
        state_offset=_frozen(np.cumsum(ns) - ns, dtype=np.int64),
        n_states=_frozen(ns, dtype=np.int64),
        mass=_frozen(_masses(model)),
        mass_poly=_frozen(np.array(poly, float).reshape(n, 2)),
        gravity_force=_frozen(_gravity_forces(model)),
        static_deflection=_frozen(defl),
        static_force=_frozen([eq.forces[e.name] for e in els]),
        x_static=_frozen(np.concatenate(x0)),
        sensor_static=_frozen(GS @ eq.q),
    )
