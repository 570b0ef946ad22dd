"""The generated straight-line output code and the recycled output buffers.

- ``outputs_all`` (written per structure by :mod:`ridelab.kernels.codegen`) gives bitwise the
  sums of the compressed-row loop ``outputs_at`` it replaces for the complete output map, and
  both agree with the outputs computed from the elements' Python laws and the dense output
  matrix (:func:`ridelab.integrators.strategies.python_outputs`, no compiled code);
- the structure key hashes the output map's pattern and the generator's own source;
- :class:`ridelab.kernels.Recycler` hands a set of buffers out again only when nothing else
  refers to it, and a run on recycled buffers equals a run on fresh ones.
"""

from __future__ import annotations

import gc
import threading

import numpy as np
import pytest

import ridelab as rl
from ridelab.integrators.strategies import python_outputs
from ridelab.kernels import RECYCLER, Recycler, codegen

# constants y0 (absolute contact forces), general coefficients (lever arms), internal states
# (Bouc–Wen), a two-track car with a seat
PRESETS = ["elantra-quarter-car", "seed000-calibrated-half-car", "granada-full-car-seat",
           "hnes-half-vehicle"]  # fmt: skip


def _states(system, n=64, seed=0):
    """States near the equilibrium with road samples (a plain random cloud)."""
    rng = np.random.default_rng(seed)
    x0 = system.initial_state()
    X = x0 + 0.01 * rng.standard_normal((n, x0.size)) * system.state_scale
    R = 0.01 * rng.standard_normal((n, system.n_road))
    RD = 0.1 * rng.standard_normal((n, system.n_road))
    return X, R, RD


@pytest.mark.parametrize("name", PRESETS)
def test_outputs_all_is_bitwise_the_sparse_rows_and_matches_the_python_laws(name):
    system = rl.assemble(rl.preset(name), speed=20.0)
    kernel = system.kernel
    X, R, RD = _states(system)
    full = kernel.output_rows()
    assert full.full and full.y0.size == system.kernel.structure.n_out
    Y_gen, F = kernel.signals(X, R, RD, 1)
    csr = full._replace(full=False)
    Y_csr = np.empty_like(Y_gen)
    F2 = np.empty_like(F)
    kernel.module.signals(X, R, RD, 1, kernel.pv, kernel.no_load, csr, Y_csr, F2)
    np.testing.assert_array_equal(Y_gen, Y_csr)
    Y_py, F_py = python_outputs(system, X, R, RD)
    scale = np.abs(Y_py).max(axis=0) + 1e-300
    assert np.max(np.abs(Y_gen.T - Y_py) / scale) < 1e-12
    np.testing.assert_allclose(F, F_py, rtol=1e-12, atol=1e-9)


def test_the_presets_exercise_every_kind_of_output_term():
    kinds, y0 = set(), False
    for name in PRESETS:
        s = rl.assemble(rl.preset(name), speed=20.0).kernel.structure
        kinds |= {k for row, _ in s.out for _, k in row}
        y0 |= any(h for _, h in s.out)
    assert kinds == {"+", "-", "g"} and y0


def test_a_subset_of_outputs_uses_the_sparse_rows_and_equals_the_full_map():
    car = rl.preset("seed000-calibrated-half-car")
    system = rl.assemble(car, speed=20.0)
    names = list(system.outputs())
    pick = [names[3], names[0]]
    assert not system.kernel.output_rows(pick).full
    road = rl.road.synthesize(rl.road.iso8608("D"), length=100.0, dx=0.05, seed=5)
    a = rl.simulate(car, road, speed=20.0, duration=1.0, dt=1e-3)
    b = rl.simulate(car, road, speed=20.0, duration=1.0, dt=1e-3, outputs=pick)
    for n in pick:
        np.testing.assert_array_equal(a[n], b[n])


def test_the_key_hashes_the_output_pattern_and_the_generator_source(monkeypatch):
    s = rl.assemble(rl.preset("elantra-quarter-car"), speed=20.0).kernel.structure
    key = s.key()
    assert s.out and codegen.Structure(**{**vars(s), "out": s.out[:-1]}).key() != key
    text = codegen._key_files()
    monkeypatch.setattr(codegen, "_key_files", lambda: (text[0] + "\n# changed", *text[1:]))
    assert s.key() != key


def test_the_recycler_reuses_a_set_only_when_nothing_holds_it():
    rec = Recycler()
    shapes = [(5, 3), (2, 5)]
    a = rec.take(shapes)
    view = a[1][0]
    del a
    b = rec.take(shapes)  # the view holds the second array
    assert rec.reused == 0
    del view
    bid = [id(x) for x in b]
    b[0].flags.writeable = False  # as a result freezes its arrays
    del b
    c = rec.take(shapes)
    assert rec.reused == 1 and [id(x) for x in c] == bid and c[0].flags.writeable
    assert rec.take([(5, 3), (2, 6)])[1].shape == (2, 6)  # other shapes: fresh
    big = Recycler(limit=100).take([(100,)])
    assert big[0].shape == (100,)


def test_simulate_on_recycled_buffers_equals_fresh_and_keeps_held_results_intact():
    car = rl.preset("granada-full-car-seat")
    road = rl.road.synthesize_tracks(rl.road.iso8608("D"), length=100.0, dx=0.05, seed=6)

    def run(**kw):
        return rl.simulate(car, road, speed=20.0, duration=1.0, dt=1e-3, **kw)

    RECYCLER.clear()
    n0 = RECYCLER.reused
    first = run()
    keep = np.array(first.output_values), np.array(first.states), np.array(first.forces)
    del first
    gc.collect()
    held = run()  # on first's buffers
    assert RECYCLER.reused == n0 + 1
    again = run(start=30.0)  # held is alive: fresh buffers, kept in place of held's
    assert RECYCLER.reused == n0 + 1 and again.states is not held.states
    del again
    gc.collect()
    last = run()  # on again's buffers, overwritten
    assert RECYCLER.reused == n0 + 2
    for got, want in zip((last.output_values, last.states, last.forces), keep, strict=True):
        np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(held.output_values, keep[0])  # never overwritten
    assert not last.states.flags.writeable


def test_threads_never_share_a_recycled_set():
    car = rl.preset("elantra-quarter-car")
    road = rl.road.synthesize(rl.road.iso8608("C"), length=100.0, dx=0.05, seed=7)
    want = rl.simulate(car, road, speed=20.0, duration=1.0, dt=1e-3).output_values.copy()
    bad = []

    def work():
        for _ in range(10):
            r = rl.simulate(car, road, speed=20.0, duration=1.0, dt=1e-3)
            if not np.array_equal(r.output_values, want):
                bad.append(1)

    threads = [threading.Thread(target=work) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not bad
