"""``ridelab reproduce seed-002 --quick``: every file, a claims table with reasons."""

from __future__ import annotations

import json
import re

import pandas as pd
from typer.testing import CliRunner

from ridelab.cli.main import app


def test_reproduce_seed002_quick_writes_report_and_claims(tmp_path):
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
    verdicts = {"confirmed", "partly", "not reproduced", "caveat", "agrees", "disagrees"}
    assert set(claims["verdict"]) <= verdicts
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

    # C11 is decided from the fold curve's cusp, by a rule a perturbed number flips
    c11 = byid.loc["C11"]
    assert "cusp of the fold curve at A = " in c11["computed"]
    cusp = s["fold_curve"]["special_points"][0]["excitation.amplitude"]
    assert 0.1 < cusp < 0.3


def test_critical_amplitude_verdict_follows_the_number():
    from ridelab.studies.seed002 import critical_amplitude_verdict

    assert critical_amplitude_verdict(0.1697) == "confirmed"  # rounds to the paper's 0.2 m
    assert critical_amplitude_verdict(0.1497) == "not reproduced"
    assert critical_amplitude_verdict(0.2501) == "not reproduced"
    assert critical_amplitude_verdict(None) == "not reproduced"
