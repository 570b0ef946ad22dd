"""Helpers shared by the seed studies."""

from __future__ import annotations

import numpy as np

from ridelab.road import Profile

__all__ = ["faded", "peak", "rms"]


def faded(profile: Profile, fade: float) -> Profile:
    """``profile`` faded in over its first ``fade`` metres (half-cosine from 0 to 1), so that
    a car starting at rest in its static equilibrium meets no step in elevation or slope."""
    x = profile.x - profile.x[0]
    w = np.where(x < fade, 0.5 * (1 - np.cos(np.pi * np.clip(x / fade, 0.0, 1.0))), 1.0)
    return Profile(profile.x, profile.z * w, source=f"{profile.source}, faded in over {fade:g} m")


def peak(y) -> float:
    """Largest absolute value."""
    return float(np.max(np.abs(y)))


def rms(y) -> float:
    """Root mean square."""
    return float(np.sqrt(np.mean(np.square(y))))


def rms_with_interval(rms_samples, confidence: float = 0.99) -> tuple[float, tuple[float, float]]:
    """Ensemble RMS ``sqrt(mean MS_i)`` of per-realization RMS values and its Student interval
    ``sqrt(mean MS ± t_q·s/√n)`` (``s`` the sample std of ``MS_i``); infinite for one run."""
    from scipy.stats import t as student

    ms = np.square(np.asarray(rms_samples, float))
    n = ms.size
    if n < 2:
        return float(np.sqrt(ms.mean())), (0.0, float("inf"))
    half = float(student.ppf(0.5 + confidence / 2, n - 1)) * float(np.std(ms, ddof=1)) / np.sqrt(n)
    return float(np.sqrt(ms.mean())), (
        float(np.sqrt(max(ms.mean() - half, 0.0))),
        float(np.sqrt(ms.mean() + half)),
    )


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
