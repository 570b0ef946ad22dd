"""Assembly: ports to vectors, static equilibrium and linear systems.

The pieces :func:`ridelab.model.assemble` puts together into the one
:class:`~ridelab.model.system.AssembledSystem` every analysis consumes.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from ridelab.errors import EquilibriumError, ModelError, parameter_error
from ridelab.model.elements.base import Linearization
from ridelab.model.vehicle import VehicleModel

if TYPE_CHECKING:
    from ridelab.model.system import AssembledSystem

__all__ = [
    "resolve_port",
    "Equilibrium",
    "static_equilibrium",
    "LinearSystem",
    "linearize",
    "reduce_conserved_states",
    "wheel_offsets",
]


def resolve_port(model: VehicleModel, port) -> tuple[np.ndarray, np.ndarray]:
    """Resolve a port into DOF coefficients ``g`` (n_dof,) and road coefficients ``h`` (n_road,).

    Parameters
    ----------
    model : VehicleModel
        The model whose bodies, DOFs and road inputs the port's terms name.
    port : Port
        The port to resolve.

    Returns
    -------
    g : ndarray, shape (n_dof,)
        Coefficients of the DOFs, in ``model.dof_names`` order.
    h : ndarray, shape (n_road,)
        Coefficients of the road inputs, in ``model.road_inputs`` order.
    """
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
    """Distance of each road input behind the first one, m (the delays are offsets / speed).

    Parameters
    ----------
    model : VehicleModel
        The model; its road inputs give the wheel positions.
    """
    xs = []
    for r in model.road_inputs:
        if r.body is not None:
            body = model.body(r.body)
            x = -body.location(r.location or "cg").get(f"{body.name}.theta", 0.0)
            xs.append(x)
        else:
            xs.append(-r.offset)
    positions = np.asarray(xs, float)
    return positions[0] - positions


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
    q : ndarray
        DOF values at equilibrium, m or rad, from the zero-deflection reference.
    deflections : dict of str to float
        Static deflection of each element, m (the ``static`` argument of its laws).
    forces : dict of str to float
        Static (tension-positive) force of each element, N.
    tyre_loads : dict of str to float
        Static contact force of each road-contact element (tyre), N (positive = pressing on
        the road).
    states : dict of str to ndarray
        Settled internal states of each element with internal states (its ``rest_states``).
    speed : float
        Vehicle speed used for speed-dependent elements, m/s.
    stiffness_eigenvalue : float
        Smallest eigenvalue of the static tangent stiffness matrix, N/m (> 0: stable).
    """

    q: np.ndarray
    deflections: dict[str, float]
    forces: dict[str, float]
    tyre_loads: dict[str, float]
    states: dict[str, np.ndarray]
    speed: float
    stiffness_eigenvalue: float = np.inf

    @property
    def stable(self) -> bool:
        """Whether the static tangent stiffness is positive definite."""
        return self.stiffness_eigenvalue > 0


def static_equilibrium(
    model: VehicleModel, *, speed: float = 0.0, require_stable: bool = True
) -> Equilibrium:
    """Solve ``Σ g_e f_e(δ_e) = F_gravity`` at rest on a flat road (scipy.optimize.root).

    Solved whatever the gravity: a preloaded element (a polynomial spring with ``k0 ≠ 0``)
    moves the equilibrium of a model without gravity too. Hysteretic elements carry the static
    load with their elastic stiffness (see :class:`~ridelab.model.elements.BoucWenSpring`).
    Raises :class:`EquilibriumError` when no equilibrium is found, a tyre is not loaded at rest
    (models with gravity), or — with ``require_stable`` (default) — the equilibrium is
    unstable; without it an unstable equilibrium (the saddle of a bistable oscillator) is
    returned with ``stable`` False.

    Models are immutable values, so the solution is memoized per (model, speed); each call
    returns its own copies of the arrays and dictionaries.

    Parameters
    ----------
    model : VehicleModel
        The model.
    speed : float
        Vehicle speed, m/s (>= 0; speed-dependent elements such as tyres).
    require_stable : bool
        Raise :class:`EquilibriumError` when the equilibrium is not stable (default True).

    Returns
    -------
    Equilibrium
    """
    if speed < 0:
        raise parameter_error("speed", speed, "must be >= 0 (m/s)")
    try:
        eq = _memoized_equilibrium(model, float(speed))
    except TypeError:  # an unhashable (hand-built) model: solve without memoizing
        eq = _solve_equilibrium(model, float(speed))
    if require_stable and not eq.stable:
        raise EquilibriumError(
            f"model {model.name!r}: the static equilibrium is not stable (smallest tangent "
            f"stiffness eigenvalue {eq.stiffness_eigenvalue:.4g} N/m); check the spring "
            "parameters"
        )
    return dataclasses.replace(
        eq,
        q=eq.q.copy(),
        deflections=dict(eq.deflections),
        forces=dict(eq.forces),
        tyre_loads=dict(eq.tyre_loads),
        states={k: v.copy() for k, v in eq.states.items()},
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

    r0 = residual(np.zeros(n))
    scale = max(1.0, float(np.max(np.abs(W), initial=0.0)), float(np.max(np.abs(r0))))
    if np.max(np.abs(r0), initial=0.0) <= 1e-12 * scale:
        q = np.zeros(n)  # no load and no preload: the reference configuration
    else:
        # start from the linear solution with every tyre in contact
        K0 = jac(np.zeros(n), eps=1e-9)
        try:
            q0 = np.linalg.solve(K0, -r0)
        except np.linalg.LinAlgError as exc:
            raise EquilibriumError(
                f"model {model.name!r}: the static stiffness matrix is singular "
                "(a DOF is not supported by any spring)"
            ) from exc
        sol = root(residual, q0, jac=jac, method="hybr", tol=1e-12)
        if not sol.success or np.max(np.abs(residual(sol.x))) > 1e-6 * scale:
            raise EquilibriumError(
                f"model {model.name!r}: static equilibrium not found ({sol.message}); "
                f"residual {np.max(np.abs(residual(sol.x))):.3g} N"
            )
        q = sol.x
    d = G @ q
    forces = {e.name: e.static_force(di, speed=speed) for e, di in zip(els, d, strict=True)}
    tyre_loads = {e.name: -forces[e.name] for e in els if e.contact}
    for name, load in tyre_loads.items():
        if model.gravity > 0 and load <= 0:
            raise EquilibriumError(
                f"model {model.name!r}: tyre {name!r} carries {load:.3g} N at rest "
                "(it must press on the road)"
            )
    Ks = jac(q)
    lam = np.linalg.eigvalsh(0.5 * (Ks + Ks.T))
    lam_min = float(lam.min()) if lam.size else np.inf
    if lam.size and lam_min <= 1e-9 * max(1.0, float(lam.max())):
        lam_min = min(lam_min, 0.0)  # numerically singular counts as unstable
    return Equilibrium(
        q=q,
        deflections={e.name: float(di) for e, di in zip(els, d, strict=True)},
        forces=forces,
        tyre_loads=tyre_loads,
        states={
            e.name: np.asarray(e.rest_states(float(di)), float)
            for e, di in zip(els, d, strict=True)
            if e.n_states
        },
        speed=speed,
        stiffness_eigenvalue=lam_min,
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
    Outputs are ``y = Cy x + Dy u`` (:meth:`output_matrices`), derived from the model's one
    output map (:func:`ridelab.model.system.output_map`).

    Attributes
    ----------
    model : VehicleModel
        The linearized model.
    dof_names : tuple of str
        DOF names, in the order of ``q``.
    state_names : tuple of str
        Kept internal states, ``"element[j]"``, in the order of ``z``.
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
        ``T·(kept states) + t·δ`` (:func:`reduce_conserved_states`).
    equilibrium : Equilibrium or None
        The static equilibrium linearized about; None for ``about="origin"``.
    about : str
        The reference state, ``"equilibrium"`` or ``"origin"``.
    speed : float
        Vehicle speed, m/s (speed-dependent elements).
    G, H : ndarray, shapes (n_elements, n_dof) and (n_elements, n_inputs)
        Port vectors: element ``e`` sees the deflection ``δ_e = G[e]·q + H[e]·r``.
    assembled : AssembledSystem or None
        The assembled system this was built from (its cached output maps), or None.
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
    G: np.ndarray = dataclasses.field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    H: np.ndarray = dataclasses.field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    #: the AssembledSystem this was built from (its cached output maps), or None
    assembled: AssembledSystem | None = dataclasses.field(repr=False, default=None, compare=False)

    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    @property
    def n_inputs(self) -> int:
        return self.Kr.shape[1]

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
        nx = A.shape[0]
        Tx = np.zeros((3 * n + n_el + 2 * nr, nx))
        Tu = np.zeros((Tx.shape[0], 2 * nr))
        Tx[: 2 * n, : 2 * n] = np.eye(2 * n)
        Tx[2 * n : 3 * n] = A[n : 2 * n]
        Tu[2 * n : 3 * n] = B[n : 2 * n]
        cols = self._state_columns()
        for e, el in enumerate(self.model.elements):
            lin = self.element_coefficients[el.name]
            row = 3 * n + e
            Tx[row, :n] = lin.k * self.G[e]
            Tx[row, n : 2 * n] = lin.c * self.G[e]
            Tu[row, :nr] = lin.k * self.H[e]
            Tu[row, nr:] = lin.c * self.H[e]
            if el.name in cols:
                Tx[row, 2 * n + cols[el.name]] = lin.kz
        Tu[3 * n + n_el :, :] = np.eye(2 * nr)
        return Tx, Tu

    def output_matrices(self, outputs) -> tuple[np.ndarray, np.ndarray]:
        """``(Cy, Dy)`` with ``y = Cy x + Dy u`` for the named outputs (deviations)."""
        from ridelab.model.system import output_map

        if self.assembled is not None:
            om = self.assembled.output_map(tuple(outputs))
        else:
            om = output_map(self.model, tuple(outputs))
        Tx, Tu = self.signal_matrices()
        return om.S @ Tx, om.S @ Tu

    def _state_columns(self) -> dict[str, np.ndarray]:
        cols: dict[str, list[int]] = {}
        for i, s in enumerate(self.state_names):
            cols.setdefault(s.split("[")[0], []).append(i)
        return {k: np.array(v) for k, v in cols.items()}


def reduce_conserved_states(lin: Linearization) -> tuple[Linearization, np.ndarray, np.ndarray]:
    """Eliminate the internal-state combinations that a linearization conserves.

    A combination ``wᵀz`` with ``wᵀ·rate_d = 0`` and ``wᵀ·rate_z = 0`` obeys
    ``wᵀż = (wᵀ·rate_v)·δ̇`` exactly, so ``wᵀz = (wᵀ·rate_v)·δ`` about the reference: a zero
    eigenvalue that carries no dynamics (a Bouc–Wen state at rest, ``z = A·δ``; the Spencer MR
    damper's ``z + A·y = A·δ``). With ``N`` an orthonormal basis of such ``w`` and ``Q`` its
    complement, ``z = Q a + t·δ``, ``t = N Nᵀ rate_v``, and only ``a`` stays a state.

    Parameters
    ----------
    lin : Linearization
        Coefficients of one element with internal states (a tangent or an equivalent
        linearization).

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
) -> LinearSystem:
    """The linear system of a model: ``rl.assemble(model, speed=speed).linear(coefficients,
    about=about)``.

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
    coefficients : dict, optional
        Per-element :class:`Linearization` overriding the tangent (equivalent linearization).
    """
    if about not in ("equilibrium", "origin"):
        raise parameter_error("about", about, "must be 'equilibrium' or 'origin'")
    if about == "equilibrium":
        from ridelab.model.system import assemble

        return assemble(model, speed=speed).linear(coefficients)
    G, H = _element_vectors(model)
    return build_linear(
        model, G=G, H=H, q0=np.zeros(G.shape[1]), speed=speed, about="origin",
        coefficients=coefficients, equilibrium=None,
    )  # fmt: skip


def build_linear(
    model: VehicleModel,
    *,
    G: np.ndarray,
    H: np.ndarray,
    q0: np.ndarray,
    speed: float,
    about: str,
    coefficients,
    equilibrium: Equilibrium | None,
    assembled=None,
) -> LinearSystem:
    """Assemble M, C, K, the road matrices and the internal-state equations from the element
    tangents at the DOFs ``q0`` (or the given per-element ``coefficients``), port vectors
    ``G``, ``H`` given (no port is resolved here)."""
    n, nr = G.shape[1], H.shape[1]
    M = np.diag(_masses(model))
    gz: list[np.ndarray] = []
    zq: list[np.ndarray] = []
    zv: list[np.ndarray] = []
    zz: list[np.ndarray] = []
    zr: list[np.ndarray] = []
    zrv: list[np.ndarray] = []
    snames: list[str] = []
    coeffs: dict[str, Linearization] = {}
    maps: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    d0s = G @ q0
    for e, g, h, d0 in zip(model.elements, G, H, d0s.tolist(), strict=True):
        if coefficients and e.name in coefficients:
            lin = coefficients[e.name]
        else:
            static = d0 if about == "equilibrium" else 0.0
            lin = e.tangent(d0, 0.0, e.rest_states(d0), speed=speed, static=static)
        if lin.n_states:
            lin, T, t = reduce_conserved_states(lin)
            maps[e.name] = (T, t)
        coeffs[e.name] = lin
        for j in range(lin.n_states):
            snames.append(f"{e.name}[{j}]")
            gz.append(lin.kz[j] * g)
        if lin.n_states:
            zq.extend(np.outer(lin.rate_d, g))
            zv.extend(np.outer(lin.rate_v, g))
            zr.extend(np.outer(lin.rate_d, h))
            zrv.extend(np.outer(lin.rate_v, h))
            zz.append(lin.rate_z)
    k = np.array([lin.k for lin in coeffs.values()], dtype=float)
    c = np.array([lin.c for lin in coeffs.values()], dtype=float)
    K, C = (G.T * k) @ G, (G.T * c) @ G  # Σ_e k_e g_e g_eᵀ
    Kr, Cr = (G.T * k) @ H, (G.T * c) @ H
    nz = len(snames)
    Zz = np.zeros((nz, nz))
    pos = 0
    for block in zz:
        m = block.shape[0]
        Zz[pos : pos + m, pos : pos + m] = block
        pos += m
    return LinearSystem(
        model=model,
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
        equilibrium=equilibrium,
        about=about,
        speed=speed,
        G=G,
        H=H,
        assembled=assembled,
    )
