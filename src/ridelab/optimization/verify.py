"""Monte Carlo verification of an optimum: :func:`verify_optimum` (``Optimum.verify``).

The optimal model (:attr:`Optimum.model <ridelab.optimization.Optimum.model>`) runs
:func:`ridelab.monte_carlo` on the optimization's road and speed; each metric of the
optimization (the objective and the constraints) is reported with the ensemble's confidence
interval of its RMS beside the value the optimization predicted for it (Lyapunov or PEM on
the linearized model). Metrics:

- an output's RMS: the ensemble RMS and its Student interval (``MonteCarloResult.rms_ci``);
- ``"ratio:<output>"``: the same divided by the tyre's static load;
- ``"weighted:<output>"``: the ensemble a_w without an interval (:func:`ridelab.monte_carlo`
  gives none for it): ``contains`` is None.

The prediction of a linear model is exact for the ensemble up to the road synthesis's band
(``n_min``–``n_max`` of the road; a Lyapunov prediction integrates the whole axis), the
integrator's step ``dt`` and the discarded transient; for a nonlinear model it is the
linearization's.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterError
from ridelab.results.base import Result, frozen_map

__all__ = ["Verification", "verify_optimum"]

#: the metric prefixes of :mod:`ridelab.optimization.optimum` (not imported: it imports this
#: module's function lazily, and the layer has no import circles)
WEIGHTED_PREFIX = "weighted:"
RATIO_PREFIX = "ratio:"


@dataclass(frozen=True, eq=False)
class Verification(Result):
    """Monte Carlo intervals of an optimum's metrics beside their predictions.

    Attributes
    ----------
    outputs : tuple of str
        The metrics (objective first); ``units`` their units.
    predicted : mapping of str to float
        The optimization's value of each metric, metric unit.
    monte_carlo : mapping of str to float
        The ensemble's value, metric unit.
    interval : mapping of str to (float, float) or None
        The ensemble's confidence interval (None for weighted metrics), metric unit.
    contains : mapping of str to bool or None
        Whether the interval contains the prediction.
    confidence : float
        Level of the intervals.
    n, duration, dt, seed
        The ensemble: realizations, run length (s), step (s), root seed.
    result : MonteCarloResult
        The ensemble itself (repr hidden).
    """

    analysis: ClassVar[str] = "verify"
    outputs: tuple[str, ...]
    units: Mapping[str, str]
    predicted: Mapping[str, float]
    monte_carlo: Mapping[str, float]
    interval: Mapping[str, tuple[float, float] | None]
    contains: Mapping[str, bool | None]
    confidence: float
    n: int
    duration: float
    dt: float
    seed: Any
    result: Any = field(repr=False)
    model_name: str = ""
    speed: float = 0.0

    @property
    def verified(self) -> bool:
        """True when every interval given contains its prediction."""
        return all(c for c in self.contains.values() if c is not None)

    def to_xarray(self):
        """A Dataset over ``metric``: predicted, Monte Carlo value and interval bounds."""
        import xarray as xr

        names = list(self.outputs)
        bounds = [self.interval[m] or (np.nan, np.nan) for m in names]
        lo = [b[0] for b in bounds]
        hi = [b[1] for b in bounds]
        ds = xr.Dataset(
            {
                "predicted": ("metric", [self.predicted[m] for m in names]),
                "monte_carlo": ("metric", [self.monte_carlo[m] for m in names]),
                "lo": ("metric", lo),
                "hi": ("metric", hi),
            },
            coords={"metric": names,
                    "unit": ("metric", [self.units[m] for m in names])},
        )
        for v in ds.data_vars:  # metrics of different units: no single CF unit
            ds[v].attrs["units_description"] = "each metric's own (coordinate unit)"
        ds.attrs.update(model=self.model_name, speed_m_s=self.speed, n=self.n,
                        confidence=self.confidence)  # fmt: skip
        return ds

    def summary(self) -> dict[str, Any]:
        """Predictions, ensemble values and intervals per metric; the ensemble's settings."""
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "speed_m_s": self.speed,
            "outputs": list(self.outputs),
            "units": dict(self.units),
            "predicted": dict(self.predicted),
            "monte_carlo": dict(self.monte_carlo),
            "rms_ci": {
                k: (None if v is None else [float(v[0]), float(v[1])])
                for k, v in self.interval.items()
            },  # fmt: skip
            "contains": dict(self.contains),
            "confidence": self.confidence,
            "n": self.n,
            "duration_s": self.duration,
            "verified": self.verified,
        }

    def plot(self, outputs=None, ax=None):
        """Each metric: the interval as an error bar, the prediction as a marker."""
        from ridelab.optimization._figure import panels
        from ridelab.results.base import check_output_names

        names = check_output_names(self, outputs)
        fig, axes = panels(len(names), ax)
        for a, m in zip(axes, names, strict=False):
            iv = self.interval[m]
            mc = self.monte_carlo[m]
            if iv is not None:
                a.errorbar([0], [mc], yerr=[[mc - iv[0]], [iv[1] - mc]], fmt="o", capsize=4,
                           label=f"Monte Carlo ({100 * self.confidence:.0f} %)")  # fmt: skip
            else:
                a.plot([0], [mc], "o", label=f"Monte Carlo n={self.n}")
            a.plot([0.2], [self.predicted[m]], "s", label="predicted")
            a.set_xlim(-0.5, 0.7)
            a.set_xticks([])
            a.set_ylabel(f"{m} [{self.units[m]}]")
            a.legend(fontsize=7)
        return fig


def verify_optimum(opt, *, n: int = 16, duration: float = 60.0, dt: float = 1e-3, seed=0,
                   confidence: float = 0.99, case: int = 0,
                   **monte_carlo_kw) -> Verification:  # fmt: skip
    """Monte Carlo of an :class:`~ridelab.optimization.Optimum`'s model (module docstring).

    Parameters
    ----------
    opt : Optimum
        The optimization result (it keeps its road).
    n : int
        Realizations (>= 2).
    duration, dt : float
        Run length and RK4 step, s.
    seed : int or None
        Root seed of :func:`ridelab.monte_carlo`.
    confidence : float
        Level of the intervals, in (0, 1).
    case : int
        The case (road and speed) of a weighted-set optimization to verify; its metrics'
        predictions are that case's values at the optimum (``Optimum.case_values``).
    **monte_carlo_kw
        Further keywords of :func:`ridelab.monte_carlo` (``discard``, ``dx``, ``integrator`` …).

    Returns
    -------
    Verification

    Raises
    ------
    ParameterError
        An optimum without its road; bad ensemble settings (as :func:`ridelab.monte_carlo`).
    """
    from ridelab.timedomain.ensemble import monte_carlo

    cases = tuple(getattr(opt, "cases", ()))
    if cases:
        k = V.integer("case", case, 0, len(cases) - 1)
        road, speed = cases[k].road, cases[k].speed
        metrics = list(opt.metrics)
        predicted = {m: float(opt.case_values[k][m]) for m in metrics}
    else:
        road, speed = opt.road, opt.speed
        metrics = list(opt.outputs)
        predicted = {m: (opt.objective if m == opt.objective_name else float(opt.constraints[m]))
                     for m in metrics}  # fmt: skip
    if road is None:
        raise ParameterError("verify: this Optimum does not keep its road; run "
                             "rl.monte_carlo(opt.model, road, ...) yourself")  # fmt: skip
    if not float(getattr(road, "n_min", 1.0)) > 0.0:
        raise ParameterError(f"verify: road n_min = {road.n_min!r} m⁻¹: a realization needs "
                             "a band-limited road (n_min > 0); optimize on e.g. "
                             "rl.road.iso8608('C', n_min=0.01) to verify")  # fmt: skip
    n = V.integer("n", n, 2)
    plain = sorted({m.split(":", 1)[1] if ":" in m else m for m in metrics})
    mc = monte_carlo(opt.model, road, speed=speed, n=n, duration=duration, dt=dt,
                     seed=seed, outputs=plain, psd_outputs=[], confidence=confidence,
                     **monte_carlo_kw)  # fmt: skip
    value: dict[str, float] = {}
    interval: dict[str, tuple[float, float] | None] = {}
    for m in metrics:
        if m.startswith(WEIGHTED_PREFIX):
            value[m] = float(mc.weighted_rms[m[len(WEIGHTED_PREFIX) :]])
            interval[m] = None
        elif m.startswith(RATIO_PREFIX):
            from ridelab.model.equilibrium import static_equilibrium

            o = m[len(RATIO_PREFIX) :]
            element = opt.model.output(o).element
            load = float(static_equilibrium(opt.model, speed=speed).tyre_loads[element])
            value[m] = float(mc.rms[o]) / load
            lo, hi = mc.rms_ci[o]
            interval[m] = (float(lo) / load, float(hi) / load)
        else:
            value[m] = float(mc.rms[m])
            lo, hi = mc.rms_ci[m]
            interval[m] = (float(lo), float(hi))
    contains = {m: (None if interval[m] is None
                    else bool(interval[m][0] <= predicted[m] <= interval[m][1]))  # type: ignore[index]
                for m in metrics}  # fmt: skip
    return Verification(
        outputs=tuple(metrics),
        units=frozen_map({m: opt.units[m] for m in metrics}),
        predicted=frozen_map(predicted),
        monte_carlo=frozen_map(value),
        interval=frozen_map(interval),
        contains=frozen_map(contains),
        confidence=float(confidence),
        n=n,
        duration=float(duration),
        dt=float(dt),
        seed=seed,
        result=mc,
        model_name=opt.model_name,
        speed=float(speed),
    )
