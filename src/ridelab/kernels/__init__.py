"""ridelab.kernels — the compiled backend of the assembled system.

:class:`Kernel` (``rl.assemble(model, speed=v).kernel``) owns the module generated for the
system's structure (:mod:`~ridelab.kernels.codegen`, cached on disk by
:mod:`~ridelab.kernels.cache`) and the system's parameter vector, and exposes the primitives
the analyses are built on: RK4 stepping over a road-sample grid with outputs computed on the
fly, the parallel ensemble loop, adaptive Dormand–Prince, Newmark, and the outputs of stored
states. The analyses never call numba themselves.

The primitives are written once, as real code, in :mod:`~ridelab.kernels.primitives` and
:mod:`~ridelab.kernels.primitives_periodic`; the generated module is the structure's head
(sizes, ``unpack``, ``rhs``) followed by their bodies. They take the named tuples of
:mod:`~ridelab.kernels.records`, which :class:`Kernel` builds.
"""

from __future__ import annotations

import gc
import logging
import os
import sys
import threading
from dataclasses import dataclass

import numpy as np

from ridelab.kernels.cache import cache_dir, load_module
from ridelab.kernels.codegen import N_PAR, Structure, parameter_vector, structure_of
from ridelab.kernels.records import (
    STATUS,
    EnsembleOut,
    Forcing,
    OutputRows,
    PeriodicOut,
    RoadGrid,
    Saved,
)

__all__ = ["Kernel", "CompiledOutputs", "ProfileRoad", "STATUS", "N_PAR", "Structure",
           "cache_dir", "LOGGER", "Recycler", "RECYCLER"]  # fmt: skip

#: the logger of compilation notices (INFO; the CLI shows them, the library stays quiet)
LOGGER = logging.getLogger("ridelab")

# the primitives of the periodic analyses (the others are the time-domain ones), and about
# how long a new structure's primitives of each family take to compile, s (measured on a
# 2-core machine, seed-002 quarter car: HB 2.7–2.9 s, shooting 4.1–4.3 s idle, up to twice
# that under load; the notice only gives the order of magnitude)
_PERIODIC = frozenset({"periodic", "periodic_lyapunov", "periodic_batch", "monodromy", "evaluate",
                       "jacobian"})
_COMPILE_S = {"periodic": 5, "time-domain": 4}
_ANNOUNCED: set[str] = set()


def _announce_compilation(dispatcher, name: str) -> None:
    """Log (INFO, once per process and family of primitives) that ``dispatcher`` is about to
    be compiled: nothing compiled in this process and no compiled code in the cache."""
    if dispatcher.overloads:
        return
    cache = getattr(dispatcher, "_cache", None)
    index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
    if index is None or os.path.exists(index):
        return  # loaded from the cache (or not cached at all: nothing to say)
    family = "periodic" if name in _PERIODIC else "time-domain"
    if family in _ANNOUNCED:
        return
    _ANNOUNCED.add(family)
    LOGGER.info(
        "ridelab: compiling the %s kernels for a new model structure (about %d s, once; "
        "cached in %s)", family, _COMPILE_S[family], os.path.dirname(index),
    )  # fmt: skip


@dataclass(frozen=True)
class ProfileRoad:
    """Road profiles read inside the kernel; road rates are ``speed`` × the interpolating
    segment's slope (:meth:`ridelab.road.Profile.elevation_and_slope`).

    Parameters
    ----------
    Z : ndarray, shape (n_tracks, n_x)
        Elevation of each track on the grid, m (ensembles pass one per realization instead).
    x0, dx : float
        First sample and spacing of the uniform grid, m.
    start : float
        Distance of the first wheel at t = 0, m (it is at ``start + speed·t``).
    speed : float
        Vehicle speed, m/s.
    offsets : ndarray, shape (n_road,)
        Distance of each wheel behind the first one, m.
    tracks : ndarray of int, shape (n_road,)
        Track (row of ``Z``) each wheel reads.
    """

    Z: np.ndarray
    x0: float
    dx: float
    start: float
    speed: float
    offsets: np.ndarray
    tracks: np.ndarray


@dataclass(frozen=True)
class CompiledOutputs:
    """An output map in the kernels' layout: compressed rows of ``S`` and ``y0``.

    The outputs are ``y = S s + y0`` of the signal vector ``s = [q − q_s, q̇, q̈, f − f_s, r, ṙ]``
    (:class:`~ridelab.model.system.OutputMap`), with ``S`` stored as compressed sparse rows.

    Attributes
    ----------
    names : tuple of str
        Output names, in row order.
    Sp : ndarray of int64, shape (n_out + 1,)
        Row pointers: the entries of row ``i`` are ``Sp[i]:Sp[i + 1]``.
    Si : ndarray of int64, shape (nnz,)
        Signal index of each stored entry.
    Sv : ndarray of float, shape (nnz,)
        Value of each stored entry.
    y0 : ndarray, shape (n_out,)
        Constant part (the static contact force of absolute contact-force outputs), N.
    """

    names: tuple[str, ...]
    Sp: np.ndarray
    Si: np.ndarray
    Sv: np.ndarray
    y0: np.ndarray


def _csr(S: np.ndarray):
    ptr, idx, val = [0], [], []
    for row in S:
        nz = np.flatnonzero(row)
        idx.extend(nz.tolist())
        val.extend(row[nz].tolist())
        ptr.append(len(idx))
    return (
        np.array(ptr, dtype=np.int64),
        np.array(idx, dtype=np.int64),
        np.array(val, dtype=float),
    )


def _refcounts(arrays: tuple) -> list[int]:
    return [sys.getrefcount(arrays[i]) for i in range(len(arrays))]


class Recycler:
    """The output buffers of the last fixed-step run, handed out again once nothing but the
    recycler holds them.

    A run of ``rl.simulate`` writes its states, outputs, forces and road into fresh arrays;
    a fresh array of megabytes costs the kernel's first write of every page a page fault
    (measured: 8 MB of fresh pages cost 4 ms, more than a 20 s full-car RK4 run). A caller
    that drops each result before the next call (an optimization's objective, a sweep keeping
    metrics) gets the same memory back, already mapped. An array is reused only when no
    object at all refers to it besides the recycler (its reference count: every view,
    result, memoryview or xarray object built on it holds a reference to it), and only in
    the shapes asked for; everything is overwritten by the run. At most ``limit`` bytes are
    kept (one set of buffers, shared by every kernel of the process).

    Parameters
    ----------
    limit : int
        Largest total size of the kept buffers, bytes.
    """

    def __init__(self, limit: int = 64 * 2**20) -> None:
        self.limit = int(limit)
        self._lock = threading.Lock()
        self._spare: tuple[np.ndarray, ...] = ()
        self._free = _refcounts((np.empty(0),))[0]  # the count of an array only it holds
        self.reused = 0  # how many sets were handed out again (for tests and benchmarks)

    def take(self, shapes: list[tuple[int, ...]]) -> tuple[np.ndarray, ...]:
        """Writable float arrays of ``shapes``: the kept set when it has these shapes and
        nothing else holds it, else fresh ones (kept in its place when small enough).

        A result of :func:`ridelab.simulate` is freed by the cyclic garbage collector (its
        ``outputs`` refer back to it), so when the kept set has the shapes asked for but is
        still held, the youngest generation is collected once (``gc.collect(0)``: tens of
        microseconds) before giving up on it."""
        shapes = [tuple(s) for s in shapes]
        for attempt in range(2):
            with self._lock:
                spare = self._spare
                fits = len(spare) == len(shapes) and all(
                    a.shape == s for a, s in zip(spare, shapes, strict=True)
                )
                if fits and max(_refcounts(spare), default=0) <= self._free:
                    for a in spare:
                        a.flags.writeable = True  # a result froze it in place
                    self.reused += 1
                    return spare
                if not fits or attempt:
                    fresh = tuple(np.empty(s) for s in shapes)
                    if sum(a.nbytes for a in fresh) <= self.limit:
                        self._spare = fresh
                    return fresh
            del spare
            gc.collect(0)  # outside the lock: a finalizer may run anything
        raise AssertionError("unreachable")

    def clear(self) -> None:
        """Drop the kept buffers."""
        with self._lock:
            self._spare = ()


#: the process's recycler of fixed-step output buffers (:class:`Recycler`)
RECYCLER = Recycler()


class Kernel:
    """Compiled primitives of one :class:`~ridelab.model.system.AssembledSystem`.

    Parameters
    ----------
    system : AssembledSystem
        The system; its structure selects (or generates) the compiled module, its values fill
        the parameter vector.
    """

    def __init__(self, system) -> None:
        self.system = system
        self.structure: Structure = structure_of(system)
        self.module = load_module(self.structure)
        self.pv = parameter_vector(system, self.structure)
        self.pv.flags.writeable = False
        self.no_load = np.zeros(system.n_dof)
        self.no_load.flags.writeable = False
        self._outputs: dict[tuple[str, ...], tuple[CompiledOutputs, OutputRows]] = {}

    def _primitive(self, name: str):
        """The compiled primitive ``name`` of the module (a compilation notice first when it
        is compiled now, see :data:`LOGGER`)."""
        dispatcher = getattr(self.module, name)
        _announce_compilation(dispatcher, name)
        return dispatcher

    @property
    def key(self) -> str:
        """The structure key (name of the cached module; read from it, as hashing the
        structure again costs a new process milliseconds)."""
        return self.module.__name__.removeprefix("ridelab_kernel_")

    @property
    def source(self) -> str:
        """The generated Python source of this structure's module."""
        from ridelab.kernels.codegen import generate_source

        return generate_source(self.structure)

    def outputs(self, names=None) -> CompiledOutputs:
        """The compiled output map of the named outputs (default all), cached."""
        return self._output_pair(names)[0]

    def output_rows(self, names=None) -> OutputRows:
        """The named outputs (default all) as the primitives read them, cached."""
        return self._output_pair(names)[1]

    def _output_pair(self, names):
        om = self.system.output_map(names)
        if om.names not in self._outputs:
            Sp, Si, Sv = _csr(om.S)
            co = CompiledOutputs(om.names, Sp, Si, Sv, np.array(om.y0))
            s = self.system
            qs = np.asarray(s.equilibrium.q, float)
            fs = np.asarray(s.static_force, float)
            full = om.names == s.outputs(None)
            self._outputs[om.names] = (co, OutputRows(qs, fs, Sp, Si, Sv, co.y0, full))
        return self._outputs[om.names]

    def _saved(self, n_save, n_out) -> Saved:
        """Buffers of a fixed-step run (:data:`RECYCLER`'s when free)."""
        nx, ne, nr = self.system.n_x, self.system.n_elements, self.system.n_road
        X, Y, F, RO = RECYCLER.take([(n_save, nx), (n_out, n_save), (n_save, ne), (n_save, nr)])
        return Saved(X, Y, F, RO, np.empty(nx))

    def limits(self, limit: float) -> np.ndarray:
        """The divergence limit of each state: ``limit`` times the state's scale
        (:attr:`AssembledSystem.state_scale <ridelab.model.AssembledSystem.state_scale>`)."""
        return float(limit) * self.system.state_scale

    @staticmethod
    def _grid(road: ProfileRoad) -> RoadGrid:
        return RoadGrid(float(road.x0), float(road.dx), float(road.start), float(road.speed),
                        road.offsets, road.tracks)  # fmt: skip

    # --- primitives -------------------------------------------------------------------------

    def rk4(self, x0, dt, n_steps, R, RD, *, save_every=1, outputs=None, limit=1e3, load=None):
        """Fixed-step RK4 from ``x0`` over road samples ``R``, ``RD`` (rows at ``k·dt/2``).

        Returns
        -------
        status, failed_step : int
        X : ndarray, shape (n_save, n_x)
            States every ``save_every`` steps (row 0 = ``x0``).
        Y : ndarray, shape (n_out, n_save)
            Outputs at the same instants (one contiguous row per output), computed during the
            integration.
        F : ndarray, shape (n_save, n_el)
            Element forces, N.
        road : ndarray, shape (n_save, n_road)
            Road elevation under each wheel, m.
        x_last : ndarray, shape (n_x,)
            The last state (the failing one on failure).
        """
        rows = self.output_rows(outputs)
        saved = self._saved(n_steps // save_every + 1, rows.y0.size)
        status, k = self._primitive("rk4")(
            np.ascontiguousarray(x0, dtype=float), float(dt), int(n_steps), int(save_every),
            R, RD, self.pv, self.no_load if load is None else load, self.limits(limit), rows, saved,
        )  # fmt: skip
        return int(status), int(k), *saved

    def rk4_profile(self, x0, dt, n_steps, road, *, save_every=1, outputs=None, limit=1e3):
        """Fixed-step RK4 reading the road profiles inside the kernel (``road`` a
        :class:`ProfileRoad`); returns as :meth:`rk4`."""
        rows = self.output_rows(outputs)
        saved = self._saved(n_steps // save_every + 1, rows.y0.size)
        status, k = self._primitive("rk4_profile")(
            np.ascontiguousarray(x0, dtype=float), float(dt), int(n_steps), int(save_every),
            road.Z, self._grid(road), self.pv, self.no_load, self.limits(limit), rows, saved,
        )  # fmt: skip
        return int(status), int(k), *saved

    def ensemble(self, x0, dt, n_steps, keep_from, Z, road, *, outputs=None, weighting=None,
                 weighted=(), keep=None, limit=1e3, out=None):  # fmt: skip
        """RK4 over many road-profile realizations in parallel, the road read from each
        realization's profiles ``Z`` (n_real, n_tracks, n_x) on the grid of ``road`` (a
        :class:`ProfileRoad` giving grid, start, speed, offsets and tracks).

        Returns
        -------
        status, failed : ndarray of int, shape (n_real,)
        Y : ndarray, shape (n_real, n_kept_outputs, n_steps + 1 − keep_from)
            Histories of the kept steps of the outputs with indices ``keep`` (default all;
            the statistics cover every output either way).
        stats : ndarray, shape (n_real, n_out, 3)
            Per realization and output: mean, mean square, and the mean square after the
            weighting filter ``weighting`` (SOS, shape (n_sec, 6)) for the output indices in
            ``weighted`` (NaN for the others).

        ``out`` is an optional buffer of at least ``n_real`` rows of ``Y``'s shape, reused by
        a caller that runs many chunks (fresh pages of a large array cost about as much to
        fault in as the outputs cost to compute); ``Y`` is then a view of it.
        """
        co, rows = self._output_pair(outputs)
        m = Z.shape[0]
        keep = np.arange(len(co.names)) if keep is None else keep
        keep = np.ascontiguousarray(keep, dtype=np.int64)
        shape = (m, keep.size, n_steps + 1 - keep_from)
        Y = np.empty(shape) if out is None else out[:m]
        if Y.shape != shape or not Y.flags.c_contiguous:
            raise ValueError(f"Kernel.ensemble: out holds {out.shape}, expected {shape}")
        stats = np.empty((m, len(co.names), 3))
        status = np.zeros(m, dtype=np.int64)
        failed = np.zeros(m, dtype=np.int64)
        sos = np.zeros((0, 6)) if weighting is None else np.ascontiguousarray(weighting, float)
        ens = EnsembleOut(keep, np.asarray(weighted, dtype=np.int64), sos, Y, stats, status,
                          failed)  # fmt: skip
        self._primitive("ensemble")(
            np.ascontiguousarray(x0, dtype=float), float(dt), int(n_steps), int(keep_from),
            np.ascontiguousarray(Z, float), self._grid(road), self.pv, self.no_load,
            self.limits(limit), rows, ens,
        )  # fmt: skip
        return status, failed, Y, stats

    def signals(self, X, R, RD, node_step, *, outputs=None):
        """Outputs (shape (n_out, n)) and element forces (shape (n, n_el)) of stored states
        ``X`` (row i at road node ``i·node_step``): ``(Y, F)``."""
        rows = self.output_rows(outputs)
        Y = np.empty((rows.y0.size, X.shape[0]))
        F = np.empty((X.shape[0], self.system.n_elements))
        self._primitive("signals")(
            np.ascontiguousarray(X), R, RD, int(node_step), self.pv, self.no_load, rows, Y, F
        )
        return Y, F

    def dopri5(self, x0, h_node, n_nodes, out_every, R, RD, *, rtol, atol, max_steps, limit):
        """Adaptive Dormand–Prince 5(4) ending a step on every road node; returns
        ``(status, failed_node, X, stats)`` with ``stats = [accepted, rejected, rhs calls]``."""
        X = np.empty(((n_nodes - 1) // out_every + 1, self.system.n_x))
        stats = np.zeros(3, dtype=np.int64)
        status, i = self._primitive("dopri5")(
            np.ascontiguousarray(x0, dtype=float),
            float(h_node),
            int(n_nodes),
            int(out_every),
            R,
            RD,
            self.pv,
            self.no_load,
            self.limits(limit),
            float(rtol),
            float(atol),
            int(max_steps),
            X,
            stats,
        )
        return int(status), int(i), X, stats

    def newmark(self, x0, dt, n_steps, R, RD, *, save_every=1, tol, max_iter=50, limit):
        """Newmark average acceleration with Newton iterations; ``(status, failed_step, X)``."""
        X = np.empty((n_steps // save_every + 1, self.system.n_x))
        status, k = self._primitive("newmark")(
            np.ascontiguousarray(x0, dtype=float),
            float(dt),
            int(n_steps),
            int(save_every),
            R,
            RD,
            self.pv,
            self.no_load,
            self.limits(limit),
            float(tol),
            int(max_iter),
            X,
        )
        return int(status), int(k), X

    # --- periodic forcing -------------------------------------------------------------------
    def periodic(
        self, x0, n_periods, steps, period, R, RD, LOAD, *, record_from, out_every=1,
        outputs=None, lyapunov=False, eps=1e-8, limit=1e3,
    ):  # fmt: skip
        """RK4 over ``n_periods`` periods of a periodic forcing sampled at the RK4 nodes of one
        period (``R``, ``RD``, ``LOAD`` of ``2·steps + 1`` rows).

        Returns
        -------
        status, failed_period : int
        sections : ndarray, shape (n_rec, n_x)
            States at ``t = kT`` of the recorded periods ``k = record_from …``.
        X : ndarray, shape (n_row, n_x)
            States every ``out_every`` steps of the recorded periods.
        Y : ndarray, shape (n_out, n_row)
            Outputs at the same instants.
        growth : ndarray, shape (n_rec,)
            Log growth of a tangent vector over each recorded period (``lyapunov``), -.
        x_last : ndarray, shape (n_x,)
            The final (or failing) state.
        """
        rows = self.output_rows(outputs)
        n_rec = n_periods - record_from
        n_row = n_rec * ((steps + out_every - 1) // out_every)
        nx = self.system.n_x
        rec = PeriodicOut(
            np.empty((n_rec, nx)),
            np.empty((n_row, nx)),
            np.empty((rows.y0.size, n_row)),
            np.zeros(n_rec),
            np.empty(nx),
        )
        args = (np.ascontiguousarray(x0, dtype=float), int(n_periods), int(steps),
                float(period) / steps, Forcing(R, RD, LOAD), self.pv, self.limits(limit), rows,
                int(record_from), int(out_every))  # fmt: skip
        if lyapunov:
            status, k = self._primitive("periodic_lyapunov")(*args, float(eps), rec)
        else:
            status, k = self._primitive("periodic")(*args, rec)
        return int(status), int(k), *rec

    def periodic_batch(self, X0, n_periods, steps, period, R, RD, LOAD, *, record_from,
                       limit=1e3):  # fmt: skip
        """:meth:`periodic` for many initial states in parallel, sections only:
        ``(status, sections)`` with ``sections`` of shape (m, n_rec, n_x)."""
        X0 = np.ascontiguousarray(X0, dtype=float)
        m = X0.shape[0]
        P = np.empty((m, n_periods - record_from, self.system.n_x))
        status = np.zeros(m, dtype=np.int64)
        self._primitive("periodic_batch")(
            X0, int(n_periods), int(steps), float(period) / steps, Forcing(R, RD, LOAD),
            self.pv, self.limits(limit), int(record_from), P, status,
        )  # fmt: skip
        return status, P

    def monodromy(self, x0, steps, period, R, RD, LOAD, *, eps=1e-6, limit=1e3):
        """One period from ``x0`` with its monodromy matrix: ``(status, x_T, Φ)``."""
        nx = self.system.n_x
        xT = np.empty(nx)
        PHI = np.full((nx, nx), np.nan)
        status = self._primitive("monodromy")(
            np.ascontiguousarray(x0, dtype=float), int(steps), float(period) / steps,
            Forcing(R, RD, LOAD), self.pv, self.limits(limit), float(eps), xT, PHI,
        )  # fmt: skip
        return int(status), xT, PHI

    def evaluate(self, X, R, RD, LOAD=None):
        """The right-hand side at many states (rows): ``(ok, Ẋ, F)``."""
        X = np.ascontiguousarray(X, dtype=float)
        m = X.shape[0]
        if LOAD is None:
            LOAD = np.zeros((m, self.system.n_dof))
        XD = np.empty_like(X)
        F = np.empty((m, self.system.n_elements))
        ok = self._primitive("evaluate")(
            X, np.ascontiguousarray(R, float), np.ascontiguousarray(RD, float),
            np.ascontiguousarray(LOAD, float), self.pv, XD, F,
        )  # fmt: skip
        return bool(ok), XD, F

    def jacobian(self, X, R, RD, LOAD=None, *, eps=1e-7):
        """``∂ẋ/∂x`` at many states by central differences: shape (m, n_x, n_x)."""
        X = np.ascontiguousarray(X, dtype=float)
        m, nx = X.shape
        if LOAD is None:
            LOAD = np.zeros((m, self.system.n_dof))
        J = np.empty((m, nx, nx))
        self._primitive("jacobian")(
            X, np.ascontiguousarray(R, float), np.ascontiguousarray(RD, float),
            np.ascontiguousarray(LOAD, float), self.pv, float(eps), J,
        )  # fmt: skip
        return J
