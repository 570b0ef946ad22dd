"""Option objects of harmonic balance and continuation, in the style of :mod:`ridelab.options`
(pydantic, frozen, no unknown keys, no NaN or infinity): one object is both the Python argument
and a dict of its fields (``step={"initial": 0.01}`` is ``step=StepControl(initial=0.01)``).

- :class:`HBOptions` — how one orbit is solved: AFT samples, Newton tolerance and iterations,
  the monodromy integration (``rl.harmonic_balance(..., options=...)``);
- :class:`StepControl` — the pseudo-arclength step (``rl.continuation(..., step=...)``);
- :class:`ContinuationOptions` — the numerical settings of a branch besides its step: AFT
  samples, Hill's multipliers, the monodromy and shooting integrations, fold location
  (``rl.continuation(..., options=...)``).

Built directly, a bad value raises :class:`pydantic.ValidationError` (a ``ValueError``) naming
the field, its value and the rule; passed as a dict, the analysis reads it with
:func:`ridelab.options.options_of` (a :class:`~ridelab.errors.ParameterError` naming the field,
its value and the rule); an argument of another type raises
:class:`~ridelab.errors.ParameterTypeError`.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from ridelab.guards import check_cost, harmonic_balance_cost
from ridelab.nonlinear.problem import DEFAULT_TOL
from ridelab.options import Options

__all__ = ["HBOptions", "StepControl", "ContinuationOptions", "MAX_N_TIME"]

#: most AFT time samples of one orbit (2^20: far beyond any H a ride model needs)
MAX_N_TIME = 2**20

class HBOptions(Options):
    """Numerical settings of one harmonic-balance orbit (:func:`ridelab.harmonic_balance`)."""

    n_time: int | None = Field(
        None, ge=1, le=MAX_N_TIME,
        description="AFT time samples N (> 2H, <= 2^20); None: the smallest power of two > 4H",
    )  # fmt: skip
    tol: float = Field(
        DEFAULT_TOL, gt=0,
        description="converged when ‖R‖ / ‖ω D C‖ <= tol (the unbalanced fraction of the "
                    "state rates), -",
    )  # fmt: skip
    max_iter: int = Field(30, ge=1, description="Newton iterations per first guess")
    floquet_steps: int | None = Field(
        None, ge=4,
        description="RK4 steps per forcing period of the monodromy integration; None: "
                    "|λ|_max·h <= 0.02 with at least 200",
    )  # fmt: skip

    def cost(self, n_x: int, harmonics: int) -> tuple[float, float]:
        """``(bytes, seconds)`` estimated for one orbit of ``harmonics`` harmonics of a model
        of ``n_x`` states: ``max_iter`` Newton iterations on the ``(2H + 1)·n_x`` Fourier
        unknowns (:func:`ridelab.guards.harmonic_balance_cost`; an upper bound — measured
        about 4× the 11-iteration solve of the bifurcation quarter car at H = 128 and 256).

        Parameters
        ----------
        n_x : int
            States of the model, -.
        harmonics : int
            Harmonics H, -.
        """
        n_time = self.n_time if self.n_time is not None else 1 << int(4 * harmonics).bit_length()
        return harmonic_balance_cost(n_x, harmonics, n_time, self.max_iter)

    def check_cost(self, n_x: int, harmonics: int, *, force: bool = False,
                   what: str = "harmonic_balance") -> None:  # fmt: skip
        """Refuse (unless ``force`` or inside :func:`ridelab.guards.allow_costly`) an orbit
        whose :meth:`cost` exceeds the memory or run-time limit
        (:func:`ridelab.guards.check_cost`), before anything is allocated.

        Parameters
        ----------
        n_x : int
            States of the model, -.
        harmonics : int
            Harmonics H, -.
        force : bool
            Run whatever the estimate.
        what : str
            The analysis, for the message.
        """
        nbytes, seconds = self.cost(n_x, harmonics)
        check_cost(f"{what}: harmonics = {harmonics} ({(2 * harmonics + 1) * n_x} Fourier "
                   "unknowns)", nbytes, seconds, force=force,
                   detail="fewer harmonics (check the convergence with "
                          "rl.harmonic_convergence)")  # fmt: skip


class StepControl(Options):
    """Step control of the pseudo-arclength continuation (scaled arclength: the parameter
    range counts 1, every state its oscillation amplitude).

    Parameters
    ----------
    initial : float
        First step, - (> 0).
    minimum : float
        Smallest step before the continuation gives up, - (> 0).
    maximum : float
        Largest step, - (>= initial).
    max_points : int
        Most points on the branch (>= 2).
    target_iterations : int
        Newton iterations per point the step aims at (fewer: the step grows, up to ×2).
    max_angle : float
        Largest turn of the tangent between two points, rad (a larger one halves the step).
    tol : float
        Relative residual of a converged point, - (also the start point's).
    max_iter : int
        Newton iterations per corrector (>= 2).
    kinks : {"accept", "stop"}
        What the step does at a kink of a non-smooth residual (tyre lift-off, bump stops,
        asymmetric dampers: the Jacobian jumps where an AFT sample crosses a switching
        surface, so the tangent turns by more than ``max_angle`` however short the step):
        ``"accept"`` (default) takes the corrected point once the step is down to
        ``kink_step`` (or bridges a gap with a longer step) and continues along the secant
        through it (reported in ``Branch.kinks``); ``"stop"`` halves the step down to
        ``minimum`` as before (``"step size underflow"``).
    kink_step : float
        Step at or below which a turn of the tangent (or a stalled corrector) is taken for a
        kink, - (> 0).
    kink_tol : float
        Relative residual a corrector that stalls at a kink may be accepted with, - (the
        larger of it and ``tol`` counts; the point is reported with its residual).
    """

    initial: float = Field(0.02, gt=0, description="first step (scaled arclength), -")
    minimum: float = Field(1e-7, gt=0, description="smallest step before giving up, -")
    maximum: float = Field(0.08, gt=0, description="largest step, -")
    max_points: int = Field(2000, ge=2, description="most points on the branch")
    target_iterations: int = Field(
        4, ge=1, description="Newton iterations per point the step aims at"
    )
    max_angle: float = Field(
        0.25, gt=0, description="largest turn of the tangent between two points, rad"
    )
    tol: float = Field(DEFAULT_TOL, gt=0, description="relative residual of a converged point, -")
    max_iter: int = Field(12, ge=2, description="Newton iterations per corrector")
    kinks: Literal["accept", "stop"] = Field(
        "accept", description="at a kink of a non-smooth residual: accept the point and go "
                              "on along the secant, or halve the step to the minimum"
    )
    kink_step: float = Field(
        1e-4, gt=0, description="step at or below which a turn of the tangent is a kink, -"
    )
    kink_tol: float = Field(
        1e-6, gt=0, description="relative residual a stalled corrector at a kink is "
                                "accepted with, -"
    )

    @model_validator(mode="after")
    def _ordered(self):
        if not self.minimum <= self.initial <= self.maximum:
            raise ValueError(
                f"StepControl(minimum={self.minimum!r}, initial={self.initial!r}, "
                f"maximum={self.maximum!r}): must satisfy minimum <= initial <= maximum"
            )
        return self


class ContinuationOptions(Options):
    """Numerical settings of a branch besides its step (:func:`ridelab.continuation`)."""

    n_time: int | None = Field(
        None, ge=1, le=MAX_N_TIME,
        description="AFT time samples N (> 2H, <= 2^20); None: the smallest power of two > 4H",
    )  # fmt: skip
    hill: bool = Field(True, description="Hill's multipliers (Floquet always): where the "
                                         "stability can change, or on every HB point")
    stability: Literal["changes", "every-point"] = Field(
        "changes",
        description="where the full stability analysis runs (the Floquet multipliers of "
                    "the reference monodromy, |λ|h <= 0.02, and Hill's of the dense "
                    "(2H+1)·n Hill matrix): 'changes' (default) at the first point, at both "
                    "ends of every step across which a test function (a multiplier through "
                    "+1 or -1, a complex pair through the unit circle, the count of "
                    "unstable multipliers, the tangent's parameter component, the augmented "
                    "Jacobian's determinant) changes, where a multiplier lies within 1e-3 "
                    "of the unit circle or the monodromy failed, and at the located "
                    "bifurcations; elsewhere the Floquet multipliers of a monodromy with 8x "
                    "fewer RK4 steps (to ~1e-5, Branch.stats['coarse_floquet_points']) and "
                    "no Hill. 'every-point': the full analysis on every point. Both give "
                    "the same points, bifurcations and stable labels",
    )  # fmt: skip
    floquet_steps: int | None = Field(
        None, ge=4,
        description="RK4 steps per forcing period of the monodromy; None: |λ|_max·h <= 0.02, "
                    ">= 200",
    )  # fmt: skip
    shooting_steps: int | None = Field(
        None, ge=4, description="RK4 steps per forcing period of shooting; None: as floquet"
    )
    locate_folds: Literal["extended", "bisection"] = Field(
        "extended",
        description="fold location: the minimally extended system, or regula falsi on the "
                    "tangent's parameter component",
    )  # fmt: skip
    handover: Literal["shooting", "none"] = Field(
        "shooting",
        description="where harmonic balance cannot go on (a step size underflow at a kink of "
                    "a non-smooth law, e.g. tyre lift-off at a grazing fold): follow the "
                    "branch by shooting for handover_points points, then hand back to HB "
                    "(reported in Branch.handovers); none: stop there as before",
    )  # fmt: skip
    handover_points: int = Field(
        400, ge=2, description="points of each shooting segment before HB is tried again"
    )
    cancel_pairs: float = Field(
        1e-4, ge=0,
        description="consecutive Neimark-Sacker, period-doubling or fold pairs whose two "
                    "locations are closer than this fraction of |stop - start| are "
                    "cancelled (a multiplier that crosses and comes straight back at a kink "
                    "of a non-smooth law, a zigzag of the discrete branch), listed in "
                    "Branch.cancelled; 0: keep every pair",
    )  # fmt: skip
