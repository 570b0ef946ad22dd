"""Deterministic road inputs: (1−cos) bump, harmonic, step, pothole and sampled arrays.

Each input is a function of time (s) or of distance (m) — its ``domain`` — evaluated vectorized
by ``elevation(s)``; ``at_wheels(t, speed, wheel_offsets)`` reads it for every wheel at its delay
``τ_j = x_j / v`` (see :class:`ridelab.road.base.RoadInput`). All elevations are in m.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ridelab.road._validate import as_float_array, finite, positive, road_error
from ridelab.road.base import RoadInput
from ridelab.road.profile import Profile

__all__ = [
    "CosineBump",
    "Harmonic",
    "Step",
    "Pothole",
    "SampledInput",
    "bump",
    "harmonic",
    "step",
    "pothole",
    "from_arrays",
    "check_event_in_run",
]

_DOMAINS = ("time", "distance")


def _unit(domain: str) -> str:
    return "s" if domain == "time" else "m"


def _check_domain(domain: str) -> None:
    if domain not in _DOMAINS:
        raise road_error("domain", domain, "must be 'time' or 'distance'")


def _one_of(what: str, time_value, distance_value, time_name: str, distance_name: str):
    if (time_value is None) == (distance_value is None):
        raise road_error(
            what,
            (time_value, distance_value),
            f"give exactly one of {time_name} (s, time domain) and {distance_name} "
            "(m, distance domain)",
        )
    return ("time", time_value) if time_value is not None else ("distance", distance_value)


@dataclass(frozen=True)
class CosineBump(RoadInput):
    """One full (1−cos) period: ``z = amplitude·(1 − cos(2π(s − start)/width))/2`` on
    ``start ≤ s ≤ start + width``, 0 elsewhere (seed 003 eq 24).

    Parameters
    ----------
    amplitude : float
        Peak height, m (negative for a dip).
    start : float
        Start, s or m (by ``domain``).
    width : float
        Duration (s) or length (m), > 0.
    domain : {"time", "distance"}
    """

    amplitude: float
    start: float
    width: float
    domain: str = "time"

    def __post_init__(self) -> None:
        _check_domain(self.domain)
        u = _unit(self.domain)
        object.__setattr__(self, "amplitude", finite("amplitude", self.amplitude, "m"))
        object.__setattr__(self, "start", finite("start", self.start, u))
        object.__setattr__(self, "width", positive("width", self.width, u))

    def elevation(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        u = (s - self.start) / self.width
        inside = (u >= 0.0) & (u <= 1.0)
        return np.where(inside, 0.5 * self.amplitude * (1.0 - np.cos(2.0 * np.pi * u)), 0.0)


@dataclass(frozen=True)
class Harmonic(RoadInput):
    """``z = amplitude·sin(2π·frequency·s + phase)`` for all s (seed 002's excitation).

    Parameters
    ----------
    amplitude : float
        m.
    frequency : float
        Hz (time domain) or cycles/m (distance domain), ≥ 0.
    phase : float
        rad.
    domain : {"time", "distance"}
    """

    amplitude: float
    frequency: float
    phase: float = 0.0
    domain: str = "time"

    def __post_init__(self) -> None:
        _check_domain(self.domain)
        unit = "Hz" if self.domain == "time" else "cycles/m"
        object.__setattr__(self, "amplitude", finite("amplitude", self.amplitude, "m"))
        object.__setattr__(
            self, "frequency", positive("frequency", self.frequency, unit, allow_zero=True)
        )
        object.__setattr__(self, "phase", finite("phase", self.phase, "rad"))

    def elevation(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        return self.amplitude * np.sin(2.0 * np.pi * self.frequency * s + self.phase)


@dataclass(frozen=True)
class Step(RoadInput):
    """Step of ``height`` at ``at``, reached linearly over ``rise`` (0: a jump; z(at) = height).

    Parameters
    ----------
    height : float
        m (negative for a step down).
    at : float
        Start of the step, s or m.
    rise : float
        Ramp duration (s) or length (m), ≥ 0.
    domain : {"time", "distance"}
    """

    height: float
    at: float
    rise: float = 0.0
    domain: str = "time"

    def __post_init__(self) -> None:
        _check_domain(self.domain)
        u = _unit(self.domain)
        object.__setattr__(self, "height", finite("height", self.height, "m"))
        object.__setattr__(self, "at", finite("at", self.at, u))
        object.__setattr__(self, "rise", positive("rise", self.rise, u, allow_zero=True))

    def elevation(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        if self.rise == 0.0:
            return np.where(s >= self.at, self.height, 0.0)
        return self.height * np.clip((s - self.at) / self.rise, 0.0, 1.0)


@dataclass(frozen=True)
class Pothole(RoadInput):
    """Pothole of ``depth`` over ``[start, start + width]``: flat-bottomed (``"rectangular"``)
    or a (1−cos) dip (``"cosine"``); 0 elsewhere.

    Parameters
    ----------
    depth : float
        m, > 0 (the elevation inside is −depth).
    start : float
        s or m.
    width : float
        Duration (s) or length (m), > 0.
    shape : {"rectangular", "cosine"}
    domain : {"time", "distance"}
    """

    depth: float
    start: float
    width: float
    shape: str = "rectangular"
    domain: str = "distance"

    def __post_init__(self) -> None:
        _check_domain(self.domain)
        u = _unit(self.domain)
        object.__setattr__(self, "depth", positive("depth", self.depth, "m"))
        object.__setattr__(self, "start", finite("start", self.start, u))
        object.__setattr__(self, "width", positive("width", self.width, u))
        if self.shape not in ("rectangular", "cosine"):
            raise road_error("shape", self.shape, "must be 'rectangular' or 'cosine'")

    def elevation(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        u = (s - self.start) / self.width
        inside = (u >= 0.0) & (u <= 1.0)
        if self.shape == "rectangular":
            return np.where(inside, -self.depth, 0.0)
        return np.where(inside, -0.5 * self.depth * (1.0 - np.cos(2.0 * np.pi * u)), 0.0)


@dataclass(frozen=True, eq=False)
class SampledInput(RoadInput):
    """Time-domain elevation given as samples, linearly interpolated, 0 outside the samples.

    Parameters
    ----------
    t : numpy.ndarray
        Times, s, strictly increasing.
    z : numpy.ndarray
        Elevation, m.
    domain : {"time"}
        Always ``"time"`` (distance-domain arrays are :class:`~ridelab.road.Profile`).
    """

    t: np.ndarray
    z: np.ndarray
    domain: str = "time"

    def __post_init__(self) -> None:
        t = as_float_array("t", self.t)
        z = as_float_array("z", self.z)
        if t.shape != z.shape or t.size < 2:
            raise road_error("z", f"<shape {z.shape}>", f"must match t's shape {t.shape}, >= 2")
        if np.any(np.diff(t) <= 0):
            i = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
            raise road_error(f"t[{i}]", float(t[i]), "times must be strictly increasing")
        if self.domain != "time":
            raise road_error("domain", self.domain, "must be 'time' (use Profile for distance)")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "z", z)

    def elevation(self, s) -> np.ndarray:
        return np.interp(np.asarray(s, dtype=float), self.t, self.z, left=0.0, right=0.0)


def bump(
    amplitude: float,
    *,
    start: float,
    duration: float | None = None,
    length: float | None = None,
) -> CosineBump:
    """(1−cos) bump of seed 003 eq 24, in time (give ``duration``) or distance (``length``).

    Parameters
    ----------
    amplitude : float
        Peak height, m.
    start : float
        Start time (s) or distance (m).
    duration : float, optional
        Bump duration, s.
    length : float, optional
        Bump length, m.

    Examples
    --------
    Seed 003: ``q(t) = 0.11 (1 − cos 8πt)/2`` on 0.5 ≤ t ≤ 0.75 s.

    >>> b = bump(0.11, start=0.5, duration=0.25)
    >>> float(b.elevation(0.625))
    0.11
    """
    domain, width = _one_of("duration, length", duration, length, "duration", "length")
    return CosineBump(amplitude, start, width, domain)


def harmonic(
    amplitude: float,
    *,
    frequency: float | None = None,
    wavenumber: float | None = None,
    phase: float = 0.0,
) -> Harmonic:
    """Harmonic ``A·sin(2πft + phase)`` in time (give ``frequency``) or ``A·sin(2πnx + phase)``
    in distance (give ``wavenumber``).

    Parameters
    ----------
    amplitude : float
        Amplitude ``A``, m.
    frequency : float, optional
        Temporal frequency ``f``, Hz (≥ 0; time domain).
    wavenumber : float, optional
        Spatial frequency ``n``, cycles/m (≥ 0; distance domain).
    phase : float
        Phase, rad.

    Returns
    -------
    Harmonic
    """
    domain, f = _one_of("frequency, wavenumber", frequency, wavenumber, "frequency", "wavenumber")
    return Harmonic(amplitude, f, phase, domain)


def step(
    height: float,
    *,
    time: float | None = None,
    distance: float | None = None,
    rise: float = 0.0,
) -> Step:
    """Step of ``height`` at ``time`` or ``distance``, reached linearly over ``rise``.

    Parameters
    ----------
    height : float
        Step height, m (negative for a step down).
    time : float, optional
        Start of the step, s (time domain).
    distance : float, optional
        Start of the step, m (distance domain).
    rise : float
        Ramp duration (s) or length (m), ≥ 0 (0: a jump).

    Returns
    -------
    Step
    """
    domain, at = _one_of("time, distance", time, distance, "time", "distance")
    return Step(height, at, rise, domain)


def pothole(
    depth: float,
    *,
    start: float,
    length: float | None = None,
    duration: float | None = None,
    shape: str = "rectangular",
) -> Pothole:
    """Pothole of ``depth`` from ``start`` over ``length`` (distance) or ``duration`` (time).

    Parameters
    ----------
    depth : float
        Depth, m, > 0 (the elevation inside is −depth).
    start : float
        Start, m (with ``length``) or s (with ``duration``).
    length : float, optional
        Pothole length, m, > 0 (distance domain).
    duration : float, optional
        Pothole duration, s, > 0 (time domain).
    shape : {"rectangular", "cosine"}
        Flat-bottomed or a (1−cos) dip.

    Returns
    -------
    Pothole
    """
    domain, width = _one_of("duration, length", duration, length, "duration", "length")
    return Pothole(depth, start, width, shape, domain)


def from_arrays(s, z, *, domain: str = "distance", outside: str = "raise") -> RoadInput:
    """Any profile given as arrays.

    Parameters
    ----------
    s : array_like
        Distance (m, ``domain="distance"``) or time (s, ``domain="time"``), increasing.
    z : array_like
        Elevation, m.
    domain : {"distance", "time"}
    outside : {"raise", "hold", "zero"}
        Distance domain only: extrapolation policy of the :class:`Profile`.

    Returns
    -------
    Profile or SampledInput
    """
    _check_domain(domain)
    if domain == "distance":
        return Profile(s, z, outside=outside, source="arrays")
    return SampledInput(s, z)


def _event_window(excitation) -> tuple[str, float, float] | None:
    """``(what, start, end)`` of a localized input (bump, pothole, step) in its own domain's
    coordinate (s or m), or None for an input that is not localized."""
    if isinstance(excitation, CosineBump):
        return "bump", excitation.start, excitation.start + excitation.width
    if isinstance(excitation, Pothole):
        return "pothole", excitation.start, excitation.start + excitation.width
    if isinstance(excitation, Step):
        return "step", excitation.at, np.inf
    return None


def check_event_in_run(excitation, *, duration: float, speed: float = 0.0,
                       wheel_offsets=(0.0,)) -> None:  # fmt: skip
    """Refuse a localized input (bump, pothole, step) that no wheel meets during the run, and
    warn when some wheels do not reach it: a simulation of it would return the static response
    (all zeros) without a word.

    The first wheel meets a time-domain event at ``t = start``, a distance-domain one at
    ``t = start/v``; wheel ``j`` a delay ``x_j/v`` later (:func:`ridelab.road.wheel_delays`).

    Parameters
    ----------
    excitation : RoadInput
        The input (other inputs than bumps, potholes and steps pass unchecked).
    duration : float
        Simulated time, s.
    speed : float
        Vehicle speed, m/s (>= 0).
    wheel_offsets : array_like
        Distance of each wheel behind the first, m.

    Raises
    ------
    RoadError
        No wheel meets the event within ``[0, duration]`` s (it starts after the run ends or
        is over before it starts).
    """
    window = _event_window(excitation)
    if window is None:
        return
    what, start, end = window
    name = "at" if what == "step" else "start"
    offsets = np.asarray(wheel_offsets, dtype=float).ravel()
    if excitation.domain == "distance":
        if speed <= 0:
            raise road_error(name, start, f"the {what} lies on the road at {start:g} m but the "
                             "speed is 0: no wheel ever reaches it; give a speed > 0 or a "
                             "time-domain input")  # fmt: skip
        t0, t1 = start / speed, end / speed
    else:
        t0, t1 = start, end
    delays = offsets / speed if speed > 0 else np.zeros_like(offsets)
    first, last = t0 + float(delays.min(initial=0.0)), t0 + float(delays.max(initial=0.0))
    unit = _unit(excitation.domain)
    if first >= duration:
        raise road_error(
            name, start,
            f"the {what} ({start:g} {unit}) reaches the first wheel at t = {first:.4g} s, after "
            f"the run ends (duration = {duration:g} s): every output would be its static value; "
            f"start it earlier or simulate longer than {first:.4g} s",
        )  # fmt: skip
    if t1 + float(delays.max(initial=0.0)) < 0:
        raise road_error(
            name, start,
            f"the {what} ({start:g}–{end:g} {unit}) is over before the run starts (t = 0): "
            "every output would be its static value; start it at or after 0",
        )  # fmt: skip
    if last >= duration:
        warnings.warn(
            f"the {what} at {start:g} {unit} reaches the last wheel at t = {last:.4g} s, after "
            f"the run ends (duration = {duration:g} s): only the wheels ahead see it",
            RuntimeWarning,
            stacklevel=2,
        )
