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
