"""rl.sensitivity(method="el"): gradients through the equivalent-linearization fixed point
against central finite differences of rl.equivalent_linearization(...).response.rms (the
iteration converged to 1e-13 at every point, so the difference carries no iteration noise),
and on a linear model against the PEM adjoint."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError

SPEED = 20.0
REL_STEP = 1e-4  # of the finite-difference oracle (truncation ~1e-8 relative here)


def _el_rms(model, road, f):
    el = rl.equivalent_linearization(model, road, speed=SPEED, f=f, options={"tol": 1e-13})
    return el.response.rms


def _check(model, road, f, outputs, parameters, agreement, label):
    s = rl.sensitivity(model, road, speed=SPEED, outputs=outputs, parameters=parameters,
                       method="el", f=f)  # fmt: skip
    r0 = _el_rms(model, road, f)
    worst = 0.0
    for o in outputs:
        assert s.rms[o] == pytest.approx(r0[o], rel=1e-10)  # achieved 1e-13
    for p in parameters:
        v = model.get(p)
        h = REL_STEP * abs(v)
        rp, rm = _el_rms(model.replace({p: v + h}), road, f), _el_rms(model.replace({p: v - h}),
                                                                        road, f)  # fmt: skip
        for o in outputs:
            fd = (rp[o] - rm[o]) / (2 * h)
            assert fd != 0.0
            err = abs(s.gradient[o][p] / fd - 1)
            worst = max(worst, err)
            # achieved ≤ 1.2e-7 (the oracle's own truncation and the EL tolerance)
            assert err <= 1e-5, (o, p, s.gradient[o][p], fd)
    agreement(label, worst, 1e-5, "central differences of rl.equivalent_linearization rms")
    # the adjoint variance partials against their finite differences: achieved ≤ 3.6e-8
    assert s.info["variance_partials_fd_vs_adjoint"] <= 1e-6
    return s


def test_polynomial_spring_and_damper(agreement):
    car = rl.preset("elantra-quarter-car-nl-spring")
    road = rl.road.iso8608("C")
    f = np.linspace(0.05, 60.0, 800)
    s = _check(car, road, f, ["body_acc", "sws", "dtl"], ["suspension.k1", "suspension_damper.c1"],
               agreement, "sensitivity el: nl-spring quarter car (k1, c1)")  # fmt: skip
    # the asymmetric spring has a mean stroke: the RMS includes it, and the fixed point moves it
    assert s.info["fixed_point_residual"] <= 1e-10
    assert s.method == "el" and s.routes["suspension.k1"] == "el-implicit"


@pytest.mark.filterwarnings("ignore:equivalent linearization of model:RuntimeWarning")
def test_bouc_wen_alpha_and_damper(agreement):
    car = rl.preset("ford-granada-half-car", alpha=0.7)
    road = rl.road.iso8608(gd_n0=5.07e-4, n_min=1e-2, n_max=10.0)
    f = np.linspace(0.05, 30.0, 600)
    s = _check(car, road, f, ["body_acc_cg", "sws_front"],
               ["front_suspension.alpha", "front_suspension.c"], agreement,
               "sensitivity el: Bouc-Wen half car (alpha, c)")  # fmt: skip
    # the Bouc-Wen α acts only through the equivalent coefficients: a nonzero gradient
    assert abs(s.gradient["body_acc_cg"]["front_suspension.alpha"]) > 0.1


def test_linear_model_equals_pem_adjoint():
    car = rl.preset("elantra-quarter-car")
    road = rl.road.iso8608("C", n_min=0.01, n_max=10.0)
    f = np.linspace(0.0, 40.0, 500)
    pars = ["suspension.k1", "suspension_damper.c1", "tyre.k"]
    el = rl.sensitivity(car, road, speed=SPEED, outputs=["body_acc", "sws"], parameters=pars,
                        method="el", f=f)  # fmt: skip
    pem = rl.sensitivity(car, road, speed=SPEED, outputs=["body_acc", "sws"], parameters=pars,
                         method="pem", f=f)  # fmt: skip
    for o in ("body_acc", "sws"):
        assert el.rms[o] == pytest.approx(pem.rms[o], rel=1e-11)
        for p in pars:
            # achieved ~1e-9 (finite differences of the update map vs the exact adjoint)
            assert el.gradient[o][p] == pytest.approx(pem.gradient[o][p], rel=1e-6), (o, p)


def test_el_needs_a_grid():
    car = rl.preset("elantra-quarter-car-nl-spring")
    with pytest.raises(ParameterError, match="method='el' needs a frequency grid"):
        rl.sensitivity(car, rl.road.iso8608("C"), speed=SPEED, outputs=["body_acc"],
                       parameters=["suspension.k1"], method="el")  # fmt: skip
