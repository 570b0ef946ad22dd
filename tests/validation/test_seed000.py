"""Seed 000 reproduced with the calibrated half car (reference set F) and Gq(n0) = 5.07e-4 m³.

Set F was fitted to Tables 1, 2 and 5-linear, so the 2 % checks below verify the implementation
(PEM with wheelbase delay, per-Hz one-sided road, eq 29 weighting), not the paper. Tables 3–5
are not reproducible with the standard Bouc–Wen spring (its stiffness bounds): only trends are
checked.
"""

from __future__ import annotations

import numpy as np
import pytest

from _agreement import record_agreement
from ridelab.studies.seed000 import PAPER, run_seed000


@pytest.fixture(scope="module")
def study():
    return run_seed000("seed000-calibrated-half-car")


def test_table1_peak_frequencies(study):
    df = study.tables["table1"]
    pem = df[df["row"] == "PEM"]
    assert np.abs(pem["rel_diff"]).max() < 0.02
    record_agreement(
        "seed 000 Table 1: PSD peak frequencies",
        np.abs(pem["rel_diff"]).max(),
        0.02,
        "seed 000 Table 1 (calibrated preset)",
    )
    assert list(pem["ridelab"].round(2)) == [1.04, 1.30, 10.45, 10.70]


def test_table2_rms(study):
    df = study.tables["table2"]
    assert len(df) == 18
    assert np.abs(df["rel_diff"]).max() < 0.02
    record_agreement(
        "seed 000 Table 2: RMS responses",
        np.abs(df["rel_diff"]).max(),
        0.02,
        "seed 000 Table 2 (calibrated preset)",
    )


def test_table5_linear_weighted_rms(study):
    df = study.tables["table5"]
    lin = df[df["alpha"] == 1.0]
    assert np.abs(lin["rel_diff"]).max() < 0.02
    record_agreement(
        "seed 000 Table 5, linear: ISO-weighted RMS",
        np.abs(lin["rel_diff"]).max(),
        0.02,
        "seed 000 Table 5 (calibrated preset)",
    )
    np.testing.assert_allclose(lin["paper"], PAPER["table5"][1.0])


def test_equivalent_linearizations_converged(study):
    for alpha, el in study.nonlinear.items():
        assert el.converged, (alpha, el.message)
        assert study.histories[alpha]["epsilon"].iloc[-1] < 1e-4


def test_trend_weighted_rms_falls_with_alpha(study):
    """Table 5's claim: a_w falls monotonically as α falls, at every position."""
    df = study.tables["table5"]
    for pos in ("front suspension", "rear suspension", "centre of gravity"):
        aw = df[df["quantity"] == pos].set_index("alpha")["ridelab"]
        vals = [aw[a] for a in (1.0, 0.9, 0.7, 0.5)]
        assert all(np.diff(vals) < 0), (pos, vals)


def test_trend_body_peaks_fall(study):
    df = study.tables["table3"]
    for q in ("front body", "rear body"):
        pk = df[df["quantity"] == q].set_index("alpha")["ridelab"]
        assert pk[1.0] > pk[0.9] > pk[0.7] > pk[0.5]


def test_wheel_hop_peaks_shift_slightly(study):
    """The paper's wheel-hop peaks rise by ≤ 1.7 %; the standard Bouc–Wen spring softens at high
    frequency (k[α + (1−α)(−c_e)] < k), so ours fall, also slightly (< 3 %). Documented in the
    study notes and the report — not tuned."""
    df = study.tables["table3"]
    for q in ("front wheel", "rear wheel"):
        pk = df[df["quantity"] == q].set_index("alpha")["ridelab"]
        rel = pk / pk[1.0] - 1
        assert np.all(np.abs(rel) < 0.03)
        assert pk[0.5] < pk[1.0]
    assert any("wheel-hop peaks move down" in n for n in study.notes)


def test_tables_3_to_5_shown_beside_the_paper(study):
    for t in ("table3", "table4", "table5"):
        df = study.tables[t]
        assert {"ridelab", "paper", "rel_diff", "unit", "quantity"} <= set(df.columns)
        assert df["paper"].notna().all()


def test_ford_granada_tables_computed():
    s = run_seed000("ford-granada-half-car", alphas=(1.0, 0.7), speeds=(20.0,), n_f=3000)
    t2 = s.tables["table2"]
    assert len(t2) == 6 and t2["ridelab"].gt(0).all()
    # the reference's point: Granada geometry gives the wrong front/rear pattern
    ba = t2.set_index("quantity")["ridelab"]
    assert ba["BA front"] / ba["BA rear"] < 0.7
    assert s.summary()["preset"] == "ford-granada-half-car"
