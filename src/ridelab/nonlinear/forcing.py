"""Periodic excitations of the nonlinear analyses: a harmonic road at every wheel or a
harmonic force at a port, sampled over one period for the compiled primitives (RK4 nodes) and
for harmonic balance (a uniform time grid).

A harmonic road is ``r_j(t) = A·sin(2πf·(t − τ_j) + φ)`` under wheel ``j``, with the wheel's
delay ``τ_j = x_j / speed`` behind the first wheel (0 at standstill: every wheel in phase, as on
a shaker rig). A harmonic force is ``F(t) = F₀·sin(2πft + φ)`` acting at a port (positive
upwards), i.e. the generalized force ``g_port·F(t)`` on the DOFs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ridelab import validation as V
from ridelab.errors import ModelError, ParameterTypeError
from ridelab.model.assembly import resolve_port
from ridelab.model.ports import Port

__all__ = ["HarmonicRoad", "HarmonicForce", "Excitation", "excitation_of", "period_samples",
           "time_samples"]  # fmt: skip


@dataclass(frozen=True)
class HarmonicRoad:
    """Harmonic road elevation ``A·sin(2πf(t − τ_j) + phase)`` under every wheel.

    Parameters
    ----------
    amplitude : float
        Road amplitude A, m (>= 0).
    phase : float
        Phase at the first wheel, rad.
    """

    amplitude: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude", V.real("amplitude", self.amplitude, "m",
                                                     "nonnegative"))  # fmt: skip
        object.__setattr__(self, "phase", V.real("phase", self.phase, "rad"))

    def describe(self) -> str:
        """One line for results and reports."""
        return f"harmonic road A = {self.amplitude:g} m, phase {self.phase:g} rad at every wheel"


@dataclass(frozen=True)
class HarmonicForce:
    """Harmonic force ``amplitude_n·sin(2πft + phase)`` at a port (positive upwards) — a
    shaker test, a wheel imbalance, or the forcing of the classic forced oscillators.

    Parameters
    ----------
    port : Port
        Where the force acts (``rl.model.at("body")``); it must not involve road inputs.
    amplitude_n : float
        Force amplitude, N (>= 0).
    phase : float
        Phase, rad.
    """

    port: Port
    amplitude_n: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.port, Port):
            raise ParameterTypeError(
                f"port = {V.short(self.port)!r} ({type(self.port).__name__}): expected a "
                "ridelab Port (rl.model.at('body'))"
            )
        object.__setattr__(self, "amplitude_n", V.real("amplitude_n", self.amplitude_n, "N",
                                                       "nonnegative"))  # fmt: skip
        object.__setattr__(self, "phase", V.real("phase", self.phase, "rad"))

    def describe(self) -> str:
        """One line for results and reports."""
        return f"harmonic force {self.amplitude_n:g} N at {self.port}, phase {self.phase:g} rad"


Excitation = HarmonicRoad | HarmonicForce


def excitation_of(excitation, amplitude) -> Excitation:
    """The excitation of an analysis: ``excitation`` if given, else a harmonic road of
    ``amplitude`` (m)."""
    if excitation is None:
        if amplitude is None:
            raise ParameterTypeError(
                "amplitude = None: give a road amplitude (m) or excitation=rl.HarmonicForce(...)"
            )
        return HarmonicRoad(amplitude)
    if not isinstance(excitation, HarmonicRoad | HarmonicForce):
        raise ParameterTypeError(
            f"excitation = {V.short(excitation)!r} ({type(excitation).__name__}): expected "
            "rl.HarmonicRoad or rl.HarmonicForce"
        )
    return excitation


def _force_vector(system, force: HarmonicForce) -> np.ndarray:
    g, h = resolve_port(system.model, force.port)
    if np.any(h):
        raise ModelError(f"HarmonicForce port {force.port}: must not involve road inputs")
    return g


def time_samples(system, excitation: Excitation, frequency_hz: float, t: np.ndarray):
    """Road elevation (m), rate (m/s) and generalized load (N, N·m) at times ``t`` (s).

    Returns
    -------
    R, RD : ndarray, shape (n_t, n_road)
    LOAD : ndarray, shape (n_t, n_dof)
    """
    w = 2 * np.pi * frequency_hz
    t = np.asarray(t, float)
    R = np.zeros((t.size, system.n_road))
    RD = np.zeros_like(R)
    LOAD = np.zeros((t.size, system.n_dof))
    if isinstance(excitation, HarmonicRoad):
        arg = w * (t[:, None] - system.delays[None, :]) + excitation.phase
        R[:] = excitation.amplitude * np.sin(arg)
        RD[:] = excitation.amplitude * w * np.cos(arg)
    else:
        g = _force_vector(system, excitation)
        LOAD[:] = excitation.amplitude_n * np.sin(w * t + excitation.phase)[:, None] * g
    return R, RD, LOAD


def period_samples(system, excitation: Excitation, frequency_hz: float, steps: int):
    """The forcing at the RK4 nodes ``t = j·T/(2·steps)``, ``j = 0 … 2·steps``, of one period
    ``T = 1/f`` (what :meth:`ridelab.kernels.Kernel.periodic` reads): ``(R, RD, LOAD)``."""
    T = 1.0 / frequency_hz
    j = np.arange(2 * steps + 1)
    t = j * (T / (2 * steps))
    t[-1] = T  # the node at the period end is exactly T
    return time_samples(system, excitation, frequency_hz, t)
