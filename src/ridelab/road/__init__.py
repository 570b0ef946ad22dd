"""ridelab.road — road descriptions.

Spectral roads (one-sided spatial PSD ``Gd(n)`` in m³, n in cycles/m): :func:`iso8608`,
:func:`two_slope`, :func:`tabulated`, :func:`measured`; seeded synthesis of profiles:
:func:`synthesize`, :func:`synthesize_tracks`; deterministic inputs: :func:`bump`,
:func:`harmonic`, :func:`step`, :func:`pothole`, :func:`from_arrays`; frequency-domain inputs:
:func:`temporal_psd`, :func:`input_spectral_matrix`, :func:`wheel_delays`; shaping filters for the
Lyapunov path: :func:`shaping_filter`, :func:`pade_delay`.
"""

from ridelab.road.base import RoadInput, wheel_delays
from ridelab.road.crg import read_crg, read_profile, write_crg
from ridelab.road.deterministic import (
    CosineBump,
    Harmonic,
    Pothole,
    SampledInput,
    Step,
    bump,
    from_arrays,
    harmonic,
    pothole,
    step,
)
from ridelab.road.filters import ShapingFilter, StateSpace, pade_delay, shaping_filter
from ridelab.road.inputs import input_spectral_matrix, temporal_psd
from ridelab.road.measured import ClassEstimate, estimate_class, measured, welch_psd
from ridelab.road.profile import Profile, TrackPair, read_profile_csv
from ridelab.road.spectral import (
    DEFAULT_N_MAX,
    DEFAULT_N_MIN,
    ISO8608_CLASSES,
    TWO_SLOPE_CLASSES,
    ISO8608Road,
    SpectralRoad,
    TabulatedRoad,
    TwoSlopeRoad,
    iso8608,
    tabulated,
    two_slope,
)
from ridelab.road.synthesis import harmonic_grid, synthesize, synthesize_tracks

__all__ = [
    "read_crg",
    "read_profile",
    "write_crg",
    "ClassEstimate",
    "CosineBump",
    "DEFAULT_N_MAX",
    "DEFAULT_N_MIN",
    "Harmonic",
    "ISO8608Road",
    "ISO8608_CLASSES",
    "Pothole",
    "Profile",
    "RoadInput",
    "SampledInput",
    "ShapingFilter",
    "SpectralRoad",
    "StateSpace",
    "Step",
    "TWO_SLOPE_CLASSES",
    "TabulatedRoad",
    "TrackPair",
    "TwoSlopeRoad",
    "bump",
    "estimate_class",
    "from_arrays",
    "harmonic",
    "harmonic_grid",
    "input_spectral_matrix",
    "iso8608",
    "measured",
    "pade_delay",
    "pothole",
    "read_profile_csv",
    "shaping_filter",
    "step",
    "synthesize",
    "synthesize_tracks",
    "tabulated",
    "temporal_psd",
    "two_slope",
    "welch_psd",
    "wheel_delays",
]
