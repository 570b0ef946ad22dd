"""Seed 004 — the Hyundai Elantra 1992 quarter car and its six nonlinear variants on a random
road (Sawant & Tamboli, IJMET 2012), reproduced (``ridelab reproduce seed-004``).

The paper prints each variant's sprung-mass acceleration range (min … max over its run) beside
the linear model's −5.00 … 4.49 m/s², and ranks the nonlinearities by the deviation. It does
not state its road, speed or run length, so the study reconstructs them:

1. the run length is 10 s and each run starts at rest in the static equilibrium on a profile
   that fades in over its first second [inferred];
2. for an ISO 8608 road with w = 2 the linear response depends on ``Gd(n0)·v`` only (the road
   velocity is white), so the linear range −5.00 … 4.49 m/s² fixes that product: the mean range
   over the realizations is fitted;
3. the speed is then the only free road parameter and only the two tyre variants depend on
   it: it is chosen so that the tyre-spring variant's mean deviation equals the paper's. That
   variant's agreement is therefore a fit, not a confirmation; the other five are predictions.

Every variant runs on the same realizations (common random numbers); the tables give the mean
deviation and its range over the realizations beside the paper's. The spring, damper and tyre
damper are each shown in several readings of the printed laws, so the reader sees which
reading gives the paper's order of magnitude and why the paper's ranking (spring ≫ others) does
not hold for a model consistent with its own static equilibrium.
"""

from ridelab.studies.seed004.report import build_report, claims_of, write_seed004
from ridelab.studies.seed004.study import (
    PAPER_PRINTED_DEVIATIONS,
    PAPER_RANGES,
    SETTINGS,
    Seed004Study,
    VariantResult,
    paper_deviation,
    run_seed004,
)

__all__ = [
    "PAPER_RANGES",
    "PAPER_PRINTED_DEVIATIONS",
    "SETTINGS",
    "Seed004Study",
    "VariantResult",
    "build_report",
    "claims_of",
    "paper_deviation",
    "run_seed004",
    "write_seed004",
]
