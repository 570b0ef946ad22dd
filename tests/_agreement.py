"""Record the agreement a validation test achieved, for the documentation's validation matrix.

A validation test calls :func:`record_agreement` once, after it has computed what it checks::

    from _agreement import record_agreement

    record_agreement("PEM vs Lyapunov, half car", rel.max(), 1e-3, "Lyapunov covariance")

When the environment variable ``RIDELAB_AGREEMENT_DIR`` names a directory (``make docs`` sets
it), each call appends one JSON object to ``<dir>/agreement-<pid>.jsonl``; otherwise the call
does nothing, so ordinary test runs are unaffected. ``tests/conftest.py`` adds one record per
test outcome (``"kind": "outcome"``) to the same directory, so the matrix shows whether the test
that measured a value passed. One file per process keeps parallel workers from interleaving
lines.

Record fields
-------------
kind : ``"agreement"`` or ``"outcome"``
check : str
    What is checked, in words (one matrix row).
group : str or None
    Matrix section; None (the default) groups the row under its test module.
achieved : float
    The agreement measured by the test, in the unit of ``metric``.
tolerance : float
    The bound the test asserts, same unit.
reference : str
    What the result is checked against (closed form, independent method, published table).
metric : str
    What ``achieved`` measures, e.g. ``"max relative difference"``.
test : str
    The pytest node id of the recording test.
"""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

ENV_VAR = "RIDELAB_AGREEMENT_DIR"

__all__ = ["ENV_VAR", "current_test", "record_agreement", "record_outcome", "record_dir"]


def record_dir() -> Path | None:
    """The directory records go to, or None when recording is off."""
    value = os.environ.get(ENV_VAR, "").strip()
    return Path(value) if value else None


def current_test() -> str:
    """Node id of the running test (from ``PYTEST_CURRENT_TEST``), or ``""`` outside pytest."""
    value = os.environ.get("PYTEST_CURRENT_TEST", "")
    return value.rsplit(" (", 1)[0]


def _write(record: dict) -> None:
    directory = record_dir()
    if directory is None:
        return
    directory.mkdir(parents=True, exist_ok=True)
    with open(directory / f"agreement-{os.getpid()}.jsonl", "a", encoding="utf-8") as fh:
        fh.write(json.dumps(record, sort_keys=True) + "\n")


def record_agreement(
    check: str,
    achieved: float,
    tolerance: float,
    reference: str,
    *,
    metric: str = "max relative difference",
    group: str | None = None,
    test: str | None = None,
) -> None:
    """Record the agreement a validation test achieved (no-op unless ``RIDELAB_AGREEMENT_DIR``).

    Parameters
    ----------
    check : str
        What is checked, e.g. ``"EL vs Monte Carlo, Bouc-Wen half car, alpha = 0.7"``.
    achieved : float
        The measured agreement (finite, >= 0), in the unit named by ``metric``.
    tolerance : float
        The bound the test asserts on ``achieved`` (> 0), same unit.
    reference : str
        What the result is compared with.
    metric : str
        What ``achieved`` and ``tolerance`` measure.
    group : str, optional
        Section of the matrix; default: the recording test's module (its docstring's first
        sentence is the section title).
    test : str, optional
        Node id of the recording test; default: the running test.

    Raises
    ------
    ValueError
        When ``achieved`` is not finite and >= 0, or ``tolerance`` is not > 0.
    """
    achieved = float(achieved)
    tolerance = float(tolerance)
    if not (math.isfinite(achieved) and achieved >= 0):
        raise ValueError(f"record_agreement({check!r}): achieved = {achieved!r}, expected >= 0")
    if not (math.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"record_agreement({check!r}): tolerance = {tolerance!r}, expected > 0")
    test = test if test is not None else current_test()
    _write(
        {
            "kind": "agreement",
            "check": check,
            "group": group,
            "achieved": achieved,
            "tolerance": tolerance,
            "reference": reference,
            "metric": metric,
            "test": test,
            "time": time.time(),
        }
    )


def record_outcome(test: str, outcome: str, duration: float) -> None:
    """Record a test's outcome (``"passed"``, ``"failed"``, ``"skipped"``), s."""
    _write({"kind": "outcome", "test": test, "outcome": outcome, "duration": float(duration)})
