"""Outputs as one linear map of the signal vector.

Every output is ``y = S·s + y0`` with the signal vector
``s = [q − q_s, q̇, q̈, f − f_s, r, ṙ]`` (``q`` the DOFs, ``f`` the element forces, ``r``
the road inputs, ``_s`` their values at the reference state). :func:`signal_layout` is the one
definition of where each piece sits in ``s``; the output map, the linear signal matrices and
:meth:`ridelab.model.AssembledSystem.signals` read it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ridelab.errors import ModelError
from ridelab.model.vehicle import VehicleModel, resolve_port

__all__ = ["OutputMap", "output_map", "signal_layout", "SIGNALS"]

#: the pieces of the signal vector, in order, and their meaning
SIGNALS = {
    "dq": "DOF deviations q − q_s from the reference (m, rad)",
    "qd": "DOF rates q̇ (m/s, rad/s)",
    "qdd": "DOF accelerations q̈ (m/s², rad/s²)",
    "df": "element force deviations f − f_s (N), tension positive",
    "r": "road elevation under each wheel (m)",
    "rd": "road elevation rate under each wheel (m/s)",
}


def signal_layout(n_dof: int, n_elements: int, n_road: int) -> dict[str, slice]:
    """Where each piece of the signal vector sits: ``{name: slice}`` for the names of
    :data:`SIGNALS`, in that order (the last slice ends at the length of ``s``).

    Parameters
    ----------
    n_dof, n_elements, n_road : int
        Numbers of DOFs, elements and road inputs.
    """
    sizes = (n_dof, n_dof, n_dof, n_elements, n_road, n_road)
    out, start = {}, 0
    for name, size in zip(SIGNALS, sizes, strict=True):
        out[name] = slice(start, start + size)
        start += size
    return out


def _frozen(a, dtype=float) -> np.ndarray:
    a = np.array(a, dtype=dtype)
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class OutputMap:
    """Outputs as linear maps of the signal vector ``s = [q − q_s, q̇, q̈, f − f_s, r, ṙ]``.

    Attributes
    ----------
    names : tuple of str
        Output names.
    S : ndarray, shape (n_out, 3 n_dof + n_el + 2 n_road)
        ``y = S s + y0``.
    y0 : ndarray, shape (n_out,)
        Constant part (the static contact force of absolute contact-force outputs), N.
    units, kinds : mapping of str to str
        SI unit and kind (:data:`ridelab.model.OUTPUT_KINDS`) of each output.
    elements : mapping of str to str
        The element behind each force output.
    """

    names: tuple[str, ...]
    S: np.ndarray
    y0: np.ndarray
    units: Mapping[str, str]
    kinds: Mapping[str, str]
    elements: Mapping[str, str]


def output_map(
    model: VehicleModel, outputs: Sequence[str], static_forces: np.ndarray | None = None
) -> OutputMap:
    """The output map of the named outputs of a model (unknown names raise
    :class:`~ridelab.errors.UnknownOutputError` listing the available ones).

    Parameters
    ----------
    model : VehicleModel
        The model.
    outputs : sequence of str
        Output names.
    static_forces : ndarray, optional
        Static element forces, N (the constant of absolute contact-force outputs; 0 if None).
    """
    names = [e.name for e in model.elements]
    at = signal_layout(len(model.dof_names), len(names), len(model.road_inputs))
    S = np.zeros((len(outputs), at["rd"].stop))
    y0 = np.zeros(len(outputs))
    units, kinds, elements = {}, {}, {}
    for i, name in enumerate(outputs):
        o = model.output(name)
        units[name], kinds[name] = o.unit, o.kind
        if o.kind in ("acceleration", "displacement", "velocity"):
            if o.port is None:
                raise ModelError(f"output {name!r}: a {o.kind} output needs a port")
            g, h = resolve_port(model, o.port)
            if o.kind == "displacement":
                S[i, at["dq"]], S[i, at["r"]] = g, h
            elif o.kind == "velocity":
                S[i, at["qd"]], S[i, at["rd"]] = g, h
            else:
                if np.any(h):
                    raise ModelError(
                        f"output {name!r}: accelerations of road ports are not available"
                    )
                S[i, at["qdd"]] = g
        else:
            if o.element is None:  # a ValueError (None is not in names) before
                raise ModelError(f"output {name!r}: a {o.kind} output needs an element")
            e = names.index(o.element)
            elements[name] = o.element
            S[i, at["df"].start + e] = 1.0 if o.kind == "element_force" else -1.0
            if o.kind == "contact_force" and static_forces is not None:
                y0[i] = -static_forces[e]
    return OutputMap(
        names=tuple(outputs),
        S=_frozen(S),
        y0=_frozen(y0),
        units=MappingProxyType(units),
        kinds=MappingProxyType(kinds),
        elements=MappingProxyType(elements),
    )
