"""Seed 003 in quick mode: the random profiles start at zero under every wheel, so the Table 3
peak acceleration is free of a start transient and the RMS agrees with PEM; Fig 3 has its
claim row; every figure with a counterpart in the paper draws the paper's values."""

from __future__ import annotations

import numpy as np
import pytest

from ridelab.studies import seed003
from ridelab.studies import verdicts as V


@pytest.fixture(scope="module")
def study():
    return seed003.run_seed003(quick=True)


@pytest.fixture(scope="module")
def built(study, report_figures):
    from ridelab.studies.seed003.report import build_report

    return report_figures(build_report, study)


def test_every_wheel_starts_on_zero(study):
    L = seed003.wheelbase()
    assert L == pytest.approx(2.814, abs=1e-9)  # L1 + L2 of the paper's Table 2
    for v in seed003.SPEEDS:
        prof = seed003.random_profiles(v, study.settings)[0]
        assert np.all(prof.z[prof.x <= L] == 0.0)  # zero under both wheels at t = 0
        sim = study.random_sims[v]
        # the road under each wheel starts at zero, and so does its slope (half-cosine:
        # z ≈ z_max (π x / 2 f)² at the start); the rear wheel stays on zero for L / v
        scale = np.max(np.abs(sim.road))
        assert np.all(np.abs(sim.road[0]) < 1e-6 * scale)  # zero up to the grid's interpolation
        assert np.all(np.abs(sim.road[sim.t < 0.99 * L / v, 1]) < 1e-6 * scale)
        front = np.abs(sim.road[1:4, 0]) / np.max(np.abs(sim.road[:, 0]))
        assert np.all(front < 2 * (np.pi * v * sim.t[1:4] / (2 * v * seed003.FADE_TIME)) ** 2)
        # the unfaded profile would put the front wheel on a step of millimetres
        raw = prof.z[(prof.x > L + v * seed003.FADE_TIME)]
        assert np.max(np.abs(raw)) > 1e-3


def test_a4_peak_is_free_of_the_start_transient(study):
    rows = study.random[("HNES", 1.1256)]
    whole = np.mean([r["chassis acceleration peak"] for r in rows])
    settled = np.mean([r["chassis acceleration peak settled"] for r in rows])
    assert whole == pytest.approx(settled, rel=0.10)  # the target
    paper = seed003.PAPER["table3"]["HNES random"]["A4"]
    assert whole == pytest.approx(paper, rel=0.2)  # not 0.41 (the transient) any more


def test_pem_check_within_three_percent(study):
    pem = [c for c in study.checks if c.quantity.startswith("random RMS")]
    assert len(pem) == 2
    for c in pem:
        assert c.interval is None and c.tolerance == 0.03
        assert abs(c.rel_difference) <= 0.03, (c.quantity, c.rel_difference)
        assert c.agrees
    peaks = [c for c in study.checks if c.quantity.startswith("random peak")]
    assert len(peaks) == 2 and all(c.agrees for c in peaks)


def test_figure3_has_its_claim_row_computed(study):
    from ridelab.studies.seed003.report import RULES, claims_of

    claims = claims_of(study)
    fig3 = [c for c in claims if c.claim.startswith("Fig 3")]
    assert len(fig3) == 1
    c = fig3[0]
    assert c.rule is RULES["sdof"]
    assert c.numbers["x1 v0=2"] == study.sdof[(seed003.M2_DEFAULT, 2.0)]["x1 max"]
    assert c.status == c.rule(c.numbers) and V.flips(c.rule, c.numbers)
    # a free primary system (1 kg on 1 N/m) swings by v0/ω: x1 ≈ 0.35 m, not the paper's 0.12
    assert c.numbers["x1 v0=0.35"] == pytest.approx(0.35, rel=0.05)
    assert c.status == V.PARTLY  # the v0 = 2 m/s pair within 10 %, the 0.35 m/s pair not


def test_figures_draw_the_papers_values(built):
    _, figs = built
    P = seed003.PAPER
    assert np.allclose(sorted(figs["figure3"]["paper: max x1, x2 (text, Fig 3)"]),
                       sorted([*P["sdof"][0.35], *P["sdof"][2.0]]))
    for v in seed003.SPEEDS:
        name = f"figure5_{v:g}".replace(".", "_")
        drawn = figs[name]["paper: Figs 5–6 extremes (at ridelab's times)"]
        assert np.allclose(sorted(drawn), sorted(P["bump"][v].values()))
    t3 = P["table3"]["HNES random"]
    assert np.allclose(sorted(figs["figure7_9_1_1256"]["paper: Table 3 peak A4 (±)"]),
                       [-t3["A4"], t3["A4"]])
    assert np.allclose(figs["figure7_9_20"]["paper: chassis maximum at 20 m/s (text)"],
                       [P["random max chassis 20 m/s"]])
    bars = figs["hnes_effect"]["paper Table 3, HNES"]
    assert np.allclose(sorted(bars[bars != 0]), sorted([P["table3"]["HNES bump"]["U3"],
                                                        P["table3"]["HNES bump"]["U4"]]))
