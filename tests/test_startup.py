"""Start-up of a new process: a first ``simulate`` on a cached model imports and compiles
nothing it does not need, and the equilibrium a new process reads from the kernel cache is the
one scipy finds.

The subprocess tests assert on what is imported (``sys.modules``) and what numba compiles
(each dispatcher's cache hits and misses), never on wall time. The equilibrium cache is
checked against ``scipy.optimize.fsolve`` on the force balance written here from the
elements' static laws (independent of :mod:`ridelab.model.equilibrium`).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import fsolve

import ridelab as rl
from ridelab.kernels import cache
from ridelab.model import equilibrium as eqm
from ridelab.model.geometry import geometry

SRC = str(Path(rl.__file__).resolve().parents[1])

# a new process: the documented first call, then a report of what it loaded and compiled
_CHILD = r"""
import json, logging, sys
logging.basicConfig(level=logging.INFO, format="%(message)s")
import ridelab as rl
car = rl.preset("elantra-quarter-car")
res = rl.simulate(car, rl.road.bump(0.05, start=0.1, duration=0.1), speed=20.0, duration=1.0)
from numba.core.dispatcher import Dispatcher
system = rl.assemble(car, speed=20.0)
compiled = {}
for mod in [m for n, m in list(sys.modules.items()) if m is not None]:
    for name, obj in list(vars(mod).items()):
        if isinstance(obj, Dispatcher) and obj.overloads:
            st = obj.stats
            compiled[f"{mod.__name__}.{name}"] = [sum(st.cache_hits.values()),
                                                  sum(st.cache_misses.values())]
print(json.dumps({
    "modules": sorted(sys.modules),
    "compiled": compiled,
    "kernel": system.kernel.module.__name__,
    "q": system.equilibrium.q.tolist(),
    "y": [float(abs(row).max()) for row in res.output_values],
}))
"""

# imported only by analyses that need them, never by a first simulate
NOT_IMPORTED = (
    "matplotlib", "xarray", "pandas", "pydantic", "sympy",
    "scipy.optimize", "scipy.integrate", "scipy.signal", "scipy.interpolate", "scipy.stats",
    "ridelab.plot", "ridelab.nonlinear", "ridelab.spectral", "ridelab.optimization",
    "ridelab.kernels.primitives", "ridelab.kernels.primitives_periodic",
)  # fmt: skip


def _run(cache_dir: Path) -> tuple[dict, str]:
    env = {**os.environ, "RIDELAB_CACHE_DIR": str(cache_dir), "PYTHONPATH": SRC,
           "NUMBA_NUM_THREADS": "1"}  # fmt: skip
    proc = subprocess.run([sys.executable, "-c", _CHILD], env=env, capture_output=True,
                          text=True, timeout=300, check=False)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1]), proc.stderr


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A cold process (empty private cache), then a warm one on the cache it left."""
    root = tmp_path_factory.mktemp("startup-cache")
    return _run(root), _run(root)


def _notices(stderr: str) -> list[str]:
    return [ln for ln in stderr.splitlines() if ln.startswith("ridelab: compiling")]


def test_a_cold_process_compiles_the_rk4_kernel_once_and_says_so(runs):
    (cold, stderr), _ = runs
    kernel = [k for k in cold["compiled"] if k.startswith(cold["kernel"])]
    assert kernel == [f"{cold['kernel']}.rk4"]  # only the primitive the call needs
    assert cold["compiled"][kernel[0]] == [0, 1]  # compiled here, not loaded
    notices = _notices(stderr)
    assert len(notices) == 1 and "time-domain" in notices[0], stderr


def test_a_warm_process_imports_and_compiles_nothing_it_does_not_need(runs):
    (cold, _), (warm, stderr) = runs
    loaded = set(warm["modules"])
    assert not [m for m in NOT_IMPORTED if m in loaded]
    # every numba function of the process came from the cache: no compilation at all
    assert warm["compiled"] == {f"{warm['kernel']}.rk4": [1, 0]}
    assert _notices(stderr) == []
    # the same equilibrium and the same response as the process that solved and compiled
    assert warm["q"] == cold["q"] and warm["y"] == cold["y"]


def _independent_equilibrium(model, speed: float) -> np.ndarray:
    geo = geometry(model)

    def balance(q):
        d = geo.G @ q
        f = np.array(
            [e.static_force(di, speed=speed) for e, di in zip(model.elements, d, strict=True)]
        )
        return geo.G.T @ f - geo.gravity_force

    with warnings.catch_warnings():  # "not making good progress": at the last digits
        warnings.simplefilter("ignore", RuntimeWarning)
        q = fsolve(balance, np.zeros(len(model.dof_names)), xtol=1e-13)
    assert np.max(np.abs(balance(q))) <= 1e-9 * np.max(np.abs(geo.gravity_force))
    return q


@pytest.fixture
def private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.ENV_VAR, str(tmp_path))
    eqm._memoized_equilibrium.cache_clear()
    yield tmp_path
    eqm._memoized_equilibrium.cache_clear()


@pytest.mark.parametrize("name", ["elantra-quarter-car", "seed000-calibrated-half-car"])
def test_the_cached_equilibrium_is_the_one_scipy_finds(private_cache, name):
    model = rl.preset(name)
    first = rl.model.static_equilibrium(model).q  # solved, then stored
    stored = list((private_cache / "equilibria").glob("*.sealed"))
    assert len(stored) == 1
    eqm._memoized_equilibrium.cache_clear()  # as a new process: read from the cache
    again = rl.model.static_equilibrium(model).q
    oracle = _independent_equilibrium(model, 0.0)
    scale = np.max(np.abs(oracle))
    assert np.array_equal(again, first)
    assert np.max(np.abs(again - oracle)) <= 1e-9 * scale


def test_a_tampered_or_wrong_cached_equilibrium_is_not_used(private_cache):
    model = rl.preset("elantra-quarter-car")
    good = rl.model.static_equilibrium(model).q
    (entry,) = (private_cache / "equilibria").glob("*.sealed")
    # sealed but wrong (not an equilibrium): rejected by its residual, solved anew
    cache.write_sealed("equilibria", entry.stem, json.dumps({"q": (good + 0.01).tolist()}).encode())
    eqm._memoized_equilibrium.cache_clear()
    assert np.array_equal(rl.model.static_equilibrium(model).q, good)
    # tampered bytes: the seal does not match, the entry is discarded and solved anew
    blob = bytearray(entry.read_bytes())
    blob[-3] ^= 0x01
    entry.write_bytes(bytes(blob))
    assert cache.read_sealed("equilibria", entry.stem) is None
    eqm._memoized_equilibrium.cache_clear()
    assert np.array_equal(rl.model.static_equilibrium(model).q, good)
    assert cache.read_sealed("equilibria", entry.stem) is not None  # stored again


def test_a_model_change_is_a_different_cache_entry():
    model = rl.preset("elantra-quarter-car")
    k = eqm._content_key(model, 0.0)
    assert k == eqm._content_key(rl.preset("elantra-quarter-car"), 0.0)
    assert k != eqm._content_key(model, 1.0)
    changed = model.replace({"suspension.k1": model.get("suspension.k1") * (1 + 1e-15)})
    assert eqm._content_key(changed, 0.0) != k
    # one digit of the tyre stiffness: another entry, and another equilibrium
    assert eqm._content_key(model.replace({"tyre.k": model.get("tyre.k") + 1.0}), 0.0) != k


@pytest.mark.parametrize(
    "kw", [{}, {"cs": 0.0, "ct": 0.0, "gravity": 0.0}, {"lift_off": True, "ct": 100.0}]
)
def test_the_shared_structure_quarter_car_is_the_one_built_from_elements(kw):
    """tests/timedomain's linear quarter car reuses the Elantra preset's structure (one
    compiled kernel less): its right-hand side equals that of the same car built from a
    linear spring-damper and a tyre, on random states and road inputs."""
    from timedomain.conftest import _elements_quarter_car, linear_quarter_car

    full = {"cs": 1000.0, "ct": 0.0, "lift_off": False, "gravity": 9.81, "ks": 16000.0,
            "kt": 160000.0, "ms": 250.0, "mu": 35.0, **kw}  # fmt: skip
    a = rl.assemble(linear_quarter_car(**kw), speed=20.0)
    b = rl.assemble(_elements_quarter_car(**full), speed=20.0)
    assert a.state_names == b.state_names
    np.testing.assert_allclose(a.equilibrium.q, b.equilibrium.q, rtol=1e-12, atol=0)
    rng = np.random.default_rng(7)
    X = b.x_static + rng.normal(scale=0.05, size=(40, b.n_x))
    R, RD = rng.normal(scale=0.05, size=(40, 1)), rng.normal(size=(40, 1))
    da = np.array([a.rhs(0.0, x, r, rd) for x, r, rd in zip(X, R, RD, strict=True)])
    db = np.array([b.rhs(0.0, x, r, rd) for x, r, rd in zip(X, R, RD, strict=True)])
    assert np.max(np.abs(da - db)) <= 1e-12 * np.max(np.abs(db))  # measured 0


def test_a_linear_analysis_does_not_load_numba(tmp_path):
    """The equilibrium cache lives in the kernel layer: a linear analysis in a new process
    neither loads numba for it nor writes an entry."""
    code = ("import json, sys, ridelab as rl; m = rl.modes(rl.preset('elantra-quarter-car')); "
            "print(json.dumps(sorted(sys.modules)))")  # fmt: skip
    env = {**os.environ, "RIDELAB_CACHE_DIR": str(tmp_path), "PYTHONPATH": SRC}
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=120, check=True)  # fmt: skip
    loaded = set(json.loads(proc.stdout))
    assert "numba" not in loaded and "ridelab.kernels" not in loaded
    assert not (tmp_path / "equilibria").exists()


def test_the_equilibrium_entries_are_capped(private_cache, monkeypatch):
    """A parameter study writes one entry per model: beyond the cap the oldest go."""
    monkeypatch.setattr(eqm, "_KEEP", 3)
    car = rl.preset("elantra-quarter-car")
    folder = private_cache / "equilibria"
    names = []
    for i in range(5):
        model = car.replace({"body.mass": 200.0 + i})
        rl.model.static_equilibrium(model)
        names.append(f"q_{eqm._content_key(model, 0.0)}.sealed")
        os.utime(folder / names[-1], ns=(i * 10**9, i * 10**9))  # a distinct age each
    assert sorted(p.name for p in folder.iterdir()) == sorted(names[-3:])
