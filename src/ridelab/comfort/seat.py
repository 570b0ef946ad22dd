"""ISO 2631-1 comfort on a seat over several axes: the weighting and multiplying factor of each
axis, the vibration total value, and the seat comfort of a response or a simulation.

ISO 2631-1:1997 (comfort of a seated person, clause 8.2.2 and Table 1/2 of clause 6.4):

- translational on the supporting seat surface: x and y with Wd, z with Wk, multiplying factors
  ``kx = ky = kz = 1``;
- rotational on the supporting seat surface: roll r_x, pitch r_y and yaw r_z with We, factors
  ``k = 0.63 m/rad`` (r_x), ``0.40 m/rad`` (r_y), ``0.20 m/rad`` (r_z), which turn a weighted
  angular acceleration (rad/s²) into its translational equivalent (m/s²);
- the vibration total value (clause 6.5, eq. 9, extended over the axes measured as clause
  8.2.3 allows): ``a_v = [Σ_axes (k_axis · a_w,axis)²]^{1/2}`` in m/s², judged with the
  Annex C categories (:func:`~ridelab.comfort.comfort_category`).

Sources: the factors are those of ISO 2631-1:1997 clause 8.2.2.1 as commonly quoted (r_x 0.63,
r_y 0.4, r_z 0.2 m/rad; the issue brief of this feature gives 0.63 and 0.4); the public searches
of this session found the We weighting factors (ISO 8041-1:2017 Annex B, Table B.4, checked in
``tests/comfort/test_seat_comfort.py``) but no public copy of the clause itself, so the
multiplying factors are quoted, not re-read from the printed standard. The We weighting itself
(f3 = f4 = 1 Hz, Q4 = 0.63, band limits 0.4–100 Hz) is ISO 2631-1 Table A.3, in
:mod:`ridelab.comfort.weightings`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from ridelab.comfort.metrics import comfort_category, weighted_rms, weighted_rms_from_psd
from ridelab.errors import ParameterTypeError, parameter_error

__all__ = [
    "SeatAxis",
    "SEAT_AXES",
    "DEFAULT_SEAT_OUTPUTS",
    "SeatComfort",
    "vibration_total_value",
    "seat_comfort",
]


@dataclass(frozen=True)
class SeatAxis:
    """One axis of the ISO 2631-1 seat evaluation.

    Parameters
    ----------
    weighting : str
        ISO 2631-1 frequency weighting of the axis (``"Wk"``, ``"Wd"``, ``"We"``).
    factor : float
        Multiplying factor k of the comfort evaluation on a seat: - for the translational
        axes, m/rad for the rotational ones.
    unit : str
        Unit of the acceleration the axis takes: ``"m/s^2"`` or ``"rad/s^2"``.
    """

    weighting: str
    factor: float
    unit: str


#: ISO 2631-1:1997 clause 8.2.2.1 (comfort, seated, supporting seat surface): axis ->
#: weighting, multiplying factor, unit. Translational x, y (Wd), z (Wk) with k = 1; rotational
#: roll r_x (k = 0.63 m/rad), pitch r_y (0.40 m/rad), yaw r_z (0.20 m/rad), all with We.
SEAT_AXES: Mapping[str, SeatAxis] = MappingProxyType(
    {
        "x": SeatAxis("Wd", 1.0, "m/s^2"),
        "y": SeatAxis("Wd", 1.0, "m/s^2"),
        "z": SeatAxis("Wk", 1.0, "m/s^2"),
        "rx": SeatAxis("We", 0.63, "rad/s^2"),
        "ry": SeatAxis("We", 0.40, "rad/s^2"),
        "rz": SeatAxis("We", 0.20, "rad/s^2"),
    }
)

#: The standard output of each seat axis a ridelab vehicle has: the driver's vertical
#: acceleration, the body roll and pitch accelerations (the seat turns with the body).
DEFAULT_SEAT_OUTPUTS: Mapping[str, str] = MappingProxyType(
    {"z": "body_acc_seat", "rx": "roll_acc", "ry": "pitch_acc"}
)


def _axis(name: Any) -> SeatAxis:
    if not isinstance(name, str) or name not in SEAT_AXES:
        raise parameter_error("axis", name, f"must be one of {tuple(SEAT_AXES)}")
    return SEAT_AXES[name]


def vibration_total_value(weighted: Mapping[str, float]) -> float:
    """Vibration total value ``a_v = [Σ (k · a_w)²]^{1/2}`` of weighted RMS values per axis.

    Parameters
    ----------
    weighted : mapping of str to float
        Frequency-weighted RMS per axis (keys of :data:`SEAT_AXES`): m/s² for ``x``, ``y``,
        ``z``, rad/s² for ``rx``, ``ry``, ``rz`` (each weighted with its axis' weighting);
        finite and ≥ 0.

    Returns
    -------
    float
        a_v, m/s² (rotational axes enter as k·a_w with k in m/rad).

    Raises
    ------
    ParameterError
        On an unknown axis, or a negative or non-finite value.

    Notes
    -----
    ISO 2631-1:1997 clause 6.5, eq. (9), with the multiplying factors of clause 8.2.2.1
    (:data:`SEAT_AXES`).

    Examples
    --------
    >>> from ridelab.comfort import vibration_total_value
    >>> round(vibration_total_value({"z": 0.3, "rx": 0.4}), 4)
    0.3918
    """
    if not isinstance(weighted, Mapping) or not weighted:
        raise ParameterTypeError(
            f"weighted = {weighted!r}: must be a non-empty mapping of axis to a_w"
        )
    total = 0.0
    for axis, value in weighted.items():
        k = _axis(axis).factor
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
            raise ParameterTypeError(f"weighted[{axis!r}] = {value!r}: must be a real number")
        if not math.isfinite(value) or value < 0.0:
            raise parameter_error(f"weighted[{axis!r}]", value, "must be finite and >= 0")
        total += (k * float(value)) ** 2
    return math.sqrt(total)


@dataclass(frozen=True)
class SeatComfort:
    """ISO 2631-1 comfort on a seat over the axes a result has.

    Attributes
    ----------
    outputs : mapping of str to str
        Output evaluated for each axis (``{"z": "body_acc_seat", "rx": "roll_acc", …}``).
    weighted_rms : mapping of str to float
        a_w per axis with its weighting (:data:`SEAT_AXES`): m/s² (translational), rad/s²
        (rotational).
    contributions : mapping of str to float
        ``k · a_w`` per axis, m/s².
    total : float
        Vibration total value a_v, m/s².
    category : str
        ISO 2631-1 Annex C reaction to ``total`` (:func:`~ridelab.comfort.comfort_category`).
    method : str
        ``"psd"`` (from the result's PSDs) or ``"time"`` (filtered time histories).
    band : tuple of float or None
        Integration band of the PSD route, Hz (None for time histories).
    """

    outputs: Mapping[str, str]
    weighted_rms: Mapping[str, float]
    contributions: Mapping[str, float]
    total: float
    category: str
    method: str
    band: tuple[float, float] | None = field(default=None)

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly summary: a_w and k·a_w per axis, a_v (m/s²) and the category."""
        return {
            "outputs": dict(self.outputs),
            "weighted_rms": dict(self.weighted_rms),
            "contributions_m_s2": dict(self.contributions),
            "total_m_s2": self.total,
            "category": self.category,
            "method": self.method,
            "band_hz": list(self.band) if self.band is not None else None,
        }


def _axes_of(result: Any, axes: Mapping[str, str] | None) -> dict[str, str]:
    names = tuple(getattr(result, "outputs", ()))
    if axes is None:
        chosen = {a: o for a, o in DEFAULT_SEAT_OUTPUTS.items() if o in names}
        if not chosen:
            raise parameter_error(
                "axes",
                None,
                f"the result has none of the default seat outputs "
                f"{dict(DEFAULT_SEAT_OUTPUTS)}; name the output of each axis",
            )
        return chosen
    if not isinstance(axes, Mapping) or not axes:
        raise ParameterTypeError(f"axes = {axes!r}: must be a non-empty mapping axis -> output")
    out = {}
    for axis, name in axes.items():
        _axis(axis)
        if name not in names:
            raise parameter_error(
                f"axes[{axis!r}]", name, f"is not an output of the result ({', '.join(names)})"
            )
        out[axis] = name
    return out


def seat_comfort(
    result: Any,
    axes: Mapping[str, str] | None = None,
    *,
    band: tuple[float, float] | None = (0.5, 80.0),
    discard: float = 0.0,
) -> SeatComfort:
    """ISO 2631-1 seat comfort of a random response, a Monte Carlo or a simulation result.

    Each axis' acceleration is weighted with its ISO weighting (Wk vertical, Wd horizontal,
    We rotational), scaled by its multiplying factor and combined into the vibration total
    value (:func:`vibration_total_value`).

    Parameters
    ----------
    result : RandomResponse, MonteCarloResult or SimulationResult
        A result with PSDs (``f``, ``psd``: the exact analog weighting on the PSD, as
        :func:`~ridelab.comfort.weighted_rms_from_psd`) or time histories (``t``, ``fs``:
        the digital weighting filter, as :func:`~ridelab.comfort.weighted_rms`).
    axes : mapping of str to str, optional
        Output of each axis, axes from :data:`SEAT_AXES`. Default: those of
        :data:`DEFAULT_SEAT_OUTPUTS` (``z`` → ``body_acc_seat``, ``rx`` → ``roll_acc``,
        ``ry`` → ``pitch_acc``) that the result has.
    band : (float, float) or None
        Integration band of the PSD route, Hz (ISO 2631-1 comfort: 0.5–80 Hz).
    discard : float
        Time route only: initial time left out, s (``0 <= discard <`` the record).

    Returns
    -------
    SeatComfort

    Raises
    ------
    ParameterError
        On an unknown axis, an output the result lacks, an output whose unit is not the
        axis' (m/s² or rad/s²), or a bad band or discard.
    ParameterTypeError
        When the result has neither PSDs nor time histories.
    """
    if hasattr(result, "psd") and hasattr(result, "f") and not hasattr(result, "fs"):
        method = "psd"
    elif hasattr(result, "fs") and hasattr(result, "t"):
        method = "time"
    else:
        raise ParameterTypeError(
            f"result = {type(result).__name__}: must have PSDs (f, psd) or time histories "
            "(t, fs, outputs)"
        )
    chosen = _axes_of(result, axes)
    units = getattr(result, "units", {})
    for axis, name in chosen.items():
        want = SEAT_AXES[axis].unit
        if units.get(name) != want:
            raise parameter_error(
                f"axes[{axis!r}]", name, f"has unit {units.get(name)!r}; axis {axis} needs {want}"
            )
    aw: dict[str, float] = {}
    if method == "psd":
        used_band = band
        for axis, name in chosen.items():
            g = np.asarray(result.psd[name], float)
            w = SEAT_AXES[axis].weighting
            aw[axis] = float(weighted_rms_from_psd(result.f, g, w, band=band))
    else:
        used_band = None
        t = np.asarray(result.t, float)
        if not (0.0 <= discard < t[-1] - t[0]):
            raise parameter_error("discard", discard, f"must be in [0, {t[-1] - t[0]!r}) s")
        keep = t >= t[0] + discard - 1e-12
        for axis, name in chosen.items():
            y = np.asarray(result.outputs[name], float)[keep]
            aw[axis] = float(weighted_rms(y, result.fs, SEAT_AXES[axis].weighting))
    contrib = {a: SEAT_AXES[a].factor * v for a, v in aw.items()}
    total = vibration_total_value(aw)
    return SeatComfort(
        outputs=MappingProxyType(dict(chosen)),
        weighted_rms=MappingProxyType(aw),
        contributions=MappingProxyType(contrib),
        total=total,
        category=comfort_category(total),
        method=method,
        band=tuple(used_band) if used_band is not None else None,  # type: ignore[arg-type]
    )
