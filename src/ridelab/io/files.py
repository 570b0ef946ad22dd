"""Crash-safe files: every file a run writes appears complete or not at all.

A writer gets a temporary path in the destination's own folder (so the final
``os.replace`` is an atomic rename on the same file system); only when it has returned is the
temporary file flushed to disk and renamed over the destination. A full disk, a crash or an
interrupt in the middle leaves the previous file (or none) and no partial one. The file gets
the permissions an ordinary ``open`` would give it (``0666`` less the umask: ``0644`` under the
usual ``022``), or keeps those of the file it replaces — not the owner-only ``0600`` of a
temporary file.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import secrets
import socket
import tempfile
import threading
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

__all__ = [
    "jsonable",
    "atomic_path",
    "write_text_atomic",
    "write_json_atomic",
    "move_aside",
    "remove_temporaries",
    "is_stale_temporary",
]

#: marks the temporary files of :func:`atomic_path`:
#: ``.<name>.tmp-rl<host>-<pid>-<token>-XXXX<suffix>`` (host: a hash of the host name; pid
#: and token: the writing process and a random word of it)
_TMP = ".tmp-"
_OWNED = re.compile(
    r"\..+\.tmp-rl(?P<host>[0-9a-f]{8})-(?P<pid>[0-9]{1,10})-(?P<token>[0-9a-f]{12})-.+"
)
_token: tuple[int, str] = (0, "")


def _own_token() -> str:
    """The random token of this process (a fresh one after a fork)."""
    global _token
    pid = os.getpid()
    if _token[0] != pid:
        _token = (pid, secrets.token_hex(6))
    return _token[1]


def _owner_tag() -> str:
    """``rl<host>-<pid>-<token>``: who writes a temporary file."""
    return f"rl{_host()}-{os.getpid()}-{_own_token()}"


def _host() -> str:
    return hashlib.sha256(socket.gethostname().encode()).hexdigest()[:8]


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Context manager yielding a temporary path that replaces ``path`` on success.

    Parameters
    ----------
    path : str or Path
        The destination file; its folder must exist.

    Yields
    ------
    Path
        A fresh path in the same folder with the same suffix (writers such as
        ``DataFrame.to_csv`` or ``Figure.savefig`` pick the format from it). Write the whole
        file there; it is fsynced and renamed to ``path`` when the block ends without an
        exception, and removed otherwise.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_path(d / "a.txt") as tmp:
    ...     _ = tmp.write_text("done")
    >>> (d / "a.txt").read_text()
    'done'
    """
    path = Path(path)
    fd, name = tempfile.mkstemp(
        dir=path.parent, prefix=f".{path.name}{_TMP}{_owner_tag()}-", suffix=path.suffix
    )
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        _fsync(tmp)
        os.chmod(tmp, _mode_for(path))
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


_UMASK_LOCK = threading.Lock()


def _umask() -> int:
    """The process umask, without changing it where the system tells it (Linux); elsewhere
    set and restored at once under a lock."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    with _UMASK_LOCK:
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def _mode_for(path: Path) -> int:
    """The permission bits of a new ``path``: those of the file it replaces, else
    ``0666 & ~umask``."""
    try:
        return path.stat().st_mode & 0o7777
    except OSError:
        return 0o666 & ~_umask()


def _fsync(path: Path) -> None:
    with open(path, "rb") as fh:
        os.fsync(fh.fileno())


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically (:func:`atomic_path`); returns the path."""
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path


def jsonable(x: Any) -> Any:
    """``x`` with numpy scalars/arrays as Python values, paths as text and NaN/inf as None
    (JSON-safe)."""
    if isinstance(x, Mapping):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    if hasattr(x, "tolist") and not isinstance(x, str):  # numpy arrays and scalars
        return jsonable(x.tolist())
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, Path):
        return str(x)
    return x


def write_json_atomic(path: str | Path, data: Any) -> Path:
    """Write ``data`` as indented JSON to ``path`` atomically; returns the path."""
    return write_text_atomic(path, json.dumps(data, indent=2, default=float))


def move_aside(path: str | Path) -> Path:
    """Rename a damaged file to ``<name>.corrupt-N`` (the first free N >= 1) and return the new
    path, so that it is kept for inspection but no longer read."""
    path = Path(path)
    n = 1
    while (target := path.with_name(f"{path.name}.corrupt-{n}")).exists():
        n += 1
    os.replace(path, target)
    return target


def _alive(pid: int) -> bool:
    """Whether a process ``pid`` exists on this host (someone else's counts)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists, not ours to signal
        return True
    return True


def is_stale_temporary(path: str | Path) -> bool:
    """Whether ``path`` is a temporary file of :func:`atomic_path` that no writer will
    finish: written by this process (a write whose clean-up never ran) or by a process of
    this host that has died. A user's file, an older ridelab's temporary (whose owner is
    unknown) and a live process's temporary are not.

    Parameters
    ----------
    path : str or Path
        A file name (only the name is read).
    """
    match = _OWNED.fullmatch(Path(path).name)
    if match is None or match["host"] != _host():
        return False
    pid = int(match["pid"])
    if pid == os.getpid():
        return match["token"] == _own_token()
    return not _alive(pid)


def remove_temporaries(folder: str | Path) -> int:
    """Delete the temporaries that :func:`atomic_path` left in ``folder`` when its process
    was killed in the middle of a write (a kill skips the clean-up); returns how many went.

    Only ridelab's own are touched (:func:`is_stale_temporary`): those of this process and
    of dead processes of this host; a concurrent run's temporaries and a user's files stay.
    """
    stale = [p for p in Path(folder).glob(f".*{_TMP}*") if p.is_file() and is_stale_temporary(p)]
    for p in stale:
        p.unlink(missing_ok=True)
    return len(stale)
