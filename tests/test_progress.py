"""The one progress protocol (ridelab.progress): events, plain lines, bad values."""

from __future__ import annotations

import io
import sys

import pytest

from ridelab.errors import ParameterTypeError
from ridelab.progress import PlainLines, ProgressEvent, reporter


def test_a_callable_receives_one_event_type():
    events: list[ProgressEvent] = []
    with reporter(events.append, "task", total=10, unit="steps") as report:
        for i in range(10):
            report(i + 1, label=f"step {i}")
    assert [e.done for e in events] == list(range(1, 11))
    assert all(e.task == "task" and e.total == 10 and e.unit == "steps" for e in events)
    assert events[4].fraction == 0.5 and events[-1].label == "step 9"
    assert all(e.elapsed_s >= 0 for e in events)


def test_silent_reporters_call_nothing():
    for progress in (None, False):
        report = reporter(progress, "task", total=3)
        assert not report.active
        report(1)  # no error, nothing drawn


def test_unknown_totals_and_late_totals():
    events: list[ProgressEvent] = []
    report = reporter(events.append, "continuation", unit="parameter units")
    report(0.5)
    assert events[-1].total is None and events[-1].fraction is None
    report(1.0, total=2.0)
    assert events[-1].fraction == 0.5


def test_plain_lines_every_tenth_and_at_the_end():
    stream = io.StringIO()
    sink = PlainLines(interval_s=1e9, stream=stream)
    for i in range(1, 101):
        sink(ProgressEvent("monte_carlo", i, 100, "realizations"))
    lines = stream.getvalue().splitlines()
    assert len(lines) == 10
    assert lines[0].startswith("progress: monte_carlo: 10/100 realizations (10 %)")
    assert "100/100" in lines[-1]


def test_true_without_a_terminal_writes_plain_lines(capsys):
    with reporter(True, "sweep_response", total=2, unit="values") as report:
        report(1, label="f = 2 Hz")
        report(2, label="f = 3 Hz")
    err = capsys.readouterr().err
    assert "progress: sweep_response: 2/2 values (100 %)" in err and "f = 3 Hz" in err


def test_a_bad_progress_names_the_rule():
    with pytest.raises(ParameterTypeError, match="progress = 'yes' .*ProgressEvent"):
        reporter("yes", "task")


def test_equivalent_linearization_reports_each_iteration():
    import numpy as np

    import ridelab as rl

    car = rl.preset("seed000-calibrated-half-car", alpha=0.8)
    road = rl.road.iso8608("C", n_min=0.01, n_max=10.0)
    events, entries = [], []
    el = rl.equivalent_linearization(car, road, speed=20.0, f=np.linspace(0.1, 30.0, 300),
                                     progress=events.append, callback=entries.append)
    # one event per iteration that the history records after the start, the callback kept
    assert [e.done for e in events] == [h["iteration"] for h in entries]
    assert len(events) == el.iterations and events[-1].total == 200
    assert all(e.task == "equivalent_linearization" and "ε = " in e.label for e in events)


def test_basins_report_blocks_and_blocks_change_nothing(monkeypatch):
    import importlib

    import numpy as np

    import ridelab as rl

    bmod = importlib.import_module("ridelab.nonlinear.basins")  # the name is the function

    qc = rl.preset("bifurcation-quarter-car")
    kw = dict(grid={"body.z": np.linspace(-1, 1, 6), "body.z_dot": np.linspace(-8, 8, 5)},
              options={"transient_periods": 30, "record_periods": 8})
    whole = rl.basins(qc, 4.0, 0.2, **kw)  # 30 states: one block
    monkeypatch.setattr(bmod, "_BLOCK", 7)
    events = []
    blocks = rl.basins(qc, 4.0, 0.2, progress=events.append, **kw)
    assert [e.done for e in events] == [7, 14, 21, 28, 30] and events[-1].total == 30
    np.testing.assert_array_equal(blocks.labels, whole.labels)
    for a, b in zip(blocks.attractors, whole.attractors, strict=True):
        np.testing.assert_array_equal(a.points, b.points)


def test_an_imported_ipykernel_is_not_a_notebook(capsys, monkeypatch):
    """Found by the full suite: importing ipykernel (a test, a script) made every
    progress=True a rich bar; only a running Jupyter kernel is a notebook."""
    import types

    monkeypatch.setitem(sys.modules, "ipykernel", types.ModuleType("ipykernel"))
    with reporter(True, "demo", total=2, unit="steps") as report:
        report(1)
        report(2)
    assert "progress: demo: 2/2 steps (100 %)" in capsys.readouterr().err
