"""ridelab.comfort — ISO 2631-1 frequency weightings and comfort / road-holding metrics.

- :mod:`ridelab.comfort.weightings`: the weightings Wk, Wd, Wc, We, Wf, Wj from their analog
  definitions (response on a frequency grid, analog zpk/ba, digital SOS, filtering), and the
  simplified asymptotic weightings of seed 000 eq. (29).
- :mod:`ridelab.comfort.metrics`: a_w from a PSD or a time history, VDV, MTVV, crest factor,
  comfort category (Annex C), RMS, peak-to-peak, dynamic load ratio, seed 003's ride-comfort and
  drive-safety indices, Gaussian lift-off probability.
- :mod:`ridelab.comfort.seat`: ISO 2631-1 comfort on a seat over its axes (vertical Wk,
  horizontal Wd, rotational We with the multiplying factors 0.63 / 0.4 / 0.2 m/rad) and the
  vibration total value: :func:`seat_comfort`, :func:`vibration_total_value`.
"""

from ridelab.comfort.metrics import (
    COMFORT_BANDS,
    STANDARD_GRAVITY,
    comfort_categories,
    comfort_category,
    crest_factor,
    drive_safety_index,
    dynamic_load_ratio,
    liftoff_probability,
    mtvv,
    peak_to_peak,
    ride_comfort_index,
    rms,
    vdv,
    weighted_rms,
    weighted_rms_from_psd,
)
from ridelab.comfort.seat import (
    DEFAULT_SEAT_OUTPUTS,
    SEAT_AXES,
    SeatAxis,
    SeatComfort,
    seat_comfort,
    vibration_total_value,
)
from ridelab.comfort.simulation import time_metrics
from ridelab.comfort.weightings import (
    WEIGHTING_NAMES,
    Weighting,
    apply_weighting,
    asymptotic_wd,
    asymptotic_wk,
    weighting,
)

__all__ = [
    "time_metrics",
    "DEFAULT_SEAT_OUTPUTS",
    "SEAT_AXES",
    "SeatAxis",
    "SeatComfort",
    "seat_comfort",
    "vibration_total_value",
    "COMFORT_BANDS",
    "STANDARD_GRAVITY",
    "WEIGHTING_NAMES",
    "Weighting",
    "apply_weighting",
    "asymptotic_wd",
    "asymptotic_wk",
    "comfort_categories",
    "comfort_category",
    "crest_factor",
    "drive_safety_index",
    "dynamic_load_ratio",
    "liftoff_probability",
    "mtvv",
    "peak_to_peak",
    "ride_comfort_index",
    "rms",
    "vdv",
    "weighted_rms",
    "weighted_rms_from_psd",
    "weighting",
]
