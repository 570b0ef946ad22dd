"""The model's geometry in one call: port vectors, wheel offsets, masses and gravity.

:func:`geometry` resolves every port of a :class:`~ridelab.model.vehicle.VehicleModel` once
and returns one small record; the static equilibrium and :func:`ridelab.model.assemble` read
it and resolve nothing themselves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ridelab.model.vehicle import VehicleModel, resolve_port

__all__ = ["Geometry", "geometry", "wheel_offsets"]


@dataclass(frozen=True)
class Geometry:
    """Everything of a model that does not depend on its state or speed.

    Attributes
    ----------
    G, H : ndarray, shapes (n_el, n_dof) and (n_el, n_road)
        Port vectors: element ``e`` sees the deflection ``δ_e = G[e]·q + H[e]·r``.
    GS, HS : ndarray, same shapes
        Each element's sensor port (zero rows for elements without one).
    GSv, HSv : ndarray, same shapes
        Each element's velocity sensor port (the sensor port unless the element separates
        them: an actuator's velocity feedback).
    offsets : ndarray, shape (n_road,)
        Distance of each wheel behind the first one, m (the delays are offsets / speed).
    tracks : ndarray of int, shape (n_road,)
        Track of each wheel (0 left/only, 1 right).
    mass : ndarray, shape (n_dof,)
        Mass or inertia of each DOF, kg or kg·m².
    mass_poly : ndarray, shape (n_dof, 2)
        ``(m1, m2)`` of ``m(r) = mass + m1·r + m2·r²`` of each DOF.
    gravity_force : ndarray, shape (n_dof,)
        Gravity generalized forces, N or N·m (zero without gravity).
    """

    G: np.ndarray
    H: np.ndarray
    GS: np.ndarray
    HS: np.ndarray
    GSv: np.ndarray
    HSv: np.ndarray
    offsets: np.ndarray
    tracks: np.ndarray
    mass: np.ndarray
    mass_poly: np.ndarray
    gravity_force: np.ndarray


def wheel_offsets(model: VehicleModel) -> np.ndarray:
    """Distance of each road input behind the first one, m (the delays are offsets / speed).

    Parameters
    ----------
    model : VehicleModel
        The model; its road inputs give the wheel positions.

    Returns
    -------
    ndarray, shape (n_road,)
        Offsets, m (0 for the first wheel).
    """
    xs = []
    for r in model.road_inputs:
        if r.body is not None:
            body = model.body(r.body)
            x = -body.location(r.location or "cg").get(f"{body.name}.theta", 0.0)
            xs.append(x)
        else:
            xs.append(-r.offset)
    positions = np.asarray(xs, float)
    return positions[0] - positions


def geometry(model: VehicleModel) -> Geometry:
    """Resolve every port of a model once: its :class:`Geometry`.

    Parameters
    ----------
    model : VehicleModel
        The model.

    Returns
    -------
    Geometry
        Port and sensor vectors, wheel offsets and tracks, masses and gravity forces.
    """
    n, nr = len(model.dof_names), len(model.road_inputs)
    n_el = len(model.elements)
    G, H = np.zeros((n_el, n)), np.zeros((n_el, nr))
    GS, HS = np.zeros((n_el, n)), np.zeros((n_el, nr))
    GSv, HSv = np.zeros((n_el, n)), np.zeros((n_el, nr))
    for i, e in enumerate(model.elements):
        G[i], H[i] = resolve_port(model, e.port)
        if e.sensor_port is not None:
            GS[i], HS[i] = resolve_port(model, e.sensor_port)
        if e.velocity_sensor_port is not None:
            GSv[i], HSv[i] = resolve_port(model, e.velocity_sensor_port)
    poly = [c for b in model.bodies for c in b.mass_polynomials()]
    return Geometry(
        G=G,
        H=H,
        GS=GS,
        HS=HS,
        GSv=GSv,
        HSv=HSv,
        offsets=wheel_offsets(model),
        tracks=np.array([r.track for r in model.road_inputs], dtype=np.int64),
        mass=np.array([m for b in model.bodies for m in b.inertias()], float),
        mass_poly=np.array(poly, float).reshape(n, 2),
        gravity_force=np.array([w for b in model.bodies for w in b.weight(model.gravity)], float),
    )
