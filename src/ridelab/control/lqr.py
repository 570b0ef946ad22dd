"""LQR state feedback designed on the model's own linear system.

The plant is the model's linear system with its actuator commands as inputs
(:meth:`ridelab.model.LinearSystem.input_matrix`): ``ẋ = A x + Bw w``. The gain acts on
road-invariant coordinates ``ξ = [q + P r, q̇, z]`` with ``P = K⁻¹ Kr`` (``−P r`` is the static
displacement a constant road height ``r`` gives: for a quarter car ``ξ`` holds the body and
wheel heights above the road), so a hill leaves no persistent actuator force. ``ξ`` obeys the
same ``A`` as ``x`` and the road enters it through its velocity only,
``ξ̇ = A ξ + Bw w + E ṙ`` (exactly where the static deflections do not depend on the road
heights: every quarter and half car, and a full car without warp).

The cost is ``J = E[yᵀ W y + wᵀ R_w w]`` over the weighted outputs ``y = Cy ξ + Dw w``
(:meth:`~ridelab.model.LinearSystem.actuator_output_matrix`: accelerations read the command
directly), so the Riccati equation (:func:`scipy.linalg.solve_continuous_are`) carries the
cross term ``N = Cyᵀ W Dw`` and ``R = R_w + Dwᵀ W Dw``; the gain is
``K = R⁻¹ (Bwᵀ S + Nᵀ)`` and the command ``w = −K ξ``.

``road=`` gives the H2-optimal full-information design for that road and ``preview=`` adds
what the controller knows of the road ahead (wheelbase preview, a look-ahead horizon): a
:class:`PreviewFeedback` whose gain also reads the road model's states
(:mod:`ridelab.control.preview`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ridelab.control.preview import (
    ClosedLoopSystem,
    Preview,
    RoadModel,
    as_preview,
    closed_loop,
    full_information,
    road_model,
)
from ridelab.errors import ControlError, UnknownOutputError, parameter_error
from ridelab.model import VehicleModel, assemble
from ridelab.model.elements.actuator import ClippedOptimalDamper, LaggedActuator
from ridelab.model.linear_system import LinearSystem
from ridelab.model.ports import Port
from ridelab.model.system import check_model
from ridelab.threads import one_blas_thread

__all__ = ["StateFeedback", "PreviewFeedback", "Preview", "lqr", "design_matrices"]

#: relative size below which a gain on a state the actuator cannot read is taken as zero
_UNREALIZABLE = 1e-10


@dataclass(frozen=True)
class StateFeedback:
    """A state-feedback gain ``w = −K ξ`` designed on a model (see the module docstring).

    Attributes
    ----------
    K : ndarray, shape (n_actuators, n_x)
        Gain, N per state unit (columns in the order of :attr:`state_names`).
    state_names : tuple of str
        States of ``ξ``: the linear system's ``x_names`` (displacements are read relative to
        the road's static position).
    input_names : tuple of str
        The actuators, in the order of the rows of ``K``.
    poles : ndarray of complex
        Closed-loop poles, eigenvalues of ``A − Bw K``, 1/s (ascending real part).
    cost : float
        The optimal cost ``J = tr(Eᵀ S E)`` for a unit white road velocity on each road input
        (independent, two-sided intensity 1 m²/s), in the units of the weighted outputs².
    riccati : ndarray, shape (n_x, n_x)
        The stabilizing solution ``S`` of the Riccati equation.
    road_gain : ndarray, shape (n_actuators, n_road)
        ``K_q P``: the gain's reading of each road height (part of ``ξ``), N/m.
    A, Bw, E : ndarray
        Plant matrices the design used (``E`` the road-velocity input of ``ξ``).
    Q, R, N : ndarray
        Weights of ``J = ∫ ξᵀQξ + 2ξᵀNw + wᵀRw``.
    weights, force_weights : dict of str to float
        The output weights (1/unit²) and actuator-force weights (1/N²) asked for.
    speed : float
        Speed of the design, m/s.
    dof_names, road_names : tuple of str
        The model's DOFs and road inputs (the coordinates of ``K``).
    """

    K: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    poles: np.ndarray
    cost: float
    riccati: np.ndarray = field(repr=False)
    road_gain: np.ndarray = field(repr=False)
    A: np.ndarray = field(repr=False)
    Bw: np.ndarray = field(repr=False)
    E: np.ndarray = field(repr=False)
    Q: np.ndarray = field(repr=False)
    R: np.ndarray = field(repr=False)
    N: np.ndarray = field(repr=False)
    weights: dict[str, float] = field(repr=False)
    force_weights: dict[str, float] = field(repr=False)
    speed: float = 0.0
    dof_names: tuple[str, ...] = field(repr=False, default=())
    road_names: tuple[str, ...] = field(repr=False, default=())

    # --- realization -------------------------------------------------------------------------
    def _ports(self, i: int, model: VehicleModel) -> tuple[Port, Port, float]:
        """The displacement and velocity feedback ports of actuator ``i`` and its own-state
        gain (raises where the gain reads a state the actuator cannot measure)."""
        n = len(self.dof_names)
        k = self.K[i]
        disp = tuple((d, float(k[j])) for j, d in enumerate(self.dof_names))
        disp += tuple(
            (f"road:{r}", float(self.road_gain[i, j])) for j, r in enumerate(self.road_names)
        )
        vel = tuple((d, float(k[n + j])) for j, d in enumerate(self.dof_names))
        own = 0.0
        scale = float(np.max(np.abs(k))) or 1.0
        name = self.input_names[i]
        for j, state in enumerate(self.state_names[2 * n :], start=2 * n):
            if state == f"{name}.force":
                own = float(k[j])
            elif abs(k[j]) > _UNREALIZABLE * scale:
                raise ControlError(
                    f"actuator {name!r}: the gain reads the internal state {state!r} "
                    f"(K = {k[j]:.4g}), which its feedback ports cannot measure; design on a "
                    "model whose internal states are the actuators' own"
                )
        return Port(disp), Port(vel), own

    def _check_model(self, model: VehicleModel) -> VehicleModel:
        model = check_model(model)
        if model.dof_names != self.dof_names:
            raise ControlError(
                f"model {model.name!r}: DOFs {list(model.dof_names)} differ from the design's "
                f"{list(self.dof_names)}"
            )
        names = [e.name for e in model.elements]
        missing = [a for a in self.input_names if a not in names]
        if missing:
            raise ControlError(f"model {model.name!r} has no actuator named {missing}")
        return model

    def apply(self, model: VehicleModel) -> VehicleModel:
        """The closed loop: ``model`` with each actuator's feedback ports set to this gain.

        Every analysis takes the result like any model (modes, FRFs, PEM, Lyapunov, the
        equivalent linearization, :func:`ridelab.simulate`, :func:`ridelab.monte_carlo`,
        harmonic balance); a nonlinear variant of the design model (same DOFs and actuators)
        gets the same gain.

        Parameters
        ----------
        model : VehicleModel
            The model with the actuators (usually the one designed on).
        """
        model = self._check_model(model)
        new = []
        for el in model.elements:
            if el.name in self.input_names:
                disp, vel, own = self._ports(self.input_names.index(el.name), model)
                kw: dict[str, Any] = {"feedback": disp, "velocity_feedback": vel}
                if isinstance(el, LaggedActuator):
                    kw["own_gain"] = own
                el = dataclasses.replace(el, **kw)
            new.append(el)
        return dataclasses.replace(model, name=f"{model.name}+lqr", elements=tuple(new))

    def clipped(self, model: VehicleModel, *, c_min: float, c_max: float) -> VehicleModel:
        """The semi-active realization: each actuator replaced by a
        :class:`~ridelab.model.elements.ClippedOptimalDamper` between the same ports that
        delivers this gain's force where it dissipates, within ``[c_min, c_max]``
        (clipped-optimal control). The model's passive elements stay; set the passive
        damping to zero first where the variable damper replaces it.

        Parameters
        ----------
        model : VehicleModel
            The model with the (ideal) actuators.
        c_min, c_max : float
            Damping range of the variable dampers, N·s/m.
        """
        model = self._check_model(model)
        new = []
        for el in model.elements:
            if el.name in self.input_names:
                if isinstance(el, LaggedActuator):
                    raise ControlError(
                        f"actuator {el.name!r} has a lag: a clipped-optimal damper realizes "
                        "the force of a design on ideal actuators"
                    )
                disp, vel, _ = self._ports(self.input_names.index(el.name), model)
                el = ClippedOptimalDamper(name=el.name, top=el.top, bottom=el.bottom,
                                          c_min=c_min, c_max=c_max, feedback=disp,
                                          velocity_feedback=vel)  # fmt: skip
            new.append(el)
        return dataclasses.replace(model, name=f"{model.name}+clipped", elements=tuple(new))

    def summary(self) -> str:
        """The gains, closed-loop poles and cost as text."""
        lines = [f"LQR state feedback at {self.speed:g} m/s, cost J = {self.cost:.6g}"]
        for i, a in enumerate(self.input_names):
            gains = ", ".join(
                f"{s}: {g:.4g}" for s, g in zip(self.state_names, self.K[i], strict=True)
            )
            lines.append(f"  {a} [N per state unit]: {gains}")
        lines.append("  poles [1/s]: " + ", ".join(f"{p:.4g}" for p in self.poles))
        return "\n".join(lines)


@dataclass(frozen=True)
class PreviewFeedback(StateFeedback):
    """A full-information (and preview) design: ``w = −K ξ − K_road s`` with ``s`` the states
    of the road model (:mod:`ridelab.control.preview`).

    The inherited attributes are those of the plain design on the same weights (``K``,
    ``riccati`` and ``poles`` are the plain design's: the LQ separation property), except
    ``cost``.

    Attributes
    ----------
    K, state_names, input_names, poles, riccati, road_gain, A, Bw, E
        As in :class:`StateFeedback`, of the plain design (gains in N per state unit).
    Q, R, N, weights, force_weights, speed, dof_names, road_names
        As in :class:`StateFeedback` (speed in m/s).
    cost : float
        The H2 cost ``J = E[yᵀ W_y y + wᵀ R_w w]`` of this design on its road model, in the
        units of the weighted outputs² (the road's own intensity, not a unit road velocity).
        The road model of a car with several axles depends on ``preview.wheelbase`` (the
        rear road independent, or the front road delayed): compare costs of designs on the
        same road model (:attr:`plain_cost` gives the plain gain's on it).
    road_K : ndarray, shape (n_actuators, n_s)
        Gain on the road model's states (N per state unit; a filter or chain state is an
        elevation-like signal, m).
    road_state_names : tuple of str
        Names of the road model's states (the columns of ``road_K``).
    road_model : RoadModel
        The road model the design knows (filters and delay chains).
    riccati_full : ndarray, shape (n_x + n_s, n_x + n_s)
        The Riccati solution of the augmented plant ``[ξ, s]``.
    plain_cost : float
        The cost of the plain gain ``K`` (``road_K = 0``) on the same road model, in the
        weighted output units².
    road : SpectralRoad or None
        The road designed for.
    preview : Preview or None
        The preview designed for (None: the road is known under the wheels only).
    """

    road_K: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    road_state_names: tuple[str, ...] = field(repr=False, default=())
    road_model: RoadModel | None = field(repr=False, default=None)
    riccati_full: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    plain_cost: float = math.nan
    road: object = field(repr=False, default=None)
    preview: Preview | None = None

    def apply(self, model: VehicleModel) -> VehicleModel:
        """Not available: the road-state feedback has no time-domain realization yet.

        Parameters
        ----------
        model : VehicleModel
            The model with the actuators.

        Raises
        ------
        ControlError
            Always; use :meth:`closed_loop_linear` for the closed loop's linear system.
        """
        raise ControlError(
            f"a full-information design (road = {self.road!r}, preview = {self.preview!r}) "
            "feeds back the road model's states, which no model element can realize in the "
            "time domain yet; use closed_loop_linear() (the closed loop's linear system and "
            "its H2 cost), or apply the plain lqr design"
        )

    def clipped(self, model: VehicleModel, *, c_min: float, c_max: float) -> VehicleModel:
        """Not available for a full-information design (see :meth:`apply`).

        Parameters
        ----------
        model : VehicleModel
            The model with the actuators.
        c_min, c_max : float
            Damping range of the variable dampers, N·s/m.
        """
        return self.apply(model)

    def closed_loop_linear(self) -> ClosedLoopSystem:
        """The closed loop on the road model: ``[ξ, s]`` driven by the road's white noise,
        with the cost weight (:meth:`ClosedLoopSystem.h2_cost` is ``cost`` by Lyapunov)."""
        assert self.road_model is not None
        return closed_loop(self.A, self.Bw, self.E, self.Q, self.R, self.N, self.K,
                           self.road_K, self.road_model, self.state_names)  # fmt: skip

    def summary(self) -> str:
        """The gains, poles and costs as text."""
        lines = [super().summary().replace("LQR state feedback", "Full-information LQ", 1)]
        lines.append(f"  road: {self.road!r}, preview: {self.preview!r}")
        lines.append(
            f"  H2 cost on the road J = {self.cost:.6g} (plain gain: {self.plain_cost:.6g})"
        )
        for i, a in enumerate(self.input_names):
            big = np.argsort(-np.abs(self.road_K[i]))[:6]
            gains = ", ".join(f"{self.road_state_names[j]}: {self.road_K[i, j]:.4g}" for j in big)
            lines.append(f"  {a} largest road-state gains [N per m]: {gains}")
        return "\n".join(lines)


def _weights(name: str, values, allowed: tuple[str, ...], *, positive: bool) -> dict[str, float]:
    if (
        isinstance(values, (int, float))
        and not isinstance(values, bool)
        and name == "force_weights"
    ):
        values = {a: float(values) for a in allowed}
    if not isinstance(values, Mapping) or not values:
        raise parameter_error(name, values, "must be a non-empty mapping of name to weight")
    out: dict[str, float] = {}
    for key, w in values.items():
        if key not in allowed:
            what = "output" if name == "weights" else "actuator"
            raise UnknownOutputError(
                f"{name}[{key!r}]: the model has no {what} {key!r} (known: {', '.join(allowed)})"
            )
        try:
            w = float(w)
        except (TypeError, ValueError):
            raise parameter_error(f"{name}[{key!r}]", w, "must be a number") from None
        bad = not math.isfinite(w) or (w <= 0 if positive else w < 0)
        if bad:
            rule = "must be finite and > 0 (1/N^2)" if positive else "must be finite and >= 0"
            raise parameter_error(f"{name}[{key!r}]", w, rule)
        out[key] = w
    return out


def design_matrices(lin: LinearSystem) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(A, Bw, E, P)`` of the road-invariant design coordinates (module docstring).

    Parameters
    ----------
    lin : LinearSystem
        A linear system with actuators.

    Returns
    -------
    A, Bw : ndarray
        The plant (``ξ`` obeys the same ``A`` as ``x``) and its command input.
    E : ndarray, shape (n_x, n_road)
        ``ξ̇`` per unit road velocity.
    P : ndarray, shape (n_dof, n_road)
        ``K⁻¹ Kr``: ``ξ_q = q + P r``.
    """
    A, _ = lin.state_space()
    n = lin.n_dof
    P = np.linalg.solve(lin.K, lin.Kr)
    E = np.zeros((A.shape[0], lin.n_inputs))
    E[:n] = P
    E[n : 2 * n] = -np.linalg.solve(lin.M, lin.Cr)
    E[2 * n :] = lin.Zrv
    return A, lin.input_matrix(), E, P


def lqr(
    model: VehicleModel,
    *,
    speed: float,
    weights: Mapping[str, float],
    force_weights: Mapping[str, float] | float,
    road=None,
    preview=None,
) -> StateFeedback:
    """LQR state feedback of a model's actuators (module docstring).

    Parameters
    ----------
    model : VehicleModel
        A model with actuators (:meth:`VehicleModel.with_actuator
        <ridelab.model.VehicleModel.with_actuator>`).
    speed : float
        Vehicle speed, m/s.
    weights : mapping of str to float
        Weight of each named output in the cost, 1/unit² (>= 0), e.g.
        ``{"body_acc": 1, "sws": 1e4, "dtl": 1e-5}``.
    force_weights : mapping of str to float, or float
        Weight of each actuator's force, 1/N² (> 0); a number weighs every actuator alike.
    road : SpectralRoad or None
        The road of a full-information design: an ISO 8608 road with w = 2 and n_min > 0
        (``rl.road.iso8608("C")``: its filter's corner is at ``n_min``) or a filtered one
        (:func:`ridelab.spectral.filtered_iso8608`). The gain then also reads the states of
        the road's shaping filter at the design speed (the H2-optimal full-information
        controller for that road).
    preview : Preview, float or None
        What the controller knows of the road ahead (needs ``road``): a
        :class:`~ridelab.control.Preview` (wheelbase preview, a look-ahead horizon in m), or
        a number, the look-ahead horizon in m with wheelbase preview. None: the road is known
        under each wheel only (every wheel a filter of its own).

    Returns
    -------
    StateFeedback or PreviewFeedback
        The gain, closed-loop poles and cost; :meth:`StateFeedback.apply` closes the loop.
        With ``road``, a :class:`PreviewFeedback` (its ``apply`` raises:
        :meth:`PreviewFeedback.closed_loop_linear` gives the closed loop).

    Raises
    ------
    ControlError
        Without actuators, for an unstabilizable design, a road without a stable rational
        filter, or ``preview`` without ``road``.
    UnknownOutputError, ParameterError
        A weight on an unknown output or actuator, or a negative or non-finite weight; a bad
        preview.

    Examples
    --------
    >>> import ridelab as rl
    >>> car = rl.preset("elantra-quarter-car").with_actuator("actuator", across="suspension")
    >>> ctrl = rl.control.lqr(car, speed=20.0, weights={"body_acc": 1, "sws": 1e4, "dtl": 1e-5},
    ...                       force_weights={"actuator": 1e-7})
    >>> bool((ctrl.poles.real < 0).all())
    True

    Full information on an ISO C road with a 4 m look-ahead: the H2 cost against the plain
    gain's on the same road (the closed loop is linear only: ``apply`` raises)

    >>> fi = rl.control.lqr(car, speed=20.0, weights={"body_acc": 1, "sws": 1e4, "dtl": 1e-5},
    ...                     force_weights=1e-7, road=rl.road.iso8608("C"), preview=4.0)
    >>> round(fi.cost / fi.plain_cost, 3), fi.closed_loop_linear().A.shape
    (0.553, (69, 69))
    """
    model = check_model(model)
    preview = as_preview(preview)
    if preview is not None and road is None:
        raise ControlError(
            f"lqr: preview = {preview!r} needs road=: the road model whose states the "
            "preview knows (e.g. road=rl.road.iso8608('C'))"
        )
    lin = assemble(model, speed=speed).linear()
    plain = _plain(model, lin, speed, weights, force_weights)
    if road is None:
        return plain
    rm = road_model(road, speed=speed, offsets=lin.assembled.offsets,
                    tracks=lin.assembled.tracks, road_names=lin.assembled.road_names,
                    preview=preview, A_vehicle=plain.A)  # fmt: skip
    fi = full_information(plain.A, plain.Bw, plain.E, plain.Q, plain.R, plain.N, plain.K,
                          plain.riccati, rm)  # fmt: skip
    fields = {f.name: getattr(plain, f.name) for f in dataclasses.fields(plain)}
    fields["cost"] = fi.cost
    return PreviewFeedback(**fields, road_K=fi.K_road, road_state_names=rm.state_names,
                           road_model=rm, riccati_full=fi.riccati, plain_cost=fi.plain_cost,
                           road=road, preview=preview)  # fmt: skip


def _plain(model, lin, speed, weights, force_weights) -> StateFeedback:
    """The plain LQR design (module docstring) on a linear system."""
    from scipy.linalg import solve_continuous_are

    if not lin.n_actuators:
        raise ControlError(
            f"model {model.name!r} has no actuator: add one with "
            "model.with_actuator(name, across=element)"
        )
    W = _weights("weights", weights, lin.assembled.outputs(), positive=False)
    Rw = _weights("force_weights", force_weights, lin.actuator_names, positive=True)
    missing = [a for a in lin.actuator_names if a not in Rw]
    if missing:
        raise parameter_error(
            "force_weights", dict(Rw), f"needs a weight for every actuator, missing {missing}"
        )
    names = list(W)
    w = np.array([W[k] for k in names])
    Cy, _ = lin.output_matrices(names)
    Dw = lin.actuator_output_matrix(names)
    A, Bw, E, P = design_matrices(lin)
    Q = Cy.T @ (w[:, None] * Cy)
    N = Cy.T @ (w[:, None] * Dw)
    R = np.diag([Rw[a] for a in lin.actuator_names]) + Dw.T @ (w[:, None] * Dw)
    try:
        with one_blas_thread():  # small dense problems: threads only add contention
            S = solve_continuous_are(A, Bw, Q, R, s=N)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise ControlError(
            f"lqr on {model.name!r}: no stabilizing Riccati solution ({exc}); the actuators "
            "cannot stabilize the plant, or a mode on the imaginary axis is unweighted"
        ) from None
    K = np.linalg.solve(R, Bw.T @ S + N.T)
    poles = np.linalg.eigvals(A - Bw @ K)
    if not np.all(poles.real < 0):
        raise ControlError(
            f"lqr on {model.name!r}: the design is not stabilizing (closed-loop poles "
            f"{np.sort_complex(poles)[-2:]} 1/s): the plant is not stabilizable by its actuators"
        )
    n = lin.n_dof
    return StateFeedback(
        K=K,
        state_names=lin.x_names,
        input_names=lin.actuator_names,
        poles=poles[np.argsort(poles.real)],
        cost=float(np.trace(E.T @ S @ E)),
        riccati=S,
        road_gain=K[:, :n] @ P,
        A=A,
        Bw=Bw,
        E=E,
        Q=Q,
        R=R,
        N=N,
        weights=W,
        force_weights=Rw,
        speed=float(speed),
        dof_names=lin.dof_names,
        road_names=lin.assembled.road_names,
    )
