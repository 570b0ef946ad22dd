"""From a model and an excitation to the plain arrays the compiled kernels read.

The first-order state is ``x = [q, q̇, z]``: DOF values ``q`` measured from the zero-deflection
reference (m, rad; the run starts at the static equilibrium ``q_s``), their rates, and the
element internal states in element-table order. Road inputs are sampled on the *road grid*
``t_k = k·dt/2`` (the RK4 step and half-step nodes) at each wheel's delay; between nodes the
adaptive integrators read the cubic Hermite interpolant of the node values and rates, so every
method integrates the same input function.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ridelab.errors import ModelError, ParameterError, ParameterTypeError, parameter_error
from ridelab.model.assembly import ElementTable, element_table, resolve_port, wheel_offsets
from ridelab.model.vehicle import VehicleModel

__all__ = ["SimArrays", "build_arrays", "sample_road", "output_map", "check_time_grid"]


@dataclass(frozen=True)
class SimArrays:
    """The flat model for the kernels (all float64 / int64 arrays)."""

    table: ElementTable
    code: np.ndarray
    P: np.ndarray
    G: np.ndarray
    H: np.ndarray
    gp: np.ndarray
    gi: np.ndarray
    gv: np.ndarray
    hp: np.ndarray
    hi: np.ndarray
    hv: np.ndarray
    ctl: np.ndarray
    GS: np.ndarray
    HS: np.ndarray
    ys0: np.ndarray
    soff: np.ndarray
    mass: np.ndarray
    varm: np.ndarray
    mpoly: np.ndarray
    W: np.ndarray
    qs: np.ndarray
    fs: np.ndarray
    x0: np.ndarray
    state_names: tuple[str, ...]
    dof_names: tuple[str, ...]
    road_names: tuple[str, ...]
    offsets: np.ndarray
    tracks: np.ndarray

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]

    def kernel_args(self) -> tuple:
        """``(code, P, gp, gi, gv, hp, hi, hv, ctl, GS, HS, ys0, soff, mass, varm, mpoly, W, qs)``
        for the kernels (G and H as compressed rows: pointers, column indices, values; ``ctl``
        the control elements, ``varm`` the DOFs with a polynomial mass)."""
        return (
            self.code,
            self.P,
            self.gp,
            self.gi,
            self.gv,
            self.hp,
            self.hi,
            self.hv,
            self.ctl,
            self.GS,
            self.HS,
            self.ys0,
            self.soff,
            self.mass,
            self.varm,
            self.mpoly,
            self.W,
            self.qs,
        )


def build_arrays(model: VehicleModel, *, speed: float, equilibrium=None) -> SimArrays:
    """Settle the model (static equilibrium at ``speed``) and flatten it for the kernels."""
    if not isinstance(model, VehicleModel):
        raise ParameterTypeError(
            f"model = {model!r} ({type(model).__name__}): expected a ridelab VehicleModel "
            "(e.g. rl.preset('seed000-calibrated-half-car'))"
        )
    tab = element_table(model, speed=speed, equilibrium=equilibrium)
    n_el, n_dof = tab.G.shape
    n_road = tab.H.shape[1]
    GS = np.zeros((n_el, n_dof))
    HS = np.zeros((n_el, n_road))
    for i, e in enumerate(model.elements):
        port = getattr(e, "sensor_port", None)
        if port is not None and e.type_code >= 8:
            GS[i], HS[i] = resolve_port(model, port)
    code = np.ascontiguousarray(tab.type_code, dtype=np.int64)
    unknown = sorted(set(code.tolist()) - set(range(1, 11)))
    if unknown:
        raise ModelError(
            f"model {model.name!r}: element type codes {unknown} have no compiled kernel "
            "(known codes 1-10)"
        )
    ns = np.asarray(tab.n_states, dtype=np.int64)
    nz = int(ns.sum())
    x0 = np.zeros(2 * n_dof + nz)
    x0[:n_dof] = tab.q_static
    names = [f"{d} [{'rad' if d.endswith('theta') else 'm'}]" for d in model.dof_names]
    names += [f"{d}_dot [{'rad/s' if d.endswith('theta') else 'm/s'}]" for d in model.dof_names]
    eq_d = tab.G @ tab.q_static
    for i, e in enumerate(model.elements):
        if ns[i]:
            x0[2 * n_dof + tab.state_offset[i] : 2 * n_dof + tab.state_offset[i] + ns[i]] = (
                e.rest_states(float(eq_d[i]))
            )
            labels = e.state_names or tuple(f"z{j}" for j in range(ns[i]))
            names += [f"{e.name}.{lab}" for lab in labels]
    from ridelab.simulate._kernels import N_PAR

    if tab.params.shape[1] > N_PAR:
        raise ModelError(
            f"model {model.name!r}: parameter rows of {tab.params.shape[1]} values exceed the "
            f"kernels' {N_PAR}"
        )
    P = np.zeros((n_el, N_PAR))
    P[:, : tab.params.shape[1]] = tab.params
    gp, gi, gv = _csr(tab.G)
    hp, hi, hv = _csr(tab.H)
    return SimArrays(
        table=tab,
        code=code,
        P=np.ascontiguousarray(P, dtype=float),
        G=np.ascontiguousarray(tab.G, dtype=float),
        H=np.ascontiguousarray(tab.H, dtype=float),
        gp=gp,
        gi=gi,
        gv=gv,
        hp=hp,
        hi=hi,
        hv=hv,
        ctl=np.flatnonzero(code >= 8).astype(np.int64),
        GS=GS,
        HS=HS,
        ys0=GS @ tab.q_static,
        soff=np.asarray(tab.state_offset, dtype=np.int64),
        mass=np.asarray(tab.mass, dtype=float),
        varm=np.flatnonzero(np.any(np.asarray(tab.mass_poly) != 0, axis=1)).astype(np.int64),
        mpoly=np.ascontiguousarray(tab.mass_poly, dtype=float),
        W=np.asarray(tab.gravity_force, dtype=float),
        qs=np.asarray(tab.q_static, dtype=float),
        fs=np.asarray(tab.static_force, dtype=float),
        x0=x0,
        state_names=tuple(names),
        dof_names=tuple(model.dof_names),
        road_names=tuple(r.name for r in model.road_inputs),
        offsets=wheel_offsets(model),
        tracks=np.array([r.track for r in model.road_inputs], dtype=np.int64),
    )


def _csr(M: np.ndarray):
    """Compressed rows of a coefficient matrix: (pointers, column indices, values)."""
    M = np.asarray(M, dtype=float).reshape(M.shape[0], -1)
    ptr = [0]
    idx, val = [], []
    for row in M:
        nz = np.flatnonzero(row)
        idx.extend(nz.tolist())
        val.extend(row[nz].tolist())
        ptr.append(len(idx))
    return (
        np.array(ptr, dtype=np.int64),
        np.array(idx, dtype=np.int64),
        np.array(val, dtype=float),
    )


# ------------------------------------------------------------------------------------ time grid
def _positive(name: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ParameterTypeError(
            f"{name} = {value!r} ({type(value).__name__}): expected a real number in {unit}"
        )
    v = float(value)
    if not np.isfinite(v) or v <= 0:
        raise parameter_error(name, value, f"must be finite and > 0 ({unit})")
    return v


def check_time_grid(duration, dt) -> tuple[float, float, int]:
    """Validate ``duration`` and ``dt`` (s); the number of steps ``round(duration/dt)``."""
    duration = _positive("duration", duration, "s")
    dt = _positive("dt", dt, "s")
    n = int(round(duration / dt))
    if n < 1:
        raise parameter_error("dt", dt, f"must be <= duration = {duration!r} s")
    if abs(n * dt - duration) > 1e-9 * duration:
        raise parameter_error(
            "duration",
            duration,
            f"must be a whole number of steps dt = {dt!r} s (nearest: {n * dt!r} s)",
        )
    return duration, dt, n


def highest_rate(model: VehicleModel, speed: float, equilibrium=None) -> float:
    """Largest ``|λ|`` (1/s) of the model linearized about its static equilibrium
    (memoized per model and speed: models are immutable values)."""
    try:
        return _highest_rate(model, float(speed))
    except TypeError:  # unhashable hand-built model
        return _highest_rate.__wrapped__(model, float(speed), equilibrium)


@functools.lru_cache(maxsize=32)
def _highest_rate(model: VehicleModel, speed: float, equilibrium=None) -> float:
    from ridelab.model.assembly import linearize

    A, _ = linearize(model, speed=speed, equilibrium=equilibrium).state_space()
    if A.size == 0:
        return 0.0
    return float(np.max(np.abs(np.linalg.eigvals(A))))


# ---------------------------------------------------------------------------------- road sampling
def _tracks_of(excitation, arrays: SimArrays):
    """One RoadInput per wheel (a TrackPair feeds wheels by their ``track``)."""
    from ridelab.road import RoadInput, TrackPair

    n_road = len(arrays.road_names)
    if isinstance(excitation, TrackPair):
        return [excitation.left if t == 0 else excitation.right for t in arrays.tracks]
    if isinstance(excitation, RoadInput):
        return [excitation] * n_road
    raise ParameterTypeError(
        f"excitation = {excitation!r} ({type(excitation).__name__}): expected a road input "
        "(rl.road.synthesize(...) profile, rl.road.bump/harmonic/step/pothole, "
        "rl.road.from_arrays) or a TrackPair; for a spectral road use rl.monte_carlo or "
        "synthesize a profile first"
    )


def default_start(excitation, arrays: SimArrays) -> float:
    """Distance of the first wheel at t = 0 (m): for a profile, far enough that the last
    wheel starts on its first sample; 0 for analytic distance-domain inputs."""
    from ridelab.road import Profile, TrackPair

    prof = excitation.left if isinstance(excitation, TrackPair) else excitation
    if isinstance(prof, Profile):
        return float(prof.x[0] + np.max(arrays.offsets, initial=0.0))
    return 0.0


def sample_road(excitation, arrays: SimArrays, t_nodes: np.ndarray, *, speed: float, start: float):
    """Road elevation ``R`` (m) and rate ``RD`` (m/s) under each wheel at ``t_nodes`` (s).

    Wheel ``j`` reads a time-domain input at ``t − x_j/v`` and a distance-domain input at
    ``start + v·t − x_j``. Rates are central differences of the input over 1e-6 s (one-sided
    at the ends of a profile); where that exceeds ten times the rate over the node spacing
    (a jump of the input on a node), the node-spacing rate is used, which keeps the impulse
    ``∫ṙ dt`` of the jump. Raises when a profile is shorter than the run needs.
    """
    from ridelab.road import Profile, SampledInput

    tracks = _tracks_of(excitation, arrays)
    n_road = len(tracks)
    R = np.empty((t_nodes.size, n_road))
    RD = np.empty((t_nodes.size, n_road))
    h = t_nodes[1] - t_nodes[0] if t_nodes.size > 1 else 1.0
    eps = min(1e-6, 1e-3 * h)
    for j, road in enumerate(tracks):
        off = arrays.offsets[j]
        if road.domain == "time":
            if off > 0 and speed <= 0:
                raise parameter_error(
                    "speed", speed, "must be > 0 (m/s): the wheels' delays are offset/speed"
                )
            s = t_nodes - (off / speed if off > 0 else 0.0)
            ds = eps
            scale = 1.0
            if isinstance(road, SampledInput) and road.t[-1] < s.max() - 1e-9:
                raise ParameterError(
                    f"excitation: the time history ends at t = {road.t[-1]:g} s but wheel "
                    f"{arrays.road_names[j]!r} reads it until {s.max():g} s; give a longer "
                    "record or a shorter duration"
                )
        else:
            if speed <= 0:
                raise parameter_error(
                    "speed", speed, "must be > 0 (m/s) for a distance-domain excitation"
                )
            s = start + speed * t_nodes - off
            ds = speed * eps
            scale = speed
        if isinstance(road, Profile):
            lo, hi = float(road.x[0]), float(road.x[-1])
            if road.outside == "raise" and (s.min() < lo - 1e-9 or s.max() > hi + 1e-9):
                need = float(s.max() - s.min())
                raise ParameterError(
                    f"excitation: the profile covers {lo:g}–{hi:g} m ({hi - lo:g} m) but the "
                    f"run reads wheel {arrays.road_names[j]!r} over {s.min():g}–{s.max():g} m "
                    f"({need:g} m at {speed:g} m/s, start = {start:g} m); synthesize a longer "
                    "profile, shorten the duration or lower the speed"
                )
            s = np.clip(s, lo, hi) if road.outside == "raise" else s
            sp = np.minimum(s + ds, hi) if road.outside == "raise" else s + ds
            sm = np.maximum(s - ds, lo) if road.outside == "raise" else s - ds
        else:
            sp, sm = s + ds, s - ds
        R[:, j] = road.elevation(s)
        width = np.where(sp > sm, sp - sm, 1.0)
        RD[:, j] = scale * (road.elevation(sp) - road.elevation(sm)) / width
        if t_nodes.size > 2 and not isinstance(road, Profile):  # profiles are continuous
            # a jump (step without rise, rectangular pothole) on a node would give a rate of
            # jump/(2 eps): there, use the rate over the node spacing (same impulse ∫ṙ dt)
            coarse = np.gradient(R[:, j], t_nodes)
            jump = np.abs(RD[:, j]) > 10.0 * np.abs(coarse) + 1e-9 / h
            RD[jump, j] = coarse[jump]
    if not (np.all(np.isfinite(R)) and np.all(np.isfinite(RD))):
        raise ParameterError("excitation: the road elevation is not finite at some sample")
    return R, RD


# ------------------------------------------------------------------------------------ outputs
def output_map(model: VehicleModel, arrays: SimArrays, outputs):
    """Linear map ``y = S·[q − q_s, q̇, q̈, f − f_s, r, ṙ] + y0`` of the named outputs."""
    n = arrays.n_dof
    names = [e.name for e in model.elements]
    n_el = len(names)
    nr = len(arrays.road_names)
    S = np.zeros((len(outputs), 3 * n + n_el + 2 * nr))
    y0 = np.zeros(len(outputs))
    units = {}
    for i, name in enumerate(outputs):
        o = model.output(name)  # raises UnknownOutputError listing the outputs
        units[name] = o.unit
        if o.kind in ("acceleration", "displacement", "velocity"):
            g, h = resolve_port(model, o.port)
            if o.kind == "displacement":
                S[i, :n] = g
                S[i, 3 * n + n_el : 3 * n + n_el + nr] = h
            elif o.kind == "velocity":
                S[i, n : 2 * n] = g
                S[i, 3 * n + n_el + nr :] = h
            else:
                if np.any(h):
                    raise ModelError(
                        f"output {name!r}: accelerations of road ports are not available"
                    )
                S[i, 2 * n : 3 * n] = g
        else:
            e = names.index(o.element)
            if o.kind == "element_force":
                S[i, 3 * n + e] = 1.0
            elif o.kind == "dynamic_tyre_load":
                S[i, 3 * n + e] = -1.0
            else:  # contact_force = -f (absolute)
                S[i, 3 * n + e] = -1.0
                y0[i] = -arrays.fs[e]
    return S, y0, units
