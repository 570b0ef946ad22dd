"""What goes into and out of the compiled primitives: status codes and argument records.

The records are named tuples, which numba passes to a compiled function as one typed argument
(a struct of arrays and scalars), so a primitive takes a handful of named groups instead of
20-odd positional arrays. They are built by :class:`ridelab.kernels.Kernel`, never by the
analyses.

Status codes (:data:`STATUS`): 0 ok, 1 non-finite state, 2 state beyond the divergence limit,
3 non-positive mass, 4 too many steps, 5 step size underflow, 6 Newton failure.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "OK", "NONFINITE", "EXPLODED", "BAD_MASS", "MAX_STEPS", "UNDERFLOW", "NEWTON_FAILED",
    "STATUS", "OutputRows", "RoadGrid", "Saved", "Forcing", "EnsembleOut", "PeriodicOut",
]  # fmt: skip

OK, NONFINITE, EXPLODED, BAD_MASS, MAX_STEPS, UNDERFLOW, NEWTON_FAILED = range(7)

STATUS = {
    NONFINITE: "the state became non-finite",
    EXPLODED: "the state exceeded the divergence limit",
    BAD_MASS: "a polynomial body mass became non-positive",
    MAX_STEPS: "the adaptive integrator hit max_steps",
    UNDERFLOW: "the adaptive step size underflowed",
    NEWTON_FAILED: "Newton's method did not converge in a Newmark step",
}


class OutputRows(NamedTuple):
    """An output map as the primitives read it: ``y = S s + y0`` of the signal vector
    ``s = [q − q_s, q̇, q̈, f − f_s, r, ṙ]``, ``S`` in compressed sparse rows.

    Attributes
    ----------
    qs : ndarray, shape (n_dof,)
        Equilibrium DOF displacements, m or rad.
    fs : ndarray, shape (n_el,)
        Static element forces, N.
    Sp : ndarray of int64, shape (n_out + 1,)
        Row pointers: the entries of row ``i`` are ``Sp[i]:Sp[i + 1]``.
    Si : ndarray of int64, shape (nnz,)
        Signal index of each stored entry.
    Sv : ndarray, shape (nnz,)
        Value of each stored entry.
    y0 : ndarray, shape (n_out,)
        Constant part of each output.
    full : bool
        The rows are the model's complete output map in its own order: the primitives then
        evaluate the generated straight-line ``outputs_all`` (the same sums, bitwise) instead
        of the compressed rows.
    """

    qs: np.ndarray
    fs: np.ndarray
    Sp: np.ndarray
    Si: np.ndarray
    Sv: np.ndarray
    y0: np.ndarray
    full: bool = False


class RoadGrid(NamedTuple):
    """Where the wheels read road profiles on a uniform grid (profiles passed beside it).

    Attributes
    ----------
    x0, dx : float
        First sample and spacing of the grid, m.
    start : float
        Distance of the first wheel at t = 0, m.
    speed : float
        Vehicle speed, m/s.
    offsets : ndarray, shape (n_road,)
        Distance of each wheel behind the first one, m.
    tracks : ndarray of int64, shape (n_road,)
        Track (profile row) each wheel reads.
    """

    x0: float
    dx: float
    start: float
    speed: float
    offsets: np.ndarray
    tracks: np.ndarray


class Saved(NamedTuple):
    """The buffers a fixed-step run fills (a buffer with no rows is skipped).

    Attributes
    ----------
    X : ndarray, shape (n_save, n_x)
        States.
    Y : ndarray, shape (n_out, n_save)
        Outputs, one contiguous row per output.
    F : ndarray, shape (n_save, n_el)
        Element forces, N.
    RO : ndarray, shape (n_save, n_road)
        Road elevation under each wheel, m.
    xlast : ndarray, shape (n_x,)
        The last (or failing) state.
    """

    X: np.ndarray
    Y: np.ndarray
    F: np.ndarray
    RO: np.ndarray
    xlast: np.ndarray


class Forcing(NamedTuple):
    """Road elevation, road rate and generalized load sampled at the RK4 nodes of one period.

    Attributes
    ----------
    R, RD : ndarray, shape (2·steps + 1, n_road)
        Road elevation (m) and rate (m/s).
    LOAD : ndarray, shape (2·steps + 1, n_dof)
        Generalized load, N or N·m.
    """

    R: np.ndarray
    RD: np.ndarray
    LOAD: np.ndarray


class EnsembleOut(NamedTuple):
    """What the ensemble keeps and fills.

    Attributes
    ----------
    keep : ndarray of int64
        Output indices whose histories are kept.
    w_out : ndarray of int64
        Output indices filtered by the weighting.
    W_sos : ndarray, shape (n_sec, 6)
        The weighting filter's second-order sections.
    Y : ndarray, shape (n_real, keep.size, n_keep)
        Kept histories.
    STATS : ndarray, shape (n_real, n_out, 3)
        Mean, mean square, weighted mean square (NaN where not weighted).
    status, failed : ndarray of int64, shape (n_real,)
        Status and failing step of each realization.
    """

    keep: np.ndarray
    w_out: np.ndarray
    W_sos: np.ndarray
    Y: np.ndarray
    STATS: np.ndarray
    status: np.ndarray
    failed: np.ndarray


class PeriodicOut(NamedTuple):
    """What a periodic run fills.

    Attributes
    ----------
    P : ndarray, shape (n_rec, n_x)
        States at ``t = kT`` of the recorded periods.
    X : ndarray, shape (n_row, n_x)
        States every ``out_every`` steps of the recorded periods.
    Y : ndarray, shape (n_out, n_row)
        Outputs at the same instants.
    growth : ndarray, shape (n_rec,)
        Log growth of the tangent vector over each recorded period.
    xlast : ndarray, shape (n_x,)
        The final (or failing) state.
    """

    P: np.ndarray
    X: np.ndarray
    Y: np.ndarray
    growth: np.ndarray
    xlast: np.ndarray
