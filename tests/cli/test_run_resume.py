"""Crash-safe task results: a damaged ``result.json`` never blocks a rerun.

The original failure: a full disk during the write left a 0-byte ``result.json`` and every
rerun then aborted with ``error: Expecting value: line 1 column 1 (char 0)``, naming no file.
"""

from __future__ import annotations

import errno
import json

import pytest
from typer.testing import CliRunner

import ridelab.io.files as files
from ridelab.cli.main import app
from ridelab.io.run import run_scenario
from ridelab.io.scenario import parse_scenario

runner = CliRunner()

SCENARIO = """
speeds = [15.0, 20.0]
[vehicle]
preset = "elantra-quarter-car"
[modes]
"""


def _write(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO)
    return path


def _result_files(out):
    return sorted(p.relative_to(out).as_posix() for p in out.rglob("result.json*"))


@pytest.mark.parametrize(
    "content",
    [
        "",  # the 0-byte file a full disk left
        '{"fingerprint": "ab',  # truncated
        "[1, 2]",  # valid JSON, wrong shape
        '{"fingerprint": "x", "point": {}, "result": 3}',  # a result that is not an object
        b"\xff\xfe\x00",  # not UTF-8
    ],
    ids=["empty", "truncated", "list", "bad-result", "binary"],
)
def test_a_damaged_result_is_moved_aside_and_recomputed(tmp_path, content):
    path, out = _write(tmp_path), tmp_path / "out"
    assert runner.invoke(app, ["run", str(path), "-o", str(out)]).exit_code == 0
    damaged = out / "modes" / "001_v20.0" / "result.json"
    good = json.loads(damaged.read_text())
    if isinstance(content, bytes):
        damaged.write_bytes(content)
    else:
        damaged.write_text(content)
    res = runner.invoke(app, ["run", str(path), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert f"warning: {damaged}: unreadable task result" in res.output
    assert "moved to result.json.corrupt-1" in res.output
    assert json.loads(damaged.read_text()) == good
    assert (damaged.parent / "result.json.corrupt-1").exists()
    assert json.loads((out / "summary.json").read_text())["complete"] is True


def test_a_full_disk_during_the_write_leaves_no_partial_result(tmp_path, monkeypatch):
    sc = parse_scenario(
        {"speeds": [15.0, 20.0], "vehicle": {"preset": "elantra-quarter-car"}, "modes": {}}
    )
    out = tmp_path / "out"
    real_fsync, calls = files._fsync, []

    def fsync_then_disk_full(path):
        calls.append(path)
        if path.name.startswith(".result.json") and len(calls) > 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        real_fsync(path)

    monkeypatch.setattr(files, "_fsync", fsync_then_disk_full)
    with pytest.raises(OSError, match="No space left"):
        run_scenario(sc, out)
    # the first task's result is whole, the second has none (not a 0-byte file), no debris
    assert _result_files(out) == ["modes/000_v15.0/result.json"]
    assert not [p for p in out.rglob(".*") if p.is_file()]
    partial = json.loads((out / "summary.json").read_text())
    assert (partial["complete"], partial["done"], partial["total"]) == (False, 1, 2)
    monkeypatch.setattr(files, "_fsync", real_fsync)
    summary = run_scenario(sc, out)
    assert summary["complete"] is True and set(summary["results"]["modes"]) == {"15.0", "20.0"}


def test_warnings_go_to_python_warnings_by_default(tmp_path):
    sc = parse_scenario(
        {"speeds": [20.0], "vehicle": {"preset": "elantra-quarter-car"}, "modes": {}}
    )
    run_scenario(sc, tmp_path)
    (tmp_path / "modes" / "000_v20.0" / "result.json").write_text("")
    with pytest.warns(RuntimeWarning, match="result.json: unreadable task result"):
        run_scenario(sc, tmp_path)


def test_an_interrupted_sequential_run_writes_a_partial_summary(tmp_path):
    sc = parse_scenario(
        {
            "speeds": [10.0, 15.0, 20.0, 25.0],
            "vehicle": {"preset": "elantra-quarter-car"},
            "modes": {},
        }
    )

    def progress(label, done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt, match="interrupted: 2 of 4 tasks done"):
        run_scenario(sc, tmp_path, progress=progress)
    partial = json.loads((tmp_path / "summary.json").read_text())
    assert (partial["complete"], partial["done"], partial["total"]) == (False, 2, 4)
    assert set(partial["results"]["modes"]) == {"10.0", "15.0"}
    summary = run_scenario(sc, tmp_path)
    assert summary["complete"] and summary["done"] == 4
