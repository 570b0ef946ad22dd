"""The on-disk cache of generated kernel modules.

Each structure's module is written once to ``<cache>/k_<key>.py`` (``<cache>`` is
``$RIDELAB_CACHE_DIR``, else ``$XDG_CACHE_HOME/ridelab/kernels``, else
``~/.cache/ridelab/kernels``), atomically (a temporary file renamed into place, so two processes
generating the same kernel at once both succeed), and imported; numba caches the compiled
primitives beside it, so a new process loads them in milliseconds. A file whose content is not
the expected source (stale or corrupt) is regenerated with a warning.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import tempfile
import threading
import warnings
from pathlib import Path
from types import ModuleType

from ridelab.kernels.codegen import Structure, generate_source

__all__ = ["cache_dir", "load_module"]

_MODULES: dict[str, ModuleType] = {}
_LOCK = threading.Lock()


def cache_dir() -> Path:
    """The folder of the generated kernels (created on demand)."""
    env = os.environ.get("RIDELAB_CACHE_DIR")
    if env:
        base = Path(env)
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        base = (Path(xdg) if xdg else Path.home() / ".cache") / "ridelab" / "kernels"
    base.mkdir(parents=True, exist_ok=True)
    return base


def _write_atomically(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}-", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def load_module(structure: Structure) -> ModuleType:
    """The generated module of a structure: from this process's memo, else from the cache
    folder (regenerated when missing, stale or corrupt), else generated now."""
    key = structure.key()
    with _LOCK:
        mod = _MODULES.get(key)
        if mod is not None:
            return mod
        source = generate_source(structure)
        path = cache_dir() / f"k_{key}.py"
        try:
            current = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            current = None
        except (OSError, UnicodeDecodeError):
            current = ""  # unreadable: regenerate, with the warning
        if current != source:
            if current is not None:
                warnings.warn(
                    f"ridelab kernel cache: {path} was stale or corrupt; regenerated",
                    RuntimeWarning,
                    stacklevel=3,
                )
            _write_atomically(path, source)
        name = f"ridelab_kernel_{key}"
        spec = importlib.util.spec_from_file_location(name, path)
        if spec is None or spec.loader is None:  # not for a .py file
            raise ImportError(f"ridelab kernel cache: cannot load {path}")
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
        _MODULES[key] = mod
        return mod
