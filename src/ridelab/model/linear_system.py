"""The linear(ized) equations of motion of an assembled system, with road and command inputs.

:meth:`ridelab.model.AssembledSystem.linear` builds a :class:`LinearSystem`; the spectral
analyses, the control designs (:mod:`ridelab.control`) and the python-control bridge read it.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ridelab.errors import EquilibriumError
from ridelab.model.elements.base import Linearization
from ridelab.model.equilibrium import Equilibrium
from ridelab.model.outputs import signal_layout
from ridelab.model.vehicle import VehicleModel

__all__ = ["LinearSystem"]


@dataclass(frozen=True)
class LinearSystem:
    """Linear(ized) equations of motion about a reference state.

    ``M q̈ + C q̇ + K q + Gz z = −Kr r − Cr ṙ`` and
    ``ż = Zq q + Zv q̇ + Zz z + Zr r + Zrv ṙ``, with ``q`` deviations from the reference (m, rad),
    ``z`` the internal states kept as first-order states (combinations that the linearization
    conserves, like a Bouc–Wen state at rest, ``z = A·δ``, are eliminated exactly; see
    :func:`~ridelab.model.linear.reduce_conserved_states` — ``state_maps[element] = (T, t)``
    gives the element's full states as ``T·(its kept states) + t·δ``),
    and ``r`` the road inputs (m). Every linear system comes from an :class:`AssembledSystem`
    (:meth:`AssembledSystem.linear`) and its states carry that system's names.

    The first-order form is ``ẋ = A x + B u`` with ``x = [q, q̇, z]`` and ``u = [r, ṙ]``.
    Outputs are ``y = Cy x + Dy u`` (:meth:`output_matrices`), derived from the model's one
    output map (:meth:`AssembledSystem.output_map`).

    Actuators (:class:`~ridelab.model.elements.Actuator`) add command inputs ``w`` (N, one per
    name in :attr:`actuator_names`): ``M q̈ + … = … + Gu w``, ``ż = … + Zu w``, so
    ``ẋ = A x + B u + Bw w`` (:meth:`input_matrix`) and ``y = Cy x + Dy u + Dw w``
    (:meth:`actuator_output_matrix`). A closed loop's feedback (the actuators' feedback
    ports) is part of ``A`` already.

    Attributes
    ----------
    model : VehicleModel
        The linearized model.
    dof_names : tuple of str
        DOF names, in the order of ``q``.
    state_names : tuple of str
        Kept internal states, in the order of ``z``: names of the assembled system's states
        (``"front_mr_damper.z"``); :attr:`x_names` names all of ``x``.
    M, C, K : ndarray, shape (n_dof, n_dof)
        Mass, damping and stiffness matrices, SI units of the DOFs (kg, N·s/m and N/m for
        bounce DOFs).
    Kr, Cr : ndarray, shape (n_dof, n_inputs)
        Road stiffness and damping matrices (the right side ``−Kr r − Cr ṙ``).
    Gz : ndarray, shape (n_dof, n_states)
        Generalized force per unit internal state.
    Zq, Zv : ndarray, shape (n_states, n_dof)
        Internal-state rates per unit DOF displacement and per unit DOF velocity.
    Zz : ndarray, shape (n_states, n_states)
        Internal-state rates per unit internal state (block diagonal), 1/s.
    Zr, Zrv : ndarray, shape (n_states, n_inputs)
        Internal-state rates per unit road displacement and per unit road velocity.
    element_coefficients : dict of str to Linearization
        Coefficients of each element (its tangent or the given ones), reduced to the kept
        states.
    state_maps : dict of str to (ndarray, ndarray)
        ``(T, t)`` of each element with internal states: its full states are
        ``T·(kept states) + t·δ`` (:func:`~ridelab.model.linear.reduce_conserved_states`).
    state_elements : tuple of str
        The element each kept internal state belongs to, in the order of ``z``
        (:meth:`state_columns`).
    equilibrium : Equilibrium or None
        The static equilibrium linearized about; None for ``about="origin"``.
    about : str
        The reference state, ``"equilibrium"`` or ``"origin"``.
    speed : float
        Vehicle speed, m/s (speed-dependent elements).
    G, H : ndarray, shapes (n_elements, n_dof) and (n_elements, n_inputs)
        Port vectors: element ``e`` sees the deflection ``δ_e = G[e]·q + H[e]·r``.
    assembled : AssembledSystem
        The assembled system this was built from (its reference, output maps, wheels).
    actuator_names : tuple of str
        The actuated elements, in the order of the command inputs ``w``.
    Gu : ndarray, shape (n_dof, n_actuators)
        Generalized force per unit command (N per N; the actuator's port vector).
    Zu : ndarray, shape (n_states, n_actuators)
        Internal-state rates per unit command (a lagged actuator's ``ω``).
    """

    model: VehicleModel
    dof_names: tuple[str, ...]
    state_names: tuple[str, ...]
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    Kr: np.ndarray
    Cr: np.ndarray
    Gz: np.ndarray
    Zq: np.ndarray
    Zv: np.ndarray
    Zz: np.ndarray
    Zr: np.ndarray
    Zrv: np.ndarray
    element_coefficients: dict[str, Linearization]
    state_maps: dict[str, tuple[np.ndarray, np.ndarray]]
    equilibrium: Equilibrium | None
    about: str
    speed: float
    G: np.ndarray = field(repr=False)
    H: np.ndarray = field(repr=False)
    #: the AssembledSystem this was built from
    # an AssembledSystem (typed Any: ridelab.model.system imports this module)
    assembled: Any = field(repr=False, compare=False)
    #: the element of each kept state, in the order of ``z``
    state_elements: tuple[str, ...] = field(repr=False, default=())
    #: the actuated elements, in the order of the command inputs
    actuator_names: tuple[str, ...] = ()
    Gu: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    Zu: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))

    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    @property
    def n_inputs(self) -> int:
        return self.Kr.shape[1]

    @property
    def x_names(self) -> tuple[str, ...]:
        """Names of the state ``x = [q, q̇, z]``: the assembled system's (``body.z``,
        ``body.z_dot``, ``front_mr_damper.z`` …)."""
        n = 2 * self.n_dof
        return (*self.assembled.state_names[:n], *self.state_names)

    def state_columns(self, element: str) -> np.ndarray:
        """Indices into ``z`` of the kept states of an element (empty if it keeps none)."""
        return np.array(
            [i for i, e in enumerate(self.state_elements) if e == element], dtype=np.int64
        )

    @functools.cached_property
    def _state_space(self) -> tuple[np.ndarray, np.ndarray]:
        n, nz, nr = self.n_dof, self.Gz.shape[1], self.n_inputs
        Minv = np.linalg.inv(self.M)
        A = np.zeros((2 * n + nz, 2 * n + nz))
        B = np.zeros((2 * n + nz, 2 * nr))
        A[:n, n : 2 * n] = np.eye(n)
        A[n : 2 * n, :n] = -Minv @ self.K
        A[n : 2 * n, n : 2 * n] = -Minv @ self.C
        A[n : 2 * n, 2 * n :] = -Minv @ self.Gz
        B[n : 2 * n, :nr] = -Minv @ self.Kr
        B[n : 2 * n, nr:] = -Minv @ self.Cr
        A[2 * n :, :n] = self.Zq
        A[2 * n :, n : 2 * n] = self.Zv
        A[2 * n :, 2 * n :] = self.Zz
        B[2 * n :, :nr] = self.Zr
        B[2 * n :, nr:] = self.Zrv
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
            raise EquilibriumError(
                f"model {self.model.name!r}: the first-order system matrices are not finite "
                f"(masses {np.diag(self.M).tolist()!r}: a mass, stiffness or damping out of "
                "the range of floating point); check the model's parameters"
            )
        A.flags.writeable = False
        B.flags.writeable = False
        return A, B

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B)`` of ``ẋ = A x + B u``, ``x = [q, q̇, z]``, ``u = [r, ṙ]`` (read-only)."""
        return self._state_space

    @property
    def n_actuators(self) -> int:
        """Number of command inputs (actuators)."""
        return len(self.actuator_names)

    @functools.cached_property
    def _input_matrix(self) -> np.ndarray:
        n = self.n_dof
        Bw = np.zeros((2 * n + self.Gz.shape[1], self.n_actuators))
        if self.n_actuators:
            Bw[n : 2 * n] = np.linalg.solve(self.M, self.Gu)
            Bw[2 * n :] = self.Zu
        Bw.flags.writeable = False
        return Bw

    def input_matrix(self) -> np.ndarray:
        """``Bw`` of ``ẋ = A x + B u + Bw w``: the state rates per unit actuator command
        (shape (n_x, n_actuators), columns in the order of :attr:`actuator_names`;
        read-only)."""
        return self._input_matrix

    def actuator_signal_matrix(self) -> np.ndarray:
        """``Tw`` with the signal vector ``[q − q_s, q̇, q̈, f − f_s, r, ṙ]`` changed by
        ``Tw w`` per unit actuator command (the feedthrough of :meth:`signal_matrices`)."""
        n, nr = self.n_dof, self.n_inputs
        n_el = len(self.model.elements)
        at = signal_layout(n, n_el, nr)
        Tw = np.zeros((at["rd"].stop, self.n_actuators))
        Tw[at["qdd"]] = self.input_matrix()[n : 2 * n]
        names = [el.name for el in self.model.elements]
        for j, name in enumerate(self.actuator_names):
            Tw[at["df"].start + names.index(name), j] = self.element_coefficients[name].ku
        return Tw

    def actuator_output_matrix(self, outputs) -> np.ndarray:
        """``Dw`` with ``y = Cy x + Dy u + Dw w`` for the named outputs: each output per unit
        actuator command (N)."""
        om = self.assembled.output_map(tuple(outputs))
        return om.S @ self.actuator_signal_matrix()

    def signal_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """``(Tx, Tu)`` with the signal vector ``[q − q_s, q̇, q̈, f − f_s, r, ṙ] = Tx x + Tu u``
        of the linear system (the vector the output map acts on)."""
        A, B = self.state_space()
        n, nr = self.n_dof, self.n_inputs
        n_el = len(self.model.elements)
        at = signal_layout(n, n_el, nr)
        Tx = np.zeros((at["rd"].stop, A.shape[0]))
        Tu = np.zeros((Tx.shape[0], 2 * nr))
        Tx[at["dq"], :n] = np.eye(n)
        Tx[at["qd"], n : 2 * n] = np.eye(n)
        Tx[at["qdd"]] = A[n : 2 * n]
        Tu[at["qdd"]] = B[n : 2 * n]
        for e, el in enumerate(self.model.elements):
            lin = self.element_coefficients[el.name]
            row = at["df"].start + e
            Tx[row, :n] = lin.k * self.G[e]
            Tx[row, n : 2 * n] = lin.c * self.G[e]
            Tu[row, :nr] = lin.k * self.H[e]
            Tu[row, nr:] = lin.c * self.H[e]
            if lin.ks or lin.cs:  # a control element's sensor feedback
                a = self.assembled
                Tx[row, :n] += lin.ks * a.GS[e]
                Tx[row, n : 2 * n] += lin.cs * a.GSv[e]
                Tu[row, :nr] += lin.ks * a.HS[e]
                Tu[row, nr:] += lin.cs * a.HSv[e]
            if lin.n_states:
                Tx[row, 2 * n + self.state_columns(el.name)] = lin.kz
        Tu[at["r"], :nr] = np.eye(nr)
        Tu[at["rd"], nr:] = np.eye(nr)
        return Tx, Tu

    def output_matrices(self, outputs) -> tuple[np.ndarray, np.ndarray]:
        """``(Cy, Dy)`` with ``y = Cy x + Dy u`` for the named outputs (deviations)."""
        om = self.assembled.output_map(tuple(outputs))
        Tx, Tu = self.signal_matrices()
        return om.S @ Tx, om.S @ Tu

    def to_control(self, inputs="road", outputs=None, delay=None, **options):
        """A named ``control.StateSpace`` (python-control) from the road and/or the
        actuator commands: :func:`ridelab.model.bridge.to_control`, which documents the
        parameters (``pade_order``, ``road_input`` among ``options``)."""
        from ridelab.model.bridge import to_control

        return to_control(self, inputs, outputs, delay, **options)

    def to_lti(self, inputs="road", outputs=None, delay=None, **options):
        """The same matrices as a ``scipy.signal.StateSpace`` (no names):
        :func:`ridelab.model.bridge.to_lti`, which documents the parameters."""
        from ridelab.model.bridge import to_lti

        return to_lti(self, inputs, outputs, delay, **options)
