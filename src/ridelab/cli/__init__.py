"""ridelab.cli — the ``ridelab`` command line (:mod:`ridelab.cli.main`)."""
