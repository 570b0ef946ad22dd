"""Full-information and preview LQ designs (rl.control.lqr with road= and preview=), each
checked against a route built here: the augmented Riccati equation of python-control on the
matrices formed in the test (the road filter from its closed form, the delays from
control.pade and control.series), scipy's Lyapunov solver on the closed loop, and the
Lyapunov path of rl.random_response."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

import ridelab as rl
from ridelab.control import Preview, PreviewFeedback
from ridelab.errors import ControlError, ParameterError
from ridelab.threads import one_blas_thread

control = pytest.importorskip("control")

SPEED = 20.0
WEIGHTS = {"body_acc": 1.0, "sws": 1e4, "dtl": 1e-5}
HALF_WEIGHTS = {"body_acc_cg": 1.0, "pitch_acc": 1.0, "sws_front": 1e4, "sws_rear": 1e4,
                "dtl_front": 1e-5, "dtl_rear": 1e-5}  # fmt: skip
ROAD = rl.road.iso8608("C")


@pytest.fixture(scope="module")
def car():
    return rl.preset("elantra-quarter-car").with_actuator("actuator", across="suspension")


@pytest.fixture(scope="module")
def half():
    return (
        rl.preset("seed000-calibrated-half-car")
        .with_actuator("act_front", across="front_suspension")
        .with_actuator("act_rear", across="rear_suspension")
    )


def _filter_ss(road=ROAD, v=SPEED):
    """The ISO 8608 (w = 2) filter in closed form: ż = −2π n_min v z + π n0 √(2 Gd v) n."""
    a = -2 * math.pi * road.n_min * v
    b = math.pi * road.n0 * math.sqrt(2 * road.gd_n0 * v)
    return control.ss([[a]], [[b]], [[1.0]], [[0.0]])


def _delay_chain(tau, order, sections):
    """exp(−sτ) as a series of `sections` Padé sections of τ/sections (python-control)."""
    num, den = control.pade(tau / sections, order)
    sec = control.tf2ss(control.tf(num, den))
    out = sec
    for _ in range(sections - 1):
        out = control.series(out, sec)
    return out


def _balanced(G):
    """G in balanced coordinates (scipy's matrix_balance): the companion forms of
    control.pade's sections scale to 1e10 and spoil a Lyapunov solve (0.2 % here)."""
    from scipy.linalg import matrix_balance

    _, T = matrix_balance(np.asarray(G.A), permute=False, separate=False)
    return control.similarity_transform(G, np.linalg.inv(T))


def _augment(c, G):
    """The augmented plant [ξ, s] of a design `c` on a road model G (n → r under the wheels,
    strictly proper): ṙ = C A s + C B n drives ξ through E."""
    A, B, C = np.asarray(G.A), np.asarray(G.B), np.asarray(G.C)
    assert np.abs(np.asarray(G.D)).max() == 0.0
    nx, ns = c.A.shape[0], A.shape[0]
    Aa = np.block([[c.A, c.E @ C @ A], [np.zeros((ns, nx)), A]])
    Ba = np.vstack([c.Bw, np.zeros((ns, c.Bw.shape[1]))])
    Bn = np.vstack([c.E @ C @ B, B])
    Qa = np.zeros_like(Aa)
    Qa[:nx, :nx] = 0.5 * (c.Q + c.Q.T)  # python-control asks for an exactly symmetric Q
    Na = np.vstack([c.N, np.zeros((ns, c.N.shape[1]))])
    return Aa, Ba, Bn, Qa, Na


def _cost(Aa, Ba, Bn, Qa, Na, R, Ka):
    """H2 cost tr(Q_cl X) of the gain Ka by scipy's Lyapunov solver (unit intensity)."""
    Acl = Aa - Ba @ Ka
    X = solve_continuous_lyapunov(Acl, -Bn @ Bn.T)
    M = np.vstack([np.eye(Aa.shape[0]), -Ka])
    Wbig = np.block([[Qa, Na], [Na.T, R]])
    return float(np.trace(M.T @ Wbig @ M @ X))


def _ff_response(K, A, B, f):
    """Frequency response K (i2πf I − A)⁻¹ B (realization-invariant), shape (n_f, n_u, n_n)."""
    s = 2j * np.pi * np.asarray(f)
    with one_blas_thread():  # 60 small solves: threaded BLAS only competes
        m = s[:, None, None] * np.eye(A.shape[0]) - A[None]
        x = np.linalg.solve(m, B[None].astype(complex))
    return K[None] @ x


F_BAND = np.geomspace(0.1, 20.0, 60)


def test_full_information_gain_is_the_plain_gain_plus_road_gains(car):
    """The augmented Riccati equation of python-control: its gain's vehicle part is the plain
    lqr gain (LQ separation) and its road part the design's road gain; the cost agrees."""
    plain = rl.control.lqr(car, speed=SPEED, weights=WEIGHTS, force_weights=1e-7)
    fi = rl.control.lqr(car, speed=SPEED, weights=WEIGHTS, force_weights=1e-7, road=ROAD)
    assert isinstance(fi, PreviewFeedback) and fi.road_state_names == ("road_filter[road]",)
    Aa, Ba, Bn, Qa, Na = _augment(fi, _filter_ss())
    Ka, Sa, _ = control.lqr(Aa, Ba, Qa, fi.R, Na)
    nx = fi.A.shape[0]
    scale = np.abs(Ka).max()
    # achieved 2e-13, 7e-13, 1.2e-13 and 1.3e-13
    np.testing.assert_allclose(Ka[:, :nx], plain.K, rtol=0, atol=2e-12 * scale)
    np.testing.assert_array_equal(fi.K, plain.K)
    np.testing.assert_allclose(Ka[:, nx:], fi.road_K, rtol=3e-12)
    np.testing.assert_allclose(fi.riccati_full, Sa, rtol=0, atol=1e-12 * np.abs(Sa).max())
    assert fi.cost == pytest.approx(float(np.trace(Bn.T @ Sa @ Bn)), rel=1e-12)


def test_full_information_cost_is_below_the_plain_lqr_on_the_same_road(car):
    """Closed-loop Lyapunov (scipy) on the augmented plant: the design's cost and the plain
    gain's cost on the same road; full information is cheaper. The plain gain's cost on
    the road equals Σ wᵢσᵢ² + R σ_F² of rl.random_response(method='lyapunov') on the
    applied closed loop (weights without dtl: its road-rate term is not a design output)."""
    weights = {"body_acc": 1.0, "sws": 1e4}
    fi = rl.control.lqr(car, speed=SPEED, weights=weights, force_weights=1e-7, road=ROAD)
    Aa, Ba, Bn, Qa, Na = _augment(fi, _filter_ss())
    nx = fi.A.shape[0]
    j_full = _cost(Aa, Ba, Bn, Qa, Na, fi.R, np.hstack([fi.K, fi.road_K]))
    j_plain = _cost(Aa, Ba, Bn, Qa, Na, fi.R, np.hstack([fi.K, np.zeros((1, Aa.shape[0] - nx))]))
    # achieved 1.5e-13, 1.4e-13, 3e-16
    assert fi.cost == pytest.approx(j_full, rel=1e-12)
    assert fi.plain_cost == pytest.approx(j_plain, rel=1e-12)
    assert fi.closed_loop_linear().h2_cost() == pytest.approx(j_full, rel=1e-12)
    assert j_full < 0.96 * j_plain  # 0.945: the filter's slow state tells the road's level
    plain = rl.control.lqr(car, speed=SPEED, weights=weights, force_weights=1e-7)
    res = rl.random_response(plain.apply(car), ROAD, speed=SPEED, method="lyapunov", f=F_BAND,
                             outputs=["body_acc", "sws", "actuator_force"])  # fmt: skip
    j_spec = weights["body_acc"] * res.variance[0] + weights["sws"] * res.variance[1]
    j_spec += 1e-7 * res.variance[2]
    assert j_spec == pytest.approx(j_plain, rel=1e-12)  # achieved 4e-14


HORIZONS = (0.0, 0.5, 1.0, 2.0, 4.0, 8.0, 12.0)


@pytest.fixture(scope="module")
def preview_designs(car):
    return {
        L: rl.control.lqr(
            car, speed=SPEED, weights=WEIGHTS, force_weights=1e-7, road=ROAD, preview=L
        )  # fmt: skip
        for L in HORIZONS
    }


def _exact_preview_cost(c0, horizons):
    """The continuous-time LQ preview (Tomizuka 1975, Hać 1992) on the plant + road filter
    under the wheel, x = [ξ, s_w], whose white noise n_w is known τ = L/v ahead: the
    feedforward kernel R⁻¹ Bᵀ exp(A_clᵀ σ) S B_n (σ in [0, τ]) takes
    tr(W B_nᵀ S Y(τ) S B_n) off the full-information cost, Y(τ) = ∫₀^τ exp(A_cl σ) B R⁻¹ Bᵀ
    exp(A_clᵀ σ) dσ = Y∞ − exp(A_cl τ) Y∞ exp(A_clᵀ τ). No delay chain: S from python-control
    on matrices formed here, Y∞ from scipy's Lyapunov solver, exp from scipy's expm."""
    from scipy.linalg import expm

    Aa, Ba, Bn, Qa, Na = _augment(c0, _filter_ss())
    Ka, Sa, _ = control.lqr(Aa, Ba, Qa, c0.R, Na)
    Acl = Aa - Ba @ Ka
    Yinf = solve_continuous_lyapunov(Acl, -Ba @ np.linalg.solve(c0.R, Ba.T))
    h = Sa @ Bn
    j0 = float(np.trace(Bn.T @ Sa @ Bn))
    out = []
    for L in horizons:
        ph = expm(Acl * L / SPEED)
        out.append(j0 - float(np.trace(h.T @ (Yinf - ph @ Yinf @ ph.T) @ h)))
    return np.array(out), j0 - float(np.trace(h.T @ Yinf @ h))


def test_preview_lowers_the_cost_monotonically_and_the_gain_converges(preview_designs):
    """J(L) falls with the horizon L (3.6926 at 0 m, 3.1300 at 0.5 m, 2.3567 at 2 m,
    2.0159 at 8 m, 2.01228 at 12 m) and equals the exact continuous-time preview cost
    (no delay chain) to 1.7e-8, converging on its infinite-horizon value 2.01147; the
    plain gain costs 3.7530 at every L (a delay does not change the wheel's road). The
    feedforward seen from the front-wheel road, K_s (iωI − A_s)⁻¹ B_s over the road's
    C_r (iωI − A_s)⁻¹ B_s (realization-invariant), converges."""
    d = preview_designs
    cost = np.array([d[L].cost for L in HORIZONS])
    assert np.all(np.diff(cost) < 0), cost
    exact, j_inf = _exact_preview_cost(d[0.0], HORIZONS)
    np.testing.assert_allclose(cost, exact, rtol=1e-7)  # achieved 1.7e-8 (0.5 m), 1e-9 (8 m)
    gap = (cost - j_inf) / j_inf  # 0.84, 0.56, 0.40, 0.17, 0.032, 2.2e-3, 4.0e-4
    assert np.all(np.diff(gap) < 0) and 0 < gap[-1] < 1e-3, gap
    plain = np.array([d[L].plain_cost for L in HORIZONS])
    np.testing.assert_allclose(plain, plain[0], rtol=5e-9)  # achieved 7.9e-10 (189 states)
    assert cost[0] < plain[0]
    for L in HORIZONS:  # the design's cost = closed-loop Lyapunov (achieved 1.5e-9 at 12 m)
        assert d[L].closed_loop_linear().h2_cost() == pytest.approx(d[L].cost, rel=1e-8)
    ff = {}
    for L in HORIZONS:
        rm = d[L].road_model
        u = _ff_response(d[L].road_K, rm.A, rm.B, F_BAND)[:, 0, 0]
        r = _ff_response(rm.C, rm.A, rm.B, F_BAND)[:, 0, 0]
        ff[L] = u / r  # command per unit front-wheel road elevation, N/m
    change = np.array([
        np.abs(ff[b] - ff[a]).max() / np.abs(ff[b]).max()
        for a, b in zip(HORIZONS[:-1], HORIZONS[1:], strict=True)
    ])  # fmt: skip
    # relative change 1.04, 0.46, 0.41, 0.19, 0.075, 0.0165 between successive horizons
    assert np.all(np.diff(change[2:]) < 0), change
    assert change[-1] < 0.05 and change[-1] < 0.5 * change[-2], change
    # the cost has converged: the last 4 m of look-ahead buy < 0.5 %
    assert (cost[-2] - cost[-1]) / cost[-1] < 5e-3


def test_look_ahead_gain_equals_the_python_control_delay_chain(car):
    """A 2 m look-ahead with 6 Padé [4/4] sections: the filter followed by control.pade
    sections (control.series), augmented here, control.lqr: the same vehicle gain, cost,
    feedforward response and road model to 1e-8."""
    L, order, nsec = 2.0, 4, 6
    c = rl.control.lqr(car, speed=SPEED, weights=WEIGHTS, force_weights=1e-7, road=ROAD,
                       preview=Preview(horizon_m=L, pade_order=order, sections=nsec))  # fmt: skip
    assert c.road_model.delays == (("road", L / SPEED, nsec),)
    G = _balanced(control.series(_filter_ss(), _delay_chain(L / SPEED, order, nsec)))
    Aa, Ba, Bn, Qa, Na = _augment(c, G)
    Ka, Sa, _ = control.lqr(Aa, Ba, Qa, c.R, Na)
    nx = c.A.shape[0]
    # achieved 8e-13 (gain), 2.2e-11 (cost), 6e-11 (feedforward), 2e-15 (road model)
    np.testing.assert_allclose(Ka[:, :nx], c.K, rtol=0, atol=5e-12 * np.abs(c.K).max())
    assert c.cost == pytest.approx(float(np.trace(Bn.T @ Sa @ Bn)), rel=1e-10)
    ours = _ff_response(c.road_K, c.road_model.A, c.road_model.B, F_BAND)
    theirs = _ff_response(Ka[:, nx:], np.asarray(G.A), np.asarray(G.B), F_BAND)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=3e-10 * np.abs(theirs).max())
    # the road models agree (the chain's repeated poles make an eigenvalue comparison
    # ill-conditioned; the frequency responses are not)
    ours = _ff_response(c.road_model.C, c.road_model.A, c.road_model.B, F_BAND)
    theirs = _ff_response(np.asarray(G.C), np.asarray(G.A), np.asarray(G.B), F_BAND)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-14 * np.abs(theirs).max())


def test_wheelbase_preview_of_a_half_car_equals_python_control(half):
    """The rear road is the front road through control.pade sections of wheelbase/v: the
    same gain (vehicle part = plain lqr), cost and feedforward; wheelbase preview beats the
    independent-wheel design evaluated on the true (delayed) road, which beats the plain
    gain there."""
    order, nsec = 4, 8
    kw = {"speed": SPEED, "weights": HALF_WEIGHTS, "force_weights": 1e-7, "road": ROAD}
    wb = rl.control.lqr(half, **kw, preview=Preview(pade_order=order, sections=nsec))
    ind = rl.control.lqr(half, **kw)
    tau = float(rl.assemble(half, speed=SPEED).offsets[1]) / SPEED
    assert wb.road_model.delays == (("rear", tau, nsec),)
    F = _filter_ss()
    chain = _delay_chain(tau, order, nsec)
    two = control.ss(chain.A, chain.B, np.vstack([np.zeros((1, chain.nstates)), chain.C]),
                     np.vstack([[1.0], chain.D]))  # fmt: skip
    G = _balanced(control.series(F, two))  # n → [r_front, r_rear]
    Aa, Ba, Bn, Qa, Na = _augment(wb, G)
    Ka, Sa, _ = control.lqr(Aa, Ba, Qa, wb.R, Na)
    nx = wb.A.shape[0]
    # achieved 3.4e-10 (gain), 3.4e-11 (cost), 4.2e-10 (feedforward)
    np.testing.assert_allclose(Ka[:, :nx], wb.K, rtol=0, atol=2e-9 * np.abs(wb.K).max())
    assert wb.cost == pytest.approx(float(np.trace(Bn.T @ Sa @ Bn)), rel=2e-10)
    ours = _ff_response(wb.road_K, wb.road_model.A, wb.road_model.B, F_BAND)
    theirs = _ff_response(Ka[:, nx:], np.asarray(G.A), np.asarray(G.B), F_BAND)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=2e-9 * np.abs(theirs).max())
    # the independent-wheel design reads each wheel's filter state, its elevation: on the
    # true road r = C_G s_G
    assert ind.road_state_names == ("road_filter[front]", "road_filter[rear]")
    K_ind = np.hstack([ind.K, ind.road_K @ np.asarray(G.C)])
    j_ind = _cost(Aa, Ba, Bn, Qa, Na, wb.R, K_ind)
    j_plain = _cost(Aa, Ba, Bn, Qa, Na, wb.R, np.hstack([wb.K, 0 * Ka[:, nx:]]))
    assert j_plain == pytest.approx(wb.plain_cost, rel=3e-10)  # achieved 5.7e-11
    # 8.537 < 12.049 < 12.134: the wheelbase preview takes 30 % off the plain gain's cost
    assert wb.cost < 0.75 * j_ind and j_ind < j_plain, (wb.cost, j_ind, j_plain)


def test_full_car_tracks_are_independent_and_the_rear_follows_the_front():
    """The full car (two tracks): left and right roads from separate noises, each rear road
    the front road of its track through control.pade sections of wheelbase/v (frequency
    responses to 1e-14); the cost is the closed-loop Lyapunov cost and below the plain gain's."""
    car = rl.preset("granada-full-car")
    for w in ("fl", "fr", "rl", "rr"):
        car = car.with_actuator(f"act_{w}", across=f"suspension_{w}")
    weights = {"body_acc_cg": 1.0, "pitch_acc": 1.0, "roll_acc": 1.0, "sws_fl": 1e4,
               "sws_fr": 1e4, "sws_rl": 1e4, "sws_rr": 1e4}  # fmt: skip
    c = rl.control.lqr(car, speed=SPEED, weights=weights, force_weights=1e-7, road=ROAD,
                       preview=Preview(sections=3))  # fmt: skip
    rm = c.road_model
    tau = float(rl.assemble(car, speed=SPEED).offsets[2]) / SPEED
    assert rm.delays == (("rl", tau, 3), ("rr", tau, 3)) and rm.B.shape == (rm.A.shape[0], 2)
    h = _ff_response(rm.C, rm.A, rm.B, F_BAND)  # (n_f, wheel, noise): fl, fr, rl, rr
    filt = _ff_response(np.asarray(_filter_ss().C), np.asarray(_filter_ss().A),
                        np.asarray(_filter_ss().B), F_BAND)[:, 0, 0]  # fmt: skip
    chain = _delay_chain(tau, rm.pade_order, 3)
    pade = np.asarray(control.frequency_response(chain, 2 * np.pi * F_BAND).complex).ravel()
    scale = np.abs(filt).max()
    for wheel, noise, ref in ((0, 0, filt), (1, 1, filt), (2, 0, filt * pade), (3, 1, filt * pade)):
        # achieved 1.2e-15
        np.testing.assert_allclose(h[:, wheel, noise], ref, rtol=0, atol=1e-14 * scale)
        np.testing.assert_array_equal(h[:, wheel, 1 - noise], 0.0)
    assert c.closed_loop_linear().h2_cost() == pytest.approx(c.cost, rel=1e-12)  # 7e-14
    assert c.cost < 0.8 * c.plain_cost  # 2.360 against 3.175


def test_road_state_feedback_is_not_applied_and_bad_input_names_the_thing(car):
    c = rl.control.lqr(car, speed=SPEED, weights=WEIGHTS, force_weights=1e-7, road=ROAD,
                       preview=1.0)  # fmt: skip
    assert c.preview == Preview(horizon_m=1.0)
    with pytest.raises(ControlError, match="closed_loop_linear"):
        c.apply(car)
    with pytest.raises(ControlError, match="closed_loop_linear"):
        c.clipped(car, c_min=100.0, c_max=4000.0)
    assert "H2 cost on the road" in c.summary()
    with pytest.raises(ControlError, match="needs road="):
        rl.control.lqr(car, speed=SPEED, weights=WEIGHTS, force_weights=1e-7,
                       preview=Preview(horizon_m=1.0))  # fmt: skip
    with pytest.raises(ControlError, match="w = 2"):
        rl.control.lqr(car, speed=SPEED, weights=WEIGHTS, force_weights=1e-7,
                       road=rl.road.iso8608("C", w=2.5))  # fmt: skip
    with pytest.raises(ParameterError, match=r"preview.horizon_m = -1.0.*>= 0"):
        Preview(horizon_m=-1.0)
    with pytest.raises(ParameterError, match=r"preview.sections = 0"):
        Preview(sections=0)
    with pytest.raises(ParameterError, match="preview = 'far'"):
        rl.control.lqr(car, speed=SPEED, weights=WEIGHTS, force_weights=1e-7, road=ROAD,
                       preview="far")  # fmt: skip
