"""VehicleModel: an immutable collection of bodies, elements, wheel inputs and outputs."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, cast

import numpy as np

from ridelab.errors import (
    ModelError,
    ParameterTypeError,
    UnknownOutputError,
    UnknownParameterError,
)
from ridelab.model.bodies import Body
from ridelab.model.elements.base import Element
from ridelab.model.params import parameter_fields
from ridelab.model.ports import Port

__all__ = ["RoadInput", "Output", "VehicleModel", "OUTPUT_KINDS", "resolve_port"]

#: kinds of output and their meaning
OUTPUT_KINDS = {
    "acceleration": "second derivative of a port (m/s² or rad/s²)",
    "displacement": "port value, deviation from static equilibrium (m or rad)",
    "velocity": "first derivative of a port (m/s or rad/s)",
    "element_force": "element force minus its static value (N), tension positive",
    "dynamic_tyre_load": "tyre contact force minus its static value (N), positive = more load",
    "contact_force": "absolute tyre contact force (N), >= 0",
}


@dataclass(frozen=True)
class RoadInput:
    """A wheel's road input: where on the vehicle it is and which track it runs on.

    Parameters
    ----------
    name : str
        Input name (``"front"``, ``"rear"``, ``"road"`` …).
    body, location : str or None
        A body location giving the wheel's longitudinal position, so that the wheelbase follows
        ``body.a``/``body.b``; None for a single-input model.
    offset : float
        Used when ``body`` is None: distance behind the first wheel, m.
    track : int
        0 left/only track, 1 right track (full car).
    """

    name: str
    body: str | None = None
    location: str | None = None
    offset: float = 0.0
    track: int = 0


@dataclass(frozen=True)
class Output:
    """A named response quantity.

    Parameters
    ----------
    name : str
        Standard name, e.g. ``"body_acc_front"``, ``"sws_rear"``, ``"dtl_front"``.
    kind : str
        One of :data:`OUTPUT_KINDS`.
    port : Port or None
        Port for kinematic outputs.
    element : str or None
        Element for force outputs.
    unit : str
        SI unit of the output.
    description : str
        Human-readable meaning.
    """

    name: str
    kind: Literal[
        "acceleration",
        "displacement",
        "velocity",
        "element_force",
        "dynamic_tyre_load",
        "contact_force",
    ]
    port: Port | None = None
    element: str | None = None
    unit: str = ""
    description: str = ""


@dataclass(frozen=True)
class VehicleModel:
    """An immutable vehicle model assembled from bodies and elements.

    Build variants with :meth:`replace`; analyses are functions taking the model first
    (``rl.modes(model)``, ``rl.frequency_response(model, f)``, …).

    Parameters
    ----------
    name : str
        Model name.
    bodies : tuple of Body
        Bodies owning the DOFs, in DOF order.
    elements : tuple of Element
        Elements joining ports.
    road_inputs : tuple of RoadInput
        Wheel inputs, the first one is the reference of the delays.
    outputs : tuple of Output
        Named outputs.
    gravity : float
        Gravitational acceleration, m/s² (0 disables gravity).
    description : str
        Source, units and inferred values (presets document themselves here).
    metadata : Mapping of str to Any
        Free-form provenance (seed, source, inferred values); not compared or hashed.
    """

    name: str
    bodies: tuple[Body, ...]
    elements: tuple[Element, ...]
    road_inputs: tuple[RoadInput, ...]
    outputs: tuple[Output, ...] = ()
    gravity: float = 9.81
    description: str = ""
    metadata: Mapping[str, Any] = field(default_factory=dict, compare=False, hash=False)

    def __post_init__(self) -> None:
        names = [b.name for b in self.bodies] + [e.name for e in self.elements]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ModelError(f"model {self.name!r}: duplicate body/element names {sorted(dup)}")
        onames = [o.name for o in self.outputs]
        if len(set(onames)) != len(onames):
            raise ModelError(f"model {self.name!r}: duplicate output names")
        if not self.road_inputs:
            raise ModelError(f"model {self.name!r}: needs at least one road input")
        if self.gravity < 0:
            raise ModelError(f"model {self.name!r}: gravity = {self.gravity!r}: must be >= 0")
        # resolving the ports once validates every reference (raises ModelError)
        for e in self.elements:
            resolve_port(self, e.port)
            for sensor in (e.sensor_port, e.velocity_sensor_port):
                if sensor is not None:
                    resolve_port(self, sensor)
            if type(e).actuated and not np.any(resolve_port(self, e.port)[0]):
                raise ModelError(
                    f"model {self.name!r}: actuator {e.name!r} acts between {e.top} and "
                    f"{e.bottom}, which move no degree of freedom (both grounded): an "
                    "actuator needs a body on one side at least"
                )
        for o in self.outputs:
            if o.port is not None:
                resolve_port(self, o.port)
            if o.element is not None:
                self.element(o.element)

    # --- lookup ------------------------------------------------------------------------------
    @property
    def dof_names(self) -> tuple[str, ...]:
        """All DOF names, e.g. ``("body.z", "body.theta", "front_wheel.z", …)``."""
        return tuple(d for b in self.bodies for d in b.dofs)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.outputs)

    def body(self, name: str) -> Body:
        for b in self.bodies:
            if b.name == name:
                return b
        raise ModelError(f"model {self.name!r} has no body {name!r}")

    def element(self, name: str) -> Element:
        for e in self.elements:
            if e.name == name:
                return e
        raise ModelError(
            f"model {self.name!r} has no element {name!r} "
            f"(elements: {', '.join(e.name for e in self.elements)})"
        )

    def output(self, name: str) -> Output:
        for o in self.outputs:
            if o.name == name:
                return o
        raise UnknownOutputError(
            f"output {name!r} is not defined for model {self.name!r} "
            f"(available: {', '.join(self.output_names)})"
        )

    # --- parameters --------------------------------------------------------------------------
    def parameters(self) -> dict[str, float]:
        """Every parameter path and its value (SI units)."""
        out: dict[str, float] = {}
        for part in self._parts():
            for pname in parameter_fields(part):
                out[f"{part.name}.{pname}"] = getattr(part, pname)
            for f in dataclasses.fields(part):
                if f.type in ("bool", bool):
                    out[f"{part.name}.{f.name}"] = getattr(part, f.name)
        return out

    def get(self, path: str) -> Any:
        """Value of a parameter path such as ``"front_suspension.alpha"``."""
        part, pname = self._split(path)
        return getattr(part, pname)

    def _parts(self) -> tuple[Body | Element, ...]:
        return (*self.bodies, *self.elements)

    def _split(self, path: str) -> tuple[Body | Element, str]:
        if not isinstance(path, str) or "." not in path:
            raise UnknownParameterError(
                f"parameter path {path!r}: expected 'element_or_body.parameter'"
            )
        owner, pname = path.split(".", 1)
        parts = {p.name: p for p in self._parts()}
        if owner not in parts:
            raise UnknownParameterError(
                f"parameter path {path!r}: model {self.name!r} has no body or element "
                f"{owner!r} (known: {', '.join(parts)})"
            )
        part = parts[owner]
        allowed = set(parameter_fields(part)) | {
            f.name for f in dataclasses.fields(part) if f.type in ("bool", bool)
        }
        if pname not in allowed:
            raise UnknownParameterError(
                f"parameter path {path!r}: {type(part).__name__} {owner!r} has no parameter "
                f"{pname!r} (parameters: {', '.join(sorted(allowed))})"
            )
        return part, pname

    def replace(self, changes: Mapping[str, Any] | None = None, **kw: Any) -> VehicleModel:
        """A copy with parameters changed, validated like on construction.

        Parameters
        ----------
        changes : mapping of str to value
            Parameter paths (``"element.parameter"``) and new values, SI units.
        **kw
            ``name``, ``gravity`` or ``description`` of the new model.

        Examples
        --------
        >>> import ridelab as rl
        >>> car = rl.preset("ford-granada-half-car")
        >>> car.replace({"front_suspension.alpha": 0.7}).get("front_suspension.alpha")
        0.7
        """
        changes = dict(changes or {})
        parts = {p.name: p for p in self._parts()}
        grouped: dict[str, dict[str, Any]] = {}
        for path, value in changes.items():
            part, pname = self._split(path)
            ftype = {f.name: f.type for f in dataclasses.fields(part)}[pname]
            if ftype in ("bool", bool) and not isinstance(value, bool):
                raise ParameterTypeError(
                    f"{path} = {value!r} ({type(value).__name__}): expected True or False"
                )
            grouped.setdefault(part.name, {})[pname] = value
        for owner, vals in grouped.items():
            parts[owner] = dataclasses.replace(parts[owner], **vals)
        return dataclasses.replace(
            self,
            # dataclasses.replace keeps each part's type
            bodies=tuple(cast(Body, parts[b.name]) for b in self.bodies),
            elements=tuple(cast(Element, parts[e.name]) for e in self.elements),
            **kw,
        )

    def with_actuator(
        self,
        name: str,
        *,
        across: str,
        bandwidth_hz: float | None = None,
        max_force: float | None = None,
        max_rate: float | None = None,
    ) -> VehicleModel:
        """A copy with a force actuator across the ports of an existing element.

        The actuator pushes the element's ``top`` port up and its ``bottom`` port down with
        its command (N); the output ``<name>_force`` is its force (tension positive, like
        every element force). It is a command input of the linear system
        (:attr:`LinearSystem.actuator_names <ridelab.model.LinearSystem.actuator_names>`)
        that a controller (:func:`ridelab.control.lqr`) closes.

        Parameters
        ----------
        name : str
            Name of the new element.
        across : str
            Name of the element whose ports it acts between (e.g. ``"suspension"``).
        bandwidth_hz : float or None
            First-order lag corner frequency, Hz; None = ideal
            (:func:`~ridelab.model.elements.actuator`).
        max_force : float or None
            Force limit, N.
        max_rate : float or None
            Force-rate limit, N/s (a lagged actuator only).

        Examples
        --------
        >>> import ridelab as rl
        >>> car = rl.preset("elantra-quarter-car").with_actuator("actuator", across="suspension")
        >>> rl.assemble(car, speed=20.0).linear().actuator_names
        ('actuator',)
        """
        from ridelab.model.elements.actuator import actuator

        host = self.element(across)
        new = actuator(name, host.top, host.bottom, bandwidth_hz=bandwidth_hz,
                       max_force=max_force, max_rate=max_rate)  # fmt: skip
        force = Output(f"{name}_force", "element_force", element=name, unit="N",
                       description=f"force of actuator {name!r}, tension positive "
                       "(minus the force pushing its top up)")  # fmt: skip
        return dataclasses.replace(
            self, elements=(*self.elements, new), outputs=(*self.outputs, force)
        )

    def __repr__(self) -> str:
        return (
            f"VehicleModel({self.name!r}, dofs={list(self.dof_names)}, "
            f"elements={[e.name for e in self.elements]}, "
            f"inputs={[r.name for r in self.road_inputs]})"
        )


def resolve_port(model: VehicleModel, port: Port) -> tuple[np.ndarray, np.ndarray]:
    """Resolve a port into DOF coefficients ``g`` (n_dof,) and road coefficients ``h`` (n_road,).

    Parameters
    ----------
    model : VehicleModel
        The model whose bodies, DOFs and road inputs the port's terms name.
    port : Port
        The port to resolve.

    Returns
    -------
    g : ndarray, shape (n_dof,)
        Coefficients of the DOFs, in ``model.dof_names`` order (1 or m per m or rad).
    h : ndarray, shape (n_road,)
        Coefficients of the road inputs, in ``model.road_inputs`` order.

    Raises
    ------
    ModelError
        A term names no DOF, body location or road input of the model.
    """
    dofs = model.dof_names
    inputs = [r.name for r in model.road_inputs]
    g = np.zeros(len(dofs))
    h = np.zeros(len(inputs))
    for ref, coeff in port.terms:
        if ref.startswith("road:"):
            name = ref[5:]
            if name not in inputs:
                raise ModelError(f"port term {ref!r}: no road input {name!r} (inputs: {inputs})")
            h[inputs.index(name)] += coeff
        elif ":" in ref:
            body, loc = ref.split(":", 1)
            for d, c in model.body(body).location(loc).items():
                g[dofs.index(d)] += coeff * c
        else:
            if ref not in dofs:
                raise ModelError(f"port term {ref!r}: no DOF {ref!r} (DOFs: {list(dofs)})")
            g[dofs.index(ref)] += coeff
    return g, h
