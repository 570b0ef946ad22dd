"""The factored PEM path (:func:`ridelab.spectral.response.pem_factored`): the road's
pseudo-excitations as root PSD × distinct-delay phases × a constant mixing matrix
(:func:`ridelab.road.inputs.input_excitation_factors`), checked against the explicit
pseudo-excitation matrix, against the row path solved by batched ``numpy.linalg.solve`` (no
eigenbasis), and against the direct ``H S_uu H^H`` formed by numpy."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import ridelab as rl
from ridelab.results.random import variance_from_pseudo
from ridelab.road.inputs import (
    input_excitation_factors,
    input_pseudo_excitations,
    input_spectral_matrix,
)
from ridelab.spectral.pem import modal_basis, modal_decomposition
from ridelab.spectral.response import (
    output_matrices,
    pem_factored,
    pem_rows,
    road_excitation_factors,
    road_pseudo_excitations,
    variance_of,
)

ROAD = rl.road.iso8608("C")
F = np.linspace(0.0, 40.0, 400)
WHEELS = {  # offsets (m), tracks
    "one track": ([0.0, 2.8], [0, 0]),
    "full car": ([0.0, 0.0, 2.8, 2.8], [0, 1, 0, 1]),
    "uneven": ([0.0, 1.1, 2.8], [0, 0, 1]),
}


@pytest.mark.parametrize("wheels", list(WHEELS))
@pytest.mark.parametrize("coh", [None, 0.4, 1.0])
def test_factors_reproduce_the_pseudo_excitations(wheels, coh):
    offsets, tracks = WHEELS[wheels]
    args = (ROAD, F, 17.0, offsets, tracks, coh)
    g, phase, X, d = input_excitation_factors(*args)
    P = input_pseudo_excitations(*args)
    Pf = np.einsum("f,df,kdj->fjk", g, phase, X)
    assert Pf.shape == P.shape
    assert np.max(np.abs(Pf - P)) <= 2e-15 * np.abs(P).max()  # measured 2.2e-16
    # one phase per distinct delay, the leading wheels' exactly 1
    assert phase.shape == (len(set(offsets)), F.size)
    assert np.all(phase[0] == 1.0)
    np.testing.assert_array_equal(np.asarray(offsets)[d > 0] > 0, True)
    S = input_spectral_matrix(*args)
    assert np.max(np.abs(Pf @ np.conj(np.swapaxes(Pf, 1, 2)) - S)) <= 5e-15 * np.abs(S).max()


def test_a_coherence_function_has_no_constant_factors():
    offsets, tracks = WHEELS["full car"]
    assert input_excitation_factors(ROAD, F, 17.0, offsets, tracks, lambda n: 0 * n + 0.3) is None


def _one_track(model):
    inputs = tuple(dataclasses.replace(r, track=0) for r in model.road_inputs)
    return dataclasses.replace(model, road_inputs=inputs)


CASES = {
    "half car": ("seed000-calibrated-half-car", False, None),
    "full car, one track": ("granada-full-car", True, None),
    "full car, independent tracks": ("granada-full-car", False, None),
    "full car, coherence 0.5": ("granada-full-car", False, 0.5),
    "full car with seat, coherence 0.8": ("granada-full-car-seat", False, 0.8),
}


@pytest.mark.parametrize("case", list(CASES))
def test_factored_path_equals_the_batched_solve(case):
    preset, one, coh = CASES[case]
    car = rl.preset(preset)
    car = _one_track(car) if one else car
    speed = 19.0
    lin = rl.assemble(car, speed=speed).linear()
    A, _ = lin.state_space()
    outs = [o.name for o in car.outputs if o.kind != "contact_force"]
    C, D = output_matrices(lin, outs)
    basis = modal_basis(A, "modal", modal_decomposition(A))
    fac = road_excitation_factors(lin, ROAD, F, speed, coh)
    sol = pem_factored(lin, fac, F, C, D, basis)
    # the oracle: explicit wheel-input rows, (iωI − A) X = B u by numpy's batched solve
    U = road_pseudo_excitations(lin, ROAD, F, speed, coh)
    ref = pem_rows(lin, U, F, C, D, solver="solve")
    assert ref.solver == "solve" and sol.solver == "modal"
    G = np.einsum("fmi,fmj->fij", sol.Y, np.conj(sol.Y))
    Gr = np.einsum("fmi,fmj->fij", ref.Y, np.conj(ref.Y))
    assert np.max(np.abs(G - Gr)) <= 2e-13 * np.abs(Gr).max()  # measured <= 3.8e-14
    v, vr = variance_of(sol.Y, F), variance_from_pseudo(ref.Y, F)
    big = vr > 1e-20 * vr.max()  # structural zeros (roll on one track) are rounding noise
    np.testing.assert_allclose(v[big], vr[big], rtol=2e-13, atol=0)  # measured 3.6e-14
    Xs, Xr = sol.states(), ref.states()
    Gs = np.einsum("fmi,fmj->ij", Xs, np.conj(Xs))
    Gsr = np.einsum("fmi,fmj->ij", Xr, np.conj(Xr))
    assert np.max(np.abs(Gs - Gsr)) <= 5e-14 * np.abs(Gsr).max()  # measured 6.8e-15


def test_two_track_psd_equals_h_suu_hh_on_the_factored_path():
    """The direct oracle: at a few frequencies, ``H T S T^H H^H`` with ``H`` from
    ``numpy.linalg.solve`` and ``S`` the input spectral matrix, against the result of the
    default (factored, modal) path — auto-PSDs, a cross-PSD and the full matrix."""
    car = rl.preset("granada-full-car")
    speed, f = 22.0, np.linspace(0.0, 70.0, 400)
    res = rl.random_response(car, ROAD, speed=speed, f=f, coherence=0.5)
    assert res.solver == "modal"
    system = rl.assemble(car, speed=speed)
    lin = system.linear()
    A, B = lin.state_space()
    outs = list(res.outputs)
    C, D = lin.output_matrices(outs)
    S = input_spectral_matrix(ROAD, f, speed, system.offsets, system.tracks, 0.5)
    nr = system.n_road
    for i in (2, 13, 58, 230, 399):  # inside the road's band (0.24–62 Hz at 22 m/s), above it
        w = 2 * np.pi * f[i]
        T = np.vstack([np.eye(nr), 1j * w * np.eye(nr)])
        H = C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B) + D
        Syy = H @ T @ S[i] @ T.conj().T @ H.conj().T
        d = np.sqrt(Syy.diagonal().real)
        # every entry relative to its outputs' RMS densities: |G_ab − S_ab| / √(S_aa S_bb)
        err = np.abs(res.psd_matrix[i] - Syy) / np.maximum(np.outer(d, d), 1e-300)
        # measured ≤ 3.1e-12 at 40 Hz (the row path before the factored one: the same)
        assert err.max() <= 1e-11, err.max()
        psd = np.array([res.psd[o][i] for o in outs])
        np.testing.assert_allclose(psd, Syy.diagonal().real, rtol=5e-12, atol=0)  # 1.7e-12
        a, b = outs.index("body_acc_cg"), outs.index("sws_fl")
        c = res.cross_psd("body_acc_cg", "sws_fl")[i]
        assert abs(c - Syy[a, b]) <= 1e-11 * d[a] * d[b]


def test_output_matrices_are_kept_read_only_with_the_linear_system():
    car = rl.preset("seed000-calibrated-half-car")
    lin = rl.assemble(car, speed=20.0).linear()
    names = ("body_acc_front", "sws_rear")
    C, D = output_matrices(lin, names)
    C0, D0 = lin.output_matrices(list(names))
    np.testing.assert_array_equal(C, C0)
    np.testing.assert_array_equal(D, D0)
    assert output_matrices(lin, list(names))[0] is C  # the same arrays on the next call
    with pytest.raises(ValueError):
        C[0, 0] = 1.0


def test_frequencies_outside_the_road_band_are_exact_zeros_not_computed():
    """A band-limited road (2–20 Hz at 20 m/s on a 0–40 Hz grid): the factored path computes
    only the rows inside the band; the others are exactly zero, as the batched solve of all
    rows gives them, and the PSDs and variances equal that solve's."""
    road = rl.road.iso8608(gd_n0=2.56e-4, n_min=0.1, n_max=1.0)
    car = rl.preset("granada-full-car")
    lin = rl.assemble(car, speed=20.0).linear()
    A, _ = lin.state_space()
    outs = [o.name for o in car.outputs if o.kind != "contact_force"]
    C, D = output_matrices(lin, outs)
    basis = modal_basis(A, "modal", modal_decomposition(A))
    sol = pem_factored(lin, road_excitation_factors(lin, road, F, 20.0, 0.5), F, C, D, basis)
    lo, hi = sol.rows
    inside = (F >= 2.0) & (F <= 20.0)
    assert (lo, hi) == (np.flatnonzero(inside)[0], np.flatnonzero(inside)[-1] + 1)
    assert not np.any(sol.Y[:lo]) and not np.any(sol.Y[hi:])
    ref = pem_rows(lin, road_pseudo_excitations(lin, road, F, 20.0, 0.5), F, C, D,
                   solver="solve")  # fmt: skip
    assert not np.any(ref.Y[:lo]) and not np.any(ref.Y[hi:])
    G = np.einsum("fmi,fmj->fij", sol.Y, np.conj(sol.Y))
    Gr = np.einsum("fmi,fmj->fij", ref.Y, np.conj(ref.Y))
    assert np.max(np.abs(G - Gr)) <= 5e-14 * np.abs(Gr).max()  # measured 9.7e-15
    v, vr = variance_of(sol.Y, F, sol.rows), variance_from_pseudo(ref.Y, F)
    np.testing.assert_allclose(v, vr, rtol=1e-13, atol=0)  # measured 1.7e-14
    assert np.all(v > 0)
