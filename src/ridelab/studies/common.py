"""Helpers shared by the seed studies."""

from __future__ import annotations

import numpy as np

from ridelab.timedomain.sources import fade_window, faded

__all__ = ["faded", "faded_under_wheels", "peak", "rms"]


def faded_under_wheels(profile, wheelbase: float, fade: float):
    """``profile`` set to zero over its first ``wheelbase`` metres and faded in (half-cosine
    from 0 to 1) over the next ``fade`` metres.

    :func:`ridelab.simulate` starts the first wheel ``wheelbase`` (the largest wheel offset, m)
    into the profile and the last wheel at its start, so a fade over ``fade`` m alone leaves
    the front wheel on a step when ``fade < wheelbase``. With this window every wheel starts
    on zero elevation and slope, at rest in the static equilibrium: the front wheel meets the
    fade-in at once, the rear wheel ``wheelbase / speed`` seconds later.

    Parameters
    ----------
    profile : Profile
        A distance-domain profile (m).
    wheelbase : float
        Largest wheel offset behind the first wheel, m (>= 0).
    fade : float
        Length of the half-cosine fade, m (> 0).

    Returns
    -------
    Profile
    """
    from ridelab.errors import parameter_error
    from ridelab.road import Profile

    if not np.isfinite(wheelbase) or wheelbase < 0:
        raise parameter_error("wheelbase", wheelbase, "must be a finite distance >= 0 m")
    if not np.isfinite(fade) or fade <= 0:
        raise parameter_error("fade", fade, "must be a finite distance > 0 m")
    w = fade_window(profile.x - profile.x[0] - wheelbase, fade)
    return Profile(profile.x, profile.z * w, outside=profile.outside,
                   source=f"{profile.source}, zero over the first {wheelbase:g} m and faded "
                          f"in over the next {fade:g} m")  # fmt: skip


def peak(y) -> float:
    """Largest absolute value."""
    return float(np.max(np.abs(y)))


def rms(y) -> float:
    """Root mean square."""
    return float(np.sqrt(np.mean(np.square(y))))


def run_with_settings(run, table: dict, *, quick: bool, progress, overrides: dict):
    """The common entry of the studies: pick the ``"quick"`` or ``"full"`` settings of
    ``table``, apply ``overrides`` (unknown keys raise, naming the known ones), call
    ``run(mode, settings, say)`` and attach the warnings it raised (``study.warnings``)."""
    import dataclasses

    from ridelab.errors import ParameterError
    from ridelab.studies.report import collect_warnings

    mode = "quick" if quick else "full"
    unknown = sorted(set(overrides) - set(table[mode]))
    if unknown:
        raise ParameterError(
            f"unknown study setting(s) {', '.join(unknown)}: expected some of "
            f"{', '.join(table[mode])}"
        )
    settings = {**table[mode], **overrides}
    say = progress or (lambda label: None)
    with collect_warnings() as caught:
        study = run(mode, settings, say)
    return dataclasses.replace(study, warnings=tuple(caught))
