"""Profile sources of :func:`ridelab.monte_carlo`: what road each realization drives on.

A source gives realization ``i`` (with its child seed, ``SeedSequence(seed).spawn(n)[i]``) a
road profile — a :class:`~ridelab.road.Profile`, or a :class:`~ridelab.road.TrackPair` for a
car with two tracks:

- :class:`Synthesized` (the default, from ``road``): IFFT synthesis of a spectral road, one
  batched inverse FFT per chunk of realizations;
- :class:`Given` (``profiles=``): a callable ``profiles(seed) -> Profile | TrackPair`` (your
  own synthesis: harmonic superposition, another length or spacing) or a sequence of profiles
  (measured profiles, or realizations reused across variants; realization ``i`` runs on
  ``profiles[i]``).

Either fades every profile in over its first ``fade`` metres (:func:`faded`) when asked, so a
car starting at rest in its static equilibrium meets no step in elevation or slope.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterError, ParameterTypeError

if TYPE_CHECKING:
    from ridelab.road import SpectralRoad

__all__ = ["faded", "fade_window", "Synthesized", "Given", "profile_source"]


def fade_window(x: np.ndarray, fade: float) -> np.ndarray:
    """The half-cosine fade-in weights ``0.5(1 − cos(π x/fade))`` for ``x < fade``, else 1, at
    distances ``x`` from the profile's start (m)."""
    return np.where(x < fade, 0.5 * (1 - np.cos(np.pi * np.clip(x / fade, 0.0, 1.0))), 1.0)


def faded(profile, fade: float):
    """``profile`` (a Profile or a TrackPair) faded in over its first ``fade`` metres
    (half-cosine from 0 to 1), so that a car starting at rest in its static equilibrium
    meets no step in elevation or slope."""
    from ridelab.road import Profile, TrackPair

    if isinstance(profile, TrackPair):
        return TrackPair(faded(profile.left, fade), faded(profile.right, fade),
                         coherence=profile.coherence)  # fmt: skip
    w = fade_window(profile.x - profile.x[0], fade)
    return Profile(profile.x, profile.z * w, outside=profile.outside,
                   source=f"{profile.source}, faded in over {fade:g} m")  # fmt: skip


@dataclass(frozen=True)
class Synthesized:
    """Realizations of a spectral road by IFFT synthesis (``rl.road.synthesize``; two tracks
    with ``coherence`` as ``rl.road.synthesize_tracks``), ``n_samples`` samples spaced ``dx``
    (m) from x = 0, faded in over ``fade`` m (None: not faded)."""

    road: SpectralRoad
    dx: float
    n_samples: int
    two_tracks: bool = False
    coherence: object = None
    fade: float | None = None

    def batch(self, seeds, *, workers: int = 1) -> np.ndarray:
        """The profiles of ``seeds`` at once, shape (n_seeds, n_tracks, n_x), m."""
        from ridelab.road.synthesis import synthesize_many

        Z = synthesize_many(self.road, self.n_samples * self.dx, self.dx, list(seeds),
                            two_tracks=self.two_tracks, coherence=self.coherence,
                            workers=workers)  # fmt: skip
        if self.fade is not None:
            Z *= fade_window(self.dx * np.arange(Z.shape[-1]), self.fade)
        return Z

    def profile(self, i: int, seed):
        """Realization ``i`` as a Profile (or a TrackPair)."""
        from ridelab.road import Profile, TrackPair

        Z = self.batch([seed])[0]
        x = self.dx * np.arange(Z.shape[-1])
        tracks = [Profile(x, z, source=f"realization {i}") for z in Z]
        return TrackPair(tracks[0], tracks[1]) if self.two_tracks else tracks[0]


@dataclass(frozen=True)
class Given:
    """Realizations given by the caller: ``make(seed)`` or ``items[i]``, faded in over
    ``fade`` m (None: as given)."""

    make: Callable | None = None
    items: Sequence | None = None
    fade: float | None = None

    def profile(self, i: int, seed):
        """Realization ``i`` (its child seed ``seed``) as a Profile or TrackPair."""
        from ridelab.road import Profile, TrackPair

        p = self.make(seed) if self.make is not None else self.items[i]  # type: ignore[index]
        if not isinstance(p, Profile | TrackPair):
            what = "profiles(seed)" if self.make is not None else f"profiles[{i}]"
            raise ParameterTypeError(
                f"{what} = {V.short(p)!r} ({type(p).__name__}): expected a rl.road.Profile "
                "(rl.road.synthesize, rl.road.measured) or a rl.road.TrackPair"
            )
        return p if self.fade is None else faded(p, self.fade)


def profile_source(profiles, n: int | None, fade: float | None) -> tuple[Given, int]:
    """The :class:`Given` source of ``profiles=`` (a callable or a sequence) and the number
    of realizations (``n``, or the sequence's length)."""
    from ridelab.road import Profile, TrackPair

    if callable(profiles):
        if n is None:
            raise ParameterError("n = None: give the number of realizations with profiles(seed)")
        return Given(make=profiles, fade=fade), n
    if isinstance(profiles, Profile | TrackPair | str) or not isinstance(profiles, Sequence):
        raise ParameterTypeError(
            f"profiles = {V.short(profiles)!r} ({type(profiles).__name__}): expected a callable "
            "profiles(seed) -> Profile | TrackPair or a sequence of them (one per realization; "
            "for one profile use rl.simulate)"
        )
    if n is None:
        n = len(profiles)
    if len(profiles) < n:
        raise ParameterError(
            f"n = {n!r}: more realizations than the {len(profiles)} profiles given"
        )
    return Given(items=profiles, fade=fade), n
