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
