"""No command answers bad input with a traceback: a non-zero exit and one message naming the
offending option, parameter or file.

The original failures (7 of 60 hand-picked cases printed a traceback): unwritable output
paths in ``spectrum``, ``reproduce`` and ``road``; ``spectrum --n-f 1``;
``reproduce seed-000 --preset bounce-pitch-half-car``; ``--set body.mass=abc`` said only
``could not convert string to float: 'abc'``.
"""

from __future__ import annotations

import subprocess
import sys

import pytest
from typer.testing import CliRunner

from ridelab.cli.main import app

runner = CliRunner()

QC = "elantra-quarter-car"
HC = "seed000-calibrated-half-car"

#: (arguments, text the message must contain); {tmp}, {blocked} (a folder under a regular
#: file: unwritable even for root), {binary}, {text} and {scenario} are filled in per test
CASES = [
    # the original seven
    (["spectrum", QC, "--n-f", "50", "-o", "{blocked}"], "{blocked_parent}"),
    (["reproduce", "seed-000", "--n-f", "50", "-o", "{blocked}"], "{blocked_parent}"),
    (["road", "generate", "--length", "200", "-o", "{blocked}"], "{blocked_parent}"),
    (["spectrum", QC, "--n-f", "1"], "--n-f"),
    (["reproduce", "seed-000", "--preset", "bounce-pitch-half-car"], "--preset"),
    (["modes", QC, "--set", "body.mass=abc"], "body.mass='abc': expected a number in kg"),
    (["validate", "{binary}"], "{binary}"),
    # presets, modes, frf
    (["presets", "no-such-car"], "no-such-car"),
    (["presets", "--parameters"], "PRESET"),
    (["modes", "no-such-car"], "no-such-car"),
    (["modes", QC, "--set", "nosuch.k=1"], "nosuch.k"),
    (["modes", QC, "--set", "body.mass"], "PATH=VALUE"),
    (["modes", QC, "--set", "=3"], "PATH=VALUE"),
    (["modes", QC, "--set", "body.mass=-1"], "body.mass = -1.0"),
    (["modes", QC, "--set", "body.mass=nan"], "body.mass"),
    (["modes", QC, "--set", "tyre.lift_off=maybe"], "tyre.lift_off='maybe'"),
    (["modes", QC, "--set", "body.mass=1", "--set", "body.mass=2"], "given twice"),
    (["modes", QC, "--about", "sideways"], "sideways"),
    (["modes", QC, "--speed", "nan"], "speed"),
    (["frf", QC, "-o", "{tmp}/f", "--f-min", "0"], "fmin"),
    (["frf", QC, "-o", "{tmp}/f", "--n-f", "1"], "--n-f"),
    (["frf", QC, "-o", "{blocked}"], "{blocked_parent}"),
    (["frf", QC, "-o", "{tmp}/f", "--set", "tyre.k=stiff"], "tyre.k='stiff'"),
    # spectrum
    (["spectrum", QC, "--road", "Q", "-o", "{tmp}/s"], "'Q'"),
    (["spectrum", QC, "--road", "-1e-4", "-o", "{tmp}/s"], "gd_n0"),
    (["spectrum", QC, "--speed", "-1", "-o", "{tmp}/s"], "speed"),
    (["spectrum", QC, "--set", "body.mass=heavy", "-o", "{tmp}/s"], "body.mass='heavy'"),
    (["spectrum", QC, "--f-max", "0", "-o", "{tmp}/s"], "f"),
    # simulate
    (["simulate", QC, "-o", "{tmp}/m", "--dt", "0"], "dt"),
    (["simulate", QC, "-o", "{tmp}/m", "--duration", "-1"], "duration"),
    (["simulate", QC, "-o", "{tmp}/m", "--duration", "1", "--integrator", "rk5"], "rk5"),
    (["simulate", QC, "-o", "{tmp}/m", "--duration", "1", "--signal", "nope"], "nope"),
    (["simulate", QC, "-o", "{tmp}/m", "--bump", "0.1", "--n-runs", "3"], "--bump"),
    (["simulate", QC, "-o", "{tmp}/m", "--road", "Z"], "'Z'"),
    (["simulate", QC, "-o", "{blocked}"], "{blocked_parent}"),
    (["simulate", QC, "-o", "{tmp}/m", "--set", "tyre.c=soft"], "tyre.c='soft'"),
    # road
    (["road", "generate", "--class", "Q", "-o", "{tmp}"], "road_class = 'Q'"),
    (["road", "generate", "--length", "-1", "-o", "{tmp}"], "length = -1.0"),
    (["road", "generate", "--dx", "0", "-o", "{tmp}"], "dx"),
    (["road", "generate", "--synthesis", "fractal", "-o", "{tmp}"], "fractal"),
    (["road", "psd", "{tmp}/missing.csv"], "missing.csv"),
    (["road", "psd", "{binary}"], "{binary}"),
    (["road", "psd", "{text}"], "{text}"),
    (["road", "psd", "{tmp}"], "{tmp}"),
    # scenarios
    (["validate", "{tmp}/missing.toml"], "missing.toml"),
    (["validate", "{text}"], "not valid TOML"),
    (["validate", "{tmp}"], "{tmp}"),
    (["validate", "{scenario}"], 'vehicle.set."body.mass"'),
    (["run", "{binary}", "-o", "{tmp}/r"], "{binary}"),
    (["run", "{scenario}", "-o", "{tmp}/r"], 'vehicle.set."body.mass"'),
    (["run", "{good}", "-o", "{blocked}"], "{blocked_parent}"),
    (["run", "{good}", "-o", "{tmp}/r", "--workers", "0"], "workers = 0"),
    # reproduce, demo
    (["reproduce", "seed-000", "--preset", "nope"], "nope"),
    (["reproduce", "seed-000", "--n-f", "1"], "--n-f"),
    (["demo", "-o", "{blocked}"], "{blocked_parent}"),
]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("bad")
    (tmp / "blocker").write_text("a file, not a folder")
    (tmp / "binary.dat").write_bytes(b"\xff\xfe\x00\x81 not text")
    (tmp / "text.csv").write_text("this is = not [ a table, nor numbers\n")
    (tmp / "bad.toml").write_text(
        f'speeds = [20.0]\n[vehicle]\npreset = "{QC}"\n[vehicle.set]\n"body.mass" = "abc"\n'
    )
    (tmp / "good.toml").write_text(f'speeds = [20.0]\n[vehicle]\npreset = "{QC}"\n[modes]\n')
    return {
        "tmp": str(tmp),
        "blocked": str(tmp / "blocker" / "out"),
        "blocked_parent": str(tmp / "blocker"),
        "binary": str(tmp / "binary.dat"),
        "text": str(tmp / "text.csv"),
        "scenario": str(tmp / "bad.toml"),
        "good": str(tmp / "good.toml"),
    }


@pytest.mark.filterwarnings("ignore:loadtxt")
@pytest.mark.parametrize(("args", "expected"), CASES, ids=[" ".join(c[0]) for c in CASES])
def test_bad_invocation_exits_cleanly_naming_the_culprit(files, args, expected):
    args = [a.format(**files) for a in args]
    res = runner.invoke(app, args)
    assert res.exit_code != 0, res.output
    assert isinstance(res.exception, SystemExit), f"uncaught {res.exception!r}"
    assert "Traceback" not in res.output
    assert expected.format(**files) in res.output, res.output


def test_a_real_process_prints_one_line_and_no_traceback(files):
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            "from ridelab.cli.main import app; app()",
            "spectrum",
            QC,
            "--n-f",
            "50",
            "-o",
            files["blocked"],
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().startswith("error: ") and files["blocked_parent"] in proc.stderr
