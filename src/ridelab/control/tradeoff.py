"""Ride trade-offs: comfort, working space and tyre load of passive, active and semi-active
designs on one road (:func:`tradeoff`, result :class:`Tradeoff`).

Each design point is evaluated on the model's linear system where it is linear — the passive
sweeps and the LQR closed loops — and by Monte Carlo where it is not (the clipped-optimal
semi-active dampers, :mod:`ridelab.control.designs`).

The linear points share one assembly: the model is assembled once, the LQR gains are computed
on its design matrices (:func:`~ridelab.control.lqr.design_matrices`, the weights and Riccati
equation of :func:`~ridelab.control.lqr`) for a whole chunk at once — the stable invariant
subspaces of the chunk's Hamiltonians by one batched eigendecomposition, each solution's
Riccati residual checked (<= ``RICCATI_RTOL``; a point that fails is solved by scipy's
``solve_continuous_are``, lqr's solver) — and the closed loop of gain ``K`` (command
``w = −K x − K_q P r``) is ``A − Bw K``, ``B − Bw [K_q P, 0]`` with outputs
``Cy − Dw K``, ``Dy − Dw [K_q P, 0]``. A passive parameter sweep is assembled at the base
point and once per swept path; where the linear system is affine in the swept parameters (a
damping coefficient: checked against one more assembly) the points are combinations of those,
otherwise each point is assembled. The random responses of a chunk of points are then one
batched pseudo-excitation (PEM) solve: batched eigendecompositions of the stacked ``A``,
modal responses of the shared road pseudo-excitations (the solver and grid of
:func:`ridelab.random_response`, so each point equals that analysis of its model). Chunks run
on the executor of :mod:`ridelab.sweep` and do not depend on it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ridelab import validation as V
from ridelab.comfort import weighted_rms_from_psd
from ridelab.control.designs import Active, Passive, SemiActive, check_designs
from ridelab.control.lqr import _weights, design_matrices
from ridelab.control.tradeoff_result import _NAMES, CRITERIA, Tradeoff, pareto_mask
from ridelab.errors import ControlError, EquilibriumError, ParameterError, UnknownOutputError
from ridelab.model import VehicleModel, assemble
from ridelab.model.linear_system import LinearSystem
from ridelab.model.system import check_model
from ridelab.progress import reporter
from ridelab.results.random import DEFAULT_BAND, DEFAULT_WEIGHTING, trapezoid_weights
from ridelab.spectral.pem import MODAL_COND_LIMIT, resolvent_rows
from ridelab.spectral.response import check_road, road_pseudo_excitations, road_speed
from ridelab.sweep import execute
from ridelab.threads import one_blas_thread

__all__ = ["Tradeoff", "tradeoff", "pareto_mask", "CRITERIA", "Passive", "Active", "SemiActive"]

#: linear design points per batched solve (fixed: the chunks do not depend on the executor)
CHUNK = 25
#: relative mismatch above which a passive sweep is taken as not affine in its parameters
_AFFINE_RTOL = 1e-12
#: relative Riccati residual above which a batched gain is solved again by scipy
RICCATI_RTOL = 1e-12


# --- outputs ----------------------------------------------------------------------------------
def _names(system, key: str, value) -> tuple[str, ...]:
    names = (value,) if isinstance(value, str) else tuple(value)
    if not names:
        raise ParameterError(f"outputs[{key!r}] = {value!r}: needs at least one output name")
    system.outputs(names)  # raises UnknownOutputError naming the output
    return names


def resolve_outputs(system, outputs) -> dict[str, tuple[str, ...]]:
    """The output names behind each criterion (:data:`CRITERIA`).

    ``outputs`` is None (defaults: ``body_acc``/``sws``/``dtl`` of a quarter car, else
    ``body_acc_cg``, every ``sws_*`` but the seat's and every dynamic tyre load), a triple
    ``(comfort, working_space, dtl)`` or a mapping with those keys; each entry one output
    name or a tuple of them (the criterion is then the largest of their RMS values).
    """
    model = system.model
    kinds = {o.name: o.kind for o in model.outputs}
    if outputs is None:
        if "body_acc" in kinds:
            outputs = ("body_acc", "sws", "dtl")
        else:
            sws = tuple(n for n in kinds if n.startswith("sws_") and n != "sws_seat")
            dtl = tuple(n for n, k in kinds.items() if k == "dynamic_tyre_load")
            outputs = ("body_acc_cg", sws, dtl)
    if isinstance(outputs, Mapping):
        unknown = set(outputs) - set(_NAMES)
        if unknown or len(outputs) != 3:
            raise ParameterError(f"outputs = {dict(outputs)!r}: expected the keys {_NAMES}")
        outputs = tuple(outputs[k] for k in _NAMES)
    if isinstance(outputs, str) or len(outputs) != 3:
        raise ParameterError(f"outputs = {outputs!r}: expected (comfort, working_space, dtl), "
                             "each an output name or a tuple of names")  # fmt: skip
    out = {k: _names(system, k, v) for k, v in zip(_NAMES, outputs, strict=True)}
    for name in out["comfort"]:
        o = model.output(name)
        if o.kind != "acceleration" or o.unit != "m/s^2":
            raise UnknownOutputError(
                f"outputs['comfort']: {name!r} is a {o.kind} in {o.unit}; "
                "the Wk comfort criterion needs an m/s^2 acceleration"
            )
    return out


# --- the linear points ------------------------------------------------------------------------
@dataclass(frozen=True)
class _Plant:
    """What every LQR point of a chunk needs (picklable)."""

    A: np.ndarray
    Bw: np.ndarray
    B: np.ndarray
    Cy: np.ndarray
    Dy: np.ndarray
    Dw: np.ndarray
    P: np.ndarray
    n_dof: int
    outputs: tuple[str, ...]  # every output of the model (weight rows)
    Cw: np.ndarray  # (Cy, Dw) of the weightable outputs
    Dww: np.ndarray
    actuators: tuple[str, ...]


@dataclass(frozen=True)
class _Chunk:
    """A batch of linear points: given matrices, or LQR weights on a plant."""

    labels: tuple[str, ...]
    U: np.ndarray = field(repr=False)
    f: np.ndarray = field(repr=False)
    comfort: tuple[int, ...]
    matrices: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
    plant: _Plant | None = None
    #: per point: (weighted output rows, their weights, actuator force weights)
    weights: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], ...] = ()


def _weight_matrices(plant: _Plant, rows: np.ndarray, w: np.ndarray, rw: np.ndarray):
    """``(Q, R, N)`` of :func:`~ridelab.control.lqr` for the weighted output rows."""
    Cy, Dw = plant.Cw[rows], plant.Dww[rows]
    Q = Cy.T @ (w[:, None] * Cy)
    N = Cy.T @ (w[:, None] * Dw)
    R = np.diag(rw) + Dw.T @ (w[:, None] * Dw)
    return Q, R, N


def _riccati_scipy(plant: _Plant, Q, R, N, label: str) -> np.ndarray:
    """The stabilizing solution by :func:`scipy.linalg.solve_continuous_are` (as lqr)."""
    from scipy.linalg import solve_continuous_are

    try:
        return np.asarray(solve_continuous_are(plant.A, plant.Bw, Q, R, s=N))
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise ControlError(f"tradeoff, design {label!r}: no stabilizing Riccati solution "
                           f"({exc})") from None  # fmt: skip


def _riccati_residual(A, B, Q, R, N, S) -> np.ndarray:
    """Relative residual of ``AᵀS + SA − (SB + N) R⁻¹ (BᵀS + Nᵀ) + Q = 0`` per design."""
    At = np.swapaxes(A, -1, -2)
    L = S @ B + N
    M = np.linalg.solve(R, np.swapaxes(L, -1, -2))
    res = At @ S + S @ A - L @ M + Q
    scale = (np.abs(At @ S).max(axis=(-1, -2)) + np.abs(L @ M).max(axis=(-1, -2))
             + np.abs(Q).max(axis=(-1, -2)))  # fmt: skip
    return np.asarray(np.abs(res).max(axis=(-1, -2)) / np.maximum(scale, 1e-300))


def _gains(plant: _Plant, weights, labels) -> np.ndarray:
    """The LQR gains of a chunk, shape (n_points, n_actuators, n_x).

    All points at once from the stable invariant subspaces of their Hamiltonians (batched
    :func:`numpy.linalg.eig`; ``S = X₂ X₁⁻¹``); a point whose eigenvalues do not split into
    ``n`` stable and ``n`` unstable ones, whose ``X₁`` is ill-conditioned or whose Riccati
    residual exceeds ``RICCATI_RTOL`` is solved by :func:`scipy.linalg.solve_continuous_are`
    (the solver of :func:`~ridelab.control.lqr`) instead.
    """
    A, Bw = plant.A, plant.Bw
    n = A.shape[0]
    Q, R, N = (np.stack(m) for m in zip(*(_weight_matrices(plant, *w) for w in weights),
                                          strict=True))  # fmt: skip
    Nt = np.swapaxes(N, 1, 2)
    Ri = np.linalg.inv(R)
    Ab = A[None] - Bw[None] @ Ri @ Nt
    H = np.block([[Ab, -(Bw[None] @ Ri @ Bw.T[None])],
                  [-(Q - N @ Ri @ Nt), -np.swapaxes(Ab, 1, 2)]])  # fmt: skip
    lam, V = np.linalg.eig(H)
    order = np.argsort(lam.real, axis=1)
    split = (np.take_along_axis(lam.real, order[:, n - 1 : n], axis=1)[:, 0] < 0) & (
        np.take_along_axis(lam.real, order[:, n : n + 1], axis=1)[:, 0] > 0
    )
    Vs = np.take_along_axis(V, order[:, None, :n], axis=2)
    X1, X2 = Vs[:, :n], Vs[:, n:]
    good = split & (np.linalg.cond(X1) < 1e10)
    S = np.zeros_like(Q)
    if good.any():  # S = X2 X1⁻¹: solve X1ᵀ Sᵀ = X2ᵀ
        St = np.linalg.solve(np.swapaxes(X1[good], 1, 2), np.swapaxes(X2[good], 1, 2)).real
        S[good] = 0.5 * (St + np.swapaxes(St, 1, 2))
    good &= _riccati_residual(A[None], Bw[None], Q, R, N, S) <= RICCATI_RTOL
    for i in np.flatnonzero(~good):
        S[i] = _riccati_scipy(plant, Q[i], R[i], N[i], labels[i])
    return np.asarray(np.linalg.solve(R, Bw.T[None] @ S + Nt))


def _closed_loops(chunk: _Chunk):
    """Stacked ``(A, B, Cy, Dy)`` of the chunk's points."""
    if chunk.matrices is not None:
        return chunk.matrices
    p = chunk.plant
    assert p is not None
    K = _gains(p, chunk.weights, chunk.labels)
    Kr = K[:, :, : p.n_dof] @ p.P
    Ku = np.concatenate([Kr, np.zeros_like(Kr)], axis=2)
    return (p.A[None] - p.Bw[None] @ K, p.B[None] - p.Bw[None] @ Ku,
            p.Cy[None] - p.Dw[None] @ K, p.Dy[None] - p.Dw[None] @ Ku)  # fmt: skip


def _stable(lam: np.ndarray, label: str) -> None:
    tol = 1e-9 * max(1.0, float(np.abs(lam).max(initial=0.0)))
    worst = lam[np.argmax(lam.real)]
    if worst.real > -tol:
        raise EquilibriumError(f"tradeoff, design {label!r}: the linear system is not "
                               f"asymptotically stable (eigenvalue {worst:.4g} 1/s)")  # fmt: skip


def _evaluate(chunk: _Chunk) -> tuple[np.ndarray, np.ndarray]:
    """``(variance (n_points, n_y), a_w (n_points, n_comfort))`` of a chunk: one batched
    modal PEM solve (an ill-conditioned eigenbasis takes the direct solve of that point)."""
    with one_blas_thread():
        A, B, C, D = _closed_loops(chunk)
        nf, m, nu = chunk.U.shape
        rows = chunk.U.reshape(nf * m, nu)
        iw = np.repeat(2j * np.pi * chunk.f, m)
        lam, Vm = np.linalg.eig(A)
        Y = np.empty((A.shape[0], nf * m, C.shape[1]), complex)
        for i, label in enumerate(chunk.labels):
            _stable(lam[i], label)
            try:
                Vinv = np.linalg.inv(Vm[i])
                cond = float(np.linalg.norm(Vm[i], 1) * np.linalg.norm(Vinv, 1))
            except np.linalg.LinAlgError:
                cond = math.inf
            if math.isfinite(cond) and cond <= MODAL_COND_LIMIT:
                eta = (rows @ (Vinv @ B[i]).T) / (iw[:, None] - lam[i][None, :])
                np.matmul(eta, (C[i] @ Vm[i]).T, out=Y[i])
            else:
                X, _ = resolvent_rows(A[i], rows @ B[i].T, iw.imag, solver="solve")
                np.matmul(X, C[i].T, out=Y[i])
            Y[i] += rows @ D[i].T
        psd = (Y.real**2 + Y.imag**2).reshape(A.shape[0], nf, m, -1).sum(axis=2)
        var = np.einsum("f,pfy->py", trapezoid_weights(chunk.f), psd)
        c = list(chunk.comfort)
        aw = weighted_rms_from_psd(chunk.f, np.moveaxis(psd[:, :, c], 1, 0), DEFAULT_WEIGHTING,
                                   band=DEFAULT_BAND)  # fmt: skip
    return var, np.asarray(aw, float).reshape(A.shape[0], len(c))


def _system_matrices(lin: LinearSystem, names: list[str]):
    A, B = lin.state_space()
    Cy, Dy = lin.output_matrices(names)
    return [np.array(A), np.array(B), Cy, Dy]


def _passive_matrices(model: VehicleModel, speed: float, lin: LinearSystem, design: Passive,
                      names: list[str]) -> tuple[list, str]:  # fmt: skip
    """The ``(A, B, Cy, Dy)`` of every point and how they were formed."""
    points = design.points()
    base = _system_matrices(lin, names)
    paths = [p for p in points[0] if any(pt[p] != model.get(p) for pt in points)]
    if not paths:
        return [base] * len(points), "the model's linear system"

    def assembled(values):
        return _system_matrices(assemble(model.replace(values), speed=speed).linear(), names)

    v0 = {p: float(model.get(p)) for p in paths}
    far = {p: max((pt[p] for pt in points), key=lambda v, p=p: abs(v - v0[p]))  # type: ignore[misc]
           for p in paths}  # fmt: skip
    slopes = {p: [(m1 - m0) / (far[p] - v0[p]) for m1, m0 in
                  zip(assembled({p: far[p]}), base, strict=True)] for p in paths}  # fmt: skip

    def affine(pt):
        return [b + sum((pt[p] - v0[p]) * slopes[p][k] for p in paths) for k, b in enumerate(base)]

    # the probe: a point that is not one of the assemblies (the farthest from the base)
    spans = {p: abs(far[p] - v0[p]) for p in paths}
    known = [v0] + [{**v0, p: far[p]} for p in paths]
    probes = [pt for pt in points if all(any(pt[p] != k[p] for p in paths) for k in known)]
    if not probes:
        return [affine(pt) for pt in points], f"affine in {paths} ({1 + len(paths)} assemblies)"
    probe = max(probes, key=lambda pt: sum(abs(pt[p] - v0[p]) / spans[p] for p in paths))
    check = assembled({p: probe[p] for p in paths})
    if all(np.abs(a - b).max(initial=0.0) <= _AFFINE_RTOL * max(np.abs(b).max(initial=0.0), 1.0)
           for a, b in zip(affine(probe), check, strict=True)):  # fmt: skip
        return [affine(pt) for pt in points], f"affine in {paths} (1 + {len(paths)} + 1 assemblies)"
    return [assembled({p: pt[p] for p in paths}) for pt in points], "assembled per point"


def _plant(lin: LinearSystem, names: list[str]) -> _Plant:
    A, Bw, E, P = design_matrices(lin)
    _, B = lin.state_space()
    Cy, Dy = lin.output_matrices(names)
    every = tuple(lin.assembled.outputs())
    Cw, _ = lin.output_matrices(list(every))
    return _Plant(A=np.array(A), Bw=np.array(Bw), B=np.array(B), Cy=Cy, Dy=Dy,
                  Dw=lin.actuator_output_matrix(names), P=P, n_dof=lin.n_dof, outputs=every,
                  Cw=Cw, Dww=lin.actuator_output_matrix(list(every)),
                  actuators=lin.actuator_names)  # fmt: skip


def _lqr_weights(plant: _Plant, weights, force_weights):
    """Validated weight vectors (the checks and messages of :func:`~ridelab.control.lqr`)."""
    W = _weights("weights", weights, plant.outputs, positive=False)
    Rw = _weights("force_weights", force_weights, plant.actuators, positive=True)
    missing = [a for a in plant.actuators if a not in Rw]
    if missing:
        raise ParameterError(f"force_weights = {dict(Rw)!r}: needs a weight for every actuator, "
                             f"missing {missing}")  # fmt: skip
    # the weighted rows in the order the weights were given (the order lqr sums them in)
    rows = np.array([plant.outputs.index(k) for k in W], dtype=np.int64)
    return rows, np.array([W[k] for k in W]), np.array([Rw[a] for a in plant.actuators])


# --- the semi-active points (Monte Carlo) -----------------------------------------------------
@dataclass(frozen=True)
class _MonteCarloTask:
    label: str
    model: VehicleModel = field(repr=False)
    road: Any = field(repr=False)
    speed: float
    design: SemiActive = field(repr=False)
    outputs: tuple[str, ...]


def _monte_carlo(task: _MonteCarloTask) -> dict[str, Any]:
    from ridelab.timedomain import monte_carlo

    d = task.design
    res = monte_carlo(task.model, task.road, speed=task.speed, n=d.n, duration=d.duration,
                      dt=d.dt, seed=d.seed, outputs=list(task.outputs), psd_outputs=[],
                      confidence=d.confidence)  # fmt: skip
    return {"rms": {o: res.rms[o] for o in task.outputs},
            "rms_ci": {o: tuple(res.rms_ci[o]) for o in task.outputs},
            "weighted_rms": dict(res.weighted_rms), "n": res.n}  # fmt: skip


def _run(task):
    """One task of the executor: a chunk of linear points or one Monte Carlo point."""
    return _evaluate(task) if isinstance(task, _Chunk) else _monte_carlo(task)


# --- the analysis -------------------------------------------------------------------------
#: default frequency grid, Hz: covers the Wk band and the wheel-hop range
DEFAULT_F = np.linspace(0.05, 80.0, 3200)


@dataclass
class _Plan:
    """The points and the tasks that evaluate them."""

    labels: list[str] = field(default_factory=list)
    kinds: list[str] = field(default_factory=list)
    parameters: list[dict] = field(default_factory=list)
    methods: list[str] = field(default_factory=list)
    tasks: list[Any] = field(default_factory=list)
    where: list[list[int]] = field(default_factory=list)  # the points of each task
    notes: list[str] = field(default_factory=list)

    def add(self, labels, kind, params, method) -> list[int]:
        start = len(self.labels)
        self.labels += labels
        self.kinds += [kind] * len(labels)
        self.parameters += [dict(p) for p in params]
        self.methods += [method] * len(labels)
        return list(range(start, len(self.labels)))

    def push(self, task, idx: list[int]) -> None:
        self.tasks.append(task)
        self.where.append(idx)


def _plan(model, speed, road, families, lin, names, U, f, comfort) -> _Plan:
    plan = _Plan()
    plant: _Plant | None = None
    for fam in families:
        labels = fam.labels()
        if isinstance(fam, Passive):
            mats, how = _passive_matrices(model, speed, lin, fam, names)
            idx = plan.add(labels, fam.kind, fam.points(), "pem")
            plan.notes.append(f"{fam.label}: linear, PEM on the grid; matrices {how}")
            for s in range(0, len(idx), CHUNK):
                part = mats[s : s + CHUNK]
                stacks = (
                    np.stack([m[0] for m in part]),
                    np.stack([m[1] for m in part]),
                    np.stack([m[2] for m in part]),
                    np.stack([m[3] for m in part]),
                )
                plan.push(_Chunk(labels=tuple(labels[s : s + CHUNK]), U=U, f=f, comfort=comfort,
                                 matrices=stacks), idx[s : s + CHUNK])  # fmt: skip
            continue
        if not lin.n_actuators:
            raise ControlError(f"model {model.name!r} has no actuator for the {fam.kind} design "
                               f"{fam.label!r}: add one with model.with_actuator(name, "
                               "across=element)")  # fmt: skip
        if isinstance(fam, Active):
            plant = plant or _plant(lin, names)
            weights = [_lqr_weights(plant, w, fw)
                       for w, fw in zip(fam.weights, fam.force_weights, strict=True)]  # fmt: skip
            idx = plan.add(labels, fam.kind, fam.points(), "pem")
            plan.notes.append(f"{fam.label}: LQR on the model's design matrices (one assembly, "
                              "gains batched by Hamiltonian eigenvectors, residual-checked), "
                              "closed loop A - Bw K, linear, PEM on the grid")  # fmt: skip
            for s in range(0, len(idx), CHUNK):
                plan.push(_Chunk(labels=tuple(labels[s : s + CHUNK]), U=U, f=f, comfort=comfort,
                                 plant=plant, weights=tuple(weights[s : s + CHUNK])),
                          idx[s : s + CHUNK])  # fmt: skip
            continue
        plan.notes.append(
            f"{fam.label}: clipped-optimal dampers [{fam.c_min:g}, {fam.c_max:g}] N*s/m, "
            "nonlinear; the equivalent linearization does not apply (the damper force reads "
            "sensor ports beyond its own deflection and velocity): Monte Carlo, "
            f"n = {fam.n} realizations of {fam.duration:g} s at dt = {fam.dt:g} s, seed "
            f"{fam.seed}, {100 * fam.confidence:g} % Student intervals of the RMS"
        )
        method = f"monte-carlo n={fam.n} seed={fam.seed}"
        idx = plan.add(labels, fam.kind, fam.points(), method)
        base = model.replace(fam.passive) if fam.passive else model
        from ridelab.control.lqr import lqr

        for i, w, fw in zip(idx, fam.weights, fam.force_weights, strict=True):
            ctrl = lqr(model, speed=speed, weights=w, force_weights=fw)
            semi = ctrl.clipped(base, c_min=fam.c_min, c_max=fam.c_max)
            plan.push(_MonteCarloTask(label=plan.labels[i], model=semi, road=road, speed=speed,
                                      design=fam, outputs=tuple(names)), [i])  # fmt: skip
    return plan


def tradeoff(
    model: VehicleModel,
    *,
    speed: float,
    road,
    designs,
    f=None,
    outputs=None,
    executor=None,
    progress=None,
) -> Tradeoff:
    """Comfort, working space and dynamic tyre load of passive, active and semi-active designs.

    Parameters
    ----------
    model : VehicleModel
        The vehicle; with actuators (:meth:`VehicleModel.with_actuator
        <ridelab.model.VehicleModel.with_actuator>`) for active and semi-active designs (the
        passive points are its open loop: an actuator without feedback delivers no force).
    speed : float
        Vehicle speed, m/s (> 0).
    road : SpectralRoad
        The road (``rl.road.iso8608("C")`` …).
    designs : Passive, Active, SemiActive or a sequence of them
        The design families (:mod:`ridelab.control.designs`); each expands to its points.
    f : array_like, optional
        Frequency grid of the linear points, Hz (default 0.05–80 Hz, 3200 points); as
        :func:`ridelab.random_response` with ``method="pem"``, whose numbers each linear
        point reproduces.
    outputs : tuple or mapping, optional
        The outputs of ``(comfort, working_space, dtl)``, each a name or a tuple of names
        (the criterion is the largest of them); default ``("body_acc", "sws", "dtl")`` for a
        quarter car, else ``body_acc_cg``, every ``sws_*`` but the seat's and every tyre
        load.
    executor : concurrent.futures.Executor, optional
        Runs the tasks (chunks of linear points, Monte Carlo points), e.g. from
        :func:`ridelab.sweep.executor_for` (a process pool or a Dask cluster); None runs them
        here. The numbers do not depend on it.
    progress : None, bool or callable
        :mod:`ridelab.progress` (task ``"tradeoff"``, unit ``"designs"``).

    Returns
    -------
    Tradeoff
        Criteria per point, Pareto flags (:meth:`Tradeoff.pareto`), ``plot()``,
        ``to_dataframe()``, ``to_xarray()``, ``summary()``.

    Raises
    ------
    ParameterError, ParameterTypeError
        Bad speed, road, grid, design or weights (naming them).
    UnknownOutputError
        An unknown output, or a comfort output that is not an m/s² acceleration.
    ControlError
        An active or semi-active design on a model without actuators, or an LQR design
        without a stabilizing solution.
    EquilibriumError
        A design whose linear system is unstable.

    Examples
    --------
    >>> import numpy as np, ridelab as rl
    >>> car = rl.preset("elantra-quarter-car").with_actuator("actuator", across="suspension")
    >>> res = rl.control.tradeoff(car, speed=20.0, road=rl.road.iso8608("C"), designs=[
    ...     rl.control.Passive(damping={"suspension_damper.c1": [500.0, 1500.0, 4000.0]}),
    ...     rl.control.Active(weights=[{"body_acc": 1.0, "sws": q} for q in (1e3, 1e4)])])
    >>> len(res), res.kinds[-1]
    (5, 'active')
    """
    model = check_model(model)
    speed = road_speed(speed)
    check_road(road)
    f = V.frequency_grid("f", DEFAULT_F if f is None else f)
    families = check_designs(designs)
    system = assemble(model, speed=speed)
    crit = resolve_outputs(system, outputs)
    names = list(dict.fromkeys(n for k in _NAMES for n in crit[k]))
    lin = system.linear()
    U = road_pseudo_excitations(lin, road, f, speed)
    comfort = tuple(names.index(n) for n in crit["comfort"])
    plan = _plan(model, speed, road, families, lin, names, U, f, comfort)
    n = len(plan.labels)
    rms = np.full((n, len(names)), np.nan)
    interval = np.full((n, 3, 2), np.nan)
    done = [0]
    confidence = [math.nan]
    with reporter(progress, "tradeoff", total=n, unit="designs") as report:

        def on_done(t: int, value) -> None:
            idx = plan.where[t]
            if isinstance(value, tuple):
                var, aw = value
                rms[idx] = np.sqrt(np.maximum(var, 0.0))
                rms[np.ix_(idx, list(comfort))] = aw
            else:
                task = plan.tasks[t]
                confidence[0] = task.design.confidence
                rms[idx[0]] = [value["rms"][o] for o in names]
                rms[idx[0], list(comfort)] = [value["weighted_rms"][names[c]] for c in comfort]
                for k, key in enumerate(_NAMES[1:], start=1):
                    j = int(np.argmax([value["rms"][o] for o in crit[key]]))
                    interval[idx[0], k] = value["rms_ci"][crit[key][j]]
            done[0] += len(idx)
            report(done[0])

        execute(_run, plan.tasks, executor=executor, on_done=on_done)
    cols = {k: [names.index(o) for o in crit[k]] for k in _NAMES}
    crit_values = {k: rms[:, cols[k]].max(axis=1) for k in _NAMES}
    units = {o: model.output(o).unit for o in names}
    units.update({c: u for c, _, u in CRITERIA})
    return Tradeoff(
        labels=tuple(plan.labels), kinds=tuple(plan.kinds), methods=tuple(plan.methods),
        parameters=tuple(plan.parameters), comfort=crit_values["comfort"],
        working_space=crit_values["working_space"], dtl=crit_values["dtl"], interval=interval,
        output_rms=rms, criteria_outputs=crit, outputs=tuple(names), units=units, speed=speed,
        model_name=model.name, road=repr(road), confidence=confidence[0],
        notes=tuple(plan.notes),
    )  # fmt: skip
