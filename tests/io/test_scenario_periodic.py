"""Scenario tables for the periodic analyses: ``[periodic]``, ``[frequency_sweep]`` and
``[hbm]`` run by ``ridelab run`` give the numbers of the library called directly (bitwise:
the same calls, the JSON and NetCDF round trips exact), land in ``summary.json``,
``sweep.nc`` (with units) and ``report.html``, are refused with their key paths when bad, and
resume without recomputing a finished task."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli.main import app
from ridelab.errors import ScenarioError
from ridelab.io import run as run_module
from ridelab.io.run import check_run, run_scenario
from ridelab.io.scenario import parse_scenario

PRESET = "bifurcation-quarter-car"
SPEED = 20.0
OPTS = {"transient_periods": 40, "record_periods": 16, "steps_per_period": 200}
PERIODIC = {"frequency": 4.0, "amplitude": 0.05, **OPTS, "outputs": ["body_acc", "sws"]}
FSWEEP = {"start": 2.5, "stop": 4.5, "n_values": 4, "amplitude": 0.05, "direction": "both",
          **OPTS, "outputs": ["sws"]}  # fmt: skip
HBM = {"start": 2.0, "stop": 3.0, "amplitude": 0.01, "harmonics": 3, "sweep_points": 0,
       "outputs": ["sws"]}  # fmt: skip
TYRE_C = 50.0


def _scenario(**tables):
    return {"name": "periodic tables", "speeds": [SPEED], "vehicle": {"preset": PRESET},
            **tables}  # fmt: skip


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The three tables at one speed and a one-value parameter sweep (so that sweep.nc is
    written): three tasks."""
    out = tmp_path_factory.mktemp("periodic")
    data = _scenario(periodic=PERIODIC, frequency_sweep=FSWEEP, hbm=HBM,
                     sweep={"parameters": {"tyre.c": [TYRE_C]}})  # fmt: skip
    summary = run_scenario(parse_scenario(data), out)
    return out, summary


def _model():
    return rl.preset(PRESET).replace({"tyre.c": TYRE_C})


def _result(summary, table):
    return summary["results"][table]["20.0"][f"tyre.c={TYRE_C!r}"]


def _folder(out, table):
    return out / table / "000_v20.0" / f"000_tyre.c={TYRE_C!r}"


def test_periodic_table_equals_the_library(run):
    out, summary = run
    pr = rl.periodic_response(_model(), 4.0, 0.05, speed=SPEED, outputs=["body_acc", "sws"],
                              options=OPTS)  # fmt: skip
    res = _result(summary, "periodic")
    assert res["regime"] == pr.regime and res["period"] == pr.period
    assert res["lle_1_s"] == pr.lle  # bitwise: the same call, repr round trip
    for q in pr.quantities:
        assert res["equivalent_rms"][q] == pr.equivalent_rms[q], q
        assert res["max"][q] == pr.max[q] and res["min"][q] == pr.min[q], q
    stored = np.loadtxt(_folder(out, "periodic") / "poincare.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(stored[:, 1:], pr.poincare, rtol=1e-15, atol=0)
    ds = xr.open_dataset(out / "sweep.nc", engine="scipy")
    amp = ds["periodic.amplitude.body_acc"]
    assert amp.attrs["units"] == "m/s^2" and amp.dims == ("speed", "tyre.c")
    assert float(amp.values[0, 0]) == (pr.max["body_acc"] - pr.min["body_acc"]) / 2
    assert ds["periodic.lle"].attrs["units"] == "1/s"
    assert float(ds["periodic.lle"].values[0, 0]) == pr.lle


def test_frequency_sweep_table_equals_the_library(run):
    out, summary = run
    sw = rl.sweep_response(_model(), "excitation.frequency_hz", np.linspace(2.5, 4.5, 4),
                           amplitude=0.05, direction="both", speed=SPEED, outputs=["sws"],
                           options=OPTS)  # fmt: skip
    mine = xr.open_dataset(_folder(out, "frequency_sweep") / "sweep.nc", engine="scipy")
    theirs = sw.to_xarray()
    for name in theirs.data_vars:
        a, b = np.asarray(mine[name].values), np.asarray(theirs[name].values)
        if a.dtype.kind == "f":
            np.testing.assert_array_equal(a, b, err_msg=name)
    res = _result(summary, "frequency_sweep")
    assert res["hysteresis"] == [list(h) for h in sw.hysteresis]
    assert len(res["jumps"]) == len(sw.jumps)
    peak = max(float(np.max(b.equivalent_rms["sws"])) for b in sw.branches)
    ds = xr.open_dataset(out / "sweep.nc", engine="scipy")
    var = ds["frequency_sweep.peak_equivalent_rms.sws"]
    assert var.attrs["units"] == "m" and float(var.values[0, 0]) == peak
    assert ds["frequency_sweep.peak_at.sws"].attrs["units"] == "Hz"
    jumps = ds["frequency_sweep.jumps.sws"]
    assert float(jumps.values[0, 0]) == sum(j.quantity == "sws" for j in sw.jumps)
    assert float(ds["frequency_sweep.hysteresis_intervals"].values[0, 0]) == len(sw.hysteresis)


def test_hbm_table_equals_the_library(run):
    out, summary = run
    br = rl.continuation(_model(), "excitation.frequency_hz", 2.0, 3.0, amplitude=0.01,
                         harmonics=3, speed=SPEED, outputs=["sws"])  # fmt: skip
    mine = xr.open_dataset(_folder(out, "hbm") / "branch.nc")
    theirs = br.to_xarray()
    for name in theirs.data_vars:
        a, b = np.asarray(mine[name].values), np.asarray(theirs[name].values)
        if a.dtype.kind in "fc":
            np.testing.assert_array_equal(a, b, err_msg=name)
    res = _result(summary, "hbm")
    assert res["points"] == len(br) and res["stable_points"] == int(br.stable.sum())
    assert [b["value"] for b in res["bifurcations"]] == [b.value for b in br.bifurcations]
    ds = xr.open_dataset(out / "sweep.nc", engine="scipy")
    assert float(ds["hbm.folds"].values[0, 0]) == len(br.folds())
    peak = float(np.max(br.equivalent_rms["sws"][br.converged]))
    assert float(ds["hbm.peak_equivalent_rms.sws"].values[0, 0]) == peak
    assert (_folder(out, "hbm") / "branch.png").stat().st_size > 0


def test_the_report_shows_the_periodic_tables(run):
    out, summary = run
    text = (out / "report.html").read_text(encoding="utf-8")
    assert "content='complete'" in text
    for table in ("periodic", "frequency_sweep", "hbm"):
        for row in _result(summary, table)["headline"]:
            assert f"{row['value']:.4g}" in text, (table, row)
    assert "frequency sweep (state carried): peak equivalent RMS" in text


# --- bad input, refused with its key path -------------------------------------------------
@pytest.mark.parametrize(
    ("tables", "where"),
    [
        ({"periodic": {**PERIODIC, "frequency": -1.0}}, "periodic.frequency"),
        ({"periodic": {**PERIODIC, "bogus": 1}}, "periodic.bogus"),
        ({"periodic": {**PERIODIC, "outputs": ["nope"]}}, "periodic.outputs.0: output 'nope'"),
        ({"periodic": {**PERIODIC, "initial": {"body.zz": 0.1}}},
         'periodic.initial."body.zz": no state'),
        ({"periodic": {**PERIODIC, "record_periods": 1}}, "periodic.record_periods"),
        ({"frequency_sweep": {**FSWEEP, "direction": "sideways"}}, "frequency_sweep.direction"),
        ({"frequency_sweep": {**FSWEEP, "parameter": "tyre.nope", "frequency": 3.0}},
         "frequency_sweep.parameter"),
        ({"frequency_sweep": {k: v for k, v in FSWEEP.items() if k != "amplitude"}},
         "frequency_sweep: parameter = 'excitation.frequency_hz' needs amplitude"),
        ({"frequency_sweep": {**FSWEEP, "start": -1.0}}, "frequency_sweep: start = -1.0"),
        ({"hbm": {**HBM, "harmonics": 0}}, "hbm.harmonics"),
        ({"hbm": {**HBM, "stop": 2.0}}, "hbm: start = stop = 2.0"),
        ({"hbm": {**HBM, "solver": "newton"}}, "hbm.solver"),
        ({"hbm": {**HBM, "outputs": ["sws", "sws"]}}, "'sws' at outputs.1 repeats outputs.0"),
        ({"frequency_sweep": {**FSWEEP, "parameter": "excitation.nope", "frequency": 3.0}},
         "frequency_sweep.parameter: 'excitation.nope' is not a forcing parameter"),
    ],
    ids=["freq", "unknown", "output", "state", "record", "direction", "path", "amplitude",
         "range", "harmonics", "empty-range", "solver", "duplicate", "forcing"],
)
def test_bad_input_is_refused_with_its_key_path(tables, where):
    with pytest.raises(ScenarioError) as exc:
        parse_scenario(_scenario(**tables))
    assert where in str(exc.value)


def test_the_start_checks_name_the_rule_and_force_lifts_the_cost_guard():
    bad = parse_scenario(_scenario(periodic={**PERIODIC, "frequency": 2.0,
                                             "steps_per_period": 16}))  # fmt: skip
    with pytest.raises(ScenarioError, match=r"periodic: steps_per_period = 16: too few"):
        check_run(bad)
    big = {**PERIODIC, "record_periods": 2_000_000}
    with pytest.raises(ScenarioError, match=r"periodic: .*2000000 recorded periods.*refused"):
        check_run(parse_scenario(_scenario(periodic=big)))
    check_run(parse_scenario(_scenario(periodic={**big, "force": True})))  # no error
    huge = {**FSWEEP, "n_values": 100_000, "record_periods": 5000}
    with pytest.raises(ScenarioError, match=r"frequency_sweep: .*sweep_response: 100000 values"):
        check_run(parse_scenario(_scenario(frequency_sweep=huge)))
    # `ridelab hbm --harmonics 1000` is refused (tests/test_cost_guards.py): so is the table
    with pytest.raises(ScenarioError, match=r"hbm: hbm: harmonics = 1000 .*refused"):
        check_run(parse_scenario(_scenario(hbm={**HBM, "harmonics": 1000})))
    check_run(parse_scenario(_scenario(hbm={**HBM, "harmonics": 1000, "force": True})))


def test_validate_and_schema_know_the_tables(tmp_path):
    runner = CliRunner()
    schema = json.loads(runner.invoke(app, ["schema"]).output)
    assert {"periodic", "frequency_sweep", "hbm"} <= set(schema["properties"])
    path = tmp_path / "s.toml"
    path.write_text(f'speeds = [20.0]\n[vehicle]\npreset = "{PRESET}"\n'
                    '[periodic]\nfrequency = 4.0\namplitude = 0.05\noutputs = ["nope"]\n'
                    '[hbm]\nharmonics = -2\n')  # fmt: skip
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code != 0
    assert "periodic.outputs.0" in res.output and "hbm.harmonics" in res.output
    path.write_text(f'speeds = [20.0]\n[vehicle]\npreset = "{PRESET}"\n'
                    '[periodic]\nfrequency = 4.0\namplitude = 0.05\n')  # fmt: skip
    res = runner.invoke(app, ["validate", str(path), "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["analyses"] == ["periodic"]


# --- resume --------------------------------------------------------------------------------
def test_an_interrupted_periodic_run_resumes_without_recomputing(tmp_path, monkeypatch):
    data = _scenario(periodic=PERIODIC)
    data["speeds"] = [15.0, 20.0]
    sc = parse_scenario(data)
    calls: list[float] = []
    real = run_module.TASKS["periodic"]

    def counted(sc, model, speed, out):
        calls.append(speed)
        return real(sc, model, speed, out)

    monkeypatch.setitem(run_module.TASKS, "periodic", counted)

    def stop_after_one(label, done, total):
        if done == 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt, match="interrupted: 1 of 2 tasks done"):
        run_scenario(sc, tmp_path, progress=stop_after_one)
    first = tmp_path / "periodic" / "000_v15.0" / "result.json"
    stamp, stored = first.stat().st_mtime_ns, json.loads(first.read_text())
    summary = run_scenario(sc, tmp_path)
    assert calls == [15.0, 20.0]  # the 15 m/s task ran once
    assert first.stat().st_mtime_ns == stamp
    assert summary["complete"]
    assert summary["results"]["periodic"]["15.0"] == stored["result"]
    pr = rl.periodic_response(rl.preset(PRESET), 4.0, 0.05, speed=15.0,
                              outputs=["body_acc", "sws"], options=OPTS)  # fmt: skip
    assert stored["result"]["equivalent_rms"]["sws"] == pr.equivalent_rms["sws"]


def test_the_example_is_valid():
    from pathlib import Path

    from ridelab.io.scenario import load_scenario

    sc = load_scenario(Path(__file__).parents[2] / "examples" / "periodic.toml")
    check_run(sc)
    assert sc.analyses() == ["periodic", "frequency_sweep", "hbm"]
