"""Cross-checks of one analysis by another, supplied from outside the analysis.

An analysis never imports another (the layer rule); where a result can be verified by a second
method, the verification is a callable built here — in a composing layer above the analyses,
like the design layers — and handed to the analysis. :func:`monte_carlo_check` verifies an
equivalent linearization by a Monte Carlo ensemble of the nonlinear model on the same road::

    el = rl.equivalent_linearization(car, road, speed=20.0, f=f,
                                     check=rl.crosscheck.monte_carlo_check(n=8))
    el.check["outputs"]["body_acc_front"]["inside"]

Recipe for a new cross-check: a frozen dataclass holding its options whose ``__call__`` takes
the keywords the analysis documents for ``check=`` and returns a JSON-safe dict.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ridelab import validation as V

__all__ = ["MonteCarloCheck", "monte_carlo_check"]


@dataclass(frozen=True)
class MonteCarloCheck:
    """A Monte Carlo verification of an equivalent-linear (or linear) random response.

    Attributes
    ----------
    n : int
        Realizations of the road.
    duration : float
        Seconds of each run.
    dt : float or None
        Step, s; None resolves the fastest mode (at most 1 ms, a whole fraction of it).
    seed : int
        Seed of the road realizations.
    """

    n: int = 8
    duration: float = 60.0
    dt: float | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        V.integer("n", self.n, 2)
        V.real("duration", self.duration, "s", "positive")
        if self.dt is not None:
            V.real("dt", self.dt, "s", "positive")
        V.integer("seed", self.seed, 0)

    def __call__(self, *, model, road, speed: float, response, coherence=None,
                 system) -> dict[str, Any]:  # fmt: skip
        """Run the ensemble and compare each output of ``response`` with it.

        Parameters
        ----------
        model : VehicleModel
            The nonlinear model.
        road : SpectralRoad
            The road the response was computed for.
        speed : float
            m/s.
        response : RandomResponse
            The result to verify (``outputs``, ``rms``, ``mean``, ``std``).
        coherence : float or callable, optional
            Left/right track coherence.
        system : AssembledSystem
            The model assembled at ``speed`` (for the step).

        Returns
        -------
        dict
            ``n``, ``failed``, ``duration_s``, ``dt_s``, ``confidence`` and per output the
            response's and the ensemble's mean, std and RMS, the RMS interval, the relative RMS
            difference and whether the interval holds the response's RMS.
        """
        from ridelab.timedomain import monte_carlo

        dt = self.dt
        if dt is None:  # a step resolving the fastest mode, on a grid of whole milliseconds
            dt = min(1e-3, 1.0 / (10.0 * max(system.highest_rate(), 1.0)))
            dt = 1e-3 / np.ceil(1e-3 / dt)
        mc = monte_carlo(model, road, speed=speed, n=self.n, duration=self.duration, dt=dt,
                         seed=self.seed, outputs=list(response.outputs), coherence=coherence,
                         raise_on_failure=False, psd_outputs=[])  # fmt: skip
        out = {}
        for o in response.outputs:
            lo, hi = mc.rms_ci[o]
            rms = response.rms[o]
            out[o] = {
                "el_rms": rms, "mc_rms": mc.rms[o], "mc_rms_ci": [lo, hi],
                "el_mean": response.mean[o], "mc_mean": mc.mean[o],
                "el_std": response.std[o], "mc_std": mc.std[o],
                "rms_rel_diff": rms / mc.rms[o] - 1 if mc.rms[o] > 0 else 0.0,
                "inside": bool(lo <= rms <= hi),
            }  # fmt: skip
        return {"n": mc.n, "failed": mc.failed, "duration_s": mc.duration, "dt_s": mc.dt,
                "confidence": mc.confidence, "outputs": out}  # fmt: skip


def monte_carlo_check(n: int = 8, *, duration: float = 60.0, dt: float | None = None,
                      seed: int = 0) -> MonteCarloCheck:  # fmt: skip
    """A :class:`MonteCarloCheck` for ``equivalent_linearization(..., check=)``.

    Parameters
    ----------
    n : int
        Realizations (>= 2).
    duration : float
        Seconds of each run.
    dt : float, optional
        Step, s (default: resolving the fastest mode, at most 1 ms).
    seed : int
        Seed of the road realizations.
    """
    return MonteCarloCheck(n=n, duration=duration, dt=dt, seed=seed)
