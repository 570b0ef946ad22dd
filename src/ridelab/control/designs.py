"""The design vocabulary of :func:`ridelab.control.tradeoff`: passive, active and semi-active.

Each design family expands to a list of *points* (one vehicle configuration each):

- :class:`Passive` — the model's own (open-loop) elements with parameters swept, e.g. the
  damping ``{"suspension_damper.c1": [500, 1000, 2000]}``; linear, evaluated exactly;
- :class:`Active` — LQR state feedback of the model's actuators
  (:func:`ridelab.control.lqr`) for each set of output weights; linear, evaluated exactly;
- :class:`SemiActive` — the clipped-optimal realization of the same LQR designs
  (:meth:`StateFeedback.clipped <ridelab.control.StateFeedback.clipped>`); nonlinear,
  evaluated by Monte Carlo (its element force reads sensor ports beyond the element's own
  deflection and velocity, so the Gaussian equivalent linearization, which linearizes each
  element in its own ``δ, δ̇``, does not apply).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

from ridelab.errors import ParameterTypeError, parameter_error

__all__ = ["Passive", "Active", "SemiActive", "Design", "DESIGN_KINDS"]

#: the design kinds, in the order of the plot legend
DESIGN_KINDS = ("passive", "active", "semi-active")


def _finite(name: str, value: Any, rule: str = "finite") -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise parameter_error(name, value, "must be a number") from None
    if not math.isfinite(v) or isinstance(value, bool):
        raise parameter_error(name, value, f"must be {rule}")
    return v


def _sweep(name: str, values: Mapping[str, Sequence[float]] | None) -> tuple[dict[str, float], ...]:
    """The points of a zipped parameter sweep (every path the same number of values)."""
    if values is None:
        return ({},)
    if not isinstance(values, Mapping) or not values:
        raise parameter_error(name, values, "must be a non-empty mapping of parameter path to "
                              "a sequence of values")  # fmt: skip
    lengths = {}
    cols: dict[str, list[float]] = {}
    for path, seq in values.items():
        if not isinstance(path, str):
            raise parameter_error(f"{name} key", path, "must be a parameter path (str)")
        seq = [seq] if isinstance(seq, int | float) else list(seq)
        if not seq:
            raise parameter_error(f"{name}[{path!r}]", seq, "must hold at least one value")
        cols[path] = [_finite(f"{name}[{path!r}]", v) for v in seq]
        lengths[path] = len(seq)
    if len(set(lengths.values())) != 1:
        raise parameter_error(name, lengths, "every path must have the same number of values "
                              "(the paths are swept together)")  # fmt: skip
    n = next(iter(lengths.values()))
    return tuple({p: cols[p][i] for p in cols} for i in range(n))


def _weight_list(name: str, weights) -> tuple[dict[str, float], ...]:
    if isinstance(weights, Mapping):
        weights = [weights]
    if isinstance(weights, str) or not isinstance(weights, Sequence) or not weights:
        raise parameter_error(name, weights, "must be a non-empty sequence of mappings of "
                              "output name to weight (1/unit^2)")  # fmt: skip
    out = []
    for i, w in enumerate(weights):
        if not isinstance(w, Mapping) or not w:
            raise parameter_error(f"{name}[{i}]", w, "must be a non-empty mapping of output "
                                  "name to weight")  # fmt: skip
        out.append({str(k): _finite(f"{name}[{i}][{k!r}]", v) for k, v in w.items()})
    return tuple(out)


def _force_weight_list(force_weights, n: int) -> tuple[Any, ...]:
    """One force weight (a number or a mapping, checked by the LQR) per weight set."""
    if isinstance(force_weights, Sequence) and not isinstance(force_weights, str):
        if len(force_weights) != n:
            raise parameter_error(
                "force_weights",
                force_weights,
                f"a sequence must have one entry per weight set ({n})",
            )
        return tuple(force_weights)
    return (force_weights,) * n


@dataclass(frozen=True)
class Passive:
    """Passive designs: the model's elements with parameters swept together.

    Parameters
    ----------
    damping : mapping of str to sequence of float, optional
        Parameter path → values (SI units of the parameter, N·s/m for a damping), one design
        per index; several paths are swept together (same length). Any parameter path of
        the model works (a stiffness too); None is the model as it is (one design).
    label : str
        Name prefix of the designs in the result.
    """

    damping: Mapping[str, Sequence[float]] | None = None
    label: str = "passive"
    kind: ClassVar[str] = "passive"

    def __post_init__(self) -> None:
        object.__setattr__(self, "_points", _sweep("damping", self.damping))

    def points(self) -> tuple[dict[str, float], ...]:
        """The parameter values of each design (path → value)."""
        return self._points  # type: ignore[attr-defined]

    def labels(self) -> list[str]:
        """The name of each design, e.g. ``"passive[suspension_damper.c1=1500]"``."""
        return [
            f"{self.label}[{', '.join(f'{k}={v:g}' for k, v in p.items())}]" if p else self.label
            for p in self.points()
        ]


@dataclass(frozen=True)
class Active:
    """Active designs: LQR state feedback of the model's actuators, one per weight set.

    Parameters
    ----------
    weights : sequence of mapping of str to float
        Output weights of each design (1/unit², as :func:`ridelab.control.lqr`), e.g.
        ``[{"body_acc": 1, "sws": q} for q in (1e2, 1e3, 1e4)]``.
    force_weights : float, mapping, or a sequence of them (one per weight set)
        Actuator force weights, 1/N² (as :func:`ridelab.control.lqr`).
    label : str
        Name prefix of the designs in the result.
    """

    weights: Sequence[Mapping[str, float]]
    force_weights: Any = 1e-7
    label: str = "active"
    kind: ClassVar[str] = "active"

    def __post_init__(self) -> None:
        w = _weight_list("weights", self.weights)
        object.__setattr__(self, "weights", w)
        object.__setattr__(self, "force_weights", _force_weight_list(self.force_weights, len(w)))

    def points(self) -> tuple[dict[str, float], ...]:
        """The output weights of each design."""
        return self.weights  # type: ignore[return-value]

    def labels(self) -> list[str]:
        """The name of each design, e.g. ``"active[body_acc=1, sws=1e+04]"``."""
        return [f"{self.label}[{', '.join(f'{k}={v:g}' for k, v in w.items())}]"
                for w in self.points()]  # fmt: skip


@dataclass(frozen=True)
class SemiActive:
    """Semi-active designs: clipped-optimal dampers realizing LQR designs (Karnopp).

    Each weight set gives an LQR gain on the model's actuators; the actuators are then
    replaced by variable dampers (:meth:`StateFeedback.clipped
    <ridelab.control.StateFeedback.clipped>`) delivering that force where it dissipates,
    within ``[c_min, c_max]``. Nonlinear: evaluated by Monte Carlo (module docstring).

    Parameters
    ----------
    weights, force_weights
        As :class:`Active`.
    c_min, c_max : float
        Damping range of the variable dampers, N·s/m (0 <= c_min <= c_max).
    passive : mapping of str to float, optional
        Parameters set before the dampers are added, e.g. ``{"suspension_damper.c1": 0.0}``
        where the variable damper replaces the passive one.
    n : int
        Monte Carlo realizations (>= 2).
    duration, dt : float
        Length of each realization and its step, s.
    seed : int
        Root seed of the realizations.
    confidence : float
        Level of the reported confidence intervals, in (0, 1).
    label : str
        Name prefix of the designs in the result.
    """

    weights: Sequence[Mapping[str, float]]
    c_min: float
    c_max: float
    force_weights: Any = 1e-7
    passive: Mapping[str, float] | None = None
    n: int = 16
    duration: float = 16.0
    dt: float = 1e-3
    seed: int = 0
    confidence: float = 0.95
    label: str = "semi-active"
    kind: ClassVar[str] = "semi-active"

    def __post_init__(self) -> None:
        w = _weight_list("weights", self.weights)
        object.__setattr__(self, "weights", w)
        object.__setattr__(self, "force_weights", _force_weight_list(self.force_weights, len(w)))
        lo = _finite("c_min", self.c_min, "finite and >= 0 (N*s/m)")
        hi = _finite("c_max", self.c_max, "finite and >= c_min (N*s/m)")
        if lo < 0 or hi < lo:
            raise parameter_error("c_min, c_max", (self.c_min, self.c_max),
                                  "must satisfy 0 <= c_min <= c_max (N*s/m)")  # fmt: skip
        passive = {} if self.passive is None else dict(self.passive)
        object.__setattr__(self, "passive", {k: _finite(f"passive[{k!r}]", v)
                                             for k, v in passive.items()})  # fmt: skip
        if isinstance(self.n, bool) or not isinstance(self.n, int) or self.n < 2:
            raise parameter_error("n", self.n, "must be an integer >= 2 (realizations)")
        for name in ("duration", "dt"):
            if _finite(name, getattr(self, name), "finite and > 0 (s)") <= 0:
                raise parameter_error(name, getattr(self, name), "must be > 0 (s)")
        if not 0 < _finite("confidence", self.confidence) < 1:
            raise parameter_error("confidence", self.confidence, "must lie in (0, 1)")

    def points(self) -> tuple[dict[str, float], ...]:
        """The output weights of each design."""
        return self.weights  # type: ignore[return-value]

    def labels(self) -> list[str]:
        """The name of each design."""
        return [f"{self.label}[{', '.join(f'{k}={v:g}' for k, v in w.items())}]"
                for w in self.points()]  # fmt: skip


Design = Passive | Active | SemiActive


def check_designs(designs) -> tuple[Design, ...]:
    """``designs`` as a tuple of design families (one family or a sequence of them)."""
    if isinstance(designs, Passive | Active | SemiActive):
        designs = [designs]
    if isinstance(designs, str) or not isinstance(designs, Sequence) or not designs:
        raise ParameterTypeError(
            f"designs = {designs!r}: expected a non-empty sequence of rl.control.Passive, "
            "Active or SemiActive"
        )
    for i, d in enumerate(designs):
        if not isinstance(d, Passive | Active | SemiActive):
            raise ParameterTypeError(
                f"designs[{i}] = {d!r} ({type(d).__name__}): expected rl.control.Passive, "
                "Active or SemiActive"
            )
    return tuple(designs)
