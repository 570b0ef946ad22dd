"""Start-up benchmarks (issue 23): what a user waits for in a new process. Times are printed
and go to ``benchmark.extra_info``; no timed asserts. Every number is a fresh Python process
(``subprocess``), the contenders started in turn in every round.

- **A new process, warm cache**: ``import ridelab`` + ``rl.preset("elantra-quarter-car")`` +
  the first ``rl.simulate`` (a 1 s bump run at 20 m/s, the call of ``tests/test_startup.py``)
  on a kernel cache that already holds the model — target ≤ 0.5 s. Beside it, the floor that
  no ridelab change removes: the interpreter alone (``python -c pass``), ``import numpy``,
  ``import numba``, and numba's first call of a trivial ``@njit(cache=True)`` function loaded
  from numba's cache (its typing and target registries are built on the first call in a
  process, whatever the function).
- **The first periodic analysis on a new model structure**: ``rl.harmonic_balance`` (H = 16)
  and ``rl.nonlinear.shooting`` of seed 002's quarter car at 4 Hz, 1 cm, each in a new process
  with an empty kernel cache (a temporary ``RIDELAB_CACHE_DIR``): the first call (compilation of the
  model's kernel and of the primitives it calls) and, in the same process, the second call
  (the analysis alone) — target ≤ 3 s for the first.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import numpy as np

import ridelab as rl

SRC = str(Path(rl.__file__).resolve().parents[1])
ROUNDS = 3

_FIRST_SIMULATE = """
import time
t0 = time.perf_counter()
import ridelab as rl
t1 = time.perf_counter()
car = rl.preset("elantra-quarter-car")
t2 = time.perf_counter()
rl.simulate(car, rl.road.bump(0.05, start=0.1, duration=0.1), speed=20.0, duration=1.0)
t3 = time.perf_counter()
import sys
print(t1 - t0, t2 - t1, t3 - t2, t3 - t0, int("numba" in sys.modules))
"""

_NUMBA_CALL = """
import time
t0 = time.perf_counter()
import numba
t1 = time.perf_counter()


@numba.njit(cache=True)
def inc(x):
    return x + 1


inc(1)
t2 = time.perf_counter()
print(t1 - t0, t2 - t1, sum(inc.stats.cache_hits.values()))
"""

_FIRST_PERIODIC = """
import time
import ridelab as rl
car = rl.preset("bifurcation-quarter-car")
fn = {fn}
t0 = time.perf_counter()
fn(car, 4.0, 0.01, harmonics=16)
t1 = time.perf_counter()
fn(car, 4.0, 0.01, harmonics=16)
print(t1 - t0, time.perf_counter() - t1)
"""


def _python(code: str, env: dict | None = None) -> tuple[float, list[float]]:
    """Wall time of a new process running ``code``, and the numbers it printed."""
    import time

    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True, timeout=600)  # fmt: skip
    wall = time.perf_counter() - t0
    return wall, [float(v) for v in out.stdout.split()]


def _span(values) -> str:
    return f"{min(values):.2f}–{max(values):.2f}"


def test_new_process_first_simulate_warm_cache(benchmark, tmp_path):
    env = {**os.environ, "PYTHONPATH": SRC, "RIDELAB_CACHE_DIR": str(tmp_path / "cache")}
    script = tmp_path / "njit_call.py"
    script.write_text(textwrap.dedent(_NUMBA_CALL))
    first = textwrap.dedent(_FIRST_SIMULATE)
    _python(first, env)  # fills the kernel cache (compiles the model once)
    subprocess.run([sys.executable, str(script)], env=env, check=True, capture_output=True)
    rows: dict[str, list] = {"pass": [], "numpy": [], "numba": [], "njit": [], "ridelab": []}
    for _ in range(ROUNDS):  # the contenders in turn in every round
        rows["pass"].append(_python("pass", env)[0])
        rows["numpy"].append(_python("import numpy", env)[0])
        rows["numba"].append(_python("import numba", env)[0])
        import time

        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, str(script)], env=env, check=True,
                             capture_output=True, text=True)  # fmt: skip
        rows["njit"].append((time.perf_counter() - t0, *map(float, out.stdout.split())))
        rows["ridelab"].append(_python(first, env))
    benchmark.pedantic(lambda: None, rounds=1, iterations=1)
    wall = [w for w, _ in rows["ridelab"]]
    inner = np.array([v for _, v in rows["ridelab"]])
    njit_wall = [r[0] for r in rows["njit"]]
    njit_in = [r[1] + r[2] for r in rows["njit"]]
    assert all(r[3] >= 1 for r in rows["njit"])  # loaded from numba's cache, not compiled
    info = {
        "new_process_first_simulate_wall_s": wall,
        "in_process_import_preset_simulate_s": inner[:, 3].tolist(),
        "import_ridelab_s": inner[:, 0].tolist(),
        "preset_s": inner[:, 1].tolist(),
        "first_simulate_s": inner[:, 2].tolist(),
        "python_pass_s": rows["pass"],
        "import_numpy_wall_s": rows["numpy"],
        "import_numba_wall_s": rows["numba"],
        "numba_cached_njit_first_call_wall_s": njit_wall,
        "numba_import_and_first_call_in_process_s": njit_in,
    }
    benchmark.extra_info.update(info)
    print(
        f"\nnew process, warm cache, import + preset + first simulate: measured "
        f"{_span(wall)} s wall ({_span(inner[:, 3])} s in the process: import ridelab "
        f"{_span(inner[:, 0])}, preset {_span(inner[:, 1])}, first simulate "
        f"{_span(inner[:, 2])}) (target <= 0.5 s)"
        f"\n  floor: python -c pass {_span(rows['pass'])} s, import numpy "
        f"{_span(rows['numpy'])} s, import numba {_span(rows['numba'])} s, numba import + "
        f"first cached @njit call {_span(njit_wall)} s wall ({_span(njit_in)} s in the "
        f"process) — the target sits below numba's own start: not reachable while the first "
        f"call runs compiled numba code"
    )
    assert all(v == 1.0 for v in inner[:, 4])  # the run went through numba (a real floor)


def test_first_periodic_analysis_from_an_empty_cache(benchmark):
    res: dict[str, tuple[float, list[float]]] = {}
    for fn in ("rl.harmonic_balance", "rl.nonlinear.shooting"):
        with tempfile.TemporaryDirectory() as tmp:
            env = {**os.environ, "PYTHONPATH": SRC, "RIDELAB_CACHE_DIR": tmp}
            res[fn] = _python(textwrap.dedent(_FIRST_PERIODIC.format(fn=fn)), env)
    benchmark.pedantic(lambda: None, rounds=1, iterations=1)
    info = {}
    for fn, (wall, (first, second)) in res.items():
        info[f"{fn[3:]}_first_call_s"] = first
        info[f"{fn[3:]}_second_call_s"] = second
        info[f"{fn[3:]}_process_wall_s"] = wall
    benchmark.extra_info.update(info)
    hb, sh = res["rl.harmonic_balance"][1], res["rl.nonlinear.shooting"][1]
    print(
        f"\nfirst periodic analysis on a new structure (empty kernel cache, seed-002 car, "
        f"4 Hz): measured harmonic_balance {hb[0]:.2f} s (then {hb[1]:.2f} s warm), shooting "
        f"{sh[0]:.2f} s (then {sh[1]:.2f} s warm); new process wall "
        f"{res['rl.harmonic_balance'][0]:.2f} / {res['rl.nonlinear.shooting'][0]:.2f} s "
        f"(target <= 3 s for the first call)"
    )
    assert np.isfinite([*hb, *sh]).all()
