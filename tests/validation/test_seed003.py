"""Seed 003 (retracted; HNES half vehicle) against the paper: the bump at 1.1256 m/s, the
printed against the corrected stiffness, the HNES's effect, the SDOF impulse test."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.studies.seed003 import hnes_sdof, measures

BUMP = rl.road.bump(0.11, start=0.5, duration=0.25)


def _bump(**kw):
    car = rl.preset("hnes-half-vehicle", **kw)
    sim = rl.simulate(car, BUMP, speed=1.1256, duration=20.0, dt=1e-3)
    return measures(sim, car, 1.1256, t_index=20.0)


def test_bump_pitch_peak_0022_rad(agreement):
    m = _bump()
    assert m["pitch max"] == pytest.approx(0.022, rel=0.03)
    agreement("seed 003 bump pitch peak (corrected stiffness)", abs(m["pitch max"] / 0.022 - 1),
              0.03, "seed 003 Table 3")  # fmt: skip
    assert 0.032 <= m["chassis max"] <= 0.05  # Table 3, text and Fig 5 disagree among themselves


def test_printed_stiffness_halves_the_pitch_peak():
    assert _bump(printed_stiffness=True)["pitch max"] == pytest.approx(0.011, rel=0.05)


def test_hnes_barely_changes_the_vehicle():
    a, b = _bump(), _bump(hnes=False)
    assert abs(a["pitch max"] / b["pitch max"] - 1) < 0.01


def test_static_load_readings():
    m = _bump()
    printed = m["front F_dyn/F_stat peak (printed)"]
    physical = m["front F_dyn/F_stat peak (physical)"]
    # eq 38 as printed counts the whole chassis on each tyre: a smaller ratio
    assert physical > 1.3 * printed


def test_sdof_impulse_newmark_matches_dopri5():
    ground = rl.road.step(0.0, time=1.0)
    kw = dict(speed=1.0, duration=50.0, dt=0.01, initial_state={"primary.z_dot": 2.0})
    a = rl.simulate(hnes_sdof(), ground, integrator=rl.Newmark(), **kw)
    b = rl.simulate(hnes_sdof(), ground, integrator=rl.Dopri5(), **kw)
    assert np.max(np.abs(a["x1"])) == pytest.approx(np.max(np.abs(b["x1"])), rel=1e-3)
    assert a.state("primary.z_dot")[0] == 2.0
