"""ridelab.plot — figures of results: FRFs, mode shapes, PSDs, time histories, seed 000."""
