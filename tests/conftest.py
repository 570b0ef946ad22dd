"""Test-suite wide hooks: the agreement records behind the documentation's validation matrix.

See :mod:`_agreement`. With ``RIDELAB_AGREEMENT_DIR`` set, every test's outcome is recorded next
to the agreement values the validation tests record, so the matrix can say whether the test that
measured a value passed.

With ``RIDELAB_COMPILE_LOG`` set to a file, every numba compilation of the run (not the loads
from the kernel cache) is appended to it as one JSON line: the function, its module (a
generated kernel module is ``ridelab_kernel_<structure key>``), the seconds it took and the
test that triggered it — to count the distinct model structures a run compiles.

The whole run shares one kernel cache: ``RIDELAB_CACHE_DIR`` when set, else the user's
default cache (tests that check the cache itself use private folders on purpose).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # `from _agreement import record_agreement` from any test folder
    sys.path.insert(0, _HERE)

from _agreement import record_agreement, record_dir, record_outcome  # noqa: E402


def _install_compile_log(path: str) -> None:
    import json
    import time

    from numba.core import event

    class _Log(event.Listener):
        def __init__(self):
            self.started: list[float] = []

        def on_start(self, ev):
            self.started.append(time.perf_counter())

        def on_end(self, ev):
            took = time.perf_counter() - self.started.pop()
            fn = ev.data["dispatcher"].py_func
            entry = {"module": fn.__module__, "function": fn.__qualname__, "s": round(took, 3),
                     "depth": len(self.started),
                     "test": os.environ.get("PYTEST_CURRENT_TEST", "").split(" ")[0]}  # fmt: skip
            with open(path, "a", encoding="utf-8") as fh:
                fh.write(json.dumps(entry) + "\n")

    event.register("numba:compile", _Log())


if _COMPILE_LOG := os.environ.get("RIDELAB_COMPILE_LOG"):
    _install_compile_log(_COMPILE_LOG)


@pytest.fixture
def agreement(request):
    """``agreement(check, achieved, tolerance, reference, **kw)``: :func:`record_agreement`
    bound to the requesting test's node id."""

    def record(check, achieved, tolerance, reference, **kw):
        kw.setdefault("test", request.node.nodeid)
        record_agreement(check, achieved, tolerance, reference, **kw)

    return record


def pytest_runtest_logreport(report):
    if record_dir() is None:
        return
    if report.when == "call" or (report.when == "setup" and not report.passed):
        record_outcome(report.nodeid, report.outcome, report.duration)
