"""The papers on the figures of seeds 000 and 001: each figure with a counterpart in the paper
draws the paper's printed values (read back from the matplotlib artists), labelled as the
paper's beside ridelab's curves."""

from __future__ import annotations

import numpy as np
import pytest

from ridelab.studies import seed000, seed001


@pytest.fixture(scope="module")
def seed000_figures(report_figures):
    return report_figures(seed000.build_report, seed000.run_seed000())[1]


def test_seed000_psd_figures_draw_the_papers_peak_frequencies(seed000_figures):
    fig2 = seed000_figures["figure2"]
    assert np.allclose(sorted(fig2["paper Table 1: peak frequencies"]),
                       sorted(seed000.PAPER["table1"]["PEM"]))
    fig3 = seed000_figures["figure3"]
    alphas = [k for k in seed000.PAPER["table3"]]
    assert len(fig3) == len(alphas)
    for a in alphas:
        drawn = fig3[f"paper Table 3, α = {a:g}: peak frequencies"]
        assert np.allclose(sorted(drawn), sorted(seed000.PAPER["table3"][a]))
    assert not seed000_figures["convergence"]  # the paper has no such figure


@pytest.fixture(scope="module")
def seed001_built(report_figures):
    study = seed001.run_seed001(quick=True, n=2, duration=10.0)
    return study, report_figures(seed001.build_report, study)


def test_seed001_psds_span_the_road_band_the_paper_prints(seed001_built):
    study, (rep, figs) = seed001_built
    lo, hi, label = seed001.road_band(study.settings)
    # 0.011–2.83 cycles/m (the paper's two-slope road) at 20 m/s
    assert (lo, hi) == pytest.approx((0.011 * 20.0, 2.83 * 20.0))
    drawn = figs["active_psd"][label]
    assert np.allclose(drawn, np.tile([lo, hi], len(seed001.PSD_OUTPUTS)))
    assert "variants_history" in rep.figures and not figs["variants_history"]
