"""The on-disk cache of generated kernels: keyed by structure, not by parameter values;
stale or corrupt files regenerated with a warning; concurrent generation safe; fast loads."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import ridelab as rl
from ridelab.kernels import cache
from ridelab.kernels.codegen import structure_of
from ridelab.model.builders import forced_oscillator


def _system(**kw):
    return rl.assemble(forced_oscillator(**{"k1": 1e4, "c": 50.0, **kw}))


def test_a_changed_parameter_reuses_the_kernel_a_changed_structure_does_not():
    a, b = _system(k1=1e4), _system(k1=2e4)
    assert a.kernel.key == b.kernel.key and a.kernel.module is b.kernel.module
    assert not np.array_equal(a.kernel.pv, b.kernel.pv)
    c = _system(k1=1e4, k3=1e6)  # still a polynomial spring: same structure
    assert c.kernel.key == a.kernel.key
    qc = rl.assemble(rl.preset("elantra-quarter-car"))
    assert qc.kernel.key != a.kernel.key
    # a lever arm of exactly ±1 is part of the structure, any other value is a parameter
    car = rl.preset("seed000-calibrated-half-car")
    k1 = rl.assemble(car).kernel.key
    k2 = rl.assemble(car.replace({"body.a": 1.31})).kernel.key
    assert k1 == k2


def test_generated_source_is_readable_python():
    src = _system().kernel.source
    compile(src, "<kernel>", "exec")
    assert "def rhs(" in src and "law_2(" in src and "# element 0: PolynomialSpring" in src


def _run_in_fresh_process(cache_dir, code):
    env = {**os.environ, "RIDELAB_CACHE_DIR": str(cache_dir)}
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], env=env, capture_output=True, text=True
    )


SCRIPT = """
import time, warnings, numpy as np
from ridelab.model.builders import forced_oscillator
import ridelab as rl
sys_ = rl.assemble(forced_oscillator(k1=1e4, c=50.0, mass=2.0))
x0 = sys_.initial_state({"mass.z": 0.01})
R = np.zeros((2001, 1))
t0 = time.perf_counter()
with warnings.catch_warnings(record=True) as w:
    warnings.simplefilter("always")
    st, k, X, Y, F, RO, xl = sys_.kernel.rk4(x0, 1e-3, 1000, R, R)
stats = sys_.kernel.module.rk4.stats
print(st, round(time.perf_counter() - t0, 4), len(w), repr(float(X[-1, 0])),
      sum(stats.cache_hits.values()), sum(stats.cache_misses.values()))
"""


def test_concurrent_generation_and_reload_from_the_cache(tmp_path):
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", textwrap.dedent(SCRIPT)],
            env={**os.environ, "RIDELAB_CACHE_DIR": str(tmp_path)},
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(2)
    ]
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (out, err) in zip(procs, outs, strict=True):
        assert p.returncode == 0, err
        assert out.split()[0] == "0"
    assert outs[0][0].split()[3] == outs[1][0].split()[3]  # same final state
    files = list(tmp_path.glob("k_*.py"))
    assert len(files) == 1 and not list(tmp_path.glob(".k_*"))  # no temporary left
    again = _run_in_fresh_process(tmp_path, SCRIPT)
    status, _seconds, n_warnings, _, hits, misses = again.stdout.split()
    assert status == "0" and n_warnings == "0"
    # loaded from numba's cache beside the module: no compilation (the load time is measured
    # in benchmarks/test_simulate.py, not asserted here)
    assert int(hits) >= 1 and int(misses) == 0, again.stdout


def test_a_stale_or_corrupt_cache_file_is_regenerated_with_a_warning(tmp_path, monkeypatch):
    monkeypatch.setenv("RIDELAB_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(cache, "_MODULES", {})
    structure = structure_of(_system())
    path = tmp_path / f"k_{structure.key()}.py"
    path.write_text("this is not the generated kernel")
    with pytest.warns(RuntimeWarning, match="stale or corrupt; regenerated"):
        mod = cache.load_module(structure)
    assert hasattr(mod, "rk4") and "def rhs(" in path.read_text()
    path.write_bytes(b"\xff\xfe garbage")  # not even UTF-8
    monkeypatch.setattr(cache, "_MODULES", {})
    with pytest.warns(RuntimeWarning, match="regenerated"):
        cache.load_module(structure)
