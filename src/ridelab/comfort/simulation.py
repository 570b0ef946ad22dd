"""Time-domain comfort and road-holding metrics of every output of a simulation result."""

from __future__ import annotations

import numpy as np

from ridelab.comfort.metrics import (
    crest_factor,
    drive_safety_index,
    peak_to_peak,
    ride_comfort_index,
    rms,
    vdv,
    weighted_rms,
)
from ridelab.errors import parameter_error

__all__ = ["time_metrics"]


def time_metrics(result, *, discard: float = 0.0) -> dict:
    """RMS, range and comfort / road-holding metrics of every output of a simulation.

    Parameters
    ----------
    result : SimulationResult
        A simulation.
    discard : float
        Initial time to leave out (start transient), s; ``0 <= discard < duration``.

    Returns
    -------
    dict
        ``{output: {...}}`` with, for every output, ``rms``, ``peak_to_peak``, ``min``, ``max``
        (output unit); for vertical accelerations (m/s²) also ``weighted_rms_wk`` (ISO 2631-1
        Wk a_w, m/s²), ``vdv_wk`` (m/s^1.75), ``crest_factor_wk`` (-) and
        ``ride_comfort_index`` (seed 003 eq. 36, -); for angular accelerations (rad/s², roll
        and pitch) ``weighted_rms_we`` (ISO 2631-1 We a_w, rad/s²) and ``vdv_we``
        (rad/s^1.75); for dynamic tyre loads (N)
        ``dynamic_load_ratio`` (= drive-safety index, seed 003 eq. 37, -) against the tyre's
        static load; for contact forces ``liftoff_fraction`` (share of the time with zero
        contact force, -). JSON-friendly floats.

    Notes
    -----
    The ISO weighting runs causally from the first kept sample (ISO 2631-1 clause 6.1);
    discard at least a few seconds of a random-road run so that neither the start of the run
    nor the filter's own transient dominates.
    """
    t = result.t
    if not (0.0 <= discard < t[-1]):
        raise parameter_error("discard", discard, f"must be in [0, {t[-1]!r}) s")
    keep = t >= t[0] + discard - 1e-12
    kinds = result.output_kinds
    fs = result.fs
    out: dict = {}
    for name, y in result.outputs.items():
        y = np.asarray(y)[keep]
        unit = result.units.get(name, "")
        m = {
            "unit": unit,
            "rms": float(rms(y)),
            "peak_to_peak": float(peak_to_peak(y)),
            "min": float(np.min(y)),
            "max": float(np.max(y)),
        }
        if unit == "m/s^2":
            m["weighted_rms_wk"] = float(weighted_rms(y, fs, "Wk"))
            m["vdv_wk"] = float(vdv(y, fs, "Wk"))
            if np.any(y != 0):
                m["crest_factor_wk"] = float(crest_factor(y, fs, "Wk"))
            m["ride_comfort_index"] = float(ride_comfort_index(y))
        elif unit == "rad/s^2" and kinds.get(name, "acceleration") == "acceleration":
            m["weighted_rms_we"] = float(weighted_rms(y, fs, "We"))
            m["vdv_we"] = float(vdv(y, fs, "We"))
        element = result.output_elements.get(name)
        if element is not None and element in result.static_loads:
            load = result.static_loads[element]
            m["static_load"] = float(load)
            if kinds.get(name) == "dynamic_tyre_load":
                m["dynamic_load_ratio"] = float(drive_safety_index(y, load))
            elif kinds.get(name) == "contact_force":
                m["liftoff_fraction"] = float(np.mean(y <= 0.0))
        out[name] = m
    return out
