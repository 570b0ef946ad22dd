"""Assembly: ports to vectors, static equilibrium, linear systems and the flat element table.

Everything an analysis needs from a :class:`~ridelab.model.vehicle.VehicleModel` is produced
here as plain arrays, so that analyses and compiled kernels never see model objects.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ridelab.errors import EquilibriumError, ModelError, UnknownOutputError, parameter_error
from ridelab.model.bodies import PointMass
from ridelab.model.elements.base import Linearization
from ridelab.model.elements.boucwen import BoucWenSpring
from ridelab.model.elements.tyre import Tyre
from ridelab.model.vehicle import VehicleModel

__all__ = [
    "resolve_port",
    "Equilibrium",
    "static_equilibrium",
    "LinearSystem",
    "linearize",
    "reduce_conserved_states",
    "ElementTable",
    "element_table",
    "wheel_offsets",
]


def resolve_port(model: VehicleModel, port) -> tuple[np.ndarray, np.ndarray]:
    """Resolve a port into DOF coefficients ``g`` (n_dof,) and road coefficients ``h`` (n_road,)."""
    dofs = model.dof_names
    inputs = [r.name for r in model.road_inputs]
    g = np.zeros(len(dofs))
    h = np.zeros(len(inputs))
    for ref, coeff in port.terms:
        if ref.startswith("road:"):
            name = ref[5:]
            if name not in inputs:
                raise ModelError(f"port term {ref!r}: no road input {name!r} (inputs: {inputs})")
            h[inputs.index(name)] += coeff
        elif ":" in ref:
            body, loc = ref.split(":", 1)
            for d, c in model.body(body).location(loc).items():
                g[dofs.index(d)] += coeff * c
        else:
            if ref not in dofs:
                raise ModelError(f"port term {ref!r}: no DOF {ref!r} (DOFs: {list(dofs)})")
            g[dofs.index(ref)] += coeff
    return g, h


def wheel_offsets(model: VehicleModel) -> np.ndarray:
    """Distance of each road input behind the first one, m (the delays are offsets / speed)."""
    xs = []
    for r in model.road_inputs:
        if r.body is not None:
            body = model.body(r.body)
            x = -body.location(r.location or "cg").get(f"{body.name}.theta", 0.0)
            xs.append(x)
        else:
            xs.append(-r.offset)
    xs = np.asarray(xs, float)
    return xs[0] - xs


def _element_vectors(model: VehicleModel):
    G, H = [], []
    for e in model.elements:
        g, h = resolve_port(model, e.port)
        G.append(g)
        H.append(h)
    n, nr = len(model.dof_names), len(model.road_inputs)
    return np.array(G).reshape(-1, n), np.array(H).reshape(-1, nr)


def _masses(model: VehicleModel) -> np.ndarray:
    return np.array([m for b in model.bodies for m in b.inertias()])


def _gravity_forces(model: VehicleModel) -> np.ndarray:
    return np.array([w for b in model.bodies for w in b.weight(model.gravity)])


@dataclass(frozen=True)
class Equilibrium:
    """Static equilibrium of a model on a flat road.

    Attributes
    ----------
    model : VehicleModel
        The *settled* model: hysteretic elements carry their static deflection.
    q : ndarray
        DOF values at equilibrium, m or rad, from the zero-deflection reference.
    deflections : dict of str to float
        Static deflection of each element, m.
    forces : dict of str to float
        Static (tension-positive) force of each element, N.
    tyre_loads : dict of str to float
        Static contact force of each tyre, N (positive = pressing on the road).
    speed : float
        Vehicle speed used for speed-dependent elements, m/s.
    """

    model: VehicleModel
    q: np.ndarray
    deflections: dict[str, float]
    forces: dict[str, float]
    tyre_loads: dict[str, float]
    speed: float


def static_equilibrium(model: VehicleModel, *, speed: float = 0.0) -> Equilibrium:
    """Solve ``Σ g_e f_e(δ_e) = F_gravity`` at rest on a flat road (scipy.optimize.root).

    Hysteretic elements carry the static load with their elastic stiffness (see
    :class:`~ridelab.model.elements.BoucWenSpring`). Raises :class:`EquilibriumError` when no
    equilibrium is found, a tyre is not loaded at rest, or the equilibrium is unstable.

    Models are immutable values, so the solution is memoized per (model, speed); each call
    returns its own copies of the arrays and dictionaries.
    """
    if speed < 0:
        raise parameter_error("speed", speed, "must be >= 0 (m/s)")
    try:
        eq = _memoized_equilibrium(model, float(speed))
    except TypeError:  # an unhashable (hand-built) model: solve without memoizing
        eq = _solve_equilibrium(model, float(speed))
    return dataclasses.replace(
        eq,
        q=eq.q.copy(),
        deflections=dict(eq.deflections),
        forces=dict(eq.forces),
        tyre_loads=dict(eq.tyre_loads),
    )


@functools.lru_cache(maxsize=32)
def _memoized_equilibrium(model: VehicleModel, speed: float) -> Equilibrium:
    return _solve_equilibrium(model, speed)


def _solve_equilibrium(model: VehicleModel, speed: float) -> Equilibrium:
    from scipy.optimize import root

    G, _ = _element_vectors(model)
    W = _gravity_forces(model)
    els = model.elements
    n = len(model.dof_names)

    def residual(q):
        d = G @ q
        f = np.array([e.static_force(di, speed=speed) for e, di in zip(els, d, strict=True)])
        return G.T @ f - W

    def jac(q, eps=0.0):
        d = G @ q
        k = np.array(
            [e.static_stiffness(di - eps, speed=speed) for e, di in zip(els, d, strict=True)]
        )
        return G.T @ (k[:, None] * G)

    if not np.any(W):
        q = np.zeros(n)
    else:
        # start from the linear solution with every tyre in contact
        K0 = jac(np.zeros(n), eps=1e-9)
        try:
            q0 = np.linalg.solve(K0, W)
        except np.linalg.LinAlgError as exc:
            raise EquilibriumError(
                f"model {model.name!r}: the static stiffness matrix is singular "
                "(a DOF is not supported by any spring)"
            ) from exc
        sol = root(residual, q0, jac=jac, method="hybr", tol=1e-12)
        scale = max(1.0, float(np.max(np.abs(W))))
        if not sol.success or np.max(np.abs(residual(sol.x))) > 1e-6 * scale:
            raise EquilibriumError(
                f"model {model.name!r}: static equilibrium not found ({sol.message}); "
                f"residual {np.max(np.abs(residual(sol.x))):.3g} N"
            )
        q = sol.x
    d = G @ q
    settled = tuple(
        dataclasses.replace(e, d_static=float(di)) if isinstance(e, BoucWenSpring) else e
        for e, di in zip(els, d, strict=True)
    )
    settled_model = dataclasses.replace(model, elements=settled)
    forces = {e.name: e.static_force(di, speed=speed) for e, di in zip(settled, d, strict=True)}
    tyre_loads = {e.name: -forces[e.name] for e in settled if isinstance(e, Tyre)}
    for name, load in tyre_loads.items():
        if model.gravity > 0 and load <= 0:
            raise EquilibriumError(
                f"model {model.name!r}: tyre {name!r} carries {load:.3g} N at rest "
                "(it must press on the road)"
            )
    Ks = jac(q)
    lam = np.linalg.eigvalsh(0.5 * (Ks + Ks.T))
    if lam.min() <= 1e-9 * max(1.0, lam.max()):
        raise EquilibriumError(
            f"model {model.name!r}: the static equilibrium is not stable (smallest tangent "
            f"stiffness eigenvalue {lam.min():.4g}); check the spring parameters"
        )
    return Equilibrium(
        model=settled_model,
        q=q,
        deflections={e.name: float(di) for e, di in zip(els, d, strict=True)},
        forces=forces,
        tyre_loads=tyre_loads,
        speed=speed,
    )


@dataclass(frozen=True)
class LinearSystem:
    """Linear(ized) equations of motion about a reference state.

    ``M q̈ + C q̇ + K q + Gz z = −Kr r − Cr ṙ`` and
    ``ż = Zq q + Zv q̇ + Zz z + Zr r + Zrv ṙ``, with ``q`` deviations from the reference (m, rad),
    ``z`` the internal states kept as first-order states (combinations that the linearization
    conserves, like a Bouc–Wen state at rest, ``z = A·δ``, are eliminated exactly; see
    :func:`reduce_conserved_states` — ``state_maps[element] = (T, t)`` gives the element's full
    states as ``T·(its kept states) + t·δ``),
    and ``r`` the road inputs (m).

    The first-order form is ``ẋ = A x + B u`` with ``x = [q, q̇, z]`` and ``u = [r, ṙ]``.
    Outputs are ``y = Cy x + Dy u`` (:meth:`output_matrices`).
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

    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    @property
    def n_inputs(self) -> int:
        return self.Kr.shape[1]

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B)`` of ``ẋ = A x + B u``, ``x = [q, q̇, z]``, ``u = [r, ṙ]``."""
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
        return A, B

    def output_matrices(self, outputs) -> tuple[np.ndarray, np.ndarray]:
        """``(Cy, Dy)`` with ``y = Cy x + Dy u`` for the named outputs (deviations)."""
        A, B = self.state_space()
        n, nz, nr = self.n_dof, self.Gz.shape[1], self.n_inputs
        Cy = np.zeros((len(outputs), 2 * n + nz))
        Dy = np.zeros((len(outputs), 2 * nr))
        names = [e.name for e in self.model.elements]
        for i, name in enumerate(outputs):
            o = self.model.output(name)
            if o.kind in ("acceleration", "displacement", "velocity"):
                g, h = resolve_port(self.model, o.port)
                if o.kind == "displacement":
                    Cy[i, :n], Dy[i, :nr] = g, h
                elif o.kind == "velocity":
                    Cy[i, n : 2 * n], Dy[i, nr:] = g, h
                else:
                    if np.any(h):
                        raise ModelError(f"output {name!r}: road accelerations are not inputs")
                    Cy[i] = g @ A[n : 2 * n]
                    Dy[i] = g @ B[n : 2 * n]
            elif o.kind in ("element_force", "dynamic_tyre_load", "contact_force"):
                e = self.model.elements[names.index(o.element)]
                lin = self.element_coefficients[e.name]
                g, h = resolve_port(self.model, e.port)
                sign = 1.0 if o.kind == "element_force" else -1.0
                Cy[i, :n] = sign * lin.k * g
                Cy[i, n : 2 * n] = sign * lin.c * g
                Dy[i, :nr] = sign * lin.k * h
                Dy[i, nr:] = sign * lin.c * h
                cols = self._state_columns(e.name)
                if cols is not None:
                    Cy[i, 2 * n + cols] = sign * lin.kz
            else:  # pragma: no cover - Output validates kind
                raise UnknownOutputError(f"output {name!r}: unknown kind {o.kind!r}")
        return Cy, Dy

    def _state_columns(self, element: str):
        idx = [i for i, s in enumerate(self.state_names) if s.split("[")[0] == element]
        return np.array(idx) if idx else None


def reduce_conserved_states(lin: Linearization) -> tuple[Linearization, np.ndarray, np.ndarray]:
    """Eliminate the internal-state combinations that a linearization conserves.

    A combination ``wᵀz`` with ``wᵀ·rate_d = 0`` and ``wᵀ·rate_z = 0`` obeys
    ``wᵀż = (wᵀ·rate_v)·δ̇`` exactly, so ``wᵀz = (wᵀ·rate_v)·δ`` about the reference: a zero
    eigenvalue that carries no dynamics (a Bouc–Wen state at rest, ``z = A·δ``; the Spencer MR
    damper's ``z + A·y = A·δ``). With ``N`` an orthonormal basis of such ``w`` and ``Q`` its
    complement, ``z = Q a + t·δ``, ``t = N Nᵀ rate_v``, and only ``a`` stays a state.

    Returns
    -------
    reduced : Linearization
        Coefficients in the kept coordinates ``a`` (the conserved part folded into ``k``).
    T : ndarray, shape (n_states, n_kept)
        ``Q``: the element's states are ``z = T a + t δ``.
    t : ndarray, shape (n_states,)
        Deflection part of the states, state units per m.
    """
    ns = lin.n_states
    R = np.column_stack([lin.rate_d, lin.rate_z]) if ns else np.zeros((0, 1))
    U, sv, _ = np.linalg.svd(R)
    tol = 1e-7 * max(float(sv.max(initial=0.0)), 1e-300)
    rank = int(np.sum(sv > tol))
    N, Q = U[:, rank:], U[:, :rank]
    t = N @ (N.T @ lin.rate_v)
    reduced = Linearization(
        k=lin.k + float(lin.kz @ t),
        c=lin.c,
        f0=lin.f0,
        kz=Q.T @ lin.kz,
        rate_d=Q.T @ (lin.rate_d + lin.rate_z @ t),
        rate_v=Q.T @ lin.rate_v,
        rate_z=Q.T @ lin.rate_z @ Q,
    )
    return reduced, Q, t


def linearize(
    model: VehicleModel,
    *,
    speed: float = 0.0,
    about: Literal["equilibrium", "origin"] = "equilibrium",
    coefficients: dict[str, Linearization] | None = None,
    equilibrium: Equilibrium | None = None,
) -> LinearSystem:
    """Assemble the linear system of a model.

    Parameters
    ----------
    model : VehicleModel
        The model.
    speed : float
        Vehicle speed, m/s (speed-dependent tyres).
    about : {"equilibrium", "origin"}
        ``"equilibrium"``: tangent about the static equilibrium under gravity (default);
        ``"origin"``: the linear part about zero deflection without gravity (how papers quote
        natural frequencies).
    coefficients : dict, optional
        Per-element :class:`Linearization` overriding the tangent (equivalent linearization).
    equilibrium : Equilibrium, optional
        A precomputed equilibrium (saves the root finding).
    """
    if about not in ("equilibrium", "origin"):
        raise parameter_error("about", about, "must be 'equilibrium' or 'origin'")
    eq = None
    ref_model = model
    q0 = np.zeros(len(model.dof_names))
    if about == "equilibrium":
        eq = equilibrium or static_equilibrium(model, speed=speed)
        ref_model, q0 = eq.model, eq.q
    G, H = _element_vectors(ref_model)
    n, nr = len(model.dof_names), len(model.road_inputs)
    M = np.diag(_masses(ref_model))
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    Kr = np.zeros((n, nr))
    Cr = np.zeros((n, nr))
    gz, zq, zv, zz, zr, zrv, snames = [], [], [], [], [], [], []
    coeffs: dict[str, Linearization] = {}
    maps: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for e, g, h in zip(ref_model.elements, G, H, strict=True):
        if coefficients and e.name in coefficients:
            lin = coefficients[e.name]
        else:
            d0 = float(g @ q0)
            lin = e.tangent(d0, 0.0, e.rest_states(d0), speed=speed)
        if lin.n_states:
            lin, T, t = reduce_conserved_states(lin)
            maps[e.name] = (T, t)
        k, c = lin.k, lin.c
        coeffs[e.name] = lin
        K += k * np.outer(g, g)
        C += c * np.outer(g, g)
        Kr += k * np.outer(g, h)
        Cr += c * np.outer(g, h)
        for j in range(lin.n_states):
            snames.append(f"{e.name}[{j}]")
            gz.append(lin.kz[j] * g)
        if lin.n_states:
            zq.extend(np.outer(lin.rate_d, g))
            zv.extend(np.outer(lin.rate_v, g))
            zr.extend(np.outer(lin.rate_d, h))
            zrv.extend(np.outer(lin.rate_v, h))
            zz.append((len(zz), lin.rate_z))
    nz = len(snames)
    Zz = np.zeros((nz, nz))
    pos = 0
    for _, block in zz:
        m = block.shape[0]
        Zz[pos : pos + m, pos : pos + m] = block
        pos += m
    return LinearSystem(
        model=ref_model,
        dof_names=model.dof_names,
        state_names=tuple(snames),
        M=M,
        C=C,
        K=K,
        Kr=Kr,
        Cr=Cr,
        Gz=np.array(gz).reshape(nz, n).T if nz else np.zeros((n, 0)),
        Zq=np.array(zq).reshape(nz, n),
        Zv=np.array(zv).reshape(nz, n),
        Zz=Zz,
        Zr=np.array(zr).reshape(nz, nr),
        Zrv=np.array(zrv).reshape(nz, nr),
        element_coefficients=coeffs,
        state_maps=maps,
        equilibrium=eq,
        about=about,
        speed=speed,
    )


@dataclass(frozen=True)
class ElementTable:
    """Flat arrays describing a model for compiled kernels.

    Attributes
    ----------
    type_code : ndarray of int64, shape (n_el,)
        Element type codes (``Element.type_code``).
    params : ndarray of float64, shape (n_el, n_par)
        Parameter rows (``Element.parameter_row``), zero-padded.
    G : ndarray, shape (n_el, n_dof)
        DOF coefficients of each element's deflection.
    H : ndarray, shape (n_el, n_road)
        Road-input coefficients of each element's deflection.
    state_offset : ndarray of int64, shape (n_el,)
        Index of each element's first internal state in the internal-state vector.
    n_states : ndarray of int64, shape (n_el,)
        Number of internal states of each element.
    mass : ndarray, shape (n_dof,)
        Mass or inertia of each DOF at equilibrium, kg or kg·m².
    mass_poly : ndarray, shape (n_dof, 2)
        Coefficients ``(m1, m2)`` of ``m(r) = mass + m1·r + m2·r²`` (r = deviation of the DOF).
    gravity_force : ndarray, shape (n_dof,)
        Gravity generalized forces, N.
    q_static : ndarray, shape (n_dof,)
        Static equilibrium, m or rad.
    static_force : ndarray, shape (n_el,)
        Static element forces, N.
    names : tuple of str
        Element names.
    """

    type_code: np.ndarray
    params: np.ndarray
    G: np.ndarray
    H: np.ndarray
    state_offset: np.ndarray
    n_states: np.ndarray
    mass: np.ndarray
    mass_poly: np.ndarray
    gravity_force: np.ndarray
    q_static: np.ndarray
    static_force: np.ndarray
    names: tuple[str, ...]


def element_table(
    model: VehicleModel, *, speed: float = 0.0, equilibrium: Equilibrium | None = None
) -> ElementTable:
    """Flat element table of the model settled at its static equilibrium (speed in m/s);
    pass a precomputed ``equilibrium`` (at the same speed) to skip the root finding."""
    eq = equilibrium or static_equilibrium(model, speed=speed)
    m = eq.model
    G, H = _element_vectors(m)
    rows = [e.parameter_row(speed=speed) for e in m.elements]
    width = max((len(r) for r in rows), default=0)
    params = np.zeros((len(rows), width))
    for i, r in enumerate(rows):
        params[i, : len(r)] = r
    ns = np.array([e.n_states for e in m.elements], dtype=np.int64)
    poly = []
    for b in m.bodies:
        coeffs = (b.mass_r1, b.mass_r2) if isinstance(b, PointMass) else (0.0, 0.0)
        poly.extend([coeffs] * len(b.dof_kinds))
    return ElementTable(
        type_code=np.array([e.type_code for e in m.elements], dtype=np.int64),
        params=params,
        G=G,
        H=H,
        state_offset=(np.cumsum(ns) - ns).astype(np.int64),
        n_states=ns,
        mass=_masses(m),
        mass_poly=np.array(poly, float).reshape(-1, 2),
        gravity_force=_gravity_forces(m),
        q_static=eq.q,
        static_force=np.array([eq.forces[e.name] for e in m.elements]),
        names=tuple(e.name for e in m.elements),
    )
