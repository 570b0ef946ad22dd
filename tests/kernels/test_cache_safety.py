"""The kernel cache is private and checked (issue 24, items 3, 4, 12, 13).

Each file kind of the cache (the generated ``.py``, numba's ``.nbi`` index and ``.nbc`` data,
a ``.pyc``) truncated or random: the run succeeds with one warning and the same numbers (the
right-hand side of ``m x'' + c x' + k x = 0``, checked against its closed form), the file is
rebuilt or removed, and the next run is silent. Planted code never runs. A folder of another
user or writable by others is refused with one line naming it and the rule, and a private
folder used. A relative ``XDG_CACHE_HOME`` is ignored. Files follow the umask except the key
and the folders, private by design.

Each "run" is a fresh load in this process: a new module whose numba functions read the cache
as a new process would (``_MODULES`` cleared), then one evaluation.
"""

from __future__ import annotations

import importlib.util
import os
import pickle
import shutil
import stat
import sys
import tempfile
import warnings
from pathlib import Path

import numba
import numpy as np
import pytest

import ridelab as rl
from ridelab.kernels import Kernel, cache, trust
from ridelab.kernels.codegen import structure_of
from ridelab.model.builders import forced_oscillator

MASS, K, C = 2.0, 1e4, 50.0
X = np.array([[0.01, 0.2], [-0.02, -0.1], [0.003, 0.0], [1.5, -7.0]])
R = np.zeros((X.shape[0], 1))
#: closed form of the oscillator's right-hand side: [v, −(k x + c v)/m]
EXACT = np.column_stack([X[:, 1], -(K * X[:, 0] + C * X[:, 1]) / MASS])
NOBODY = 65534
is_root = pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0,
                             reason="chown to another uid needs root")  # fmt: skip


@pytest.fixture(scope="module")
def system():
    return rl.assemble(forced_oscillator(k1=K, c=C, mass=MASS))


def _run(system):
    """A fresh load of the kernel and one evaluation: (ẋ, ridelab cache warnings, kernel)."""
    cache._MODULES.clear()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        kernel = Kernel(system)
        ok, XD, _ = kernel.evaluate(X, R, R)
    assert ok
    msgs = [str(w.message) for w in caught if "ridelab kernel cache" in str(w.message)]
    return XD, msgs, kernel


def _hits_misses(kernel):
    st = kernel.module.evaluate.stats
    return sum(st.cache_hits.values()), sum(st.cache_misses.values())


@pytest.fixture(scope="module")
def primed(system, tmp_path_factory):
    """A cache folder holding the oscillator's module and its compiled ``evaluate``."""
    root = tmp_path_factory.mktemp("primed") / "cache"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(cache.ENV_VAR, str(root))
        mp.setattr(cache, "_MODULES", {})
        XD, msgs, _ = _run(system)
    assert msgs == []
    return root, XD


@pytest.fixture
def env(tmp_path, monkeypatch):
    """Isolated environment: the fallback folders under ``tmp_path/tmp``, no memo."""
    (tmp_path / "tmp").mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    monkeypatch.setattr(cache, "_MODULES", {})
    monkeypatch.setattr(cache, "_SCRATCH", [])
    return monkeypatch


@pytest.fixture
def copied(primed, tmp_path, env):
    """A copy of the primed cache (key included), in use."""
    root = tmp_path / "cache"
    shutil.copytree(primed[0], root)
    env.setenv(cache.ENV_VAR, str(root))
    return root


def _key(system):
    return structure_of(system).key()


def _pyc_path(root: Path, key: str) -> Path:
    return Path(importlib.util.cache_from_source(str(root / f"k_{key}.py")))


def _valid_pyc(source_path: Path, code_text: str) -> bytes:
    """A ``.pyc`` that Python's importer would accept for ``source_path`` (its header matches
    the file's mtime and size) holding ``code_text``."""
    from importlib._bootstrap_external import _code_to_timestamp_pyc  # type: ignore

    st = source_path.stat()
    code = compile(code_text, str(source_path), "exec")
    return bytes(_code_to_timestamp_pyc(code, int(st.st_mtime), st.st_size))


def _file_of_kind(root: Path, key: str, kind: str) -> Path:
    if kind == ".py":
        return root / f"k_{key}.py"
    if kind == ".pyc":  # ridelab never writes one: make the one Python's importer would
        path = _pyc_path(root, key)
        path.parent.mkdir(exist_ok=True)
        source = root / f"k_{key}.py"
        path.write_bytes(_valid_pyc(source, source.read_text()))
        return path
    (found,) = (root / "compiled").glob(f"ridelab_kernel_{key}.evaluate-*{kind}")
    return found


_RULE = {
    ".py": "was stale or corrupt; regenerated",
    ".nbi": "failed its integrity check",
    ".nbc": "failed its integrity check",
    ".pyc": "is compiled Python that ridelab never writes or runs; removed unread",
}


@pytest.mark.parametrize("damage", ["truncated", "random"])
@pytest.mark.parametrize("kind", [".py", ".nbi", ".nbc", ".pyc"])
def test_a_damaged_cache_file_is_discarded_with_one_warning(system, primed, copied, kind,
                                                            damage):  # fmt: skip
    key = _key(system)
    path = _file_of_kind(copied, key, kind)
    blob = path.read_bytes()
    rng = np.random.default_rng(24)
    path.write_bytes(blob[: len(blob) // 2] if damage == "truncated" else rng.bytes(len(blob)))
    XD, msgs, kernel = _run(system)
    assert len(msgs) == 1 and _RULE[kind] in msgs[0] and str(path) in msgs[0], msgs
    np.testing.assert_allclose(XD, EXACT, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(XD, primed[1])  # the same numbers as the undamaged cache
    if kind == ".pyc":
        assert not path.exists()
    elif kind == ".py":
        assert path.read_bytes() == blob  # regenerated
    else:  # recompiled and sealed anew
        secret = (copied / trust.KEY_NAME).read_bytes()
        assert trust.unseal(secret, path.name, path.read_bytes()) is not None
    XD2, msgs2, kernel2 = _run(system)
    assert msgs2 == [] and np.array_equal(XD2, XD)
    assert _hits_misses(kernel2) == (1, 0)  # the rebuilt file is trusted and loaded


class _Plant:
    """Unpickling it creates the file ``marker`` (what a planted pickle could do)."""

    def __init__(self, marker: str) -> None:
        self.marker = marker

    def __reduce__(self):
        return (open, (self.marker, "w"))


def _plant(root: Path, key: str, how: str, marker: Path) -> tuple[Path, bool]:
    """Plant code that creates ``marker`` if it runs; returns (path, whether ridelab is to
    warn about it)."""
    payload = pickle.dumps(numba.__version__) + pickle.dumps(_Plant(str(marker)))
    code = f"open({str(marker)!r}, 'w').close()\n"
    if how == "stock numba index":
        (path,) = (root / "compiled").glob(f"ridelab_kernel_{key}.evaluate-*.nbi")
        path.write_bytes(payload)
    elif how == "forged seal":
        (path,) = (root / "compiled").glob(f"ridelab_kernel_{key}.evaluate-*.nbi")
        path.write_bytes(trust.seal(os.urandom(32), path.name, payload))
    elif how == "numba's own location":  # where stock numba would look: never read
        path = root / "__pycache__" / f"k_{key}.evaluate-816.py311.nbi"
        path.parent.mkdir(exist_ok=True)
        path.write_bytes(payload)
        return path, False
    elif how == "module source":
        path = root / f"k_{key}.py"
        path.write_text(code)
    else:  # a .pyc with a header matching the cached source
        path = _pyc_path(root, key)
        path.parent.mkdir(exist_ok=True)
        path.write_bytes(_valid_pyc(root / f"k_{key}.py", code))
    return path, True


PLANTS = ["stock numba index", "forged seal", "numba's own location", "module source", "pyc"]


@pytest.mark.parametrize("how", PLANTS)
def test_a_planted_file_never_runs(system, primed, copied, tmp_path, how):
    marker = tmp_path / "planted-code-ran"
    # the plant is live: unpickled (or executed) it creates the marker
    pickle.loads(pickle.dumps(_Plant(str(marker))))
    assert marker.exists()
    marker.unlink()
    path, warned = _plant(copied, _key(system), how, marker)
    XD, msgs, _ = _run(system)
    assert not marker.exists()
    assert len(msgs) == int(warned) and all(str(path) in m for m in msgs), msgs
    np.testing.assert_array_equal(XD, primed[1])
    np.testing.assert_allclose(XD, EXACT, rtol=1e-15, atol=0)


def _refused(system, root: Path, rule: str):
    XD, msgs, kernel = _run(system)
    np.testing.assert_allclose(XD, EXACT, rtol=1e-15, atol=0)
    assert len(msgs) == 1 and "\n" not in msgs[0], msgs
    assert msgs[0].startswith(f"ridelab kernel cache: {root} ") and rule in msgs[0], msgs[0]
    used = Path(kernel.module.__file__).parent
    assert used != root and "using the private folder" in msgs[0] and str(used) in msgs[0]
    return used, msgs[0]


def _private(folder: Path) -> bool:
    st = folder.stat()
    return st.st_uid == os.geteuid() and stat.S_IMODE(st.st_mode) == 0o700


@pytest.mark.parametrize("mode", [0o777, 0o1777, 0o720], ids=oct)
def test_a_cache_folder_writable_by_others_is_refused(system, tmp_path, env, mode):
    root = tmp_path / "shared"
    root.mkdir()
    root.chmod(mode)
    env.setenv(cache.ENV_VAR, str(root))
    rule = f"is writable by group or others (mode {mode:04o})"
    fallback = tmp_path / "tmp" / f"ridelab-kernels-{os.geteuid()}"
    if mode == 0o777:  # a whole run on the fallback (the others: the folder chosen)
        used, msg = _refused(system, root, rule)
        _, again, _ = _run(system)
        assert again == []  # one warning per process
    else:
        with pytest.warns(RuntimeWarning) as rec:
            used = cache.cache_dir()
        (msg,) = [str(w.message) for w in rec]
        assert msg.startswith(f"ridelab kernel cache: {root} {rule}") and str(used) in msg
    assert used == fallback and _private(used)
    assert "a kernel cache must be writable by its owner only" in msg and "\n" not in msg
    assert not list(root.iterdir())  # nothing written into the refused folder


@is_root
def test_a_folder_of_another_user_is_refused_and_its_plants_never_run(system, primed, tmp_path,
                                                                      env):  # fmt: skip
    """The multi-user case: a folder prepared by another account (uid 65534), holding a
    planted module, a planted numba index and a planted .pyc."""
    root = tmp_path / "theirs"
    shutil.copytree(primed[0], root)
    key, marker = _key(system), tmp_path / "planted-code-ran"
    for how in ("stock numba index", "module source", "pyc"):
        _plant(root, key, how, marker)
    for p in [root, *root.rglob("*")]:
        os.chown(p, NOBODY, NOBODY)
    env.setenv(cache.ENV_VAR, str(root))
    used, msg = _refused(system, root, f"is owned by uid {NOBODY}, not by this user (uid 0)")
    assert not marker.exists() and _private(used)
    # the fallback itself prepared by the other account: a fresh private folder instead
    stable = used
    shutil.rmtree(stable)
    stable.mkdir(mode=0o700)
    os.chown(stable, NOBODY, NOBODY)
    cache._WARNED.clear()
    used2, _ = _refused(system, root, "is owned by uid")
    assert used2.parent == stable.parent and used2.name.startswith("ridelab-kernels-")
    assert used2 != stable and _private(used2) and not marker.exists()


def test_a_relative_xdg_cache_home_is_ignored(tmp_path, env):
    env.delenv(cache.ENV_VAR, raising=False)
    env.setenv("HOME", str(tmp_path / "home"))
    env.setenv("XDG_CACHE_HOME", "relcache")
    env.chdir(tmp_path)
    assert cache.cache_dir() == tmp_path / "home" / ".cache" / "ridelab" / "kernels"
    assert not (tmp_path / "relcache").exists()
    env.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))  # an absolute one is used
    assert cache.cache_dir() == tmp_path / "xdg" / "ridelab" / "kernels"


def test_an_unusable_home_or_a_read_only_cache_falls_back(tmp_path, env):
    env.delenv(cache.ENV_VAR, raising=False)
    env.delenv("XDG_CACHE_HOME", raising=False)
    env.setenv("HOME", "/proc/no-such-home")  # cannot be created, even by root
    with pytest.warns(RuntimeWarning) as rec:
        got = cache.cache_dir()
    fallback = tmp_path / "tmp" / f"ridelab-kernels-{os.geteuid()}"
    (msg,) = [str(w.message) for w in rec]
    assert got == fallback and _private(got)
    assert msg.startswith("ridelab kernel cache: /proc/no-such-home/.cache/ridelab/kernels "
                          "cannot be created or written")  # fmt: skip
    # a read-only cache (EROFS; simulated: root writes through a mode 0500 folder)
    ro = tmp_path / "ro"
    ro.mkdir(mode=0o700)
    env.setenv(cache.ENV_VAR, str(ro))
    real_open = os.open

    def read_only(path, *a, **kw):
        if Path(path).parent == ro:
            raise OSError(30, "Read-only file system", str(path))
        return real_open(path, *a, **kw)

    env.setattr(cache.os, "open", read_only)
    with pytest.warns(RuntimeWarning, match=f"{ro} cannot be created or written "
                                            r"\(Read-only file system\)"):  # fmt: skip
        assert cache.cache_dir() == fallback


def test_files_follow_the_umask_the_key_and_folders_are_private(system, tmp_path, env):
    root = tmp_path / "cache"
    env.setenv(cache.ENV_VAR, str(root))
    old = os.umask(0o002)
    try:
        XD, msgs, _ = _run(system)
    finally:
        os.umask(old)
    assert msgs == []
    np.testing.assert_allclose(XD, EXACT, rtol=1e-15, atol=0)
    modes = {p.relative_to(root).as_posix(): stat.S_IMODE(p.stat().st_mode)
             for p in [root, *root.rglob("*")]}  # fmt: skip
    key = _key(system)
    assert modes.pop(".") == 0o700 and modes.pop("compiled") == 0o700  # private by design
    assert modes.pop(trust.KEY_NAME) == 0o600  # the secret, whatever the umask
    assert modes.pop(f"k_{key}.py") == 0o664
    assert len(modes) == 4 and set(modes.values()) == {0o664}, modes  # .nbi, .nbc of
    # evaluate and of the right-hand side it calls (rhs_once)


def test_a_key_file_that_is_not_private_is_replaced(system, primed, copied):
    keyfile = copied / trust.KEY_NAME
    keyfile.chmod(0o644)
    XD, msgs, kernel = _run(system)
    assert len(msgs) == 1 and f"{keyfile} was not a private key file" in msgs[0], msgs
    assert "(4 file(s)) discarded" in msgs[0]
    assert stat.S_IMODE(keyfile.stat().st_mode) == 0o600
    assert keyfile.read_bytes() != (primed[0] / trust.KEY_NAME).read_bytes()
    np.testing.assert_array_equal(XD, primed[1])
    assert _hits_misses(kernel) == (0, 1)  # sealed under the old key: silently recompiled
    _, again, kernel2 = _run(system)
    assert again == [] and _hits_misses(kernel2) == (1, 0)


def test_the_kernel_module_is_not_imported_and_leaves_no_bytecode(system, copied):
    _, msgs, kernel = _run(system)
    assert msgs == [] and not (copied / "__pycache__").exists()
    assert kernel.module.__file__ == str(copied / f"k_{_key(system)}.py")
    assert sys.modules[kernel.module.__name__] is kernel.module


def test_no_ridelab_module_uses_numbas_unchecked_cache():
    """Issue 24: every numba function of the package either has no disk cache or the
    verified one; numba's own cache=True would unpickle files nobody checked."""
    import importlib
    import pkgutil

    from numba.core.caching import FunctionCache
    from numba.core.registry import CPUDispatcher

    import ridelab
    from ridelab.kernels.trust import VerifiedCache

    unchecked, verified = [], []
    for info in pkgutil.walk_packages(ridelab.__path__, "ridelab."):
        if info.name.startswith(("ridelab.studies", "ridelab.cli")):
            continue  # no numba there; importing the studies is slow
        mod = importlib.import_module(info.name)
        for name, obj in vars(mod).items():
            if isinstance(obj, CPUDispatcher) and obj.__module__ == info.name:
                cache = getattr(obj, "_cache", None)
                if isinstance(cache, VerifiedCache):
                    verified.append(f"{info.name}.{name}")
                elif isinstance(cache, FunctionCache):
                    unchecked.append(f"{info.name}.{name}")
    assert not unchecked, unchecked
    assert "ridelab.kernels.spectra.mean_power" in verified
