"""The on-disk cache of generated kernel modules: private, and checked before anything is run.

Each structure's module is written once to ``<cache>/k_<key>.py``, atomically (a temporary
file renamed into place, so two processes generating the same kernel at once both succeed);
numba's compiled code is kept in ``<cache>/compiled/``, sealed by
:mod:`~ridelab.kernels.trust`, so a new process loads it in milliseconds.

``<cache>`` is ``$RIDELAB_CACHE_DIR``, else ``$XDG_CACHE_HOME/ridelab/kernels`` (an absolute
``XDG_CACHE_HOME`` only: the XDG specification makes a relative one invalid, and it is
ignored), else ``~/.cache/ridelab/kernels``. It is created with mode 0700 and must be a
folder of this user that neither group nor others can write; a folder that breaks that rule
(or cannot be created or written: an unusable home, a read-only file system) is refused with
one warning naming it and the rule, and a private folder is used instead:
``<tmp>/ridelab-kernels-<uid>`` under the same rule, else a fresh :func:`tempfile.mkdtemp`
folder for this process.

Nothing in the cache is run or unpickled unchecked:

* the module is executed from the source ridelab generates in this process (the file is
  only compared with it, rewritten when it differs, with one warning), never imported, so no
  bytecode (``.pyc``) is read or written; a ``.pyc`` of a kernel found in the cache is
  deleted with one warning;
* numba's index and data files (``*.nbi``, ``*.nbc``) carry an HMAC-SHA256 under the user's
  secret key (``<cache>/cache-key``, mode 0600), checked on the bytes read before they are
  unpickled; one that does not match is deleted with one warning and recompiled.

numba's own disk cache (``cache=True``, ``NUMBA_CACHE_DIR``) is not used for the kernels:
it would unpickle unchecked files. The cache folders and the key are private by design; the
module and compiled-code files follow the umask.
"""

from __future__ import annotations

import atexit
import importlib.machinery
import os
import secrets
import shutil
import stat
import sys
import tempfile
import threading
import warnings
from pathlib import Path
from types import ModuleType

from ridelab.errors import RidelabError
from ridelab.kernels.codegen import Structure, generate_source
from ridelab.kernels.trust import attach, seal, secret_key, unseal

__all__ = ["cache_dir", "compiled_dir", "load_module", "read_sealed", "write_sealed", "ENV_VAR"]

#: environment variable naming the cache folder (checked like the default one)
ENV_VAR = "RIDELAB_CACHE_DIR"

_MODULES: dict[str, ModuleType] = {}
_LOCK = threading.Lock()
_WARNED: set[str] = set()
_SCRATCH: list[Path] = []  # this process's mkdtemp fallback, if it needed one


def _warn_once(message: str) -> None:
    if message not in _WARNED:
        _WARNED.add(message)
        warnings.warn(f"ridelab kernel cache: {message}", RuntimeWarning, stacklevel=4)


def _configured() -> tuple[Path | None, str | None]:
    """The folder the environment asks for, or ``(None, why)`` when none is usable."""
    env = os.environ.get(ENV_VAR)
    if env:
        return Path(os.path.abspath(os.path.expanduser(env))), None
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg and os.path.isabs(xdg):
        return Path(xdg) / "ridelab" / "kernels", None
    try:
        home = Path.home()
    except (RuntimeError, KeyError) as exc:  # no HOME and no password entry
        return None, f"the home folder is unusable ({exc})"
    if not home.is_absolute():
        return None, f"the home folder {str(home)!r} is not an absolute path"
    return home / ".cache" / "ridelab" / "kernels", None


def _refusal(path: Path) -> str | None:
    """Why ``path`` (an existing folder) cannot hold this user's kernel cache, or ``None``."""
    st = os.stat(path)
    if not stat.S_ISDIR(st.st_mode):
        return f"{path} is not a folder"
    if not hasattr(os, "geteuid"):  # no POSIX ownership (Windows): the ACLs decide
        return None
    uid = os.geteuid()
    if st.st_uid != uid:
        return (f"{path} is owned by uid {st.st_uid}, not by this user (uid {uid}): a kernel "
                "cache must be the user's own folder")  # fmt: skip
    if st.st_mode & 0o022:
        return (f"{path} is writable by group or others (mode {stat.S_IMODE(st.st_mode):04o}):"
                " a kernel cache must be writable by its owner only")  # fmt: skip
    return None


def _usable(path: Path) -> str | None:
    """Create ``path`` (mode 0700) if needed and check it; why it is unusable, or ``None``."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            path.mkdir(mode=0o700)
        except FileExistsError:
            pass
        problem = _refusal(path)
        if problem is None:  # writable? (a read-only file system, a folder of mode 0500)
            probe = path / f".probe-{secrets.token_hex(6)}"
            os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
            probe.unlink()
    except OSError as exc:
        return f"{path} cannot be created or written ({exc.strerror or exc})"
    return problem


def _fallback() -> Path:
    """The private folder used when the configured one is refused."""
    if _SCRATCH:
        return _SCRATCH[0]
    tmp = Path(tempfile.gettempdir())
    user = os.geteuid() if hasattr(os, "geteuid") else os.getlogin()
    stable = tmp / f"ridelab-kernels-{user}"
    if (_usable(stable) or _usable(stable / "compiled")) is None:
        return stable
    try:
        scratch = Path(tempfile.mkdtemp(prefix="ridelab-kernels-"))  # 0700, fresh
        (scratch / "compiled").mkdir(mode=0o700)
    except OSError as exc:
        raise RidelabError(
            f"ridelab kernel cache: no private folder could be made in {tmp} ({exc.strerror})"
        ) from exc
    _SCRATCH.append(scratch)
    atexit.register(shutil.rmtree, scratch, ignore_errors=True)
    return scratch


def cache_dir() -> Path:
    """The folder of the generated kernels, created (mode 0700) and checked on each call.

    Returns
    -------
    Path
        ``$RIDELAB_CACHE_DIR``, else ``$XDG_CACHE_HOME/ridelab/kernels`` (absolute values
        only), else ``~/.cache/ridelab/kernels`` — when it is this user's folder, not
        writable by group or others, and writable; otherwise (one warning naming the folder
        and the rule) the private ``<tmp>/ridelab-kernels-<uid>``, else a fresh private
        temporary folder of this process.
    """
    path, problem = _configured()
    if path is not None:
        problem = _usable(path) or _usable(path / "compiled")
        if problem is None:
            return path
    fallback = _fallback()
    _warn_once(f"{problem}; using the private folder {fallback} instead")
    return fallback


def compiled_dir(root: Path) -> Path:
    """The folder of numba's sealed compiled code in the cache ``root`` (checked with the
    root by :func:`cache_dir`)."""
    return root / "compiled"


def _write_atomically(path: Path, text: str) -> None:
    """Write ``text`` to a unique temporary file beside ``path`` (mode 0666 less the umask)
    and rename it into place."""
    tmp = path.with_name(f".{path.stem}-{secrets.token_hex(8)}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _check_source(path: Path, source: str) -> None:
    """Make ``path`` hold exactly ``source`` (one warning when it held something else)."""
    try:
        current: str | None = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        current = None
    except (OSError, UnicodeDecodeError):
        current = ""  # unreadable: regenerate, with the warning
    if current != source:
        if current is not None:
            warnings.warn(
                f"ridelab kernel cache: {path} was stale or corrupt; regenerated",
                RuntimeWarning,
                stacklevel=4,
            )
        _write_atomically(path, source)


def _remove_bytecode(path: Path) -> None:
    """Delete compiled Python of the module ``path`` (ridelab neither writes nor reads it)."""
    pycache = path.parent / "__pycache__"
    try:
        found = sorted(pycache.glob(f"{path.stem}.*.pyc"))
    except OSError:
        return
    for pyc in found:
        try:
            pyc.unlink()
        except FileNotFoundError:
            continue
        except OSError as exc:
            why = f"; could not delete it ({exc.strerror})"
        else:
            why = ""
        warnings.warn(
            f"ridelab kernel cache: {pyc} is compiled Python that ridelab never writes or "
            f"runs; removed unread{why}",
            RuntimeWarning,
            stacklevel=4,
        )


def _execute(name: str, path: Path, source: str, compiled: Path, key: bytes) -> ModuleType:
    """Run ``source`` (as the module ``name`` backed by the file ``path``) and give its numba
    functions the verified cache."""
    mod = ModuleType(name)
    mod.__file__ = str(path)
    mod.__spec__ = importlib.machinery.ModuleSpec(name, None, origin=str(path))
    sys.modules[name] = mod
    try:
        exec(compile(source, str(path), "exec", dont_inherit=True), mod.__dict__)
    except BaseException:
        sys.modules.pop(name, None)
        raise
    attach(mod, compiled, key)
    return mod


def verified(module: ModuleType) -> ModuleType:
    """Give the numba functions of one of ridelab's own modules (compiled with
    ``cache=False``) the verified cache of :func:`cache_dir`, as the generated kernels have:
    numba's own ``cache=True`` would read unchecked pickles from the package folder.

    Parameters
    ----------
    module : module
        The module, right after its functions are defined (before any is called).

    Returns
    -------
    module
    """
    root = cache_dir()
    attach(module, compiled_dir(root), secret_key(root))
    return module


def load_module(structure: Structure) -> ModuleType:
    """The generated module of a structure: from this process's memo, else executed from its
    source (the cache file made to match it) with numba's verified cache.

    Parameters
    ----------
    structure : Structure
        The structure (:func:`~ridelab.kernels.codegen.structure_of`).

    Returns
    -------
    module
        The module ``ridelab_kernel_<key>`` (``__file__`` is the cached source file).
    """
    key = structure.key()
    with _LOCK:
        mod = _MODULES.get(key)
        if mod is not None:
            return mod
        source = generate_source(structure)
        root = cache_dir()
        secret = secret_key(root)
        compiled = compiled_dir(root)
        path = root / f"k_{key}.py"
        _check_source(path, source)
        _remove_bytecode(path)
        mod = _execute(f"ridelab_kernel_{key}", path, source, compiled, secret)
        _MODULES[key] = mod
        return mod


def _sealed_path(root: Path, folder: str, name: str) -> Path:
    if not name.isidentifier() or not folder.isidentifier():  # no path separators, no dots
        raise ValueError(f"sealed cache entry {folder}/{name}: names must be identifiers")
    return root / folder / f"{name}.sealed"


def read_sealed(folder: str, name: str) -> bytes | None:
    """The payload of a small sealed entry of the kernel cache, or ``None``.

    Entries (``<cache>/<folder>/<name>.sealed``) carry an HMAC-SHA256 under the user's
    secret key (:func:`~ridelab.kernels.trust.seal`), checked on the bytes read; an entry
    that is missing, unreadable or does not match is ``None`` (a mismatching one is deleted).
    The payload is data for the caller to parse (never unpickled here).

    Parameters
    ----------
    folder, name : str
        The entry's folder and name in the cache (identifiers).

    Returns
    -------
    bytes or None
    """
    root = cache_dir()
    path = _sealed_path(root, folder, name)
    try:
        blob = path.read_bytes()
    except OSError:
        return None
    payload = unseal(secret_key(root), f"{folder}/{name}", blob)
    if payload is None:
        path.unlink(missing_ok=True)
    return payload


def write_sealed(folder: str, name: str, payload: bytes, *, keep: int | None = None) -> None:
    """Store ``payload`` as the sealed entry ``<cache>/<folder>/<name>.sealed``, atomically
    (see :func:`read_sealed`); a cache that cannot be written is skipped silently.

    Parameters
    ----------
    folder, name : str
        The entry's folder and name in the cache (identifiers).
    payload : bytes
        The data (the caller's own format, e.g. JSON).
    keep : int, optional
        Keep at most this many entries in ``folder``: the least recently written ones beyond
        it are deleted (a parameter study writes one entry per model).
    """
    root = cache_dir()
    path = _sealed_path(root, folder, name)
    blob = seal(secret_key(root), f"{folder}/{name}", payload)
    tmp = path.with_name(f".{path.stem}-{secrets.token_hex(8)}.tmp")
    try:
        path.parent.mkdir(mode=0o700, exist_ok=True)
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "wb") as fh:
            fh.write(blob)
        os.replace(tmp, path)
        if keep is not None:
            _prune(path.parent, keep)
    except OSError:
        tmp.unlink(missing_ok=True)


def _prune(folder: Path, keep: int) -> None:
    """Delete the oldest ``*.sealed`` entries of ``folder`` beyond the newest ``keep``."""
    entries = []
    for entry in os.scandir(folder):
        if entry.name.endswith(".sealed"):
            try:
                entries.append((entry.stat().st_mtime_ns, entry.path))
            except FileNotFoundError:
                continue
    if len(entries) > keep:
        for _, old in sorted(entries)[: len(entries) - keep]:
            Path(old).unlink(missing_ok=True)
