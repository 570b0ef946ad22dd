"""The linear blocks of an assembled system: element tangents to M, C, K and state equations.

:func:`linear_blocks` sums the element tangents (or given coefficients) through the port
vectors; :func:`reduce_conserved_states` eliminates the internal-state combinations a
linearization conserves, keeping a subset of each element's own states, so that every state
of a linear system is a state of its assembled system (``front_mr_damper.z`` …).
:class:`ridelab.model.LinearSystem` puts the blocks together.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ridelab.errors import EquilibriumError
from ridelab.model.elements.base import Element, Linearization

__all__ = [
    "LinearBlocks",
    "SensorVectors",
    "linear_blocks",
    "reduce_conserved_states",
    "conserved_reduction",
]


def conserved_reduction(
    lin: Linearization,
) -> tuple[Linearization, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`reduce_conserved_states` and the indices of the element states it keeps.

    Returns
    -------
    reduced, T, t
        As :func:`reduce_conserved_states`.
    kept : ndarray of int, shape (n_kept,)
        The element's states that stay states, in their order:
        ``z[kept] = a + t[kept]·δ``.
    """
    ns = lin.n_states
    if ns == 0:
        return lin, np.zeros((0, 0)), np.zeros(0), np.zeros(0, dtype=np.int64)
    rate_ys, rate_vs, rate_u = lin.sensor_rates()
    # a combination driven by a sensor or a command is not conserved
    R = np.column_stack([lin.rate_d, lin.rate_z, rate_ys, rate_vs, rate_u])
    U, sv, _ = np.linalg.svd(R)
    tol = 1e-7 * max(float(sv.max(initial=0.0)), 1e-300)
    rank = int(np.sum(sv > tol))
    if rank == ns:  # nothing conserved: every state stays
        return lin, np.eye(ns), np.zeros(ns), np.arange(ns, dtype=np.int64)
    N, Q = U[:, rank:], U[:, :rank]
    t = N @ (N.T @ lin.rate_v)  # z = Q b + t δ
    if rank == 0:
        kept = np.zeros(0, dtype=np.int64)
        T = Q
    else:
        from scipy.linalg import qr

        # the best-conditioned states of the kept subspace are its coordinates:
        # a = z[kept] − t[kept]·δ, so z = T a + t δ with the kept rows of T the identity
        _, _, piv = qr(Q.T, pivoting=True, mode="economic")
        kept = np.sort(piv[:rank]).astype(np.int64)
        T = Q @ np.linalg.inv(Q[kept])
        T[kept] = np.eye(rank)
    reduced = Linearization(
        k=lin.k + float(lin.kz @ t),
        c=lin.c,
        f0=lin.f0,
        kz=T.T @ lin.kz,
        rate_d=(lin.rate_d + lin.rate_z @ t)[kept],
        rate_v=(lin.rate_v - t)[kept],
        rate_z=(lin.rate_z @ T)[kept],
        ks=lin.ks,
        cs=lin.cs,
        rate_ys=rate_ys[kept],
        rate_vs=rate_vs[kept],
        ku=lin.ku,
        rate_u=rate_u[kept],
    )
    return reduced, T, t, kept


def reduce_conserved_states(lin: Linearization) -> tuple[Linearization, np.ndarray, np.ndarray]:
    """Eliminate the internal-state combinations that a linearization conserves.

    A combination ``wᵀz`` with ``wᵀ·rate_d = 0`` and ``wᵀ·rate_z = 0`` obeys
    ``wᵀż = (wᵀ·rate_v)·δ̇`` exactly, so ``wᵀz = (wᵀ·rate_v)·δ`` about the reference: a zero
    eigenvalue that carries no dynamics (a Bouc–Wen state at rest, ``z = A·δ``; the Spencer MR
    damper's ``z + A·y = A·δ``). With ``N`` an orthonormal basis of such ``w``,
    ``t = N Nᵀ rate_v``, the states left are a subset of the element's own states (the
    best-conditioned ones, chosen by a pivoted QR), each less its conserved part,
    ``a = z[kept] − t[kept]·δ``, and all states follow as ``z = T a + t·δ``. An element that
    conserves nothing keeps every state (``T = I``, ``t = 0``).

    Parameters
    ----------
    lin : Linearization
        Coefficients of one element with internal states (a tangent or an equivalent
        linearization).

    Returns
    -------
    reduced : Linearization
        Coefficients in the kept states ``a`` (the conserved part folded into ``k``).
    T : ndarray, shape (n_states, n_kept)
        The element's states are ``z = T a + t δ`` (the kept rows of ``T`` are the identity).
    t : ndarray, shape (n_states,)
        Deflection part of the states, state units per m.
    """
    reduced, T, t, _ = conserved_reduction(lin)
    return reduced, T, t


@dataclass(frozen=True)
class LinearBlocks:
    """The matrices of a linear system (see :class:`ridelab.model.LinearSystem`), with
    ``kept[element]`` the indices of each element's states that stay states, and the command
    inputs of its actuated elements (``Gu``, ``Zu``, one column per name in ``actuators``)."""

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
    kept: dict[str, np.ndarray]
    Gu: np.ndarray
    Zu: np.ndarray
    actuators: tuple[str, ...]


@dataclass(frozen=True)
class SensorVectors:
    """Each element's sensor and velocity-sensor port vectors on the DOFs and road inputs
    (:class:`~ridelab.model.AssembledSystem` ``GS``, ``HS``, ``GSv``, ``HSv``)."""

    GS: np.ndarray
    HS: np.ndarray
    GSv: np.ndarray
    HSv: np.ndarray


def _check_finite(element: Element, lin: Linearization, d0: float) -> None:
    """Raise :class:`EquilibriumError` unless every coefficient is finite (an overflow at an
    absurd reference state — a 1e158 kg body — must not reach the eigensolvers as NaN)."""
    groups = [lin.k, lin.c, lin.f0, lin.kz, lin.rate_d, lin.rate_v, lin.rate_z]
    if not all(np.all(np.isfinite(np.asarray(v, float))) for v in groups):
        raise EquilibriumError(
            f"element {element.name!r}: its linear coefficients at the reference deflection "
            f"{d0:.4g} m are not finite (k = {lin.k!r}, c = {lin.c!r}); check the model's "
            "parameters and loads"
        )


def linear_blocks(
    elements: Sequence[Element],
    G: np.ndarray,
    H: np.ndarray,
    deflections: Sequence[float],
    *,
    speed: float,
    coefficients: Mapping[str, Linearization] | None = None,
    sensors: SensorVectors | None = None,
) -> LinearBlocks:
    """Sum the element tangents at the reference ``deflections`` (m; the tangent's ``static``
    too), or the given per-element ``coefficients``, through the port vectors ``G``, ``H``
    (and the ``sensors`` of control elements) into damping, stiffness, road, internal-state
    and command-input matrices (SI units)."""
    n, nr = G.shape[1], H.shape[1]
    if sensors is None:
        zero = np.zeros_like(G), np.zeros_like(H)
        sensors = SensorVectors(*zero, *zero)
    gz: list[np.ndarray] = []
    zq: list[np.ndarray] = []
    zv: list[np.ndarray] = []
    zz: list[np.ndarray] = []
    zr: list[np.ndarray] = []
    zrv: list[np.ndarray] = []
    coeffs: dict[str, Linearization] = {}
    maps: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    kept: dict[str, np.ndarray] = {}
    K_s, C_s = np.zeros((n, n)), np.zeros((n, n))
    Kr_s, Cr_s = np.zeros((n, nr)), np.zeros((n, nr))
    gu: list[np.ndarray] = []
    zu: list[np.ndarray] = []
    actuators: list[str] = []
    for i, (e, g, h, d0) in enumerate(zip(elements, G, H, deflections, strict=True)):
        if coefficients and e.name in coefficients:
            lin = coefficients[e.name]
        else:
            lin = e.tangent(d0, 0.0, e.rest_states(d0), speed=speed, static=d0)
        _check_finite(e, lin, d0)
        if lin.n_states:
            lin, T, t, kept[e.name] = conserved_reduction(lin)
            maps[e.name] = (T, t)
        coeffs[e.name] = lin
        gs, hs, gsv, hsv = sensors.GS[i], sensors.HS[i], sensors.GSv[i], sensors.HSv[i]
        # sensor feedback: f += ks·(GS q + HS r) + cs·(GSv q̇ + HSv ṙ), through g
        K_s += lin.ks * np.outer(g, gs)
        Kr_s += lin.ks * np.outer(g, hs)
        C_s += lin.cs * np.outer(g, gsv)
        Cr_s += lin.cs * np.outer(g, hsv)
        rate_ys, rate_vs, rate_u = lin.sensor_rates()
        if type(e).actuated:
            actuators.append(e.name)
            gu.append(-lin.ku * g)  # the generalized force −g·f of a unit command
            zu.append(rate_u)
        for j in range(lin.n_states):
            gz.append(lin.kz[j] * g)
        if lin.n_states:
            zq.extend(np.outer(lin.rate_d, g) + np.outer(rate_ys, gs))
            zv.extend(np.outer(lin.rate_v, g) + np.outer(rate_vs, gsv))
            zr.extend(np.outer(lin.rate_d, h) + np.outer(rate_ys, hs))
            zrv.extend(np.outer(lin.rate_v, h) + np.outer(rate_vs, hsv))
            zz.append(lin.rate_z)
    k = np.array([lin.k for lin in coeffs.values()], dtype=float)
    c = np.array([lin.c for lin in coeffs.values()], dtype=float)
    nz = len(gz)
    Zz = np.zeros((nz, nz))
    pos = 0
    for block in zz:
        m = block.shape[0]
        Zz[pos : pos + m, pos : pos + m] = block
        pos += m
    Zu = np.zeros((nz, len(actuators)))
    pos = 0
    for e in elements:
        ns_e = coeffs[e.name].n_states
        if type(e).actuated and ns_e:
            Zu[pos : pos + ns_e, actuators.index(e.name)] = zu[actuators.index(e.name)]
        pos += ns_e
    return LinearBlocks(
        C=(G.T * c) @ G + C_s,  # Σ_e c_e g_e g_eᵀ
        K=(G.T * k) @ G + K_s,
        Kr=(G.T * k) @ H + Kr_s,
        Cr=(G.T * c) @ H + Cr_s,
        Gz=np.array(gz).reshape(nz, n).T if nz else np.zeros((n, 0)),
        Zq=np.array(zq).reshape(nz, n),
        Zv=np.array(zv).reshape(nz, n),
        Zz=Zz,
        Zr=np.array(zr).reshape(nz, nr),
        Zrv=np.array(zrv).reshape(nz, nr),
        element_coefficients=coeffs,
        state_maps=maps,
        kept=kept,
        Gu=np.array(gu).reshape(len(actuators), n).T if actuators else np.zeros((n, 0)),
        Zu=Zu,
        actuators=tuple(actuators),
    )
