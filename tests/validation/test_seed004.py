"""Seed 004 (Elantra quarter car) against the paper, over road realizations.

The road is reconstructed (level fitted to the linear range, speed chosen by the tyre-spring
variant), so the tyre-spring agreement is a fit; the masses and every reading of the spring are
predictions. Eight realizations, a three-point speed scan: a reduced run of the study.
"""

from __future__ import annotations

import numpy as np
import pytest

from ridelab.studies.seed004 import paper_deviation, run_seed004


@pytest.fixture(scope="module")
def study():
    return run_seed004(n=8, speeds=(21.5, 22.5, 23.5), check_runs=1)


def _inside(values, target):
    return float(np.min(values)) <= target <= float(np.max(values))


def test_road_fit_reproduces_the_linear_range(study):
    lo, hi = study.linear.minmax.mean(axis=0)
    assert (hi - lo) == pytest.approx(4.49 + 5.00, rel=0.05)
    assert study.road_class == "C" and 20.0 < study.speed < 25.0


@pytest.mark.parametrize("variant", ["nl-sprung-mass", "nl-unsprung-mass", "nl-tyre-spring"])
def test_masses_and_tyre_spring_within_the_spread(study, variant, agreement):
    v = study.variants[variant]
    pu, pl = paper_deviation(variant)
    assert _inside(v.upper, pu), (variant, pu, v.upper)
    assert _inside(v.lower, pl), (variant, pl, v.lower)
    # the recorded bound is what the assertions above imply: the paper's value inside the
    # spread is at most the spread's reach from the mean
    reach = max(float(np.max(np.abs(np.asarray(x) - np.mean(x)))) for x in (v.upper, v.lower))
    agreement(f"seed 004 {variant}: |mean − paper| of the deviations (percentage points), "
              "bounded by the spread over the realizations",
              max(abs(np.mean(v.upper) - pu), abs(np.mean(v.lower) - pl)), reach,
              "seed 004 Tables 2, 3, 5")  # fmt: skip


def test_sprung_mass_deviation_is_the_mass_ratio(study):
    v = study.variants["nl-sprung-mass"]
    assert np.mean(np.r_[v.upper, v.lower]) == pytest.approx(100 * (214.65 / 220.2 - 1), abs=0.5)


def test_consistent_spring_stays_within_a_few_per_cent(study):
    sp = study.readings["spring"]
    for key in ("consistent", "about-equilibrium"):
        assert abs(np.mean(sp[key].upper)) < 5 and abs(np.mean(sp[key].lower)) < 5, key
    # the printed preload without gravity (or gravity without it) reaches the paper's order
    for key in ("preload-without-gravity", "gravity-without-preload"):
        assert np.mean(sp[key].upper) > 30 and np.mean(sp[key].lower) > 30, key
        assert sp[key].info["tangent_stiffness_N_per_m"] > 4 * 12394.0


def test_damper_signs_follow_the_bump_stiffer_reading(study):
    d = study.readings["damper"]
    assert np.mean(d["bump-stiffer"].upper) > 0 > np.mean(d["bump-stiffer"].lower)
    assert np.mean(d["rebound-stiffer"].upper) < 0 < np.mean(d["rebound-stiffer"].lower)


def test_printed_tyre_damping_widens_the_range(study):
    td = study.readings["tyre damper"]
    assert np.mean(td["as-printed"].upper) > 10  # the paper: −12.9 %
    assert abs(np.mean(td["scaled-to-table-1"].upper)) < 1


def test_claims_and_checks(study):
    from ridelab.studies.seed004 import claims_of

    claims = {c.claim.split(" by ")[0]: c.status for c in claims_of(study)}
    # the consistent spring: +5.7 % / +1.2 % against +44 / +63 %, beyond a factor 10
    assert claims["The nonlinear spring widens the range"] == "not reproduced"
    damper = next(c for c in claims_of(study) if c.claim.startswith("The asymmetric damper"))
    assert damper.status == "partly"  # the same signs, the lower side ~5× the paper's
    assert all(c.agrees for c in study.checks), [c.record() for c in study.checks if not c.agrees]
