"""Basins of attraction of a forced system over a 2-D grid of initial states:
:func:`basins`.

Every grid point is integrated by the compiled batch primitive
(:meth:`ridelab.kernels.Kernel.periodic_batch`, numba ``prange`` over the initial states,
sections only) and labelled by the attractor its section reaches:

- a **period-k** section (spread ``D_k <= section_tol``, :mod:`ridelab.nonlinear.classify`)
  is the cycle of its last k points; two cycles are the same attractor when one is a rotation
  of the other within ``match_tol`` (relative to the orbit size);
- a **non-periodic** section (quasi-periodic or chaotic) is summarized by the mean and standard
  deviation of its points; two clouds are the same attractor when both agree within
  ``cloud_tol`` of the orbit size (an approximate test: finite clouds of one chaotic attractor
  fluctuate — coexisting non-periodic attractors closer than that are merged);
- a diverged trajectory gets the label −1.

Each attractor is then classified properly (regime and largest Lyapunov exponent) from one
representative trajectory by :func:`ridelab.nonlinear.periodic.steady_state`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterError, ParameterTypeError
from ridelab.guards import basins_bytes, check_cost
from ridelab.nonlinear.classify import orbit_scale, section_distances
from ridelab.nonlinear.forcing import HarmonicForce, HarmonicRoad
from ridelab.nonlinear.periodic import Problem, prepare, steady_state
from ridelab.options import PeriodicOptions, moved_keywords, options_of
from ridelab.progress import Progress, reporter
from ridelab.results.periodic import Attractor, BasinsResult

__all__ = ["basins", "DEFAULT_OPTIONS"]

#: the default settings of :func:`basins` (64 periods in each section)
DEFAULT_OPTIONS = PeriodicOptions(record_periods=64)


def _grid(system, grid) -> tuple[tuple[str, str], tuple[np.ndarray, np.ndarray]]:
    if not isinstance(grid, Mapping):
        raise ParameterTypeError(
            f"grid = {V.short(grid)!r} ({type(grid).__name__}): expected a mapping of two state "
            "names to value arrays, e.g. {'body.z': np.linspace(-1, 1, 51), 'body.z_dot': ...}"
        )
    if len(grid) != 2:
        raise ParameterError(
            f"grid has {len(grid)} entries ({', '.join(map(str, grid))}): expected exactly two "
            "state names"
        )
    names, axes = [], []
    for name, vals in grid.items():
        if name not in system.state_names:
            raise ParameterError(
                f"grid[{name!r}]: model {system.model.name!r} has no state {name!r} "
                f"(states: {', '.join(system.state_names)})"
            )
        a = V.real_array(f"grid[{name!r}]", vals, ndim=1)
        if a.size == 0:
            raise ParameterError(f"grid[{name!r}] = []: give at least one value")
        names.append(name)
        axes.append(a)
    if names[0] == names[1]:  # pragma: no cover - a mapping cannot repeat a key
        raise ParameterError("grid: the two states must differ")
    return (names[0], names[1]), (axes[0], axes[1])


def _same_cycle(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    """Whether cycle ``b`` is a rotation of cycle ``a`` within ``tol`` (normalized units)."""
    k = a.shape[0]
    return any(np.max(np.abs(np.roll(b, r, axis=0) - a)) <= tol for r in range(k))


def _labels(prob: Problem, P: np.ndarray, ok: np.ndarray, *, match_tol: float,
            cloud_tol: float) -> tuple[np.ndarray, list[dict]]:  # fmt: skip
    """The attractor label of every section ``P[m]`` (−1 diverged) and one record per
    attractor (its period k, its cycle or its cloud, one member)."""
    opt = prob.options
    labels = np.full(P.shape[0], -1, dtype=np.int64)
    attractors: list[dict] = []
    if not np.any(ok):
        return labels, attractors
    # orbit size from one converged trajectory, and the spread of every section
    first = int(np.flatnonzero(ok)[0])
    ref = steady_state(prob.with_start(P[first, -1]))
    scale = np.maximum(orbit_scale(ref.X) if ref.ok else 0.0,
                       orbit_scale(P[ok].reshape(-1, prob.system.n_x)))  # fmt: skip
    for m in np.flatnonzero(ok):
        D = section_distances(P[m], scale, opt.max_period)
        hits = np.flatnonzero(D <= opt.section_tol)
        Q = P[m] / scale
        if hits.size:
            k = int(hits[0]) + 1
            cyc = Q[-k:]
            for a in attractors:
                if a["k"] == k and _same_cycle(a["cycle"], cyc, match_tol):
                    labels[m] = a["label"]
                    break
            else:
                labels[m] = len(attractors)
                attractors.append({"label": len(attractors), "k": k, "cycle": cyc,
                                   "member": m})  # fmt: skip
        else:
            mu, sd = Q.mean(axis=0), Q.std(axis=0)
            for a in attractors:
                if a["k"] == 0 and np.max(np.abs(a["mu"] - mu)) <= cloud_tol and \
                        np.max(np.abs(a["sd"] - sd)) <= cloud_tol:  # fmt: skip
                    labels[m] = a["label"]
                    break
            else:
                labels[m] = len(attractors)
                attractors.append({"label": len(attractors), "k": 0, "mu": mu, "sd": sd,
                                   "member": m})  # fmt: skip
    return labels, attractors


def _classified(prob: Problem, P: np.ndarray, labels: np.ndarray,
                attractors: list[dict]) -> list[Attractor]:  # fmt: skip
    """Each attractor classified (regime, LLE) from the trajectory of one member."""
    found = []
    for a in attractors:
        m = a["member"]
        ss = steady_state(prob.with_start(P[m, -1]))
        pts = P[m, -a["k"]:] if a["k"] else P[m]
        regime = ss.regime if ss.ok else "diverged"
        if a["k"] and ss.ok and ss.period != a["k"]:
            regime = f"period-{a['k']}"
        found.append(Attractor(label=a["label"], regime=regime, period=a["k"], points=pts,
                               lle=ss.lle if ss.ok else np.nan,
                               fraction=float(np.mean(labels == a["label"]))))  # fmt: skip
    return found


#: grid points per batched kernel call: the blocks report progress and stay parallel inside
_BLOCK = 256


def _integrate(prob, X0: np.ndarray, opt: PeriodicOptions, progress: Progress):
    """Integrate every initial state (rows of ``X0``) in blocks of :data:`_BLOCK`; each
    state's trajectory is independent of the others, so the blocks give the single batch's
    result. Returns the statuses and the section points."""
    R, RD, LOAD = prob.samples
    kernel = prob.system.kernel
    statuses, sections = [], []
    with reporter(progress, "basins", total=len(X0), unit="initial states") as report:
        for start in range(0, len(X0), _BLOCK):
            st, P = kernel.periodic_batch(
                X0[start:start + _BLOCK], opt.n_periods, opt.steps_per_period, prob.period_s,
                R, RD, LOAD, record_from=opt.transient_periods, limit=opt.divergence_limit,
            )  # fmt: skip
            statuses.append(st)
            sections.append(P)
            report(min(start + _BLOCK, len(X0)), label=f"{len(statuses)} blocks")
    return np.concatenate(statuses), np.concatenate(sections)


@moved_keywords(PeriodicOptions)
def basins(
    model,
    frequency_hz: float,
    amplitude: float | None = None,
    *,
    grid: Mapping[str, Sequence[float] | np.ndarray],
    excitation: HarmonicRoad | HarmonicForce | None = None,
    phase: float = 0.0,
    speed: float = 0.0,
    base_state: Mapping[str, float] | Sequence[float] | None = None,
    options: PeriodicOptions | Mapping | None = None,
    match_tol: float = 1e-2,
    cloud_tol: float = 0.1,
    force: bool = False,
    progress: Progress = None,
) -> BasinsResult:
    """Label a 2-D grid of initial states by the attractor each reaches (module docstring).

    Parameters
    ----------
    model : VehicleModel
        The model.
    frequency_hz : float
        Forcing frequency, Hz (> 0).
    amplitude : float, optional
        Harmonic road amplitude, m (>= 0), unless ``excitation`` is given.
    grid : mapping of str to array_like
        Exactly two state names and their values (state units), e.g.
        ``{"body.z": np.linspace(-1, 1, 51), "body.z_dot": np.linspace(-5, 5, 51)}``.
    excitation : HarmonicRoad or HarmonicForce, optional
        The forcing instead of ``amplitude``.
    phase : float
        Road phase, rad (with ``amplitude``).
    speed : float
        Vehicle speed, m/s.
    base_state : mapping or array_like, optional
        The states not in ``grid`` (default the static equilibrium at rest), as
        ``initial_state`` of :func:`~ridelab.periodic_response`.
    options : PeriodicOptions or dict, optional
        The numerical settings (:class:`~ridelab.options.PeriodicOptions`): periods before the
        section (``transient_periods``), periods in it (``record_periods``), RK4 steps per
        period, the largest k and the spread ``section_tol`` of a period-k cycle, the
        divergence limit; the others classify each attractor's representative trajectory.
        Default :data:`DEFAULT_OPTIONS` (``PeriodicOptions(record_periods=64)``); a dict
        changes fields of it.
    match_tol : float
        Largest relative distance between the points of one cycle reached twice, -.
    cloud_tol : float
        Largest relative difference of the mean and standard deviation of two clouds of one
        non-periodic attractor, -.
    force : bool
        Run even when the estimated memory (the sections of every grid point,
        :func:`ridelab.guards.basins_bytes`) exceeds the limit
        (:func:`ridelab.guards.check_cost`).
    progress : None, bool or callable
        One event per block of grid points integrated (``done`` counts initial states;
        :mod:`ridelab.progress`).

    Returns
    -------
    BasinsResult
        ``.labels`` (grid shape, −1 diverged), ``.attractors`` (regime, period, section
        points, LLE, basin fraction each), ``.to_xarray()``, ``.plot()``.

    Examples
    --------
    >>> import numpy as np, ridelab as rl
    >>> qc = rl.preset("bifurcation-quarter-car")
    >>> bs = rl.basins(qc, 4.0, 0.2, grid={"body.z": np.linspace(-1, 1, 5),
    ...                                    "body.z_dot": np.linspace(-8, 8, 5)},
    ...                options={"transient_periods": 60, "record_periods": 8})
    >>> [a.regime for a in bs.attractors], bs.labels.shape
    (['period-1'], (5, 5))
    """
    opt = options_of(PeriodicOptions, options, default=DEFAULT_OPTIONS)
    match_tol = V.real("match_tol", match_tol, "-", "positive")
    cloud_tol = V.real("cloud_tol", cloud_tol, "-", "positive")
    prob = prepare(model, frequency_hz, amplitude, excitation=excitation, phase=phase,
                   speed=speed, initial_state=base_state, options=opt)  # fmt: skip
    system = prob.system
    names, axes = _grid(system, grid)
    shape = (axes[0].size, axes[1].size)
    check_cost(f"basins: a {shape[0]} × {shape[1]} grid of {opt.record_periods} recorded "
               "periods", basins_bytes(shape[0] * shape[1], system.n_x, opt.record_periods)
               + opt.record_bytes(len(prob.outputs) + system.n_x, system.n_x),
               force=force, detail="a coarser grid or fewer record_periods")  # fmt: skip
    i0, i1 = system.state_names.index(names[0]), system.state_names.index(names[1])
    A, B = np.meshgrid(axes[0], axes[1], indexing="ij")
    X0 = np.repeat(prob.x0[None, :], A.size, axis=0)
    X0[:, i0], X0[:, i1] = A.ravel(), B.ravel()
    status, P = _integrate(prob, X0, opt, progress)
    labels, attractors = _labels(prob, P, status == 0, match_tol=match_tol, cloud_tol=cloud_tol)
    found = _classified(prob, P, labels, attractors)
    s = system
    return BasinsResult(
        names=names, grid=axes, labels=labels.reshape(A.shape), attractors=tuple(found),
        base_state=prob.x0, frequency_hz=prob.frequency_hz,
        excitation=prob.excitation.describe(), state_names=s.state_names,
        units=dict(zip(s.state_names, s.state_units, strict=True)), model_name=s.model.name,
    )  # fmt: skip
