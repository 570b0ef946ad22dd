"""Seed 003 — a 9-DOF half vehicle with driver seat and hysteretic nonlinear energy sinks
(HNES) against a magnetorheological (MR) suspension, on bump and random roads (Complexity 2020,
article 3181423 — **retracted**), reproduced (``ridelab reproduce seed-003``).

What is computed:

1. the single-DOF primary system with an HNES under an impulse (eqs 13–21: ẋ1(0) = v0 =
   0.35 and 2 m/s, 500 s; the HNES mass m2 is not given — 0.05 kg, 5 % of m1 [inferred] —
   and the Bouc–Wen initial stiffness κ neither — 1 N/m [inferred]);
2. the (1 − cos) bump of eq 24 (0.11 m over 0.5–0.75 s) at 1.1256 m/s (τ = 2.5 s) and 20 m/s:
   displacements, velocities and accelerations of driver, chassis and pitch, F_dyn/F_stat and
   (a/g)² (Fig 10), ride comfort and drive safety (eqs 35–38);
3. the random road of eqs 27–31 (harmonic superposition over 0.011–2.83 cycles/m; the class
   is cited but not printed — ISO class B [inferred]) at both speeds, several realizations;
4. Tables 3–4 beside the paper, each difference explained: the printed stiffnesses (1600 and
   16000 N/m) against the factor-10 correction the pitch peak needs, Table 4's internal
   inconsistency, the comparison model of another paper, the retraction.

The equations are derived from element deflections (presets ``hnes-half-vehicle``,
``mr-half-vehicle``), not from the printed matrices, whose signs are inconsistent.
"""

from ridelab.studies.seed003.report import RULES, build_report, claims_of, write_seed003
from ridelab.studies.seed003.study import (
    FADE_TIME,
    KAPPA,
    M2_DEFAULT,
    PAPER,
    SETTINGS,
    SPEEDS,
    Seed003Study,
    hnes_sdof,
    measures,
    random_profiles,
    run_seed003,
    second_method_checks,
    settled_after,
    wheelbase,
)

__all__ = [
    "FADE_TIME",
    "KAPPA",
    "M2_DEFAULT",
    "PAPER",
    "RULES",
    "SETTINGS",
    "SPEEDS",
    "Seed003Study",
    "build_report",
    "claims_of",
    "hnes_sdof",
    "measures",
    "random_profiles",
    "run_seed003",
    "second_method_checks",
    "settled_after",
    "wheelbase",
    "write_seed003",
]
