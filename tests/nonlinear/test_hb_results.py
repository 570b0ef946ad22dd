"""PeriodicOrbit and Branch follow the result protocol; the branch figure draws a real
time-domain sweep over the branch; the ``hbm`` command writes its files."""

from __future__ import annotations

import dataclasses
import json

import matplotlib
import numpy as np
import pytest
import typer
import xarray as xr
from kernel_sweep import kernel_sweep
from typer.testing import CliRunner

import ridelab as rl
from ridelab.errors import UnknownOutputError
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.nonlinear.forcing import HarmonicForce
from ridelab.results import SUMMARY_KEYS, Branch, PeriodicOrbit

matplotlib.use("Agg")

DUFF = forced_oscillator("duffing", k1=1.0, k3=0.1, c=0.05)
FORCE = HarmonicForce(at("mass"), 0.18, np.pi / 2)
F0 = 1.0 / (2 * np.pi)


@pytest.fixture(scope="module")
def orbit():
    return rl.harmonic_balance(DUFF, 1.2 * F0, excitation=FORCE, harmonics=7)


@pytest.fixture(scope="module")
def branch():
    return rl.continuation(DUFF, "excitation.frequency_hz", 0.8 * F0, 1.6 * F0,
                           excitation=FORCE, harmonics=7)  # fmt: skip


def test_orbit_fields_and_derived_quantities(orbit):
    assert isinstance(orbit, PeriodicOrbit)
    assert orbit.state_names == ("mass.z", "mass.z_dot")
    assert orbit.coefficients.shape == (15, 2) and orbit.t.shape == (32,)
    assert set(orbit.harmonics) == {"mass.z", "mass.z_dot", "disp", "vel", "acc",
                                    "spring_force"}  # fmt: skip
    h = orbit.harmonics["disp"]
    assert h.shape == (8,) and h[0] == pytest.approx(orbit.mean["disp"])
    assert orbit.equivalent_rms["disp"] == pytest.approx(np.sqrt(np.sum(h[1:] ** 2)))
    # the series reproduces the samples; velocity is the derivative of displacement
    np.testing.assert_allclose(orbit.evaluate(orbit.t), orbit.states, atol=1e-12)
    dt = 1e-6
    v = (orbit.evaluate([0.3 + dt], "disp") - orbit.evaluate([0.3 - dt], "disp")) / (2 * dt)
    assert v[0, 0] == pytest.approx(orbit.evaluate([0.3], "vel")[0, 0], rel=1e-7)
    np.testing.assert_allclose(orbit.x0, orbit.states[0], atol=1e-12)
    p = orbit.phasors("disp")
    assert abs(p[1]) == pytest.approx(h[1])
    assert orbit.stable and orbit.converged and orbit.residual < 1e-10
    assert orbit.harmonic_tail["disp"] < 1e-6
    with pytest.raises(dataclasses.FrozenInstanceError):
        orbit.residual = 0.0
    with pytest.raises(ValueError):
        orbit.coefficients[0, 0] = 1.0
    with pytest.raises(UnknownOutputError, match="neither a state nor an output"):
        orbit.harmonics_of = orbit.evaluate([0.0], "nope")


def test_orbit_protocol(orbit, tmp_path):
    ds = orbit.to_xarray()
    assert ds["disp"].attrs["units"] == "m" and ds["disp"].dims == ("harmonic",)
    assert ds["state.mass.z.t"].dims == ("t",)
    df = orbit.to_dataframe()
    assert "disp [m]" in df.columns and len(df) == 8
    s = orbit.summary()
    json.dumps(s)
    assert {"analysis", "model", "method", "outputs", "units", "mean"} <= set(s)
    assert set(s) & set(SUMMARY_KEYS) >= {"analysis", "model", "method", "mean"}
    assert s["stable"] is True and s["frequency_hz"] == pytest.approx(1.2 * F0)
    fig = orbit.plot(["disp"])
    fig.savefig(tmp_path / "orbit.png")
    assert "<table>" in orbit._repr_html_()


def test_branch_fields_and_orbits(branch, orbit):
    assert isinstance(branch, Branch) and len(branch) > 30
    assert branch.termination == "reached stop"
    assert branch.values[0] == pytest.approx(0.8 * F0) and branch.values[-1] == 1.6 * F0
    assert np.any(np.diff(branch.values) < 0)  # folds show as reversals
    assert np.all(np.diff(branch.arclength) > 0)
    n = len(branch)
    assert branch.coefficients.shape == (n, 15, 2)
    assert branch.floquet_multipliers.shape == branch.hill_multipliers.shape == (n, 2)
    assert branch.equivalent_rms["disp"].shape == branch.stable.shape == (n,)
    assert [b.kind for b in branch.bifurcations] == ["fold", "fold"]
    kind, value = branch.bifurcations[0]
    assert kind == "fold" and value == branch.folds()[0]
    # an orbit of the branch is the single-point solve at its parameter
    i = int(np.argmin(np.abs(branch.values - 1.2 * F0) + 10 * (~branch.stable)))
    o = branch.orbit(i)
    same = rl.harmonic_balance(DUFF, o.frequency_hz, excitation=FORCE, harmonics=7,
                               initial_guess=o)  # fmt: skip
    np.testing.assert_allclose(same.coefficients, o.coefficients, atol=1e-9)
    assert set(branch.stats) >= {"points", "newton_steps", "time_linear_solve_s", "time_aft_s"}


def test_branch_protocol_netcdf_and_dataframe(branch, tmp_path):
    ds = branch.to_xarray()
    assert ds["disp.equivalent_rms"].dims == ("point",)
    assert ds["values"].attrs["units"] == "Hz"
    assert "fold" in ds.attrs["bifurcations"]
    path = tmp_path / "b.nc"
    ds.to_netcdf(path)
    back = xr.load_dataset(path)
    np.testing.assert_allclose(back["disp.equivalent_rms"], branch.equivalent_rms["disp"])
    df = branch.to_dataframe()
    assert "disp.equivalent_rms [m]" in df.columns and len(df) == len(branch)
    s = branch.summary()
    json.dumps(s)
    assert s["points"] == len(branch) and len(s["bifurcations"]) == 2
    assert "<strong>" in branch._repr_html_()


def test_branch_plot_with_a_real_time_domain_sweep_overlay(branch, tmp_path):
    system = rl.assemble(DUFF, require_stable=False)
    values = np.linspace(0.9, 1.5, 13) * F0
    sw = kernel_sweep(system, FORCE, values, transient=200, recorded=20, steps=128)
    # between the folds the sweeps sit on different branches: forward on the resonant one,
    # backward on the small one
    up, lo = sorted(branch.folds(), reverse=True)
    fw, bw = sw.forward, sw.backward
    inside = (fw.values > lo) & (fw.values < up)
    assert inside.sum() >= 2
    assert np.all(fw.equivalent_rms["disp"][inside] > 1.5)
    assert np.all(bw.equivalent_rms["disp"][(bw.values > lo) & (bw.values < up)] < 1.0)
    fig = branch.plot(["disp", "mass.z_dot"], overlay=sw)
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert {"forward sweep (time domain)", "backward sweep (time domain)", "fold"} <= set(labels)
    assert any(line.get_linestyle() == "--" for line in ax.get_lines())  # the unstable part
    assert any(line.get_linestyle() == "-" for line in ax.get_lines())
    fig.savefig(tmp_path / "branch.png")
    fig2 = branch.plot("disp", quantity="harmonic:3")
    assert "harmonic:3" in fig2.axes[0].get_ylabel()
    with pytest.raises(rl.errors.ParameterError, match="quantity = 'peak'"):
        branch.plot("disp", quantity="peak")


def test_shooting_branch_and_orbit(branch):
    sh = rl.continuation(DUFF, "excitation.frequency_hz", 0.8 * F0, 1.6 * F0,
                         excitation=FORCE, harmonics=7, method="shooting")  # fmt: skip
    assert sh.method == "shooting" and sh.hill_multipliers.shape[1] == 0
    np.testing.assert_allclose(sorted(sh.folds()), sorted(branch.folds()), atol=1e-7)
    o = sh.orbit(len(sh) // 2)
    assert o.method == "shooting" and np.isnan(o.stability_disagreement)


def _app():
    from ridelab.cli.hbm import register

    app = typer.Typer()
    register(app)

    @app.command("noop")
    def noop() -> None:  # a second command keeps Typer in multi-command mode
        """Nothing."""

    return app


def test_hbm_command_writes_csv_netcdf_png_and_summary(tmp_path):
    res = CliRunner().invoke(_app(), [
        "hbm", "bifurcation-quarter-car", "--from", "3.7", "--to", "4.3", "--amplitude",
        "0.01", "--harmonics", "8", "--sweep", "0", "-o", str(tmp_path), "--json",
    ])  # fmt: skip
    assert res.exit_code == 0, res.output
    for name in ("branch.csv", "branch.nc", "branch.png", "bifurcations.csv", "summary.json"):
        assert (tmp_path / name).exists()
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["termination"] == "reached stop"
    assert {b["kind"] for b in s["bifurcations"]} == {"neimark-sacker"}
    bad = CliRunner().invoke(_app(), ["hbm", "bifurcation-quarter-car", "--from", "4",
                                      "--to", "4", "-o", str(tmp_path)])  # fmt: skip
    assert bad.exit_code == 2 and "must differ from start" in bad.output


def test_hbm_command_shows_progress_from_the_continuation_events(tmp_path):
    res = CliRunner().invoke(_app(), [
        "hbm", "bifurcation-quarter-car", "--from", "3.9", "--to", "4.0", "--amplitude",
        "0.01", "--harmonics", "4", "--sweep", "0", "-o", str(tmp_path),
    ])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "termination: reached stop" in res.output
    assert "excitation.frequency_hz = 4" in res.output  # the last event's label
