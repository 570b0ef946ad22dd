"""Fuzz of the kernel cache with damaged files (issue 24): every shape of damage — empty, cut
inside the format tag, the MAC or the payload, one bit flipped, junk appended, zeros, random
bytes, numba's own unsealed pickle, another file's valid seal, a symbolic link to a file
elsewhere — applied to the generated module and to numba's index and data files. Each must
give one warning naming the file, the right numbers (the closed-form right-hand side of
``m x'' + c x' + k x = 0``), a rebuilt file, and a silent next run that loads it.

The default run applies each shape to the module and five of them to the compiled files (each
of those costs a recompilation, about a second); the ``slow`` cases do the rest.
"""

from __future__ import annotations

import shutil
import warnings
import zlib

import numpy as np
import pytest

import ridelab as rl
from ridelab.kernels import Kernel, cache, trust
from ridelab.kernels.codegen import structure_of
from ridelab.model.builders import forced_oscillator

MASS, K, C = 0.5, 3e3, 4.0
X = np.random.default_rng(7).normal(size=(16, 2)) * [0.05, 0.5]
R = np.zeros((X.shape[0], 1))
EXACT = np.column_stack([X[:, 1], -(K * X[:, 0] + C * X[:, 1]) / MASS])
HEAD = len(trust.MAGIC)


def _cut(lo, hi):
    return lambda b, rng, other: b[: int(rng.integers(lo, max(lo + 1, min(hi, len(b)))))]


def _flip(b, rng, other):
    i = int(rng.integers(len(b)))
    return b[:i] + bytes([b[i] ^ (1 << int(rng.integers(8)))]) + b[i + 1 :]


SHAPES = {
    "empty": lambda b, rng, other: b"",
    "cut in the tag": _cut(1, HEAD),
    "cut in the MAC": _cut(HEAD, HEAD + 32),
    "cut in the payload": _cut(HEAD + 32, 10**9),
    "one bit flipped": _flip,
    "junk appended": lambda b, rng, other: b + rng.bytes(int(rng.integers(1, 64))),
    "zeros": lambda b, rng, other: bytes(len(b)),
    "random": lambda b, rng, other: rng.bytes(len(b)),
    "unsealed pickle": lambda b, rng, other: b[HEAD + 32 :],  # what stock numba writes
    "another file's seal": lambda b, rng, other: other,  # valid, but for another name
    "link elsewhere": None,  # handled below
}
#: (shape, kind) cases of the default run: every shape on the module, five on numba's files
#: (each costs a recompilation); the slow run has every other (shape, compiled kind) pair
_FAST = {("cut in the MAC", ".nbi"), ("one bit flipped", ".nbc"), ("unsealed pickle", ".nbi"),
         ("another file's seal", ".nbc"), ("link elsewhere", ".nbi")}  # fmt: skip
CASES = [(s, ".py") for s in SHAPES] + sorted(_FAST)
SLOW = [(s, k) for s in SHAPES for k in (".nbi", ".nbc") if (s, k) not in _FAST]


@pytest.fixture(scope="module")
def system():
    return rl.assemble(forced_oscillator(k1=K, c=C, mass=MASS))


def _run(system):
    cache._MODULES.clear()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        kernel = Kernel(system)
        ok, XD, _ = kernel.evaluate(X, R, R)
    assert ok
    msgs = [str(w.message) for w in caught if "ridelab kernel cache" in str(w.message)]
    st = kernel.module.evaluate.stats
    return XD, msgs, (sum(st.cache_hits.values()), sum(st.cache_misses.values()))


@pytest.fixture(scope="module")
def primed(system, tmp_path_factory):
    root = tmp_path_factory.mktemp("fuzz") / "cache"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(cache.ENV_VAR, str(root))
        mp.setattr(cache, "_MODULES", {})
        XD, msgs, _ = _run(system)
    assert msgs == []
    np.testing.assert_allclose(XD, EXACT, rtol=1e-14, atol=0)
    return root


def _damage_and_check(system, primed, tmp_path, monkeypatch, shape, kind, seed):
    root = tmp_path / "cache"
    shutil.copytree(primed, root)
    monkeypatch.setenv(cache.ENV_VAR, str(root))
    monkeypatch.setattr(cache, "_MODULES", {})
    key = structure_of(system).key()
    if kind == ".py":
        path = root / f"k_{key}.py"
        other = b"def rhs(*a):\n    raise SystemExit\n"
    else:
        (path,) = (root / "compiled").glob(f"ridelab_kernel_{key}.evaluate-*{kind}")
        other_kind = ".nbc" if kind == ".nbi" else ".nbi"
        (other_path,) = (root / "compiled").glob(f"ridelab_kernel_{key}.evaluate-*{other_kind}")
        other = other_path.read_bytes()
    blob = path.read_bytes()
    victim = tmp_path / "victim"
    if SHAPES[shape] is None:  # a link to someone's file: read, refused, never written
        victim.write_bytes(b"not a kernel file")
        path.unlink()
        path.symlink_to(victim)
    else:
        damaged = SHAPES[shape](blob, np.random.default_rng(seed), other)
        assert damaged != blob
        path.write_bytes(damaged)
    XD, msgs, _ = _run(system)
    assert len(msgs) == 1 and str(path) in msgs[0], (shape, msgs)
    np.testing.assert_allclose(XD, EXACT, rtol=1e-14, atol=0)
    assert not path.is_symlink() and path.is_file()
    if kind == ".py":
        assert path.read_bytes() == blob
    else:
        secret = (root / trust.KEY_NAME).read_bytes()
        assert trust.unseal(secret, path.name, path.read_bytes()) is not None
    if victim.exists():
        assert victim.read_bytes() == b"not a kernel file"
    XD2, msgs2, (hits, misses) = _run(system)
    assert msgs2 == [] and hits == 1 and misses == 0
    np.testing.assert_array_equal(XD2, XD)


@pytest.mark.parametrize(("shape", "kind"), CASES)
def test_a_damaged_cache_file_of_any_shape_is_rebuilt(system, primed, tmp_path, monkeypatch,
                                                     shape, kind):  # fmt: skip
    seed = zlib.crc32(f"{shape}{kind}".encode())
    _damage_and_check(system, primed, tmp_path, monkeypatch, shape, kind, seed)


@pytest.mark.slow
@pytest.mark.parametrize(("shape", "kind"), SLOW)
def test_a_damaged_cache_file_of_any_shape_is_rebuilt_slow(system, primed, tmp_path,
                                                          monkeypatch, shape, kind):  # fmt: skip
    seed = zlib.crc32(f"{shape}{kind}slow".encode())
    _damage_and_check(system, primed, tmp_path, monkeypatch, shape, kind, seed)
