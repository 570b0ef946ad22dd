"""Test-suite wide hooks: the agreement records behind the documentation's validation matrix.

See :mod:`_agreement`. With ``RIDELAB_AGREEMENT_DIR`` set, every test's outcome is recorded next
to the agreement values the validation tests record, so the matrix can say whether the test that
measured a value passed.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # `from _agreement import record_agreement` from any test folder
    sys.path.insert(0, _HERE)

from _agreement import record_agreement, record_dir, record_outcome  # noqa: E402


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
