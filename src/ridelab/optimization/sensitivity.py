"""Exact gradients of random-response RMS values in model parameters: :func:`sensitivity`.

The RMS of an output and its derivative in any number of parameter paths, by the adjoint
method (:mod:`ridelab.optimization._adjoint`): one extra Lyapunov solve (or one adjoint pass over
the PEM frequency rows) per output, whatever the number of parameters; the parameter
derivatives of the system matrices come from the model's own assembly
(:mod:`ridelab.optimization._matrices`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterError, parameter_error
from ridelab.model.system import check_model
from ridelab.model.vehicle import VehicleModel
from ridelab.optimization._adjoint import (
    Gradients,
    lyapunov_gradients,
    lyapunov_moved,
    pem_gradients,
    quadrature_weights,
)
from ridelab.optimization._matrices import SystemDerivatives, parameter_unit, parameter_values
from ridelab.options import LyapunovOptions, options_of
from ridelab.results.base import Result, check_output_names, frozen_map
from ridelab.road.spectral import SpectralRoad
from ridelab.spectral.lyapunov import augmented_system
from ridelab.spectral.response import (
    check_road,
    check_stable,
    road_pseudo_excitations,
    road_speed,
)

__all__ = ["Sensitivity", "sensitivity", "METHODS", "WEIGHTED_BAND_HZ"]

METHODS = ("lyapunov", "pem", "el")
#: band of the ISO 2631-1 Wk-weighted RMS (that of ``RandomResponse.weighted_rms``), Hz
WEIGHTED_BAND_HZ = (0.5, 80.0)


@dataclass(frozen=True)
class Sensitivity(Result):
    """RMS values of random-response outputs and their gradients in model parameters.

    Attributes
    ----------
    outputs : tuple of str
        Output names.
    units : mapping of str to str
        SI unit of each output and each parameter.
    parameters : mapping of str to float
        The parameter paths and their values at which the gradients hold (SI units).
    rms : mapping of str to float
        RMS of each output, output unit (Lyapunov: over the whole frequency axis; PEM: the
        trapezoidal integral over ``f``, as :func:`ridelab.random_response`).
    gradient : mapping of str to mapping of str to float
        ``gradient[output][parameter]`` = ∂RMS/∂p, output unit per parameter unit (0 for an
        output whose RMS is 0: nothing excites it, and the RMS has no derivative there).
    weighted_rms : mapping of str to float
        ``method="pem"``: ISO 2631-1 Wk-weighted RMS a_w (0.5–80 Hz) of every m/s²
        acceleration output, m/s² (as ``RandomResponse.weighted_rms``); empty otherwise.
    weighted_gradient : mapping of str to mapping of str to float
        ∂a_w/∂p, m/s² per parameter unit.
    method : str
        ``"lyapunov"`` or ``"pem"``.
    routes : mapping of str to str
        How each parameter's matrix derivatives were formed: ``"element"`` or ``"mass"``
        (chain rule through one element's or the masses' coefficients), ``"linear"``
        (re-linearized about the nominal deflections), ``"assemble"`` (re-assembled, the
        equilibrium solved again).
    steps : mapping of str to float
        Central-difference step of each parameter's matrix derivatives, parameter unit.
    model_name : str
    speed : float
        m/s.
    """

    analysis: ClassVar[str] = "sensitivity"
    outputs: tuple[str, ...]
    units: Mapping[str, str]
    parameters: Mapping[str, float]
    rms: Mapping[str, float]
    gradient: Mapping[str, Mapping[str, float]]
    weighted_rms: Mapping[str, float]
    weighted_gradient: Mapping[str, Mapping[str, float]]
    method: str
    routes: Mapping[str, str]
    steps: Mapping[str, float]
    model_name: str
    speed: float
    info: Mapping[str, Any] = field(default_factory=dict)

    def gradient_unit(self, output: str, parameter: str) -> str:
        """Unit of ``gradient[output][parameter]``: output unit per parameter unit."""
        return f"{self.units[output]}/({self.units[parameter]})"

    def elasticity(self, output: str, parameter: str, *, weighted: bool = False) -> float:
        """Normalized sensitivity ``(p / RMS)·∂RMS/∂p`` (dimensionless, % per %)."""
        rms = (self.weighted_rms if weighted else self.rms)[output]
        grad = (self.weighted_gradient if weighted else self.gradient)[output][parameter]
        return float(self.parameters[parameter] * grad / rms) if rms > 0 else 0.0

    def to_xarray(self):
        """Dataset with coordinates ``output``, ``parameter`` (and ``weighted_output``):
        ``rms``, ``gradient`` (output unit per parameter unit, units in ``attrs``) and, with
        PEM, ``weighted_rms`` and ``weighted_gradient``."""
        import xarray as xr

        pars = list(self.parameters)
        outs = list(self.outputs)
        ds = xr.Dataset(
            {
                "rms": ("output", [self.rms[o] for o in outs]),
                "gradient": (
                    ("output", "parameter"),
                    [[self.gradient[o][p] for p in pars] for o in outs],
                ),
            },
            coords={
                "output": outs,
                "parameter": pars,
                "parameter_value": ("parameter", [self.parameters[p] for p in pars]),
                "output_unit": ("output", [self.units[o] for o in outs]),
                "parameter_unit": ("parameter", [self.units[p] for p in pars]),
            },
        )
        ds["rms"].attrs["units"] = "output unit (see output_unit)"
        ds["gradient"].attrs["units"] = "output unit per parameter unit"
        wout = list(self.weighted_rms)
        if wout:
            ds = ds.assign_coords(weighted_output=wout)
            ds["weighted_rms"] = ("weighted_output", [self.weighted_rms[o] for o in wout])
            ds["weighted_rms"].attrs["units"] = "m/s^2"
            ds["weighted_gradient"] = (
                ("weighted_output", "parameter"),
                [[self.weighted_gradient[o][p] for p in pars] for o in wout],
            )
            ds["weighted_gradient"].attrs["units"] = "m/s^2 per parameter unit"
        ds.attrs.update(model=self.model_name, speed_m_s=self.speed, method=self.method)
        return ds

    def to_dataframe(self):
        """One row per (metric, output, parameter): ``metric`` (``"rms"`` or
        ``"weighted_rms"``), the RMS, the gradient with its unit, the elasticity."""
        import pandas as pd

        rows = []
        for metric, vals, grads in (
            ("rms", self.rms, self.gradient),
            ("weighted_rms", self.weighted_rms, self.weighted_gradient),
        ):
            for o in vals:
                for p in self.parameters:
                    rows.append({
                        "metric": metric,
                        "output": o,
                        "parameter": p,
                        "parameter_value": self.parameters[p],
                        "parameter_unit": self.units[p],
                        "value": vals[o],
                        "unit": self.units[o] if metric == "rms" else "m/s^2",
                        "gradient": grads[o][p],
                        "gradient_unit": f"{self.units[o] if metric == 'rms' else 'm/s^2'}"
                        f"/({self.units[p]})",
                        "elasticity [-]": self.elasticity(o, p, weighted=metric != "rms"),
                    })  # fmt: skip
        return pd.DataFrame(rows)

    def summary(self) -> dict[str, Any]:
        """Scalars: RMS, a_w and every gradient (``gradient[output][parameter]``, output unit
        per parameter unit), the parameter values and units."""
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "speed_m_s": self.speed,
            "outputs": list(self.outputs),
            "units": dict(self.units),
            "method": self.method,
            "rms": dict(self.rms),
            "weighted_rms_m_s2": dict(self.weighted_rms),
            "parameters": dict(self.parameters),
            "gradient": {o: dict(g) for o, g in self.gradient.items()},
            "weighted_gradient": {o: dict(g) for o, g in self.weighted_gradient.items()},
        }

    def plot(self, outputs=None, ax=None):
        """Bar plot of the elasticities ``(p/RMS)·∂RMS/∂p`` per parameter (one axes per
        output; the Wk-weighted metric alongside when present), each bar labelled with its
        gradient and unit; returns the figure."""
        from ridelab.optimization._figure import panels

        outputs = check_output_names(self, outputs)
        fig, axes = panels(len(outputs), ax)
        pars = list(self.parameters)
        y = np.arange(len(pars))
        for a, o in zip(axes, outputs, strict=False):
            el = [self.elasticity(o, p) for p in pars]
            hgt = 0.4 if o in self.weighted_rms else 0.8
            bars = a.barh(y, el, height=hgt, label=f"RMS {self.rms[o]:.4g} {self.units[o]}")
            for b, p in zip(bars, pars, strict=True):
                a.annotate(
                    f"{self.gradient[o][p]:.3g} {self.gradient_unit(o, p)}",
                    (b.get_width(), b.get_y() + b.get_height() / 2), fontsize=6,
                    va="center", ha="left" if b.get_width() >= 0 else "right",
                )  # fmt: skip
            if o in self.weighted_rms:
                wel = [self.elasticity(o, p, weighted=True) for p in pars]
                a.barh(y + hgt, wel, height=hgt,
                       label=f"Wk-weighted a_w {self.weighted_rms[o]:.4g} m/s^2")  # fmt: skip
            a.set_yticks(y + (hgt / 2 if o in self.weighted_rms else 0.0))
            a.set_yticklabels([f"{p} [{self.units[p]}]" for p in pars], fontsize=7)
            a.axvline(0.0, color="k", lw=0.5)
            a.set_xlabel(f"(p / RMS)·∂RMS/∂p [-] of {o} [{self.units[o]}]")
            a.set_title(f"{o}: sensitivity ({self.method})", fontsize=9)
            a.legend(fontsize=7)
        fig.suptitle(f"{self.model_name}: RMS sensitivities at {self.speed:g} m/s", fontsize=10)
        return fig


def _weighted_outputs(model: VehicleModel, outputs: Sequence[str]) -> list[int]:
    """Rows of the m/s² acceleration outputs (those with an ISO 2631-1 Wk weighting)."""
    return [
        i
        for i, o in enumerate(outputs)
        if model.output(o).kind == "acceleration" and model.output(o).unit == "m/s^2"
    ]


def _check_outputs(system, outputs) -> tuple[str, ...]:
    if isinstance(outputs, str):
        outputs = [outputs]
    if not isinstance(outputs, Sequence) or len(outputs) == 0:
        raise parameter_error("outputs", outputs, "must be a non-empty sequence of output names")
    names = system.outputs(list(outputs))  # raises UnknownOutputError naming the output
    if len(set(names)) != len(names):
        raise parameter_error("outputs", list(outputs), "names an output twice")
    return tuple(names)


def _lyapunov(sd: SystemDerivatives, road, speed, opts, outputs):
    nom = sd.nominal
    kw = dict(pade_order=opts.pade_order, pade_sections=opts.pade_sections, n_cut=opts.n_cut)
    aug = augmented_system(
        nom.system, road, speed=speed, offsets=nom.offsets, tracks=nom.tracks, **kw
    )
    grad = lyapunov_gradients(aug, nom.Cy, nom.Dy, outputs)

    def moved(plus, minus, h):
        augs = []
        for mat in (plus, minus):
            a = augmented_system(
                mat.system, road, speed=speed, offsets=mat.offsets, tracks=mat.tracks, **kw
            )
            if a.A.shape != aug.A.shape:
                raise ParameterError(
                    "a parameter that moves the wheels changes the number of Padé sections of "
                    "the delay between p - h and p + h; fix options.pade_sections"
                )
            augs.append(a)
        cas = [
            a.output_matrices(m.Cy, m.Dy, list(outputs))
            for a, m in zip(augs, (plus, minus), strict=True)
        ]
        return lyapunov_moved(grad, augs[0], augs[1], cas[0], cas[1], h)

    return [grad], moved, {"pade_sections": aug.pade_sections, "filter": aug.description}


def _pem(sd: SystemDerivatives, road, speed, f, outputs, weighted_rows, moving):
    from ridelab.comfort import weighting

    nom = sd.nominal
    U = road_pseudo_excitations(nom.system, road, f, speed)
    quads = [(quadrature_weights(f), np.arange(len(outputs)))]
    if weighted_rows:
        qw = quadrature_weights(f, weighting("Wk").magnitude, WEIGHTED_BAND_HZ)
        quads.append((qw, np.asarray(weighted_rows)))
    grads = pem_gradients(nom.A, nom.B, nom.Cy, nom.Dy, U, f, quads, moving=moving)

    def moved(plus, minus, h):
        dU = (
            road_pseudo_excitations(plus.system, road, f, speed)
            - road_pseudo_excitations(minus.system, road, f, speed)
        ) / (2.0 * h)
        rows = dU.reshape(-1, dU.shape[-1])
        return [np.einsum("irk,rk->i", g.GU, rows).real for g in grads]

    return grads, moved, {}


def sensitivity(
    model: VehicleModel,
    road: SpectralRoad,
    *,
    speed: float,
    outputs: Sequence[str],
    parameters: Sequence[str],
    method: Literal["lyapunov", "pem", "el"] = "lyapunov",
    f=None,
    options: LyapunovOptions | Mapping[str, Any] | None = None,
) -> Sensitivity:
    """RMS values of random-response outputs and their exact gradients in model parameters.

    Parameters
    ----------
    model : VehicleModel
        The vehicle, linearized about its static equilibrium (as :func:`ridelab.random_response`).
    road : SpectralRoad
        The road (``method="lyapunov"``: an ISO 8608 road with w = 2 or a
        :func:`ridelab.spectral.filtered_iso8608` road).
    speed : float
        Vehicle speed, m/s (> 0).
    outputs : sequence of str
        Output names.
    parameters : sequence of str
        Parameter paths (``"suspension_damper.c1"``, ``"body.mass"`` …), numbers.
    method : {"lyapunov", "pem", "el"}
        ``"lyapunov"``: the RMS over the whole frequency axis of the vehicle + shaping filter +
        Padé delay system, and its gradient by the adjoint Lyapunov equation (one extra solve
        per output). ``"pem"``: the trapezoidal RMS over ``f`` (that of
        :func:`ridelab.random_response` with ``method="pem"``), its gradient by the adjoint of
        the pseudo-excitation sum, and the same for the ISO 2631-1 Wk-weighted RMS of every
        m/s² acceleration output. ``"el"``: :func:`ridelab.equivalent_linearization`'s RMS on
        ``f`` (means included), its gradient through the fixed point (:mod:`.el_sensitivity`).
    f : array_like, optional
        Frequency grid, Hz (required by ``method="pem"`` and ``"el"``).
    options : LyapunovOptions, IterationOptions or dict, optional
        ``"lyapunov"``: its rational approximations; ``"el"``: the fixed point's (tol 1e-12).

    Returns
    -------
    Sensitivity
        ``rms[output]`` (output unit), ``gradient[output][parameter]`` (output unit per
        parameter unit), with PEM ``weighted_rms``/``weighted_gradient`` (m/s², per unit).

    Raises
    ------
    UnknownOutputError, UnknownParameterError
        An output or a parameter path the model does not define.
    ParameterTypeError
        A parameter whose value is not a number (a flag, an unset optional value).
    ParameterError
        Bad speed, method, grid, road; an output with infinite variance on the Lyapunov route
        (white-noise feedthrough, e.g. through tyre damping).
    EquilibriumError
        No stable static equilibrium or an unstable linear system.

    Notes
    -----
    With ``σ²`` the variance, ``∂RMS/∂p = (∂σ²/∂p)/(2 RMS)``. The variance derivative is the
    adjoint formula of :mod:`ridelab.optimization._adjoint`, exact for the given matrices; the
    matrices' own derivatives ``dA/dp`` … are central differences of the assembled matrices
    (exact up to rounding for stiffness and damping coefficients, which enter affinely;
    relative error ~1e-10 for masses, step ``eps^{1/3}·|p|``:
    :mod:`ridelab.optimization._matrices`).

    Examples
    --------
    >>> import ridelab as rl
    >>> car = rl.preset("elantra-quarter-car")
    >>> road = rl.spectral.filtered_iso8608(2.56e-4, n_cut=0.01)
    >>> s = rl.sensitivity(car, road, speed=20.0, outputs=["body_acc"],
    ...                    parameters=["suspension_damper.c1"])
    >>> s.gradient["body_acc"]["suspension_damper.c1"] > 0   # stiff damping hurts comfort here
    True
    """
    check_model(model)
    check_road(road)
    speed = road_speed(speed)
    V.choice("method", method, METHODS)
    if method == "el":
        return _el(model, road, speed, outputs, parameters, f, options)
    if method == "pem":
        if f is None:
            raise parameter_error("f", f, "method='pem' needs a frequency grid f (Hz)")
        f = V.frequency_grid("f", f)
        if options is not None:
            raise parameter_error("options", options, "applies to method='lyapunov' only")
    elif f is not None:
        raise parameter_error("f", "array", "applies to method='pem' only (Lyapunov integrates "
                              "over the whole frequency axis)")  # fmt: skip
    values = parameter_values(model, parameters)
    from ridelab.model.system import assemble

    outputs = _check_outputs(assemble(model, speed=speed), outputs)
    sd = SystemDerivatives(model, speed, outputs)
    check_stable(np.linalg.eigvals(sd.nominal.A), model.name)
    weighted_rows = _weighted_outputs(model, outputs) if method == "pem" else []
    derivs = {p: sd.derivative(p, v) for p, v in values.items()}
    moving = any(d[4] is not None for d in derivs.values())
    if method == "lyapunov":
        grads, moved, info = _lyapunov(sd, road, speed, options_of(LyapunovOptions, options),
                                       outputs)  # fmt: skip
    else:
        grads, moved, info = _pem(sd, road, speed, f, outputs, weighted_rows, moving)
    dvar: list[dict[str, np.ndarray]] = [{} for _ in grads]
    for p, (dA, dB, dCy, dDy, mv, h, _route) in derivs.items():
        idx = [np.arange(len(outputs)), np.asarray(weighted_rows, dtype=np.int64)]
        for k, g in enumerate(grads):
            rows = idx[k]
            dvar[k][p] = g.dvariance(dA, dB, dCy[rows], dDy[rows])
        if mv is not None:
            extra = moved(mv[0], mv[1], h)
            if isinstance(extra, list):  # PEM: one per metric, from the moving inputs
                for k in range(len(grads)):
                    dvar[k][p] = dvar[k][p] + extra[k]
            else:  # Lyapunov: the whole derivative from the augmented systems at p ± h
                dvar[0][p] = extra
    return _result(model, speed, method, outputs, values, grads, dvar, weighted_rows, derivs,
                   info)  # fmt: skip


def _el(model, road, speed, outputs, parameters, f, options) -> Sensitivity:
    """``method="el"``: :func:`ridelab.optimization.el_sensitivity.el_sensitivity`."""
    if f is None:
        raise parameter_error("f", f, "method='el' needs a frequency grid f (Hz)")
    from ridelab.model.system import assemble
    from ridelab.optimization.el_sensitivity import el_sensitivity

    outputs = _check_outputs(assemble(model, speed=speed), outputs)
    fields = el_sensitivity(model, road, speed=speed, outputs=outputs, parameters=parameters,
                            f=V.frequency_grid("f", f), options=options)  # fmt: skip
    return Sensitivity(**fields)


def _rms_and_gradient(names, g: Gradients, dvar: Mapping[str, np.ndarray]):
    rms, grad = {}, {}
    for k, o in enumerate(names):
        r = math.sqrt(max(float(g.variance[k]), 0.0))
        rms[o] = r
        grad[o] = frozen_map({p: (float(d[k]) / (2.0 * r) if r > 0 else 0.0)
                              for p, d in dvar.items()})  # fmt: skip
    return rms, grad


def _result(model, speed, method, outputs, values, grads, dvar, weighted_rows, derivs, info):
    rms, grad = _rms_and_gradient(outputs, grads[0], dvar[0])
    wrms: dict[str, float] = {}
    wgrad: dict = {}
    if len(grads) > 1:
        wrms, wgrad = _rms_and_gradient([outputs[i] for i in weighted_rows], grads[1], dvar[1])
    units = {o: model.output(o).unit for o in outputs}
    units.update({p: parameter_unit(model, p) for p in values})
    return Sensitivity(
        outputs=tuple(outputs),
        units=frozen_map(units),
        parameters=frozen_map(dict(values)),
        rms=frozen_map(rms),
        gradient=frozen_map(grad),
        weighted_rms=frozen_map(wrms),
        weighted_gradient=frozen_map(wgrad),
        method=method,
        routes=frozen_map({p: d[6] for p, d in derivs.items()}),
        steps=frozen_map({p: d[5] for p, d in derivs.items()}),
        model_name=model.name,
        speed=speed,
        info=frozen_map(info),
    )
