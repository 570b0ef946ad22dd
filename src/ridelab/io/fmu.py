"""FMI 2.0 co-simulation export: a vehicle model as an FMU for Adams, CarSim, Chrono,
Simulink or any FMI master (``pip install 'ridelab[fmi]'``, pythonfmu).

The FMU's inputs are the road under each wheel — ``road_<wheel>`` (elevation, m) and
``road_rate_<wheel>`` (its time derivative, m/s) for every road input of the model
(``model.road_inputs``: ``front``/``rear``, ``fl``/``fr``/``rl``/``rr``…). The master supplies
every wheel's own input, delayed by ``x_j / v`` as the wheel meets the road (the FMU does not
delay a front-wheel signal internally: the master knows the road and the wheelbase, and a
two-track road needs its own input per track anyway). During a communication step from ``t``
to ``t + h`` the FMU holds the road as the ramp ``road + road_rate·(τ − t)`` (a first-order
hold), exact for a road that is linear between communication points when ``road_rate`` is
the slope to the next point; the step integrates the assembled model with the compiled RK4 of
:func:`ridelab.simulate` (the same kernel) in ``h / dt`` steps of ``dt``.

The outputs are the model's named outputs (``model.output_names``: ``body_acc``,
``sws``, ``dtl``, ``tyre_force``…, SI units): right after a step, at its end under the
ramp; once the master sets the next inputs, of the same state under them (direct
feedthrough: the tyre forces follow the road under the wheel), the road rate on the
communication point then taken as the mean of the slopes before and after it, as ridelab
reads a profile on a sample. The state starts at rest in the static equilibrium on a flat
road; a step that is not a whole number of ``dt``, or that diverges, fails (fmi2Discard)
with the reason in the FMU's log.

Agreement with :func:`ridelab.simulate` on the same piecewise-linear road (tests/io/
test_fmu.py, a 2 m bump at 20 m/s, ``dt`` = communication step ≈ 1e-4 s, a master that sets
the inputs, reads the outputs and steps): to rounding (3e-15 of the peaks) for a model whose
tyres have no damping; ~4e-7 with tyre damping, where the RK4 stage on each step's end node
reads the road rate (here the step's own slope, in ridelab's reader the mean of both
adjacent ones: a difference of order ``dt²·r̈`` that a causal co-simulation cannot remove).

The FMU runs Python: pythonfmu's binary runs the slave script in a Python interpreter of the
importing machine (the importing process's own when it is Python, as with fmpy; otherwise the
Python that pythonfmu finds there), and the script imports ridelab — so **the importer's
Python needs ridelab (and numpy, scipy, numba) installed**; the model
travels pickled in the FMU's resources (unpickled on import: load only FMUs you trust). The
first instance compiles (or loads from the kernel cache) the model's kernels.

>>> import ridelab as rl
>>> import ridelab.io
>>> car = rl.preset("elantra-quarter-car")
>>> path = ridelab.io.export_fmu(car, "quarter_car.fmu", speed=20.0)  # doctest: +SKIP
"""

from __future__ import annotations

import importlib
import json
import pickle
import re
import shutil
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ridelab import validation as V
from ridelab.errors import DivergenceError, ParameterError, parameter_error

__all__ = ["export_fmu", "FmuCore", "input_names", "ROAD_INPUTS"]

#: how the road enters the FMU (one elevation and one rate input per wheel)
ROAD_INPUTS = ("wheels",)
_CONFIG = "ridelab_fmu.json"
_MODEL = "ridelab_model.pkl"


def input_names(road_names: Sequence[str]) -> list[str]:
    """The FMU's input names for the wheels ``road_names``: ``road_<wheel>`` (m) then
    ``road_rate_<wheel>`` (m/s), in the wheels' order."""
    return [f"road_{w}" for w in road_names] + [f"road_rate_{w}" for w in road_names]


class FmuCore:
    """What the FMU computes, without FMI: the state of one model instance stepped by RK4
    under a first-order hold of the road inputs.

    Parameters
    ----------
    model : VehicleModel
        The model.
    speed : float
        Vehicle speed, m/s (>= 0; it sets the speed-dependent elements and the wheels'
        delays the master applies).
    outputs : sequence of str, optional
        Output names (default all).
    dt : float
        RK4 step, s (> 0, within RK4's stability limit for the model); a communication step
        must be a whole number of them.
    divergence_limit : float
        Largest accepted modulus of any state; beyond it a step fails.
    """

    def __init__(self, model, *, speed: float, outputs=None, dt: float = 1e-3,
                 divergence_limit: float = 1e3):  # fmt: skip
        from ridelab.integrators.strategies import RK4
        from ridelab.model.system import assemble

        speed = V.real("speed", speed, "m/s", "nonnegative")
        self.dt = V.real("dt", dt, "s", "positive")
        self.limit = V.real("divergence_limit", divergence_limit, "", "positive")
        self.system = assemble(model, speed=speed)
        RK4().check_step(self.system, self.dt)
        self.outputs = tuple(self.system.outputs(outputs))
        self.units = dict(self.system.output_map(self.outputs).units)
        self.road_names = tuple(self.system.road_names)
        self.road = np.zeros(len(self.road_names))
        self.road_rate = np.zeros(len(self.road_names))
        self.reset()

    def reset(self) -> None:
        """Back to rest in the static equilibrium at t = 0."""
        self.time = 0.0
        self.x = self.system.initial_state()
        self._y: np.ndarray | None = None
        self._last_rate: np.ndarray | None = None  # the road rates of the last step

    def set_input(self, j: int, value: float, *, rate: bool = False) -> None:
        """Set wheel ``j``'s road elevation (m) or, ``rate=True``, its rate (m/s): from now
        on the outputs are those of the current state under the new inputs."""
        (self.road_rate if rate else self.road)[j] = value
        self._y = None

    @property
    def y(self) -> np.ndarray:
        """The outputs (the order of ``outputs``): at the end of the last step under its
        ramp, or — once an input is set — of the current state under the current inputs
        (direct feedthrough: the tyre forces follow the road under the wheel), the road rate
        on this communication point taken as the mean of the last step's and the new one
        (both slopes of a piecewise-linear road, as ridelab reads a profile on a sample)."""
        if self._y is None:
            rate = self.road_rate if self._last_rate is None else 0.5 * (self._last_rate
                                                                        + self.road_rate)
            self._y = self._advance(0, rate)
        return self._y

    def _advance(self, n: int, rate: np.ndarray | None = None) -> np.ndarray:
        """RK4 over ``n`` steps of ``dt`` under the ramp of the current inputs; the outputs
        at the end (n = 0: at the current state, with the road rate ``rate``)."""
        tau = 0.5 * self.dt * np.arange(2 * n + 1)
        R = np.ascontiguousarray(self.road + tau[:, None] * self.road_rate)
        rd = self.road_rate if rate is None else rate
        RD = np.ascontiguousarray(np.broadcast_to(rd, R.shape))
        status, k, X, Y, _, _, xlast = self.system.kernel.rk4(
            self.x, self.dt, n, R, RD, save_every=max(n, 1), outputs=self.outputs,
            limit=self.limit,
        )  # fmt: skip
        if status != 0:
            raise DivergenceError(
                f"FMU step at t = {self.time:g} s: the state left the divergence limit "
                f"{self.limit:g} (or became non-finite) in RK4 step {k + 1}"
            )
        self.x = np.array(X[-1])
        return np.array(Y[:, -1])

    def step(self, h: float) -> None:
        """Advance by the communication step ``h`` (s, a whole number of ``dt``)."""
        n = int(round(h / self.dt))
        if n < 1 or abs(n * self.dt - h) > 1e-9 * max(h, self.dt):
            raise parameter_error(
                "step_size", h, f"must be a whole number of the FMU's RK4 step {self.dt!r} s"
            )
        self._y = self._advance(n)
        self._last_rate = self.road_rate.copy()
        self.time += h

    def output(self, name: str) -> float:
        """The current value of output ``name`` (its SI unit)."""
        return float(self.y[self.outputs.index(name)])


_SLAVE = '''"""FMU slave of a ridelab model (generated by ridelab.io.export_fmu): needs ridelab."""

import importlib
import json
import pickle
from pathlib import Path

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status


class {cls}(Fmi2Slave):
    author = "ridelab"
    description = {description!r}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from ridelab.io.fmu import FmuCore

        here = Path(self.resources)
        cfg = json.loads((here / "{config}").read_text())
        model = pickle.loads((here / "{model}").read_bytes())
        self.core = FmuCore(model, speed=cfg["speed"], outputs=cfg["outputs"], dt=cfg["dt"])
        core = self.core
        for j, w in enumerate(core.road_names):
            self._input(f"road_{{w}}", j, False, "road elevation under wheel " + w + ", m")
        for j, w in enumerate(core.road_names):
            self._input(f"road_rate_{{w}}", j, True,
                        "rate of the road elevation under wheel " + w + ", m/s")
        for i, name in enumerate(core.outputs):
            self.register_variable(Real(
                name, causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                description=name + ", " + core.units[name],
                getter=lambda i=i: float(core.y[i]),
            ))

    def _input(self, name, j, rate, description):
        core = self.core
        array = core.road_rate if rate else core.road

        self.register_variable(Real(
            name, start=0.0, causality=Fmi2Causality.input,
            variability=Fmi2Variability.continuous, description=description,
            getter=lambda: float(array[j]), setter=lambda v: core.set_input(j, v, rate=rate),
        ))

    def exit_initialization_mode(self):
        self.core.reset()

    def do_step(self, current_time, step_size):
        try:
            self.core.step(step_size)
        except Exception as err:  # a failed step (fmi2Discard), the message in the log
            self.log(str(err), status=Fmi2Status.error)
            return False
        return True
'''


def _class_name(name: str) -> str:
    words = re.findall(r"[A-Za-z0-9]+", name) or ["model"]
    cls = "".join(w[:1].upper() + w[1:] for w in words)
    return cls if cls[0].isalpha() else "Model" + cls


def export_fmu(model, path, *, speed: float, outputs: Sequence[str] | None = None,
               road_inputs: str = "wheels", dt: float = 1e-3) -> Path:  # fmt: skip
    """Write ``model`` as an FMI 2.0 co-simulation FMU.

    Parameters
    ----------
    model : VehicleModel
        Any model (``rl.preset(...)`` or built from elements); it travels pickled inside the
        FMU.
    path : str or Path
        The ``.fmu`` file to write (its folder is created).
    speed : float
        Vehicle speed, m/s (>= 0): the model is assembled at it.
    outputs : sequence of str, optional
        The FMU's outputs, names of ``model.output_names`` (default all), in SI units.
    road_inputs : {"wheels"}
        How the road enters: ``"wheels"``, inputs ``road_<wheel>`` (m) and
        ``road_rate_<wheel>`` (m/s) per road input of the model, each wheel's own signal
        (the master applies the wheels' delays ``x_j / speed``); held as a ramp over each
        communication step (first-order hold).
    dt : float
        The FMU's RK4 step, s (default 1 ms; within the model's RK4 stability limit); the
        master's communication step must be a whole number of it.

    Returns
    -------
    Path
        The FMU written.

    Raises
    ------
    ParameterError
        A bad speed, step or output name, an unknown ``road_inputs``.
    ImportError
        pythonfmu is not installed (``pip install 'ridelab[fmi]'``).

    Notes
    -----
    The FMU runs ridelab in the importing tool's Python: install ridelab there. With
    ``road_rate`` the slope of the road to the next communication point, a road sampled at the
    communication points is integrated as :func:`ridelab.simulate` integrates the same
    piecewise-linear road with RK4 at ``dt`` (same kernel), up to the road rate on each
    step's end node (this step's slope here, the mean of both adjacent slopes there):
    agreement to rounding without tyre damping, ~4e-7 of the peaks with it at ``dt`` = 1e-4 s
    (:mod:`ridelab.io.fmu`).
    """
    if road_inputs not in ROAD_INPUTS:
        raise parameter_error("road_inputs", road_inputs, f"must be one of {list(ROAD_INPUTS)}")
    core = FmuCore(model, speed=speed, outputs=outputs, dt=dt)  # checks every argument
    try:  # an optional extra, imported by name (no stubs needed)
        FmuBuilder = importlib.import_module("pythonfmu").FmuBuilder
    except ImportError as exc:
        raise ImportError("export_fmu needs pythonfmu: pip install 'ridelab[fmi]'") from exc
    path = Path(path)
    if path.suffix != ".fmu":
        raise ParameterError(f"path = {str(path)!r}: must end in .fmu")
    path.parent.mkdir(parents=True, exist_ok=True)
    cls = _class_name(getattr(model, "name", "model"))
    cfg = {"speed": float(speed), "outputs": list(core.outputs), "dt": float(core.dt)}
    description = (f"ridelab model {model.name!r} at {float(speed):g} m/s: inputs "
                   f"{', '.join(input_names(core.road_names))}; RK4 at {core.dt:g} s")  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="ridelab_fmu_") as tmp:
        src = Path(tmp, "src")
        src.mkdir()
        script = src / f"{cls}.py"
        script.write_text(_SLAVE.format(cls=cls, description=description, config=_CONFIG,
                                        model=_MODEL))  # fmt: skip
        (Path(tmp) / _CONFIG).write_text(json.dumps(cfg))
        (Path(tmp) / _MODEL).write_bytes(pickle.dumps(model))
        try:
            built = FmuBuilder.build_FMU(
                script, dest=tmp, project_files=[Path(tmp) / _CONFIG, Path(tmp) / _MODEL],
                needsExecutionTool="true", canHandleVariableCommunicationStepSize="true",
            )  # fmt: skip
        finally:  # the builder imports the script from its folder: forget both
            while str(src) in sys.path:
                sys.path.remove(str(src))
            sys.modules.pop(cls, None)
        shutil.move(str(built), path)
    return path
