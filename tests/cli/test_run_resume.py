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

    def fsync_then_disk_full(path):  # the second task's result.json meets a full disk
        calls.append(path)
        results = [p for p in calls if p.name.startswith(".result.json")]
        if path.name.startswith(".result.json") and len(results) > 1:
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


# --- issue 24 items 9 and 10: resume checks each stored result against its task -----------
SWEEP = """
name = "{name}"
speeds = [15.0, 20.0]
[vehicle]
preset = "elantra-quarter-car"
[random]
n = {n}
outputs = ["body_acc", "sws"]
[road]
iso8608 = "C"
[sweep]
parameters = {{ "body.mass" = [250.0, 300.0] }}
{workers}
"""


def _sweep(tmp_path, name="a", n=200, workers=""):
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP.format(name=name, n=n, workers=workers))
    return path


def _stamps(out):
    return {p: p.stat().st_mtime_ns for p in out.rglob("result.json")}


def _edit(path, change):
    stored = json.loads(path.read_text())
    change(stored)
    path.write_text(json.dumps(stored))


def _independent_rms(path, speed: float, mass: float) -> float:
    """The RMS body acceleration straight from the library on the scenario's grid (not
    from any stored file)."""
    import tomllib

    import ridelab as rl

    grid = parse_scenario(tomllib.loads(path.read_text())).random.values()
    model = rl.preset("elantra-quarter-car").replace({"body.mass": mass})
    res = rl.random_response(model, rl.road.iso8608("C"), speed=speed, f=grid,
                             outputs=["body_acc", "sws"])  # fmt: skip
    return float(res.summary()["rms"]["body_acc"])


@pytest.fixture(scope="module")
def finished_sweep(tmp_path_factory):
    """A finished sweep (4 random-response tasks), run once for the tests that damage it."""
    folder = tmp_path_factory.mktemp("finished")
    path, out = _sweep(folder), folder / "out"
    assert runner.invoke(app, ["run", str(path), "-o", str(out)]).exit_code == 0
    return path, out


@pytest.mark.parametrize(
    "damage",
    [
        lambda s: s.update(result={}),  # an empty result: complete with NaN holes before
        lambda s: s["result"]["rms"].update(body_acc="abc"),  # blocked every rerun before
        lambda s: s["result"]["rms"].update(body_acc=float("nan")),
        lambda s: s["result"]["rms"].update(body_acc=1.0),  # plausible, but edited
        lambda s: s.update(speed=20.0),  # another speed's result
        lambda s: s.update(point={"body.mass": 300.0}),  # another point's result
        lambda s: s.update(task="frf"),
        lambda s: s.pop("schema"),  # written by an older version
    ],
    ids=["empty", "abc", "nan", "edited", "speed", "point", "task", "old-layout"],
)
def test_a_stored_result_that_is_not_its_tasks_is_recomputed_with_a_warning(
    tmp_path, finished_sweep, damage
):
    import shutil

    path, out = finished_sweep[0], tmp_path / "out"
    shutil.copytree(finished_sweep[1], out)  # copy2: the times are kept
    target = next(p for p in out.rglob("result.json") if "000_v15.0" in str(p)
                  and "000_body.mass" in str(p))  # fmt: skip
    before = _stamps(out)
    _edit(target, damage)
    res = runner.invoke(app, ["run", str(path), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert f"warning: {target}: not this task's result" in res.output
    assert "moved to result.json.corrupt-1" in res.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is True
    value = summary["results"]["random"]["15.0"]["body.mass=250.0"]["rms"]["body_acc"]
    assert value == pytest.approx(_independent_rms(path, 15.0, 250.0), rel=1e-9)
    after = _stamps(out)
    assert [p for p in before if after[p] != before[p]] == [target]  # only that task ran


def test_a_nested_result_file_is_moved_aside(tmp_path):
    path, out = _write(tmp_path), tmp_path / "out"
    assert runner.invoke(app, ["run", str(path), "-o", str(out)]).exit_code == 0
    target = out / "modes" / "000_v15.0" / "result.json"
    target.write_text('{"fingerprint": ' + "[" * 100_000 + "]" * 100_000 + "}")
    res = runner.invoke(app, ["run", str(path), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert "unreadable task result (nested too deeply)" in res.output


def test_execution_only_settings_keep_the_finished_tasks(tmp_path):
    out = tmp_path / "out"
    assert runner.invoke(app, ["run", str(_sweep(tmp_path)), "-o", str(out)]).exit_code == 0
    before = _stamps(out)
    changed = _sweep(tmp_path, name="renamed", workers="workers = 2")
    res = runner.invoke(app, ["run", str(changed), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert _stamps(out) == before, "a rename or a worker count recomputed finished tasks"
    assert "warning" not in res.output
    # a setting that changes the numbers recomputes all of them, and says so once
    res = runner.invoke(app, ["run", str(_sweep(tmp_path, n=300)), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert "warning: 4 finished task result(s) are for other settings" in res.output
    assert all(t != before[p] for p, t in _stamps(out).items())
