"""``ridelab reproduce seed-002 --quick``: every file, a claims table with reasons."""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from ridelab.cli.main import app


def test_reproduce_seed002_quick_writes_report_and_claims(tmp_path, monkeypatch):
    from ridelab.plot.studies import paper_values
    from ridelab.studies.report import Report

    drawn, figure = {}, Report.figure

    def capture(self, name, fig, caption):  # what each Figure draws from the paper
        drawn[name] = paper_values(fig)
        return figure(self, name, fig, caption)

    monkeypatch.setattr(Report, "figure", capture)
    res = CliRunner().invoke(app, ["reproduce", "seed-002", "--quick", "-o", str(tmp_path)])
    assert res.exit_code == 0, res.output
    for name in ("summary.json", "claims.csv", "natural_frequencies.csv", "report.html",
                 "frequency_response.csv", "initial_states.csv", "sweep_A0.2.nc",
                 "fig3_bifurcation.png", "fig4_5_initial_states.png",
                 "fig6_frequency_response.png", "fig7_amplitudes.png", "fig8_tyre_damping.png",
                 "fig9_tyre_damping_A0_1.png", "regime_map.png", "basins_4hz.png",
                 "liftoff.png", "hbm_branch.png", "hbm_branch.csv"):  # fmt: skip
        assert (tmp_path / name).stat().st_size > 50, name
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["mode"] == "quick" and "QUICK MODE" in s["notes"][0]
    claims = pd.read_csv(tmp_path / "claims.csv")
    from ridelab.studies.verdicts import STATUSES

    assert set(claims["verdict"]) <= set(STATUSES)  # one vocabulary
    assert claims["reason"].notna().sum() >= len(claims) - 1
    byid = claims.set_index("id")
    assert byid.loc["C1", "verdict"] == "confirmed"  # natural frequencies
    assert byid.loc["C4", "verdict"] == "confirmed"  # the printed period-1 state
    assert byid.loc["C3", "verdict"] == "not reproduced"  # no coexistence at 4 Hz
    html = (tmp_path / "report.html").read_text()
    assert "Claims of the paper" in html and "Second-method checks" in html
    assert html.count("data:image/png;base64,") == 10  # every figure embedded
    assert not re.findall(r"<td>\s*nan\s*</td>", html, flags=re.I)
    assert s["checks"] and s["claims_count"]["confirmed"] >= 2
    # the report counts the same claims, with the same statuses, as claims.csv and stdout
    assert sum(s["claims_count"].values()) == len(claims)
    for st in STATUSES:
        assert s["claims_count"][st] == int((claims["verdict"] == st).sum())
        n = int((claims["verdict"] == st).sum())
        if n:
            assert f"{st} {n}" in res.output or f"{n} {st}" in res.output
    # the jump claims from the harmonic-balance folds and the two sweep directions: at
    # A = 0.1 m the branch has no fold and the directions agree (independently of the sweep's
    # grid), at 0.2 m the fold pair exists; the 9–16 Hz peak grows ~2.5× for 1.5× amplitude
    assert byid.loc["C9", "verdict"] == "confirmed"
    assert byid.loc["C7", "verdict"] in ("partly", "confirmed")
    assert byid.loc["C10", "verdict"] == "partly"
    assert byid.loc["C11", "verdict"] == "confirmed"
    # every verdict of the run is its rule applied to the run's numbers, and a number moves it
    from ridelab.studies.seed002_claims import RULES
    from ridelab.studies.verdicts import flips

    ids = [c["claim"].split(":")[0] for c in s["claims"]]
    assert ids == list(RULES) == list(byid.index)  # the report holds every claim of the CSV
    for cid, c in zip(ids, s["claims"], strict=True):
        assert RULES[cid](c["numbers"]) == c["status"] == byid.loc[cid, "verdict"], cid
        assert flips(RULES[cid], c["numbers"]), f"{cid}: typed"

    # C11 is decided from the fold curve's cusp, by a rule a perturbed number flips
    c11 = byid.loc["C11"]
    assert "cusp of the fold curve at A = " in c11["computed"]
    cusp = s["fold_curve"]["special_points"][0]["excitation.amplitude"]
    assert 0.1 < cusp < 0.3
    _check_paper_on_figures(drawn)
    # C16 from the folds and the two directions: bracketed NS point; a fold pair narrower
    # than the grid step holds no sweep value (partly), else the directions differ (confirmed)
    n16 = s["claims"][ids.index("C16")]["numbers"]
    assert set(n16) == {"ns_in_bracket", "grid_in_folds", "fb_in_folds"}  # no jump detector
    if n16["ns_in_bracket"] and n16["grid_in_folds"] == 0:
        assert byid.loc["C16", "verdict"] == "partly"
    assert "steep" not in byid.loc["C16", "computed"]


def _check_paper_on_figures(drawn):
    """Each figure with a counterpart in the paper draws the paper's printed values."""
    from ridelab.plot.studies import period_colors
    from ridelab.studies import seed002 as S
    from ridelab.studies.seed002_claims import PAPER

    qp = sorted([PAPER["qp_below_forward_hz"], PAPER["qp_below_backward_hz"]])
    for name in ("fig3_bifurcation", "fig6_frequency_response", "hbm_branch"):
        vals = drawn[name][S.QP_LABEL]
        assert len(vals) >= 2 and np.allclose(np.unique(vals), qp), name
    for name in ("fig3_bifurcation", "fig6_frequency_response", "regime_map"):
        assert np.allclose(np.unique(drawn[name][S.CHAOS_LABEL]), PAPER["chaos_band_hz"]), name
    for name in ("fig6_frequency_response", "fig7_amplitudes", "fig8_tyre_damping",
                 "fig9_tyre_damping_A0_1"):  # fmt: skip
        assert np.allclose(np.unique(drawn[name][S.F1_LABEL]),
                           PAPER["natural_frequencies_hz"][0]), name
    assert np.allclose(drawn["regime_map"]["paper: critical amplitude ≈ 0.2 m"], 0.2)
    states = sorted([PAPER["initial_state_qp"][1], PAPER["initial_state_p1"][1]])  # ẋ2
    assert np.allclose(sorted(drawn["basins_4hz"][S.STATES_LABEL]), states)
    assert np.allclose(sorted(drawn["fig4_5_initial_states"][S.STATES_LABEL]), states)
    # every period up to the map's maximum has its own colour (4 and 14 do not share one)
    colors = period_colors(20)
    periods = [colors[f"period-{k}"] for k in range(1, 21)]
    assert len(set(periods)) == 20 and colors["period-4"] != colors["period-14"]
    assert not set(periods) & {colors["quasi-periodic"], colors["chaotic"], colors["diverged"]}


def test_critical_amplitude_verdict_follows_the_number():
    from ridelab.studies.seed002 import critical_amplitude_verdict

    assert critical_amplitude_verdict(0.1697) == "confirmed"  # rounds to the paper's 0.2 m
    assert critical_amplitude_verdict(0.1497) == "not reproduced"
    assert critical_amplitude_verdict(0.2501) == "not reproduced"
    assert critical_amplitude_verdict(None) == "not reproduced"
