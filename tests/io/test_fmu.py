"""The FMI 2.0 co-simulation FMU of a model (``rl.io.export_fmu``, pythonfmu), run by fmpy,
against ``rl.simulate`` on the same sampled road; and its stepping core without FMI."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
import ridelab.io
from ridelab.io.fmu import FmuCore, input_names
from ridelab.model.system import assemble

V, N_STEPS = 20.0, 4000  # speed m/s, communication steps
#: the half car's wheelbase (m); the communication step (= RK4 step, about 1e-4 s) puts the
#: rear wheel on the road samples too (V·H divides the wheelbase)
WHEELBASE = float(assemble(rl.preset("seed000-calibrated-half-car"), speed=V).offsets[-1])
H = WHEELBASE / V / round(WHEELBASE / V / 1e-4)
T = N_STEPS * H  # duration, s
BUMP_AT, BUMP_LEN, BUMP_H = 3.0, 2.0, 0.05  # a 2 m, 5 cm cosine bump 3 m ahead


def _road():
    """The bump sampled at the communication points (dx = V·H): the same piecewise-linear
    road for rl.simulate (a Profile) and for the FMU (its samples and slopes)."""
    x = V * H * np.arange(int((V * T + WHEELBASE + 1.0) / (V * H)))
    u = (x - BUMP_AT) / BUMP_LEN
    z = np.where((u > 0) & (u < 1), BUMP_H * 0.5 * (1 - np.cos(2 * np.pi * u)), 0.0)
    return x, z


def _inputs(x, z, offsets, n):
    """Per wheel j, at t_k: the road under it (x = V·t_k − offset_j) and the slope to the
    next communication point, as rates (m/s)."""
    t = H * np.arange(n + 2)
    zk = np.stack([np.interp(V * t - off, x, z) for off in offsets], axis=1)
    return zk[:-1], np.diff(zk, axis=0) / H


def _oracle(car, x, z, start):
    prof = rl.road.Profile(x, z)
    return rl.simulate(car, prof, speed=V, duration=T, dt=H, start=start)


@pytest.fixture(scope="module")
def quarter():
    return rl.preset("elantra-quarter-car")


def _rel_err(y, sim, name):
    ref = sim[name]
    return float(np.max(np.abs(y - ref)) / np.max(np.abs(ref)))


def test_core_steps_as_simulate(quarter):
    """The stepping core (what the FMU's do_step runs) on the sampled bump: every output
    within 1e-6 of its peak (achieved 3.6e-7: the road rate on each step's end node, one
    slope here where ridelab's profile reader takes the mean of both; displacements 9e-13)."""
    x, z = _road()
    sim = _oracle(quarter, x, z, start=0.0)
    core = FmuCore(quarter, speed=V, dt=H)
    n = sim.t.size - 1
    zk, rk = _inputs(x, z, [0.0], n)
    Y = np.empty((len(core.outputs), n + 1))
    for k in range(n + 1):
        core.set_input(0, zk[k, 0])
        core.set_input(0, rk[k, 0], rate=True)
        Y[:, k] = core.y
        if k < n:
            core.step(H)
    for i, name in enumerate(core.outputs):
        assert _rel_err(Y[i], sim, name) < 1e-6, name
    assert _rel_err(Y[core.outputs.index("sws")], sim, "sws") < 1e-11
    assert np.max(np.abs(sim["body_acc"])) > 1.0  # the bump excites the car


def test_core_refuses_bad_steps(quarter):
    core = FmuCore(quarter, speed=V, dt=1e-3)
    with pytest.raises(rl.errors.ParameterError, match="step_size"):
        core.step(1.5e-3)
    with pytest.raises(rl.errors.ParameterError, match="dt"):
        FmuCore(quarter, speed=V, dt=0.5)  # beyond RK4's stability limit
    with pytest.raises(rl.errors.ParameterError, match="road_inputs"):
        ridelab.io.export_fmu(quarter, "x.fmu", speed=V, road_inputs="front")


def _build(name, tmp_path_factory):
    pytest.importorskip("pythonfmu")
    car = rl.preset(name)
    path = ridelab.io.export_fmu(car, tmp_path_factory.mktemp("fmu") / f"{name}.fmu", speed=V,
                                 dt=H)  # fmt: skip
    return car, path


@pytest.fixture(scope="module")
def half_fmu(tmp_path_factory):
    return _build("seed000-calibrated-half-car", tmp_path_factory)


#: the models, and the agreement with rl.simulate each reaches (of the peak): the half car has
#: no tyre damping, so only the road elevation matters and the FMU gives rl.simulate's numbers
#: to rounding (~3e-15); the quarter car's tyre damper reads the road rate, which on each
#: step's end node is one slope here and the mean of both adjacent ones in ridelab's profile
#: reader (~4e-7)
CASES = [("seed000-calibrated-half-car", 1e-13), ("elantra-quarter-car", 1e-6)]


@pytest.mark.parametrize(("name", "tol"), CASES)
def test_fmpy_drives_the_fmu_as_simulate(name, tol, half_fmu, tmp_path_factory):
    """fmpy instantiates the FMU and a master loop sets each wheel's delayed road, reads the
    outputs and steps: every output within ``tol`` of its peak of rl.simulate's."""
    fmpy = pytest.importorskip("fmpy")
    from fmpy.fmi2 import FMU2Slave

    car, path = half_fmu if name == CASES[0][0] else _build(name, tmp_path_factory)
    md = fmpy.read_model_description(str(path))
    refs = {v.name: v.valueReference for v in md.modelVariables}
    wheels = [r.name for r in car.road_inputs]
    offsets = np.asarray(assemble(car, speed=V).offsets)
    names = input_names(wheels)
    assert all(n in refs for n in names)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert set(outputs) == set(car.output_names)
    x, z = _road()
    start = float(np.max(offsets))  # the rear wheel on the profile's first sample
    sim = _oracle(car, x, z, start=start)
    n = sim.t.size - 1
    zk, rk = _inputs(x, z, offsets - start, n)
    fmu = FMU2Slave(
        guid=md.guid, unzipDirectory=fmpy.extract(str(path)),
        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="car",
    )  # fmt: skip
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        in_refs = [refs[n] for n in names]
        out_refs = [refs[o] for o in outputs]
        Y = np.empty((len(outputs), n + 1))
        for k in range(n + 1):
            fmu.setReal(in_refs, list(zk[k]) + list(rk[k]))
            Y[:, k] = fmu.getReal(out_refs)
            if k < n:
                fmu.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
        fmu.terminate()
    finally:
        fmu.freeInstance()
    errs = {o: _rel_err(Y[i], sim, o) for i, o in enumerate(outputs)}
    assert max(errs.values()) < tol, errs
    # every wheel met the bump: the largest body acceleration exceeds 1 m/s²
    assert min(np.max(np.abs(sim[o])) for o in outputs if o.startswith("body_acc")) > 1.0


def test_fmpy_simulate_fmu_with_input_signals(half_fmu):
    """fmpy's own master (simulate_fmu, inputs as a structured array, linear interpolation):
    the displacement outputs (no feedthrough of the road) as rl.simulate's to 1e-13."""
    fmpy = pytest.importorskip("fmpy")
    car, path = half_fmu
    offsets = np.asarray(assemble(car, speed=V).offsets)
    x, z = _road()
    start = float(np.max(offsets))
    sim = _oracle(car, x, z, start=start)
    n = sim.t.size - 1
    zk, rk = _inputs(x, z, offsets - start, n)
    names = input_names([r.name for r in car.road_inputs])
    dtype = [("time", float)] + [(nm, float) for nm in names]
    sig = np.zeros(n + 1, dtype=dtype)
    sig["time"] = H * np.arange(n + 1)
    for j, nm in enumerate(names):
        sig[nm] = np.column_stack([zk, rk])[:, j]
    disp = [o for o in car.output_names if "disp" in o or o.startswith("sws")]
    res = fmpy.simulate_fmu(str(path), start_time=0.0, stop_time=T, step_size=H,
                            output_interval=H, input=sig, output=disp)  # fmt: skip
    assert res.size == n + 1
    for o in disp:  # achieved ~2e-15
        assert _rel_err(res[o], sim, o) < 1e-13, o


def test_a_step_off_the_rk4_grid_fails_the_step(half_fmu, capfd):
    """A communication step that is not a whole number of the FMU's RK4 steps: doStep
    fails (fmi2Discard: fmpy raises), the FMU's log naming the parameter and the rule."""
    fmpy = pytest.importorskip("fmpy")
    from fmpy.fmi2 import FMU2Slave

    _, path = half_fmu
    md = fmpy.read_model_description(str(path))
    fmu = FMU2Slave(
        guid=md.guid, unzipDirectory=fmpy.extract(str(path)),
        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="car",
    )  # fmt: skip
    fmu.instantiate(loggingOn=True)
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=2 * H)  # fine
        with pytest.raises(Exception, match="fmi2DoStep failed"):
            fmu.doStep(currentCommunicationPoint=2 * H, communicationStepSize=1.5 * H)
    finally:
        fmu.freeInstance()
    assert "step_size = " in capfd.readouterr().out
