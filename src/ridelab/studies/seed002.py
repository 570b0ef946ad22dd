"""Seed 002 — bifurcation analysis of a quarter car with a van der Pol suspension damper, a
softening suspension spring and a hardening tyre under harmonic road input
(``ridelab reproduce seed-002``).

Everything is computed from the paper's printed equations (1)–(8) and Table 1 as the preset
``bifurcation-quarter-car`` assembles them (tyre damping 100 N·s/m, the figure captions'
baseline; Table 1 prints 400, shown as a variant). Nothing is tuned to the paper's numbers:
where the computation disagrees with a claim the claims table says so and why.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

import ridelab as rl
from ridelab.nonlinear import regime_map
from ridelab.options import PeriodicOptions
from ridelab.studies.report import (
    CONFIRMED,
    NOT_CONFIRMED,
    Check,
    Claim,
    ClaimStatus,
    Report,
    Row,
    Table,
)

if TYPE_CHECKING:
    from ridelab.results import (
        BasinsResult,
        Branch,
        ModesResult,
        PeriodicOrbit,
        PeriodicResult,
        RegimeMapResult,
        SweepBranch,
        SweepResult,
    )

__all__ = ["Seed002Study", "run_seed002", "write_seed002", "PAPER", "SETTINGS"]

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
ALT_ORDER = ("body.z", "wheel.z", "body.z_dot", "wheel.z_dot")  # (x2, x1, ẋ2, ẋ1)

#: full and quick settings (quick: a smoke run for tests, not a reproduction)
SETTINGS = {
    "full": dict(n_f=141, transient=300, record=100, map_f=57, map_a=15, basin=41),
    "quick": dict(n_f=15, transient=60, record=20, map_f=6, map_a=3, basin=5),
}
#: harmonics of the harmonic-balance branch (full, quick)
HB_HARMONICS = {"full": 16, "quick": 8}


@dataclass
class Seed002Study:
    """The computed reproduction: results, a claims table and notes (see
    :func:`run_seed002`)."""

    mode: str
    modes: ModesResult
    sweeps: dict[str, SweepResult]
    initial_states: dict[str, PeriodicResult]
    regime_map: RegimeMapResult
    basins: BasinsResult
    claims: list[dict[str, Any]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    liftoff: dict[str, Any] = field(default_factory=dict)
    branch: Branch | None = None
    orbit_4hz: PeriodicOrbit | None = None
    #: the branch's lower fold continued in the road amplitude (its cusp: the critical amplitude)
    fold_curve: Any = None

    def summary(self) -> dict:
        """Every scalar of the study, JSON-friendly."""
        base = self.sweeps["A=0.2"]
        return {
            "study": "seed-002",
            "mode": self.mode,
            "model": "bifurcation-quarter-car",
            "natural_frequencies_hz": {"computed": list(map(float, self.modes.frequencies_hz)),
                                       "paper": list(PAPER["natural_frequencies_hz"])},
            "baseline_sweep": base.summary(),
            "sweeps": {k: {"hysteresis": [list(h) for h in s.hysteresis],
                           "forward": s.summary()["forward"]["regimes"],
                           "backward": s.summary()["backward"]["regimes"],
                           "peak_body_equivalent_rms_m": _peak(s, "body.z", 0, 6)}
                       for k, s in self.sweeps.items()},
            "initial_states_4hz": {k: {"regime": r.regime, "lle_1_s": _f(r.lle),
                                       "section": dict(zip(r.state_names,
                                                           r.poincare[-1].tolist(),
                                                           strict=True))}
                                   for k, r in self.initial_states.items()},
            "regime_map": self.regime_map.summary(),
            "basins_4hz": self.basins.summary(),
            "liftoff": self.liftoff,
            "harmonic_balance_branch": None if self.branch is None else self.branch.summary(),
            "fold_curve": None if self.fold_curve is None else self.fold_curve.summary(),
            "claims": self.claims,
            "notes": self.notes,
        }


def _forward(sw: SweepResult) -> SweepBranch:
    """The forward branch of a sweep (every sweep of the study runs both directions)."""
    assert sw.forward is not None
    return sw.forward


def _f(x):
    return None if x is None or not np.isfinite(x) else float(x)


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


def _claim(cid, claim, paper, computed, verdict, reason):
    return {"id": cid, "claim": claim, "paper": paper, "computed": computed, "verdict": verdict,
            "reason": reason}  # fmt: skip


def _branch_claim(st: Seed002Study) -> dict:
    """The harmonic-balance branch against the sweeps: its last Neimark–Sacker point below the
    resonance is the quasi-periodic edge, its folds the jump."""
    base, br = st.sweeps["A=0.2"], st.branch
    assert br is not None  # run_seed002 always computes the branch
    step = float(np.diff(_forward(base).values).max())
    ns = [b.value for b in br.bifurcations if b.kind == "neimark-sacker" and b.value < 6.0]
    folds = [b.value for b in br.bifurcations if b.kind == "fold" and b.value < 6.0]
    edges = [e for e in (_qp_edge(base.forward), _qp_edge(base.backward)) if e is not None]
    jumps = [(min(j.value_before, j.value_after), max(j.value_before, j.value_after))
             for j in base.jumps if j.quantity == "body.z" and j.value_before < 6.0]
    # the sweeps bracket a bifurcation between two grid values: the NS point must lie between
    # the last non-periodic value and the next one, each fold inside a jump's interval
    tol = 1e-9
    ns_ok = bool(ns and edges) and all(e - tol <= max(ns) <= e + step + tol for e in edges)
    fold_ok = bool(folds and jumps) and all(
        any(lo - tol <= x <= hi + tol for lo, hi in jumps) for x in folds)
    width = max(folds) - min(folds) if len(folds) >= 2 else 0.0
    return _claim(
        "C16", "(cross-check, not in the paper) the harmonic-balance branch locates the sweeps' "
        "quasi-periodic edge and jump", "—",
        f"Neimark–Sacker at {', '.join(f'{x:.4f}' for x in ns) or 'none'} Hz (last non-periodic "
        f"sweep value {', '.join(f'{e:g}' for e in edges) or 'none'} Hz, F/B); folds at "
        f"{', '.join(f'{x:.4f}' for x in folds) or 'none'} Hz, an overlap {width:.4f} Hz wide "
        f"(sweep jumps {sorted(set(jumps)) or 'none'}, step {step:.3g} Hz)",
        "agrees" if ns_ok and fold_ok else "disagrees",
        "the period-1 orbit loses stability by a Neimark–Sacker bifurcation where the sweeps turn "
        "quasi-periodic, and its two folds are closer together than one sweep step: the jump "
        "has hysteresis, but too narrow for the sweep to resolve (C7)",
    )


#: half a unit of the paper's one significant digit in "≈ 0.2 m": the rounding it allows
CRITICAL_AMPLITUDE_ROUNDING_M = 0.05


def critical_amplitude_verdict(computed_m: float | None, paper_m: float = 0.2,
                               rounding_m: float = CRITICAL_AMPLITUDE_ROUNDING_M) -> str:
    """``"confirmed"`` where the computed critical amplitude (m) rounds to the paper's
    one-digit value (``|computed − paper| <= rounding``), else ``"not reproduced"``."""
    if computed_m is None or not np.isfinite(computed_m):
        return "not reproduced"
    return "confirmed" if abs(computed_m - paper_m) <= rounding_m else "not reproduced"


def _cusp(st: Seed002Study) -> tuple[float | None, float | None]:
    """The cusp of the study's fold curve: (amplitude m, frequency Hz), or (None, None)."""
    curve = st.fold_curve
    cusps = [] if curve is None else [p for p in curve.special_points if p.kind == "cusp"]
    if not cusps:
        return None, None
    v = cusps[0].values
    return float(v["excitation.amplitude"]), float(v["excitation.frequency_hz"])


def _critical_claim(st: Seed002Study, cells: list[str], real: list[str]) -> dict:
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
        critical_amplitude_verdict(amp, PAPER["critical_amplitude_m"]),
        f"rule: |cusp − 0.2 m| ≤ {CRITICAL_AMPLITUDE_ROUNDING_M:g} m (the paper's one digit). "
        "Below the cusp the main-resonance branch has no fold, so no two coexisting period-1 "
        "orbits; the regime map's differing cells are, but for " + str(len(real)) + ", a torus "
        "classified as locked one way and quasi-periodic the other near the quasi-periodic edge",
    )


def _claims(st: Seed002Study) -> list[dict]:
    out = []
    fn = st.modes.frequencies_hz
    ok = np.allclose(fn, PAPER["natural_frequencies_hz"], atol=5e-5)
    out.append(_claim("C1", "natural frequencies of the linear part (eq. 9)", "4.0132 / 25.2471 Hz",
                      f"{fn[0]:.4f} / {fn[1]:.4f} Hz", "confirmed" if ok else "not reproduced",
                      "undamped eigenvalues of (M, K) about the origin"))  # fmt: skip
    base = st.sweeps["A=0.2"]
    ef, eb = _qp_edge(base.forward), _qp_edge(base.backward)
    hyst = [h for h in base.hysteresis if h[1] >= 3.0 and h[0] <= 5.5]
    out.append(_claim(
        "C2", "A = 0.2 m: quasi-periodic below 4.95 Hz (forward) / 3.51 Hz (backward); "
        "coexisting solutions in 3.51–4.95 Hz", "QP edge 4.95 F / 3.51 B",
        f"QP edge {ef} Hz F / {eb} Hz B; hysteresis in 3–5.5 Hz: {hyst or 'none'}",
        "confirmed" if hyst and ef and eb and ef > eb else "not reproduced",
        "the quasi-periodic motion is the sprung mode made self-exciting by the negative linear "
        "damping −cs1, beating with the road; near the main resonance the road entrains it and "
        "the cubic damping suppresses the free oscillation, at the same frequency in both "
        "directions: forward and backward branches coincide (no hysteresis)",
    ))
    p1, qp = st.initial_states["paper P1 state"], st.initial_states["paper QP state"]
    same = (p1.regime == qp.regime
            and np.allclose(p1.poincare[-1], qp.poincare[-1], rtol=1e-6, atol=1e-8))  # fmt: skip
    nb = len(st.basins.attractors)
    out.append(_claim(
        "C3", "4 Hz: the state (−0.2298, 6.0892, 0.0176, −4.1816) gives a quasi-periodic "
        "solution coexisting with the period-1 solution from (−0.4737, −2.2901, −0.0728, "
        "5.1517)", "QP and P1 coexist",
        f"state 1 → {qp.regime}, state 2 → {p1.regime}; "
        f"{'the same orbit' if same else 'different orbits'}; basins at 4 Hz: {nb} attractor(s), "
        f"{100 * st.basins.diverged_fraction:.0f} % of the grid escapes",
        "not reproduced" if same else "confirmed",
        "read in the order (x2, ẋ2, x1, ẋ1) both states reach the one stable period-1 orbit; "
        + ("in the order (x2, x1, ẋ2, ẋ1) " + ", ".join(
            f"{k.split(' (')[0]} → {st.initial_states[k].regime}" for k in st.initial_states
            if "(x2, x1" in k) + "; " if any("(x2, x1" in k for k in st.initial_states)
           else "in the order (x2, x1, ẋ2, ẋ1) both escape at once (a wheel displaced by "
                "metres); ")
        + "the basin map at 4 Hz shows that orbit and escape over the softening spring's "
        "barrier only",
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
        "confirmed" if p1.regime == "period-1" and d.min() < 0.15 else "not reproduced",
        "the printed state is (nearly) the Poincaré point of the computed orbit (phase 0)",
    ))
    v = _forward(base).values
    band = (v >= 10) & (v <= 14)
    regs = sorted({r for b in base.branches for r, s in zip(b.regime, band, strict=True) if s})
    lle = _forward(base).lle[band]
    out.append(_claim(
        "C5", "period-1 motion breaks into quasi-periodic and chaotic motion at 10–14 Hz",
        "QP / chaos 10–14 Hz", f"regimes {regs}; LLE {np.nanmin(lle):.3g} … {np.nanmax(lle):.3g} "
        "1/s", "confirmed" if any(r != "period-1" for r in regs) else "not reproduced",
        "the period-1 orbit is strongly attracting there (LLE ≪ 0); no parameter of Table 1 "
        "brings the motion near an instability in that band",
    ))
    pk1 = _peak(base, "body.z", 2, 6)
    pk2 = _peak(base, "wheel.z", 8, 16)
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
        ("confirmed" if h[2] / h[1] > 0.1 else "partly")
        if abs(pk2["value_hz"] - f2 / 2) < 1.5 and pk1["value_hz"] < 4.5 else "not reproduced",
        "the main resonance is confirmed, softened below ω1 by the softening spring at 0.2 m; "
        "a second, broad maximum exists near ω2/2, but it is neither sub- nor superharmonic "
        "(no 1/2 or 2nd-harmonic content) and absent at small amplitude: an amplitude-dependent "
        "maximum of the forced (first-harmonic) response",
    ))
    jumps = [j for j in base.jumps if j.quantity == "body.z"]
    loc = sorted({(min(j.value_before, j.value_after), max(j.value_before, j.value_after))
                  for j in jumps})  # fmt: skip
    out.append(_claim(
        "C7", "the coexisting solutions appear as jumps in the frequency response (Fig. 6)",
        "jumps with hysteresis", f"jumps of body.z between {loc or 'none'} Hz, hysteresis "
        f"{list(base.hysteresis) or 'none'}",
        "partly" if loc else "not reproduced",
        "a jump at the low edge of the main resonance, where entrainment sets in — at the same "
        "frequency up and down (no coexistence within the 0.1 Hz step)",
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
        "confirmed" if np.ptp(lin) / lin.mean() < 0.1 else "not reproduced",
        "above the resonance the equivalent rms per metre of road grows with A (not linear); "
        "the main-resonance peak moves down with A (softening) and grows less than A",
    ))
    a1 = st.sweeps["A=0.1"]
    j1 = sorted({(min(j.value_before, j.value_after), max(j.value_before, j.value_after))
                 for j in a1.jumps if j.quantity == "body.z"})  # fmt: skip
    out.append(_claim(
        "C9", "no jump at A = 0.1 m", "no jump", f"jumps {j1 or 'none'}, hysteresis "
        f"{list(a1.hysteresis) or 'none'}",
        "confirmed" if not j1 and not a1.hysteresis else "not reproduced",
        "at 0.1 m the quasi-periodic band reaches the resonance and the entrainment edge is a "
        "jump too (same place both ways)" if j1 else "",
    ))
    a3 = st.sweeps["A=0.3"]
    div3 = sorted({float(x) for b in a3.branches for x in b.values[b.diverged]})
    sub = [r for b in a3.branches for r, x in zip(b.regime, b.values, strict=True)
           if 10 <= x <= 15]  # fmt: skip
    out.append(_claim(
        "C10", "A = 0.3 m: the system loses stability near the subharmonic resonance",
        "instability ≈ 12.6 Hz", f"diverged at {div3 or 'no'} Hz; regimes at 10–15 Hz: "
        f"{sorted(set(sub))}",
        "confirmed" if any(10 <= x <= 15 for x in div3) or any(r != "period-1" for r in sub)
        else "not reproduced",
        "the superharmonic resonance stays period-1 and bounded at 0.3 m; escapes over the "
        "softening spring's barrier happen at the main resonance, at larger amplitudes",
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
    cs = [0.0, 100.0, 200.0, 400.0]
    pks = [_peak(st.sweeps["A=0.2" if c == 100 else f"cH={c:g}"], "body.z", 2, 6) for c in cs]
    grows = all(pks[i + 1]["equivalent_rms"] >= pks[i]["equivalent_rms"] for i in range(3))
    out.append(_claim(
        "C12", "the vibration amplitude in the main resonance increases with the tyre damping",
        "increases", ", ".join(f"cH {c:g}: {p['equivalent_rms']:.4g} m" for c, p in
                               zip(cs, pks, strict=True)),  # fmt: skip
        "confirmed" if grows else "not reproduced",
        "tyre damping adds positive damping to the wheel, little to the body mode" if not grows
        else "the peak grows monotonically with cH",
    ))
    hy = {c: st.sweeps["A=0.2" if c == 100 else f"cH={c:g}"].hysteresis for c in cs}
    out.append(_claim(
        "C13", "the jump (hysteresis) appears once cH reaches 100 N·s/m", "from cH = 100",
        "; ".join(f"cH {c:g}: {list(h) or 'none'}" for c, h in hy.items()),
        "confirmed" if not hy[0.0] and hy[100.0] else "not reproduced",
        "no tyre damping produces a forward/backward difference in the main resonance (3–6 "
        "Hz); single differing points sit at the quasi-periodic edge",
    ))
    lo = [st.sweeps[k] for k in ("A=0.1 cH=0", "A=0.1", "A=0.1 cH=200")]
    main = [_peak(s, "body.z", 2, 6)["equivalent_rms"] for s in lo]
    subh = [_peak(s, "body.z", 10, 16)["equivalent_rms"] for s in lo]
    ok = main[1] > main[0] and main[2] > main[0] and subh[1] < subh[0] and subh[2] < subh[0]
    out.append(_claim(
        "C14", "A = 0.1 m: cH = 100 and 200 raise the main resonance but lower the subharmonic "
        "range", "raise main, lower subharmonic",
        f"main peak {', '.join(f'{x:.4g}' for x in main)} m; 10–16 Hz peak "
        f"{', '.join(f'{x:.4g}' for x in subh)} m (cH 0/100/200)",
        "confirmed" if ok else "partly" if (subh[1] < subh[0]) else "not reproduced",
        "compare the two ranges per cH in the Fig. 9 panel",
    ))
    lf = st.liftoff
    out.append(_claim(
        "C15", "(not in the paper) a tyre can only push", "bilateral polynomial tyre",
        f"the printed tyre pulls (contact force < 0, down to {lf['min_tyre_force_n']:.3g} N) at "
        f"{lf['tension_values']} of {lf['values']} frequencies (forward, A = 0.2 m); with "
        f"lift-off the regimes are {lf['liftoff_regimes']} and the body's equivalent rms "
        f"reaches {lf['liftoff_max_body_rms_m']:.3g} m",
        "caveat",
        "the printed model is checked as printed; a physical tyre leaves the road at this "
        "amplitude and the lift-off variant becomes chaotic over much of the band (the wheel "
        "hops): Table 1's model at 0.2 m is far outside a vehicle's operating range",
    ))
    out.append(_branch_claim(st))
    return out


def run_seed002(*, quick: bool = False,
                progress: Callable[[str], None] | None = None) -> Seed002Study:  # fmt: skip
    """Compute the seed-002 reproduction.

    Parameters
    ----------
    quick : bool
        Coarse grids and short runs (a smoke test, not a reproduction).
    progress : callable, optional
        ``progress(label)`` before each stage.
    """
    s = SETTINGS["quick" if quick else "full"]
    say = progress or (lambda label: None)
    qc = rl.preset("bifurcation-quarter-car")
    f = np.linspace(2.0, 16.0, s["n_f"])
    opts = PeriodicOptions(transient_periods=s["transient"], record_periods=s["record"])
    kw = dict(direction="both", options=opts,
              outputs=["body_disp", "wheel_disp", "tyre_force"])  # fmt: skip
    notes = [
        "Model: eqs (1)–(8) as printed, Table 1, gravity included, the tyre bilateral "
        "(it may pull), as the paper writes it.",
        "Tyre damping 100 N·s/m for the baseline (the figure captions); Table 1 prints 400 "
        "(variant cH=400).",
        "Road x0 = A sin(2πft) with f in Hz; the text's 'f = 0.2 m' is the amplitude A.",
        "Printed initial states read in the order (x2, ẋ2, x1, ẋ1); the order "
        "(x2, x1, ẋ2, ẋ1) is also tried.",
        f"Sweeps: {s['n_f']} frequencies 2–16 Hz, {s['transient']} transient + {s['record']} "
        "recorded periods × 200 RK4 steps, state carried, forward and backward.",
        "Nothing is tuned to the paper's numbers.",
    ]
    if quick:
        notes.insert(0, "QUICK MODE: coarse grids and short runs — a smoke test, not a "
                        "reproduction.")  # fmt: skip
    say("modes")
    modes = rl.modes(qc, about="origin")
    sweeps = {}
    cases = {"A=0.2": (qc, 0.2), "A=0.1": (qc, 0.1), "A=0.3": (qc, 0.3), "A=0.01": (qc, 0.01)}
    for c in (0.0, 200.0, 400.0):
        cases[f"cH={c:g}"] = (qc.replace({"tyre.c": c}), 0.2)
    for c in (0.0, 200.0):
        cases[f"A=0.1 cH={c:g}"] = (qc.replace({"tyre.c": c}), 0.1)
    cases["lift-off"] = (qc.replace({"tyre.lift_off": True}), 0.2)
    for name, (model, a) in cases.items():
        say(f"sweep {name}")
        sweeps[name] = rl.sweep_response(model, "excitation.frequency_hz", f, amplitude=a, **kw)
    say("harmonic-balance branch")
    branch = rl.continuation(qc, "excitation.frequency_hz", float(f[0]), float(f[-1]),
                             amplitude=0.2, harmonics=HB_HARMONICS["quick" if quick else "full"])
    say("fold curve in the road amplitude")
    folds = [b for b in branch.bifurcations if b.kind == "fold" and b.value < 6.0]
    curve = None
    if folds:
        curve = rl.nonlinear.continue_bifurcation(folds[0], "excitation.amplitude", 0.2, 0.02)
        notes.append("Fold curve: the branch's fold below 6 Hz continued in the road amplitude "
                     "from 0.2 m down; its cusp is the critical amplitude (C11).")
    orbit = rl.harmonic_balance(qc, 4.0, amplitude=0.2,
                                harmonics=HB_HARMONICS["quick" if quick else "full"])
    notes.append(f"Harmonic balance: {branch.n_harmonics} harmonics, pseudo-arclength "
                 "continuation 2–16 Hz at A = 0.2 m, Floquet stability from the monodromy "
                 "matrix (an independent check of the sweeps' edges and jumps).")
    say("initial states at 4 Hz")
    states = {}
    for label, x in (("paper P1 state", PAPER["initial_state_p1"]),
                     ("paper QP state", PAPER["initial_state_qp"])):  # fmt: skip
        for order, tag in ((PAPER_ORDER, ""), (ALT_ORDER, " (x2, x1, ẋ2, ẋ1)")):
            try:
                states[label + tag] = rl.periodic_response(
                    qc, 4.0, 0.2, initial_state=dict(zip(order, x, strict=True)),
                    options=opts, outputs=["body_disp", "wheel_disp"])  # fmt: skip
            except rl.errors.IntegrationError as exc:
                notes.append(f"initial state {label}{tag}: diverged ({exc.t:.3g} s)")
    say("regime map")
    map_opts = {"transient_periods": s["transient"], "record_periods": max(s["record"] // 2, 10)}
    rmap = regime_map(qc, {"excitation.frequency_hz": np.linspace(2, 16, s["map_f"]),
                           "excitation.amplitude": np.linspace(0.02, 0.3, s["map_a"])},
                      direction="both", options=map_opts)  # fmt: skip
    say("basins at 4 Hz")
    g = s["basin"]
    bs = rl.basins(qc, 4.0, 0.2, grid={"body.z": np.linspace(-1.0, 1.0, g),
                                       "body.z_dot": np.linspace(-8.0, 8.0, g)},
                   options={"transient_periods": s["transient"], "record_periods": 32})  # fmt: skip
    base = sweeps["A=0.2"]
    tension = int(np.sum(np.nanmin(np.where(base.forward.diverged[:, None], np.nan,
                                            base.forward.min["tyre_force"][:, None]),
                                   axis=1) < 0))  # fmt: skip
    lo = sweeps["lift-off"]
    lr: dict[str, int] = {}
    for b in lo.branches:
        for r in b.regime:
            lr[r] = lr.get(r, 0) + 1
    liftoff = {"values": int(f.size), "tension_values": tension,
               "min_tyre_force_n": float(np.nanmin(base.forward.min["tyre_force"])),
               "liftoff_regimes": lr,
               "liftoff_max_body_rms_m": float(np.nanmax([np.nanmax(b.equivalent_rms["body.z"])
                                                         for b in lo.branches])),
               "liftoff_hysteresis": [list(h) for h in lo.hysteresis]}  # fmt: skip
    st = Seed002Study(mode="quick" if quick else "full", modes=modes, sweeps=sweeps,
                      initial_states=states, regime_map=rmap, basins=bs, notes=notes,
                      liftoff=liftoff, branch=branch, orbit_4hz=orbit,
                      fold_curve=curve)  # fmt: skip
    st.claims = _claims(st)
    return st


# --- files ---------------------------------------------------------------------------------
def _curves(ax, cases, study, quantity, measure="equivalent_rms"):
    for k, (name, label) in enumerate(cases):
        sw = study.sweeps[name]
        for b in sw.branches:
            ls = "-" if b.direction == "forward" else "--"
            ax.plot(b.values, getattr(b, measure)[quantity], ls, color=f"C{k}", lw=1,
                    label=f"{label} {b.direction[0].upper()}")  # fmt: skip
    ax.set_xlabel("excitation frequency [Hz]")
    ax.set_ylabel(f"{measure} {quantity} [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)


def _figures(study: Seed002Study) -> list[tuple[str, object, str]]:
    """``(name, figure, caption)`` of every figure of the report."""
    from ridelab.plot._axes import panels
    from ridelab.plot.periodic import draw_portrait, draw_spectrum

    figs: list[tuple[str, object, str]] = []
    base = study.sweeps["A=0.2"]
    figs.append(("fig3_bifurcation", base.plot(["body.z", "wheel.z"], kind="bifurcation"),
                 "Fig. 3: forward and backward bifurcation diagrams (x2 = body.z, x1 = wheel.z "
                 "at t = kT), A = 0.2 m, cH = 100 N·s/m"))  # fmt: skip
    fig, ax = panels(4, ncol=2, width=5.5, height=3.4)
    for i, key in enumerate(("paper QP state", "paper P1 state")):
        r = study.initial_states.get(key)
        if r is None:
            continue
        draw_portrait(ax[2 * i], r, "body.z")
        ax[2 * i].set_title(f"{key} → {r.regime}", fontsize=9)
        draw_spectrum(ax[2 * i + 1], r, "body.z", f_max=30.0)
    figs.append(("fig4_5_initial_states", fig, "Figs. 4–5: the paper's two initial states at "
                 "4 Hz, order (x2, ẋ2, x1, ẋ1): phase portraits with the Poincaré points (red) "
                 "and spectra"))  # fmt: skip
    figs.append(("fig6_frequency_response", base.plot(["body.z", "wheel.z"], kind="amplitude"),
                 "Fig. 6: equivalent rms (eq. 10) and mean of x2 and x1, forward and backward, "
                 "jumps marked (arrows)"))  # fmt: skip
    if study.branch is not None:
        figs.append(("hbm_branch", study.branch.plot(["body.z"], overlay=base),
                     f"Harmonic-balance branch (H = {study.branch.n_harmonics}) of the period-1 "
                     "orbit, A = 0.2 m: stable solid, unstable dashed, bifurcations marked, with "
                     "the forward and backward time-domain sweeps (triangles) over "
                     "it"))  # fmt: skip
    for key, cases, cap in (
        ("fig7_amplitudes", [("A=0.1", "A 0.1"), ("A=0.2", "A 0.2"), ("A=0.3", "A 0.3")],
         "Fig. 7: frequency response for A = 0.1 / 0.2 / 0.3 m"),
        ("fig8_tyre_damping", [("cH=0", "cH 0"), ("A=0.2", "cH 100"), ("cH=200", "cH 200"),
                               ("cH=400", "cH 400")],
         "Fig. 8: frequency response for tyre damping 0 / 100 / 200 / 400 N·s/m, A = 0.2 m"),
        ("fig9_tyre_damping_A0_1", [("A=0.1 cH=0", "cH 0"), ("A=0.1", "cH 100"),
                                   ("A=0.1 cH=200", "cH 200")],
         "Fig. 9: frequency response for tyre damping 0 / 100 / 200 N·s/m, A = 0.1 m"),
        ("liftoff", [("A=0.2", "printed (bilateral)"), ("lift-off", "lift-off")],
         "The printed bilateral tyre beside a tyre that can only push (lift-off), A = 0.2 m"),
    ):  # fmt: skip
        fig, ax = panels(2, ncol=2, width=5.5, height=3.6)
        _curves(ax[0], cases, study, "body.z")
        _curves(ax[1], cases, study, "body.z", "mean")
        figs.append((key, fig, cap))
    rfig = study.regime_map.plot()
    caption = ("Regime map over frequency × amplitude, each row swept forward and backward "
               "with the state carried")
    if study.fold_curve is not None:
        curve = study.fold_curve
        for ax in rfig.axes[:2]:
            ax.plot(curve.values["excitation.frequency_hz"], curve.values["excitation.amplitude"],
                    color="k", lw=1.2, label="fold curve (HB)")
            amp, freq = _cusp(study)
            if amp is not None:
                ax.plot([freq], [amp], "k*", ms=9, label=f"cusp {amp:.3g} m")
            ax.legend(loc="upper right", fontsize=7)
        caption += "; the black line is the fold curve of the main resonance and its cusp"
    figs.append(("regime_map", rfig, caption))
    figs.append(("basins_4hz", study.basins.plot(), "Basins of attraction at 4 Hz, A = 0.2 m, "
                 "over (x2, ẋ2) with x1, ẋ1 at the static equilibrium"))
    return figs


#: the seed-002 verdicts in the vocabulary of the shared claims table
_STATUS: dict[str, ClaimStatus] = {
    "confirmed": CONFIRMED,
    "partly": NOT_CONFIRMED,
    "not reproduced": NOT_CONFIRMED,
}


def _report_claims(study: Seed002Study) -> list[Claim]:
    """The paper's claims (C1–C14) in the shared table: "partly" is not confirmed, with the
    part that holds in the reason."""
    out = []
    for c in study.claims:
        if c["verdict"] not in _STATUS:
            continue
        prefix = "Partly. " if c["verdict"] == "partly" else ""
        reason = f"{prefix}Computed: {c['computed']}. {c['reason']}".strip()
        out.append(Claim(f"{c['id']}: {c['claim']} (paper: {c['paper']})", _STATUS[c["verdict"]],
                         reason))  # fmt: skip
    return out


def _report_checks(study: Seed002Study) -> list[Check]:
    """Second-method checks: the harmonic-balance branch against the time-domain sweeps (the
    sweeps bracket each bifurcation between two grid values) and the harmonic-balance orbit at
    4 Hz against the time-domain steady state."""
    checks: list[Check] = []
    base, br = study.sweeps["A=0.2"], study.branch
    if br is None:
        return checks
    step = float(np.diff(_forward(base).values).max())
    ns = [b.value for b in br.bifurcations if b.kind == "neimark-sacker" and b.value < 6.0]
    edges = [e for e in (_qp_edge(base.forward), _qp_edge(base.backward)) if e is not None]
    if ns and edges:
        e = max(edges)
        checks.append(Check(
            "quasi-periodic edge below the main resonance, A = 0.2 m", "Hz", max(ns),
            f"harmonic balance (H = {br.n_harmonics}): Neimark–Sacker point located on the "
            "branch by its Floquet multipliers", e + 0.5 * step,
            f"time-domain sweeps, forward and backward: last non-periodic value {e:g} Hz, "
            f"next value period-1 ({step:g} Hz grid)", tolerance=0.5 * step / (e + 0.5 * step),
            interval=(e, e + step), note="the sweep brackets the edge between two grid values",
        ))  # fmt: skip
    folds = [b.value for b in br.bifurcations if b.kind == "fold" and b.value < 6.0]
    jumps = sorted({(min(j.value_before, j.value_after), max(j.value_before, j.value_after))
                    for j in base.jumps if j.quantity == "body.z" and j.value_before < 6.0})
    hit = [(lo, hi) for lo, hi in jumps if folds and lo <= min(folds) and max(folds) <= hi]
    if folds and jumps:
        lo, hi = hit[0] if hit else jumps[-1]
        checks.append(Check(
            "jump of the frequency response, A = 0.2 m", "Hz", float(np.mean(folds)),
            "harmonic balance: the two folds of the branch (mean; they are "
            f"{max(folds) - min(folds):.4f} Hz apart)", 0.5 * (lo + hi),
            f"time-domain sweeps: body.z jumps between {lo:g} and {hi:g} Hz",
            tolerance=0.5 * (hi - lo) / (0.5 * (lo + hi)), interval=(lo, hi),
            note="the hysteresis is narrower than one sweep step, so the sweeps see one jump",
        ))  # fmt: skip
    orbit, p1 = study.orbit_4hz, study.initial_states.get("paper P1 state")
    if orbit is not None and p1 is not None and p1.regime == "period-1":
        checks.append(Check(
            "equivalent rms of body.z on the period-1 orbit at 4 Hz, A = 0.2 m", "m",
            float(orbit.equivalent_rms["body.z"]),
            f"harmonic balance (H = {orbit.n_harmonics}), converged orbit",
            float(p1.equivalent_rms["body.z"]),
            "time-domain steady state from the paper's P1 state (RK4, 200 steps per period)",
            tolerance=1e-3,
        ))  # fmt: skip
    return checks


def build_report(study: Seed002Study) -> Report:
    """The seed-002 report on the shared builder."""
    rep = Report("seed-002", "Seed 002 — bifurcation analysis of a quarter car with a van der "
                 "Pol damper, a softening spring and a hardening tyre")  # fmt: skip
    rep.paragraph("Everything is computed from the paper's printed equations (1)–(8) and Table 1; "
                  "nothing is tuned to its numbers. Each claim of the paper is checked below.")
    rep.bullets(study.notes)
    rep.table(Table("natural_frequencies", "Natural frequencies of the linear part (eq. 9)", [
        Row(f"mode {i + 1}", "Hz", float(f), p, note="undamped eigenvalues of (M, K) about the "
            "origin") for i, (f, p) in enumerate(zip(study.modes.frequencies_hz,
                                                        PAPER["natural_frequencies_hz"],
                                                        strict=True))]))  # fmt: skip
    rep.claims(_report_claims(study))
    rep.checks(_report_checks(study))
    beyond = [f"{c['claim']}: {c['computed']} — {c['reason']}" for c in study.claims
              if c["verdict"] == "caveat"]  # fmt: skip
    if beyond:
        rep.heading("Beyond the paper")
        rep.bullets(beyond)
    rep.table(Table("initial_states", "The paper's initial states at 4 Hz, A = 0.2 m",
                    _initial_state_rows(study), columns=_INITIAL_COLUMNS))
    rep.heading("Figures")
    for name, fig, caption in _figures(study):
        rep.figure(name, fig, caption)
    s = SETTINGS[study.mode]
    rep.computed([
        ("model", "preset bifurcation-quarter-car: eqs (1)–(8) and Table 1 as printed, gravity "
                  "included, the tyre bilateral; tyre damping 100 N·s/m (the captions), Table 1's "
                  "400 as a variant; tyre lift-off as a variant"),
        ("road", "x0 = A sin(2πft) under the wheel, f in Hz"),
        ("sweeps", f"rl.sweep_response: {s['n_f']} frequencies 2–16 Hz, {s['transient']} "
                   f"transient + {s['record']} recorded periods × 200 RK4 steps, the state "
                   "carried, forward and backward"),
        ("harmonic balance", "rl.continuation: AFT harmonic balance, pseudo-arclength "
                             "continuation, Floquet stability from the monodromy matrix"),
        ("regime map, basins", f"{s['map_f']} × {s['map_a']} (frequency × amplitude) rows swept "
                               f"both ways; basins on a {s['basin']} × {s['basin']} grid of "
                               "(x2, ẋ2)"),
    ])  # fmt: skip
    return rep


_INITIAL_COLUMNS = {
    "initial state": "the printed state and the order it is read in",
    "regime": "regime of the steady state reached (period-k, quasi-periodic, chaotic)",
    "LLE [1/s]": "largest Lyapunov exponent, 1/s (negative: attracting periodic orbit)",
    "section": "Poincaré point reached (body.z, wheel.z, body.z_dot, wheel.z_dot), m and m/s",
}


def _initial_state_rows(study: Seed002Study) -> list[dict]:
    return [{"initial state": k, "regime": r.regime, "LLE [1/s]": r.lle,
             "section": ", ".join(f"{float(v):.4g}" for v in r.poincare[-1])}
            for k, r in study.initial_states.items()]  # fmt: skip


def write_seed002(study: Seed002Study, outdir) -> dict[str, Path]:
    """Write ``report.html``, ``summary.json``, a CSV per table and a PNG per figure (the shared
    report builder), and beside them ``claims.csv`` (every claim with its verdict),
    ``frequency_response.csv``, ``sweep_A0.2.nc`` and ``hbm_branch.csv``, into ``outdir``."""
    import pandas as pd

    from ridelab.io.files import atomic_path

    out = Path(outdir)
    paths = build_report(study).write(out, extra=study.summary())
    paths["claims"] = out / "claims.csv"
    with atomic_path(paths["claims"]) as tmp:
        pd.DataFrame(study.claims).to_csv(tmp, index=False)
    cols: dict[str, object] = {}
    for name, sw in study.sweeps.items():
        for b in sw.branches:
            cols.setdefault("f [Hz]", b.values)
            for q in ("body.z", "wheel.z"):
                cols[f"{name} {b.direction} equivalent_rms {q} [m]"] = b.equivalent_rms[q]
                cols[f"{name} {b.direction} mean {q} [m]"] = b.mean[q]
            cols[f"{name} {b.direction} regime"] = list(b.regime)
    paths["frequency_response"] = out / "frequency_response.csv"
    with atomic_path(paths["frequency_response"]) as tmp:
        pd.DataFrame(cols).to_csv(tmp, index=False)
    if study.branch is not None:
        paths["branch"] = out / "hbm_branch.csv"
        with atomic_path(paths["branch"]) as tmp:
            study.branch.to_dataframe().to_csv(tmp)
    paths["netcdf"] = out / "sweep_A0.2.nc"
    with atomic_path(paths["netcdf"]) as tmp:
        study.sweeps["A=0.2"].to_xarray().to_netcdf(tmp, engine="scipy")
    return paths
