"""``ridelab optimize SCENARIO``: the CLI optimum is rl.optimize's; a run killed after k
evaluations (its journal truncated to k entries) resumes with only the missing evaluations
computed; another problem's journal is refused; bad tables give one line naming the key."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli.main import app

runner = CliRunner()
DAMPER = "suspension_damper.c1"

SCENARIO = """
name = "damper for comfort under a working-space limit"
speeds = [20.0]
[vehicle]
preset = "elantra-quarter-car"
[road]
iso8608 = "C"
[optimize]
objective = "body_acc"
[optimize.constraints]
sws = ["<=", {limit}]
[optimize.parameters]
"suspension_damper.c1" = {{ lo = 300.0, hi = 5000.0 }}
[optimize.verify]
n = {n}
duration = 20.0
"""


def _write(tmp: Path, limit=0.012, n=0, extra="") -> Path:
    path = tmp / "opt.toml"
    path.write_text(SCENARIO.format(limit=limit, n=n) + extra, encoding="utf-8")
    return path


def _run(scenario: Path, out: Path, *args: str):
    res = runner.invoke(app, ["optimize", str(scenario), "-o", str(out), *args])
    return res


def _load(out: Path) -> dict:
    return json.loads((out / "optimum.json").read_text())


def test_cli_equals_rl_optimize_and_writes_the_report(tmp_path):
    sc = _write(tmp_path, n=4)
    out = tmp_path / "out"
    res = _run(sc, out)
    assert res.exit_code == 0, res.output
    got = _load(out)
    opt = rl.optimize(rl.preset("elantra-quarter-car"), rl.road.iso8608("C"), speed=20.0,
                      objective="body_acc", constraints={"sws": ("<=", 0.012)},
                      parameters=[DAMPER], bounds={DAMPER: (300.0, 5000.0)})  # fmt: skip
    assert got["status"] == opt.status == "converged"
    assert got["route"] == "pem"
    assert got["parameters"][DAMPER] == opt.parameters[DAMPER]  # the same path, bit for bit
    assert got["objective"]["body_acc"] == opt.objective
    assert got["constraints"]["sws"] == pytest.approx(0.012, rel=1e-8)
    assert len(got["history"]) == opt.n_evaluations == got["evaluations"]["computed"]
    hist = (out / "history.csv").read_text().splitlines()
    assert len(hist) == opt.n_evaluations + 1 and "body_acc [m/s^2]" in hist[0]
    (v,) = got["verification"]
    lo, hi = v["rms_ci"]["sws"]
    assert v["predicted"]["sws"] == pytest.approx(0.012, rel=1e-8) and lo < hi
    for name in ("optimize.png", "verify_0.png", "report.html", "journal.json"):
        assert (out / name).is_file(), name
    report = (out / "report.html").read_text()
    assert "Monte Carlo" in report and f"{lo:.5g}" in report


def test_resume_recomputes_only_the_missing_evaluations(tmp_path):
    sc = _write(tmp_path)
    out = tmp_path / "out"
    assert _run(sc, out).exit_code == 0
    first = _load(out)
    journal = json.loads((out / "journal.json").read_text())
    n = len(journal["entries"])
    assert n == first["evaluations"]["computed"] >= 4
    k = n // 2
    journal["entries"] = journal["entries"][:k]  # killed after k evaluations
    (out / "journal.json").write_text(json.dumps(journal))
    res = _run(sc, out)
    assert res.exit_code == 0, res.output
    again = _load(out)
    assert again["evaluations"] == {**first["evaluations"], "computed": n - k, "replayed": k}
    assert again["parameters"] == first["parameters"]
    assert again["history"] == first["history"]
    # a complete journal: nothing computed
    assert _run(sc, out).exit_code == 0
    assert _load(out)["evaluations"]["computed"] == 0
    # another problem (a different limit) refuses this journal, naming it
    other = _write(tmp_path, limit=0.011)
    res = _run(other, out)
    assert res.exit_code == 2
    assert "journal" in res.output and "journal.json" in res.output
    assert "another problem" in res.output


@pytest.mark.parametrize(
    ("extra", "replace", "key"),
    [
        ("", ('"suspension_damper.c1" = {', '"suspension.k7" = {'),
         'optimize.parameters."suspension.k7"'),
        ("", ("lo = 300.0, hi = 5000.0", "lo = 6000.0, hi = 5000.0"),
         'optimize.parameters."suspension_damper.c1"'),
        ("", ('objective = "body_acc"', 'objective = "body_jerk"'), "optimize.objective"),
        ("", ('sws = ["<=", 0.012]', 'sws = ["<", 0.012]'), "optimize.constraints.sws"),
        ("[optimize.wrong]\na = 1\n", ("", ""), "optimize.wrong"),
        ("[[optimize.cases]]\nroad = { iso9999 = \"C\" }\nspeed = 20.0\n", ("", ""),
         "optimize.cases.0.road.iso9999"),
    ],
)
def test_bad_table_is_one_line_naming_the_key(tmp_path, extra, replace, key):
    sc = _write(tmp_path, extra=extra)
    sc.write_text(sc.read_text().replace(*replace) if replace[0] else sc.read_text())
    res = _run(sc, tmp_path / "out")
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), res.output
    assert key in lines[0], lines[0]


def test_pareto_on_a_pool_with_journals(tmp_path):
    text = SCENARIO.format(limit=0.012, n=0).replace('objective = "body_acc"', (
        'kind = "pareto"\nobjectives = ["body_acc", "sws"]\nn = 4\nworkers = 2'))
    text = text.replace('[optimize.constraints]\nsws = ["<=", 0.012]\n', "")
    sc = tmp_path / "front.toml"
    sc.write_text(text)
    out = tmp_path / "out"
    res = _run(sc, out)
    assert res.exit_code == 0, res.output
    got = _load(out)
    assert got["kind"] == "pareto" and got["n_points"] == 4
    assert got["statuses"] == ["converged"] * 4
    assert len(list((out / "journal").glob("point-*.json"))) == 4
    # the same front as rl.pareto in one process (warm-started points: other paths, the
    # same optima)
    fr = rl.pareto(rl.preset("elantra-quarter-car"), rl.road.iso8608("C"), speed=20.0,
                   objectives=("body_acc", "sws"), parameters=[DAMPER],
                   bounds={DAMPER: (300.0, 5000.0)}, n=4)  # fmt: skip
    for m in ("body_acc", "sws"):
        assert got["values"][m] == pytest.approx(list(fr.values[m]), rel=1e-7)
    # a rerun replays every point
    assert _run(sc, out).exit_code == 0
    assert _load(out)["evaluations"]["computed"] == 0
    assert np.allclose(_load(out)["values"]["sws"], got["values"]["sws"], rtol=0, atol=0)


def test_ridelab_run_points_an_optimize_only_scenario_to_its_command(tmp_path):
    path = _write(tmp_path)
    res = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "out")])
    assert res.exit_code == 2 and "ridelab optimize FILE" in res.output
    assert not (tmp_path / "out" / "summary.json").exists()
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 0 and "[optimize] for `ridelab optimize`" in res.output
