"""Seed 003 — a 9-DOF half vehicle with driver seat and hysteretic nonlinear energy sinks
(HNES) against a magnetorheological (MR) suspension, on bump and random roads (Complexity 2020,
article 3181423 — **retracted**), reproduced (``ridelab reproduce seed-003``).

What is computed:

1. the single-DOF primary system with an HNES under an impulse (eqs 13–21: ẋ1(0) = v0 =
   0.35 and 2 m/s, 500 s; the HNES mass m2 is not given — 0.05 kg, 5 % of m1 [inferred] —
   and the Bouc–Wen initial stiffness κ neither — 1 N/m [inferred]);
2. the (1 − cos) bump of eq 24 (0.11 m over 0.5–0.75 s) at 1.1256 m/s (τ = 2.5 s) and 20 m/s:
   displacements, velocities and accelerations of driver, chassis and pitch, F_dyn/F_stat and
   (a/g)² (Fig 10), ride comfort and drive safety (eqs 35–38);
3. the random road of eqs 27–31 (harmonic superposition over 0.011–2.83 cycles/m; the class
   is cited but not printed — ISO class B [inferred]) at both speeds, several realizations;
4. Tables 3–4 beside the paper, each difference explained: the printed stiffnesses (1600 and
   16000 N/m) against the factor-10 correction the pitch peak needs, Table 4's internal
   inconsistency, the comparison model of another paper, the retraction.

The equations are derived from element deflections (presets ``hnes-half-vehicle``,
``mr-half-vehicle``), not from the printed matrices, whose signs are inconsistent.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ridelab.intervals import rms_interval
from ridelab.model import (
    BoucWenSpring,
    CubicSpringDamper,
    LinearSpringDamper,
    PointMass,
    VehicleModel,
    assemble,
)
from ridelab.model.ports import at, road
from ridelab.model.presets import preset
from ridelab.model.vehicle import Output, RoadInput
from ridelab.road import bump, iso8608, step, synthesize
from ridelab.studies import verdicts as V
from ridelab.studies.common import faded, peak, rms, run_with_settings
from ridelab.timedomain import RK4, Dopri5, Newmark, simulate

__all__ = ["PAPER", "SETTINGS", "Seed003Study", "hnes_sdof", "run_seed003", "write_seed003"]

G = 9.81
SPEEDS = (1.1256, 20.0)
#: the paper's numbers (text, Figs 3, 5, 6, 10, Tables 3 and 4)
PAPER: dict[str, Any] = {
    "sdof": {0.35: (0.12, 0.01), 2.0: (2.1, 2.3)},
    "bump": {
        1.1256: {"chassis max": 0.05, "chassis min": -0.001, "pitch max": 0.021,
                 "driver min": -0.024, "chassis velocity max": 0.21,
                 "chassis velocity min": -0.08},
        20.0: {"chassis max": 0.09, "chassis min": -0.01, "pitch max": 0.04,
               "driver min": -0.022, "chassis velocity max": 0.272,
               "chassis velocity min": -0.18},
    },
    "fig10": {"front F_dyn/F_stat peak": 0.48, "rear F_dyn/F_stat peak": 0.058,
              "(a/g)^2 peak": 0.041},
    "table3": {"HNES bump": {"U4": 0.032, "U3": 0.022},
               "HNES random": {"U4": 2.1e-3, "U3": 1.78e-3, "A4": 0.152, "A3": 0.089},
               "MR bump": {"U4": 0.04, "U3": 0.03},
               "MR random": {"U4": 0.038, "U3": 0.04, "A4": 4.2, "A3": 0.5}},
    "table4": {"HNES": {"ride comfort bump": 3.7516e-5, "ride comfort random": 2.0739e-4,
                        "drive safety bump front": 5.3061e-5,
                        "drive safety bump rear": 2.5438e-5,
                        "drive safety random front": 3.8679e-4,
                        "drive safety random rear": 2.5438e-5},
               "MR": {"ride comfort bump": 2.28, "ride comfort random": 4.6,
                      "drive safety bump front": 1.34, "drive safety bump rear": 1.96,
                      "drive safety random front": 5.32, "drive safety random rear": 4.31}},
    "random max chassis 20 m/s": 0.51,
}  # fmt: skip
#: run settings (quick: a smoke run for tests, not a reproduction)
SETTINGS = {
    "full": {"sdof_duration": 500.0, "sdof_dt": 0.01, "m2": (0.01, 0.05, 0.2, 1.0),
             "bump_duration": 10.0, "index_duration": 20.0, "dt": 1e-3, "n_random": 5,
             "random_duration": 20.0, "n_harmonics": 400, "road_class": "B", "seed": 2020},
    "quick": {"sdof_duration": 100.0, "sdof_dt": 0.01, "m2": (0.05,),
              "bump_duration": 10.0, "index_duration": 20.0, "dt": 1e-3, "n_random": 2,
              "random_duration": 20.0, "n_harmonics": 200, "road_class": "B", "seed": 2020},
}  # fmt: skip
#: inferred values of the SDOF test
M2_DEFAULT = 0.05
KAPPA = 1.0


def hnes_sdof(m2: float = M2_DEFAULT, kappa: float = KAPPA) -> VehicleModel:
    """The single-DOF primary system with an HNES (eqs 13–17, Table 1 and 2).

    Primary mass ``primary`` (m1 = 1 kg) on ``primary_link`` (KEL = 1 N/m, C1 = 0.001 N·s/m)
    to the ground; HNES mass ``hnes`` (m2, kg [inferred, not given]) joined to it by the
    Bouc–Wen spring ``hnes_bw`` (dimensionless form: initial stiffness κ N/m [inferred, not
    given], α = −0.3, A = 1, β = γ = 0.5, n = 1, D = 0.1 m) and ``hnes_coupling`` (KNL = 1 N/m³,
    C2 = 0.01 N·s/m). No gravity. Outputs ``x1``, ``x2`` (m).
    """
    p, h = at("primary"), at("hnes")
    return VehicleModel(
        name="hnes-sdof",
        bodies=(PointMass(name="primary", mass=1.0), PointMass(name="hnes", mass=m2)),
        elements=(
            LinearSpringDamper(name="primary_link", top=p, bottom=road("ground"), k=1.0,
                               c=0.001),
            BoucWenSpring(name="hnes_bw", top=h, bottom=p, k=kappa, alpha=-0.3, A=1.0,
                          beta=0.5, gamma=0.5, n=1.0, D=0.1),
            CubicSpringDamper(name="hnes_coupling", top=h, bottom=p, k3=1.0, c=0.01),
        ),
        road_inputs=(RoadInput("ground"),),
        outputs=(Output("x1", "displacement", p, unit="m", description="primary mass"),
                 Output("x2", "displacement", h, unit="m", description="HNES mass")),
        gravity=0.0,
        description=hnes_sdof.__doc__ or "",
        metadata={"seed": "003", "inferred": ["m2", "kappa"]},
    )  # fmt: skip


# ------------------------------------------------------------------------------ the vehicles
VEHICLES = {
    "HNES": ("hnes-half-vehicle", {}),
    "HNES, printed stiffness": ("hnes-half-vehicle", {"printed_stiffness": True}),
    "passive (no HNES)": ("hnes-half-vehicle", {"hnes": False}),
    "MR": ("mr-half-vehicle", {}),
}


def _integrator(name: str):
    """Dormand–Prince for the stiff MR damper, RK4 otherwise."""
    return Dopri5() if name.startswith("mr") else RK4()


def static_loads(model, speed: float, reading: str) -> dict[str, float]:
    """Static tyre loads (N): ``"printed"`` eq 38, ``(M1 + Mi + M2)·g`` for both tyres, or
    ``"physical"``, the model's static equilibrium."""
    if reading == "printed":
        w = (1.0 + 80.0 + 708.0) * G
        return {"front": w, "rear": w}
    eq = assemble(model, speed=speed).equilibrium
    return {"front": eq.tyre_loads["front_tyre"], "rear": eq.tyre_loads["rear_tyre"]}


def measures(sim, model, speed: float, *, t_index: float) -> dict:
    """Every quantity the paper reports, from one simulation.

    Displacements from the static equilibrium (m, rad), velocities (m/s, rad/s),
    accelerations (m/s², rad/s²); the Fig 10 ratios and the indices of eqs 36–37 over the
    first ``t_index`` seconds, with both static-load readings.
    """
    eq = assemble(model, speed=speed).equilibrium
    q0 = dict(zip(model.dof_names, eq.q, strict=True))
    u4 = sim["body_disp_cg"]
    driver = sim.state("driver.z") - q0["driver.z"]
    keep = sim.t <= t_index + 1e-12
    a4 = sim["body_acc_cg"]
    out = {
        "chassis max": float(u4.max()), "chassis min": float(u4.min()),
        "chassis peak": peak(u4), "pitch max": peak(sim["pitch"]),
        "driver max": float(driver.max()), "driver min": float(driver.min()),
        "chassis velocity max": float(sim.state("body.z_dot").max()),
        "chassis velocity min": float(sim.state("body.z_dot").min()),
        "driver velocity peak": peak(sim.state("driver.z_dot")),
        "pitch rate peak": peak(sim.state("body.theta_dot")),
        "chassis acceleration peak": peak(a4), "pitch acceleration peak": peak(sim["pitch_acc"]),
        "driver acceleration peak": peak(sim["body_acc_seat"]),
        "chassis acceleration rms": rms(a4), "pitch acceleration rms": rms(sim["pitch_acc"]),
        "(a/g)^2 peak": float(np.max((a4[keep] / G) ** 2)),
        "ride comfort": rms(a4[keep] / G),
    }  # fmt: skip
    for reading in ("printed", "physical"):
        loads = static_loads(model, speed, reading)
        for axle in ("front", "rear"):
            ratio = sim[f"dtl_{axle}"][keep] / loads[axle]
            out[f"{axle} F_dyn/F_stat peak ({reading})"] = peak(ratio)
            out[f"drive safety {axle} ({reading})"] = rms(ratio)
    return out


def random_profiles(speed: float, settings: dict):
    """Harmonic-superposition profiles of eqs 27–31 (ISO 8608 class ``road_class``,
    0.011–2.83 cycles/m, ``n_harmonics`` midpoint bins), faded in over the first second."""
    rd = iso8608(settings["road_class"])
    length = max(100.0, speed * settings["random_duration"] + 10.0)
    seeds = np.random.SeedSequence(settings["seed"]).spawn(settings["n_random"])
    return [faded(synthesize(rd, length=length, dx=min(0.05, speed * 5e-4), seed=s,
                             method="harmonic", n_harmonics=settings["n_harmonics"]),
                  speed * 1.0) for s in seeds]  # fmt: skip


# ------------------------------------------------------------------------------------ study
@dataclass(frozen=True)
class Seed003Study:
    """Result of :func:`run_seed003`.

    Attributes
    ----------
    mode : str
        ``"full"`` or ``"quick"``.
    settings : dict
        Run settings (durations s, steps s, realizations, harmonics, road class, seed).
    sdof : dict
        ``(m2, v0) -> {"x1 max": m, "x2 max": m, "t", "x1", "x2"}`` (Newmark, h = 0.01 s).
    sdof_check : dict
        ``v0 -> (x1 max, x2 max)`` by Dopri5 (m2 = 0.05 kg).
    bump : dict
        ``(vehicle, speed) -> measures`` (see :func:`measures`); ``bump_sims`` the runs of
        the HNES vehicle.
    random : dict
        ``(vehicle, speed) -> list of measures`` over the realizations.
    checks : tuple of Check
    warnings : tuple of str
    """

    mode: str
    settings: dict
    sdof: dict
    sdof_check: dict
    bump: dict
    bump_sims: dict
    random: dict
    random_sims: dict
    checks: tuple = ()
    warnings: tuple = ()

    def summary(self) -> dict:
        """Every scalar of the study, JSON-friendly."""

        def mean(rows):
            return {k: float(np.mean([r[k] for r in rows])) for k in rows[0]}

        return {
            "mode": self.mode,
            "settings": {k: list(v) if isinstance(v, tuple) else v
                         for k, v in self.settings.items()},
            "inferred": {"sdof_m2_kg": M2_DEFAULT, "bouc_wen_kappa_N_per_m": KAPPA,
                         "random_road": f"ISO 8608 class {self.settings['road_class']}"},
            "sdof": {f"m2={m2:g} kg, v0={v0:g} m/s": {"x1_max_m": r["x1 max"],
                                                       "x2_max_m": r["x2 max"]}
                     for (m2, v0), r in self.sdof.items()},
            "bump": {f"{veh} @ {v:g} m/s": m for (veh, v), m in self.bump.items()},
            "random": {f"{veh} @ {v:g} m/s": mean(rows) for (veh, v), rows in
                       self.random.items()},
        }  # fmt: skip


def run_seed003(*, quick: bool = False, progress: Callable[[str], None] | None = None,
                **overrides) -> Seed003Study:  # fmt: skip
    """Run the seed-003 study.

    Parameters
    ----------
    quick : bool
        A 100 s SDOF test, two random realizations (a smoke test, not a reproduction).
    progress : callable, optional
        Called with a short label after each step.
    **overrides
        Settings to change (keys of :data:`SETTINGS`).

    Returns
    -------
    Seed003Study
    """
    return run_with_settings(_run, SETTINGS, quick=quick, progress=progress, overrides=overrides)


def _run(mode, settings, say) -> Seed003Study:
    ground = step(0.0, time=1.0)  # a flat ground
    sdof, check = {}, {}
    for m2 in settings["m2"]:
        for v0 in (0.35, 2.0):
            sim = simulate(hnes_sdof(m2), ground, speed=1.0, duration=settings["sdof_duration"],
                           dt=settings["sdof_dt"], integrator=Newmark(),
                           initial_state={"primary.z_dot": v0})  # fmt: skip
            sdof[(m2, v0)] = {"x1 max": peak(sim["x1"]), "x2 max": peak(sim["x2"]),
                              "t": sim.t, "x1": sim["x1"], "x2": sim["x2"]}  # fmt: skip
    for v0 in (0.35, 2.0):
        sim = simulate(hnes_sdof(), ground, speed=1.0, duration=settings["sdof_duration"],
                       dt=settings["sdof_dt"], integrator=Dopri5(),
                       initial_state={"primary.z_dot": v0})  # fmt: skip
        check[v0] = (peak(sim["x1"]), peak(sim["x2"]))
    say("single-DOF primary system with HNES")
    b = bump(0.11, start=0.5, duration=0.25)
    bumps, sims = {}, {}
    for label, (name, kw) in VEHICLES.items():
        model = preset(name, **kw)
        for v in (*SPEEDS, 30.0):
            if v == 30.0 and label != "HNES":
                continue
            sim = simulate(model, b, speed=v, duration=settings["index_duration"],
                           dt=settings["dt"], integrator=_integrator(name))  # fmt: skip
            bumps[(label, v)] = measures(sim, model, v, t_index=settings["index_duration"])
            if label == "HNES":
                sims[v] = sim
    say("bump road")
    random, rsims = {}, {}
    for v in SPEEDS:
        profs = random_profiles(v, settings)
        for label, (name, kw) in VEHICLES.items():
            if label == "HNES, printed stiffness":
                continue
            model = preset(name, **kw)
            rows = []
            for i, prof in enumerate(profs):
                sim = simulate(model, prof, speed=v, duration=settings["random_duration"],
                               dt=settings["dt"], integrator=_integrator(name))  # fmt: skip
                rows.append(measures(sim, model, v, t_index=settings["random_duration"]))
                if i == 0 and label == "HNES":
                    rsims[v] = sim
            random[(label, v)] = rows
    say("random road")
    study = Seed003Study(mode, settings, sdof, check, bumps, sims, random, rsims)
    return dataclasses.replace(study, checks=second_method_checks(study))


def second_method_checks(study: Seed003Study) -> tuple:
    """The headline numbers by a second method: the SDOF peaks by Dopri5 against the paper's
    Newmark scheme; the bump peaks by Newmark (h = 0.01 s, the paper's scheme) and Dopri5
    against RK4; the random RMS chassis acceleration against PEM."""
    from ridelab.spectral import random_response
    from ridelab.studies.report import Check
    out = []
    for v0, (x1, x2) in study.sdof_check.items():
        r = study.sdof[(M2_DEFAULT, v0)] if (M2_DEFAULT, v0) in study.sdof else None
        if r is None:
            continue
        for q, a, b in (("x1", r["x1 max"], x1), ("x2", r["x2 max"], x2)):
            out.append(Check(f"SDOF max |{q}|, v0 = {v0:g} m/s", "m", a,
                             "Newmark average acceleration, h = 0.01 s (the paper's scheme)",
                             b, "adaptive Dormand-Prince 5(4)", 0.01))  # fmt: skip
    b = bump(0.11, start=0.5, duration=0.25)
    model = preset("hnes-half-vehicle")
    s = study.settings
    for v in SPEEDS:
        nm = simulate(model, b, speed=v, duration=s["bump_duration"],
                      integrator=Newmark(dt=0.01))  # fmt: skip
        dp = simulate(model, b, speed=v, duration=s["bump_duration"], dt=s["dt"],
                      integrator=Dopri5())  # fmt: skip
        m = study.bump[("HNES", v)]
        for q, key, out_name in (
            ("pitch max", "pitch max", "pitch"),
            ("chassis max", "chassis max", "body_disp_cg"),
        ):
            fn = peak if key == "pitch max" else np.max
            out.append(Check(f"bump {q}, {v:g} m/s", "rad" if "pitch" in q else "m", m[key],
                             "compiled RK4, dt = 1 ms", float(fn(nm[out_name])),
                             "Newmark average acceleration, h = 0.01 s", 0.03,
                             note="the paper's own scheme and step"))  # fmt: skip
            out.append(Check(f"bump {q}, {v:g} m/s", "rad" if "pitch" in q else "m", m[key],
                             "compiled RK4, dt = 1 ms", float(fn(dp[out_name])),
                             "adaptive Dormand-Prince 5(4)", 0.005))  # fmt: skip
    f = np.linspace(0.01, 60.0, 6000)
    for v in SPEEDS:
        rows = study.random[("HNES", v)]
        value, interval = rms_interval(np.square([r["chassis acceleration rms"] for r in rows]))
        n = len(rows)
        rd = iso8608(s["road_class"])
        pem = random_response(preset("hnes-half-vehicle"), rd, speed=v, f=f,
                              outputs=["body_acc_cg"])  # fmt: skip
        out.append(Check(
            f"random RMS chassis acceleration, {v:g} m/s", "m/s^2", value,
            f"time domain, {n} harmonic-superposition realizations x {s['random_duration']:g} s",
            float(pem.rms["body_acc_cg"]), "PEM of the model linearized at its equilibrium",
            0.15, interval=interval,
            note="PEM covers the whole band; a few realizations of 20 s scatter by ~10 %; "
                 "the HNES is nearly linear at these amplitudes",
        ))  # fmt: skip
    return tuple(out)


# ----------------------------------------------------------------------------------- report
_EXPLAIN_T3 = {
    "U4": "printed stiffness (1600 / 16000 N/m) halves the bounce; the corrected values "
          "(×10) match the pitch peak",
    "U3": "the pitch peak 0.022 rad is met with the corrected stiffness",
    "A4": "the paper's random road level is not printed (class B assumed)",
    "A3": "as A4",
}  # fmt: skip


def _mean_rows(rows, key):
    vals = [r[key] for r in rows]
    return float(np.mean(vals)), (float(np.min(vals)), float(np.max(vals)))


#: the verdict rules of the seed-003 claims (functions of numbers: see tests/studies)
RULES = {
    "bump_pitch": V.relative(0.05, "5 %: the paper prints two digits (0.022 vs 0.021 in its "
                             "own text)", example={"computed": 0.0225, "paper": 0.022}),
    "bump_chassis": V.interval(0.032, 0.05, "the paper's own three values bound it",
                               example={"computed": 0.04}),
    "bump_20": V.tiers(
        "chassis and pitch within 20 % of 0.09 m / 0.04 rad: confirmed; one of them: partly",
        "20 %: values read at one digit",
        ((lambda n: abs(n["chassis"] / 0.09 - 1) <= 0.2 and abs(n["pitch"] / 0.04 - 1) <= 0.2,
          V.CONFIRMED),
         (lambda n: abs(n["chassis"] / 0.09 - 1) <= 0.2 or abs(n["pitch"] / 0.04 - 1) <= 0.2,
          V.PARTLY)),
        example={"chassis": 0.05, "pitch": 0.01}),
    "hnes_effect": V.predicate(
        "the HNES changes the bump pitch peak or the random RMS acceleration by ≥ 5 %",
        "5 %: a change a rider could notice (ISO 2631 comfort bands are wider)",
        lambda n: max(n["bump_pitch_change"], n["random_acc_change"]) >= 0.05,
        example={"bump_pitch_change": 1e-5, "random_acc_change": 1e-5}),
    "vs_mr": V.tiers(
        "not checkable without ref. [23]'s model; else HNES pitch < MR pitch",
        "the comparison needs the other paper's vehicle and damper",
        ((lambda n: not n["ref23_model_given"], V.NOT_CHECKABLE),
         (lambda n: n["hnes_pitch"] < n["mr_pitch"], V.CONFIRMED)),
        example={"ref23_model_given": False, "mr_pitch": 0.01, "hnes_pitch": 0.02}),
    "table4": V.tiers(
        "not checkable where Table 3's acceleration gives an index beyond a factor 2 of Table "
        "4's; else ridelab's index within 25 % of Table 4's",
        "a factor 2: the index (eq 36) is linear in the acceleration",
        ((lambda n: not 0.5 <= n["table3_index_over_table4"] <= 2.0, V.NOT_CHECKABLE),
         (lambda n: abs(n["computed"] / n["paper"] - 1) <= 0.25, V.CONFIRMED)),
        example={"table3_index_over_table4": 75.0, "computed": 0.0155, "paper": 2.0739e-4}),
    "random_20": V.relative(0.2, "20 %: one realization of the paper against ridelab's mean",
                            example={"computed": 0.02, "paper": 0.51}),
    "overall": V.tiers(
        "every checkable claim confirmed: confirmed; at least half: partly",
        "the paper stands on its claims",
        ((lambda n: n["checked"] > 0 and n["confirmed"] == n["checked"], V.CONFIRMED),
         (lambda n: n["checked"] > 0 and n["confirmed"] >= n["checked"] / 2, V.PARTLY)),
        example={"confirmed": 2, "checked": 5}),
}


def claims_of(study: Seed003Study) -> list:
    """The paper's claims and ridelab's finding for each."""
    from ridelab.studies.report import Claim

    out = []
    bh, bp = study.bump[("HNES", 1.1256)], study.bump[("passive (no HNES)", 1.1256)]
    bpr = study.bump[("HNES, printed stiffness", 1.1256)]
    out.append(Claim(
        "Bump at 1.1256 m/s: the chassis pitch peaks at 0.022 rad (Table 3; 0.021 in the text)",
        None,
        f"ridelab {bh['pitch max']:.4f} rad with the suspension and tyre stiffness ×10 "
        f"(16000 / 160000 N/m); with the printed 1600 / 16000 N/m it is "
        f"{bpr['pitch max']:.4f} rad — the printed values are most likely a factor-10 "
        "misprint",
        RULES["bump_pitch"], {"computed": bh["pitch max"], "paper": 0.022},
    ))  # fmt: skip
    out.append(Claim(
        "Bump at 1.1256 m/s: the chassis rises 0.032 m (Table 3), 0.036 m (text) or 0.05 m "
        "(Fig 5)", None,
        f"ridelab {bh['chassis max']:.4f} m (corrected stiffness) — inside the paper's own "
        "spread of three different numbers for one quantity",
        RULES["bump_chassis"], {"computed": bh["chassis max"]},
    ))  # fmt: skip
    b20 = study.bump[("HNES", 20.0)]
    out.append(Claim(
        "Bump at 20 m/s: chassis 0.09 m, pitch 0.04 rad", None,
        f"ridelab {b20['chassis max']:.3f} m and {b20['pitch max']:.4f} rad: at 20 m/s the "
        "rear wheel meets the bump 0.14 s after the front (the paper quotes τ = 0.0938 s, "
        "which is the wheelbase at 30 m/s), so the two inputs overlap and the pitch falls; "
        f"with the paper's τ (30 m/s) ridelab gives {study.bump[('HNES', 30.0)]['pitch max']:.4f}"
        " rad",
        RULES["bump_20"], {"chassis": b20["chassis max"], "pitch": b20["pitch max"]},
    ))  # fmt: skip
    diff = abs(bh["pitch max"] / bp["pitch max"] - 1)
    rh = study.random[("HNES", 20.0)]
    rp = study.random[("passive (no HNES)", 20.0)]
    da = abs(_mean_rows(rh, "chassis acceleration rms")[0]
             / _mean_rows(rp, "chassis acceleration rms")[0] - 1)  # fmt: skip
    out.append(Claim(
        "The HNES 'has a significant potential of reducing the road input disturbance'", None,
        f"with the printed HNES values (1 kg, KEL = 1 N/m, KNL = 1 N/m³, C1, C2 ≤ 0.01 N·s/m) "
        f"the sinks transmit almost no force: against the same vehicle without them the bump "
        f"pitch peak changes by {100 * diff:.3f} % and the random RMS chassis acceleration at "
        f"20 m/s by {100 * da:.3f} %",
        RULES["hnes_effect"], {"bump_pitch_change": diff, "random_acc_change": da},
    ))  # fmt: skip
    mr = study.bump[("MR", 1.1256)]
    out.append(Claim(
        "The HNES vehicle responds much less than the MR vehicle of the paper's ref. [23] "
        "(Tables 3–4)", None,
        "the comparison values come from another paper's 10-DOF model with its own MR damper "
        f"and parameters, which are not given; ridelab's stand-in (Spencer MR damper at 0 V on "
        f"the same vehicle) gives a bump pitch peak {mr['pitch max']:.4f} rad against the "
        f"HNES vehicle's {bh['pitch max']:.4f} rad — a difference of damping, not of the HNES",
        RULES["vs_mr"], {"ref23_model_given": False, "mr_pitch": mr["pitch max"],
                         "hnes_pitch": bh["pitch max"]},
    ))  # fmt: skip
    rc = _mean_rows(study.random[("HNES", 1.1256)], "ride comfort")[0]
    a4 = PAPER["table3"]["HNES random"]["A4"]
    out.append(Claim(
        "Ride comfort and drive safety indices of Table 4 (e.g. 2.0739e−4 on the random road)",
        None,
        f"Table 4 contradicts Table 3: a chassis acceleration of {a4} m/s² (Table 3) gives an "
        f"index (eq 36) of up to {a4 / G:.4f}, 75 times Table 4's; the rear drive-safety value "
        f"2.5438e−5 is printed for both roads. ridelab's index on the class B road is "
        f"{rc:.3g}",
        RULES["table4"], {"table3_index_over_table4": a4 / G / 2.0739e-4, "computed": rc,
                          "paper": 2.0739e-4},
    ))  # fmt: skip
    r20 = _mean_rows(study.random[("HNES", 20.0)], "chassis peak")
    out.append(Claim(
        "Random road at 20 m/s: the chassis displacement reaches 0.51 m", None,
        f"ridelab {r20[0]:.4f} m (over the realizations {r20[1][0]:.4f} … {r20[1][1]:.4f} m) "
        "on a class B road; 0.51 m would need a road far rougher than any ISO class in "
        "ordinary traffic",
        RULES["random_20"], {"computed": r20[0], "paper": 0.51},
    ))  # fmt: skip
    out.append(Claim(
        "The paper's results stand", None,
        f"{sum(c.status == V.CONFIRMED for c in out)} of the {len(out)} claims above are "
        "confirmed; the article was retracted by its publisher; its printed equations carry "
        "sign errors and typos (rebuilt here from element deflections), and two parameters "
        "(κ, m2) are missing",
        RULES["overall"], {"confirmed": sum(c.status == V.CONFIRMED for c in out),
                           "checked": sum(c.status != V.NOT_CHECKABLE for c in out)},
    ))  # fmt: skip
    return out


def build_report(study: Seed003Study):
    """The seed-003 report."""
    from ridelab.plot.studies import figure_bars, figure_histories
    from ridelab.studies.report import Report, Row, Table

    s = study.settings
    rep = Report("seed-003", "Seed 003 — half vehicle with driver seat and hysteretic "
                 "nonlinear energy sinks (retracted paper), reproduced")  # fmt: skip
    rep.heading("What the paper did")
    rep.paragraph(
        "A 9-DOF half vehicle (driver, chassis bounce and pitch, two axles, two HNES masses, two "
        "Bouc–Wen variables) is integrated with Newmark's average-acceleration scheme (h = "
        "0.01 s) over a (1 − cos) bump and a harmonic-superposition random road at 1.1256 and "
        "20 m/s, and compared with an MR suspension from another paper. The article was "
        "retracted; its equations contain sign errors and two parameters are missing."
    )
    rep.heading("The single-DOF primary system with an HNES (Fig 3)")
    rows = []
    for (m2, v0), r in study.sdof.items():
        px1, px2 = PAPER["sdof"][v0]
        note = "m2 inferred (5 % of m1)" if m2 == M2_DEFAULT else "m2 sensitivity"
        rows += [Row("max |x1|", "m", r["x1 max"], px1, case=f"v0 = {v0:g} m/s, m2 = {m2:g} kg",
                     note=note),
                 Row("max |x2|", "m", r["x2 max"], px2, case=f"v0 = {v0:g} m/s, m2 = {m2:g} kg",
                     note="a linear primary with KEL = 1 N/m, m1 = 1 kg swings ≈ v0 (1 rad/s)"
                     if v0 == 0.35 else "")]  # fmt: skip
    rep.table(Table("sdof", f"Impulse response over {s['sdof_duration']:g} s (Newmark, h = "
                    f"{s['sdof_dt']:g} s; κ = {KAPPA:g} N/m inferred)", rows))  # fmt: skip
    panels = {f"v0 = {v0:g} m/s": {"x1": study.sdof[(M2_DEFAULT, v0)]["x1"],
                                   "x2": study.sdof[(M2_DEFAULT, v0)]["x2"]}
              for v0 in (0.35, 2.0)}  # fmt: skip
    rep.figure("figure3", figure_histories(study.sdof[(M2_DEFAULT, 0.35)]["t"], panels,
               ylabels={k: "displacement [m]" for k in panels},
               title=f"primary system with HNES, m2 = {M2_DEFAULT:g} kg (inferred)"),
               "Figure 3 of the paper recomputed: displacements of the primary mass x1 and the "
               "HNES mass x2 after an impulse v0")  # fmt: skip
    rep.heading("Bump road (Figs 5, 6 and 10)")
    rows = []
    for v in SPEEDS:
        for q, pv in PAPER["bump"][v].items():
            for veh in ("HNES", "HNES, printed stiffness"):
                rows.append(
                    Row(
                        q,
                        "rad" if "pitch" in q else ("m/s" if "velocity" in q else "m"),
                        study.bump[(veh, v)][q],
                        pv,
                        case=f"{veh}, {v:g} m/s",
                    )
                )
    rep.table(Table("bump", "Bump of eq 24 (0.11 m, 0.5–0.75 s): the paper's Fig 5–6 readings "
                    "beside ridelab (corrected and printed stiffness); displacements from the "
                    "static equilibrium", rows))  # fmt: skip
    sims = study.bump_sims
    for v in SPEEDS:
        sim = sims[v]
        model = preset("hnes-half-vehicle")
        eq = assemble(model, speed=v).equilibrium
        q0 = dict(zip(model.dof_names, eq.q, strict=True))
        keep = sim.t <= s["bump_duration"] + 1e-12
        t = sim.t[keep]
        rep.figure(f"figure5_{v:g}".replace(".", "_"), figure_histories(t, {
            "displacements": {"driver U5 [m]": (sim.state("driver.z") - q0["driver.z"])[keep],
                              "chassis U4 [m]": sim["body_disp_cg"][keep],
                              "pitch U3 [rad]": sim["pitch"][keep]},
            "velocities": {"driver V5 [m/s]": sim.state("driver.z_dot")[keep],
                           "chassis V4 [m/s]": sim.state("body.z_dot")[keep],
                           "pitch V3 [rad/s]": sim.state("body.theta_dot")[keep]},
            "accelerations": {"driver A5 [m/s²]": sim["body_acc_seat"][keep],
                              "chassis A4 [m/s²]": sim["body_acc_cg"][keep],
                              "pitch A3 [rad/s²]": sim["pitch_acc"][keep]}},
            ylabels={"displacements": "m, rad", "velocities": "m/s, rad/s",
                     "accelerations": "m/s², rad/s²"},
            title=f"HNES vehicle over the bump at {v:g} m/s"),
            f"Figures 5 and 6 of the paper recomputed at {v:g} m/s: displacements, velocities "
            "and accelerations of driver, chassis and pitch (corrected stiffness)")  # fmt: skip
    rows = []
    bh = study.bump[("HNES", 1.1256)]
    for q, pv in PAPER["fig10"].items():
        if "F_dyn" in q:
            axle = q.split()[0]
            for reading in ("printed", "physical"):
                rows.append(
                    Row(
                        q,
                        "-",
                        bh[f"{axle} F_dyn/F_stat peak ({reading})"],
                        pv,
                        case=f"static load {reading}",
                        note="eq 38 as printed: (M1 + Mi + M2)g"
                        if reading == "printed"
                        else "the tyre's load in the static equilibrium",
                    )
                )
        else:
            rows.append(Row(q, "-", bh[q], pv, case="1.1256 m/s"))
    rep.table(Table("figure10", "Fig 10 (bump, 1.1256 m/s, 20 s): peaks of F_dyn/F_stat and "
                    "(a/g)²", rows))  # fmt: skip
    rep.heading("Random road (Figs 7–9)")
    rows = []
    for v in SPEEDS:
        for veh in ("HNES", "passive (no HNES)", "MR"):
            rr = study.random[(veh, v)]
            for q, unit in (
                ("chassis peak", "m"),
                ("pitch max", "rad"),
                ("chassis acceleration peak", "m/s^2"),
                ("pitch acceleration peak", "rad/s^2"),
                ("chassis acceleration rms", "m/s^2"),
            ):
                m, sp = _mean_rows(rr, q)
                pv = None
                if v == 20.0 and veh == "HNES" and q == "chassis peak":
                    pv = PAPER["random max chassis 20 m/s"]
                rows.append(Row(q, unit, m, pv, case=f"{veh}, {v:g} m/s", spread=sp))
    rep.table(Table("random", f"Random road (ISO class {s['road_class']}, inferred), "
                    f"{s['n_random']} realizations of {s['random_duration']:g} s: mean and range "
                    "over the realizations", rows))  # fmt: skip
    for v in SPEEDS:
        sim = study.random_sims[v]
        rep.figure(
            f"figure7_9_{v:g}".replace(".", "_"),
            figure_histories(
                sim.t,
                {
                    "chassis U4 and pitch U3": {
                        "U4 [m]": sim["body_disp_cg"],
                        "U3 [rad]": sim["pitch"],
                    },
                    "chassis acceleration A4": {"A4 [m/s²]": sim["body_acc_cg"]},
                    "road": {"front q1 [m]": sim.road[:, 0], "rear q2 [m]": sim.road[:, 1]},
                },
                ylabels={
                    "chassis U4 and pitch U3": "m, rad",
                    "chassis acceleration A4": "m/s²",
                    "road": "m",
                },
                title=f"HNES vehicle on the random road at {v:g} m/s",
            ),
            f"Figures 7–9 of the paper recomputed at {v:g} m/s (first realization): chassis "
            "displacement and pitch, chassis acceleration and the road under each wheel",
        )
    rep.heading("Tables 3 and 4 beside the paper")
    rows = []
    for col, veh, kind in (
        ("HNES bump", "HNES", "bump"),
        ("HNES random", "HNES", "random"),
        ("MR bump", "MR", "bump"),
        ("MR random", "MR", "random"),
    ):
        for q, pv in PAPER["table3"][col].items():
            key = {
                "U4": "chassis peak",
                "U3": "pitch max",
                "A4": "chassis acceleration peak",
                "A3": "pitch acceleration peak",
            }[q]
            if kind == "bump":
                val, sp = study.bump[(veh, 1.1256)][key], None
            else:
                val, sp = _mean_rows(study.random[(veh, 1.1256)], key)
            note = (
                _EXPLAIN_T3[q]
                if veh == "HNES"
                else (
                    "the paper's column is another paper's model; ridelab's is a Spencer MR damper "
                    "at 0 V on this vehicle [inferred]"
                )
            )
            rows.append(
                Row(
                    q,
                    {"U4": "m", "U3": "rad", "A4": "m/s^2", "A3": "rad/s^2"}[q],
                    val,
                    pv,
                    case=f"{col}, 1.1256 m/s",
                    spread=sp,
                    note=note,
                )
            )
    rep.table(Table("table3", "Table 3 — peak responses at 1.1256 m/s", rows))
    rows = []
    for veh, pkey in (("HNES", "HNES"), ("MR", "MR")):
        for q, pv in PAPER["table4"][pkey].items():
            road_kind = "bump" if "bump" in q else "random"
            if q.startswith("ride"):
                key = "ride comfort"
            else:
                key = f"drive safety {q.split()[-1]} (printed)"
            if road_kind == "bump":
                val, sp = study.bump[(veh, 1.1256)][key], None
            else:
                val, sp = _mean_rows(study.random[(veh, 1.1256)], key)
            note = (
                "Table 4 contradicts Table 3 (see the claims)"
                if veh == "HNES"
                else "another paper's model and definition"
            )
            rows.append(Row(q, "-", val, pv, case=veh, spread=sp, note=note))
        for axle in ("front", "rear"):
            rows.append(
                Row(
                    f"drive safety bump {axle}",
                    "-",
                    study.bump[(veh, 1.1256)][f"drive safety {axle} (physical)"],
                    None,
                    case=veh,
                    note="with the physical static load",
                )
            )
    rep.table(
        Table(
            "table4",
            "Table 4 — ride comfort (eq 36) and drive safety (eq 37, static "
            "load as printed in eq 38 unless noted), 1.1256 m/s, 20 s",
            rows,
        )
    )
    groups = ["pitch bump", "chassis bump", "A4 rms random"]
    vals = {veh: [study.bump[(veh, 1.1256)]["pitch max"], study.bump[(veh, 1.1256)]["chassis max"],
                  _mean_rows(study.random[(veh, 1.1256)], "chassis acceleration rms")[0]]
            for veh in ("HNES", "passive (no HNES)", "MR")}  # fmt: skip
    rep.figure("hnes_effect", figure_bars(groups, vals, ylabel="rad, m, m/s²",
               title="HNES, no HNES and MR vehicles at 1.1256 m/s"),
               "What the energy sinks add: the HNES vehicle against the same vehicle without "
               "them (indistinguishable) and against the MR stand-in")  # fmt: skip
    rep.claims(claims_of(study))
    rep.checks(list(study.checks))
    rep.computed([
        ("Vehicles", "presets 'hnes-half-vehicle' (default: suspension 16000 N/m, tyre "
         "160000 N/m — the printed 1600 / 16000 N/m ×10 [inferred]; printed_stiffness=True gives "
         "the printed values), 'hnes-half-vehicle' with hnes=False (no energy sinks), "
         "'mr-half-vehicle' (Spencer MR damper at 0 V in place of the 980 N·s/m damper "
         "[inferred]); tyres without damping, bilateral"),
        ("Inferred values", f"HNES Bouc–Wen initial stiffness κ = {KAPPA:g} N/m (not given); "
         f"SDOF HNES mass m2 = {M2_DEFAULT:g} kg (not given; {', '.join(map(str, s['m2']))} kg "
         f"shown); random road ISO class {s['road_class']} (cited, not printed)"),
        ("Roads", "bump q(t) = 0.11 (1 − cos 8πt)/2 on 0.5–0.75 s for the front wheel, the rear "
         "delayed by (L1 + L2)/v (2.5 s at 1.1256 m/s, 0.141 s at 20 m/s; the paper's 0.0938 s "
         "is shown as a 30 m/s case); random: harmonic superposition (eq 29) of "
         f"{s['n_harmonics']} midpoint bins over 0.011–2.83 cycles/m, faded in over the first "
         f"second, {s['n_random']} realizations from seed {s['seed']}"),
        ("Indices", "ride comfort eq 36 √(mean (a/g)²) of the chassis acceleration; drive "
         "safety eq 37 √(mean (F_dyn/F_stat)²) with F_dyn the dynamic tyre load; F_stat either "
         "as printed in eq 38, (M1 + Mi + M2)g = 7740 N for both tyres, or the tyre's load in "
         "the static equilibrium (physical); over 20 s"),
        ("Solvers", f"compiled RK4 dt = {s['dt'] * 1e3:g} ms (adaptive Dormand-Prince for the "
         "stiff MR damper); the SDOF test with Newmark average acceleration h = 0.01 s as the "
         "paper; Newmark, Dormand-Prince and PEM as second methods"),
        ("Run", f"{study.mode} run"),
        *(("Warning raised", w) for w in study.warnings),
    ])  # fmt: skip
    return rep


def write_seed003(study: Seed003Study, outdir) -> dict:
    """Write ``report.html``, ``summary.json``, the tables (CSV) and figures (PNG)."""
    return build_report(study).write(outdir, extra=study.summary())
