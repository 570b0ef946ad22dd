"""Parameter derivatives of the linear(ized) system matrices ``A, B, Cy, Dy``.

The matrices come from the model's own assembly (:func:`ridelab.model.assemble` and
:meth:`~ridelab.model.AssembledSystem.linear`); their derivative in a parameter ``p`` is the
central difference of the *assembled matrices* at ``p ± h``:

- stiffness and damping coefficients enter the matrices affinely, so the difference is exact up
  to rounding (relative error ~ ``eps·|p|/h`` ≈ 4e-11 with the step below);
- masses and inertias enter through ``M⁻¹`` (not affine): the difference has a truncation error
  ``~(h/p)²`` and a rounding error ``~eps·p/h``; the step ``h = eps^{1/3}·|p|`` balances
  them (both ≈ 4e-11 relative). The model validates its parameters as real numbers, so the
  complex step is not available.

Two ways to assemble at ``p ± h``:

``"linear"`` (fast)
    when the model's tangents do not depend on the static deflections of its elements (every
    element linear there: checked once by linearizing about shifted deflections), the
    equilibrium shift ``dq_s/dp`` cannot change the linear system; the perturbed model is
    linearized about the nominal deflections (its geometry recomputed for a body parameter) —
    no static equilibrium is solved;
``"assemble"``
    otherwise every perturbed model is assembled from scratch (its equilibrium solved), so the
    tangent's dependence on the moving equilibrium is included.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from numbers import Real
from typing import Any

import numpy as np

from ridelab.errors import ParameterTypeError, UnknownParameterError, parameter_error
from ridelab.model.geometry import geometry
from ridelab.model.linear import conserved_reduction
from ridelab.model.linear_system import LinearSystem
from ridelab.model.outputs import signal_layout
from ridelab.model.params import parameter_fields
from ridelab.model.system import AssembledSystem, assemble
from ridelab.model.vehicle import VehicleModel

__all__ = ["SystemDerivatives", "parameter_values", "parameter_unit", "STEP_FACTOR"]

#: relative step of the central differences: eps^(1/3)
STEP_FACTOR = float(np.finfo(float).eps) ** (1.0 / 3.0)


def parameter_values(model: VehicleModel, parameters: Sequence[str]) -> dict[str, float]:
    """The value of each parameter path (SI units), checked to be a finite real number.

    Raises
    ------
    ParameterTypeError
        ``parameters`` is not a sequence of str, or a parameter's value is not a number
        (a flag such as ``tyre.lift_off``, or ``None``).
    UnknownParameterError
        A path the model does not define.
    ParameterError
        An empty list, a repeated path.
    """
    if isinstance(parameters, str) or not isinstance(parameters, Sequence):
        raise ParameterTypeError(
            f"parameters = {parameters!r}: expected a sequence of parameter paths "
            "('element.parameter', e.g. ['suspension_damper.c1'])"
        )
    if len(parameters) == 0:
        raise parameter_error("parameters", list(parameters), "must name at least one path")
    out: dict[str, float] = {}
    for p in parameters:
        if not isinstance(p, str):
            raise ParameterTypeError(f"parameters: {p!r} ({type(p).__name__}) is not a path")
        if p in out:
            raise parameter_error("parameters", list(parameters), f"names {p!r} twice")
        value = model.get(p)  # raises UnknownParameterError naming the path
        if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
            raise ParameterTypeError(
                f"parameter {p!r} = {value!r} ({type(value).__name__}): not a finite number, "
                "so it has no derivative (flags and unset optional values cannot be "
                "differentiated)"
            )
        out[p] = float(value)
    return out


def parameter_unit(model: VehicleModel, path: str) -> str:
    """SI unit of a parameter path (``"N/m"``, ``"kg"`` …)."""
    owner, pname = path.split(".", 1)
    parts: list[Any] = [*model.bodies, *model.elements]
    for part in parts:
        if part.name == owner:
            f = parameter_fields(part).get(pname)
            return str(f.metadata.get("unit", "")) if f is not None else ""
    raise UnknownParameterError(f"parameter path {path!r}: no body or element {owner!r}")


@dataclass(frozen=True)
class Matrices:
    """``ẋ = A x + B u``, ``y = Cy x + Dy u`` of one parameter point, with its wheel layout."""

    A: np.ndarray
    B: np.ndarray
    Cy: np.ndarray
    Dy: np.ndarray
    offsets: np.ndarray
    tracks: np.ndarray
    system: LinearSystem


def _matrices(sys: LinearSystem, outputs: Sequence[str]) -> Matrices:
    A, B = sys.state_space()
    Cy, Dy = sys.output_matrices(list(outputs))
    asm = sys.assembled
    return Matrices(
        np.asarray(A), np.asarray(B), Cy, Dy, np.asarray(asm.offsets), np.asarray(asm.tracks), sys
    )


def _tangent_vector(el, d: float, speed: float) -> np.ndarray:
    """An element's tangent coefficients about rest at deflection ``d``, as one vector."""
    lin = el.tangent(d, 0.0, el.rest_states(d), speed=speed, static=d)
    parts = [lin.k, lin.c, lin.ks, lin.cs, lin.kz, lin.rate_d, lin.rate_v, lin.rate_z]
    return np.concatenate([np.ravel(np.asarray(v, float)) for v in parts])


#: (body type, parameter) -> whether the parameter leaves every port in place (a mass)
_PORT_FREE: dict[tuple[type, str], bool] = {}


class SystemDerivatives:
    """The nominal matrices of a model at a speed and their parameter derivatives.

    Parameters
    ----------
    model : VehicleModel
        The model, linearized about its static equilibrium.
    speed : float
        m/s.
    outputs : sequence of str
        Output names (rows of ``Cy``, ``Dy``).
    """

    def __init__(self, model: VehicleModel, speed: float, outputs: Sequence[str]) -> None:
        self.model = model
        self.speed = float(speed)
        self.outputs = tuple(outputs)
        self.assembled = assemble(model, speed=self.speed)
        self.nominal = _matrices(self.assembled.linear(), self.outputs)
        self.route = "linear" if self._tangents_invariant() else "assemble"
        self._bodies = {b.name for b in model.bodies}
        self._coefficients = dict(self.nominal.system.element_coefficients)

    def _tangents_invariant(self) -> bool:
        """Whether every element's tangent is the same about shifted static deflections (then
        the linear system does not depend on where the equilibrium lies: the tangents are all
        :func:`~ridelab.model.linear.linear_blocks` reads of it)."""
        s0 = self.assembled
        for e, el in enumerate(self.model.elements):
            d0 = float(s0.static_deflection[e])
            ref = _tangent_vector(el, d0, self.speed)
            for shift in (1e-3, -2e-3):
                d = d0 + shift * max(abs(d0), 1e-2)
                other = _tangent_vector(el, d, self.speed)
                if other.shape != ref.shape or not np.allclose(
                    other, ref, rtol=1e-12, atol=1e-12 * max(np.abs(ref).max(initial=0.0), 1e-300)
                ):
                    return False
        return True

    def _linear_at(self, changes: Mapping[str, float]) -> LinearSystem:
        model = self.model.replace(dict(changes))
        if self.route == "assemble":
            return assemble(model, speed=self.speed).linear()
        s0: AssembledSystem = self.assembled
        owners = {p.split(".", 1)[0] for p in changes}
        fields: dict = {"model": model, "_cache": {}}
        if owners & self._bodies:
            geo = geometry(model)
            fields.update(
                G=geo.G, H=geo.H, GS=geo.GS, HS=geo.HS, GSv=geo.GSv, HSv=geo.HSv,
                offsets=geo.offsets, mass=geo.mass, mass_poly=geo.mass_poly,
            )  # fmt: skip
        else:  # the output map reads the bodies' geometry only: reuse the nominal one
            key = ("output_map", self.outputs)
            fields["_cache"] = {key: s0.output_map(self.outputs)}
        # about the nominal deflections the unchanged elements keep their nominal tangents
        # (those without internal states are passed as they are: no tangent, no reduction)
        keep = {
            name: lin
            for name, lin in self._coefficients.items()
            if name not in owners and lin.n_states == 0
        }
        return dataclasses.replace(s0, **fields).linear(keep or None)

    def at(self, changes: Mapping[str, float]) -> Matrices:
        """The matrices of the model with ``changes`` (path → value) applied."""
        return _matrices(self._linear_at(changes), self.outputs)

    def step(self, value: float) -> float:
        """Central-difference step of a parameter of value ``value``: eps^(1/3)·|p| (eps^(1/3)
        in the parameter's unit for p = 0)."""
        return STEP_FACTOR * (abs(value) if value != 0.0 else 1.0)

    def derivative(self, path: str, value: float):
        """``(dA, dB, dCy, dDy, moved, h, route)``: the derivatives of the matrices in one
        parameter at ``value``; ``moved`` is the pair of :class:`Matrices` at ``value ± h``
        when the parameter moves the wheels (their offsets change), else None; ``route`` says
        how the derivative was formed (``"element"``, ``"mass"``, ``"linear"``, ``"assemble"``).
        """
        h = self.step(value)
        owner, pname = path.split(".", 1)
        if self.route == "linear":
            if owner in self._bodies:
                fast = self._mass_derivative(path, value, h)
            else:
                fast = self._element_derivative(owner, pname, value, h)
            if fast is not None:
                return (*fast, None, h, "element" if owner not in self._bodies else "mass")
        plus = self.at({path: value + h})
        minus = self.at({path: value - h})
        inv = 0.5 / h
        moved = None
        if not np.array_equal(plus.offsets, minus.offsets):
            moved = (plus, minus)
        return (
            (plus.A - minus.A) * inv,
            (plus.B - minus.B) * inv,
            (plus.Cy - minus.Cy) * inv,
            (plus.Dy - minus.Dy) * inv,
            moved,
            h,
            self.route,
        )

    # --- chain rule through the model's structure (no re-assembly) -----------------------
    def _output_rows(self, dqdd_x, dqdd_u, element=None, dk=0.0, dc=0.0):
        """``(dCy, dDy)`` from the change of the accelerations rows (``q̈ = A[n:2n] x +
        B[n:2n] u``) and of one element's force row ``f_e = k g·q + c g·q̇ + k h·r + c h·ṙ``
        (the signal matrices of :meth:`LinearSystem.signal_matrices`)."""
        s0 = self.assembled
        n, nr = s0.n_dof, s0.n_road
        at = signal_layout(n, s0.n_elements, nr)
        nx = self.nominal.A.shape[0]
        dTx = np.zeros((at["rd"].stop, nx))
        dTu = np.zeros((at["rd"].stop, 2 * nr))
        dTx[at["qdd"]] = dqdd_x
        dTu[at["qdd"]] = dqdd_u
        if element is not None:
            row = at["df"].start + element
            g, hr = s0.G[element], s0.H[element]
            dTx[row, :n] = dk * g
            dTx[row, n : 2 * n] = dc * g
            dTu[row, :nr] = dk * hr
            dTu[row, nr:] = dc * hr
        S = s0.output_map(self.outputs).S
        return S @ dTx, S @ dTu

    def _element_derivative(self, owner: str, pname: str, value: float, h: float):
        """An element without internal states or sensors: only its ``k`` and ``c`` at the
        nominal deflection change; ``dK = dk·g gᵀ``, ``dKr = dk·g hᵀ`` (``C``, ``Cr`` alike)
        and ``dA``, ``dB``, ``dCy``, ``dDy`` follow by the chain rule. None when the element
        has states, sensor feedback or a command input."""
        s0 = self.assembled
        names = [el.name for el in self.model.elements]
        e = names.index(owner)
        el = self.model.elements[e]
        lin0 = self._coefficients[owner]
        if lin0.n_states or lin0.ks or lin0.cs or type(el).actuated:
            return None
        d0 = float(s0.static_deflection[e])
        lins = []
        for v in (value + h, value - h):
            other: Any = dataclasses.replace(el, **{pname: v})  # type: ignore[arg-type]
            lin = other.tangent(d0, 0.0, other.rest_states(d0), speed=self.speed, static=d0)
            if lin.n_states:  # states the linearization conserves are eliminated (as assembled)
                lin = conserved_reduction(lin)[0]
            if lin.n_states or lin.ks or lin.cs:
                return None
            lins.append(lin)
        dk = (lins[0].k - lins[1].k) / (2.0 * h)
        dc = (lins[0].c - lins[1].c) / (2.0 * h)
        n, nr = s0.n_dof, s0.n_road
        g, hr = np.asarray(s0.G[e]), np.asarray(s0.H[e])
        Minv = 1.0 / np.asarray(s0.mass, float)
        nx = self.nominal.A.shape[0]
        dA = np.zeros((nx, nx))
        dB = np.zeros((nx, 2 * nr))
        # M q̈ = −K q − C q̇ − Kr r − Cr ṙ: the rows of q̈ change by −M⁻¹·g·(dk gᵀ, dc gᵀ, …)
        mg = Minv * g
        dA[n : 2 * n, :n] = -dk * np.outer(mg, g)
        dA[n : 2 * n, n : 2 * n] = -dc * np.outer(mg, g)
        dB[n : 2 * n, :nr] = -dk * np.outer(mg, hr)
        dB[n : 2 * n, nr:] = -dc * np.outer(mg, hr)
        dCy, dDy = self._output_rows(dA[n : 2 * n], dB[n : 2 * n], e, dk, dc)
        return dA, dB, dCy, dDy

    def _mass_derivative(self, path: str, value: float, h: float):
        """A body parameter that changes only the masses (not the ports): ``d(M⁻¹) =
        −M⁻¹ dM M⁻¹``, so the rows of ``q̈`` change by ``−M⁻¹ dM`` times themselves. None when
        the parameter moves a port (a geometry parameter: checked once per body type and
        parameter by resolving the ports at ``p ± h``)."""
        owner, pname = path.split(".", 1)
        k = [b.name for b in self.model.bodies].index(owner)
        body: Any = self.model.bodies[k]
        key = (type(body), pname)
        s0 = self.assembled
        if key not in _PORT_FREE:
            geos = [geometry(self.model.replace({path: v})) for v in (value + h, value - h)]
            names = ("G", "H", "GS", "HS", "GSv", "HSv", "offsets")
            _PORT_FREE[key] = all(
                np.array_equal(np.asarray(getattr(g, n)), getattr(s0, n))
                for g in geos
                for n in names
            )
        if not _PORT_FREE[key]:
            return None
        first = sum(len(b.inertias()) for b in self.model.bodies[:k])
        pm = [np.asarray(dataclasses.replace(body, **{pname: v}).inertias(), float)
              for v in (value + h, value - h)]  # fmt: skip
        dm = np.zeros(s0.n_dof)
        dm[first : first + pm[0].size] = (pm[0] - pm[1]) / (2.0 * h)
        n = s0.n_dof
        A, B = self.nominal.A, self.nominal.B
        scale = -dm / np.asarray(s0.mass, float)
        dA = np.zeros_like(A)
        dB = np.zeros_like(B)
        dA[n : 2 * n] = scale[:, None] * A[n : 2 * n]
        dB[n : 2 * n] = scale[:, None] * B[n : 2 * n]
        dCy, dDy = self._output_rows(dA[n : 2 * n], dB[n : 2 * n])
        return dA, dB, dCy, dDy
