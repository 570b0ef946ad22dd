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
from ridelab.studies.report import Check, Claim, Report, Row, Table
from ridelab.studies.seed002_claims import (
    PAPER,
    PAPER_ORDER,
    RULES,
    _claims,
    _cusp,
    _forward,
    _peak,
    _qp_edge,
    critical_amplitude_verdict,
)

if TYPE_CHECKING:
    from ridelab.results import (
        BasinsResult,
        Branch,
        ModesResult,
        PeriodicOrbit,
        PeriodicResult,
        RegimeMapResult,
        SweepResult,
    )

__all__ = ["Seed002Study", "run_seed002", "write_seed002", "PAPER", "SETTINGS",
           "critical_amplitude_verdict"]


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
    #: harmonic-balance branches over 2–6 Hz for the jump claims: "A=0.1" (C9), "cH=0" (C13)
    branches: dict[str, Branch] = field(default_factory=dict)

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


def _f(x):
    return None if x is None or not np.isfinite(x) else float(x)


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
    say("harmonic-balance branches for the jump claims")
    hb = HB_HARMONICS["quick" if quick else "full"]
    jump_branches = {
        "A=0.1": rl.continuation(qc, "excitation.frequency_hz", 2.0, 6.0, amplitude=0.1,
                                 harmonics=hb),
        "cH=0": rl.continuation(qc.replace({"tyre.c": 0.0}), "excitation.frequency_hz", 2.0,
                                6.0, amplitude=0.2, harmonics=hb),
    }
    notes.append("Jumps (C7, C9, C13) are decided from the folds of harmonic-balance branches "
                 "(2–6 Hz at A = 0.1 m, and at cH = 0) and from forward/backward differences "
                 "of the sweeps where both are period-1, not from steep slopes.")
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
                      fold_curve=curve, branches=jump_branches)  # fmt: skip
    st.claims = _claims(st)
    return st


# --- files ---------------------------------------------------------------------------------
#: parameter paths in the library's figure labels, in words
WORDS = {"excitation.frequency_hz": "excitation frequency f", "frequency_hz": "frequency",
         "excitation.amplitude": "road amplitude A", "body.z_dot": "body velocity ẋ2",
         "wheel.z_dot": "wheel velocity ẋ1", "body.z": "body displacement x2",
         "wheel.z": "wheel displacement x1", "equivalent_rms": "equivalent rms"}  # fmt: skip
QP_LABEL = "paper: QP edges 4.95 Hz (forward) / 3.51 Hz (backward)"
CHAOS_LABEL = "paper: chaos in 10–14 Hz"
F1_LABEL = "paper: natural frequency f1 = 4.0132 Hz"
STATES_LABEL = "paper: printed initial state (x2, ẋ2)"


def _curves(ax, cases, study, quantity, measure="equivalent_rms"):
    for k, (name, label) in enumerate(cases):
        sw = study.sweeps[name]
        for b in sw.branches:
            ls = "-" if b.direction == "forward" else "--"
            ax.plot(b.values, getattr(b, measure)[quantity], ls, color=f"C{k}", lw=1,
                    label=f"ridelab {label} {b.direction}")  # fmt: skip
    ax.set_xlabel("excitation frequency f [Hz]")
    what = "equivalent rms (eq. 10)" if measure == "equivalent_rms" else measure
    ax.set_ylabel(f"{what} of {WORDS.get(quantity, quantity)} [m]")
    ax.grid(True, alpha=0.3)


def _paper_on_frequency_axes(fig, *, qp=False, chaos=False, f1=False):
    """The paper's printed frequencies on every axis of ``fig`` whose x is the excitation
    frequency (shared axes carry no label: all but the histories, spectra and phase planes):
    the QP edges, the chaos band and the first natural frequency."""
    from ridelab.plot.studies import paper_band, paper_levels

    for ax in fig.axes:
        xl = ax.get_xlabel()
        if any(w in xl for w in ("time", "harmonic", "displacement", "velocity")):
            continue  # an orbit's history or spectrum, a phase plane: not a frequency axis
        if qp:
            paper_levels(ax, [PAPER["qp_below_forward_hz"], PAPER["qp_below_backward_hz"]],
                         label=QP_LABEL, axis="x")
        if chaos:
            paper_band(ax, *PAPER["chaos_band_hz"], label=CHAOS_LABEL)
        if f1:
            paper_levels(ax, [PAPER["natural_frequencies_hz"][0]], label=F1_LABEL, axis="x",
                         ls=":")
        for line in ax.lines:  # the library's labels, said to be ridelab's
            lab = {"F": "forward", "B": "backward"}.get(line.get_label(), line.get_label())
            if not lab.startswith(("_", "paper", "ridelab")):
                line.set_label(f"ridelab {lab}")
        ax.legend(fontsize=6, ncol=2, loc="best")
    return fig


def _paper_state(ax, key):
    from ridelab.plot.studies import paper_points

    x = dict(zip(PAPER_ORDER, PAPER["initial_state_p1" if "P1" in key else "initial_state_qp"],
                 strict=True))
    paper_points(ax, [x["body.z"]], [x["body.z_dot"]], label=STATES_LABEL)
    ax.legend(fontsize=6)


def _figures(study: Seed002Study) -> list[tuple[str, object, str]]:
    """``(name, figure, caption)`` of every figure of the report; black: the paper's printed
    values (edges, bands, frequencies, states), coloured: ridelab."""
    from ridelab.plot._axes import panels
    from ridelab.plot.periodic import draw_portrait, draw_spectrum
    from ridelab.plot.studies import figure_regime_map, paper_band, paper_levels, relabel

    figs: list[tuple[str, object, str]] = []
    base = study.sweeps["A=0.2"]
    fig = relabel(base.plot(["body.z", "wheel.z"], kind="bifurcation"), WORDS)
    for line in (ln for a in fig.axes for ln in a.lines if ln.get_marker() == ","):
        line.set_marker(".")  # pixels vanish on a coarse grid: small dots
        line.set_markersize(2.5)
    figs.append(("fig3_bifurcation", _paper_on_frequency_axes(fig, qp=True, chaos=True),
                 "Fig. 3: forward and backward bifurcation diagrams (x2 = body displacement, x1 "
                 "= wheel displacement at t = kT), A = 0.2 m, cH = 100 N·s/m; black: the QP "
                 "edges and the chaos band the paper prints"))  # fmt: skip
    fig, ax = panels(4, ncol=2, width=5.5, height=3.4)
    for i, key in enumerate(("paper QP state", "paper P1 state")):
        r = study.initial_states.get(key)
        if r is None:
            continue
        draw_portrait(ax[2 * i], r, "body.z", label=f"ridelab from the {key}")
        ax[2 * i].set_title(f"{key} → {r.regime}", fontsize=9)
        _paper_state(ax[2 * i], key)
        draw_spectrum(ax[2 * i + 1], r, "body.z", f_max=30.0)
        ax[2 * i + 1].set_xlabel("frequency f [Hz]")
    figs.append(("fig4_5_initial_states", relabel(fig, WORDS), "Figs. 4–5: the paper's two "
                 "initial states at 4 Hz, order (x2, ẋ2, x1, ẋ1): phase portraits with the "
                 "Poincaré points (red) and the printed state (black diamond), and spectra"))
    fig = relabel(base.plot(["body.z", "wheel.z"], kind="amplitude"), WORDS)
    figs.append(("fig6_frequency_response",
                 _paper_on_frequency_axes(fig, qp=True, chaos=True, f1=True),
                 "Fig. 6: equivalent rms (eq. 10) and mean of x2 and x1, forward and backward, "
                 "jumps marked (arrows); black: the paper's QP edges, chaos band and first "
                 "natural frequency"))  # fmt: skip
    if study.branch is not None:
        fig = relabel(study.branch.plot(["body.z"], overlay=base), WORDS)
        figs.append(("hbm_branch", _paper_on_frequency_axes(fig, qp=True, f1=True),
                     f"Harmonic-balance branch (H = {study.branch.n_harmonics}) of the period-1 "
                     "orbit, A = 0.2 m: stable solid, unstable dashed, bifurcations marked, with "
                     "the forward and backward time-domain sweeps (triangles) over it; black: "
                     "the paper's QP edges and f1"))  # fmt: skip
    for key, cases, cap in (
        ("fig7_amplitudes", [("A=0.1", "A 0.1 m"), ("A=0.2", "A 0.2 m"), ("A=0.3", "A 0.3 m")],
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
        figs.append((key, _paper_on_frequency_axes(fig, f1=True),
                     cap + "; black: the paper's first natural frequency"))
    rm = study.regime_map
    rfig = figure_regime_map(rm, xlabel="excitation frequency f [Hz]",
                             ylabel="road amplitude A [m]",
                             title=f"{rm.model_name}: regimes over frequency × amplitude")
    caption = ("Regime map over frequency × amplitude, each row swept forward and backward "
               "with the state carried, every period its own colour; black: the critical "
               "amplitude ≈ 0.2 m and the chaos band 10–14 Hz the paper prints")
    for ax in rfig.axes:
        paper_levels(ax, [PAPER["critical_amplitude_m"]],
                     label="paper: critical amplitude ≈ 0.2 m")
        paper_band(ax, *PAPER["chaos_band_hz"], label=CHAOS_LABEL, over=True)
    if study.fold_curve is not None:
        curve = study.fold_curve
        amp, freq = _cusp(study)
        for ax in rfig.axes:
            ax.plot(curve.values["excitation.frequency_hz"], curve.values["excitation.amplitude"],
                    color="w", lw=1.6, label="ridelab fold curve (HB)")
            if amp is not None:
                ax.plot([freq], [amp], "w*", mec="k", ms=11, label=f"ridelab cusp {amp:.3g} m")
        caption += "; white: ridelab's fold curve of the main resonance and its cusp"
    for ax in rfig.axes:
        ax.legend(loc="upper right", fontsize=6, ncol=2)
    figs.append(("regime_map", rfig, caption))
    bfig = relabel(study.basins.plot(), WORDS)
    for key in ("paper QP state", "paper P1 state"):
        _paper_state(bfig.axes[0], key)
    figs.append(("basins_4hz", bfig, "Basins of attraction at 4 Hz, A = 0.2 m, over (x2, ẋ2) "
                 "with x1, ẋ1 at the static equilibrium; black diamonds: the paper's two printed "
                 "initial states"))
    return figs


def _report_claims(study: Seed002Study) -> list[Claim]:
    """Every claim (C1–C16) in the shared table, its status ``RULES[id](numbers)`` — the same
    claims and statuses as ``claims.csv`` and the command line."""
    return [Claim(f"{c['id']}: {c['claim']} (paper: {c['paper']})", None,
                  f"Computed: {c['computed']}. {c['reason']}".strip(), rule=RULES[c["id"]],
                  numbers=c["numbers"]) for c in study.claims]  # fmt: skip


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
    pairs = zip(study.modes.frequencies_hz, PAPER["natural_frequencies_hz"], strict=True)
    rep.table(Table("natural_frequencies", "Natural frequencies of the linear part (eq. 9)", [
        Row(f"mode {i + 1}", "Hz", float(f), p, digits=7, note="undamped eigenvalues of (M, "
            "K) about the origin; the paper prints 4 decimals")
        for i, (f, p) in enumerate(pairs)]))  # fmt: skip
    rep.claims(_report_claims(study))
    rep.checks(_report_checks(study))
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
