"""ridelab.spectral — linear and equivalent-linear analyses in the frequency domain."""

from ridelab.spectral.linear import frequency_response, frf_matrices, modes

__all__ = ["modes", "frequency_response", "frf_matrices"]
