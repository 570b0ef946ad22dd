"""Cost guards before allocation in every analysis (issue 24, item 6).

The defects: ``basins`` on a 2000 × 2000 grid asked for 7.63 GiB in one array,
``harmonics=1000`` ran past 120 s at 3.6 GB, periodic records, sweeps and spectra with huge
counts reached 5.3 GB, ``monte_carlo`` with n = 10⁷ and a short duration passed its guard
(4.1 GB), 32 workers started for 2 tasks, and the refusal said "pass force=True", which a CLI
or scenario user cannot do.

Every refusal here is checked to happen *before* the allocation — the memory traced during the
refused call (tracemalloc) is a small fraction of the estimate, with a tiny
``RIDELAB_MEMORY_LIMIT`` and a small request, never by allocating gigabytes — and every
estimate is checked against the peak memory tracemalloc measures on a real run (an
independent measurement: it sees every numpy allocation).
"""

from __future__ import annotations

import tracemalloc
import warnings

import numpy as np
import pytest
from typer.testing import CliRunner

import ridelab as rl
from ridelab import guards as G
from ridelab.cli.main import app
from ridelab.errors import CostError, ParameterError
from ridelab.options import PeriodicOptions

runner = CliRunner()
HOW = ("force=True", "--force", "force = true")


def traced(fn):
    """``(result or exception, peak traced bytes)`` of ``fn()``."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    try:
        try:
            out = fn()
        except Exception as exc:  # noqa: BLE001 - returned to the test
            out = exc
        return out, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.fixture(scope="module")
def qc():
    return rl.preset("bifurcation-quarter-car")


# --- the one check ------------------------------------------------------------------------


def test_check_cost_names_the_estimate_the_limit_and_every_way_to_raise_it(monkeypatch):
    monkeypatch.setenv("RIDELAB_MEMORY_LIMIT", "1M")
    assert G.memory_limit() == 2**20
    with pytest.raises(CostError) as err:
        G.check_cost("demo: a grid", 3 * 2**30, detail="a coarser grid")
    msg = str(err.value)
    assert "3 GiB" in msg and "0.000977 GiB" in msg and "RIDELAB_MEMORY_LIMIT" in msg
    assert all(h in msg for h in HOW) and "a coarser grid" in msg
    assert isinstance(err.value, ParameterError)  # the existing Monte Carlo class, subclassed
    G.check_cost("demo", 3 * 2**30, force=True)  # force lets it through
    with G.allow_costly():
        G.check_cost("demo", 3 * 2**30)  # so does the CLI's / scenario's context
    assert not G.forced()
    G.check_cost("demo", 2**19)  # under the limit


def test_limits_from_the_environment(monkeypatch):
    for text, value in [("4G", 4 * 2**30), ("512M", 512 * 2**20), ("1e9", 1e9), ("2GiB", 2**31)]:
        monkeypatch.setenv("RIDELAB_MEMORY_LIMIT", text)
        assert G.memory_limit() == value
    monkeypatch.delenv("RIDELAB_MEMORY_LIMIT")
    assert G.memory_limit() == pytest.approx(0.25 * G.physical_memory())
    for bad in ["lots", "-1G", "0", "inf"]:
        monkeypatch.setenv("RIDELAB_MEMORY_LIMIT", bad)
        with pytest.raises(ParameterError, match="RIDELAB_MEMORY_LIMIT"):
            G.memory_limit()
    monkeypatch.delenv("RIDELAB_MEMORY_LIMIT")
    monkeypatch.setenv("RIDELAB_TIME_LIMIT", "10")
    with pytest.raises(CostError, match=r"run about 20 s \(limit 10 s"):
        G.check_cost("demo", 0.0, 20.0)


def test_workers_capped_at_the_useful_number():
    with pytest.warns(RuntimeWarning, match=r"workers = 32: capped at 2 \(there are 2 tasks\)"):
        assert G.useful_workers(32, 2, cpus=16) == 2
    with pytest.warns(RuntimeWarning, match="4 CPUs run at most 8"):
        assert G.useful_workers(100, 1000, cpus=4) == 8
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert G.useful_workers(3, 10, cpus=4) == 3
        assert G.useful_workers(None, 10, cpus=4) == 4 and G.useful_workers(None, 2, cpus=4) == 2


# --- basins -------------------------------------------------------------------------------


def test_basins_2000_squared_estimate_covers_the_one_array_of_the_report():
    # the sections of the batch: 2000·2000 points × 64 periods × 4 states × 8 bytes = 7.63 GiB
    one_array = np.prod([2000 * 2000, 64, 4]) * np.dtype(float).itemsize
    assert one_array / 2**30 == pytest.approx(7.63, abs=0.005)
    assert G.basins_bytes(2000 * 2000, 4, 64) >= one_array


def test_basins_refused_before_the_batch_and_forced_through(qc, monkeypatch):
    grid = {"body.z": np.linspace(-1, 1, 5), "body.z_dot": np.linspace(-8, 8, 5)}
    opts = {"transient_periods": 20, "record_periods": 8, "lyapunov": False}
    ref = rl.basins(qc, 4.0, 0.2, grid=grid, options=opts)
    big = {"body.z": np.linspace(-1, 1, 60), "body.z_dot": np.linspace(-8, 8, 60)}
    monkeypatch.setenv("RIDELAB_MEMORY_LIMIT", "64K")
    est = G.basins_bytes(3600, 4, 64)
    err, peak = traced(lambda: rl.basins(qc, 4.0, 0.2, grid=big, options={"record_periods": 64}))
    assert isinstance(err, CostError) and "60 × 60 grid" in str(err)
    assert peak < 0.1 * est  # refused before the sections were allocated
    got = rl.basins(qc, 4.0, 0.2, grid=grid, options=opts, force=True)
    np.testing.assert_array_equal(got.labels, ref.labels)  # the guard changes nothing
    assert [a.regime for a in got.attractors] == [a.regime for a in ref.attractors]


def test_basins_estimate_against_the_measured_peak(qc):
    grid = {"body.z": np.linspace(-1, 1, 16), "body.z_dot": np.linspace(-8, 8, 16)}
    opts = {"transient_periods": 20, "record_periods": 64, "lyapunov": False}
    small = {k: v[:2] for k, v in grid.items()}
    rl.basins(qc, 4.0, 0.2, grid=small, options=opts)  # compiled and cached
    _, peak = traced(lambda: rl.basins(qc, 4.0, 0.2, grid=grid, options=opts))
    system = rl.assemble(qc, speed=0.0)
    record = PeriodicOptions(**opts).record_bytes(len(system.model.outputs) + 4, 4)
    est = G.basins_bytes(256, 4, 64) + record  # the sections, and one classification's record
    assert peak <= est <= 4 * peak, (peak, est)


# --- harmonic balance ---------------------------------------------------------------------


def test_harmonics_1000_refused_on_its_estimate(qc):
    nbytes, seconds = rl.nonlinear.HBOptions().cost(4, 1000)
    assert seconds > G.DEFAULT_TIME_LIMIT  # the report: past 120 s (an upper bound here)
    n = 2001 * 4  # Fourier unknowns; the Jacobian alone is n² float64
    assert nbytes >= 8.0 * n * n
    with pytest.raises(CostError, match=r"harmonics = 1000 \(8004 Fourier unknowns\)"):
        rl.nonlinear.HBOptions().check_cost(4, 1000)
    rl.nonlinear.HBOptions().check_cost(4, 1000, force=True)
    with pytest.raises(ValueError, match="n_time"):
        rl.nonlinear.HBOptions(n_time=2**21)


def test_harmonic_balance_estimate_against_the_measured_peak(qc):
    rl.harmonic_balance(qc, 4.0, 0.01, harmonics=64)
    orb, peak = traced(lambda: rl.harmonic_balance(qc, 4.0, 0.01, harmonics=64))
    assert orb.residual < 1e-6
    nbytes, _ = rl.nonlinear.HBOptions().cost(4, 64)
    assert peak <= nbytes <= 4 * peak, (peak, nbytes)  # measured 10.9 MB, estimated 13 MB


def test_hbm_command_refuses_1000_harmonics_and_says_force(tmp_path):
    res = runner.invoke(app, ["hbm", "bifurcation-quarter-car", "-o", str(tmp_path / "o"),
                              "--harmonics", "1000", "--sweep", "0"])  # fmt: skip
    assert res.exit_code == 2, res.output
    assert "harmonics = 1000" in res.output and "--force" in res.output
    assert "Traceback" not in res.output


# --- periodic records and sweeps ----------------------------------------------------------


def test_periodic_record_estimate_against_the_measured_peak(qc):
    opts = {"transient_periods": 20, "record_periods": 200}
    rl.periodic_response(qc, 4.0, 0.2, options=opts)
    _, peak = traced(lambda: rl.periodic_response(qc, 4.0, 0.2, options=opts))
    system = rl.assemble(qc, speed=0.0)
    est = PeriodicOptions(**opts).record_bytes(len(system.model.outputs) + system.n_x, system.n_x)
    assert peak <= est <= 4 * peak, (peak, est)  # measured 10.6 MB, estimated 17 MB


def test_periodic_command_refused_then_forced(tmp_path, monkeypatch):
    monkeypatch.setenv("RIDELAB_MEMORY_LIMIT", "16K")
    args = ["periodic", "bifurcation-quarter-car", "--frequency", "4", "--amplitude", "0.2",
            "--transient", "20", "--record", "8", "-o", str(tmp_path / "p")]  # fmt: skip
    res = runner.invoke(app, args)
    assert res.exit_code == 2 and "periodic_response" in res.output and "--force" in res.output
    assert not (tmp_path / "p" / "summary.json").exists()
    res = runner.invoke(app, [*args, "--force"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "p" / "summary.json").exists()


def test_sweep_refused_before_any_value_and_its_estimate(qc, monkeypatch):
    opts = {"transient_periods": 10, "record_periods": 50, "lyapunov": False}
    vals = np.linspace(3.0, 5.0, 40)
    rl.sweep_response(qc, "excitation.frequency_hz", vals[:2], amplitude=0.2, options=opts)
    _, peak = traced(lambda: rl.sweep_response(qc, "excitation.frequency_hz", vals,
                                                amplitude=0.2, options=opts))  # fmt: skip
    system = rl.assemble(qc, speed=0.0)
    n_q = len(system.model.outputs) + system.n_x
    o = PeriodicOptions(**opts)
    est = G.sweep_bytes(40, 50, 4, n_q, o.n_harmonics, 1) + o.record_bytes(n_q, 4)
    assert peak <= est <= 4 * peak, (peak, est)
    monkeypatch.setenv("RIDELAB_MEMORY_LIMIT", "64K")
    many = np.linspace(3.0, 5.0, 20_000)
    err, peak = traced(lambda: rl.sweep_response(qc, "excitation.frequency_hz", many,
                                                  amplitude=0.2, options=opts))  # fmt: skip
    assert isinstance(err, CostError) and "20000 values" in str(err)
    assert peak < 0.1 * G.sweep_bytes(20_000, 50, 4, n_q, o.n_harmonics, 1)


# --- spectra ------------------------------------------------------------------------------


def test_random_response_grid_refused_before_the_pseudo_excitations(monkeypatch):
    car, road = rl.preset("elantra-quarter-car"), rl.road.iso8608("C")
    f = np.linspace(0.05, 80.0, 20_000)
    rl.random_response(car, road, speed=20.0, f=f[:4000])
    res, peak = traced(lambda: rl.random_response(car, road, speed=20.0, f=f))
    system = rl.assemble(car, speed=20.0)
    est = G.frequency_response_bytes(f.size, system.n_x, len(res.outputs), 1, 1)
    assert peak <= est <= 4 * peak, (peak, est)  # measured 6.1 MB, estimated 12 MB
    monkeypatch.setenv("RIDELAB_MEMORY_LIMIT", "1M")
    err, peak = traced(lambda: rl.random_response(car, road, speed=20.0, f=f))
    assert isinstance(err, CostError) and "20000 frequencies" in str(err)
    assert peak < 0.5 * est  # only the validated copy of f and its differences
    forced = rl.random_response(car, road, speed=20.0, f=f, force=True)
    assert forced.rms == res.rms


# --- Monte Carlo --------------------------------------------------------------------------


def test_monte_carlo_estimate_counts_the_seed_sequences():
    # the array the old guard left out: one SeedSequence per realization
    _, peak = traced(lambda: np.random.SeedSequence(1).spawn(4000))
    assert peak / 4000 <= G.SEED_BYTES <= 2 * peak / 4000


def test_monte_carlo_ten_million_short_runs_refused(monkeypatch):
    car, road = rl.preset("elantra-quarter-car"), rl.road.iso8608("C")
    monkeypatch.setenv("RIDELAB_MEMORY_LIMIT", "4G")
    kw = dict(speed=20.0, duration=0.5, dt=2e-3, seed=1)
    # the old guard's state-steps: 1e7 × 250 steps × 4 states = 1e10 < 5e10, so it passed
    err, peak = traced(lambda: rl.monte_carlo(car, road, n=10**7, **kw))
    assert isinstance(err, CostError), err
    assert "10000000 realizations need about" in str(err) and "pass force=True" in str(err)
    assert peak < 50 * 2**20  # refused before the 10⁷ seed sequences were spawned


@pytest.mark.slow
def test_monte_carlo_estimate_per_realization_against_the_measured_peak():
    car, road = rl.preset("elantra-quarter-car"), rl.road.iso8608("C")
    kw = dict(speed=20.0, duration=0.2, dt=2e-3, seed=1, discard=0.0, segment=0.1)
    rl.monte_carlo(car, road, n=8, **kw)  # compiled and cached
    r1, p1 = traced(lambda: rl.monte_carlo(car, road, n=200, **kw))
    _, p2 = traced(lambda: rl.monte_carlo(car, road, n=1000, **kw))
    per = (p2 - p1) / 800  # bytes per realization (the chunks cancel)
    est = G.monte_carlo_bytes(1, len(r1.outputs), 0.0)
    assert per <= est <= 4 * per, (per, est)


# --- --force on the command line ----------------------------------------------------------


@pytest.mark.slow
def test_simulate_ensemble_refused_then_forced(tmp_path, monkeypatch):
    monkeypatch.setenv("RIDELAB_MEMORY_LIMIT", "1K")
    args = ["simulate", "elantra-quarter-car", "-o", str(tmp_path / "s"), "--n", "2",
            "--duration", "0.5", "--dt", "2e-3", "--discard", "0.1"]  # fmt: skip
    res = runner.invoke(app, args)
    assert res.exit_code == 2 and "monte_carlo: refused" in res.output
    assert "--force" in res.output and res.output.count("\n") <= 2
    res = runner.invoke(app, [*args, "--force", "--json"])
    assert res.exit_code == 0, res.output
    assert '"ensemble"' in res.output


@pytest.mark.parametrize("command", ["periodic", "sweep", "simulate", "hbm", "backbone", "qp",
                                     "control"])  # fmt: skip
def test_every_analysis_command_has_force(command):
    res = runner.invoke(app, [command, "--help"])
    assert res.exit_code == 0 and "--force " in res.output.replace("\n", " ")


def test_road_generate_refused_then_forced(tmp_path, monkeypatch):
    monkeypatch.setenv("RIDELAB_MEMORY_LIMIT", "64K")
    args = ["road", "generate", "--length", "200", "--dx", "0.05", "-o", str(tmp_path)]
    res = runner.invoke(app, args)
    assert res.exit_code == 2 and "4e+03 samples" in res.output and "--force" in res.output
    res = runner.invoke(app, [*args, "--force"])
    assert res.exit_code == 0, res.output
    z = np.loadtxt(tmp_path / "road.csv", delimiter=",", skiprows=1)
    assert z.shape[0] == 4001  # 200 m / 0.05 m intervals, both ends
