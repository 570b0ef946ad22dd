"""ridelab.spectral — linear and equivalent-linear analyses in the frequency domain.

- :mod:`~ridelab.spectral.linear`: modes and frequency responses;
- :mod:`~ridelab.spectral.response`: :func:`random_response` (PEM, Lyapunov) and its
  :class:`RandomResponse`;
- :mod:`~ridelab.spectral.pem`: the batched pseudo-excitation solvers (modal / solve / loop);
- :mod:`~ridelab.spectral.lyapunov`: shaping filter + Padé delay + Lyapunov covariance;
- :mod:`~ridelab.spectral.linearization`: :func:`equivalent_linearization` (seed 000);
- :mod:`~ridelab.spectral.roads`: :func:`filtered_iso8608`, a road with an exact shaping filter.
"""

from ridelab.spectral.linear import frequency_response, frf_matrices, modes
from ridelab.spectral.linearization import EquivalentLinearization, equivalent_linearization
from ridelab.spectral.response import RandomResponse, random_response
from ridelab.spectral.roads import FilteredISORoad, filtered_iso8608

__all__ = [
    "modes",
    "frequency_response",
    "frf_matrices",
    "random_response",
    "RandomResponse",
    "equivalent_linearization",
    "EquivalentLinearization",
    "FilteredISORoad",
    "filtered_iso8608",
]
