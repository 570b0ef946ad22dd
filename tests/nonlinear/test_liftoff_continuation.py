"""Continuation through contact: the hardening quarter car whose tyre leaves the road at a
1 cm road (issue 18, part 5).

The tyre force ``max(0, −(kδ + cδ̇))`` jumps by ``c·δ̇`` at touchdown, so the AFT residual of
harmonic balance jumps where a sample crosses the contact surface and its Jacobian (and the
tangent) jump with it. Near the grazing fold, where the Jacobian is nearly singular, the
tangent turns by up to 80° between points 1e-6 apart and the discrete branch has gaps with no
root on one side: the old step control halved the step to its minimum and stopped ("step size
underflow"). The oracles here are independent of harmonic balance: the jumps of forward
time-domain sweeps (RK4, ``rl.sweep_response``) and the shooting continuation of the same
branch (the kernel's RK4 period map and monodromy, ``method="shooting"``).
"""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.nonlinear.bifurcation import cancel_pairs
from ridelab.results.orbit import Bifurcation

A = 0.01  # road amplitude, m (the tyre lifts off near the body resonance)
CAR = rl.preset("bifurcation-quarter-car").replace(
    # seed 002's quarter car made hardening (ks3 > 0), lightly damped, with tyre lift-off
    {"suspension.k3": 3e7, "suspension_damper.c1": 400.0, "suspension_damper.c3": 0.0,
     "tyre.k_cubic": 0.0, "tyre.lift_off": True}  # fmt: skip
)
FAST = {"hill": False}  # Floquet stability only (Hill's is a second opinion, not needed here)


@pytest.fixture(scope="module")
def sweep_jump():
    """The forward sweep's jump-down bracket (Hz) over 3.0–3.3 Hz in 0.01 Hz steps (from rest
    at 3 Hz: on the resonant branch)."""
    sw = rl.sweep_response(CAR, "excitation.frequency_hz", np.linspace(3.0, 3.3, 31),
                           amplitude=A, direction="forward", outputs=["sws"],
                           options={"lyapunov": False})  # fmt: skip
    jumps = [j for j in sw.jumps if j.quantity == "sws" and j.measure == "equivalent_rms"]
    assert len(jumps) == 1 and jumps[0].relative_size > 0.3
    return sorted((jumps[0].value_before, jumps[0].value_after))


def test_kink_handling_passes_the_grazing_fold_cheaply(sweep_jump):
    # H = 8: the old step control stops before the fold ...
    old = rl.continuation(CAR, "excitation.frequency_hz", 3.0, 3.4, amplitude=A, harmonics=8,
                          step={"kinks": "stop"}, options={**FAST, "handover": "none"})
    assert old.termination == "step size underflow" and old.values[-1] < sweep_jump[0]
    assert old.folds() == [] and old.kinks == () and old.handovers == ()
    # ... the default goes round it (HB hands over to shooting at 3.24 Hz) and back out of
    # the range on the branch beyond the fold
    br = rl.continuation(CAR, "excitation.frequency_hz", 3.0, 3.4, amplitude=A, harmonics=8,
                         options=FAST)  # fmt: skip
    assert br.termination == "left the range" and br.values[-1] < 3.0
    assert all(s == "converged" for s in br.status)
    (fold,) = br.folds()
    assert sweep_jump[0] <= fold <= sweep_jump[1]  # 3.27366 in [3.27, 3.28]
    # what it did is on the branch: each stretch followed by shooting and its reason
    assert br.handovers or br.kinks
    for h in br.handovers:
        assert h.method == "shooting" and "step size underflow" in h.reason
        assert h.start == br.values[h.first] and h.stop == br.values[h.last]
        assert np.isnan(br.stability_disagreement[h.first + 1 : h.last + 1]).all()
    assert len(br.warnings) >= len(br.handovers)
    assert br.summary()["handovers"] == [
        {"start": h.start, "stop": h.stop, "method": "shooting"} for h in br.handovers]


@pytest.mark.slow
def test_default_hb_fold_at_grazing_equals_shooting_and_the_sweep_jump(sweep_jump):
    # H = 16 (the setting): harmonic balance itself steps over the corners (secant
    # through each kink, bridging the gaps), with no hand-over needed here
    br = rl.continuation(CAR, "excitation.frequency_hz", 3.0, 3.4, amplitude=A, harmonics=16,
                         options=FAST)  # fmt: skip
    sh = rl.continuation(CAR, "excitation.frequency_hz", 3.0, 3.4, amplitude=A, harmonics=16,
                         method="shooting", options=FAST)  # fmt: skip
    (f_hb,) = br.folds()
    (f_sh,) = sh.folds()
    assert br.kinks and all(k.method == "harmonic-balance" for k in br.kinks)
    assert max(k.residual for k in br.kinks) <= 1e-6
    for f in (f_hb, f_sh):
        assert sweep_jump[0] <= f <= sweep_jump[1]
    # achieved 4.1e-6 Hz (HB H = 16 against RK4 shooting with 2200 steps per period)
    assert abs(f_hb - f_sh) < 4e-5, (f_hb, f_sh)


def _bif(kind, value, s):
    z = np.zeros(1)
    return Bifurcation(kind=kind, value=value, index=int(s), arclength=float(s), state=z,
                       coefficients=z, multipliers=z, hill_multipliers=z, critical=1.0,
                       located_by="bisection", converged=True, residual=0.0)  # fmt: skip


def test_close_pairs_are_cancelled_and_others_kept():
    bifs = [_bif("neimark-sacker", 2.5, 1), _bif("neimark-sacker", 2.50003, 2),
            _bif("fold", 2.4, 3), _bif("neimark-sacker", 2.3, 4),
            _bif("neimark-sacker", 2.2, 5)]  # fmt: skip
    kept, gone = cancel_pairs(bifs, 1e-4)
    assert [b.value for b in gone] == [2.5, 2.50003]
    assert [b.value for b in kept] == [2.4, 2.3, 2.2]
    kept, gone = cancel_pairs(bifs, 0.0)
    assert gone == [] and len(kept) == 5


@pytest.mark.slow
def test_default_continuation_reaches_20_hz_with_the_folds_of_shooting_and_the_sweeps():
    # the case: 1 → 20 Hz, H = 16 (stopped at 3.25 Hz with "step size underflow")
    br = rl.continuation(CAR, "excitation.frequency_hz", 1.0, 20.0, amplitude=A, harmonics=16,
                         options=FAST)  # fmt: skip
    assert br.termination == "reached stop" and br.values[-1] == 20.0
    assert all(s == "converged" for s in br.status)
    sh = rl.continuation(CAR, "excitation.frequency_hz", 1.0, 20.0, amplitude=A, harmonics=16,
                         method="shooting", options=FAST)  # fmt: skip
    assert sh.termination == "reached stop"
    # folds next to a bridged gap of the HB branch are flagged in the warnings (2.3751 Hz
    # here: no shooting fold there); every other fold is one of shooting's
    flagged = [b.value for b in br.bifurcations if b.kind == "fold"
               and any(f"fold at {b.value:.8g}" in w for w in br.warnings)]  # fmt: skip
    folds = sorted(f for f in br.folds() if f not in flagged)
    assert len(flagged) <= 1 and len(folds) == len(sh.folds()) == 4
    err = np.abs(np.array(folds) - np.sort(sh.folds()))
    # achieved 5e-6 Hz (HB, grazing fold), 4.7e-5 Hz (lower fold: both by shooting, whose
    # discrete branch zigzags over ~2e-4 Hz there), < 1e-7 Hz (wheel-hop folds 16.2 / 17.4)
    assert err.max() < 3e-4, (folds, sh.folds())
    # each fold lies inside a jump of a time-domain sweep: the forward sweep jumps down at
    # the folds where the branch turns back (3.27, 17.43), the backward one up (1.88, 16.21)
    sw = rl.sweep_response(CAR, "excitation.frequency_hz", np.round(np.arange(1.5, 20.0, 0.01), 10),
                           amplitude=A, direction="both", outputs=["sws"],
                           options={"lyapunov": False})  # fmt: skip
    brackets = [sorted((j.value_before, j.value_after)) for j in sw.jumps
                if j.quantity == "sws" and j.measure == "equivalent_rms"]  # fmt: skip
    for f in folds:
        assert any(lo <= f <= hi for lo, hi in brackets), (f, brackets)
    # no Neimark–Sacker pair is left within the cancelling distance; the cancelled pairs
    # (2.37524 / 2.37525 Hz) are listed and warned about
    within = 1e-4 * 19.0
    ns = sorted(b.value for b in br.bifurcations if b.kind == "neimark-sacker")
    assert all(b - a > within for a, b in zip(ns[:-1], ns[1:], strict=True))
    gone = [b for b in br.cancelled if b.kind == "neimark-sacker"]
    assert len(gone) % 2 == 0 and all(
        abs(a.value - b.value) <= within for a, b in zip(gone[::2], gone[1::2], strict=True))
    assert any("neimark-sacker pair" in w for w in br.warnings) == bool(gone)
