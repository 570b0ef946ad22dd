"""Linear analyses about a reference state (the static equilibrium or the origin): modes and
frequency responses, each from the linear system of ``rl.assemble(model, reference=about)``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np

from ridelab import validation as V
from ridelab.errors import EquilibriumError
from ridelab.model.system import LinearSystem, assemble, check_model
from ridelab.model.vehicle import VehicleModel
from ridelab.results.linear import FrequencyResponse, ModesResult

__all__ = ["modes", "frequency_response", "frf_matrices"]


def _linear(model, speed, about) -> LinearSystem:
    check_model(model)
    speed = V.real("speed", speed, "m/s", "nonnegative")
    V.choice("about", about, ("equilibrium", "origin"))
    return assemble(model, speed=speed, reference=about).linear()


def _unit_max(v: np.ndarray) -> np.ndarray:
    idx = np.argmax(np.abs(v), axis=0)
    return v / v[idx, np.arange(v.shape[1])]


def modes(
    model: VehicleModel,
    *,
    speed: float = 0.0,
    about: Literal["equilibrium", "origin"] = "equilibrium",
) -> ModesResult:
    """Natural frequencies, damping ratios and mode shapes.

    Parameters
    ----------
    model : VehicleModel
        The model.
    speed : float
        Vehicle speed, m/s (speed-dependent tyres).
    about : {"equilibrium", "origin"}
        ``"equilibrium"`` (default): tangent about the static equilibrium under gravity, so
        polynomial springs contribute ``k1 + 2 k2 δs + 3 k3 δs²``; ``"origin"``: the linear part
        about zero deflection without gravity (how papers quote natural frequencies).

    Returns
    -------
    ModesResult
        Undamped frequencies (Hz) from ``(K, M)``, damped frequencies and damping ratios from
        the eigenvalues of the first-order system, shapes labelled by DOF.

    Examples
    --------
    >>> import ridelab as rl
    >>> m = rl.modes(rl.preset("bifurcation-quarter-car"), about="origin")
    >>> [round(float(x), 4) for x in m.frequencies_hz]
    [4.0132, 25.2471]
    """
    from scipy.linalg import eig, eigh

    sys = _linear(model, speed, about)
    speed = sys.speed
    w2, phi = eigh(sys.K, sys.M)
    if np.any(w2 < -1e-9 * np.max(np.abs(w2))):
        raise EquilibriumError(
            f"model {model.name!r}: the stiffness matrix about the {about} is not positive "
            f"semi-definite (eigenvalue {w2.min():.4g}); the reference state is unstable"
        )
    freqs = np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)
    A, _ = sys.state_space()
    lam, vec = eig(A)
    n = sys.n_dof
    osc = lam.imag > 1e-9 * np.maximum(np.abs(lam), 1.0)
    real = np.abs(lam.imag) <= 1e-9 * np.maximum(np.abs(lam), 1.0)
    lo, vo = lam[osc], vec[:n, osc]
    order = np.argsort(np.abs(lo))
    lo, vo = lo[order], vo[:, order]
    return ModesResult(
        frequencies_hz=freqs,
        shapes=_unit_max(phi),
        natural_frequencies_hz=np.abs(lo) / (2 * np.pi),
        damped_frequencies_hz=lo.imag / (2 * np.pi),
        damping_ratios=-lo.real / np.abs(lo),
        damped_shapes=_unit_max(vo) if vo.size else vo,
        real_eigenvalues=np.sort(lam[real].real),
        dof_names=sys.dof_names,
        about=about,
        speed=speed,
        model_name=model.name,
        static_tyre_loads=dict(sys.equilibrium.tyre_loads) if sys.equilibrium else {},
    )


def frf_matrices(sys: LinearSystem, f: np.ndarray, outputs: Sequence[str]) -> np.ndarray:
    """FRFs ``H[f, output, input]`` of a linear system, solved batched over frequency.

    ``H(ω) = Cy (iωI − A)⁻¹ B U(ω) + Dy U(ω)`` with ``U = [I; iω I]`` (road displacement and
    its rate).

    Parameters
    ----------
    sys : LinearSystem
        The linear system.
    f : ndarray
        Frequencies, Hz.
    outputs : sequence of str
        Output names of the system's model.

    Returns
    -------
    ndarray, shape (n_f, n_outputs, n_inputs)
        Complex ``H[f, output, input]`` in output units per metre of road elevation.
    """
    A, B = sys.state_space()
    Cy, Dy = sys.output_matrices(outputs)
    nr = sys.n_inputs
    w = 2 * np.pi * np.asarray(f, float)
    U = np.concatenate(
        [np.broadcast_to(np.eye(nr), (len(w), nr, nr)), 1j * w[:, None, None] * np.eye(nr)],
        axis=1,
    )
    ns = A.shape[0]
    lhs = 1j * w[:, None, None] * np.eye(ns) - A
    X = np.linalg.solve(lhs, B @ U)
    return Cy @ X + Dy @ U


def frequency_response(
    model: VehicleModel,
    f,
    outputs: Sequence[str] | None = None,
    *,
    speed: float = 0.0,
    about: Literal["equilibrium", "origin"] = "equilibrium",
) -> FrequencyResponse:
    """Complex FRFs from each road input to named outputs, batched over frequency.

    Parameters
    ----------
    model : VehicleModel
        The model, linearized about its static equilibrium (or the origin).
    f : array_like
        Frequencies, Hz, strictly increasing, >= 0.
    outputs : sequence of str, optional
        Output names; default all outputs of the model except absolute contact forces.
    speed : float
        Vehicle speed, m/s (speed-dependent tyres; the FRFs carry no wheelbase delay).
    about : {"equilibrium", "origin"}
        Linearization point, as in :func:`modes`.

    Returns
    -------
    FrequencyResponse
        ``H[f, output, input]`` in output units per metre of road elevation.
    """
    f = V.frequency_grid("f", f, min_points=1)
    sys = _linear(model, speed, about)
    if outputs is None:
        outputs = [o.name for o in model.outputs if o.kind != "contact_force"]
    elif isinstance(outputs, str):
        outputs = [outputs]
    outputs = list(outputs)
    for o in outputs:
        model.output(o)  # raises UnknownOutputError with the available names
    H = frf_matrices(sys, f, outputs)
    return FrequencyResponse(
        f=f,
        H=H,
        outputs=tuple(outputs),
        inputs=tuple(r.name for r in model.road_inputs),
        units={o: model.output(o).unit for o in outputs},
        model_name=model.name,
    )
