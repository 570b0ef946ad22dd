"""The assembled system: the one seam between a model and every analysis.

:func:`assemble` turns a :class:`~ridelab.model.vehicle.VehicleModel` at a speed into an
:class:`AssembledSystem` about a reference state — its static equilibrium (default) or the
origin (``reference="origin"``: zero deflection, no gravity, how papers quote natural
frequencies): the labelled first-order state ``x = [q, q̇, z]``, the element and sensor maps,
the one output map, the :class:`LinearSystem`, a Python reference right-hand side and the
compiled kernel. Analyses consume it and nothing else of the model; it is built once per
(model, speed, reference) and cached (models are immutable values).

State vector and names
----------------------
``q`` are the DOFs measured from the zero-deflection reference (gravity included, m or rad —
``body.z``, ``body.theta``, ``wheel.z``), ``q̇`` their rates (``body.z_dot`` …) and ``z`` the
elements' internal states in element order, each named ``element.state`` from the element's
``state_names`` (``front_suspension.z`` for a Bouc–Wen spring, ``front_mr_damper.y`` …;
``element.z0``, ``element.z1`` … for an element that declares none). A linear system's states
are a subset of these (:attr:`LinearSystem.x_names`). Outputs are deviations from the
reference except absolute tyre contact forces.

Signals and outputs
-------------------
Every output is a fixed linear map ``y = S·s + y0`` of the signal vector
``s = [q − q_s, q̇, q̈, f − f_s, r, ṙ]`` (``f`` the element forces, ``r`` the road inputs;
:func:`~ridelab.model.outputs.signal_layout`): the compiled kernels evaluate it during
integration, :meth:`AssembledSystem.signals` builds it and the linear output matrices are
``S·Tx``, ``S·Tu`` (:meth:`LinearSystem.signal_matrices`).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ridelab import validation as V
from ridelab.errors import (
    EquilibriumError,
    ModelError,
    ParameterError,
    ParameterTypeError,
    parameter_error,
)
from ridelab.model.elements.base import Linearization
from ridelab.model.elements.registry import kind_of
from ridelab.model.equilibrium import Equilibrium, origin_reference, static_equilibrium
from ridelab.model.geometry import geometry
from ridelab.model.linear import linear_blocks
from ridelab.model.outputs import OutputMap, output_map, signal_layout
from ridelab.model.vehicle import VehicleModel

__all__ = [
    "AssembledSystem",
    "LinearSystem",
    "OutputMap",
    "assemble",
    "linearize",
    "output_map",
    "check_model",
    "REFERENCES",
]

#: the reference states a model is assembled about
REFERENCES = ("equilibrium", "origin")


def _frozen(a, dtype=float) -> np.ndarray:
    a = np.array(a, dtype=dtype)
    a.flags.writeable = False
    return a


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
    """A model at a speed, assembled about a reference state (build it with
    :func:`assemble`).

    Attributes
    ----------
    model : VehicleModel
        The model.
    speed : float
        Vehicle speed, m/s.
    equilibrium : Equilibrium
        The reference state: the static equilibrium (DOFs, element deflections, forces, tyre
        loads, settled internal states), or for ``reference="origin"`` the origin
        (:func:`~ridelab.model.equilibrium.origin_reference`).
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
        Gravity generalized forces, N (zero about the origin).
    static_deflection, static_force : ndarray, shape (n_el,)
        Static element deflections (m) and forces (N).
    x_static : ndarray, shape (n_x,)
        The state at rest in equilibrium.
    sensor_static : ndarray, shape (n_el,)
        Sensor-port displacement at equilibrium, m.
    reference : str
        ``"equilibrium"`` or ``"origin"`` (:data:`REFERENCES`).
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
    reference: str = "equilibrium"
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

    def signals(self, *, dq=None, qd=None, qdd=None, df=None, r=None, rd=None) -> np.ndarray:
        """The signal vector ``s = [q − q_s, q̇, q̈, f − f_s, r, ṙ]`` of the output map
        (``y = s @ S.T + y0``), from its pieces.

        Parameters
        ----------
        dq, qd, qdd : array_like, shape (..., n_dof), optional
            DOF deviations from the reference (m, rad), rates and accelerations.
        df : array_like, shape (..., n_el), optional
            Element force deviations from the reference, N.
        r, rd : array_like, shape (..., n_road), optional
            Road elevation (m) and rate (m/s) under each wheel.

        A piece left out is zero; the pieces broadcast over their leading axes.

        Returns
        -------
        ndarray, shape (..., n_signals)
        """
        at = signal_layout(self.n_dof, self.n_elements, self.n_road)
        pieces = {"dq": dq, "qd": qd, "qdd": qdd, "df": df, "r": r, "rd": rd}
        given = [np.asarray(v, float) for v in pieces.values() if v is not None]
        lead = np.broadcast_shapes(*(v.shape[:-1] for v in given)) if given else ()
        s = np.zeros((*lead, at["rd"].stop))
        for name, value in pieces.items():
            if value is not None:
                s[..., at[name]] = value
        return s

    # --- linear system ----------------------------------------------------------------------
    def linear(
        self,
        coefficients: Mapping[str, Linearization] | None = None,
        *,
        about: Literal["equilibrium", "origin"] | None = None,
    ) -> LinearSystem:
        """The linear system about this system's reference (the elements' tangents, or the
        given per-element ``coefficients``).

        Parameters
        ----------
        coefficients : mapping of str to Linearization, optional
            Per-element coefficients replacing the tangents (equivalent linearization).
            Without them the result is cached.
        about : {"equilibrium", "origin"}, optional
            Default: this system's :attr:`reference`. Another reference is the linear system
            of ``assemble(model, speed=speed, reference=about)``.
        """
        if about is not None and about != self.reference:
            V.choice("about", about, REFERENCES)
            other = assemble(self.model, speed=self.speed, reference=about)
            return other.linear(coefficients)
        if coefficients is None and "linear" in self._cache:
            return self._cache["linear"]
        blocks = linear_blocks(
            self.model.elements,
            self.G,
            self.H,
            self.static_deflection.tolist(),
            speed=self.speed,
            coefficients=None if coefficients is None else dict(coefficients),
        )
        names: list[str] = []
        owners: list[str] = []
        for e, el in enumerate(self.model.elements):
            if el.name in blocks.kept:
                first = 2 * self.n_dof + int(self.state_offset[e])
                names.extend(self.state_names[first + int(j)] for j in blocks.kept[el.name])
                owners.extend(el.name for _ in blocks.kept[el.name])
        lin = LinearSystem(
            model=self.model,
            dof_names=self.dof_names,
            state_names=tuple(names),
            M=np.diag(self.mass),
            C=blocks.C,
            K=blocks.K,
            Kr=blocks.Kr,
            Cr=blocks.Cr,
            Gz=blocks.Gz,
            Zq=blocks.Zq,
            Zv=blocks.Zv,
            Zz=blocks.Zz,
            Zr=blocks.Zr,
            Zrv=blocks.Zrv,
            element_coefficients=blocks.element_coefficients,
            state_maps=blocks.state_maps,
            equilibrium=self.equilibrium if self.reference == "equilibrium" else None,
            about=self.reference,
            speed=self.speed,
            G=self.G,
            H=self.H,
            assembled=self,
            state_elements=tuple(owners),
        )
        if coefficients is None:
            self._cache["linear"] = lin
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
            if ns:  # one evaluation of the law gives the force and the state rates
                fe, rate = el.law_values(d[..., e], v[..., e], ze, speed=self.speed,
                                         static=static, **kw)  # fmt: skip
                f[..., e] = fe
                zdot[..., o : o + ns] = rate
            else:
                f[..., e] = el.force(d[..., e], v[..., e], ze, speed=self.speed, static=static,
                                     **kw)  # fmt: skip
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
        ref = "" if self.reference == "equilibrium" else f", reference={self.reference!r}"
        return (
            f"AssembledSystem({self.model.name!r}, speed={self.speed:g} m/s{ref}, "
            f"states={list(self.state_names)})"
        )


def assemble(
    model: VehicleModel,
    *,
    speed: float = 0.0,
    reference: Literal["equilibrium", "origin"] = "equilibrium",
    require_stable: bool = True,
) -> AssembledSystem:
    """Assemble a model at a speed about a reference state (cached per (model, speed,
    reference)).

    Parameters
    ----------
    model : VehicleModel
        The model (immutable; the result is cached on it).
    speed : float
        Vehicle speed, m/s (>= 0): speed-dependent tyres and the wheels' delays.
    reference : {"equilibrium", "origin"}
        ``"equilibrium"`` (default): about the static equilibrium under gravity;
        ``"origin"``: about zero deflection without gravity (the linear part papers quote
        natural frequencies of; no equilibrium is solved).
    require_stable : bool
        Raise :class:`~ridelab.errors.EquilibriumError` when the static equilibrium is
        unstable (default; ignored about the origin). The nonlinear periodic analyses pass
        False: a bistable oscillator's saddle is a valid reference for states given
        explicitly.

    Returns
    -------
    AssembledSystem

    Raises
    ------
    ParameterTypeError
        ``model`` is not a :class:`VehicleModel`, or ``speed`` not a number.
    ParameterError
        Negative or non-finite speed, or an unknown ``reference``.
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
    V.choice("reference", reference, REFERENCES)
    try:
        system = _assemble_cached(model, speed, reference)
    except TypeError:  # an unhashable hand-built model: assemble without caching
        system = _assemble(model, speed, reference)
    if require_stable and reference == "equilibrium":
        static_equilibrium(model, speed=speed)  # memoized: raises if it is not stable
    return system


def linearize(
    model: VehicleModel,
    *,
    speed: float = 0.0,
    about: Literal["equilibrium", "origin"] = "equilibrium",
    coefficients: Mapping[str, Linearization] | None = None,
) -> LinearSystem:
    """The linear system of a model: ``rl.assemble(model, speed=speed,
    reference=about).linear(coefficients)``.

    Parameters
    ----------
    model : VehicleModel
        The model.
    speed : float
        Vehicle speed, m/s (speed-dependent tyres).
    about : {"equilibrium", "origin"}
        ``"equilibrium"``: tangent about the static equilibrium under gravity (default);
        ``"origin"``: the linear part about zero deflection without gravity (how papers quote
        natural frequencies; no equilibrium is solved).
    coefficients : mapping of str to Linearization, optional
        Per-element :class:`Linearization` overriding the tangent (equivalent linearization).
    """
    V.choice("about", about, REFERENCES)
    return assemble(model, speed=speed, reference=about).linear(coefficients)


@functools.lru_cache(maxsize=64)
def _assemble_cached(model: VehicleModel, speed: float, reference: str) -> AssembledSystem:
    return _assemble(model, speed, reference)


def _assemble(model: VehicleModel, speed: float, reference: str) -> AssembledSystem:
    if reference == "origin":
        eq = origin_reference(model, speed=speed)
    else:
        eq = static_equilibrium(model, speed=speed, require_stable=False)
    geo = geometry(model)
    els = model.elements
    kinds = [kind_of(e) for e in els]
    n = len(model.dof_names)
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
    gravity = geo.gravity_force if reference == "equilibrium" else np.zeros(n)
    return AssembledSystem(
        model=model,
        speed=speed,
        equilibrium=eq,
        dof_names=model.dof_names,
        state_names=tuple(names),
        state_units=tuple(units),
        road_names=tuple(r.name for r in model.road_inputs),
        offsets=_frozen(geo.offsets),
        tracks=_frozen(geo.tracks, dtype=np.int64),
        G=_frozen(geo.G),
        H=_frozen(geo.H),
        GS=_frozen(geo.GS),
        HS=_frozen(geo.HS),
        sensor_elements=_frozen([i for i, k in enumerate(kinds) if k.control], dtype=np.int64),
        type_codes=_frozen([k.code for k in kinds], dtype=np.int64),
        params=rows,
        state_offset=_frozen(np.cumsum(ns) - ns, dtype=np.int64),
        n_states=_frozen(ns, dtype=np.int64),
        mass=_frozen(geo.mass),
        mass_poly=_frozen(geo.mass_poly),
        gravity_force=_frozen(gravity),
        static_deflection=_frozen(defl),
        static_force=_frozen([eq.forces[e.name] for e in els]),
        x_static=_frozen(np.concatenate(x0)),
        sensor_static=_frozen(geo.GS @ eq.q),
        reference=reference,
    )


@dataclass(frozen=True)
class LinearSystem:
    """Linear(ized) equations of motion about a reference state.

    ``M q̈ + C q̇ + K q + Gz z = −Kr r − Cr ṙ`` and
    ``ż = Zq q + Zv q̇ + Zz z + Zr r + Zrv ṙ``, with ``q`` deviations from the reference (m, rad),
    ``z`` the internal states kept as first-order states (combinations that the linearization
    conserves, like a Bouc–Wen state at rest, ``z = A·δ``, are eliminated exactly; see
    :func:`~ridelab.model.linear.reduce_conserved_states` — ``state_maps[element] = (T, t)``
    gives the element's full states as ``T·(its kept states) + t·δ``),
    and ``r`` the road inputs (m). Every linear system comes from an :class:`AssembledSystem`
    (:meth:`AssembledSystem.linear`) and its states carry that system's names.

    The first-order form is ``ẋ = A x + B u`` with ``x = [q, q̇, z]`` and ``u = [r, ṙ]``.
    Outputs are ``y = Cy x + Dy u`` (:meth:`output_matrices`), derived from the model's one
    output map (:meth:`AssembledSystem.output_map`).

    Attributes
    ----------
    model : VehicleModel
        The linearized model.
    dof_names : tuple of str
        DOF names, in the order of ``q``.
    state_names : tuple of str
        Kept internal states, in the order of ``z``: names of the assembled system's states
        (``"front_mr_damper.z"``); :attr:`x_names` names all of ``x``.
    M, C, K : ndarray, shape (n_dof, n_dof)
        Mass, damping and stiffness matrices, SI units of the DOFs (kg, N·s/m and N/m for
        bounce DOFs).
    Kr, Cr : ndarray, shape (n_dof, n_inputs)
        Road stiffness and damping matrices (the right side ``−Kr r − Cr ṙ``).
    Gz : ndarray, shape (n_dof, n_states)
        Generalized force per unit internal state.
    Zq, Zv : ndarray, shape (n_states, n_dof)
        Internal-state rates per unit DOF displacement and per unit DOF velocity.
    Zz : ndarray, shape (n_states, n_states)
        Internal-state rates per unit internal state (block diagonal), 1/s.
    Zr, Zrv : ndarray, shape (n_states, n_inputs)
        Internal-state rates per unit road displacement and per unit road velocity.
    element_coefficients : dict of str to Linearization
        Coefficients of each element (its tangent or the given ones), reduced to the kept
        states.
    state_maps : dict of str to (ndarray, ndarray)
        ``(T, t)`` of each element with internal states: its full states are
        ``T·(kept states) + t·δ`` (:func:`~ridelab.model.linear.reduce_conserved_states`).
    state_elements : tuple of str
        The element each kept internal state belongs to, in the order of ``z``
        (:meth:`state_columns`).
    equilibrium : Equilibrium or None
        The static equilibrium linearized about; None for ``about="origin"``.
    about : str
        The reference state, ``"equilibrium"`` or ``"origin"``.
    speed : float
        Vehicle speed, m/s (speed-dependent elements).
    G, H : ndarray, shapes (n_elements, n_dof) and (n_elements, n_inputs)
        Port vectors: element ``e`` sees the deflection ``δ_e = G[e]·q + H[e]·r``.
    assembled : AssembledSystem
        The assembled system this was built from (its reference, output maps, wheels).
    """

    model: VehicleModel
    dof_names: tuple[str, ...]
    state_names: tuple[str, ...]
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    Kr: np.ndarray
    Cr: np.ndarray
    Gz: np.ndarray
    Zq: np.ndarray
    Zv: np.ndarray
    Zz: np.ndarray
    Zr: np.ndarray
    Zrv: np.ndarray
    element_coefficients: dict[str, Linearization]
    state_maps: dict[str, tuple[np.ndarray, np.ndarray]]
    equilibrium: Equilibrium | None
    about: str
    speed: float
    G: np.ndarray = field(repr=False)
    H: np.ndarray = field(repr=False)
    #: the AssembledSystem this was built from
    assembled: AssembledSystem = field(repr=False, compare=False)
    #: the element of each kept state, in the order of ``z``
    state_elements: tuple[str, ...] = field(repr=False, default=())

    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    @property
    def n_inputs(self) -> int:
        return self.Kr.shape[1]

    @property
    def x_names(self) -> tuple[str, ...]:
        """Names of the state ``x = [q, q̇, z]``: the assembled system's (``body.z``,
        ``body.z_dot``, ``front_mr_damper.z`` …)."""
        n = 2 * self.n_dof
        return (*self.assembled.state_names[:n], *self.state_names)

    def state_columns(self, element: str) -> np.ndarray:
        """Indices into ``z`` of the kept states of an element (empty if it keeps none)."""
        return np.array(
            [i for i, e in enumerate(self.state_elements) if e == element], dtype=np.int64
        )

    @functools.cached_property
    def _state_space(self) -> tuple[np.ndarray, np.ndarray]:
        n, nz, nr = self.n_dof, self.Gz.shape[1], self.n_inputs
        Minv = np.linalg.inv(self.M)
        A = np.zeros((2 * n + nz, 2 * n + nz))
        B = np.zeros((2 * n + nz, 2 * nr))
        A[:n, n : 2 * n] = np.eye(n)
        A[n : 2 * n, :n] = -Minv @ self.K
        A[n : 2 * n, n : 2 * n] = -Minv @ self.C
        A[n : 2 * n, 2 * n :] = -Minv @ self.Gz
        B[n : 2 * n, :nr] = -Minv @ self.Kr
        B[n : 2 * n, nr:] = -Minv @ self.Cr
        A[2 * n :, :n] = self.Zq
        A[2 * n :, n : 2 * n] = self.Zv
        A[2 * n :, 2 * n :] = self.Zz
        B[2 * n :, :nr] = self.Zr
        B[2 * n :, nr:] = self.Zrv
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
            raise EquilibriumError(
                f"model {self.model.name!r}: the first-order system matrices are not finite "
                f"(masses {np.diag(self.M).tolist()!r}: a mass, stiffness or damping out of "
                "the range of floating point); check the model's parameters"
            )
        A.flags.writeable = False
        B.flags.writeable = False
        return A, B

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B)`` of ``ẋ = A x + B u``, ``x = [q, q̇, z]``, ``u = [r, ṙ]`` (read-only)."""
        return self._state_space

    def signal_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """``(Tx, Tu)`` with the signal vector ``[q − q_s, q̇, q̈, f − f_s, r, ṙ] = Tx x + Tu u``
        of the linear system (the vector the output map acts on)."""
        A, B = self.state_space()
        n, nr = self.n_dof, self.n_inputs
        n_el = len(self.model.elements)
        at = signal_layout(n, n_el, nr)
        Tx = np.zeros((at["rd"].stop, A.shape[0]))
        Tu = np.zeros((Tx.shape[0], 2 * nr))
        Tx[at["dq"], :n] = np.eye(n)
        Tx[at["qd"], n : 2 * n] = np.eye(n)
        Tx[at["qdd"]] = A[n : 2 * n]
        Tu[at["qdd"]] = B[n : 2 * n]
        for e, el in enumerate(self.model.elements):
            lin = self.element_coefficients[el.name]
            row = at["df"].start + e
            Tx[row, :n] = lin.k * self.G[e]
            Tx[row, n : 2 * n] = lin.c * self.G[e]
            Tu[row, :nr] = lin.k * self.H[e]
            Tu[row, nr:] = lin.c * self.H[e]
            if lin.n_states:
                Tx[row, 2 * n + self.state_columns(el.name)] = lin.kz
        Tu[at["r"], :nr] = np.eye(nr)
        Tu[at["rd"], nr:] = np.eye(nr)
        return Tx, Tu

    def output_matrices(self, outputs) -> tuple[np.ndarray, np.ndarray]:
        """``(Cy, Dy)`` with ``y = Cy x + Dy u`` for the named outputs (deviations)."""
        om = self.assembled.output_map(tuple(outputs))
        Tx, Tu = self.signal_matrices()
        return om.S @ Tx, om.S @ Tu

    def to_control(self, inputs="road", outputs=None, delay=None, **options):
        """A named ``control.StateSpace`` from the road (python-control):
        :func:`ridelab.model.bridge.to_control`, which documents the parameters
        (``pade_order``, ``road_input`` among ``options``)."""
        from ridelab.model.bridge import to_control

        return to_control(self, inputs, outputs, delay, **options)

    def to_lti(self, inputs="road", outputs=None, delay=None, **options):
        """The same matrices as a ``scipy.signal.StateSpace`` (no names):
        :func:`ridelab.model.bridge.to_lti`, which documents the parameters."""
        from ridelab.model.bridge import to_lti

        return to_lti(self, inputs, outputs, delay, **options)
