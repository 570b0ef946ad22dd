"""One guard for every exception, and errors that stay short (issue 24 items 2 and 13).

The original failures: numpy ``MemoryError``, ``OverflowError`` (``frf --set
rear_tyre.c=1e300``), ``ZeroDivisionError`` and ``RecursionError`` (TOML nested 1,000 deep)
gave tracebacks; ``/dev/zero`` as the scenario exhausted memory; a 50 MB key put 52.8 MB on
stderr and 10⁶ bad speeds a million lines; ``| head`` printed ``error: Broken pipe``.
"""

from __future__ import annotations

import subprocess
import sys
from concurrent.futures.process import BrokenProcessPool

import pytest
import typer
from typer.testing import CliRunner

from ridelab.cli._common import guarded, model_from_cli, parameter_table
from ridelab.cli.main import app
from ridelab.errors import RidelabError, ScenarioError

runner = CliRunner()


def _app_raising(exc: BaseException) -> typer.Typer:
    small = typer.Typer()

    @small.command()
    @guarded
    def boom() -> None:
        raise exc

    return small


@pytest.mark.parametrize(
    ("exc", "code", "words"),
    [
        (MemoryError("Unable to allocate 7.63 GiB for an array with shape (2000, 2000)"), 2,
         "out of memory (Unable to allocate 7.63 GiB"),
        (OverflowError("cannot convert float infinity to integer"), 2, "numeric overflow"),
        (ZeroDivisionError("float division by zero"), 2, "division by zero"),
        (FloatingPointError("overflow encountered"), 2, "arithmetic error"),
        (RecursionError("maximum recursion depth exceeded"), 2, "nested too deeply"),
        (BrokenProcessPool("A process in the process pool was terminated abruptly"), 2,
         "a worker process died abruptly"),
        (LookupError("a bug"), 1, "internal error: LookupError: a bug"),
    ],
)  # fmt: skip
def test_every_exception_is_one_line_with_its_exit_code(exc, code, words):
    res = runner.invoke(_app_raising(exc), [])
    assert res.exit_code == code, res.output
    assert "Traceback" not in res.output and res.exception is None or isinstance(
        res.exception, SystemExit
    )
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], res.output


def test_a_huge_message_is_cut_and_many_lines_are_counted():
    res = runner.invoke(_app_raising(RidelabError("x" * 50_000_000)), [])
    assert res.exit_code == 2 and len(res.output) < 1000
    assert res.output.rstrip().endswith("…")
    many = "\n".join(f"problem {i}" for i in range(1_000_000))
    res = runner.invoke(_app_raising(ScenarioError(many)), [])
    assert len(res.output.splitlines()) <= 42 and "… and 999,960 more" in res.output


def test_frf_with_an_extreme_tyre_damping_is_one_line(tmp_path):
    res = runner.invoke(app, ["frf", "seed000-calibrated-half-car", "-o", str(tmp_path),
                              "--set", "rear_tyre.c=1e300"])  # fmt: skip
    assert res.exit_code == 2, res.output
    assert res.output.startswith("error: ") and len(res.output.strip().splitlines()) == 1


def test_every_set_error_names_the_parameter():
    """Bad values for every parameter of a preset: each message names the path."""
    rows = parameter_table(model_from_cli("seed000-calibrated-half-car"))
    checked = 0
    for row in rows:
        for text in ("abc", "inf", "nan", "-1e300", "1e400", "", "1e300"):
            try:
                model_from_cli("seed000-calibrated-half-car", [f"{row['path']}={text}"])
            except (RidelabError, ValueError, TypeError) as exc:
                assert row["path"] in str(exc) or "--set" in str(exc), (row["path"], text, exc)
                checked += 1
    assert checked > 3 * len(rows)


def test_a_huge_set_key_gives_a_short_error():
    res = runner.invoke(app, ["modes", "elantra-quarter-car", "--set", "k" * 5_000_000 + "=1"])
    assert res.exit_code == 2 and len(res.output) < 2000, len(res.output)


def test_a_closed_stdout_ends_quietly():
    """``ridelab schema | head -c 0``: the reader is gone before the first write."""
    proc = subprocess.Popen(
        [sys.executable, "-c", "from ridelab.cli.main import main; main()", "schema"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )  # fmt: skip
    assert proc.stdout is not None
    proc.stdout.close()
    _, stderr = proc.communicate(timeout=60)
    assert b"Broken pipe" not in stderr and b"Traceback" not in stderr, stderr
    assert proc.returncode in (0, 141), stderr
