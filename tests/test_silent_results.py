"""No silent wrong results (issue 24, item 8).

The defects: a 2-point frequency grid gave every RMS exactly 0; ``fmin = 1e-300`` overstated
RMS values by 46–84 %; a bump that starts after the run ends gave zeros; ``simulate --n 0``
and ``--n -5`` ran one simulation; ``speeds = [true]`` became 1 m/s; ``body.mass = 1e-300``
gave modes at 3e151 Hz without a word. Each is refused (or warned about) now; the oracles are
a fine-grid trapezoid (the converged integral), the preset's own geometry and closed forms.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli.main import app
from ridelab.errors import ParameterError, ParameterTypeError, RoadError
from ridelab.options import FMIN_BOUND, FrequencyGrid

runner = CliRunner()


@pytest.fixture(scope="module")
def half():
    return rl.preset("seed000-calibrated-half-car"), rl.road.iso8608("C")


@pytest.fixture(scope="module")
def fine(half):
    car, road = half
    return rl.random_response(car, road, speed=20.0, f=np.linspace(0.01, 80.0, 40_000))


# --- frequency grids ----------------------------------------------------------------------


def test_two_point_grid_gave_zero_rms_and_is_refused(half):
    car, road = half
    f2 = FrequencyGrid(n=2).values()  # 0.05 and 80 Hz: both outside the band 0.22–56.6 Hz
    assert road.temporal_psd(f2, 20.0).tolist() == [0.0, 0.0]  # hence every RMS was exactly 0
    with pytest.raises(ParameterError, match=r"at least 16 frequencies"):
        rl.random_response(car, road, speed=20.0, f=FrequencyGrid(n=2))
    with pytest.raises(ParameterError, match=r"at least 16"):
        rl.random_response(car, road, speed=20.0, f=np.linspace(0.5, 50, 15))
    # the Lyapunov RMS covers the whole axis whatever the grid: two points stay allowed
    lyap = rl.random_response(car, rl.road.iso8608("C", n_min=1e-4, n_max=1e3), speed=20.0,
                              f=[0.5, 50.0], method="lyapunov")  # fmt: skip
    assert lyap.rms["body_acc_front"] > 0


def test_spectrum_command_with_two_frequencies_is_an_error(tmp_path):
    res = runner.invoke(app, ["spectrum", "seed000-calibrated-half-car", "--n-f", "2",
                              "-o", str(tmp_path)])  # fmt: skip
    assert res.exit_code == 2 and "at least 16" in res.output and "Traceback" not in res.output


def test_control_command_minimum_grid(tmp_path):
    res = runner.invoke(app, ["control", "elantra-quarter-car", "--weights", "body_acc=1",
                              "--n-f", "2", "-o", str(tmp_path)])  # fmt: skip
    assert res.exit_code == 2 and "--n-f 2: must be >= 16" in res.output


def test_fmin_1e300_overstated_the_rms_and_is_refused(half, fine):
    car, road = half
    with pytest.raises(ValueError, match=r"fmin = 1e-300: must be >= 1e-06 Hz"):
        FrequencyGrid(fmin=1e-300, n=300)
    FrequencyGrid(fmin=FMIN_BOUND)  # the bound itself is allowed
    # the reported defect, with the same points as an array: 10 % steps through the band
    f = np.geomspace(1e-300, 80.0, 300)
    with pytest.warns(RuntimeWarning, match="does not resolve its lightest-damped mode"):
        bad = rl.random_response(car, road, speed=20.0, f=f)
    err = bad.rms["body_acc_front"] / fine.rms["body_acc_front"] - 1
    assert err > 0.3  # overstated by tens of per cent (measured +65 %): the warning is due


def test_a_resolved_grid_is_silent_and_agrees_with_the_fine_grid(half, fine):
    car, road = half
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ok = rl.random_response(car, road, speed=20.0, f=FrequencyGrid(fmin=0.05, n=2000))
    for o in ("body_acc_front", "body_acc_rear", "sws_front", "dtl_rear"):
        assert ok.rms[o] == pytest.approx(fine.rms[o], rel=5e-3)


def test_resolution_warning_uses_the_half_power_bandwidth():
    car, road = rl.preset("elantra-quarter-car"), rl.road.iso8608("C")
    lam = np.linalg.eigvals(rl.assemble(car, speed=20.0).linear().state_space()[0])
    lam = lam[lam.imag > 0]
    zeta = -lam.real / np.abs(lam)
    k = int(np.argmin(zeta))  # the lightest-damped mode (closed form of a 2-DOF system)
    band = 2 * zeta[k] * np.abs(lam[k]) / (2 * np.pi)  # half-power bandwidth 2ζ·f_n, Hz
    assert 0.3 < band < 2.0
    with pytest.warns(RuntimeWarning, match=rf"wider than the half-power bandwidth {band:.3g}"):
        rl.random_response(car, road, speed=20.0, f=np.arange(0.05, 80.0, 1.5 * band))
    with warnings.catch_warnings():
        warnings.filterwarnings("error", message=".*does not resolve")
        rl.random_response(car, road, speed=20.0, f=np.arange(0.05, 80.0, 0.9 * band))


# --- bumps outside the run ----------------------------------------------------------------


def test_bump_after_the_run_is_refused():
    from ridelab.road.deterministic import check_event_in_run

    b = rl.road.bump(0.05, start=3.0, duration=0.25)
    with pytest.raises(RoadError, match=r"start = 3.0: the bump .* after the run ends"):
        check_event_in_run(b, duration=2.0, speed=20.0)
    check_event_in_run(b, duration=3.5, speed=20.0)
    d = rl.road.bump(0.05, start=100.0, length=5.0)
    with pytest.raises(RoadError, match=r"t = 5 s"):  # 100 m at 20 m/s
        check_event_in_run(d, duration=4.0, speed=20.0)
    with pytest.raises(RoadError, match="speed is 0"):
        check_event_in_run(d, duration=4.0, speed=0.0)
    early = rl.road.bump(0.05, start=-1.0, duration=0.25)
    with pytest.raises(RoadError, match="over before the run starts"):
        check_event_in_run(early, duration=4.0, speed=20.0)


def test_bump_that_misses_the_rear_wheel_warns():
    from ridelab.model import wheel_offsets
    from ridelab.road.deterministic import check_event_in_run

    car = rl.preset("seed000-calibrated-half-car")
    wb = float(np.max(wheel_offsets(car)))
    assert wb == pytest.approx(car.get("body.a") + car.get("body.b"))  # the wheelbase
    start, speed = 0.5, 20.0
    rear = start + wb / speed  # the rear wheel meets the bump then
    with pytest.warns(RuntimeWarning, match=f"last wheel at t = {rear:.4g} s"):
        check_event_in_run(rl.road.bump(0.05, start=start, duration=0.1), duration=rear - 0.01,
                           speed=speed, wheel_offsets=wheel_offsets(car))  # fmt: skip


def test_simulate_command_bump_after_the_run(tmp_path):
    res = runner.invoke(app, ["simulate", "elantra-quarter-car", "-o", str(tmp_path),
                              "--bump", "0.05", "--bump-start", "5", "--duration", "2"])
    assert res.exit_code == 2 and "after the run ends" in res.output
    assert not (tmp_path / "summary.json").exists()


# --- counts, booleans, inertias -----------------------------------------------------------


@pytest.mark.parametrize("n", ["0", "-5"])
def test_simulate_n_below_one_is_an_error(tmp_path, n):
    res = runner.invoke(app, ["simulate", "elantra-quarter-car", "-o", str(tmp_path),
                              "--n", n, "--duration", "1"])  # fmt: skip
    assert res.exit_code == 2 and f"--n-runs = {n}: must be an int >= 1" in res.output
    assert not (tmp_path / "summary.json").exists()


@pytest.mark.parametrize("field", ["fmin", "fmax", "n"])
def test_booleans_are_not_numbers_in_a_frequency_grid(field):
    with pytest.raises(ValueError, match=rf"{field} = True \(bool\)"):
        FrequencyGrid(**{field: True})
    from ridelab.options import options_of

    with pytest.raises(ParameterError, match=rf"{field}"):
        options_of(FrequencyGrid, {field: True})


def test_boolean_speeds_are_refused_at_the_library_boundary():
    car = rl.preset("elantra-quarter-car")
    for call in (lambda: rl.assemble(car, speed=True),
                 lambda: rl.random_response(car, rl.road.iso8608("C"), speed=True,
                                            f=np.linspace(0.1, 30, 64))):  # fmt: skip
        with pytest.raises(ParameterTypeError, match=r"speed = True \(bool\)"):
            call()


def test_tiny_mass_refused_not_modes_at_1e151_hz():
    car = rl.preset("elantra-quarter-car")
    with pytest.raises(ParameterError, match=r"body.mass = 1e-300: must lie in \[1e-09, 1e\+09\]"):
        car.replace({"body.mass": 1e-300})
    with pytest.warns(RuntimeWarning, match="outside the usual range"):
        light = car.replace({"body.mass": 1e-4})
    # a light but legal body: the bounce mode still follows sqrt(k/m) of the spring in series
    m = rl.modes(light)
    assert np.all(np.isfinite(m.frequencies_hz)) and m.frequencies_hz.max() < 1e6
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        car.replace({"body.mass": 300.0})  # an ordinary value is silent
    with pytest.raises(ParameterError, match="inertia"):
        rl.preset("seed000-calibrated-half-car").replace({"body.inertia": 1e-300})
