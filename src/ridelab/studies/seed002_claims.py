"""Seed 002's claims: the numbers each is decided from and the rule that decides it.

Every verdict is ``RULES[id](numbers)`` (:mod:`ridelab.studies.verdicts`), the numbers read off
the study's sweeps, harmonic-balance branches and fold curve. Jumps are decided from folds of
the harmonic-balance branches (a branch with no fold has no jump) and from forward/backward
differences of the sweeps where both directions are period-1 — not from a steep slope on the
sweep's grid.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ridelab.studies import verdicts as V

__all__ = ["PAPER", "PAPER_ORDER", "RULES", "critical_amplitude_verdict", "fb_difference",
           "n_folds"]

#: what the paper states (its text and captions)
PAPER: dict[str, Any] = {
    "natural_frequencies_hz": (4.0132, 25.2471),
    "qp_below_forward_hz": 4.95,
    "qp_below_backward_hz": 3.51,
    "chaos_band_hz": (10.0, 14.0),
    "initial_state_qp": (-0.2298, 6.0892, 0.0176, -4.1816),  # (x2, ẋ2, x1, ẋ1)
    "initial_state_p1": (-0.4737, -2.2901, -0.0728, 5.1517),
    "critical_amplitude_m": 0.2,
}
PAPER_ORDER = ("body.z", "body.z_dot", "wheel.z", "wheel.z_dot")  # (x2, ẋ2, x1, ẋ1)

#: relative forward/backward difference of the equivalent rms (both directions period-1) above
#: which two coexisting orbits are seen: where one orbit exists the directions agree to ~1e-4
FB_TOL = 0.01
#: half a unit of the paper's one significant digit in "≈ 0.2 m": the rounding it allows
CRITICAL_AMPLITUDE_ROUNDING_M = 0.05
#: the band of the main resonance where the jump claims look (Hz)
MAIN_BAND = (2.0, 6.0)


def _forward(sw):
    """The forward branch of a sweep (every sweep of the study runs both directions)."""
    assert sw.forward is not None
    return sw.forward


def _peak(sw, q, lo, hi, branch="forward"):
    b = getattr(sw, branch)
    sel = (b.values >= lo) & (b.values <= hi)
    y = np.where(sel, b.equivalent_rms[q], np.nan)
    if not np.any(np.isfinite(y)):
        return None
    i = int(np.nanargmax(y))
    return {"value_hz": float(b.values[i]), "equivalent_rms": float(y[i])}


def _qp_edge(b) -> float | None:
    """Highest frequency with non-periodic motion below the main resonance (None: none)."""
    sel = np.array([r in ("quasi-periodic", "chaotic") for r in b.regime]) & (b.values < 6.0)
    return float(b.values[sel].max()) if np.any(sel) else None


def n_folds(branch, band: tuple[float, float] = MAIN_BAND) -> int:
    """Number of fold points of a harmonic-balance branch inside ``band`` (Hz); 0 without a
    branch."""
    if branch is None:
        return 0
    return sum(b.kind == "fold" and band[0] <= b.value <= band[1] for b in branch.bifurcations)


def fb_difference(sw, quantity: str = "body.z", band: tuple[float, float] = MAIN_BAND) -> float:
    """Largest ``|forward − backward| / max(forward)`` of the equivalent rms of ``quantity``
    over the frequencies of ``band`` (Hz) where both directions are period-1 (0 where there
    are none): two coexisting period-1 orbits, the hysteresis a jump needs."""
    f, b = sw.forward, sw.backward
    if f is None or b is None:
        return 0.0
    # the backward branch holds the same grid (possibly reversed): align by value
    order = np.argsort(b.values)
    bv = np.asarray(b.values)[order]
    yb = np.asarray(b.equivalent_rms[quantity])[order]
    rb = np.asarray(b.regime)[order]
    fi = np.argsort(f.values)
    fv = np.asarray(f.values)[fi]
    yf = np.asarray(f.equivalent_rms[quantity])[fi]
    rf = np.asarray(f.regime)[fi]
    if fv.shape != bv.shape or not np.allclose(fv, bv):
        return float("nan")
    sel = (fv >= band[0]) & (fv <= band[1]) & (rf == "period-1") & (rb == "period-1")
    sel &= np.isfinite(yf) & np.isfinite(yb)
    if not np.any(sel):
        return 0.0
    scale = float(np.nanmax(np.abs(yf[sel])))
    return float(np.max(np.abs(yf[sel] - yb[sel])) / scale) if scale > 0 else 0.0


def _jump(n: Mapping[str, Any], folds: str, fb: str) -> bool:
    """A jump: a fold pair on the branch, or coexisting orbits seen by the sweeps."""
    return n[folds] >= 2 or n[fb] > FB_TOL


def critical_amplitude_verdict(computed_m: float | None, paper_m: float = 0.2,
                               rounding_m: float = CRITICAL_AMPLITUDE_ROUNDING_M) -> str:
    """``"confirmed"`` where the computed critical amplitude (m) rounds to the paper's
    one-digit value (``|computed − paper| <= rounding``), else ``"not reproduced"``."""
    if computed_m is None or not np.isfinite(computed_m):
        return V.NOT_REPRODUCED
    return V.CONFIRMED if abs(computed_m - paper_m) <= rounding_m else V.NOT_REPRODUCED


_FB = f"|F − B| / max ≤ {100 * FB_TOL:g} % where both are period-1"
#: the verdict rules of the seed-002 claims (functions of numbers: see tests/studies)
RULES: dict[str, V.Rule] = {
    "C1": V.predicate("both natural frequencies within 5e-5 Hz of the paper's",
                      "half a unit of the paper's fourth decimal",
                      lambda n: max(abs(n["f1"] - n["paper_f1"]),
                                    abs(n["f2"] - n["paper_f2"])) <= 5e-5,
                      example={"f1": 4.0132, "f2": 25.2471, "paper_f1": 4.0132,
                               "paper_f2": 25.2471}),
    "C2": V.predicate("a hysteresis interval in 3–5.5 Hz and the forward QP edge above the "
                      "backward one", "the claim is an ordering of the two edges",
                      lambda n: n["n_hysteresis"] > 0 and n["qp_edge_forward_hz"]
                      > n["qp_edge_backward_hz"],
                      example={"n_hysteresis": 0, "qp_edge_forward_hz": 2.6,
                               "qp_edge_backward_hz": 2.6}),
    "C3": V.predicate("the two printed states reach Poincaré points more than 1e-6 (relative) "
                      "apart", "the integration's tolerance: the same orbit agrees far closer",
                      lambda n: n["section_distance"] > 1e-6,
                      example={"section_distance": 0.0}),
    "C4": V.predicate("period-1 and the printed state within 15 % of the orbit's extent",
                      "the paper prints 4 digits of a state read off a plot of the orbit",
                      lambda n: bool(n["period_1"]) and n["distance"] < 0.15,
                      example={"period_1": True, "distance": 0.02}),
    "C5": V.predicate("some non-period-1 regime in 10–14 Hz", "the claim is the regime",
                      lambda n: n["n_non_period_1"] > 0,
                      example={"n_non_period_1": 0}),
    "C6": V.tiers("main peak below 4.5 Hz and a second peak within 1.5 Hz of ω2/2: confirmed "
                  "where the wheel's 2nd harmonic exceeds 10 % of its 1st (a true superharmonic"
                  " resonance), partly otherwise", "1.5 Hz: the broad second maximum's width",
                  ((lambda n: n["main_hz"] < 4.5 and abs(n["second_hz"] - n["half_f2_hz"]) < 1.5
                    and n["h2_over_h1"] > 0.1, V.CONFIRMED),
                   (lambda n: n["main_hz"] < 4.5 and abs(n["second_hz"] - n["half_f2_hz"])
                    < 1.5, V.PARTLY)),
                  example={"main_hz": 3.4, "second_hz": 12.0, "half_f2_hz": 12.62,
                           "h2_over_h1": 0.01}),
    "C7": V.tiers(f"A = 0.2 m: a fold pair in 2–6 Hz and coexisting orbits in the sweeps "
                  f"({_FB} fails): confirmed; a fold pair narrower than the sweep step (no "
                  "F/B difference): partly", "a jump is a fold; the sweeps see it only if the "
                  "overlap is wider than their step",
                  ((lambda n: n["n_folds"] >= 2 and n["fb_difference"] > FB_TOL, V.CONFIRMED),
                   (lambda n: _jump(n, "n_folds", "fb_difference"), V.PARTLY)),
                  example={"n_folds": 2, "fb_difference": 1e-4}),
    "C8": V.interval(0.0, 0.1, "linear: the rms per metre of road varies by < 10 % over "
                     "0.1–0.3 m", key="relative_spread", example={"relative_spread": 0.4}),
    "C9": V.tiers(f"A = 0.1 m: no fold in 2–6 Hz and {_FB}: confirmed; one of the two: partly",
                  "a branch without a fold has no jump; equal directions show no coexistence",
                  ((lambda n: n["n_folds"] == 0 and n["fb_difference"] <= FB_TOL, V.CONFIRMED),
                   (lambda n: n["n_folds"] == 0 or n["fb_difference"] <= FB_TOL, V.PARTLY)),
                  example={"n_folds": 0, "fb_difference": 1e-4}),
    "C10": V.tiers("A = 0.3 m: a diverged or non-period-1 point in 10–15 Hz: confirmed; the "
                   "9–16 Hz peak growing more than 1.25× faster than the amplitude: partly",
                   "an instability shows as escape or a new regime; a response growing much "
                   "faster than its input is the nonlinearity nearing one",
                   ((lambda n: n["n_unstable"] > 0, V.CONFIRMED),
                    (lambda n: n["peak_growth"] / n["amplitude_ratio"] > 1.25, V.PARTLY)),
                   example={"n_unstable": 0, "peak_growth": 2.5, "amplitude_ratio": 1.5}),
    "C11": V.Rule(f"|cusp − 0.2 m| ≤ {CRITICAL_AMPLITUDE_ROUNDING_M:g} m",
                  "the paper's one significant digit",
                  lambda n: critical_amplitude_verdict(n["cusp_amplitude_m"],
                                                       PAPER["critical_amplitude_m"]),
                  {"cusp_amplitude_m": 0.1697}),
    "C12": V.predicate("the main-resonance peak never falls as cH rises (smallest step ≥ 0)",
                       "monotone growth is the claim", lambda n: n["smallest_step_m"] >= 0,
                       example={"smallest_step_m": -0.001}),
    "C13": V.predicate(f"a jump (a fold pair in 2–6 Hz, or {_FB} fails) at cH = 100 and none at "
                       "cH = 0", "the claim is that the jump needs the tyre damping",
                       lambda n: _jump(n, "n_folds_ch100", "fb_ch100")
                       and not _jump(n, "n_folds_ch0", "fb_ch0"),
                       example={"n_folds_ch0": 2, "fb_ch0": 1e-4, "n_folds_ch100": 2,
                                "fb_ch100": 1e-4}),
    "C14": V.tiers("cH 100 and 200 raise the 2–6 Hz peak and lower the 10–16 Hz peak against "
                   "cH 0: confirmed; only the lowering: partly", "both halves are the claim",
                   ((lambda n: min(n["main_100"], n["main_200"]) > n["main_0"]
                     and max(n["sub_100"], n["sub_200"]) < n["sub_0"], V.CONFIRMED),
                    (lambda n: max(n["sub_100"], n["sub_200"]) < n["sub_0"], V.PARTLY)),
                   example={"main_0": 1.0, "main_100": 0.9, "main_200": 0.8, "sub_0": 0.3,
                            "sub_100": 0.2, "sub_200": 0.1}),
    "C15": V.predicate("the contact force never negative (no frequency with tension)",
                       "a tyre can only push", lambda n: n["tension_values"] == 0,
                       example={"tension_values": 10}),
    "C16": V.tiers("the Neimark–Sacker point inside the sweeps' QP-edge bracket and the two "
                   "directions apart (> 1e-3) at a grid value inside the fold pair: confirmed; "
                   "the NS point bracketed but no grid value inside the fold pair: partly",
                   "the sweeps bracket a bifurcation between two grid values; two coexisting "
                   "orbits differ far beyond the steady state's 1e-4",
                   ((lambda n: bool(n["ns_in_bracket"]) and n["grid_in_folds"] > 0
                     and n["fb_in_folds"] > 1e-3, V.CONFIRMED),
                    (lambda n: bool(n["ns_in_bracket"]) and n["grid_in_folds"] == 0, V.PARTLY)),
                   example={"ns_in_bracket": True, "grid_in_folds": 0, "fb_in_folds": 0.0}),
}


def _hz(f: float | None) -> str:
    """A grid frequency at the grid's precision (no float artefacts: 3.4, not
    3.4000000000000004); "none" for None."""
    return "none" if f is None else f"{f:.4g}"


def _claim(cid, claim, paper, computed, numbers, reason):
    """A claim record: the verdict is ``RULES[cid](numbers)``."""
    rule = RULES[cid]
    return {"id": cid, "claim": claim, "paper": paper, "computed": computed,
            "verdict": rule(numbers), "reason": reason, "rule": rule.describe(),
            "numbers": {k: (v if isinstance(v, (bool, int)) or v is None else float(v))
                        for k, v in numbers.items()}}  # fmt: skip


def _branch_claim(st) -> dict:
    """The harmonic-balance branch against the sweeps: its last Neimark–Sacker point below the
    resonance is the quasi-periodic edge, its folds the jump."""
    base, br = st.sweeps["A=0.2"], st.branch
    assert br is not None  # run_seed002 always computes the branch
    step = float(np.diff(_forward(base).values).max())
    ns = [b.value for b in br.bifurcations if b.kind == "neimark-sacker" and b.value < 6.0]
    folds = [b.value for b in br.bifurcations if b.kind == "fold" and b.value < 6.0]
    edges = [e for e in (_qp_edge(base.forward), _qp_edge(base.backward)) if e is not None]
    # the sweeps bracket a bifurcation between two grid values: the NS point must lie between
    # the last non-periodic value and the next one; inside the fold pair two period-1 orbits
    # coexist, so there the forward and backward sweeps differ (the grid may hold no value)
    tol = 1e-9
    ns_ok = bool(ns and edges) and all(e - tol <= max(ns) <= e + step + tol for e in edges)
    width = max(folds) - min(folds) if len(folds) >= 2 else 0.0
    band = (min(folds), max(folds)) if len(folds) >= 2 else (0.0, -1.0)
    grid = np.asarray(_forward(base).values)
    n_in = int(np.sum((grid >= band[0]) & (grid <= band[1])))
    fb_in = fb_difference(base, band=band) if n_in else 0.0
    return _claim(
        "C16", "(cross-check, not in the paper) the harmonic-balance branch locates the sweeps' "
        "quasi-periodic edge and jump", "—",
        f"Neimark–Sacker at {', '.join(f'{x:.4f}' for x in ns) or 'none'} Hz (last non-periodic "
        f"sweep value {', '.join(f'{e:g}' for e in edges) or 'none'} Hz, F/B); folds at "
        f"{', '.join(f'{x:.4f}' for x in folds) or 'none'} Hz, an overlap {width:.4f} Hz wide "
        f"holding {n_in} sweep value(s) (step {step:.3g} Hz); forward − backward there: "
        f"{fb_in:.3g} (relative)",
        {"ns_in_bracket": ns_ok, "grid_in_folds": n_in, "fb_in_folds": fb_in},
        "the period-1 orbit loses stability by a Neimark–Sacker bifurcation where the sweeps turn "
        "quasi-periodic; inside its fold pair the two sweep directions must differ (where the "
        "pair is narrower than the grid step, the sweeps cannot see it)",
    )


def _cusp(st) -> tuple[float | None, float | None]:
    """The cusp of the study's fold curve: (amplitude m, frequency Hz), or (None, None)."""
    curve = st.fold_curve
    cusps = [] if curve is None else [p for p in curve.special_points if p.kind == "cusp"]
    if not cusps:
        return None, None
    v = cusps[0].values
    return float(v["excitation.amplitude"]), float(v["excitation.frequency_hz"])


def _critical_claim(st, cells: list[str], real: list[str]) -> dict:
    """C11 decided from the fold curve: the critical amplitude is the cusp where the fold pair
    (the hysteresis, so the dependence on the initial condition) is born."""
    amp, freq = _cusp(st)
    rm = st.regime_map
    dis = rm.regime_code[0] != rm.regime_code[1]
    where = (f"cusp of the fold curve at A = {amp:.4g} m, {freq:.4g} Hz (the fold pair exists "
             "above it)" if amp is not None else "no cusp found on the fold curve")
    return _claim(
        "C11", "critical amplitude ≈ 0.2 m above which the response depends on the initial "
        "condition", "0.2 m (Tong et al. 2013: 0.31 m)",
        f"{where}; the regime map's forward and backward regimes differ in {int(dis.sum())} of "
        f"{dis.size} cells: " + ("; ".join(cells[:8]) if cells else "none")
        + ("; …" if len(cells) > 8 else ""),
        {"cusp_amplitude_m": amp},
        "below the cusp the main-resonance branch has no fold, so no two coexisting period-1 "
        "orbits; the regime map's differing cells are, but for " + str(len(real)) + ", a torus "
        "classified as locked one way and quasi-periodic the other near the quasi-periodic edge",
    )


def _fold_text(br) -> str:
    folds = [b.value for b in br.bifurcations if b.kind == "fold"
             and MAIN_BAND[0] <= b.value <= MAIN_BAND[1]] if br is not None else []
    return (f"folds at {', '.join(f'{x:.4f}' for x in folds)} Hz" if folds else "no fold") + \
        " in 2–6 Hz"


def _linear_claims(st) -> list[dict]:
    """C1–C6: the linear part, the quasi-periodic edges, the printed states, the resonances."""
    out = []
    fn = st.modes.frequencies_hz
    out.append(_claim("C1", "natural frequencies of the linear part (eq. 9)", "4.0132 / 25.2471 Hz",
                      f"{fn[0]:.4f} / {fn[1]:.4f} Hz",
                      {"f1": fn[0], "f2": fn[1], "paper_f1": PAPER["natural_frequencies_hz"][0],
                       "paper_f2": PAPER["natural_frequencies_hz"][1]},
                      "undamped eigenvalues of (M, K) about the origin"))  # fmt: skip
    base = st.sweeps["A=0.2"]
    ef, eb = _qp_edge(base.forward), _qp_edge(base.backward)
    hyst = [h for h in base.hysteresis if h[1] >= 3.0 and h[0] <= 5.5]
    ht = ", ".join(f"{_hz(lo)}–{_hz(hi)} Hz" for lo, hi in hyst) or "none"
    out.append(_claim(
        "C2", "A = 0.2 m: quasi-periodic below 4.95 Hz (forward) / 3.51 Hz (backward); "
        "coexisting solutions in 3.51–4.95 Hz", "QP edge 4.95 F / 3.51 B",
        f"QP edge {_hz(ef)} Hz F / {_hz(eb)} Hz B; hysteresis in 3–5.5 Hz: {ht}",
        {"n_hysteresis": len(hyst), "qp_edge_forward_hz": ef, "qp_edge_backward_hz": eb},
        "the quasi-periodic motion is the sprung mode made self-exciting by the negative linear "
        "damping −cs1, beating with the road; the sweeps' QP edges read "
        f"{_hz(ef)} / {_hz(eb)} Hz forward / backward",
    ))
    p1, qp = st.initial_states["paper P1 state"], st.initial_states["paper QP state"]
    scale = np.maximum(np.abs(p1.poincare[-1]), 1e-12)
    dist = float(np.max(np.abs(p1.poincare[-1] - qp.poincare[-1]) / scale))
    same = p1.regime == qp.regime and dist <= 1e-6
    nb = len(st.basins.attractors)
    alt = [k for k in st.initial_states if "(x2, x1" in k]
    out.append(_claim(
        "C3", "4 Hz: the state (−0.2298, 6.0892, 0.0176, −4.1816) gives a quasi-periodic "
        "solution coexisting with the period-1 solution from (−0.4737, −2.2901, −0.0728, "
        "5.1517)", "QP and P1 coexist",
        f"state 1 → {qp.regime}, state 2 → {p1.regime}; Poincaré points {dist:.1e} apart "
        f"(relative): {'the same orbit' if same else 'different orbits'}; basins at 4 Hz: {nb} "
        f"attractor(s), {100 * st.basins.diverged_fraction:.0f} % of the grid escapes",
        {"section_distance": dist if p1.regime == qp.regime else 1.0},
        "read in the order (x2, ẋ2, x1, ẋ1); "
        + ("in the order (x2, x1, ẋ2, ẋ1) " + ", ".join(
            f"{k.split(' (')[0]} → {st.initial_states[k].regime}" for k in alt) if alt
           else "in the order (x2, x1, ẋ2, ẋ1) both escape at once (the integration diverged)"),
    ))
    X = p1.states
    pp = np.array([dict(zip(PAPER_ORDER, PAPER["initial_state_p1"], strict=True))[n]
                   for n in p1.state_names])  # fmt: skip
    d = np.abs((X - pp) / np.ptp(X, axis=0)).max(axis=1)
    phase = float((p1.t[int(np.argmin(d))] * p1.frequency_hz) % 1.0)
    out.append(_claim(
        "C4", "4 Hz: period-1 from the printed state (−0.4737, −2.2901, −0.0728, 5.1517)",
        "period-1", f"{p1.regime}; the printed state lies {100 * d.min():.1f} % of the orbit's "
        f"extent from it, closest at forcing phase {min(phase, 1 - phase):.3f}·2π",
        {"period_1": p1.regime == "period-1", "distance": float(d.min())},
        "the printed state against the computed orbit's states",
    ))
    v = _forward(base).values
    band = (v >= 10) & (v <= 14)
    regs = [r for b in base.branches for r, s in zip(b.regime, band, strict=True) if s]
    lle = _forward(base).lle[band]
    out.append(_claim(
        "C5", "period-1 motion breaks into quasi-periodic and chaotic motion at 10–14 Hz",
        "QP / chaos 10–14 Hz", f"regimes {sorted(set(regs))}; LLE {np.nanmin(lle):.3g} … "
        f"{np.nanmax(lle):.3g} 1/s", {"n_non_period_1": sum(r != "period-1" for r in regs)},
        f"the sweeps' regimes at 10–14 Hz, both directions; the largest Lyapunov exponent of the "
        f"forward sweep there is at most {np.nanmax(lle):.3g} 1/s (negative: attracting)",
    ))
    pk1, pk2 = _peak(base, "body.z", 2, 6), _peak(base, "wheel.z", 8, 16)
    pkb = _peak(base, "body.z", 9, 16)
    i2 = int(np.argmin(np.abs(v - pk2["value_hz"])))
    h = _forward(base).harmonics["wheel.z"][i2]
    small = st.sweeps.get("A=0.01")
    flat = None
    if small is not None:
        w = _forward(small).equivalent_rms["wheel.z"] / 0.01
        sel = (small.values >= 6) & (small.values <= 16)
        flat = float(np.nanmax(w[sel]) / np.nanmin(w[sel]))
    f2 = float(fn[1])
    out.append(_claim(
        "C6", "two resonances: the main one near ω1, a subharmonic one of the higher mode near "
        "ω2/2", "≈ 4.01 Hz and ≈ 12.6 Hz (ω2/2)",
        f"body peak {pk1['value_hz']:g} Hz ({pk1['equivalent_rms']:.3g} m); second maximum of "
        f"wheel and body at {pk2['value_hz']:g} / {pkb['value_hz']:g} Hz (ω2/2 = {f2 / 2:.2f} Hz)"
        f"; there the wheel's 2nd harmonic is {h[2] / h[1]:.1e} of its 1st"
        + (f"; at A = 0.01 m the wheel response varies by only ×{flat:.2f} over 6–16 Hz"
           if flat is not None else ""),
        {"main_hz": pk1["value_hz"], "second_hz": pk2["value_hz"], "half_f2_hz": f2 / 2,
         "h2_over_h1": h[2] / h[1]},
        "the harmonics of the forward sweep's wheel motion at the second maximum",
    ))
    return out


def _claims(st) -> list[dict]:
    out = _linear_claims(st)
    base = st.sweeps["A=0.2"]
    v = _forward(base).values
    step = float(np.diff(v).max())
    fb2 = fb_difference(base)
    out.append(_claim(
        "C7", "the coexisting solutions appear as jumps in the frequency response (Fig. 6)",
        "jumps with hysteresis", f"harmonic balance at A = 0.2 m: {_fold_text(st.branch)}; "
        f"the sweeps' forward/backward difference (both period-1, 2–6 Hz) {100 * fb2:.3g} %",
        {"n_folds": n_folds(st.branch), "fb_difference": fb2},
        f"a fold pair exists; the sweeps ({step:.3g} Hz step) " + (
            "see the two orbits" if fb2 > FB_TOL else "do not resolve the overlap"),
    ))
    amps = (0.1, 0.2, 0.3)
    off = [float(np.nanmean(_forward(st.sweeps[f"A={a:g}"]).equivalent_rms["body.z"]
                            [(v >= 7) & (v <= 10)])) for a in amps]  # fmt: skip
    pk = [_peak(st.sweeps[f"A={a:g}"], "body.z", 2, 6) for a in amps]
    lin = np.array(off) / np.array(amps)
    out.append(_claim(
        "C8", "x2 rms grows linearly with the amplitude", "linear",
        "mean equivalent rms at 7–10 Hz per metre of road: "
        + ", ".join(f"{x:.3g}" for x in lin) + "; main-resonance peak "
        + ", ".join(f"{p['equivalent_rms']:.3g} m at {p['value_hz']:g} Hz" for p in pk),
        {"relative_spread": float(np.ptp(lin) / lin.mean())},
        f"the rms per metre of road varies by {100 * np.ptp(lin) / lin.mean():.0f} % over "
        "0.1–0.3 m",
    ))
    a1, b1 = st.sweeps["A=0.1"], st.branches.get("A=0.1")
    fb1 = fb_difference(a1)
    out.append(_claim(
        "C9", "no jump at A = 0.1 m", "no jump", f"harmonic balance at A = 0.1 m: "
        f"{_fold_text(b1)}; forward/backward difference (both period-1, 2–6 Hz) "
        f"{100 * fb1:.3g} %", {"n_folds": n_folds(b1), "fb_difference": fb1},
        "a continuous branch: the steep rise is a single orbit's, the same both ways",
    ))
    a3 = st.sweeps["A=0.3"]
    n_div = sum(int(np.sum(b.diverged[(b.values >= 10) & (b.values <= 15)]))
                for b in a3.branches)
    sub = [r for b in a3.branches for r, x in zip(b.regime, b.values, strict=True)
           if 10 <= x <= 15]  # fmt: skip
    p3, p2 = _peak(a3, "body.z", 9, 16), _peak(base, "body.z", 9, 16)
    growth = p3["equivalent_rms"] / p2["equivalent_rms"]
    out.append(_claim(
        "C10", "A = 0.3 m: the system loses stability near the subharmonic resonance",
        "instability ≈ 12.6 Hz", f"diverged at {n_div} points in 10–15 Hz; regimes there "
        f"{sorted(set(sub))}; the 9–16 Hz body peak grows {growth:.2f}× from 0.2 to 0.3 m "
        "(1.5× the amplitude)",
        {"n_unstable": n_div + sum(r != "period-1" for r in sub), "peak_growth": growth,
         "amplitude_ratio": 1.5},
        "no escape or new regime at 0.3 m, but a response growing faster than its input",
    ))
    rm = st.regime_map
    dis = rm.regime_code[0] != rm.regime_code[1]
    rf, rb = rm.regime("forward"), rm.regime("backward")
    cells = [f"({rm.y[j]:.3g} m, {rm.x[i]:.3g} Hz): {rf[j, i]} / {rb[j, i]}"
             for j, i in zip(*np.nonzero(dis), strict=True)]  # fmt: skip
    real = [c for c, (j, i) in zip(cells, zip(*np.nonzero(dis), strict=True), strict=True)
            if "diverged" in (rf[j, i], rb[j, i])
            or (rf[j, i].startswith("period") and rb[j, i].startswith("period"))]  # fmt: skip
    out.append(_critical_claim(st, cells, real))
    out.extend(_damping_claims(st))
    out.append(_branch_claim(st))
    return out


def _damping_claims(st) -> list[dict]:
    """C12–C15: the tyre damping and the tyre's tension."""
    out = []
    cs = [0.0, 100.0, 200.0, 400.0]
    pks = [_peak(st.sweeps["A=0.2" if c == 100 else f"cH={c:g}"], "body.z", 2, 6) for c in cs]
    steps = [pks[i + 1]["equivalent_rms"] - pks[i]["equivalent_rms"] for i in range(3)]
    out.append(_claim(
        "C12", "the vibration amplitude in the main resonance increases with the tyre damping",
        "increases", ", ".join(f"cH {c:g}: {p['equivalent_rms']:.4g} m" for c, p in
                               zip(cs, pks, strict=True)),  # fmt: skip
        {"smallest_step_m": min(steps)},
        "the forward sweeps' 2–6 Hz body peak per tyre damping",
    ))
    b0, b100 = st.branches.get("cH=0"), st.branch
    fb0, fb100 = fb_difference(st.sweeps["cH=0"]), fb_difference(st.sweeps["A=0.2"])
    out.append(_claim(
        "C13", "the jump (hysteresis) appears once cH reaches 100 N·s/m", "from cH = 100",
        f"harmonic balance, A = 0.2 m: cH 0: {_fold_text(b0)}, cH 100: {_fold_text(b100)}; "
        f"forward/backward difference {100 * fb0:.3g} % / {100 * fb100:.3g} %",
        {"n_folds_ch0": n_folds(b0), "fb_ch0": fb0, "n_folds_ch100": n_folds(b100),
         "fb_ch100": fb100},
        "the fold pair of the main resonance with and without tyre damping",
    ))
    lo = [st.sweeps[k] for k in ("A=0.1 cH=0", "A=0.1", "A=0.1 cH=200")]
    main = [_peak(s, "body.z", 2, 6)["equivalent_rms"] for s in lo]
    subh = [_peak(s, "body.z", 10, 16)["equivalent_rms"] for s in lo]
    out.append(_claim(
        "C14", "A = 0.1 m: cH = 100 and 200 raise the main resonance but lower the subharmonic "
        "range", "raise main, lower subharmonic",
        f"main peak {', '.join(f'{x:.4g}' for x in main)} m; 10–16 Hz peak "
        f"{', '.join(f'{x:.4g}' for x in subh)} m (cH 0/100/200)",
        {"main_0": main[0], "main_100": main[1], "main_200": main[2], "sub_0": subh[0],
         "sub_100": subh[1], "sub_200": subh[2]},
        "the forward sweeps' body peaks in 2–6 Hz and 10–16 Hz at A = 0.1 m per tyre damping: "
        + ("both rise" if min(main[1:]) > main[0] else "the main peak does not rise")
        + " in the main range; " + ("both fall" if max(subh[1:]) < subh[0] else "they do not "
                                    "fall") + " in the subharmonic range",
    ))
    lf = st.liftoff
    out.append(_claim(
        "C15", "(a check of the printed model, not in the paper) the tyre only pushes",
        "bilateral polynomial tyre",
        f"the printed tyre pulls (contact force < 0, down to {lf['min_tyre_force_n']:.3g} N) at "
        f"{lf['tension_values']} of {lf['values']} frequencies (forward, A = 0.2 m); with "
        f"lift-off the regimes are {lf['liftoff_regimes']} and the body's equivalent rms "
        f"reaches {lf['liftoff_max_body_rms_m']:.3g} m",
        {"tension_values": lf["tension_values"]},
        "the printed model is checked as printed; a physical tyre leaves the road at this "
        "amplitude (the lift-off variant)",
    ))
    return out
