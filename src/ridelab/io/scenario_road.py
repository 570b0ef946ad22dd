"""The ``[road]`` table of scenario files (:class:`RoadSpec`): a spectral road or a measured
profile, and the checks a measured road needs (:func:`profile_problems`)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ridelab.errors import RidelabError, excerpt

__all__ = ["RoadSpec", "SPECTRAL_ONLY", "profile_problems"]

#: exceptions a road may raise for bad user input
_BUILD_ERRORS = (RidelabError, TypeError, ValueError)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _table(data: Any, name: str) -> dict:
    table = data.get(name) if isinstance(data, dict) else None
    return table if isinstance(table, dict) else {}


class RoadSpec(_Strict):
    """The road: a spectral road, one of ``iso8608`` (class letter), ``gd_n0`` (m³, with
    ``w``) or ``two_slope`` (class letter); or a measured road, ``profile`` (a CSV or
    OpenCRG file, :func:`ridelab.road.read_profile`; a relative path is relative to the
    scenario file) with ``lanes`` (m) for a ``.crg`` file. A measured road is one road: the
    analyses that need a spectrum ([random], [equivalent_linearization], [control]) refuse
    it, and [simulate] drives it once (``n`` > 1 is refused)."""

    iso8608: str | None = Field(None, description="ISO 8608 class A-H")
    gd_n0: float | None = Field(None, gt=0, description="Gd(n0 = 0.1 cycles/m), m^3")
    w: float = Field(2.0, gt=0, description="waviness of the ISO 8608 PSD, -")
    two_slope: str | None = Field(None, description="class A-H of the two-slope PSD")
    bound: Literal["mean", "lower", "upper"] = "mean"
    profile: str | None = Field(
        None, min_length=1, description="measured road: a .csv (distance,elevation or "
        "distance,left,right) or OpenCRG .crg file, relative to the scenario file",
    )
    lanes: float | list[float] | None = Field(
        None, description="lateral offsets of the tracks in a .crg profile, m: V or [VL, VR]"
    )

    @model_validator(mode="after")
    def _one_kind(self):
        given = [k for k in ("iso8608", "gd_n0", "two_slope", "profile")
                 if getattr(self, k) is not None]  # fmt: skip
        if len(given) != 1:
            raise ValueError(
                f"give exactly one of iso8608, gd_n0, two_slope, profile (got {given or 'none'})"
            )
        return self

    @property
    def is_profile(self) -> bool:
        """Whether this is a measured road (``profile``), not a spectral one."""
        return self.profile is not None

    @property
    def has_rational_filter(self) -> bool:
        """Whether ``method = "lyapunov"`` can use this road (ISO 8608 with w = 2)."""
        return self.two_slope is None and self.profile is None and self.w == 2.0

    def build(self):
        """The :class:`~ridelab.road.SpectralRoad`, or for ``profile`` the
        :class:`~ridelab.road.Profile` or :class:`~ridelab.road.TrackPair`."""
        from ridelab import road

        if self.profile is not None:
            lanes = tuple(self.lanes) if isinstance(self.lanes, list) else self.lanes
            return road.read_profile(self.profile, lanes=lanes)
        if self.iso8608 is not None:
            return road.iso8608(self.iso8608, w=self.w, bound=self.bound)
        if self.gd_n0 is not None:
            return road.iso8608(gd_n0=self.gd_n0, w=self.w)
        return road.two_slope(self.two_slope, bound=self.bound)


#: the analysis tables that need a spectral road (a PSD), not a measured profile
SPECTRAL_ONLY = ("random", "equivalent_linearization", "control")


def profile_problems(data: Any, road: RoadSpec, sections: dict) -> Iterator[str]:
    """The problems of a measured ``[road]``, one line each with its key path: the file does
    not read (``road.profile``, ``road.lanes``), a table needs a spectral road, or
    ``simulate.n`` asks for more than one run.

    Parameters
    ----------
    data : dict
        The scenario mapping as read.
    road : RoadSpec
        Its validated ``[road]`` table, a profile.
    sections : dict
        The validated tables by name (None where absent or invalid).
    """
    try:
        road.build()
    except _BUILD_ERRORS as exc:
        key = "road.lanes" if "lanes" in str(exc).split(":")[0] else "road.profile"
        yield f"  {key}: {exc}"
    for name in SPECTRAL_ONLY:
        if sections.get(name) is not None or name in (data if isinstance(data, dict) else {}):
            yield (f"  {name}: needs a spectral [road] (iso8608, gd_n0 or two_slope); "
                   f"road.profile = {excerpt(road.profile)} is a measured road")  # fmt: skip
    n = _table(data, "simulate").get("n")
    if isinstance(n, int) and not isinstance(n, bool) and n > 1:
        yield (f"  simulate.n: {n} realizations of road.profile = {excerpt(road.profile)}: a "
               "measured road is one road, driven once; set n = 1 (or leave n out)")
