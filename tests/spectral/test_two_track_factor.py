"""The input spectral matrix of two correlated tracks factored in closed form
(:func:`ridelab.road.inputs.input_pseudo_excitations`), checked against the matrix itself,
numpy's eigenvalues of it, and the response PSD ``H S_uu H^H`` formed directly by numpy."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import ridelab as rl
from ridelab.road.inputs import input_pseudo_excitations, input_spectral_matrix

ROAD = rl.road.iso8608("C")
F = np.linspace(0.0, 30.0, 61)
COHERENCES = {
    "independent": None,
    "zero": 0.0,
    "constant": 0.4,
    "full": 1.0,
    "function": lambda n: np.exp(-4.0 * n),
}
WHEELS = {  # offsets (m), tracks
    "full car": ([0.0, 0.0, 2.8, 2.8], [0, 1, 0, 1]),
    "uneven": ([0.0, 1.1, 2.8], [0, 0, 1]),  # two wheels on the left track, one on the right
}


def _herm(P):
    return P @ np.conj(np.swapaxes(P, 1, 2))


@pytest.mark.parametrize("wheels", list(WHEELS))
@pytest.mark.parametrize("coh", list(COHERENCES))
def test_factor_reproduces_the_spectral_matrix_and_its_eigenvalues(wheels, coh):
    offsets, tracks = WHEELS[wheels]
    args = (ROAD, F, 17.0, offsets, tracks, COHERENCES[coh])
    S = input_spectral_matrix(*args)
    P = input_pseudo_excitations(*args)
    top = np.abs(S).max()
    assert np.max(np.abs(_herm(P) - S)) <= 1e-14 * top  # measured ~1e-17
    # numpy's eigenvalues of S: the rank (rtol 1e-12 of the largest) and the kept eigenvalues
    lam = np.clip(np.linalg.eigvalsh(S), 0.0, None)
    m = max(1, int((lam > 1e-12 * lam.max()).sum(axis=1).max()))
    assert P.shape == (F.size, len(offsets), m)
    assert m == (1 if coh == "full" else 2)
    kept = np.sum(np.abs(P) ** 2, axis=1)  # column norms² = eigenvalues (orthogonal columns)
    np.testing.assert_allclose(kept, lam[:, -m:], rtol=0, atol=1e-13 * lam.max())
    # orthogonal columns
    G = np.conj(np.swapaxes(P, 1, 2)) @ P
    off = G - np.einsum("fk,kl->fkl", np.einsum("fkk->fk", G), np.eye(m))
    assert np.max(np.abs(off)) <= 1e-13 * lam.max()


def _one_track(model):
    """The same model with every wheel on the left track."""
    inputs = tuple(dataclasses.replace(r, track=0) for r in model.road_inputs)
    return dataclasses.replace(model, road_inputs=inputs)


@pytest.mark.parametrize("coh", ["independent", "constant", "function"])
def test_full_car_psd_equals_h_suu_hh(coh):
    car = rl.preset("granada-full-car")
    speed, f = 18.0, np.linspace(0.5, 25.0, 50)
    res = rl.random_response(car, ROAD, speed=speed, f=f, coherence=COHERENCES[coh])
    system = rl.assemble(car, speed=speed)
    lin = system.linear()
    A, B = lin.state_space()
    outs = list(res.outputs)
    C, D = lin.output_matrices(outs)
    S = input_spectral_matrix(ROAD, f, speed, system.offsets, system.tracks, COHERENCES[coh])
    nr = system.n_road
    for i in (0, 7, 23, 49):  # a few frequencies: the full H S_uu H^H by numpy
        w = 2 * np.pi * f[i]
        T = np.vstack([np.eye(nr), 1j * w * np.eye(nr)])  # u = [r; ṙ]
        H = C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B) + D
        Syy = H @ T @ S[i] @ T.conj().T @ H.conj().T
        psd = np.array([res.psd[o][i] for o in outs])
        np.testing.assert_allclose(psd, Syy.diagonal().real, rtol=1e-10, atol=0)
        np.testing.assert_allclose(res.psd_matrix[i], Syy, rtol=0, atol=1e-10 * np.abs(Syy).max())
    # the one-track model of the same size: the same rank-one path for every wheel
    one = rl.random_response(_one_track(car), ROAD, speed=speed, f=f)
    assert np.isfinite(one.rms["body_acc_cg"])
