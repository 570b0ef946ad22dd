"""Clean interrupts of ``ridelab run --workers 2``, with a real process and real signals.

The original failures: SIGTERM left both pool workers orphaned, still writing results; Ctrl-C
kept computing every queued task, then exited 130 silently with no ``summary.json``. Then
(issue 24 item 1): ``kill -9`` of the parent left both workers alive under PID 1, still writing
results after 121 s; a killed worker (kill -9, the OOM killer) gave a 335-line
``BrokenProcessPool`` traceback.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

N_TASKS = 12
SCENARIO = f"""
speeds = {[10.0 + i for i in range(N_TASKS)]}
[vehicle]
preset = "seed000-calibrated-half-car"
[road]
iso8608 = "C"
[random]
n = 20000
outputs = ["sws_front"]
"""
RIDELAB = [sys.executable, "-c", "from ridelab.cli.main import app; app()"]


def _children(pid: int) -> set[int]:
    """Every descendant process of ``pid`` (psutil if installed, else /proc)."""
    try:
        import psutil
    except ImportError:  # pragma: no cover - psutil comes with dask[distributed]
        return _children_proc(pid)
    return {p.pid for p in psutil.Process(pid).children(recursive=True)}


def _children_proc(pid: int) -> set[int]:  # pragma: no cover - fallback
    found, todo = set(), [pid]
    while todo:
        parent = todo.pop()
        for stat in Path("/proc").glob("[0-9]*/stat"):
            try:
                fields = stat.read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == parent:
                child = int(stat.parent.name)
                found.add(child)
                todo.append(child)
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(tmp_path: Path) -> tuple[subprocess.Popen, Path, Path]:
    scenario, out = tmp_path / "many.toml", tmp_path / "out"
    scenario.write_text(SCENARIO)
    proc = subprocess.Popen(
        [*RIDELAB, "run", str(scenario), "-o", str(out), "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, like a shell job
        # Ctrl-C reaches a foreground job even where this test runs with SIGINT ignored (a
        # background job of a non-interactive shell inherits SIG_IGN, and Python keeps it)
        preexec_fn=_default_sigint,
    )
    return proc, scenario, out


def _wait_for_results(proc, out: Path, n: int, timeout: float = 60.0) -> set[int]:
    """Wait until ``n`` tasks are done; return the worker pids seen meanwhile."""
    workers: set[int] = set()
    deadline = time.monotonic() + timeout
    while len(list(out.rglob("result.json"))) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no task finished in time"
        workers |= _children(proc.pid)
        time.sleep(0.05)
    return workers | _children(proc.pid)


@pytest.mark.parametrize("how", ["SIGINT to the process group (Ctrl-C)", "SIGTERM"])
def test_an_interrupted_run_stops_its_workers_and_writes_a_partial_summary(tmp_path, how):
    proc, scenario, out = _start(tmp_path)
    workers = _wait_for_results(proc, out, 2)
    assert len(workers) >= 2
    sent = time.monotonic()
    if how == "SIGTERM":
        proc.send_signal(signal.SIGTERM)
    else:
        os.killpg(proc.pid, signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=30)
    assert time.monotonic() - sent < 15, "the queued tasks were computed after the interrupt"
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr + stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["total"] == N_TASKS
    done = summary["done"]
    assert 2 <= done < N_TASKS
    assert f"interrupted: {done} of {N_TASKS} tasks done, rerun the same command to resume" in (
        stderr
    )
    time.sleep(0.2)
    assert not [pid for pid in workers if _alive(pid)], "orphaned worker processes"
    # the summary counts every result on disk, and nothing is written after the exit
    assert len(list(out.rglob("result.json"))) == done
    time.sleep(0.5)
    assert len(list(out.rglob("result.json"))) == done
    if how == "SIGTERM":
        _rerun_completes(scenario, out, done)


def _rerun_completes(scenario: Path, out: Path, done: int) -> None:
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("result.json")}
    rerun = subprocess.run(
        [*RIDELAB, "run", str(scenario), "-o", str(out), "--workers", "2"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert rerun.returncode == 0, rerun.stderr
    assert f"progress: {done}/{N_TASKS} tasks" in rerun.stderr  # plain progress, not a tty
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is True and summary["done"] == N_TASKS
    assert all(p.stat().st_mtime_ns == t for p, t in stamps.items()), "done tasks recomputed"
    assert not list(out.rglob(".*.tmp-*")), "temporary files of the killed workers remain"


def _wait_gone(pids: set[int], timeout: float) -> set[int]:
    deadline = time.monotonic() + timeout
    while (alive := {p for p in pids if _alive(p)}) and time.monotonic() < deadline:
        time.sleep(0.05)
    return alive


def test_workers_die_within_seconds_of_a_killed_parent(tmp_path):
    proc, _, out = _start(tmp_path)
    workers = _wait_for_results(proc, out, 1)
    assert len(workers) >= 2
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    left = _wait_gone(workers, timeout=3.0)
    for pid in left:  # leave nothing running on a shared machine
        os.kill(pid, signal.SIGKILL)
    assert not left, f"workers {left} outlived their killed parent"
    n = len(list(out.rglob("result.json")))
    time.sleep(0.5)
    assert len(list(out.rglob("result.json"))) == n, "results written after the kill"


@pytest.mark.parametrize("sig", [signal.SIGKILL])
def test_a_killed_worker_is_one_line_naming_its_task_and_the_run_resumes(tmp_path, sig):
    proc, scenario, out = _start(tmp_path)
    workers = _wait_for_results(proc, out, 2)
    victim = min(workers)
    os.kill(victim, sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 2, stderr
    assert "Traceback" not in stderr + stdout
    errors = [line for line in stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and len(stderr.splitlines()) <= 15, stderr
    assert "a worker process died abruptly" in errors[0]
    assert "while running random @ " in errors[0] and "one of" not in errors[0], errors[0]
    summary = json.loads((out / "summary.json").read_text())
    done = len(list(out.rglob("result.json")))
    assert summary["complete"] is False and summary["done"] == done >= 2
    assert "finished tasks are kept" in errors[0]
    assert not _wait_gone(workers, timeout=5.0), "workers left after the pool broke"
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("result.json")}
    rerun = subprocess.run(
        [*RIDELAB, "run", str(scenario), "-o", str(out), "--workers", "2"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert rerun.returncode == 0, rerun.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is True and summary["done"] == N_TASKS
    assert all(p.stat().st_mtime_ns == t for p, t in stamps.items()), "done tasks recomputed"
