"""``ridelab validate`` makes every check ``ridelab run`` makes (issue 24 item 7).

The original failures: 15 scenarios passed ``validate`` and failed in ``run``: ``[simulate] n =
1``, speeds or steps that the Monte Carlo guard refuses, an unstable ``dt``, 1e300 parameters,
a bad scheduler address, a sweep whose folder name exceeds the file system's limit.

For every check: ``validate`` reports it, ``run_scenario`` refuses with the same problem lines
before it writes anything, and the task itself, started without the checks, really fails
(the check reports a failure that exists, not one made up).
"""

from __future__ import annotations

import copy
import errno
import json

import pytest
from typer.testing import CliRunner

from ridelab.cli.main import app
from ridelab.errors import ScenarioError
from ridelab.io.run import _points, _run_task, _tasks, run_problems, run_scenario
from ridelab.io.scenario import parse_scenario

runner = CliRunner()
BASE = {"speeds": [20.0], "vehicle": {"preset": "elantra-quarter-car"}, "road": {"iso8608": "C"}}
HALF = {"preset": "seed000-calibrated-half-car"}


def _long_sweep() -> dict:
    """A sweep over every parameter of the half car at its own value: one point, a task
    folder name of several hundred bytes."""
    from ridelab.cli._common import model_from_cli, parameter_table

    rows = parameter_table(model_from_cli(HALF["preset"]))
    return {"parameters": {r["path"]: [r["value"]] for r in rows
                           if isinstance(r["value"], int | float)}}  # fmt: skip


#: (id, scenario tables over BASE, words of the problem)
CASES = [
    ("simulate-n-1", {"simulate": {"n": 1, "duration": 2.0, "dt": 1e-3}}, "n = 1: must be"),
    ("monte-carlo-guard", {"simulate": {"n": 100000, "duration": 2000.0, "dt": 1e-4}},
     "monte_carlo: refused"),
    ("unstable-dt", {"simulate": {"n": 2, "duration": 2.0, "dt": 0.1}}, "dt = 0.1: too large"),
    ("unstable-bump-dt", {"simulate": {"n": 0, "duration": 2.0, "dt": 0.1,
                                       "bump": {"height": 0.05}}}, "simulate.bump: dt = 0.1"),
    ("zero-division", {"vehicle": {"preset": "hnes-half-vehicle",
                                   "set": {"front_hnes.n": 1e308}}, "modes": {}},
     "cannot be assembled (ZeroDivisionError"),
    # (a 1e300 kg mass is refused where it is set: body masses lie in 1e-9–1e9 kg)
    ("huge-spring", {"vehicle": {"preset": "elantra-quarter-car",
                                 "set": {"suspension.k1": 1e300}},
                     "random": {}}, "static equilibrium not found"),
    ("huge-tyre-damping-random", {"vehicle": {**HALF, "set": {"rear_tyre.c": 1e300}},
                                  "random": {}}, "not asymptotically stable"),
    ("huge-tyre-damping-frf", {"vehicle": {**HALF, "set": {"rear_tyre.c": 1e300}}, "frf": {}},
     "frf: the frequency responses reach"),
    ("long-folder-name", {"vehicle": HALF, "modes": {}, "sweep": "long"},
     "more than the file system's limit of"),
]  # fmt: skip


def _scenario(tables: dict) -> dict:
    data = copy.deepcopy(BASE)
    data.update(copy.deepcopy(tables))
    if data.get("sweep") == "long":
        data["sweep"] = _long_sweep()
    return data


def _problem_lines(text: str) -> list[str]:
    return [line.strip() for line in text.splitlines()[1:] if line.strip()]


@pytest.mark.parametrize(("tables", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_validate_and_run_report_the_same_problem_and_the_task_really_fails(
    tmp_path, tables, words
):
    data = _scenario(tables)
    path = tmp_path / "s.toml"
    path.write_text(_toml(data))
    res = runner.invoke(app, ["validate", str(path), "-o", str(tmp_path / "out")])
    assert res.exit_code == 2, res.output
    assert words in res.output, res.output
    sc = parse_scenario(data)
    with pytest.raises(ScenarioError) as run_err:
        run_scenario(sc, tmp_path / "out")
    assert not (tmp_path / "out").exists(), "run wrote something before refusing"
    ran, validated = _problem_lines(str(run_err.value)), _problem_lines(res.output)
    assert len(ran) == len(validated) >= 1  # the CLI cuts a line at 400 characters
    assert all(r.startswith(v.removesuffix("…")) for r, v in zip(ran, validated, strict=True))
    # the task itself, started without the checks, fails the same way
    task = _tasks(sc, _points(sc))[0]
    task_dir = tmp_path / "task" / task.folder(tmp_path, len(sc.speeds), 1).name
    if words.startswith("more than the file system"):
        with pytest.raises(OSError) as os_err:
            _run_task((sc.model_dump(mode="json"), "fp", task, str(
                task.folder(tmp_path / "task", len(sc.speeds), 1))))
        assert os_err.value.errno == errno.ENAMETOOLONG
        return
    with pytest.raises((ValueError, RuntimeError, ArithmeticError)):
        _run_task((sc.model_dump(mode="json"), "fp", task, str(task_dir)))


def _toml(data: dict) -> str:
    """A scenario mapping as TOML (tables of scalars, lists and one nesting level)."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    top = [f"{k} = {value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    lines = top[:]
    for name, table in data.items():
        if not isinstance(table, dict):
            continue
        lines.append(f"[{name}]")
        for k, v in table.items():
            if isinstance(v, dict):
                inner = ", ".join(f"{json.dumps(a)} = {value(b)}" for a, b in v.items())
                lines.append(f"{k} = {{ {inner} }}")
            else:
                lines.append(f"{json.dumps(k)} = {value(v)}")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(
    ("scheduler", "words"),
    [("tcp://10.0.0.5:99999", "sweep.scheduler: must be a Dask scheduler address"),
     ("http://10.0.0.5:8786", "sweep.scheduler: must be a Dask scheduler address"),
     ("tcp://10.0.0.5:8786", "only when you allow it")],
)  # fmt: skip
def test_a_scheduler_from_a_scenario_needs_a_valid_address_and_the_users_consent(
    tmp_path, monkeypatch, scheduler, words
):
    monkeypatch.delenv("RIDELAB_ALLOW_SCHEDULER", raising=False)
    data = {**BASE, "modes": {}, "sweep": {"parameters": {"body.mass": [250.0, 300.0]},
                                           "scheduler": scheduler}}  # fmt: skip
    path = tmp_path / "s.toml"
    path.write_text(_toml(data))
    for command in (["validate", str(path)], ["run", str(path), "-o", str(tmp_path / "o")]):
        res = runner.invoke(app, command)
        assert res.exit_code == 2 and words in res.output, res.output
    assert not (tmp_path / "o").exists()
    if words == "only when you allow it":  # allowed: validate passes (it connects to nothing)
        assert runner.invoke(app, ["validate", str(path), "--allow-scheduler"]).exit_code == 0
        monkeypatch.setenv("RIDELAB_ALLOW_SCHEDULER", "1")
        assert run_problems(parse_scenario(data)) == []


def test_what_validate_accepts_run_completes(tmp_path):
    data = {**BASE, "frf": {"n": 50}, "modes": {},
            "simulate": {"n": 2, "duration": 2.0, "dt": 2e-3, "bump": {"height": 0.02}}}
    path = tmp_path / "ok.toml"
    path.write_text(_toml(data))
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 0, res.output
    summary = run_scenario(parse_scenario(data), tmp_path / "out")
    assert summary["complete"] is True and summary["done"] == 3
