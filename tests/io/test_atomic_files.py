"""Atomic writes: a failing writer (a full disk, a crash) leaves the old file or none."""

from __future__ import annotations

import errno

import pytest

from ridelab.io.files import (
    atomic_path,
    move_aside,
    remove_temporaries,
    write_json_atomic,
    write_text_atomic,
)


def _disk_full(path):
    path.write_text("half a fi")
    raise OSError(errno.ENOSPC, "No space left on device", str(path))


def test_a_failed_write_keeps_the_previous_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "result.json"
    write_json_atomic(target, {"ok": 1})
    with pytest.raises(OSError, match="No space left"), atomic_path(target) as tmp:
        _disk_full(tmp)
    assert target.read_text() == '{\n  "ok": 1\n}'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]


def test_a_failed_first_write_leaves_no_file_at_all(tmp_path):
    target = tmp_path / "summary.json"
    with pytest.raises(OSError), atomic_path(target) as tmp:
        _disk_full(tmp)
    assert list(tmp_path.iterdir()) == []


def test_writers_keep_the_suffix_and_text_is_utf8(tmp_path):
    with atomic_path(tmp_path / "a.csv") as tmp:
        assert tmp.suffix == ".csv" and tmp.parent == tmp_path
        tmp.write_text("x\n")
    assert write_text_atomic(tmp_path / "b.txt", "m/s²").read_bytes() == "m/s²".encode()


def test_move_aside_numbers_the_copies(tmp_path):
    bad = tmp_path / "result.json"
    for n in (1, 2):
        bad.write_text("")
        assert move_aside(bad).name == f"result.json.corrupt-{n}"
    assert not bad.exists()


def test_temporaries_of_a_killed_writer_are_removed(tmp_path):
    with pytest.raises(KeyboardInterrupt), atomic_path(tmp_path / "frf.png") as tmp:
        leftover = tmp.with_name(tmp.name.replace(".frf.png", ".modes.csv"))
        leftover.write_text("what a killed process leaves")  # its finally never ran
        raise KeyboardInterrupt
    (tmp_path / ".hidden-but-mine").write_text("kept")
    assert remove_temporaries(tmp_path) == 1
    assert [p.name for p in tmp_path.iterdir()] == [".hidden-but-mine"]


def test_written_files_follow_the_umask(tmp_path):
    """A run's files are readable by others under the usual umask (0644 for 022), as a plain
    open() would make them, not the owner-only 0600 of a temporary file."""
    import os
    import stat

    from ridelab.io.files import write_text_atomic

    old = os.umask(0o022)
    try:
        p = write_text_atomic(tmp_path / "a.txt", "x")
        assert stat.S_IMODE(p.stat().st_mode) == 0o644
        os.umask(0o077)
        q = write_text_atomic(tmp_path / "b.txt", "x")
        assert stat.S_IMODE(q.stat().st_mode) == 0o600
        os.chmod(p, 0o640)  # a replaced file keeps its mode
        write_text_atomic(p, "y")
        assert stat.S_IMODE(p.stat().st_mode) == 0o640
    finally:
        os.umask(old)


# --- issue 24 item 11: start-up clean-up removes ridelab's own temporaries only ------------
def _temporary_of(pid_source: str, tmp_path):
    """A temporary that a real writer process leaves: ``alive`` keeps writing (sleeps inside
    atomic_path), ``dead`` is killed in the middle of its write."""
    import subprocess
    import sys

    code = (
        "import sys, time; from pathlib import Path; from ridelab.io.files import atomic_path\n"
        "with atomic_path(Path(sys.argv[1]) / 'result.json') as tmp:\n"
        "    tmp.write_text('half'); print(tmp.name, flush=True); time.sleep(60)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code, str(tmp_path)],
                            stdout=subprocess.PIPE, text=True)  # fmt: skip
    assert proc.stdout is not None
    name = proc.stdout.readline().strip()
    if pid_source == "dead":
        proc.kill()
        proc.wait()
    return proc, tmp_path / name


def test_cleanup_spares_users_files_and_a_live_runs_temporaries(tmp_path):
    live, live_tmp = _temporary_of("alive", tmp_path)
    try:
        _, dead_tmp = _temporary_of("dead", tmp_path)
        users = [tmp_path / ".notes.tmp-keep", tmp_path / ".x.tmp-abc123", tmp_path / "a.tmp-1"]
        for p in users:
            p.write_text("the user's")
        assert live_tmp.exists() and dead_tmp.exists()
        assert remove_temporaries(tmp_path) == 1
        assert not dead_tmp.exists(), "a dead writer's temporary was kept"
        assert live_tmp.exists(), "a live run's temporary was removed"
        assert all(p.read_text() == "the user's" for p in users)
    finally:
        live.kill()
        live.wait()


def test_run_scenario_cleanup_spares_a_users_file_in_the_task_folder(tmp_path):
    from ridelab.io.run import run_scenario
    from ridelab.io.scenario import parse_scenario

    sc = parse_scenario({"speeds": [20.0], "vehicle": {"preset": "elantra-quarter-car"},
                         "modes": {}})  # fmt: skip
    run_scenario(sc, tmp_path)
    mine = tmp_path / "modes" / "000_v20.0" / ".draft.tmp-notes"
    top = tmp_path / ".plot.tmp-1"
    mine.write_text("keep")
    top.write_text("keep")
    run_scenario(sc, tmp_path)
    assert mine.read_text() == "keep" and top.read_text() == "keep"


def test_run_folders_and_files_follow_the_umask(tmp_path):
    """Issue 24 item 12 (issue 19 fixed the files): every file and folder of a run is
    ``0666``/``0777`` less the umask (0644/0755 under 022, 0640/0750 under 027)."""
    import os
    import stat

    from ridelab.io.run import run_scenario
    from ridelab.io.scenario import parse_scenario

    sc = parse_scenario({"speeds": [20.0], "vehicle": {"preset": "elantra-quarter-car"},
                         "modes": {}})  # fmt: skip
    old = os.umask(0o022)
    try:
        for mask in (0o022, 0o027):
            os.umask(mask)
            out = tmp_path / f"u{mask:o}"
            run_scenario(sc, out)
            found = list(out.rglob("*"))
            assert len(found) >= 4
            for p in found:
                want = (0o777 if p.is_dir() else 0o666) & ~mask
                assert stat.S_IMODE(p.stat().st_mode) == want, (p, oct(p.stat().st_mode))
    finally:
        os.umask(old)
