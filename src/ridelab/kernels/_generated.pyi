"""The names the generated head of every kernel module defines before the primitives' bodies
(:func:`ridelab.kernels.codegen.generate_source`): read by type checkers and readers of
:mod:`ridelab.kernels.primitives`; there is no module of this name at run time."""

import numpy as np

#: numbers of DOFs, road inputs, elements and states of the structure
N_DOF: int
N_ROAD: int
N_EL: int
N_X: int
#: length of the signal vector [q − q_s, q̇, q̈, f − f_s, r, ṙ] of the outputs
N_SIG: int

def unpack(pv: np.ndarray) -> tuple[float, ...]:
    """The parameter vector as a tuple of the scalars the structure reads."""

def rhs(
    x: np.ndarray,
    xo: int,
    r: np.ndarray,
    rd: np.ndarray,
    load: np.ndarray,
    pars: tuple[float, ...],
    xd: np.ndarray,
    o: int,
    f: np.ndarray,
) -> bool:
    """ẋ at x[xo:xo+N_X] into xd[o:o+N_X], element forces into f; False when a body mass
    became non-positive."""

#: number of outputs of the model's complete output map
N_OUT: int

def outputs_all(
    x: np.ndarray,
    xd: np.ndarray,
    o: int,
    f: np.ndarray,
    r: np.ndarray,
    rd: np.ndarray,
    pv: np.ndarray,
    Y: np.ndarray,
    row: int,
) -> None:
    """Every output of the model's complete output map at the state x with derivative
    xd[o:], forces f and road r, ṙ into Y[:, row] (straight-line code)."""
