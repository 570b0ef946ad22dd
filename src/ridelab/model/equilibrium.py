"""The static equilibrium of a model, and the origin reference of its linear part.

:func:`static_equilibrium` solves ``Σ g_e f_e(δ_e) = F_gravity`` on a flat road;
:func:`origin_reference` is the zero-deflection reference without gravity that papers quote
natural frequencies about (``rl.assemble(model, reference="origin")``).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import sys
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ridelab.errors import EquilibriumError, RidelabError, parameter_error
from ridelab.model.geometry import geometry
from ridelab.model.vehicle import VehicleModel

__all__ = ["Equilibrium", "static_equilibrium", "origin_reference"]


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
    returns its own copies of the arrays and dictionaries. The solution is also kept in the
    kernel cache (a sealed entry per hash of the model's content and the speed), so a new
    process skips the solve (and importing scipy.optimize) when the kernel layer is loaded
    (a time-domain or periodic analysis); a cached solution is used only when its residual
    with this process's laws is below 1e-9 of the load scale.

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
    geo = geometry(model)
    G, W = geo.G, geo.gravity_force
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
        # the disk cache lives in the kernel layer (numba): consulted when that layer is
        # loaded anyway (a time-domain or periodic analysis); a linear analysis solves here
        # rather than import numba for it, which would cost what it saves
        key = _content_key(model, speed) if "ridelab.kernels.cache" in sys.modules else None
        cached = _read_cached(key, n)
        if cached is not None and np.max(np.abs(residual(cached))) <= 1e-9 * scale:
            q = cached  # the solution a previous process found, still an equilibrium
        else:
            q = _root(model, residual, jac, q0, scale)
            if key is not None:
                _write_cached(key, q)
    d = G @ q
    forces = {e.name: e.static_force(di, speed=speed) for e, di in zip(els, d, strict=True)}
    tyre_loads = {e.name: -forces[e.name] for e in els if e.contact}
    for name, load in tyre_loads.items():
        if model.gravity > 0 and load <= 0:
            raise EquilibriumError(
                f"model {model.name!r}: tyre {name!r} carries {load:.3g} N at rest "
                "(it must press on the road)"
            )
    lam_min = _smallest_eigenvalue(jac(q))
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


def _root(model: VehicleModel, residual, jac, q0: np.ndarray, scale: float) -> np.ndarray:
    """``residual(q) = 0`` from ``q0`` (scipy.optimize.root, imported only here: a cached
    equilibrium spares a new process the import)."""
    from scipy.optimize import root

    sol = root(residual, q0, jac=jac, method="hybr", tol=1e-12)
    worst = np.max(np.abs(residual(sol.x)))
    if not sol.success or not worst <= 1e-6 * scale:  # a NaN residual is no equilibrium
        raise EquilibriumError(
            f"model {model.name!r}: static equilibrium not found ({sol.message}); "
            f"residual {worst:.3g} N"
        )
    return np.asarray(sol.x, float)


def _canonical(value, out: list[str]) -> bool:
    """Append a canonical text of ``value`` (dataclasses of numbers, strings, arrays,
    sequences, mappings) to ``out``; False for anything else (a callable law: no key)."""
    if value is None or isinstance(value, (bool, int, str)):
        out.append(f"{type(value).__name__}:{value!r}")
    elif isinstance(value, float):
        out.append(f"f:{value.hex()}")
    elif isinstance(value, np.generic):
        return _canonical(value.item(), out)
    elif isinstance(value, np.ndarray):
        if value.dtype.kind not in "biuf":
            return False
        out.append(
            f"a:{value.dtype.str}:{value.shape}:{np.ascontiguousarray(value).tobytes().hex()}"
        )
    elif isinstance(value, (tuple, list)):
        out.append(f"[{len(value)}")
        return all(_canonical(v, out) for v in value)
    elif isinstance(value, Mapping):
        out.append(f"{{{len(value)}")
        return all(_canonical(k, out) and _canonical(value[k], out) for k in sorted(value, key=str))
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        cls = type(value)
        out.append(f"<{cls.__module__}.{cls.__qualname__}")
        return all(
            _canonical(f.name, out) and _canonical(getattr(value, f.name), out)
            for f in dataclasses.fields(value)
        )
    else:
        return False
    return True


def _content_key(model: VehicleModel, speed: float) -> str | None:
    """A hash of everything the model is made of and the speed, or ``None`` when the model
    holds something without a canonical text (the equilibrium is then not cached on disk)."""
    import ridelab

    out = [f"ridelab {ridelab.__version__}", f"speed:{float(speed).hex()}"]
    if not _canonical(model, out):
        return None
    return hashlib.sha256("\n".join(out).encode()).hexdigest()[:32]


#: equilibria kept on disk (about 200 bytes each; the oldest go first)
_KEEP = 2000


def _read_cached(key: str | None, n: int) -> np.ndarray | None:
    """The equilibrium stored under ``key`` in the kernel cache (sealed), or ``None``."""
    if key is None:
        return None
    from ridelab.kernels.cache import read_sealed

    try:
        payload = read_sealed("equilibria", f"q_{key}")
        q = None if payload is None else np.array(json.loads(payload)["q"], dtype=float)
    except (OSError, ValueError, KeyError, TypeError, RidelabError):
        return None
    if q is None or q.shape != (n,) or not np.all(np.isfinite(q)):
        return None
    return q


def _write_cached(key: str, q: np.ndarray) -> None:
    from ridelab.kernels.cache import write_sealed

    try:
        payload = json.dumps({"q": q.tolist()}).encode()
        write_sealed("equilibria", f"q_{key}", payload, keep=_KEEP)
    except (OSError, RidelabError):
        pass  # no usable cache: the next process solves again


def _smallest_eigenvalue(Ks: np.ndarray) -> float:
    lam = np.linalg.eigvalsh(0.5 * (Ks + Ks.T))
    lam_min = float(lam.min()) if lam.size else np.inf
    if lam.size and lam_min <= 1e-9 * max(1.0, float(lam.max())):
        lam_min = min(lam_min, 0.0)  # numerically singular counts as unstable
    return lam_min


def origin_reference(model: VehicleModel, *, speed: float = 0.0) -> Equilibrium:
    """The origin reference: every DOF and deflection zero, no gravity (nothing is solved).

    The reference of ``rl.assemble(model, reference="origin")``: the linear part of the
    model about zero deflection, how papers quote natural frequencies.

    Parameters
    ----------
    model : VehicleModel
        The model.
    speed : float
        Vehicle speed, m/s (>= 0; speed-dependent elements).

    Returns
    -------
    Equilibrium
        ``q = 0``, zero deflections, the forces at zero deflection (N, zero without preload),
        the rest states at zero deflection, and the smallest eigenvalue of the stiffness of
        the linear part (N/m).
    """
    if speed < 0:
        raise parameter_error("speed", speed, "must be >= 0 (m/s)")
    speed = float(speed)
    geo = geometry(model)
    G, els = geo.G, model.elements
    forces = {e.name: e.static_force(0.0, speed=speed) for e in els}
    rest = {e.name: e.rest_states(0.0) for e in els}
    # the stiffness of the linear part (the tangents about zero deflection)
    k = np.array([e.tangent(0.0, 0.0, rest[e.name], speed=speed, static=0.0).k for e in els], float)
    return Equilibrium(
        q=np.zeros(len(model.dof_names)),
        deflections={e.name: 0.0 for e in els},
        forces=forces,
        tyre_loads={e.name: -forces[e.name] for e in els if e.contact},
        states={e.name: np.asarray(rest[e.name], float) for e in els if e.n_states},
        speed=speed,
        stiffness_eigenvalue=_smallest_eigenvalue(G.T @ (k[:, None] * G)),
    )
