"""Bifurcations of periodic orbits along a branch: detected between consecutive points of the
continuation engine (:class:`ridelab.nonlinear.engine.Engine`) and located on the branch.

fold
    the parameter component of the tangent changes sign; located by the minimally extended
    system (Govaerts): ``R(u, p) = 0`` with ``g(u, p) = 0``, ``g`` the border of
    ``[R_u b; cᵀ 0][v; g] = [0; 1]``, solved by Newton with ``g_z = −wᵀ R_zu v`` from two
    Jacobians ``(J(z + hv)ᵀ w − J(z − hv)ᵀ w)/2h``;
branch point
    the determinant of the augmented Jacobian ``[R_u R_p; tᵀ]`` changes sign without a fold
    (a symmetry-breaking pitchfork or a transcritical point; multiplier +1);
period doubling
    a real Floquet multiplier crosses −1 (``Re Π(1 + μ)`` changes sign);
Neimark–Sacker
    a complex pair crosses the unit circle (the count of unstable complex multipliers
    changes);

the last three are located by regula falsi (Illinois) on the test function along the
arclength, every evaluation a corrected orbit. The test functions of the multipliers are
:func:`ridelab.nonlinear.stability.indicators` and :func:`~ridelab.nonlinear.stability.crossings`.

Branch switching at a branch point starts from :func:`branch_point_start` (the augmented
Jacobian's null vector orthogonal to the old tangent); :func:`symmetry_breaking` writes the
warning of a symmetric model's symmetry-broken orbits.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.linalg as sla

from ridelab.nonlinear.stability import REAL_TOL, crossings, indicators

__all__ = ["detect", "locate_by", "locate_fold", "extended_fold", "multipliers_of",
           "cancel_pairs", "branch_point_start", "symmetry_breaking", "SYMMETRY_TOL"]

#: even harmonics (and a mean off the equilibrium) above this fraction of an orbit's odd
#: harmonics break the half-period symmetry ``x(t + T/2) = −x(t)`` (:func:`symmetry_breaking`)
SYMMETRY_TOL = 1e-6


def multipliers_of(data) -> np.ndarray:
    """Floquet multipliers of a point (Hill's where Floquet was not computed)."""
    return data.floquet if data.floquet.size else data.hill


#: events each crossing kind accounts for in the count of unstable multipliers
_EVENT_SIZE = {"plus": 1, "minus": 1, "ns": 2}


def _test(kind):
    """The test function that locates a crossing: ``Π(1 + μ)`` (``"minus"``) or the
    bialternate product ``Π_{i<j}(μ_i μ_j − 1)`` (``"ns"``) itself, smooth in the
    parameter; the root-scaled :func:`~ridelab.nonlinear.stability.indicators` (which
    detect the crossings) behave like ``|s|^(1/K)`` at the root, which slows regula falsi
    down to tens of corrected orbits per point. The scaled one where the product
    overflows."""

    def g(pt):
        mu = multipliers_of(pt.data)
        if kind == "minus":
            v = np.prod(1.0 + mu)
        else:
            iu = np.triu_indices(mu.size, 1)
            v = np.prod(mu[iu[0]] * mu[iu[1]] - 1.0)
        v = float(np.real(v))
        return v if np.isfinite(v) and v != 0.0 else indicators(mu)[kind]

    return g


def detect(eng, a, b, index: int, skip_bp: bool = False, depth: int = 0) -> list:
    """The bifurcations between consecutive points ``a`` and ``b`` of the engine ``eng``
    (:class:`ridelab.nonlinear.engine.Engine`), located (module docstring).

    When the change in the number of unstable multipliers is more than the detected
    crossings account for (two pairs crossing in one step, whose test functions flip twice),
    the segment is split at its corrected midpoint and each half is examined (up to 6
    levels)."""
    mu_a, mu_b = multipliers_of(a.data), multipliers_of(b.data)
    kinds = crossings(mu_a, mu_b)
    if mu_a.size and mu_b.size and depth < 6:
        du = abs(indicators(mu_b)["unstable"] - indicators(mu_a)["unstable"])
        if du > sum(_EVENT_SIZE[k] for k in kinds) or len(kinds) > 1:
            sigma_b = float(a.t @ (b.z - a.z))
            c = point_at(eng, a, b, 0.5 * sigma_b, sigma_b)
            if c is not None:
                return (detect(eng, a, c, index, skip_bp, depth + 1)
                        + detect(eng, c, b, index, skip_bp, depth + 1))  # fmt: skip
    out = []
    fold = np.sign(a.t[-1]) != np.sign(b.t[-1]) and a.t[-1] != 0.0
    if fold:
        out.append(locate_fold(eng, a, b, index))
    elif a.det_sign != b.det_sign and not skip_bp:
        out.append(locate_by(eng, a, b, index, "branch-point", g_det(a)))
    for kind in kinds:
        if kind == "minus":
            out.append(locate_by(eng, a, b, index, "period-doubling", _test("minus")))
        elif kind == "ns":
            out.append(locate_by(eng, a, b, index, "neimark-sacker", _test("ns")))
    return out


def g_det(a):
    """Test function of branch points: the augmented Jacobian's determinant relative to
    ``a``'s."""
    ref = a.logdet

    def g(pt):
        return pt.det_sign * np.exp(np.clip(pt.logdet - ref, -700, 700))

    return g


def point_at(eng, a, b, sigma: float, sigma_b: float, hill=False):
    """The corrected point at arclength ``sigma`` from ``a`` towards ``b`` (None when the
    corrector fails or lands on another part of the branch)."""
    z_pred = a.z + sigma * a.t
    z_start = a.z + (sigma / sigma_b) * (b.z - a.z)
    z, it, ok, Ru, Rp, r = eng.correct(z_pred, a.t, z_start)
    if not ok or np.linalg.norm(z - z_start) > 0.5 * np.linalg.norm(b.z - a.z):
        return None  # not converged, or onto another part of the branch
    return eng.make_point(z, a.t, it, Ru, Rp, a.s + sigma, hill=hill)


def locate_by(eng, a, b, index, kind, g, max_iter=40):
    """Regula falsi (Illinois) on ``g`` along the arclength between points a and b."""
    sigma_b = float(a.t @ (b.z - a.z))
    lo, hi, glo, ghi = 0.0, sigma_b, g(a), g(b)
    best, conv, side, prev = (b if abs(ghi) < abs(glo) else a), False, 0, None
    tol = 1e-10 * abs(sigma_b)
    for _ in range(max_iter):
        if not (np.isfinite(glo) and np.isfinite(ghi)) or np.sign(glo) == np.sign(ghi):
            break
        sig = (lo * ghi - hi * glo) / (ghi - glo)
        pt = point_at(eng, a, b, sig, sigma_b)
        if pt is None:
            break
        gs, best = g(pt), pt
        if gs == 0.0 or (prev is not None and abs(sig - prev) <= tol):
            conv = True
            break
        prev = sig
        if np.sign(gs) == np.sign(ghi):
            hi, ghi = sig, gs
            if side == 1:
                glo *= 0.5
            side = 1
        else:
            lo, glo = sig, gs
            if side == -1:
                ghi *= 0.5
            side = -1
        if abs(hi - lo) <= tol:
            conv = True
            break
    return bifurcation(eng, kind, best, index, "bisection", conv)


def locate_fold(eng, a, b, index: int):
    """A fold between ``a`` and ``b``: the minimally extended system (regula falsi on the
    tangent's parameter component when it fails or with ``locate_folds="bisection"``)."""
    if eng.locate == "bisection":
        return locate_by(eng, a, b, index, "fold", lambda pt: pt.t[-1])
    start = a if abs(a.t[-1]) < abs(b.t[-1]) else b
    res = extended_fold(eng, start)
    if res is None:
        return locate_by(eng, a, b, index, "fold", lambda pt: pt.t[-1])
    z, Ru, Rp, rr = res
    pt = eng.make_point(z, start.t, 0, Ru, Rp, a.s + float(a.t @ (z - a.z)), hill=True)
    bif = bifurcation(eng, "fold", pt, index, "minimally-extended-system", True)
    return bif


def extended_fold(eng, start, max_iter: int = 25):
    """Newton on the minimally extended system ``R = 0, g = 0`` in scaled variables."""
    z = start.z.copy()
    u, p = eng.unscale(z)
    R, Ru, Rp, ok = eng._lin(u, p)
    As = Ru * eng.su
    U, sv, Vt = np.linalg.svd(As)
    bvec, cvec = U[:, -1], Vt[-1]
    n = As.shape[0]
    h = 1e-6
    for _ in range(max_iter):
        As = Ru * eng.su
        M = np.zeros((n + 1, n + 1))
        M[:n, :n], M[:n, n], M[n, :n] = As, bvec, cvec
        e = np.zeros(n + 1)
        e[-1] = 1.0
        try:
            lu = sla.lu_factor(M, check_finite=False)
        except (np.linalg.LinAlgError, ValueError):
            return None
        vg = sla.lu_solve(lu, e, check_finite=False)
        wg = sla.lu_solve(lu, e, trans=1, check_finite=False)
        v, g, w = vg[:n], vg[n], wg[:n]
        dz = np.concatenate([v, [0.0]])
        Jp = jac_scaled(eng, z + h * dz)
        Jm = jac_scaled(eng, z - h * dz)
        if Jp is None or Jm is None:
            return None
        gz = -(Jp.T @ w - Jm.T @ w) / (2 * h)
        A = np.zeros((n + 1, n + 1))
        A[:n, :n], A[:n, n] = As, Rp * eng.sp
        A[n] = gz
        rhs = -np.concatenate([R, [g]])
        t0 = time.perf_counter()
        try:
            step = np.linalg.solve(A, rhs)
        except np.linalg.LinAlgError:
            return None
        eng.st.t_solve += time.perf_counter() - t0
        eng.st.newton += 1
        z = z + step
        u, p = eng.unscale(z)
        R, Ru, Rp, ok = eng._lin(u, p)
        r = eng._rel(R, u, p, ok)
        if not np.isfinite(r) or np.linalg.norm(z - start.z) > 10 * (
                eng.step.maximum + 1e-300):  # fmt: skip
            return None
        # converged: the orbit balanced and the parameter settled (the state along the null
        # vector is fixed only by g = 0, whose finite-difference gradient leaves ~1e-8 noise)
        if (r <= eng.step.tol and abs(step[-1]) <= 1e-12 * max(1.0, abs(z[-1]))
                and np.linalg.norm(step) <= 1e-6):  # fmt: skip
            return z, Ru, Rp, r
    return None


def jac_scaled(eng, z):
    """``[R_u·s_u, R_p·s_p]`` at scaled ``z`` (None when the rhs fails)."""
    u, p = eng.unscale(z)
    R, Ru, Rp, ok = eng._lin(u, p)
    if not ok:
        return None
    J = np.empty((Ru.shape[0], Ru.shape[1] + 1))
    J[:, :-1], J[:, -1] = Ru * eng.su, Rp * eng.sp
    return J


def bifurcation(eng, kind, pt, index, located_by, converged):
    """The :class:`~ridelab.results.orbit.Bifurcation` record of a located point."""
    from ridelab.results.orbit import Bifurcation

    d = pt.data
    mu = multipliers_of(d)
    if kind == "period-doubling":
        crit = mu[np.argmin(np.abs(mu + 1.0))] if mu.size else np.nan
    elif kind == "neimark-sacker":
        cplx = np.abs(mu.imag) > REAL_TOL * np.abs(mu)
        cand = mu[cplx] if cplx.any() else mu
        crit = cand[np.argmin(np.abs(np.abs(cand) - 1.0))] if cand.size else np.nan
    else:
        crit = mu[np.argmin(np.abs(mu - 1.0))] if mu.size else np.nan
    return Bifurcation(
        kind=kind, value=float(d.p), index=int(index), arclength=float(pt.s),
        state=d.x0, coefficients=d.coefficients, multipliers=d.floquet,
        hill_multipliers=d.hill, critical=complex(crit), located_by=located_by,
        converged=bool(converged), residual=float(d.residual),
    )  # fmt: skip


def cancel_pairs(bifurcations, within: float, kind: str = "neimark-sacker"):
    """Pairs of consecutive ``kind`` bifurcations (along the arclength, no other bifurcation
    of that kind between them) whose parameter values are at most ``within`` apart: a pair
    that crosses the unit circle and comes straight back (at a kink of a non-smooth law the
    multipliers of a nearly neutral complex pair jump across it and back). ``(kept,
    cancelled)``, both ordered by arclength."""
    bifs = sorted(bifurcations, key=lambda b: b.arclength)
    idx = [i for i, b in enumerate(bifs) if b.kind == kind]
    drop: set[int] = set()
    j = 0
    while j + 1 < len(idx):
        a, b = bifs[idx[j]], bifs[idx[j + 1]]
        if abs(a.value - b.value) <= within:
            drop.update((idx[j], idx[j + 1]))
            j += 2
        else:
            j += 1
    kept = [b for i, b in enumerate(bifs) if i not in drop]
    return kept, [b for i, b in enumerate(bifs) if i in drop]


def branch_point_start(eng, pb, branch, bif):
    """The branch point ``bif`` of ``branch`` on problem ``pb`` of the same family, and the
    new branch's direction: ``(u, tau, info)``, ``tau`` a unit vector in ``eng``'s scales
    (set here from the orbit).

    At a simple branch point the augmented Jacobian ``[R_u s_u, R_p s_p]`` (n × (n + 1))
    has a two-dimensional null space, spanned by its last two right singular vectors; the
    old branch's tangent (the secant of its points either side) lies in it, and the new
    branch leaves along the null vector orthogonal to it. ``info``: the singular values
    ``σ_n/σ_1`` (the null space, ~0) and ``σ_(n-1)/σ_1`` (the rest of the spectrum), and
    ``|Nᵀt|``, how much of the old tangent the null space holds (~1)."""
    hb = hasattr(pb, "from_coefficients")
    p = float(bif.value)
    u = pb.from_coefficients(bif.coefficients) if hb else np.array(bif.state, float)
    eng.set_scales(pb.state_of(u, p))
    s = np.asarray(branch.arclength)
    i = int(np.clip(np.searchsorted(s, bif.arclength) - 1, 0, s.size - 2))

    def z_of(j):
        uj = pb.from_coefficients(branch.coefficients[j]) if hb else np.array(branch.x0[j])
        return eng.scale(uj, float(branch.values[j]))

    t_old = z_of(i + 1) - z_of(i)
    t_old /= np.linalg.norm(t_old)
    J = jac_scaled(eng, eng.scale(u, p))
    if J is None:
        from ridelab.errors import ConvergenceError

        raise ConvergenceError(f"switch_branch: the right-hand side fails at the branch "
                               f"point {p:.8g}")  # fmt: skip
    _, sv, Vt = np.linalg.svd(J)
    N = Vt[-2:]
    c = N @ t_old
    tau = N.T @ np.array([-c[1], c[0]])
    tau /= np.linalg.norm(tau)
    info = {"null_singular_value": float(sv[-1] / sv[0]),
            "next_singular_value": float(sv[-2] / sv[0]) if sv.size > 1 else 0.0,
            "old_tangent_in_null_space": float(np.linalg.norm(c))}  # fmt: skip
    return u, tau, info


def _rows(C):
    """The harmonic of each coefficient row (mean, then ``a_j, b_j``)."""
    return np.concatenate([[0], np.repeat(np.arange(1, (C.shape[0] - 1) // 2 + 1), 2)])


def _mirror(C, x_eq):
    """Coefficients (rows: mean, then ``a_j, b_j``) of ``2x_eq − x(t + T/2)``: the odd
    harmonics kept, the even ones negated, the mean reflected about ``x_eq``."""
    j = _rows(C)
    M = C * np.where(j % 2 == 1, 1.0, -1.0)[:, None]
    M[0] += 2.0 * np.asarray(x_eq, float)
    return M


def symmetry_breaking(branch, pb, x_eq, tol: float = SYMMETRY_TOL):
    """The warning (a str, or None) for a branch of a symmetric model whose orbits break
    the half-period symmetry ``x(t + T/2) − x_eq = −(x(t) − x_eq)``.

    An orbit breaks it where its even harmonics (and its mean's offset from the equilibrium
    ``x_eq``) exceed ``tol`` of its odd ones, state by state in the per-state amplitude; the
    model is symmetric along the branch where the mirrored orbit ``2x_eq − x(t + T/2)`` of
    such an orbit balances the harmonic-balance residual of ``pb`` as well as the orbit does
    (so an asymmetric model or forcing gives no warning). Period-1 harmonic-balance
    branches only (None otherwise)."""
    if branch.subharmonic != 1 or branch.method != "harmonic-balance":
        return None
    asym = []
    for C in branch.coefficients:
        M = _mirror(C, x_eq)
        odd = _rows(C) % 2 == 1
        amp = np.maximum(np.sqrt(np.sum(C[odd] ** 2, axis=0)), 1e-300)
        asym.append(float(np.max(np.sqrt(np.sum((C - M) ** 2, axis=0)) / (2.0 * amp))))
    asym_a = np.array(asym)
    broken = np.flatnonzero(asym_a > tol)
    if broken.size == 0:
        return None
    i = int(broken[np.argmax(asym_a[broken])])
    p = float(branch.values[i])
    um = pb.from_coefficients(_mirror(branch.coefficients[i], x_eq))
    R, ok = pb.residual(um, p)
    r = pb.relative(R, um, p) if ok else np.inf
    if not (np.isfinite(r) and r <= max(1e3 * float(branch.residual[i]), 1e-8)):
        return None
    v = np.asarray(branch.values)[broken]
    return (f"symmetric model (the mirrored orbit 2x_eq − x(t + T/2) balances too, residual "
            f"{r:.2g}) but {broken.size} of {asym_a.size} orbits break the symmetry "
            f"x(t + T/2) = −x(t) (even harmonics up to {asym_a.max():.3g} of the odd ones) "
            f"at {branch.parameter} {v.min():.8g} … {v.max():.8g}")  # fmt: skip
