"""Road excitations on the time grid the integrators read.

Road inputs are sampled on a *road grid* of nodes ``t_k = k·h`` (``h`` half the RK4 step: its
step and half-step nodes) at each wheel's delay; between nodes the adaptive integrators read the
cubic Hermite interpolant of the node values and rates, so every method integrates the same
input function.
"""

from __future__ import annotations

import numpy as np

from ridelab.errors import ParameterError, ParameterTypeError, parameter_error

__all__ = ["sample_road", "profile_road", "default_start", "check_time_grid"]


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


# ---------------------------------------------------------------------------------- road sampling
def _tracks_of(excitation, system):
    """One RoadInput per wheel (a TrackPair feeds wheels by their ``track``)."""
    from ridelab.road import RoadInput, TrackPair

    n_road = len(system.road_names)
    if isinstance(excitation, TrackPair):
        return [excitation.left if t == 0 else excitation.right for t in system.tracks]
    if isinstance(excitation, RoadInput):
        return [excitation] * n_road
    raise ParameterTypeError(
        f"excitation = {excitation!r} ({type(excitation).__name__}): expected a road input "
        "(rl.road.synthesize(...) profile, rl.road.bump/harmonic/step/pothole, "
        "rl.road.from_arrays) or a TrackPair; for a spectral road use rl.monte_carlo or "
        "synthesize a profile first"
    )


def default_start(excitation, system) -> float:
    """Distance of the first wheel at t = 0 (m): for a profile, far enough that the last
    wheel starts on its first sample; 0 for analytic distance-domain inputs."""
    from ridelab.road import Profile, TrackPair

    prof = excitation.left if isinstance(excitation, TrackPair) else excitation
    if isinstance(prof, Profile):
        return float(prof.x[0] + np.max(system.offsets, initial=0.0))
    return 0.0


def sample_road(excitation, system, t_nodes: np.ndarray, *, speed: float, start: float):
    """Road elevation ``R`` (m) and rate ``RD`` (m/s) under each wheel at ``t_nodes`` (s).

    Wheel ``j`` reads a time-domain input at ``t − x_j/v`` and a distance-domain input at
    ``start + v·t − x_j``. A profile's rate is the speed times the slope of its interpolating
    segment (:meth:`ridelab.road.Profile.elevation_and_slope`); other inputs' rates are
    central differences over 1e-6 s; where that exceeds ten times the rate over the node
    spacing (a jump of the input on a node), the node-spacing rate is used, which keeps the
    impulse ``∫ṙ dt`` of the jump. Raises when a profile is shorter than the run needs.
    """
    from ridelab.road import Profile, SampledInput

    tracks = _tracks_of(excitation, system)
    n_road = len(tracks)
    R = np.empty((t_nodes.size, n_road))
    RD = np.empty((t_nodes.size, n_road))
    h = t_nodes[1] - t_nodes[0] if t_nodes.size > 1 else 1.0
    eps = _rate_step(h)
    for j, road in enumerate(tracks):
        off = system.offsets[j]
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
                    f"{system.road_names[j]!r} reads it until {s.max():g} s; give a longer "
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
            _check_profile_range(road, system.road_names[j], s.min(), s.max(), speed, start)
            s = np.clip(s, lo, hi) if road.outside == "raise" else s
            # the interpolant's value and segment slope, as the kernels read profiles
            R[:, j], slope = road.elevation_and_slope(s)
            RD[:, j] = scale * slope
            continue
        sp, sm = s + ds, s - ds
        R[:, j] = road.elevation(s)
        RD[:, j] = scale * (road.elevation(sp) - road.elevation(sm)) / (sp - sm)
        if t_nodes.size > 2:
            # a jump (step without rise, rectangular pothole) on a node would give a rate of
            # jump/(2 eps): there, use the rate over the node spacing (same impulse ∫ṙ dt)
            coarse = np.gradient(R[:, j], t_nodes)
            jump = np.abs(RD[:, j]) > 10.0 * np.abs(coarse) + 1e-9 / h
            RD[jump, j] = coarse[jump]
    if not (np.all(np.isfinite(R)) and np.all(np.isfinite(RD))):
        raise ParameterError("excitation: the road elevation is not finite at some sample")
    return R, RD




def _check_profile_range(profile, wheel: str, s_min, s_max, speed: float, start: float):
    """Raise when a profile that must not be left is read outside its range."""
    lo, hi = float(profile.x[0]), float(profile.x[-1])
    if profile.outside == "raise" and (s_min < lo - 1e-9 or s_max > hi + 1e-9):
        need = float(s_max - s_min)
        raise ParameterError(
            f"excitation: the profile covers {lo:g}–{hi:g} m ({hi - lo:g} m) but the "
            f"run reads wheel {wheel!r} over {s_min:g}–{s_max:g} m "
            f"({need:g} m at {speed:g} m/s, start = {start:g} m); synthesize a longer "
            "profile, shorten the duration or lower the speed"
        )


def _rate_step(h: float) -> float:
    """Time step of the road-rate central differences for node spacing h, s."""
    return min(1e-6, 1e-3 * h)


def profile_road(excitation, system, t_end: float, h: float, *, speed: float, start: float):
    """The excitation as profiles the kernel reads itself (:class:`ridelab.kernels.ProfileRoad`),
    or None when it is not a profile (or a track pair of profiles) on one uniform grid that
    holds its end values: then :func:`sample_road` samples it.

    Raises the same errors as :func:`sample_road` for a profile shorter than the run.
    """
    from ridelab.kernels import ProfileRoad
    from ridelab.road import Profile, TrackPair

    profs = [excitation.left, excitation.right] if isinstance(excitation, TrackPair) else [
        excitation
    ]
    if not all(isinstance(p, Profile) for p in profs) or speed <= 0:
        return None
    x0, dx, n = profs[0].x[0], profs[0].dx, profs[0].x.size
    if not np.isfinite(dx) or any(
        p.x.size != n or p.x[0] != x0 or p.dx != dx or p.outside == "zero" for p in profs
    ):
        return None
    if isinstance(excitation, TrackPair):
        tracks = np.asarray(system.tracks, dtype=np.int64)
    else:
        tracks = np.zeros(system.n_road, dtype=np.int64)
    for j, off in enumerate(system.offsets):  # the range each wheel reads
        _check_profile_range(profs[tracks[j]], system.road_names[j], start - off,
                             start + speed * t_end - off, speed, start)  # fmt: skip
    return ProfileRoad(
        Z=np.ascontiguousarray(np.stack([p.z for p in profs])),
        x0=float(x0),
        dx=float(dx),
        start=float(start),
        speed=float(speed),
        offsets=np.ascontiguousarray(system.offsets, dtype=float),
        tracks=tracks,
    )
