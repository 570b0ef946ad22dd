"""A journal of design evaluations: resumable optimizations (``ridelab optimize``).

Each design evaluation — the design vector and, per case, every metric's value and gradient —
is written to a JSON file as soon as it is computed; the file is replaced atomically (a
temporary file in the same folder, fsynced, then ``os.replace``d: the recipe of
:mod:`ridelab.io.files`, which this design layer may not import), so that it is always
complete: an interrupted
run leaves the evaluations done so far. A run given the same journal looks each design up
there before computing it: the optimizer, deterministic, then retraces its path and computes
only what the journal lacks. The values round-trip exactly (JSON floats are shortest-repr).

The journal carries the *fingerprint* of its problem; a journal of another problem is refused
(:class:`~ridelab.errors.ParameterError` naming the file), never replayed.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from ridelab.errors import ParameterError

__all__ = ["Journal", "JournalFolder", "JOURNAL_FORMAT"]

#: ``format`` field of a journal file
JOURNAL_FORMAT = "ridelab-optimize-journal-1"


def _key(p: np.ndarray) -> str:
    return ",".join(float(x).hex() for x in np.asarray(p, float).ravel())


class Journal:
    """Design evaluations of one problem, in a JSON file.

    Parameters
    ----------
    path : str or Path
        The journal file (its folder must exist); read if it exists.
    fingerprint : str
        Identifies the problem (e.g. a hash of its definition).

    Attributes
    ----------
    replayed, computed : int
        Evaluations taken from the file and evaluations added to it, this run.

    Raises
    ------
    ParameterError
        The file exists but is not a journal, or is the journal of another problem.
    """

    def __init__(self, path: str | Path, fingerprint: str) -> None:
        self.path = Path(path)
        self.fingerprint = str(fingerprint)
        self.entries: list[dict[str, Any]] = []
        self.replayed = 0
        self.computed = 0
        if self.path.exists():
            self._read()
        self._index = {e["key"]: e for e in self.entries}

    def _read(self) -> None:
        try:
            data = json.loads(self.path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ParameterError(f"journal {str(self.path)!r} is not a readable journal ({exc}); "
                                 "remove it to start again") from None  # fmt: skip
        if not isinstance(data, dict) or data.get("format") != JOURNAL_FORMAT:
            raise ParameterError(f"journal {str(self.path)!r} is not a ridelab optimize journal; "
                                 "remove it to start again")  # fmt: skip
        if data.get("fingerprint") != self.fingerprint:
            raise ParameterError(
                f"journal {str(self.path)!r} belongs to another problem (fingerprint "
                f"{data.get('fingerprint')!r}, this problem {self.fingerprint!r}): remove it or "
                "write to another output folder"
            )
        self.entries = list(data.get("entries", []))

    def __len__(self) -> int:
        return len(self.entries)

    def get(self, p: np.ndarray, n_cases: int):
        """The journaled evaluation of design ``p``: per case ``(values, grads)``, or None."""
        e = self._index.get(_key(p))
        if e is None or len(e["cases"]) != n_cases:
            return None
        self.replayed += 1
        return [({k: float(v) for k, v in c["values"].items()},
                 {k: np.asarray(v, float) for k, v in c["gradients"].items()})
                for c in e["cases"]]  # fmt: skip

    def put(self, p: np.ndarray, per_case) -> None:
        """Add the evaluation of design ``p`` and rewrite the file atomically."""
        entry = {
            "key": _key(p),
            "design": [float(x) for x in np.asarray(p, float).ravel()],
            "cases": [{"values": {k: float(x) for k, x in v.items()},
                       "gradients": {k: [float(x) for x in np.ravel(g[k])] for k in g}}
                      for v, g in per_case],
        }  # fmt: skip
        self.entries.append(entry)
        self._index[entry["key"]] = entry
        self.computed += 1
        _write_atomic(self.path, {"format": JOURNAL_FORMAT, "fingerprint": self.fingerprint,
                                  "entries": self.entries})  # fmt: skip


def _write_atomic(path: Path, data: Any) -> None:
    """``data`` as JSON to ``path``: a temporary file beside it, fsynced, renamed over it."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.tmp-", suffix=".json", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(data, fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class JournalFolder:
    """One journal per labelled optimization (the points of a Pareto scan), in a folder:
    ``<folder>/<label>.json``, each with the fingerprint ``"<fingerprint>:<label>"``.
    Picklable: the workers of a pool open their own journals.

    Parameters
    ----------
    folder : str or Path
        Created if missing.
    fingerprint : str
        Identifies the problem.
    """

    def __init__(self, folder: str | Path, fingerprint: str) -> None:
        self.folder = Path(folder)
        self.fingerprint = str(fingerprint)

    def open(self, label: str) -> Journal:
        """The journal of optimization ``label``."""
        self.folder.mkdir(parents=True, exist_ok=True)
        return Journal(self.folder / f"{label}.json", f"{self.fingerprint}:{label}")
