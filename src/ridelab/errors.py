"""Exception hierarchy of ridelab.

Every error names the offending thing, its value and the rule it broke, and subclasses the
matching builtin so that ``except ValueError`` keeps working for callers who do not know ridelab.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "RidelabError",
    "ParameterError",
    "ParameterTypeError",
    "UnknownParameterError",
    "UnknownPresetError",
    "UnknownOutputError",
    "ModelError",
    "EquilibriumError",
    "RoadError",
    "IntegrationError",
    "DivergenceError",
    "ConvergenceError",
    "ScenarioError",
    "ControlError",
    "WorkerDiedError",
    "CostError",
    "parameter_error",
    "excerpt",
]


class RidelabError(Exception):
    """Base class of every error raised by ridelab."""


class ParameterError(RidelabError, ValueError):
    """A parameter has a value outside its allowed range."""


class ParameterTypeError(RidelabError, TypeError):
    """A parameter has the wrong type."""


class UnknownParameterError(RidelabError, KeyError):
    """A parameter path does not exist in the model."""

    def __str__(self) -> str:  # KeyError quotes its argument; keep the message readable
        return str(self.args[0]) if self.args else ""


class UnknownPresetError(RidelabError, KeyError):
    """A preset name is not known."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class UnknownOutputError(RidelabError, KeyError):
    """An output name is not defined for the model."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class ModelError(RidelabError, ValueError):
    """The model is inconsistent (unknown body in a port, duplicate names, ...)."""


class EquilibriumError(RidelabError, RuntimeError):
    """The static equilibrium could not be found or is not stable."""


class RoadError(ParameterError):
    """A road description or profile is invalid (a :class:`ParameterError` of a road)."""


class IntegrationError(RidelabError, RuntimeError):
    """Time integration failed.

    The integrators set ``t`` (the time of the failure, s) and ``state`` (each state's value);
    :func:`ridelab.nonlinear.periodic_response` also sets ``period`` (the forcing period).
    """

    # set by the raising code where known (annotations only: no class-level defaults)
    t: float
    state: dict[str, float]
    period: int


class DivergenceError(IntegrationError):
    """The state became non-finite or exploded during a time integration."""


class ConvergenceError(RidelabError, RuntimeError):
    """An iteration (equivalent linearization, continuation, root finding) did not converge."""


class ScenarioError(RidelabError, ValueError):
    """A scenario file is invalid; the message lists every problem with its key path."""


class ControlError(RidelabError, ValueError):
    """A control design cannot be done (no actuator, an unstabilizable plant, a gain the
    model cannot realize)."""


class CostError(ParameterError):
    """A request is refused before it runs: its estimated memory or run time is above the
    limit (:func:`ridelab.guards.check_cost`; the message has the estimate, the limit and how
    to run it anyway). A :class:`ParameterError`: the argument that sets the size is what to
    change."""


def parameter_error(path: str, value: Any, rule: str) -> ParameterError:
    """Build a :class:`ParameterError` with the standard message.

    Parameters
    ----------
    path : str
        Parameter path, e.g. ``"front_suspension.k"``.
    value : Any
        The offending value.
    rule : str
        What was expected, e.g. ``"must be > 0 (N/m)"``.
    """
    return ParameterError(f"{path} = {value!r}: {rule}")


class WorkerDiedError(RidelabError, RuntimeError):
    """A worker process of a local pool died abruptly (killed by a signal such as SIGKILL, or
    by the out-of-memory killer) while it ran a task.

    ``tasks`` holds the indices of the tasks that were running on the pool when it broke (the
    one whose worker died among them); the results already finished are kept."""

    tasks: tuple[int, ...] = ()


def excerpt(value: Any, limit: int = 80) -> str:
    """``repr(value)`` cut to at most ``limit`` characters, ending in "…" where cut (a long
    string is cut before its ``repr`` is built), for messages that quote a value.

    Parameters
    ----------
    value : Any
        The value to quote.
    limit : int
        Most characters of the result.

    Examples
    --------
    >>> excerpt("x" * 1000, limit=10)
    "'xxxxxxxx…"
    """
    if isinstance(value, str | bytes) and len(value) > 2 * limit:
        value = value[: 2 * limit]
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"
