"""Seed 001 — vibration of a bounce–pitch half car with nonlinear spring, damper and mass on a
two-slope random road, and the active (PID) half car against the passive one (Kadam et al.),
reproduced (``ridelab reproduce seed-001``).

The paper prints equations and figures but no parameter values and no numbers, so every value
is inferred (preset ``bounce-pitch-half-car``: the left half of seed 004's Hyundai Elantra,
seed 004's polynomial laws on the front suspension) and the study shows what the model gives:

1. every variant (linear, spring, damper, mass) on the two-slope road in the time domain (a
   realization), by Monte Carlo (per-realization means, standard deviations and RMS with 99 %
   intervals) and by Gaussian equivalent linearization (means from the mean element forces),
   side by side; the equivalent linearization on a truncated frequency grid shows why it once
   looked 50 % off in pitch acceleration;
2. the paper's conclusion that the active half car (HAVSS with PID control) vibrates less in
   bounce and pitch than the passive one — with the gains stated as chosen, and the actuator
   force and working space it costs, in the time and the frequency domain.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ridelab.intervals import mean_interval, rms_interval
from ridelab.model.presets import BOUNCE_PITCH_PID, preset
from ridelab.road import synthesize, two_slope
from ridelab.spectral import equivalent_linearization, random_response
from ridelab.studies import verdicts as V
from ridelab.studies.common import faded, run_with_settings
from ridelab.timedomain import Dopri5, monte_carlo, simulate

if TYPE_CHECKING:
    from ridelab.results import EquivalentLinearization, RandomResponse

__all__ = ["SETTINGS", "VARIANTS", "Seed001Study", "run_seed001", "write_seed001"]

VARIANTS = {
    "linear": "linear springs and dampers",
    "nl-spring": "front spring k0 + k1 x + k2 x² + k3 x³ (seed 004's law)",
    "nl-damper": "front damper c1 ẋ + c2 ẋ², bump stiffer (seed 004's law)",
    "nl-mass": "bounce mass 440.4 − 27.42 r + 20.22 r² kg (seed 004's, doubled)",
}
OUTPUTS = ("body_acc_cg", "pitch_acc", "body_disp_cg", "pitch", "sws_front", "sws_rear",
           "body_acc_front", "body_acc_rear")  # fmt: skip
HEADLINE = ("body_acc_cg", "pitch_acc", "body_disp_cg", "pitch", "sws_front")
PSD_OUTPUTS = ("body_disp_cg", "pitch", "body_acc_cg", "pitch_acc")
#: run settings (quick: a smoke run for tests, not a reproduction)
SETTINGS = {
    "full": {"road_class": "B", "speed": 20.0, "n": 16, "duration": 60.0, "discard": 5.0,
             "dt": 1e-3, "n_f": 6000, "seed": 1, "truncated_f_max": 25.0},
    "quick": {"road_class": "B", "speed": 20.0, "n": 3, "duration": 20.0, "discard": 5.0,
              "dt": 1e-3, "n_f": 2000, "seed": 1, "truncated_f_max": 25.0},
}  # fmt: skip


@dataclass(frozen=True)
class Ensemble:
    """Per-realization statistics of a Monte Carlo ensemble (kept record ``t >= discard``).

    Attributes
    ----------
    means, ms : dict of str to ndarray, shape (n,)
        Time mean and mean square of each output per realization (output unit, unit²).
    f : ndarray or None
        Welch frequencies, Hz (None when no output of :data:`PSD_OUTPUTS` is recorded).
    psd : dict of str to ndarray
        Ensemble-mean Welch PSD of :data:`PSD_OUTPUTS`, unit²/Hz.
    t : ndarray or None
        Time of the first realization, s (None for an empty ensemble).
    first : dict of str to ndarray
        Histories of the first realization.
    """

    means: dict
    ms: dict
    f: np.ndarray | None
    psd: dict
    t: np.ndarray | None
    first: dict

    @property
    def n(self) -> int:
        return len(next(iter(self.means.values())))

    def stats(self, name: str, confidence: float = 0.99) -> dict:
        """Mean, std, RMS and the intervals of the mean and RMS (Student, over realizations:
        :func:`ridelab.intervals.mean_interval`, ``rms_interval``)."""
        m, ms = self.means[name], self.ms[name]
        mean, hm = mean_interval(m, confidence)
        rms, rms_ci = rms_interval(ms, confidence)
        std = float(np.sqrt(max(float(ms.mean()) - float(np.mean(m**2)), 0.0)))
        mean = float(mean)
        return {"mean": mean, "mean_ci": (mean - hm, mean + hm), "std": std, "rms": rms,
                "rms_ci": rms_ci}  # fmt: skip


def ensemble(model, road, settings: dict, *, outputs=OUTPUTS, integrator=None,
             limit: int | None = None) -> Ensemble:  # fmt: skip
    """:func:`ridelab.monte_carlo` of ``model`` on ``n`` (or the first ``limit``) seeded
    realizations of ``road``, each synthesized ``v·T + 20`` m long and faded in over its first
    ``v`` metres (one second), Welch segments of 8192 samples; the first realization's
    histories simulated again for the figures."""
    v, T, dt = settings["speed"], settings["duration"], settings["dt"]
    n = settings["n"] if limit is None else min(limit, settings["n"])

    def profile(seed):
        return synthesize(road, length=v * T + 20.0, dx=min(0.05, v * 2e-3), seed=seed)

    n_keep = int(round(T / dt)) + 1 - int(np.ceil(settings["discard"] / dt - 1e-9))
    psd = [o for o in PSD_OUTPUTS if o in outputs]
    mc = monte_carlo(model, road, speed=v, n=n, duration=T, dt=dt, seed=settings["seed"],
                     outputs=list(outputs), psd_outputs=psd, discard=settings["discard"],
                     segment=min(n_keep, 8192) * dt, profiles=profile, fade=v,
                     integrator=integrator)  # fmt: skip
    first_seed = np.random.SeedSequence(settings["seed"]).spawn(n)[0]
    sim = simulate(model, faded(profile(first_seed), v), speed=v, duration=T, dt=dt,
                   integrator=integrator, outputs=list(outputs))  # fmt: skip
    return Ensemble(dict(mc.mean_samples), {o: mc.rms_samples[o] ** 2 for o in outputs},
                    mc.f if psd else None, dict(mc.psd), sim.t,
                    {o: sim[o].copy() for o in sim.outputs})  # fmt: skip


def frequency_grid(settings: dict, f_max: float | None = None) -> np.ndarray:
    """The spectral grid: 0.01 Hz to 1.1 × the road's highest temporal frequency (Hz), or to
    ``f_max``."""
    road = two_slope(settings["road_class"])
    top = 1.1 * road.n_max * settings["speed"] if f_max is None else f_max
    return np.linspace(0.01, top, settings["n_f"])


@dataclass(frozen=True)
class Seed001Study:
    """Result of :func:`run_seed001`.

    Attributes
    ----------
    mode : str
    settings : dict
        Road class, speed m/s, realizations, duration s, discard s, step s, grid, seed.
    mc : dict of str to Ensemble
        Monte Carlo of each variant, and ``"active"``.
    el : dict of str to result
        ``random_response`` (linear) or ``equivalent_linearization`` of each variant.
    el_truncated : result
        The damper variant's equivalent linearization on a grid ending at
        ``truncated_f_max`` Hz.
    checks, warnings : tuple
    """

    mode: str
    settings: dict
    mc: dict
    el: dict
    el_truncated: EquivalentLinearization
    checks: tuple = ()
    warnings: tuple = ()

    def summary(self) -> dict:
        """Every scalar of the study, JSON-friendly."""
        out: dict[str, Any] = {"mode": self.mode, "settings": dict(self.settings),
               "pid_gains": dict(BOUNCE_PITCH_PID), "variants": {}}  # fmt: skip
        for k, e in self.mc.items():
            row = {}
            for o in e.means:
                st = e.stats(o)
                row[o] = {f"mc_{a}": b for a, b in st.items()}
                if k in self.el and o in self.el[k].outputs:
                    r = self.el[k]
                    row[o].update(el_mean=r.mean[o], el_std=r.std[o], el_rms=r.rms[o])
            out["variants"][k] = row
        out["active_reduction_pct"] = active_reductions(self)
        return out


def active_reductions(study: Seed001Study) -> dict:
    """RMS of each headline output, active against passive: ``100 (1 − active/passive)``."""
    p, a = study.mc["linear"], study.mc["active"]
    return {o: 100 * (1 - a.stats(o)["rms"] / p.stats(o)["rms"]) for o in HEADLINE}


def run_seed001(*, quick: bool = False, progress: Callable[[str], None] | None = None,
                **overrides) -> Seed001Study:  # fmt: skip
    """Run the seed-001 study.

    Parameters
    ----------
    quick : bool
        Three realizations of 20 s (a smoke test, not a reproduction).
    progress : callable, optional
        Called with a short label after each step.
    **overrides
        Settings to change (keys of :data:`SETTINGS`).
    """
    return run_with_settings(_run, SETTINGS, quick=quick, progress=progress, overrides=overrides)


def _model(variant: str):
    return preset("bounce-pitch-half-car", variant=None if variant == "linear" else variant)


def _run(mode, settings, say) -> Seed001Study:
    road = two_slope(settings["road_class"])
    v = settings["speed"]
    f = frequency_grid(settings)
    mc: dict[str, Ensemble] = {}
    el: dict[str, RandomResponse | EquivalentLinearization] = {}
    for k in VARIANTS:
        model = _model(k)
        mc[k] = ensemble(model, road, settings)
        if k == "linear":
            el[k] = random_response(model, road, speed=v, f=f, outputs=list(OUTPUTS))
        else:
            el[k] = equivalent_linearization(model, road, speed=v, f=f, outputs=list(OUTPUTS),
                                             raise_on_failure=False)  # fmt: skip
        say(f"variant {k}: Monte Carlo and equivalent linearization")
    act = preset("bounce-pitch-half-car", active=True)
    mc["active"] = ensemble(
        act, road, settings, outputs=(*OUTPUTS, "actuator_force_front", "actuator_force_rear")
    )
    say("active half car")
    trunc = equivalent_linearization(
        _model("nl-damper"), road, speed=v, f=frequency_grid(settings, settings["truncated_f_max"]),
        outputs=list(OUTPUTS), raise_on_failure=False,
    )  # fmt: skip
    study = Seed001Study(mode, settings, mc, el, trunc)
    return dataclasses.replace(study, checks=second_method_checks(study))


def second_method_checks(study: Seed001Study) -> tuple:
    """Monte Carlo against equivalent linearization (RMS, and the means of the damper
    variant); the active car's bounce reduction with Dormand–Prince on two realizations."""
    from ridelab.studies.report import Check

    out = []
    for k in VARIANTS:
        e, r = study.mc[k], study.el[k]
        for o in HEADLINE:
            st = e.stats(o)
            out.append(Check(
                f"{k}: RMS {o}", r.units[o], st["rms"], f"Monte Carlo ({e.n} realizations)",
                r.rms[o], "PEM" if k == "linear" else "equivalent linearization",
                0.05 if k == "linear" else 0.1, interval=st["rms_ci"],
                note="interval: 99 % of the ensemble RMS"
                + ("" if k == "linear" else "; the Gaussian closure is accepted to 10 %"),
            ))  # fmt: skip
    e, r = study.mc["nl-damper"], study.el["nl-damper"]
    for o in ("body_disp_cg", "pitch", "sws_front"):
        st = e.stats(o)
        scale = max(abs(r.mean[o]), 1e-12)
        out.append(Check(
            f"nl-damper: mean {o}", r.units[o], st["mean"], f"Monte Carlo ({e.n} realizations)",
            r.mean[o], "equivalent linearization (mean element forces)", 0.1,
            interval=st["mean_ci"],
            note=f"the asymmetric damper's mean force shifts the body ({scale:.3g} "
                 f"{r.units[o]}); interval: 99 % of the ensemble mean",
        ))  # fmt: skip
    road = two_slope(study.settings["road_class"])
    s = dict(study.settings)
    p = ensemble(_model("linear"), road, s, outputs=("body_disp_cg",), integrator=Dopri5(),
                 limit=2)  # fmt: skip
    a = ensemble(preset("bounce-pitch-half-car", active=True), road, s, outputs=("body_disp_cg",),
                 integrator=Dopri5(), limit=2)  # fmt: skip
    red2 = 100 * (1 - np.sqrt(a.ms["body_disp_cg"].mean() / p.ms["body_disp_cg"].mean()))
    pe, ae = study.mc["linear"], study.mc["active"]
    red1 = 100 * (1 - np.sqrt(ae.ms["body_disp_cg"][:2].mean() / pe.ms["body_disp_cg"][:2].mean()))
    out.append(
        Check(
            "active: bounce RMS reduction (first 2 realizations)",
            "%",
            red1,
            "compiled RK4, dt = 1 ms",
            red2,
            "adaptive Dormand-Prince 5(4)",
            0.01,
        )
    )
    return tuple(out)


# ----------------------------------------------------------------------------------- report
_EL_COLUMNS = {
    "variant": "the model",
    "output": "the response quantity",
    "unit": "its unit",
    "el_mean": "mean by equivalent linearization (from the mean element forces; PEM for the "
    "linear car: 0)",
    "mc_mean": "mean over the Monte Carlo ensemble",
    "mc_mean_ci": "99 % interval of the Monte Carlo mean",
    "el_std": "standard deviation by equivalent linearization",
    "mc_std": "standard deviation about the mean, Monte Carlo",
    "el_rms": "RMS by equivalent linearization, √(mean² + std²)",
    "mc_rms": "RMS over the Monte Carlo ensemble",
    "mc_rms_ci": "99 % interval of the Monte Carlo RMS",
    "rms_diff_pct": "el_rms / mc_rms − 1, in per cent",
}


def _el_rows(study: Seed001Study, keys, results=None) -> list[dict]:
    rows = []
    for k in keys:
        e, r = study.mc[k if k in study.mc else "nl-damper"], (results or study.el)[k]
        for o in HEADLINE:
            st = e.stats(o)
            rows.append({"variant": k, "output": o, "unit": r.units[o], "el_mean": r.mean[o],
                         "mc_mean": st["mean"], "mc_mean_ci": st["mean_ci"],
                         "el_std": r.std[o], "mc_std": st["std"], "el_rms": r.rms[o],
                         "mc_rms": st["rms"], "mc_rms_ci": st["rms_ci"],
                         "rms_diff_pct": 100 * (r.rms[o] / st["rms"] - 1)})  # fmt: skip
    return rows


#: the terms of the printed pitch equations found wrong by deriving them from the element
#: deflections (the front spring and damper signs; the nonlinear-mass equation's l_f): a
#: reading of the paper against ridelab's assembly, not a number of the run
PRINTED_EQUATION_ERRORS = 3

#: the verdict rules of the seed-001 claims (functions of numbers: see tests/studies)
RULES = {
    "active": V.predicate("bounce and pitch RMS reductions both > 0", "the sign is the claim",
                          lambda n: n["bounce_reduction_pct"] > 0 and n["pitch_reduction_pct"] > 0,
                          example={"bounce_reduction_pct": 40.0, "pitch_reduction_pct": 30.0}),
    "nonlinear_effect": V.tiers(
        "not checkable where the paper prints no numbers; else a change ≥ 1 %",
        "figures only: nothing to compare against",
        ((lambda n: n["paper_numbers"] == 0, V.NOT_CHECKABLE),
         (lambda n: n["largest_change_pct"] >= 1.0, V.CONFIRMED)),
        example={"paper_numbers": 0, "largest_change_pct": 3.0}),
    "linearization": V.interval(0.0, 10.0, "10 %: the accuracy the literature quotes for "
                                "Gaussian equivalent linearization", key="worst_abs_diff_pct",
                                example={"worst_abs_diff_pct": 6.0}),
    "equations": V.predicate("no printed term contradicts the derived equations",
                             "a wrong sign changes the dynamics", lambda n:
                             n["printed_terms_wrong"] == 0, otherwise=V.NOT_CHECKABLE,
                             example={"printed_terms_wrong": 3}),
}


def claims_of(study: Seed001Study) -> list:
    """The paper's claims and ridelab's finding for each."""
    from ridelab.studies.report import Claim

    red = active_reductions(study)
    a = study.mc["active"]
    f_rms = a.stats("actuator_force_front")["rms"]
    out = [Claim(
        "Vibrations in bounce and pitch are smaller with the active (PID) half car than with "
        "the passive one", None,
        f"with the chosen gains (kp {BOUNCE_PITCH_PID['kp']:g} N/m, ki "
        f"{BOUNCE_PITCH_PID['ki']:g} N/(m·s), kd {BOUNCE_PITCH_PID['kd']:g} N·s/m, ±"
        f"{BOUNCE_PITCH_PID['f_max']:g} N; the paper prints none) the RMS bounce falls by "
        f"{red['body_disp_cg']:.0f} %, the pitch by {red['pitch']:.0f} %, the bounce "
        f"acceleration by {red['body_acc_cg']:.1f} %, for an RMS actuator force of "
        f"{f_rms:.0f} N per axle and a working space changed by {-red['sws_front']:+.0f} %",
        RULES["active"], {"bounce_reduction_pct": red["body_disp_cg"],
                          "pitch_reduction_pct": red["pitch"]},
    )]  # fmt: skip
    lin = study.mc["linear"]
    eff = {k: 100 * (study.mc[k].stats("body_acc_cg")["rms"] / lin.stats("body_acc_cg")["rms"]
                     - 1) for k in ("nl-spring", "nl-damper", "nl-mass")}  # fmt: skip
    out.append(Claim(
        "The nonlinear spring, damper and mass change the response of the half car (the "
        "paper shows it in figures only)", None,
        "no numbers to compare; ridelab's RMS bounce acceleration changes by "
        + ", ".join(f"{k[3:]} {v:+.1f} %" for k, v in eff.items())
        + " against the linear car (inferred parameters)",
        RULES["nonlinear_effect"], {"paper_numbers": 0,
                                    "largest_change_pct": max(abs(x) for x in eff.values())},
    ))  # fmt: skip
    e, r = study.mc["nl-damper"], study.el["nl-damper"]
    rms_diff = {o: 100 * (r.rms[o] / e.stats(o)["rms"] - 1) for o in HEADLINE}
    mean_diff = {o: 100 * (r.mean[o] / e.stats(o)["mean"] - 1)
                 for o in ("body_disp_cg", "pitch", "sws_front")}  # fmt: skip
    worst = max(abs(v) for v in (*rms_diff.values(), *mean_diff.values()))
    inside = [o for o in mean_diff if e.stats(o)["mean_ci"][0] <= r.mean[o]
              <= e.stats(o)["mean_ci"][1]]  # fmt: skip
    out.append(Claim(
        "Statistical (equivalent) linearization represents the nonlinear half car on a random "
        "road (the literature the paper builds on)",
        None,
        "for the quadratic damper, on a grid that covers the road's temporal band, the "
        "equivalent-linear RMS values differ from Monte Carlo by "
        + ", ".join(f"{o} {v:+.1f} %" for o, v in rms_diff.items())
        + " and the means (from the mean element forces) by "
        + ", ".join(f"{o} {v:+.1f} %" for o, v in mean_diff.items())
        + f" ({len(inside)} of 3 inside the Monte Carlo 99 % interval, which {e.n} "
        f"realizations make narrow); the Gaussian closure drops the fluctuation of the "
        f"quadratic force c2(ẋ² − σ²), which excites the pitch; cut at "
        f"{study.settings['truncated_f_max']:g} Hz the grid understates the accelerations by "
        "40–50 % (below)",
        RULES["linearization"], {"worst_abs_diff_pct": worst},
    ))  # fmt: skip
    out.append(Claim(
        "The printed equations of motion", None,
        "the front spring and damper terms of the pitch equation carry the wrong sign for the "
        "stated geometry and the nonlinear-mass pitch equation wraps every term in l_f; ridelab "
        "derives the equations from the element deflections instead",
        RULES["equations"], {"printed_terms_wrong": PRINTED_EQUATION_ERRORS},
    ))  # fmt: skip
    return out


#: the outputs in words (figure labels)
WORDS = {"body_disp_cg": "bounce displacement", "pitch": "pitch angle",
         "body_acc_cg": "bounce acceleration", "pitch_acc": "pitch acceleration"}


def road_band(settings: dict) -> tuple[float, float, str]:
    """The temporal band (Hz) of the paper's road, 0.011–2.83 cycles/m at the study's speed,
    with its legend label (the paper's printed band edges)."""
    road = two_slope(settings["road_class"])
    v = settings["speed"]
    return (road.n_min * v, road.n_max * v,
            f"paper: road band {road.n_min:g}–{road.n_max:g} cycles/m at {v:g} m/s")


def build_report(study: Seed001Study):
    """The seed-001 report."""
    from ridelab.plot.studies import figure_bars, figure_histories, figure_psd_pairs
    from ridelab.studies.report import Report, Table

    s = study.settings
    road = two_slope(s["road_class"])
    rep = Report("seed-001", "Seed 001 — bounce–pitch half car with nonlinear spring, damper "
                 "and mass; passive against PID-active, reproduced")  # fmt: skip
    rep.heading("What the paper did")
    rep.paragraph(
        "A 2-DOF bounce–pitch half car (no unsprung masses, the same road at both axles) with a "
        "nonlinear front spring, damper or mass on a two-slope road PSD (N1 = 2, N2 = 1.5), "
        "simulated in MATLAB; it concludes that an active half car with PID control vibrates "
        "less in bounce and pitch than the passive one. It prints no parameter values and no "
        "numbers: everything below is computed with inferred values, stated where used."
    )
    rep.heading("Every variant by Monte Carlo and by equivalent linearization")
    rep.paragraph(
        f"Two-slope road class {s['road_class']} (Sg(Ω0) = {road.sg0:g} m³, the paper's example "
        f"class) at {s['speed']:g} m/s; Monte Carlo over {s['n']} realizations of "
        f"{s['duration']:g} s (the first {s['discard']:g} s discarded); equivalent "
        "linearization on 0.01 Hz to 1.1 × the road's highest temporal frequency "
        f"({frequency_grid(s)[-1]:.0f} Hz)."
    )
    rep.table(Table("variants", "Mean, standard deviation and RMS of each variant, Monte "
                    "Carlo beside equivalent linearization (PEM for the linear car)",
                    _el_rows(study, list(VARIANTS)), columns=_EL_COLUMNS))  # fmt: skip
    groups = [f"{k}, {WORDS[o]}" for k in VARIANTS for o in ("body_acc_cg", "pitch_acc")]
    rep.figure("el_vs_mc", figure_bars(groups, {
        "ridelab Monte Carlo": [study.mc[k].stats(o)["rms"] for k in VARIANTS
                                for o in ("body_acc_cg", "pitch_acc")],
        "ridelab equivalent linearization": [study.el[k].rms[o] for k in VARIANTS
                                             for o in ("body_acc_cg", "pitch_acc")]},
        spreads={"ridelab Monte Carlo": [study.mc[k].stats(o)["rms_ci"] for k in VARIANTS
                                 for o in ("body_acc_cg", "pitch_acc")]},
        ylabel="RMS acceleration [m/s², rad/s²]",
        title="bounce and pitch acceleration by two methods"),
        "RMS bounce (m/s²) and pitch (rad/s²) acceleration of every variant: Monte Carlo "
        "with its 99 % interval against equivalent linearization")  # fmt: skip
    rep.heading("Equivalent linearization on a truncated grid", level=3)
    rep.paragraph(
        "Without unsprung masses the dampers pass the road velocity straight to the body, so "
        "the acceleration spectra stay high up to the road's highest temporal frequency "
        f"({road.n_max * s['speed']:.0f} Hz here). A grid that stops at "
        f"{s['truncated_f_max']:g} Hz misses that share: the quadratic damper's equivalent "
        "linearization then looks far off against Monte Carlo, although the method itself "
        "agrees once the grid covers the band."
    )
    rows = _el_rows(study, ["nl-damper"])
    trows = _el_rows(study, ["truncated"], {"truncated": study.el_truncated})
    for r in trows:
        r["variant"] = f"nl-damper, grid to {s['truncated_f_max']:g} Hz"
    rep.table(Table("truncation", "The damper variant with the full and the truncated grid",
                    rows + trows, columns=_EL_COLUMNS))  # fmt: skip
    e = study.mc["linear"]
    t0 = float(e.t[0]) + 5.0
    win = (e.t >= t0) & (e.t <= t0 + 2.0)
    panels, times = {}, {}
    for k in ("nl-spring", "nl-damper", "nl-mass"):
        lin, nl = e.first["body_acc_cg"], study.mc[k].first["body_acc_cg"]
        panels[f"{k}: a 2 s window"] = {"ridelab linear": lin[win], f"ridelab {k}": nl[win]}
        times[f"{k}: a 2 s window"] = e.t[win]
        panels[f"{k} minus linear, whole record"] = {f"ridelab {k} − linear": nl - lin}
        times[f"{k} minus linear, whole record"] = e.t
    rep.figure(
        "variants_history",
        figure_histories(e.t, panels, times=times, ncols=2,
                         ylabels={k: "bounce acceleration [m/s²]" for k in panels},
                         title="first realization, bounce acceleration at the centre of gravity"),
        "The response of each nonlinear variant against the linear car on the first "
        "realization (the paper's figures of the spring, damper and mass models): a 2 s "
        "window of both (left) and the difference over the whole record (right); the paper "
        "prints no numbers to draw beside them",
    )  # fmt: skip
    rep.heading("Passive against PID-active")
    red = active_reductions(study)
    a = study.mc["active"]
    rep.paragraph(
        "The active car adds a PID actuator between each body point and the road, acting on the "
        "body point's displacement from equilibrium and its velocity. The paper prints no "
        f"gains; these are chosen: kp = {BOUNCE_PITCH_PID['kp']:g} N/m, ki = "
        f"{BOUNCE_PITCH_PID['ki']:g} N/(m·s), kd = {BOUNCE_PITCH_PID['kd']:g} N·s/m, force "
        f"limit ±{BOUNCE_PITCH_PID['f_max']:g} N."
    )
    rows = []
    for o in (*HEADLINE, "actuator_force_front", "actuator_force_rear"):
        pa = study.mc["linear"].stats(o) if o in study.mc["linear"].means else None
        ac = a.stats(o)
        rows.append({"output": o, "unit": "N" if o.startswith("actuator") else
                     study.el["linear"].units[o],
                     "passive_rms": None if pa is None else pa["rms"], "active_rms": ac["rms"],
                     "active_rms_ci": ac["rms_ci"],
                     "reduction_pct": red.get(o),
                     "active_peak": float(np.max(np.abs(a.first[o])))})  # fmt: skip
    rep.table(Table("active", "RMS responses, passive against active (Monte Carlo), and the "
                    "actuator force it costs", rows, columns={
                        "output": "the response quantity (sws: working space, body point "
                                  "minus road)",
                        "unit": "its unit",
                        "passive_rms": "RMS of the passive car",
                        "active_rms": "RMS of the active car",
                        "active_rms_ci": "99 % interval of the active RMS",
                        "reduction_pct": "1 − active/passive, in per cent",
                        "active_peak": "largest |value| on the first realization, active car",
                    }))  # fmt: skip
    panels = {
        "bounce": {"ridelab passive": study.mc["linear"].first["body_disp_cg"],
                   "ridelab active": a.first["body_disp_cg"]},
        "pitch": {"ridelab passive": study.mc["linear"].first["pitch"],
                  "ridelab active": a.first["pitch"]},
        "actuator forces": {"front": a.first["actuator_force_front"],
                            "rear": a.first["actuator_force_rear"]},
    }  # fmt: skip
    rep.figure("active_time", figure_histories(a.t, panels, ylabels={
        "bounce": "bounce displacement [m]", "pitch": "pitch angle [rad]",
        "actuator forces": "actuator force [N]"},
        title="first realization, passive against active"),
        "Time domain: bounce and pitch of the passive and the active car, and the actuator "
        "forces, on the first realization")  # fmt: skip
    rep.figure("active_psd", figure_psd_pairs({
        f"{WORDS[o]}": {"ridelab passive": (study.mc["linear"].f, study.mc["linear"].psd[o]),
                        "ridelab active": (a.f, a.psd[o])} for o in PSD_OUTPUTS},
        ylabels={"bounce displacement": "PSD [m²/Hz]", "pitch angle": "PSD [rad²/Hz]",
                 "bounce acceleration": "PSD [(m/s²)²/Hz]",
                 "pitch acceleration": "PSD [(rad/s²)²/Hz]"},
        title="frequency domain: Welch PSDs, mean over the realizations",
        f_max=float(frequency_grid(s)[-1]), band=road_band(s)),
        "Frequency domain: PSDs of bounce, pitch and their accelerations, passive against "
        "active (Welch, Hann window, averaged over the realizations), over the road's whole "
        f"band and beyond (to {frequency_grid(s)[-1]:.0f} Hz); shaded: the road band the "
        "paper prints (0.011–2.83 cycles/m)")  # fmt: skip
    rep.claims(claims_of(study))
    rep.checks(list(study.checks))
    rep.computed([
        ("Vehicle", "preset 'bounce-pitch-half-car' — every value inferred (the paper prints "
         "none): body 429.3 kg, pitch inertia 519.5 kg·m², a = 1.1 m, b = 1.4 m, suspensions "
         "12394 N/m and 1385.4 N·s/m (seed 004's Elantra, halved); variants 'nl-spring', "
         "'nl-damper', 'nl-mass' (seed 004's laws on the front suspension; the mass polynomial "
         "doubled, its variable the bounce displacement from equilibrium); active=True adds "
         "the PID actuators with the chosen gains"),
        ("Road", f"two-slope PSD, N1 = 2, N2 = 1.5, Ω0 = 1/(2π) cycles/m, class "
         f"{s['road_class']} mean Sg(Ω0) = {road.sg0:g} m³ [inferred: the paper's example], "
         f"0.011–2.83 cycles/m, the same input at both axles (as printed), {s['speed']:g} m/s "
         "[inferred]; IFFT synthesis, each profile faded in over its first second"),
        ("Monte Carlo", f"{s['n']} realizations from seed {s['seed']}, {s['duration']:g} s "
         f"each, first {s['discard']:g} s discarded; compiled RK4, dt = {s['dt'] * 1e3:g} ms; "
         "intervals: Student 99 % over the realizations"),
        ("Equivalent linearization", "Gaussian closure by Gauss–Hermite quadrature, means "
         "from the mean element forces, tolerance 1e-4; the mass variant's mass enters at its "
         "equilibrium value (the linearization cannot vary it)"),
        ("Run", f"{study.mode} run"),
        *(("Warning raised", w) for w in study.warnings),
    ])  # fmt: skip
    return rep


def write_seed001(study: Seed001Study, outdir) -> dict:
    """Write ``report.html``, ``summary.json``, the tables (CSV) and figures (PNG)."""
    return build_report(study).write(outdir, extra=study.summary())
