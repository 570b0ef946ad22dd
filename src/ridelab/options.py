"""Option objects shared by the library and the scenario files.

One definition is both the Python argument and the TOML table: a
:class:`FrequencyGrid` is what ``rl.random_response(..., f=FrequencyGrid(...))`` takes and what
the ``[random]`` table of a scenario holds (the scenario tables derive from these classes, so
their defaults, ranges and descriptions are the library's), and ``**IterationOptions(...)
.model_dump()`` are the keywords of ``rl.equivalent_linearization``. They validate themselves
with pydantic: a bad value raises :class:`pydantic.ValidationError` (a ``ValueError``) naming
the field, its value and the rule; inside a scenario the problems are reported with their key
paths.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

__all__ = ["Options", "FrequencyGrid", "IterationOptions", "LyapunovOptions"]


class Options(BaseModel):
    """Base of the option objects: frozen, no unknown keys, no NaN or infinity."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class FrequencyGrid(Options):
    """A frequency grid, Hz: ``n`` points from ``fmin`` to ``fmax``, geometric or linear."""

    fmin: float = Field(0.05, gt=0, description="lowest frequency, Hz")
    fmax: float = Field(80.0, gt=0, description="highest frequency, Hz")
    n: int = Field(2000, ge=2, le=200_000, description="number of frequencies")
    spacing: Literal["geometric", "linear"] = Field(
        "geometric", description="geometric (log-spaced) or linear spacing"
    )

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


class IterationOptions(Options):
    """Convergence control of the equivalent linearization (seed 000 eqs 26–27)."""

    tol: float = Field(1e-4, gt=0, description="relative change of the coefficients, -")
    relaxation: float | Literal["auto"] = Field(
        "auto", description="relaxation factor in (0, 1], or auto (halved on oscillation), -"
    )
    max_iter: int = Field(200, ge=1, le=100_000, description="largest number of iterations")

    @model_validator(mode="after")
    def _relaxation(self):
        if self.relaxation != "auto" and not 0 < self.relaxation <= 1:
            raise ValueError(f"relaxation = {self.relaxation} must be in (0, 1] or 'auto'")
        return self


class LyapunovOptions(Options):
    """The rational approximations of ``method="lyapunov"``: Padé sections of the wheelbase
    delays and the roll-off of the ISO shaping filter."""

    pade_order: int | None = Field(None, ge=1, le=12, description="order of each Padé section")
    pade_sections: int | None = Field(None, ge=1, le=200, description="sections per delay")
    n_cut: float | None = Field(
        None, gt=0, description="roll-off of the ISO shaping filter, cycles/m"
    )
