"""Bifurcation curves drawn over a regime map (``RegimeMapResult.plot(curves=...)``,
``regime_map(..., curves=...)``): the plotted lines are the curve's values in the map's axes
(either order of the two parameters), the cusp marker sits at the cusp of the one-harmonic
amplitude equation of the Duffing oscillator (scipy's root finder, as in
``test_fold_curves``), the axes are labelled in words, and a curve in other parameters is a
``ParameterError`` naming both pairs."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from scipy.optimize import root

import ridelab as rl
from ridelab.errors import ParameterError, ParameterTypeError
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.nonlinear import regime_map
from ridelab.results import RegimeMapResult

matplotlib.use("Agg")

C, GAMMA, F0 = 0.05, 0.1, 0.18
P, A = "excitation.frequency_hz", "excitation.amplitude"
TWO_PI = 2 * np.pi
OPTS = {"transient_periods": 20, "record_periods": 4, "lyapunov": False}


def _force(F):
    return rl.HarmonicForce(at("mass"), F, np.pi / 2)


@pytest.fixture(scope="module")
def duffing():
    return forced_oscillator("duffing", mass=1.0, k1=1.0, k3=GAMMA, c=C)


@pytest.fixture(scope="module")
def branch(duffing):
    return rl.continuation(duffing, P, 0.8 / TWO_PI, 1.6 / TWO_PI, excitation=_force(F0),
                           harmonics=1, options={"hill": False})  # fmt: skip


@pytest.fixture(scope="module")
def curve(branch):
    fold = next(b for b in branch.bifurcations if b.kind == "fold")
    return rl.nonlinear.continue_bifurcation(fold, A, F0, 0.01)


def _map(x_parameter, x, y_parameter, y, curves=()):
    """A regime map result over the grid (period-1 below 0.1 N, period-2 above: the overlay
    does not depend on the cells; ``regime_map`` itself is tested in test_basins_maps)."""
    xs, ys = np.asarray(x, float), np.asarray(y, float)
    yy = ys[:, None] if y_parameter == A else xs[None, :]
    code = np.where(np.broadcast_to(yy, (ys.size, xs.size)) > 0.1, 2, 1)[None]
    z = np.zeros(code.shape)
    unit = {P: "Hz", A: "N"}
    return RegimeMapResult(
        x_parameter=x_parameter, y_parameter=y_parameter, x_unit=unit[x_parameter],
        y_unit=unit[y_parameter], x=xs, y=ys, directions=("forward",), regime_code=code,
        lle=z, equivalent_rms={"mass.z": z}, mean={"mass.z": z}, outputs=("disp",),
        state_names=("mass.z", "mass.z_dot"), units={"mass.z": "m"}, model_name="duffing",
        excitation="harmonic force at mass", curves=curves)  # fmt: skip


@pytest.fixture(scope="module")
def rmap(curve):
    return _map(P, np.linspace(0.8, 1.6, 9) / TWO_PI, A, np.linspace(0.01, 0.3, 8), [curve])


def _cusp_oracle():
    """``(f Hz, F N)`` of ``G = G_X = G_XX = 0`` (the one-harmonic amplitude equation)."""

    def eqs(z):
        X, w, F = z
        s = 1 - w * w + 0.75 * GAMMA * X
        return [X * (s * s + (C * w) ** 2) - F * F, s * s + (C * w) ** 2 + 1.5 * GAMMA * X * s,
                3.0 * GAMMA * s + 2 * X * (0.75 * GAMMA) ** 2]  # fmt: skip

    sol = root(eqs, [0.8, 1.05, 0.05], tol=1e-15)
    assert np.max(np.abs(sol.fun)) < 1e-14
    return sol.x[1] / TWO_PI, sol.x[2]


def _line(ax, label):
    (ln,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)


def test_stored_curve_is_drawn_in_the_map_axes_with_its_cusp(rmap, curve):
    assert rmap.curves == (curve,)
    fig = rmap.plot()
    ax = fig.axes[0]
    x, y = _line(ax, "fold curve")
    np.testing.assert_array_equal(x, curve.values[P])
    np.testing.assert_array_equal(y, curve.values[A])
    cx, cy = _line(ax, "cusp")
    f_c, F_c = _cusp_oracle()
    # measured: 3.4e-11 Hz and 2.1e-10 N from the amplitude equation's cusp
    assert cx[0] == pytest.approx(f_c, abs=1e-9) and cy[0] == pytest.approx(F_c, abs=1e-9)
    assert ax.get_xlabel() == "forcing frequency [Hz]"
    assert ax.get_ylabel() == "force amplitude [N]"
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "fold curve" in texts and "cusp" in texts
    # the regimes stay in the same legend, and the map's extent is kept
    assert "period-1" in texts and "period-2" in texts
    assert ax.get_xlim()[0] < rmap.x[0] and ax.get_xlim()[1] > rmap.x[-1]
    matplotlib.pyplot.close("all")


def test_curve_on_a_map_with_the_axes_swapped_is_mirrored(curve):
    """A map with the amplitude along the rows (x) and the frequency over them (y): the
    curve's amplitude is drawn on x."""
    swapped = _map(A, np.linspace(0.01, 0.3, 8), P, np.linspace(0.8, 1.6, 9) / TWO_PI)
    assert swapped.curves == ()
    fig = swapped.plot(curves=curve)
    ax = fig.axes[0]
    x, y = _line(ax, "fold curve")
    np.testing.assert_array_equal(x, curve.values[A])
    np.testing.assert_array_equal(y, curve.values[P])
    cx, cy = _line(ax, "cusp")
    f_c, F_c = _cusp_oracle()
    assert cx[0] == pytest.approx(F_c, abs=1e-9) and cy[0] == pytest.approx(f_c, abs=1e-9)
    assert ax.get_xlabel() == "force amplitude [N]"
    assert ax.get_ylabel() == "forcing frequency [Hz]"
    matplotlib.pyplot.close("all")


def test_two_curves_and_a_given_axes(rmap, branch, curve):
    other = rl.nonlinear.continue_bifurcation(
        [b for b in branch.bifurcations if b.kind == "fold"][1], A, F0, 0.3)
    fig, ax = matplotlib.pyplot.subplots()
    assert rmap.plot(ax=ax, curves=[other]) is fig
    x1, _ = _line(ax, "fold curve 1")
    x2, y2 = _line(ax, "fold curve 2")
    np.testing.assert_array_equal(x1, curve.values[P])
    np.testing.assert_array_equal(x2, other.values[P])
    np.testing.assert_array_equal(y2, other.values[A])
    matplotlib.pyplot.close("all")


def test_curve_in_other_parameters_is_refused_naming_both(duffing, rmap, branch):
    fold = next(b for b in branch.bifurcations if b.kind == "fold")
    k3 = rl.nonlinear.continue_bifurcation(fold, "spring.k3", GAMMA, 0.12,
                                           step={"max_points": 3})  # fmt: skip
    with pytest.raises(ParameterError, match=r"'excitation.frequency_hz', 'spring.k3'.*"
                                             r"'excitation.amplitude' \(y\)"):  # fmt: skip
        rmap.plot(curves=[k3])
    # regime_map checks before any row is computed
    with pytest.raises(ParameterError, match="spring.k3"):
        regime_map(duffing, {P: [0.2], A: [0.1]}, excitation=_force(F0), options=OPTS,
                   curves=k3)  # fmt: skip
    with pytest.raises(ParameterTypeError, match="curves"):
        rmap.plot(curves=[1.0])
    with pytest.raises(ParameterError, match="spring.k3"):
        _map(P, [0.2], A, [0.1], curves=(k3,))
    matplotlib.pyplot.close("all")
