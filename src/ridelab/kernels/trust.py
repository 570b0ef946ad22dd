"""Integrity of the kernel cache: a per-user secret key and keyed hashes of what is cached.

numba's own disk cache stores pickles (an index per function, a data file per compiled
signature) and unpickles whatever it finds beside the source: a damaged file breaks every
later run and a planted one runs as the user. The generated kernel modules therefore do not
use it (their ``_JIT`` options say ``cache=False``); after a module is executed,
:func:`attach` gives each of its compiled functions a :class:`VerifiedCache` instead. It
stores the same index and data files (``*.nbi``, ``*.nbc``) in a folder of the private
kernel cache, each sealed with an HMAC-SHA256 of its name and content under the user's
secret key (:func:`secret_key`, 32 random bytes in a 0600 file of the cache root). A file is
read once, its MAC checked on exactly the bytes read, and only then unpickled; a file whose
MAC does not match — damaged, truncated, planted, written by another user or by stock
numba — is deleted with one warning and the function recompiled (and sealed anew).
"""

from __future__ import annotations

import hashlib
import hmac
import inspect
import io
import os
import pickle
import secrets
import stat
import sys
import warnings
from pathlib import Path
from types import ModuleType
from typing import Any

from numba.core.caching import (
    CompileResultCacheImpl,
    FunctionCache,
    IndexDataCacheFile,
    NullCache,
    _CacheLocator,
    _SourceFileBackedLocatorMixin,
)
from numba.core.dispatcher import Dispatcher

__all__ = ["KEY_NAME", "MAGIC", "VerifiedCache", "attach", "seal", "secret_key", "unseal"]

#: the key file's name in the cache root (32 random bytes, mode 0600)
KEY_NAME = "cache-key"
#: first bytes of every sealed file: format tag, then the 32-byte MAC, then the payload
MAGIC = b"RLKCACHE1\n"
_MAC_SIZE = 32
_KEY_SIZE = 32


def _warn(message: str) -> None:
    warnings.warn(f"ridelab kernel cache: {message}", RuntimeWarning, stacklevel=3)


def _mac(key: bytes, name: str, payload: bytes) -> bytes:
    return hmac.new(key, name.encode() + b"\0" + payload, hashlib.sha256).digest()


def seal(key: bytes, name: str, payload: bytes) -> bytes:
    """The stored form of ``payload`` for the file named ``name``: :data:`MAGIC`, the
    HMAC-SHA256 of name and payload under ``key`` (32 bytes), the payload."""
    return MAGIC + _mac(key, name, payload) + payload


def unseal(key: bytes, name: str, blob: bytes) -> bytes | None:
    """The payload of a sealed file named ``name``, or ``None`` when its MAC does not match
    (truncated, damaged, planted, sealed under another key or for another name)."""
    head = len(MAGIC) + _MAC_SIZE
    if len(blob) < head or not blob.startswith(MAGIC):
        return None
    payload = blob[head:]
    if not hmac.compare_digest(blob[len(MAGIC) : head], _mac(key, name, payload)):
        return None
    return payload


def _read_key(path: Path) -> bytes | None:
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except FileNotFoundError:
        return None
    except OSError:
        return b""  # a link or unreadable: replaced
    with os.fdopen(fd, "rb") as fh:
        st = os.fstat(fh.fileno())
        data = fh.read(_KEY_SIZE + 1)
    mine = not hasattr(os, "geteuid") or st.st_uid == os.geteuid()
    private = not (st.st_mode & 0o077) or os.name != "posix"
    if not stat.S_ISREG(st.st_mode) or not mine or not private or len(data) != _KEY_SIZE:
        return b""
    return data


def _discard_sealed(folder: Path) -> int:
    """Delete the sealed files of ``folder`` (they cannot be checked without their key)."""
    n = 0
    for path in folder.glob("*.nb[ic]"):
        try:
            path.unlink()
            n += 1
        except OSError:
            pass
    return n


def secret_key(root: Path) -> bytes:
    """The user's secret key of the kernel cache at ``root``, created on first use.

    Parameters
    ----------
    root : Path
        The cache root (a private folder, :func:`ridelab.kernels.cache.cache_dir`).

    Returns
    -------
    bytes
        32 random bytes, stored in ``root/cache-key`` with mode 0600 (secret by design,
        whatever the umask). A key file that is not a private regular file of this user
        holding 32 bytes is replaced, and the compiled code sealed under the old key (in
        ``root/compiled``) discarded, with one warning; so are compiled files found with no
        key at all.
    """
    path = root / KEY_NAME
    key = _read_key(path)
    if key:
        return key
    new = secrets.token_bytes(_KEY_SIZE)
    tmp = root / f".{KEY_NAME}.tmp-{secrets.token_hex(8)}"
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(new)
        # before the new key is visible, so no file sealed under it is lost
        n = _discard_sealed(root / "compiled")
        if key is None:  # first use: another process may be creating it at the same time
            try:
                os.link(tmp, path)
            except FileExistsError:
                other = _read_key(path)
                if other:
                    return other
                os.replace(tmp, path)
            if n:
                _warn(f"{root} held {n} compiled file(s) but no key to check them; "
                      "discarded")  # fmt: skip
        else:
            os.replace(tmp, path)
            _warn(f"{path} was not a private key file of this user; replaced, and the "
                  f"compiled code sealed under it ({n} file(s)) discarded")  # fmt: skip
    finally:
        tmp.unlink(missing_ok=True)
    return new


class _Locator(_SourceFileBackedLocatorMixin, _CacheLocator):
    """numba's file locator pinned to one folder (the source stamp is still the hash of the
    function's source file, so a changed source invalidates its entries)."""

    def __init__(self, py_func, py_file: str, folder: Path) -> None:
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(folder)

    def get_cache_path(self) -> str:
        return self._cache_path

    def ensure_cache_path(self) -> None:
        os.makedirs(self._cache_path, mode=0o700, exist_ok=True)


class _Impl(CompileResultCacheImpl):
    def __init__(self, py_func, folder: Path) -> None:  # noqa: D107 - no locator search
        self._lineno = py_func.__code__.co_firstlineno
        qualname = getattr(py_func, "__qualname__", py_func.__name__)
        source = inspect.getfile(py_func)
        self._locator = _Locator(py_func, source, folder)
        # named by module, not by the source's path: the cache folder can move
        modname = py_func.__module__ or os.path.splitext(os.path.basename(source))[0]
        self._filename_base = self.get_filename_base(
            f"{modname}.{qualname}", getattr(sys, "abiflags", "")
        )


class _SealedFiles(IndexDataCacheFile):
    """numba's index and data files, sealed: read once, checked, then unpickled."""

    def __init__(self, cache_path: str, filename_base: str, source_stamp, key: bytes) -> None:
        super().__init__(cache_path, filename_base, source_stamp)
        self._key = key

    def _read_checked(self, path: str) -> bytes | None:
        try:
            with open(path, "rb") as fh:
                blob = fh.read()
        except FileNotFoundError:
            return None
        except OSError as exc:  # a folder, a file of mode 000 copied in, an I/O error
            self._discard(path, f"could not be read ({exc.strerror})")
            return None
        payload = unseal(self._key, os.path.basename(path), blob)
        if payload is None:
            self._discard(path, "failed its integrity check (damaged, truncated or not "
                                "written by ridelab)")  # fmt: skip
        return payload

    def _discard(self, path: str, why: str) -> None:
        try:
            os.unlink(path)
        except FileNotFoundError:
            pass
        except OSError as exc:
            why += f"; could not delete it ({exc.strerror})"
        _warn(f"{path} {why}; discarded, the kernel is recompiled")

    def _load_index(self) -> dict:
        payload = self._read_checked(self._index_path)
        if payload is None:
            return {}
        try:
            f = io.BytesIO(payload)
            version = pickle.load(f)
            if version != self._version:
                return {}
            stamp, overloads = pickle.loads(f.read())
        except Exception:  # sealed by this user yet unreadable (another numba build)
            self._discard(self._index_path, "could not be read")
            return {}
        return overloads if stamp == self._source_stamp else {}

    def _save_index(self, overloads: dict) -> None:
        payload = pickle.dumps(self._version, protocol=-1)
        payload += self._dump((self._source_stamp, overloads))
        self._write_sealed(self._index_path, payload)

    def _load_data(self, name: str) -> Any:
        path = self._data_path(name)
        payload = self._read_checked(path)
        if payload is None:
            raise FileNotFoundError(path)  # numba then compiles and saves anew
        try:
            return pickle.loads(payload)
        except Exception as exc:
            self._discard(path, "could not be read")
            raise FileNotFoundError(path) from exc

    def _save_data(self, name: str, data: Any) -> None:
        self._write_sealed(self._data_path(name), self._dump(data))

    def _write_sealed(self, path: str, payload: bytes) -> None:
        # numba's writer: a unique temporary renamed into place; the mode follows the umask
        with self._open_for_write(path) as fh:
            fh.write(seal(self._key, os.path.basename(path), payload))


class VerifiedCache(FunctionCache):
    """numba's per-function disk cache with sealed files in one folder.

    Parameters
    ----------
    py_func : function
        The Python function of the dispatcher.
    folder : Path
        Where the sealed index and data files are kept (a folder of the private cache).
    key : bytes
        The secret key (:func:`secret_key`).
    """

    def __init__(self, py_func, folder: Path, key: bytes) -> None:
        self._name = repr(py_func)
        self._py_func = py_func
        self._impl = _Impl(py_func, folder)
        self._cache_path = str(folder)
        self._cache_file = _SealedFiles(
            self._cache_path, self._impl.filename_base,
            self._impl.locator.get_source_stamp(), key,
        )  # fmt: skip
        self._save_failed = False
        self.enable()

    def load_overload(self, sig, target_context):
        """The compiled function of ``sig`` from a verified file, else ``None``."""
        try:
            return super().load_overload(sig, target_context)
        except Exception as exc:  # a sealed entry numba cannot rebuild: compile instead
            _warn(f"compiled code of {self._name} in {self._cache_path} could not be "
                  f"loaded ({type(exc).__name__}); recompiled")  # fmt: skip
            return None

    def save_overload(self, sig, data) -> None:
        """Seal and store a compiled function; a failed write (full disk, read-only folder)
        costs the next process a compilation, not this run (one warning)."""
        try:
            super().save_overload(sig, data)
        except OSError as exc:
            if not self._save_failed:
                self._save_failed = True
                _warn(f"could not store compiled code in {self._cache_path} "
                      f"({exc.strerror}); it is recompiled next time")  # fmt: skip


def attach(module: ModuleType, folder: Path, key: bytes) -> int:
    """Give every numba function of ``module`` that has no disk cache a
    :class:`VerifiedCache` in ``folder``; returns how many.

    Call it after executing the module and before any of its functions is called (numba
    consults the cache when it compiles, at the first call)."""
    n = 0
    for obj in vars(module).values():
        if isinstance(obj, Dispatcher) and isinstance(getattr(obj, "_cache", None), NullCache):
            setattr(obj, "_cache", VerifiedCache(obj.py_func, folder, key))  # noqa: B010
            n += 1
    return n
