"""Bridges from a :class:`~ridelab.model.system.LinearSystem` to python-control and scipy.signal.

A linear system's first-order form is ``ẋ = A x + B [r; ṙ]``: it reads the road elevation
``r`` (m) under each wheel and its rate ``ṙ`` (m/s). Control tools want the road displacement
alone as the input, so the ``ṙ`` channels are folded in exactly with the change of state

    ``x̃ = x − B_ṙ r``  ⇒  ``dx̃/dt = A x̃ + (B_r + A B_ṙ) r``,
    ``y = Cy x̃ + (Dy_r + Cy B_ṙ) r``,

valid for every output without a direct ``ṙ`` feedthrough (``Dy_ṙ = 0``). An output that
reads ``ṙ`` directly (a tyre force, the dynamic tyre load or the wheel acceleration of a
damped tyre) has an improper transfer function from the road displacement (it grows like
``ω`` without bound) and no state space: naming it raises :class:`~ridelab.errors.ParameterError`;
the default output set leaves such outputs out (see :func:`to_control`).
``road_input="rate"`` takes the road rate ``ṙ`` (m/s) as the input instead, the elevations
becoming integrator states ``road.<wheel>``: every output is then proper.

``A`` is unchanged, so the poles are the linear system's eigenvalues (plus one zero pole per
wheel for the rate input); ``x̃`` differs from ``x`` only in the states that ``ṙ`` drives
directly (the wheel velocities of damped tyres and internal states with a road-rate term),
which keep their names.

With ``delay="pade"`` every wheel of a track sees the track's leading wheel's road delayed
by ``τ_j = (offset_j − offset_lead) / speed`` (:attr:`AssembledSystem.delays`) through a
``[m/m]`` Padé approximant (``control.pade``); the result has one road input per track.

python-control is an optional dependency (``pip install ridelab[control]``), imported only
when :func:`to_control` runs.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterError, RidelabError, parameter_error

#: a :class:`~ridelab.model.system.LinearSystem` (not imported: system.py delegates here, and
#: the architecture test forbids the import circle)
LinearSystem = Any

__all__ = [
    "INPUTS",
    "DELAYS",
    "ROAD_INPUTS",
    "MissingDependencyError",
    "Realization",
    "road_input_names",
    "proper_outputs",
    "realization",
    "to_control",
    "to_lti",
]

#: the input sets a bridge can give
INPUTS = ("road", "actuators", "all")
#: the wheel-delay treatments
DELAYS = (None, "pade")
#: the road signals an input can carry: elevation (m) or its rate (m/s)
ROAD_INPUTS = ("displacement", "rate")
#: default Padé order of the wheelbase delays
DEFAULT_PADE_ORDER = 6


class MissingDependencyError(RidelabError, ImportError):
    """An optional dependency of ridelab is not installed (the message names the extra)."""


@dataclass(frozen=True)
class Realization:
    """A named state-space realization ``ẋ = A x + B u``, ``y = C x + D u``.

    Attributes
    ----------
    A : ndarray, shape (n_x, n_x)
        State matrix, 1/s.
    B : ndarray, shape (n_x, n_u)
        Input matrix (state units per second per input unit).
    C : ndarray, shape (n_y, n_x)
        Output matrix (output units per state unit).
    D : ndarray, shape (n_y, n_u)
        Feedthrough matrix (output units per input unit).
    states, inputs, outputs : tuple of str
        Names of the states, inputs and outputs.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]


def road_input_names(
    lin: LinearSystem, *, per_track: bool = False, road_input: str = "displacement"
) -> tuple[str, ...]:
    """Names of the road inputs of a bridged system.

    Parameters
    ----------
    lin : LinearSystem
        The linear system.
    per_track : bool
        False: one name per wheel input, ``road_<wheel>`` (``road_front``, ``road_rear``,
        ``road_fl`` …; a wheel input already named ``road…`` keeps its name: a quarter car's
        ``road``). True: one name per track, ``road`` for a single track, else ``road_left``
        and ``road_right`` (``road_track<k>`` beyond two).
    road_input : {"displacement", "rate"}
        ``"rate"`` names the road-rate inputs: ``road_rate_front``, ``road_rate`` … (the
        ``road`` prefix becomes ``road_rate``).

    Returns
    -------
    tuple of str

    Notes
    -----
    python-control does not allow a ``.`` in an input or output name (it reserves it for
    ``subsystem.signal`` in interconnections; state names may carry one), hence
    ``road_front`` rather than ``road.front``.
    """
    V.choice("road_input", road_input, ROAD_INPUTS)
    if per_track:
        n = _n_tracks(lin)
        sides = ("left", "right") if n == 2 else tuple(f"track{k}" for k in range(n))
        names = ("road",) if n == 1 else tuple(f"road_{s}" for s in sides)
    else:
        wheels = lin.assembled.road_names
        names = tuple(w if w.startswith("road") else f"road_{w}" for w in wheels)
    if road_input == "rate":
        names = tuple("road_rate" + n[len("road") :] for n in names)
    return names


def _n_tracks(lin: LinearSystem) -> int:
    tracks = np.asarray(lin.assembled.tracks, dtype=np.int64)
    return int(tracks.max(initial=0)) + 1


def _rate_feedthrough(lin: LinearSystem, names: Sequence[str]) -> tuple[str, ...]:
    """The outputs among ``names`` that read a road rate ``ṙ`` directly."""
    _, Dy = lin.output_matrices(names)
    nr = lin.n_inputs
    return tuple(n for n, row in zip(names, Dy[:, nr:], strict=True) if np.any(row != 0.0))


def proper_outputs(lin: LinearSystem) -> tuple[str, ...]:
    """The model's outputs with a proper transfer function from the road displacement.

    Parameters
    ----------
    lin : LinearSystem
        The linear system.

    Returns
    -------
    tuple of str
        Every output of the model except those reading the road rate ``ṙ`` directly (tyre
        forces, dynamic tyre loads and wheel accelerations of damped tyres), in model order.
    """
    names = lin.assembled.outputs(None)
    improper = set(_rate_feedthrough(lin, names))
    return tuple(n for n in names if n not in improper)


def _outputs(lin: LinearSystem, outputs, road_input: str) -> tuple[str, ...]:
    if road_input == "rate":  # every output is proper from the road rate
        return lin.assembled.outputs(outputs)
    if outputs is None:
        names = proper_outputs(lin)
        if not names:
            raise ParameterError(
                f"outputs = None: model {lin.model.name!r} has no output with a proper "
                "transfer function from the road displacement (each reads the road rate "
                "directly)"
            )
        return names
    names = lin.assembled.outputs(outputs)  # validated: known, unique, non-empty
    improper = _rate_feedthrough(lin, names)
    if improper:
        raise parameter_error(
            "outputs",
            list(names),
            f"{', '.join(improper)} read(s) the road rate directly (a damped tyre's force, "
            "dynamic load or wheel acceleration): the transfer function from the road "
            "displacement is improper (grows like the frequency) and has no state space; "
            f"outputs without it: {', '.join(proper_outputs(lin))} (or road_input='rate')",
        )
    return names


def _road_channels(lin: LinearSystem, outputs: tuple[str, ...]) -> Realization:
    """The road-displacement realization, the ``ṙ`` channels folded in exactly."""
    A, B = lin.state_space()
    Cy, Dy = lin.output_matrices(outputs)
    nr = lin.n_inputs
    B_r, B_rd = B[:, :nr], B[:, nr:]
    return Realization(
        A=np.array(A),
        B=B_r + A @ B_rd,
        C=np.array(Cy),
        D=Dy[:, :nr] + Cy @ B_rd,
        states=lin.x_names,
        inputs=road_input_names(lin),
        outputs=outputs,
    )


def _road_rate_channels(lin: LinearSystem, outputs: tuple[str, ...]) -> Realization:
    """The road-rate realization: the road elevations become states (integrators)."""
    A, B = lin.state_space()
    Cy, Dy = lin.output_matrices(outputs)
    nr, nx = lin.n_inputs, A.shape[0]
    wheels = lin.assembled.road_names
    return Realization(
        A=np.block([[A, B[:, :nr]], [np.zeros((nr, nx + nr))]]),
        B=np.vstack([B[:, nr:], np.eye(nr)]),
        C=np.hstack([Cy, Dy[:, :nr]]),
        D=np.array(Dy[:, nr:]),
        states=(*lin.x_names, *(f"road.{w}" for w in wheels)),
        inputs=road_input_names(lin, road_input="rate"),
        outputs=outputs,
    )


def _input_channels(
    lin: LinearSystem, inputs: str, outputs: tuple[str, ...], road_input: str
) -> Realization:
    """The realization with the requested input channels: the road (``"road"``), the
    actuator commands (``"actuators"``, N) or both (``"all"``, the road first)."""
    if inputs == "actuators":
        A, _ = lin.state_space()
        Cy, _ = lin.output_matrices(outputs)
        return Realization(
            A=np.array(A),
            B=np.array(lin.input_matrix()),
            C=np.array(Cy),
            D=lin.actuator_output_matrix(outputs),
            states=lin.x_names,
            inputs=tuple(lin.actuator_names),
            outputs=outputs,
        )
    road = (
        _road_rate_channels(lin, outputs) if road_input == "rate" else _road_channels(lin, outputs)
    )
    if inputs == "road" or not lin.n_actuators:
        return road
    Bw = lin.input_matrix()
    pad = np.zeros((road.A.shape[0] - Bw.shape[0], Bw.shape[1]))  # the road-rate states
    return Realization(
        A=road.A,
        B=np.hstack([road.B, np.vstack([Bw, pad])]),
        C=road.C,
        D=np.hstack([road.D, lin.actuator_output_matrix(outputs)]),
        states=road.states,
        inputs=(*road.inputs, *lin.actuator_names),
        outputs=outputs,
    )


def _pade_unit(order: int, control: Any) -> tuple[np.ndarray, ...]:
    """``(a, b, c, d)`` of the ``[order/order]`` Padé approximant of ``exp(−s)`` (unit
    delay): a controllable canonical form of ``control.pade(1, order)``."""
    from scipy.signal import tf2ss

    num, den = control.pade(1.0, order)
    a, b, c, d = tf2ss(np.asarray(num, float), np.asarray(den, float))
    return a, b, c, d


def _delayed(
    lin: LinearSystem, plant: Realization, order: int, road_input: str, control: Any
) -> Realization:
    """``plant`` (one input per wheel) driven per track: wheel ``j`` sees its track's road
    through the Padé approximant of its delay behind the track's leading wheel."""
    tracks = np.asarray(lin.assembled.tracks, dtype=np.int64)
    offsets = np.asarray(lin.assembled.offsets, float)
    speed = float(lin.assembled.speed)
    nr, nt = len(tracks), _n_tracks(lin)
    a, b, c, d = _pade_unit(order, control)
    blocks_a: list[np.ndarray] = []
    rows_b: list[np.ndarray] = []  # Padé states' input rows, shape (m, nt)
    Cp_cols: list[np.ndarray] = []  # wheel-road rows per Padé state block, shape (nr, m)
    Dp = np.zeros((nr, nt))
    names: list[str] = []
    for j in range(nr):
        t = int(tracks[j])
        lead = float(offsets[tracks == t].min())
        tau = (float(offsets[j]) - lead) / speed if speed > 0 else 0.0
        if tau == 0.0:
            Dp[j, t] = 1.0
            continue
        # exp(−sτ) ≈ unit approximant at sτ: A = a/τ, B = b/τ, C = c, D = d
        blocks_a.append(a / tau)
        bj = np.zeros((order, nt))
        bj[:, t] = b[:, 0] / tau
        rows_b.append(bj)
        cj = np.zeros((nr, order))
        cj[j] = c[0]
        Cp_cols.append(cj)
        Dp[j, t] = d[0, 0]
        names.extend(f"delay.{lin.assembled.road_names[j]}.x{k}" for k in range(order))
    n_p = order * len(blocks_a)
    Ap = np.zeros((n_p, n_p))
    for i, blk in enumerate(blocks_a):
        Ap[i * order : (i + 1) * order, i * order : (i + 1) * order] = blk
    Bp = np.vstack(rows_b) if rows_b else np.zeros((0, nt))
    Cp = np.hstack(Cp_cols) if Cp_cols else np.zeros((nr, 0))
    # series: wheel roads r = Cp xp + Dp w feed the plant; inputs after the wheels (actuator
    # commands) pass by
    n = plant.A.shape[0]
    B_r, B_x = plant.B[:, :nr], plant.B[:, nr:]
    D_r, D_x = plant.D[:, :nr], plant.D[:, nr:]
    A = np.block([[plant.A, B_r @ Cp], [np.zeros((n_p, n)), Ap]])
    B = np.block([[B_r @ Dp, B_x], [Bp, np.zeros((n_p, B_x.shape[1]))]])
    C = np.hstack([plant.C, D_r @ Cp])
    D = np.hstack([D_r @ Dp, D_x])
    return Realization(
        A=A,
        B=B,
        C=C,
        D=D,
        states=(*plant.states, *names),
        inputs=(
            *road_input_names(lin, per_track=True, road_input=road_input),
            *plant.inputs[nr:],
        ),  # fmt: skip
        outputs=plant.outputs,
    )


def _control_module() -> Any:
    try:
        return importlib.import_module("control")
    except ImportError as exc:
        raise MissingDependencyError(
            "python-control is not installed: pip install 'ridelab[control]' "
            "(or pip install 'control>=0.10')"
        ) from exc


def realization(
    lin: LinearSystem,
    inputs: str = "road",
    outputs: Sequence[str] | None = None,
    delay: str | None = None,
    *,
    pade_order: int = DEFAULT_PADE_ORDER,
    road_input: str = "displacement",
) -> Realization:
    """The named state-space realization behind :func:`to_control` and :func:`to_lti`.

    Parameters
    ----------
    lin : LinearSystem
        The linear system (deviations about its reference state).
    inputs : {"road", "actuators", "all"}
        ``"road"``: the road under each wheel, or per track with ``delay="pade"``.
        ``"actuators"``: the actuator commands (N, pushing each actuator's top up; named
        after the actuators), every output allowed. ``"all"``: the road inputs, then the
        actuator commands.
    outputs : sequence of str, optional
        Output names of the model. Default: every output with a proper transfer function
        from the road input (:func:`proper_outputs` for the displacement, all for the rate).
    delay : {None, "pade"}
        None: one input per wheel. ``"pade"``: one input per track, each following wheel
        driven through a Padé approximant of its delay ``(offset − lead offset) / speed``.
    pade_order : int
        Order ``m`` of the ``[m/m]`` Padé approximants (>= 1; ``m`` states per delayed
        wheel).
    road_input : {"displacement", "rate"}
        ``"displacement"`` (default): the road elevation (m) is the input, the ``ṙ``
        channels folded in. ``"rate"``: the road rate (m/s) is the input and each wheel's
        road elevation an integrator state ``road.<wheel>`` (m) after ``x``: every output,
        the tyre forces included, is proper.

    Returns
    -------
    Realization

    Raises
    ------
    ParameterError
        Unknown ``inputs``, ``delay``, ``road_input`` or output; an output reading the road
        rate directly from the road displacement.
    MissingDependencyError
        ``delay="pade"`` without python-control.
    """
    V.choice("inputs", inputs, INPUTS)
    V.choice("delay", delay, DELAYS)
    V.choice("road_input", road_input, ROAD_INPUTS)
    order = V.integer("pade_order", pade_order, minimum=1)
    if inputs == "actuators":
        if not lin.n_actuators:
            raise parameter_error(
                "inputs",
                inputs,
                f"model {lin.model.name!r} has no actuator (add one with "
                "model.with_actuator(name, across=element))",
            )
        if delay is not None:
            raise parameter_error("delay", delay, "applies to road inputs: use inputs='all'")
        names = lin.assembled.outputs(outputs)  # every output is proper from a force
        return _input_channels(lin, inputs, names, road_input)
    plant = _input_channels(lin, inputs, _outputs(lin, outputs, road_input), road_input)
    if delay is None:
        return plant
    return _delayed(lin, plant, order, road_input, _control_module())


def to_control(
    lin: LinearSystem,
    inputs: str = "road",
    outputs: Sequence[str] | None = None,
    delay: str | None = None,
    *,
    pade_order: int = DEFAULT_PADE_ORDER,
    road_input: str = "displacement",
) -> Any:
    """The linear system as a named ``control.StateSpace`` (python-control).

    Parameters
    ----------
    lin : LinearSystem
        The linear system (deviations about its reference state).
    inputs : {"road", "actuators", "all"}
        ``"road"``: the road displacement (m) under each wheel, named ``road_<wheel>``
        (:func:`road_input_names`), or per track with ``delay="pade"``. ``"actuators"``: the
        actuator commands (N); ``"all"``: the road inputs, then the actuator commands.
    outputs : sequence of str, optional
        Output names of the model (deviations from the reference, output units). Default:
        every output with a proper transfer function from the road displacement; an output
        reading the road rate directly (a damped tyre's force, dynamic load or wheel
        acceleration) has none and raises when named (use ``road_input="rate"``).
    delay : {None, "pade"}
        None: one input per wheel. ``"pade"``: one input per track; the following wheels
        see it through ``[m/m]`` Padé approximants of their wheelbase delays (``m`` extra
        states each, named ``delay.<wheel>.x<k>``).
    pade_order : int
        Order ``m`` of the Padé approximants (>= 1).
    road_input : {"displacement", "rate"}
        The road signal of the inputs: the elevation (m, default) or its rate (m/s; inputs
        ``road_rate_<wheel>``, the elevations become states ``road.<wheel>``, m; all outputs
        allowed). The rate of an ISO 8608 road (``w = 2``) is white noise.

    Returns
    -------
    control.StateSpace
        Continuous time; states named :attr:`LinearSystem.x_names` (for the displacement
        input the ``ṙ``-folded state ``x̃ = x − B_ṙ r``, see the module notes), then the road
        states (rate input), then the Padé states; inputs and outputs named.

    Raises
    ------
    MissingDependencyError
        python-control is not installed (``pip install ridelab[control]``).
    ParameterError
        As :func:`realization`.

    Examples
    --------
    >>> import numpy as np
    >>> import ridelab as rl
    >>> lin = rl.assemble(rl.preset("ford-granada-half-car"), speed=20.0).linear()
    >>> G = lin.to_control(outputs=["body_acc_cg", "sws_front"])
    >>> G.input_labels, G.output_labels
    (['road_front', 'road_rear'], ['body_acc_cg', 'sws_front'])
    >>> G1 = lin.to_control(outputs=["body_acc_cg"], delay="pade")  # one road, rear delayed
    >>> G1.input_labels, G1.nstates
    (['road'], 14)
    >>> Gv = lin.to_control(outputs=["dtl_front"], road_input="rate")  # damped tyre: needs ṙ
    >>> Gv.input_labels, Gv.state_labels[-2:]
    (['road_rate_front', 'road_rate_rear'], ['road.front', 'road.rear'])
    >>> bool(np.allclose(np.sort_complex(G.poles()),
    ...                  np.sort_complex(np.linalg.eigvals(lin.state_space()[0]))))
    True
    """
    control = _control_module()
    re = realization(lin, inputs, outputs, delay, pade_order=pade_order, road_input=road_input)
    return control.ss(
        re.A,
        re.B,
        re.C,
        re.D,
        states=list(re.states),
        inputs=list(re.inputs),
        outputs=list(re.outputs),
        name=f"{lin.model.name}@{lin.speed:g}m/s",
    )


def to_lti(
    lin: LinearSystem,
    inputs: str = "road",
    outputs: Sequence[str] | None = None,
    delay: str | None = None,
    *,
    pade_order: int = DEFAULT_PADE_ORDER,
    road_input: str = "displacement",
) -> Any:
    """The linear system as a ``scipy.signal.StateSpace`` (the matrices of :func:`to_control`,
    without names).

    Parameters
    ----------
    lin : LinearSystem
        The linear system.
    inputs : {"road", "actuators", "all"}
        As :func:`to_control` (road displacement under each wheel, m).
    outputs : sequence of str, optional
        As :func:`to_control` (output units).
    delay : {None, "pade"}
        As :func:`to_control` (``"pade"`` needs python-control).
    pade_order : int
        Order of the Padé approximants (>= 1).
    road_input : {"displacement", "rate"}
        As :func:`to_control` (road elevation in m, or its rate in m/s).

    Returns
    -------
    scipy.signal.StateSpace
        Continuous time; the order of states, inputs and outputs is that of
        :func:`realization`.
    """
    from scipy.signal import StateSpace

    re = realization(lin, inputs, outputs, delay, pade_order=pade_order, road_input=road_input)
    return StateSpace(re.A, re.B, re.C, re.D)
