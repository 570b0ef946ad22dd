"""Option objects shared by the library and the scenario files.

One definition is both the Python argument and the TOML table: a :class:`FrequencyGrid` is what
``rl.random_response(..., f=FrequencyGrid(...))`` takes and what the ``[random]`` table of a
scenario holds (the scenario tables derive from these classes, so their defaults, ranges and
descriptions are the library's). They validate themselves with pydantic: a bad value raises
:class:`pydantic.ValidationError` (a ``ValueError``) naming the field, its value and the rule;
inside a scenario the problems are reported with their key paths.

Every analysis takes its numerical settings as ``options=`` — an option object, or a dict of
the fields that change in its default (:func:`options_of`; a bad field then raises the
library's own :class:`~ridelab.errors.ParameterError` or
:class:`~ridelab.errors.ParameterTypeError`) — and refuses a keyword that moved into the object
with its new home (:func:`moved_keywords`): :class:`IterationOptions` for
``rl.equivalent_linearization``, :class:`LyapunovOptions` for ``rl.random_response(...,
method="lyapunov")``, :class:`PeriodicOptions` for ``rl.periodic_response``,
``rl.sweep_response``, ``rl.nonlinear.regime_map``, ``rl.basins`` and
``rl.nonlinear.lyapunov_spectrum``; ``rl.nonlinear.HBOptions``, ``ContinuationOptions`` and
``StepControl`` for harmonic balance and continuation.

Recipe for new options: a subclass of :class:`Options` with one ``Field`` per setting (its
default, its range and a description with the unit), a ``model_validator`` for rules between
fields; the analysis takes ``options: MyOptions | Mapping | None = None``, reads it with
``options_of(MyOptions, options)`` and is decorated ``@moved_keywords(MyOptions)`` where the
settings used to be keywords.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable, Mapping
from typing import Any, Literal, ParamSpec, TypeVar

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from ridelab import validation as V
from ridelab.errors import ParameterError, ParameterTypeError, RidelabError

__all__ = ["Options", "FMIN_BOUND", "FrequencyGrid", "IterationOptions", "LyapunovOptions",
           "PeriodicOptions", "options_of", "moved_keywords"]  # fmt: skip


class Options(BaseModel):
    """Base of the option objects: frozen, no unknown keys, no NaN or infinity."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


#: lowest ``fmin`` of a :class:`FrequencyGrid`, Hz (a period of 11.6 days): below the lowest
#: frequency any road excites (``n_min·v``: ISO 8608's 0.011 cycles/m at walking pace is
#: 0.01 Hz; 1e-4 cycles/m at 0.01 m/s is 1e-6 Hz) and any vehicle mode, so a lower fmin only
#: moves the points of a geometric grid out of the band — ``fmin = 1e-300`` with 300 points
#: leaves ten per cent steps and overstated RMS values by 46–113 %
FMIN_BOUND = 1e-6


class FrequencyGrid(Options):
    """A frequency grid, Hz: ``n`` points from ``fmin`` to ``fmax``, geometric or linear.

    ``fmin`` is at least :data:`FMIN_BOUND` (1e-6 Hz); a random response integrates on at
    least 16 points (``ridelab.spectral.response.MIN_GRID_POINTS``).
    """

    fmin: float = Field(0.05, ge=FMIN_BOUND,
                        description="lowest frequency, Hz (>= 1e-6: below any road's or "
                                    "vehicle's band)")  # fmt: skip
    fmax: float = Field(80.0, gt=0, description="highest frequency, Hz")
    n: int = Field(2000, ge=2, le=200_000, description="number of frequencies")
    spacing: Literal["geometric", "linear"] = Field(
        "geometric", description="geometric (log-spaced) or linear spacing"
    )

    @field_validator("fmin", "fmax", "n", mode="before")
    @classmethod
    def _not_boolean(cls, value, info: ValidationInfo):
        """Booleans are not numbers (``fmin = true`` was 1 Hz); the rest is pydantic's."""
        if isinstance(value, bool | np.bool_):
            what = "an int" if info.field_name == "n" else "a real number (Hz)"
            raise ValueError(f"{info.field_name} = {value!r} (bool): expected {what}")
        if info.field_name == "fmin" and isinstance(value, int | float) and \
                0 < value < FMIN_BOUND:  # fmt: skip
            raise ValueError(
                f"fmin = {value!r}: must be >= {FMIN_BOUND:g} Hz (below any road's and "
                "vehicle's band: a geometric grid from there leaves too few points in the band "
                "and overstates the RMS values)"
            )
        return value

    @model_validator(mode="after")
    def _ordered(self):
        if self.fmax <= self.fmin:
            raise ValueError(f"fmax = {self.fmax} must be > fmin = {self.fmin} (Hz)")
        return self

    def values(self) -> np.ndarray:
        """The frequencies, Hz."""
        if self.spacing == "linear":
            return np.linspace(self.fmin, self.fmax, self.n)
        return np.geomspace(self.fmin, self.fmax, self.n)

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        """The frequencies as an array (Hz): a grid is array_like wherever ``f`` is."""
        f = self.values()
        return f if dtype is None else f.astype(dtype)


class IterationOptions(Options):
    """Convergence control of the equivalent linearization (seed 000 eqs 26–27):
    ``rl.equivalent_linearization(..., options=IterationOptions(tol=1e-6))``."""

    tol: float = Field(1e-4, gt=0, description="relative change of the coefficients, -")
    relaxation: float | Literal["auto"] = Field(
        "auto", description="relaxation factor in (0, 1], or auto (halved on oscillation), -"
    )
    max_iter: int = Field(200, ge=1, le=100_000, description="largest number of iterations")

    @field_validator("tol", "relaxation", "max_iter", mode="before")
    @classmethod
    def _checked(cls, value, info: ValidationInfo):
        """The library's checks (same rules and messages as every entry point)."""
        name = str(info.field_name)
        try:
            if name == "tol":
                return V.real(name, value, "relative change", "positive")
            if name == "max_iter":
                return V.integer(name, value, 1, maximum=100_000)
            if value == "auto":
                return value
            return V.real(name, value, "or 'auto'", "unit_interval")
        except ParameterTypeError as exc:  # pydantic passes a TypeError through: report it too
            raise ValueError(str(exc)) from exc


class LyapunovOptions(Options):
    """The rational approximations of ``method="lyapunov"``: Padé sections of the wheelbase
    delays and the roll-off of the ISO shaping filter
    (``rl.random_response(..., method="lyapunov", options=LyapunovOptions(pade_order=6))``)."""

    pade_order: int | None = Field(None, ge=1, le=12, description="order of each Padé section")
    pade_sections: int | None = Field(None, ge=1, le=200, description="sections per delay")
    n_cut: float | None = Field(
        None, gt=0, description="roll-off of the ISO shaping filter, cycles/m"
    )

    @field_validator("pade_order", "pade_sections", "n_cut", mode="before")
    @classmethod
    def _checked(cls, value, info: ValidationInfo):
        """The library's checks (same rules and messages as every entry point)."""
        name = str(info.field_name)
        if value is None:
            return None
        try:
            if name == "n_cut":
                return V.real(name, value, "cycles/m", "positive")
            return V.integer(name, value, 1, maximum=12 if name == "pade_order" else 200)
        except ParameterTypeError as exc:
            raise ValueError(str(exc)) from exc


class PeriodicOptions(Options):
    """How a periodic steady state is integrated and classified: the settings shared by
    ``rl.periodic_response``, ``rl.sweep_response``, ``rl.nonlinear.regime_map``, ``rl.basins``
    and ``rl.nonlinear.lyapunov_spectrum`` (their ``options=``).

    Each analysis takes ``options=PeriodicOptions(...)`` (used as it is) or a dict (the fields
    it changes in the analysis's default, e.g. ``options={"transient_periods": 600}``). The
    defaults are the same for all five but for ``record_periods`` (64 for basins, 2000 for the
    Lyapunov spectrum) and the fields an analysis does not read (see each one's docstring).

    Parameters
    ----------
    transient_periods : int
        Forcing periods integrated and discarded before recording, - (>= 0).
    record_periods : int
        Periods recorded: the Poincaré section, the histories, the harmonics; the periods
        averaged by the Lyapunov spectrum, - (>= 2).
    steps_per_period : int
        RK4 steps per forcing period, - (>= 16, and RK4-stable at the forcing frequency).
    samples_per_period : int, optional
        Recorded samples per period, - (a divisor of ``steps_per_period``; None: every step).
    lyapunov : bool
        Integrate the tangent vector over the recorded periods for the largest Lyapunov
        exponent (about 1.5× the cost of those periods).
    lle_batches : int
        Blocks of the batch-means confidence interval of a Lyapunov exponent, - (>= 2).
    max_period : int
        Largest k of a period-k orbit looked for, - (>= 1).
    section_tol : float
        Largest relative spread of the section of a period-k orbit, - (> 0).
    lle_zero : float
        Half-width of the zero band of ``λ·T`` (per period), - (> 0): quasi-periodic against
        chaotic.
    lle_max_record_periods : int
        Longest record, in periods, that the steady state may grow to while the Lyapunov
        exponent's interval straddles an edge of the zero band (the record doubles, going on
        from its last state, until the interval leaves the edge; still straddling at this
        length: the regime is ``"undecided"``), - (>= 2; ``record_periods`` or less: never
        lengthened).
    n_harmonics : int
        Harmonics of f/k reported per quantity, - (>= 1; fewer if the sampling cannot resolve
        them).
    divergence_limit : float
        Largest accepted modulus of any state, state units (> 0).

    Examples
    --------
    >>> opts = PeriodicOptions(transient_periods=600, record_periods=50)
    >>> opts.n_periods, opts.recorded_per_period, opts.out_every
    (650, 200, 1)
    """

    transient_periods: int = Field(
        default=300, ge=0, description="periods integrated and discarded before recording, -"
    )
    record_periods: int = Field(default=100, ge=2, description="periods recorded, -")
    steps_per_period: int = Field(
        default=200, ge=16, description="RK4 steps per forcing period, -"
    )
    samples_per_period: int | None = Field(
        default=None, ge=4,
        description="recorded samples per period (divides steps_per_period; None: every step), -",
    )  # fmt: skip
    lyapunov: bool = Field(default=True, description="compute the largest Lyapunov exponent")
    lle_batches: int = Field(
        default=10, ge=2, description="blocks of the batch-means interval of an exponent, -"
    )
    max_period: int = Field(
        default=16, ge=1, description="largest k of a period-k orbit looked for, -"
    )
    section_tol: float = Field(
        default=1e-4, gt=0, description="largest relative spread of a period-k section, -"
    )
    lle_zero: float = Field(
        default=0.02, gt=0, description="half-width of the zero band of λ·T, -"
    )
    lle_max_record_periods: int = Field(
        default=800, ge=2,
        description="longest record while the LLE interval straddles the zero band's edge, -",
    )  # fmt: skip
    n_harmonics: int = Field(default=16, ge=1, description="harmonics reported per quantity, -")
    divergence_limit: float = Field(
        default=1e3, gt=0, description="largest accepted modulus of any state, state units"
    )

    @field_validator(
        "transient_periods", "record_periods", "steps_per_period", "samples_per_period",
        "lyapunov", "lle_batches", "max_period", "section_tol", "lle_zero", "n_harmonics",
        "divergence_limit", "lle_max_record_periods", mode="before",
    )  # fmt: skip
    @classmethod
    def _checked(cls, value, info: ValidationInfo):
        """The library's checks (ridelab.validation: same rules and messages as every entry
        point), before pydantic's."""
        name = info.field_name
        assert name is not None
        try:
            if name == "samples_per_period":
                return None if value is None else V.integer(name, value, 4)
            if name == "lyapunov":
                return V.boolean(name, value)
            if name in _REAL_FIELDS:
                return V.real(name, value, _REAL_FIELDS[name], "positive")
            return V.integer(name, value, _INT_MINIMUM[name])
        except ParameterTypeError as exc:  # pydantic passes a TypeError through: report it too
            raise ValueError(str(exc)) from exc

    @model_validator(mode="after")
    def _samples_divide_steps(self):
        spp = self.samples_per_period
        if spp is not None and self.steps_per_period % spp:
            raise ParameterError(
                f"samples_per_period = {spp!r}: must divide steps_per_period = "
                f"{self.steps_per_period} (record every steps_per_period/samples_per_period-th "
                "step)"
            )
        return self

    @model_validator(mode="after")
    def _affordable(self):
        """Refuse (outside :func:`ridelab.guards.allow_costly`) a record or an integration
        that even the smallest model (one state, no output) cannot afford: its memory
        (:meth:`record_bytes` and the forcing samples of a period) or its run time
        (:data:`STEP_SECONDS_MIN` per RK4 step) above the limits of
        :func:`ridelab.guards.check_cost`. A coarse guard for every analysis that takes these
        options (the analyses check their own, finer estimates): it engages only above
        :data:`COARSE_BYTES` or :data:`COARSE_SECONDS`, so that the defaults built at import
        never depend on the environment."""
        from ridelab.guards import check_cost

        steps = float(self.n_periods) * self.steps_per_period
        nbytes = self.record_bytes(1, 1) + 8.0 * 3 * (2 * self.steps_per_period + 1)
        seconds = steps * STEP_SECONDS_MIN
        if nbytes <= COARSE_BYTES and seconds <= COARSE_SECONDS:
            return self
        check_cost(f"PeriodicOptions: {self.record_periods} recorded periods of "
                   f"{self.recorded_per_period} samples, {self.n_periods} periods of "
                   f"{self.steps_per_period} steps", nbytes, seconds,
                   detail="fewer periods or steps_per_period (a lower bound: one state, "
                          "no output)")  # fmt: skip
        return self

    @property
    def recorded_per_period(self) -> int:
        """Samples recorded per period: ``samples_per_period``, or every step when None."""
        return self.steps_per_period if self.samples_per_period is None else self.samples_per_period

    @property
    def out_every(self) -> int:
        """Steps between two recorded samples."""
        return self.steps_per_period // self.recorded_per_period

    @property
    def n_periods(self) -> int:
        """Periods integrated in all: transient and recorded."""
        return self.transient_periods + self.record_periods

    def record_bytes(self, n_quantities: int, n_x: int) -> float:
        """Peak memory of one steady state's record, bytes: ``record_periods ×
        recorded_per_period`` samples of ``n_quantities`` quantities (states and outputs) and
        the tangents of ``n_x`` states (:func:`ridelab.guards.periodic_bytes`).

        Parameters
        ----------
        n_quantities : int
            States and outputs recorded, -.
        n_x : int
            States, -.
        """
        from ridelab.guards import periodic_bytes

        return periodic_bytes(self.record_periods, self.recorded_per_period, n_quantities, n_x)


#: the least time of one RK4 step of a periodic integration, s (a one-state model on a fast
#: core; measured 2.7e-7 s for the two-DOF bifurcation quarter car)
STEP_SECONDS_MIN = 5e-8
#: sizes below which :class:`PeriodicOptions` leaves the cost to the analyses: 1 GiB, 60 s
COARSE_BYTES, COARSE_SECONDS = 2.0**30, 60.0

_REAL_FIELDS = {"section_tol": "-", "lle_zero": "-", "divergence_limit": "state units"}
_INT_MINIMUM = {"transient_periods": 0, "record_periods": 2, "steps_per_period": 16,
                "lle_batches": 2, "max_period": 1, "n_harmonics": 1,
                "lle_max_record_periods": 2}  # fmt: skip

O = TypeVar("O", bound=Options)
P = ParamSpec("P")
R = TypeVar("R")


def _ridelab_error(exc: ValidationError, cls: type[Options], name: str) -> RidelabError:
    """A pydantic error of an option object as the ridelab error of its first problem: the
    library check's own exception where one failed, else a ParameterError naming the field,
    its value and the rule."""
    first = exc.errors()[0]
    cause = first.get("ctx", {}).get("error")
    if isinstance(cause, RidelabError):
        return cause
    if isinstance(cause, BaseException) and isinstance(cause.__cause__, RidelabError):
        return cause.__cause__
    field = ".".join(map(str, first["loc"]))
    if first["type"] == "extra_forbidden":
        return ParameterError(
            f"{name}: {cls.__name__} has no field {field!r} (fields: "
            f"{', '.join(cls.model_fields)})"
        )
    msg = first["msg"].removeprefix("Value error, ")
    if not field:  # a rule between fields (a model validator): its message names them
        return ParameterError(f"{name}: {msg}")
    return ParameterError(f"{name}.{field} = {V.short(first['input'])!r}: {msg.lower()}")


def options_of(cls: type[O], value: O | Mapping[str, Any] | None, *, name: str = "options",
               default: O | None = None) -> O:  # fmt: skip
    """The option object an analysis runs with.

    Parameters
    ----------
    cls : type
        The option class.
    value : cls, mapping or None
        What the caller passed: an object (used as it is), a mapping of the fields that change
        in ``default``, or None (``default``).
    name : str
        The argument's name, for the messages.
    default : cls, optional
        The analysis's default (``cls()`` if not given).

    Raises
    ------
    ParameterTypeError
        ``value`` is none of these (or a field has the wrong type).
    ParameterError
        A field is unknown or out of its range (the message names it, its value and the rule).
    """
    base = cls() if default is None else default
    if value is None:
        return base
    if isinstance(value, cls):
        return value
    if not isinstance(value, Mapping):
        raise ParameterTypeError(
            f"{name} = {V.short(value)!r} ({type(value).__name__}): expected a {cls.__name__}, a "
            f"dict of its fields or None"
        )
    try:
        return cls(**{**base.model_dump(exclude_unset=True), **value})
    except ValidationError as exc:
        raise _ridelab_error(exc, cls, name) from None


def moved_keywords(cls: type[Options], *, into: str = "options",
                   renamed: Mapping[str, str] | None = None
                   ) -> Callable[[Callable[P, R]], Callable[P, R]]:  # fmt: skip
    """Decorate an entry point whose keywords moved into an option object: passing one of the
    old keywords (a field of ``cls`` that is not a parameter of the function, or a key of
    ``renamed``: old keyword → field) raises a :class:`~ridelab.errors.ParameterTypeError`
    that names its new home, e.g. ``transient_periods=60 is now
    options=PeriodicOptions(transient_periods=60)``.

    Parameters
    ----------
    cls : type
        The option class that holds the moved settings.
    into : str
        The keyword that takes the option object.
    renamed : mapping of str to str, optional
        Old keywords whose field has another name.
    """

    def decorate(function: Callable[P, R]) -> Callable[P, R]:
        params = inspect.signature(function).parameters
        moved = {f: f for f in cls.model_fields if f not in params}
        moved.update(renamed or {})

        @functools.wraps(function)
        def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
            old = [k for k in kwargs if k in moved]
            if old:
                given = ", ".join(f"{k}={kwargs[k]!r}" for k in old)
                new = ", ".join(f"{moved[k]}={kwargs[k]!r}" for k in old)
                as_dict = ", ".join(f"{moved[k]!r}: {kwargs[k]!r}" for k in old)
                what = "this keyword is" if len(old) == 1 else "these keywords are"
                raise ParameterTypeError(
                    f"{function.__name__}({given}): {what} now {into}={cls.__name__}({new}) "
                    f"(or {into}={{{as_dict}}})"
                )
            return function(*args, **kwargs)

        return wrapper

    return decorate
