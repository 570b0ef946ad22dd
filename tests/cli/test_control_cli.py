"""``ridelab control`` and the ``[control]`` scenario table: what they write is what the
library computes when called directly (the LQR gain, PEM RMS, the semi-active Monte Carlo,
the bump), checked against python-control where installed; bad input is one message and
exit code 2.

The oracles here are independent calls of the library's public API with the settings the
command documents (``rl.control.lqr``, ``rl.random_response``, ``rl.monte_carlo``,
``rl.simulate``) and python-control's ``lqr`` on the design matrices, not the command's code.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli.control import parse_weights
from ridelab.cli.main import app
from ridelab.errors import ParameterError, ScenarioError
from ridelab.io.run import run_scenario
from ridelab.io.scenario import parse_scenario

runner = CliRunner()
QC = "elantra-quarter-car"
WEIGHTS = {"body_acc": 1.0, "sws": 1e4, "dtl": 1e-5}
SPEED = 20.0
N_F, FMAX = 400, 60.0
MC = {"n": 4, "duration": 4.0, "dt": 1e-3, "seed": 3}
ARGS = [
    "control", QC, "--weights", "body_acc=1,sws=1e4,dtl=1e-5", "--force-weight", "1e-7",
    "--speed", "20", "--road", "C", "--n-runs", "4", "--duration", "4", "--seed", "3",
    "--n-f", str(N_F), "--f-max", str(FMAX),
]  # fmt: skip


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("control")
    res = runner.invoke(app, [*ARGS, "--json", "-o", str(out)])
    assert res.exit_code == 0, res.output
    return out, json.loads(res.stdout)


@pytest.fixture(scope="module")
def design():
    car = rl.preset(QC).with_actuator("actuator", across="suspension")
    ctrl = rl.control.lqr(car, speed=SPEED, weights=WEIGHTS, force_weights={"actuator": 1e-7})
    return car, ctrl


def test_writes_every_file_it_names(run):
    out, summary = run
    for name in summary["files"]:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    assert {"control.json", "rms.csv", "psd.png", "bump.png", "report.html"} <= set(
        summary["files"]
    )
    html = (out / "report.html").read_text(encoding="utf-8")
    assert "passive" in html and "semi-active" in html and "data:image/png;base64" in html
    assert summary["rms_methods"] == {"passive": "pem", "active": "pem",
                                      "semi-active": "monte_carlo"}  # fmt: skip


def test_gain_equals_lqr_called_directly_and_python_control(run, design):
    out, _ = run
    _, ctrl = design
    saved = json.loads((out / "control.json").read_text(encoding="utf-8"))
    K = np.array(saved["K"])
    np.testing.assert_allclose(K, ctrl.K, rtol=1e-12, atol=1e-12 * np.abs(ctrl.K).max())
    assert tuple(saved["state_names"]) == ctrl.state_names
    assert tuple(saved["input_names"]) == ("actuator",)
    poles = np.array(saved["poles_real"]) + 1j * np.array(saved["poles_imag"])
    np.testing.assert_allclose(poles, ctrl.poles, rtol=1e-12)
    assert saved["cost"] == pytest.approx(ctrl.cost, rel=1e-12)
    control = pytest.importorskip("control")
    K_pc, _, _ = control.lqr(ctrl.A, ctrl.Bw, ctrl.Q, ctrl.R, ctrl.N)
    # achieved 7e-16 of max |K|
    np.testing.assert_allclose(K, K_pc, rtol=1e-8, atol=1e-8 * np.abs(K_pc).max())


def test_rms_equals_random_response_called_directly(run, design):
    out, summary = run
    car, ctrl = design
    f = np.geomspace(0.05, FMAX, N_F)
    assert summary["frequency_grid_hz"] == {"fmin": 0.05, "fmax": FMAX, "n": N_F}
    road = rl.road.iso8608("C")
    active = rl.random_response(ctrl.apply(car), road, speed=SPEED, f=f)
    passive = rl.random_response(rl.preset(QC), road, speed=SPEED, f=f)
    table = pd.read_csv(out / "rms.csv").set_index("output")
    for name in active.outputs:
        assert summary["rms"]["active"][name] == pytest.approx(active.rms[name], rel=1e-12)
        assert table.loc[name, "active"] == pytest.approx(active.rms[name], rel=1e-12)
    for name in passive.outputs:
        assert summary["rms"]["passive"][name] == pytest.approx(passive.rms[name], rel=1e-12)
    # the design does what it is for: less body acceleration at no more stroke
    assert active.rms["body_acc"] < 0.9 * passive.rms["body_acc"]
    assert active.rms["sws"] < 1.05 * passive.rms["sws"]


def test_semi_active_is_the_clipped_design_by_monte_carlo(run, design):
    """The semi-active RMS is rl.monte_carlo of ctrl.clipped(car with the passive damper
    at 0, c in [100, 4000] N s/m) with the same seed, and lies in its own 99 % interval."""
    out, summary = run
    car, ctrl = design
    semi = ctrl.clipped(car.replace({"suspension_damper.c1": 0.0}), c_min=100.0, c_max=4000.0)
    mc = rl.monte_carlo(semi, rl.road.iso8608("C"), speed=SPEED, outputs=["body_acc", "sws"],
                        **MC)  # fmt: skip
    got = summary["rms"]["semi-active"]
    for name in ("body_acc", "sws"):
        assert got[name] == pytest.approx(mc.rms[name], rel=1e-9)
        lo, hi = summary["semi_active"]["rms_ci"][name]
        assert lo <= got[name] <= hi
    assert summary["semi_active"]["variable_dampers"] == ["suspension_damper.c1"]


def test_bump_histories_equal_simulate_called_directly(run, design):
    out, summary = run
    car, ctrl = design
    b = summary["bump"]
    bump = rl.road.bump(b["height"], start=b["start"], duration=b["duration"])
    sim = rl.simulate(ctrl.apply(car), bump, speed=SPEED, duration=b["time"], dt=1e-3)
    table = pd.read_csv(out / "bump.csv")
    np.testing.assert_allclose(table["t [s]"], sim.t, rtol=0, atol=1e-12)
    for name, unit in (("sws", "m"), ("actuator_force", "N")):
        col = table[f"active {name} [{unit}]"].to_numpy()
        ref = sim.outputs[name]
        assert np.abs(col - ref).max() <= 1e-9 * np.abs(ref).max()


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["control", "no-such-car", "--weights", "body_acc=1"], "no-such-car"),
        (["control", QC, "--weights", "body_accel=1"], "body_accel"),
        (["control", QC, "--weights", "body_acc"], "NAME=VALUE"),
        (["control", QC, "--weights", "body_acc=heavy"], "'heavy' is not a number"),
        (["control", QC, "--weights", "body_acc=1,body_acc=2"], "given twice"),
        (["control", QC, "--weights", "body_acc=-1"], "body_acc"),
        (["control", QC, "--weights", "body_acc=1", "--force-weight", "0"], "force_weights"),
        (["control", QC, "--weights", "body_acc=1", "--actuator-across", "spring"], "spring"),
        (["control", QC, "--weights", "body_acc=1", "--c-min", "5000"], "--c-min 5000.0"),
        (["control", QC, "--weights", "body_acc=1", "--n-runs", "1"], "--n-runs 1: must be >= 2"),
        (["control", QC, "--weights", "body_acc=1", "--dt", "0"], "--dt 0.0"),
        (["control", QC, "--weights", "body_acc=1", "--speed", "nan"], "--speed nan"),
        (["control", QC, "--weights", "body_acc=1", "--road", "Q"], "'Q'"),
    ],
)
def test_bad_input_is_one_message_and_exit_code_2(tmp_path, args, expected):
    res = runner.invoke(app, [*args, "-o", str(tmp_path / "o")])
    assert res.exit_code == 2, res.output
    assert expected in res.stderr
    assert "Traceback" not in res.output and res.stderr.startswith("error: ")


def test_parse_weights():
    assert parse_weights(" body_acc = 1 ,sws=1e4") == {"body_acc": 1.0, "sws": 1e4}
    for bad in ("", "body_acc=", "=1", "a=1,,b=2", "a=nan"):
        with pytest.raises(ParameterError, match="--weights"):
            parse_weights(bad)


SCENARIO = {
    "speeds": [20.0],
    "vehicle": {"preset": QC},
    "road": {"iso8608": "C"},
    "control": {
        "weights": WEIGHTS,
        "force_weight": 1e-7,
        "n": N_F,
        "fmax": FMAX,
        "monte_carlo": {"n": 4, "duration": 4.0, "seed": 3},
        "bump": {"time": 1.5},
    },
}


def test_control_table_problems_have_key_paths():
    bad = json.loads(json.dumps(SCENARIO))
    bad["control"]["weights"] = {"body_accel": 1.0}
    bad["control"]["variable_dampers"] = ["nosuch.c"]
    del bad["road"]
    with pytest.raises(ScenarioError) as info:
        parse_scenario(bad)
    msg = str(info.value)
    assert "3 problem(s)" in msg
    assert "control.weights.body_accel: output 'body_accel'" in msg
    assert "control.variable_dampers.0" in msg and "nosuch.c" in msg
    assert "need a [road] table" in msg
    bad = json.loads(json.dumps(SCENARIO))
    bad["control"].update(c_min=5000.0, across=["spring"], weights={"sws": -1.0})
    with pytest.raises(ScenarioError) as info:
        parse_scenario(bad)
    msg = str(info.value)
    assert "control.weights: weight 'sws' = -1.0 must be >= 0" in msg
    bad["control"]["weights"] = {"sws": 1.0}
    with pytest.raises(ScenarioError, match="c_max = 4000.0 must be > c_min = 5000.0"):
        parse_scenario(bad)
    bad["control"]["c_min"] = 100.0
    with pytest.raises(ScenarioError, match="control.across: .*no element 'spring'"):
        parse_scenario(bad)


def test_control_table_runs_as_the_command_does(tmp_path, run, design):
    """The scenario run writes the command's files in its task folder and the same numbers
    (same settings: the same RMS, gain and Monte Carlo)."""
    _, cli = run
    sc = parse_scenario(SCENARIO)
    assert sc.analyses() == ["control"]
    summary = run_scenario(sc, tmp_path)
    result = summary["results"]["control"]["20.0"]
    np.testing.assert_allclose(np.array(result["K"]), design[1].K, rtol=1e-12)
    for case in ("passive", "active", "semi-active"):
        for name, value in cli["rms"][case].items():
            assert result["rms"][case][name] == pytest.approx(value, rel=1e-12), (case, name)
    folder = tmp_path / "control" / "000_v20.0"
    assert (folder / "report.html").is_file() and (folder / "control.json").is_file()


def test_actuators_are_named_by_their_element():
    from ridelab.cli.control import actuated

    hc = rl.preset("seed000-calibrated-half-car")
    two = actuated(hc, ["front_suspension", "rear_suspension"])
    lin = rl.assemble(two, speed=SPEED).linear()
    assert lin.actuator_names == ("front_suspension_actuator", "rear_suspension_actuator")
    assert rl.assemble(actuated(hc, ["front_suspension"]), speed=SPEED).linear().actuator_names == (
        "actuator",
    )
    with pytest.raises(ParameterError, match="each element once"):
        actuated(hc, ["front_suspension", "front_suspension"])


@pytest.mark.slow
def test_half_car_with_two_actuators(tmp_path):
    """Two actuators on the half car: the gain equals rl.control.lqr called directly, and the
    passive dampers the variable dampers replace are the Bouc-Wen springs' parallel c."""
    weights = {"body_acc_front": 1.0, "body_acc_rear": 1.0, "sws_front": 1e4, "sws_rear": 1e4}
    text = ",".join(f"{k}={v}" for k, v in weights.items())
    args = ["control", "seed000-calibrated-half-car", "--weights", text, "--actuator-across",
            "front_suspension,rear_suspension", "--n-runs", "2", "--duration", "4", "--n-f", "300",
            "--json", "-o", str(tmp_path)]  # fmt: skip
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    car = rl.preset("seed000-calibrated-half-car")
    for side in ("front", "rear"):
        car = car.with_actuator(f"{side}_suspension_actuator", across=f"{side}_suspension")
    ctrl = rl.control.lqr(car, speed=SPEED, weights=weights, force_weights=1e-7)
    K = np.array(summary["control"]["K"])
    np.testing.assert_allclose(K, ctrl.K, rtol=1e-12, atol=1e-12 * np.abs(ctrl.K).max())
    assert summary["semi_active"]["variable_dampers"] == ["front_suspension.c", "rear_suspension.c"]
    assert summary["checks_agree"]
