"""Harmonic-balance building blocks against independent computations, and the error policy of
harmonic_balance / continuation / shooting."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import (
    ConvergenceError,
    ParameterError,
    ParameterTypeError,
    RidelabError,
    UnknownParameterError,
)
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.nonlinear import StepControl
from ridelab.nonlinear.aft import (
    AFTSystem,
    Forcing,
    check_harmonics,
    default_n_time,
    embed,
    fourier_basis,
    resample,
)
from ridelab.nonlinear.forcing import HarmonicForce

DUFF = forced_oscillator("duffing", k1=1.0, k3=0.1, c=0.05)
FORCE = HarmonicForce(at("mass"), 0.18, np.pi / 2)
F0 = 1.0 / (2 * np.pi)


def test_fourier_basis_synthesis_analysis_and_derivative():
    H, N = 5, 23
    b = fourier_basis(H, N)
    np.testing.assert_allclose(b.P @ b.G, np.eye(2 * H + 1), atol=1e-13)
    rng = np.random.default_rng(1)
    C = rng.normal(size=(2 * H + 1, 3))
    th = b.theta
    # d/dθ of Σ a_h cos hθ + b_h sin hθ, term by term
    d = sum(h * (-C[2 * h - 1] * np.sin(h * th)[:, None] + C[2 * h] * np.cos(h * th)[:, None])
            for h in range(1, H + 1))  # fmt: skip
    np.testing.assert_allclose(b.G @ (b.D @ C), d, atol=1e-12)
    assert list(b.index[:5]) == [0, 1, 1, 2, 2]


def test_galerkin_matrix_is_the_projected_product():
    b = fourier_basis(4, 19)
    rng = np.random.default_rng(2)
    J = rng.normal(size=(19, 3, 3))
    C = rng.normal(size=(9, 3))
    # (P (J(t) x(t)))  computed sample by sample
    direct = b.P @ np.einsum("tij,tj->ti", J, b.G @ C)
    np.testing.assert_allclose((b.galerkin(J) @ C.ravel()).reshape(9, 3), direct, atol=1e-12)


def test_default_samples_and_resampling():
    assert [default_n_time(h) for h in (1, 5, 8, 16, 32)] == [8, 32, 64, 128, 256]
    assert all(default_n_time(h) > 4 * h for h in range(1, 70))
    C = np.arange(15.0).reshape(5, 3)  # H = 2
    assert resample(C, 4).shape == (9, 3) and np.all(resample(C, 4)[5:] == 0)
    E = embed(C, 2)
    assert E.shape == (9, 3)
    np.testing.assert_array_equal(E[[0, 3, 4, 7, 8]], C)


def test_hb_residual_vanishes_on_the_linear_closed_form():
    # x'' + c x' + x = F cos ωt: x = Re(F e^{iωt} / (1 − ω² + icω)), exactly one harmonic
    lin = forced_oscillator("lin", k1=1.0, c=0.3)
    w = 1.3
    system = rl.assemble(lin)
    X = 0.18 / (1 - w**2 + 1j * 0.3 * w)
    C = np.zeros((7, 2))
    C[1] = [X.real, (1j * w * X).real]  # cos coefficients of x and x'
    C[2] = [-X.imag, -(1j * w * X).imag]
    aft = AFTSystem(Forcing(system, FORCE, w / (2 * np.pi)), fourier_basis(3, 16))
    R, ok = aft.residual(C)
    assert ok and aft.relative(R, C) < 1e-14
    orb = rl.harmonic_balance(lin, w / (2 * np.pi), excitation=FORCE, harmonics=3)
    np.testing.assert_allclose(orb.coefficients, C, atol=2e-11)  # Newton to tol 1e-10: 4e-12


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"harmonics": 0}, r"harmonics = 0: must be an int >= 1"),
        ({"harmonics": 4, "options": {"n_time": 8}}, r"n_time = 8: must be > 2·harmonics = 8"),
        ({"harmonics": 2.5}, r"harmonics = 2\.5 \(float\): expected an int"),
    ],
)
def test_bad_harmonics_and_samples_name_the_value_and_rule(kwargs, match):
    with pytest.raises((ParameterError, ParameterTypeError), match=match):
        rl.harmonic_balance(DUFF, F0, excitation=FORCE, **kwargs)
    with pytest.raises((ParameterError, ParameterTypeError), match=match):
        rl.continuation(DUFF, "excitation.frequency_hz", 0.1, 0.2, excitation=FORCE, **kwargs)


def test_check_harmonics_accepts_the_boundary():
    assert check_harmonics(4, 9) == (4, 9)
    assert check_harmonics(3, None) == (3, 16)


def test_continuation_errors_name_the_thing_its_value_and_the_rule():
    with pytest.raises(ParameterError, match=r"stop = 0\.2: must differ from start = 0\.2"):
        rl.continuation(DUFF, "excitation.frequency_hz", 0.2, 0.2, excitation=FORCE)
    with pytest.raises(UnknownParameterError, match=r"'spring\.kk'.*has no parameter 'kk'"):
        rl.continuation(DUFF, "spring.kk", 1.0, 2.0, excitation=FORCE, frequency_hz=F0)
    with pytest.raises(UnknownParameterError, match=r"no body or element 'sprung'"):
        rl.continuation(DUFF, "sprung.k1", 1.0, 2.0, excitation=FORCE, frequency_hz=F0)
    with pytest.raises(UnknownParameterError, match=r"'excitation\.phase'"):
        rl.continuation(DUFF, "excitation.phase", 0.0, 1.0, excitation=FORCE, frequency_hz=F0)
    with pytest.raises(ParameterError, match=r"start = -0\.1: frequencies must be > 0 Hz"):
        rl.continuation(DUFF, "excitation.frequency_hz", -0.1, 0.2, excitation=FORCE)
    with pytest.raises(ParameterTypeError, match=r"frequency_hz = None"):
        rl.continuation(DUFF, "spring.k3", 0.1, 0.2, excitation=FORCE)
    with pytest.raises(ParameterError, match=r"method = 'collocation'"):
        rl.continuation(DUFF, "excitation.frequency_hz", 0.1, 0.2, excitation=FORCE,
                        method="collocation")  # fmt: skip
    with pytest.raises(ValueError, match=r"minimum <= initial <= maximum"):
        StepControl(initial=1.0, maximum=0.5)
    with pytest.raises(ValueError, match=r"minimum <= initial <= maximum"):
        rl.continuation(DUFF, "excitation.frequency_hz", 0.1, 0.2, excitation=FORCE,
                        step={"initial": 0.1})  # fmt: skip
    with pytest.raises(ValueError, match=r"bogus"):
        rl.continuation(DUFF, "excitation.frequency_hz", 0.1, 0.2, excitation=FORCE,
                        step={"bogus": 0.1})  # fmt: skip
    with pytest.raises(ParameterTypeError, match=r"step = 0\.1 \(float\): .*StepControl"):
        rl.continuation(DUFF, "excitation.frequency_hz", 0.1, 0.2, excitation=FORCE, step=0.1)
    with pytest.raises(ParameterTypeError, match=r"options = .*HBOptions"):
        rl.harmonic_balance(DUFF, F0, excitation=FORCE, options=[("tol", 1e-9)])
    with pytest.raises(ValueError, match=r"locate_folds"):
        rl.continuation(DUFF, "excitation.frequency_hz", 0.1, 0.2, excitation=FORCE,
                        options={"locate_folds": "secant"})  # fmt: skip
    with pytest.raises(ParameterError, match=r"frequency_hz = 0\.0: must be finite and > 0"):
        rl.harmonic_balance(DUFF, 0.0, excitation=FORCE)
    with pytest.raises(ParameterTypeError, match=r"amplitude = None"):
        rl.harmonic_balance(DUFF, F0)


def test_a_point_that_fails_is_kept_with_its_status_and_residual():
    # steps far too large for two Newton iterations: the corrector fails, the step cannot be
    # halved below the minimum, the last iterate is reported, not accepted
    step = StepControl(initial=0.5, minimum=0.2, maximum=0.5, max_iter=2, tol=1e-12)
    br = rl.continuation(DUFF, "excitation.frequency_hz", 0.8 * F0, 1.6 * F0, excitation=FORCE,
                         harmonics=5, step=step)  # fmt: skip
    assert br.termination == "step size underflow"
    assert br.status[-1] == "not-converged" and not br.converged[-1]
    assert br.residual[-1] > 1e-12 and np.all(br.residual[:-1] <= 1e-12)
    assert not br.stable[-1]
    assert br.summary()["not_converged_points"] == 1


def test_single_point_non_convergence_raises_or_reports():
    with pytest.raises(ConvergenceError, match=r"did not reach the relative residual"):
        rl.harmonic_balance(DUFF, F0, excitation=FORCE, harmonics=5,
                            options={"max_iter": 1, "tol": 1e-18})  # fmt: skip
    orb = rl.harmonic_balance(DUFF, F0, excitation=FORCE, harmonics=5,
                              options=rl.nonlinear.HBOptions(max_iter=1, tol=1e-18),
                              raise_on_failure=False)  # fmt: skip
    assert not orb.converged and orb.residual > 1e-18


def test_errors_are_ridelab_errors_subclassing_builtins():
    with pytest.raises(RidelabError):
        rl.continuation(DUFF, "excitation.frequency_hz", 0.2, 0.2, excitation=FORCE)
    with pytest.raises(ValueError):
        rl.continuation(DUFF, "excitation.frequency_hz", 0.2, 0.2, excitation=FORCE)


def test_amplitude_and_model_path_continuation_reach_the_same_orbit():
    # a branch in the force amplitude and one in the cubic stiffness end at the same model
    f = 1.0 * F0
    a = rl.continuation(DUFF, "excitation.amplitude", 0.05, 0.18, frequency_hz=f,
                        excitation=FORCE, harmonics=7)  # fmt: skip
    k = rl.continuation(forced_oscillator("duffing", k1=1.0, k3=0.3, c=0.05), "spring.k3",
                        0.3, 0.1, frequency_hz=f, excitation=FORCE, harmonics=7)  # fmt: skip
    assert a.parameter_unit == "N" and k.parameter_unit == "N/m^3"
    assert a.termination == k.termination == "reached stop"
    np.testing.assert_allclose(a.coefficients[-1], k.coefficients[-1], atol=1e-10)
    direct = rl.harmonic_balance(DUFF, f, excitation=FORCE, harmonics=7)
    np.testing.assert_allclose(a.coefficients[-1], direct.coefficients, atol=1e-10)


def test_subharmonic_orbit_of_a_period_one_response_is_the_embedded_orbit():
    one = rl.harmonic_balance(DUFF, F0, excitation=FORCE, harmonics=7)
    two = rl.harmonic_balance(DUFF, F0, excitation=FORCE, harmonics=14, subharmonic=2,
                              initial_guess=one)  # fmt: skip
    assert two.period == pytest.approx(2 / F0)
    np.testing.assert_allclose(two.coefficients, embed(one.coefficients, 2), atol=1e-10)
    # multipliers over two forcing periods are the squares
    np.testing.assert_allclose(np.sort_complex(two.floquet_multipliers),
                               np.sort_complex(one.floquet_multipliers**2), atol=1e-9)  # fmt: skip


def test_a_branch_back_on_an_earlier_point_is_a_closed_loop():
    import importlib
    from types import SimpleNamespace

    C = importlib.import_module("ridelab.nonlinear.engine")
    eng = C.Engine.__new__(C.Engine)
    eng.step, eng.su, eng.sp = StepControl(), np.ones(1), 1.0

    def pt(a):  # a point on the unit circle in (u, p)
        return C.Point(z=None, t=None, s=a, det_sign=1.0, logdet=0.0,
                        data=SimpleNamespace(u=np.array([np.cos(a)]), p=np.sin(a)))  # fmt: skip

    th = np.linspace(0.0, 2 * np.pi * 1.02, 80)  # once round and a little more
    pts = [pt(a) for a in th]
    ds = th[1] - th[0]
    first_lap = next(i for i in range(5, len(pts)) if eng.closed(pts[: i + 1], ds))
    assert th[first_lap] == pytest.approx(2 * np.pi, abs=ds)
    # going back along the same curve is not a loop
    back = pts[:40] + [pt(a) for a in th[38::-1]]
    assert not any(eng.closed(back[: i + 1], ds) for i in range(5, len(back)))


def test_continuation_reports_progress_events_and_takes_option_dicts():
    from ridelab.progress import ProgressEvent

    events = []
    br = rl.continuation(DUFF, "excitation.frequency_hz", 0.8 * F0, 1.6 * F0, excitation=FORCE,
                         harmonics=5, step={"maximum": 0.08}, options={"hill": False},
                         progress=events.append)  # fmt: skip
    assert all(isinstance(e, ProgressEvent) for e in events)
    assert len(events) == len(br) - 1  # one event per point after the start
    assert {e.task for e in events} == {"continuation"} and events[0].unit == "Hz"
    assert events[-1].total == pytest.approx(0.8 * F0)
    assert events[-1].done == pytest.approx(0.8 * F0) and events[-1].fraction == 1.0
    assert events[-1].label.startswith("excitation.frequency_hz = ")
    assert br.hill_multipliers.size == 0 or np.all(np.isnan(br.hill_multipliers))
    same = rl.continuation(DUFF, "excitation.frequency_hz", 0.8 * F0, 1.6 * F0,
                           excitation=FORCE, harmonics=5,
                           options=rl.nonlinear.ContinuationOptions(hill=False))  # fmt: skip
    np.testing.assert_array_equal(same.coefficients, br.coefficients)
    with pytest.raises(ParameterTypeError, match=r"progress = 3"):
        rl.continuation(DUFF, "excitation.frequency_hz", 0.8 * F0, 1.6 * F0,
                        excitation=FORCE, harmonics=5, progress=3)  # fmt: skip


def test_the_problems_follow_the_continuation_problem_recipe():
    from ridelab.nonlinear.harmonic_balance import HBProblem
    from ridelab.nonlinear.problem import ContinuationProblem, PeriodicProblem
    from ridelab.nonlinear.shooting import ShootingProblem

    for cls in (HBProblem, ShootingProblem):
        assert issubclass(cls, PeriodicProblem) and issubclass(cls, ContinuationProblem)
        assert not getattr(cls, "__abstractmethods__", None)
    # the recipe names every abstract method a new problem must provide
    for cls in (ContinuationProblem, PeriodicProblem):
        own = [n for n in cls.__abstractmethods__ if n in vars(cls)]
        assert own
        for name in own:
            assert f":meth:`{name}`" in cls.__doc__, (cls.__name__, name)


def test_moved_keywords_name_their_option_object():
    """The numerical settings of harmonic balance and continuation moved into option objects;
    the old keywords are refused with their new home."""
    import ridelab as rl
    from ridelab.errors import ParameterTypeError

    qc = rl.preset("bifurcation-quarter-car")
    with pytest.raises(ParameterTypeError, match=r"now options=HBOptions\(n_time=64\)"):
        rl.harmonic_balance(qc, 4.0, 0.2, n_time=64)
    with pytest.raises(ParameterTypeError, match=r"options=ContinuationOptions\(hill=False\)"):
        rl.continuation(qc, "excitation.frequency_hz", 2.0, 3.0, amplitude=0.2, hill=False)
