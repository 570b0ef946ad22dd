"""Road profiles from files: OpenCRG (``.crg``, optional ``crg`` extra) and CSV.

OpenCRG is the road surface format that Adams Car Ride, CarSim and Chrono::Vehicle read: an
elevation grid over a reference line, ``z(u, v)`` with ``u`` along the line and ``v`` across it
(positive to the left). A vehicle's wheel tracks are long sections of that grid at fixed
lateral offsets; :func:`read_crg` samples them through the OpenCRG C library (``pycrg``), so
the interpolation, the border modes and the modifiers in the file are the ones those tools
apply.

:func:`read_profile` is the one entry point the command line and scenario files use: it reads
a ``.crg`` file, a two-column CSV (distance, elevation: one track) or a three-column CSV
(distance, left, right: two tracks, the form ``ridelab road generate --tracks 2`` writes).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ridelab.errors import RoadError
from ridelab.road._validate import road_error
from ridelab.road.profile import Profile, TrackPair, read_profile_csv

__all__ = ["read_crg", "write_crg", "read_profile"]

_EXTRA = "OpenCRG files need the optional 'crg' extra: pip install 'ridelab[crg]' (pycrg)"


def _pycrg():
    try:
        import pycrg
    except ImportError:  # pragma: no cover - exercised only without the extra
        raise RoadError(_EXTRA) from None
    return pycrg


def _lanes(lanes) -> tuple[float, ...]:
    values = (lanes,) if np.isscalar(lanes) else tuple(lanes)
    if not 1 <= len(values) <= 2:
        raise road_error("lanes", lanes, "must be one lateral offset or a (left, right) pair, m")
    out = []
    for v in values:
        if isinstance(v, bool) or not isinstance(v, int | float | np.number) or not np.isfinite(v):
            raise road_error("lanes", lanes, "lateral offsets must be finite numbers, m")
        out.append(float(v))
    if len(out) == 2 and not out[0] > out[1]:
        raise road_error("lanes", lanes, "the left track's offset must exceed the right's "
                         "(v is positive to the left)")
    return tuple(out)


def read_crg(path: str | Path, lanes: float | Sequence[float] = 0.0, *, du: float | None = None,
             outside: str = "raise") -> Profile | TrackPair:
    """Wheel-track profiles from an OpenCRG file.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.crg`` file (any of the four OpenCRG data formats).
    lanes : float or (float, float)
        Lateral offset of each wheel track from the reference line, m, positive to the left:
        one value gives one track (a :class:`Profile`), a ``(left, right)`` pair two tracks
        (a :class:`TrackPair`, e.g. ``(+0.75, -0.75)`` for a 1.5 m track width).
    du : float, optional
        Sample spacing along the reference line, m (default: the file's own increment).
    outside : {"raise", "hold", "zero"}
        Extrapolation policy of the returned profiles beyond the file's length.

    Returns
    -------
    Profile or TrackPair
        Elevation (m, the file's ``z`` including its reference line slope and banking, after
        the file's modifiers — OpenCRG's default reference point, which shifts ``z`` to 0 at
        the start of the reference line, applies to a file without a modifier section)
        against distance along the reference line (m, from 0 at the first cross section).

    Raises
    ------
    ridelab.errors.RoadError
        Missing extra, missing or unreadable file, a lane outside the road's width, or a
        non-finite elevation on a track (the message names the file and the lane).
    """
    pycrg = _pycrg()
    path = Path(path)
    if not path.is_file():
        raise road_error("path", str(path), "no such OpenCRG file")
    offsets = _lanes(lanes)
    try:
        surface = pycrg.RoadSurface.open(str(path))
    except pycrg.OpenCRGError as exc:
        raise road_error("path", str(path), f"is not a readable OpenCRG file ({exc})") from None
    try:
        u0, u1 = (float(x) for x in surface.u_range())
        v0, v1 = (float(x) for x in surface.v_range())
        step = float(surface.increments()[0]) if du is None else float(du)
        if not (np.isfinite(step) and step > 0):
            raise road_error("du", du, "must be a positive finite spacing, m")
        n = int(np.floor((u1 - u0) / step + 1e-9)) + 1
        if n < 2:
            raise road_error("du", step, f"leaves fewer than two samples on {u1 - u0:g} m")
        u = u0 + step * np.arange(n)
        profiles = []
        for v in offsets:
            if not v0 - 1e-9 <= v <= v1 + 1e-9:
                raise road_error("lanes", v, f"lies outside the road of {path.name} "
                                 f"(v from {v0:g} to {v1:g} m)")
            z = np.asarray(surface.uv_to_z_many(u, np.full(n, v)), dtype=float)
            if not np.all(np.isfinite(z)):
                i = int(np.flatnonzero(~np.isfinite(z))[0])
                raise road_error(f"{path.name}: elevation at u = {u[i]:g} m, v = {v:g} m",
                                 float(z[i]), "must be finite (a hole in the grid)")
            profiles.append(Profile(u - u0, z, outside=outside,
                                    source=f"{path.name} v={v:g} m"))
    finally:
        surface.close()
    if len(profiles) == 1:
        return profiles[0]
    return TrackPair(profiles[0], profiles[1], coherence=f"measured ({path.name})")


def write_crg(path: str | Path, tracks: Profile | TrackPair, *,
              lanes: float | Sequence[float] = 0.0, width: float = 0.5,
              fmt: str = "KDBI") -> Path:
    """Write wheel-track profiles as a straight-road OpenCRG file.

    Each track becomes a band of constant elevation across ``width`` around its lateral
    offset, so that :func:`read_crg` with the same ``lanes`` returns it (to the file's
    precision). Meant for exchanging ridelab's profiles with the tools that read OpenCRG.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.crg`` file to write (overwritten).
    tracks : Profile or TrackPair
        Uniformly spaced profiles (a :class:`TrackPair` needs two ``lanes``).
    lanes : float or (float, float)
        Lateral offsets of the tracks, m (positive to the left).
    width : float
        Width of each track's band, m (> 0; two bands must not overlap).
    fmt : {"KDBI", "KRBI", "LDFI", "LRFI"}
        OpenCRG data format (default double precision binary).

    Returns
    -------
    pathlib.Path
    """
    pycrg = _pycrg()
    pair = isinstance(tracks, TrackPair)
    profiles: list[Profile] = (
        [tracks.left, tracks.right] if isinstance(tracks, TrackPair) else [tracks]
    )
    if not all(isinstance(p, Profile) for p in profiles):
        raise road_error("tracks", type(tracks).__name__, "must be a Profile or a TrackPair")
    offsets = _lanes(lanes)
    if len(offsets) != len(profiles):
        raise road_error("lanes", lanes, f"must give {len(profiles)} offset(s), one per track")
    if not (np.isfinite(width) and width > 0):
        raise road_error("width", width, "must be positive, m")
    if pair and offsets[0] - offsets[1] <= width:
        raise road_error("width", width, "must be less than the distance between the lanes")
    du = profiles[0].dx
    if not np.isfinite(du):
        raise road_error("tracks", "<profile>", "must be uniformly spaced to be written as CRG")
    # a band per track, [v - w/2, v + w/2], sorted from right (low v) to left
    order = sorted(range(len(profiles)), key=lambda k: offsets[k])
    v, cols = [], []
    for k in order:
        for dv in (-width / 2, width / 2):
            v.append(offsets[k] + dv)
            cols.append(profiles[k].z)
    z = np.column_stack(cols)
    path = Path(path)
    # an explicit, empty modifier section: without one, OpenCRG applies its default reference
    # point and shifts every elevation so that z = 0 at the start of the reference line
    pycrg.write(str(path), z, du, np.asarray(v), fmt=fmt, mods={},
                comment=f"written by ridelab: {len(profiles)} wheel track(s)")
    return path


def _read_csv_tracks(path: Path, outside: str) -> Profile | TrackPair:
    with path.open() as fh:
        first = fh.readline()
        second = fh.readline()
    sample = second if second.strip() else first
    n_cols = len([c for c in sample.strip().split(",") if c.strip()])
    if n_cols < 3:
        return read_profile_csv(path, outside=outside)
    try:
        [float(c) for c in first.strip().split(",")[:3]]
        skip = 0
    except ValueError:
        skip = 1
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=skip, ndmin=2, usecols=(0, 1, 2))
    except (ValueError, IndexError) as exc:
        raise road_error("path", str(path), "must hold numeric columns distance_m,left_m,"
                         f"right_m ({exc})") from None
    x = data[:, 0]
    d = np.diff(x)
    if np.any(~(d > 0)):
        i = int(np.flatnonzero(~(d > 0))[0]) + 1
        raise road_error(f"{path.name}: distance in data row {i + 1}", float(x[i]),
                         "must be strictly increasing")
    left = Profile(x, data[:, 1], outside=outside, source=f"{path.name} left")
    right = Profile(x, data[:, 2], outside=outside, source=f"{path.name} right")
    return TrackPair(left, right, coherence=f"measured ({path.name})")


def read_profile(path: str | Path, *, lanes: float | Sequence[float] | None = None,
                 outside: str = "raise") -> Profile | TrackPair:
    """A measured road from a file, by its suffix: ``.crg`` (OpenCRG) or ``.csv``.

    Parameters
    ----------
    path : str or pathlib.Path
        ``.crg``: read by :func:`read_crg` at ``lanes``; ``.csv``: two columns (distance m,
        elevation m) give one track, three columns (distance, left, right) two tracks.
    lanes : float or (float, float), optional
        Lateral offsets for a ``.crg`` file, m (default 0: the reference line); not allowed
        for CSV files.
    outside : {"raise", "hold", "zero"}
        Extrapolation policy of the returned profiles.

    Returns
    -------
    Profile or TrackPair
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".crg":
        return read_crg(path, 0.0 if lanes is None else lanes, outside=outside)
    if suffix != ".csv":
        raise road_error("path", str(path), "must end in .csv or .crg")
    if lanes is not None:
        raise road_error("lanes", lanes, "applies to .crg files only (a CSV holds its tracks)")
    if not path.is_file():
        raise road_error("path", str(path), "no such CSV file")
    return _read_csv_tracks(path, outside)
