"""The seed-003 study: the models, the runs and the second-method checks (see the package
docstring)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ridelab.model import (
    BoucWenSpring,
    CubicSpringDamper,
    LinearSpringDamper,
    PointMass,
    VehicleModel,
    assemble,
    wheel_offsets,
)
from ridelab.model.ports import at, road
from ridelab.model.presets import preset
from ridelab.model.vehicle import Output, RoadInput
from ridelab.road import bump, iso8608, step, synthesize
from ridelab.studies.common import faded_under_wheels, peak, rms, run_with_settings
from ridelab.timedomain import RK4, Dopri5, Newmark, simulate

__all__ = ["FADE_TIME", "PAPER", "SETTINGS", "SPEEDS", "Seed003Study", "hnes_sdof", "measures",
           "random_profiles", "run_seed003", "settled_after", "wheelbase"]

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
             "random_duration": 20.0, "n_harmonics": 400, "road_class": "B", "seed": 2020,
             "pem_n": 16, "pem_duration": 60.0},
    "quick": {"sdof_duration": 100.0, "sdof_dt": 0.01, "m2": (0.05,),
              "bump_duration": 10.0, "index_duration": 20.0, "dt": 1e-3, "n_random": 2,
              "random_duration": 20.0, "n_harmonics": 200, "road_class": "B", "seed": 2020,
              "pem_n": 8, "pem_duration": 30.0},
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


def measures(sim, model, speed: float, *, t_index: float, t_settled: float | None = None) -> dict:
    """Every quantity the paper reports, from one simulation.

    Displacements from the static equilibrium (m, rad), velocities (m/s, rad/s),
    accelerations (m/s², rad/s²); the Fig 10 ratios and the indices of eqs 36–37 over the
    first ``t_index`` seconds, with both static-load readings; with ``t_settled`` (s) also
    the chassis acceleration peak and RMS after ``t_settled`` (``"... settled"``).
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
    if t_settled is not None:
        late = sim.t >= t_settled
        out["chassis acceleration peak settled"] = peak(a4[late])
        out["chassis acceleration rms settled"] = rms(a4[late])
    for reading in ("printed", "physical"):
        loads = static_loads(model, speed, reading)
        for axle in ("front", "rear"):
            ratio = sim[f"dtl_{axle}"][keep] / loads[axle]
            out[f"{axle} F_dyn/F_stat peak ({reading})"] = peak(ratio)
            out[f"drive safety {axle} ({reading})"] = rms(ratio)
    return out


#: the fade-in of the random profiles, s of travel (after the wheelbase: a start at rest in the
#: static equilibrium needs zero elevation and slope under every wheel)
FADE_TIME = 1.0


def wheelbase() -> float:
    """The half vehicle's wheelbase L1 + L2 (m), the largest wheel offset of the presets."""
    return float(np.max(wheel_offsets(preset("hnes-half-vehicle"))))


def random_profiles(speed: float, settings: dict):
    """Harmonic-superposition profiles of eqs 27–31 (ISO 8608 class ``road_class``,
    0.011–2.83 cycles/m, ``n_harmonics`` midpoint bins), zero over the first wheelbase and
    faded in over the next ``speed × FADE_TIME`` metres, so that both wheels start on zero
    (:func:`ridelab.studies.common.faded_under_wheels`)."""
    rd = iso8608(settings["road_class"])
    lead = wheelbase()
    length = max(100.0, speed * settings["random_duration"] + lead + 10.0)
    seeds = np.random.SeedSequence(settings["seed"]).spawn(settings["n_random"])
    return [faded_under_wheels(
        synthesize(rd, length=length, dx=min(0.05, speed * 5e-4), seed=s, method="harmonic",
                   n_harmonics=settings["n_harmonics"]), lead, speed * FADE_TIME)
        for s in seeds]  # fmt: skip


def settled_after(speed: float) -> float:
    """Time (s) after which both wheels are past the fade-in plus 2 s to settle (the body
    modes' decay time at ζ ≈ 0.25 is below 1 s): the statistics of a start-transient-free
    record."""
    return (wheelbase() + speed * FADE_TIME) / speed + 2.0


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
                rows.append(measures(sim, model, v, t_index=settings["random_duration"],
                                     t_settled=settled_after(v)))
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
    hnes = preset("hnes-half-vehicle")
    for v in SPEEDS:
        rows = study.random[("HNES", v)]
        ens = {**s, "n_random": s["pem_n"], "random_duration": s["pem_duration"],
               "seed": s["seed"] + 1}
        each = []
        for prof in random_profiles(v, ens):
            sim = simulate(hnes, prof, speed=v, duration=s["pem_duration"], dt=s["dt"],
                           integrator=RK4())  # fmt: skip
            each.append(rms(sim["body_acc_cg"][sim.t >= settled_after(v)]))
        value = float(np.sqrt(np.mean(np.square(each))))
        sem = float(np.std(np.square(each), ddof=1) / np.sqrt(len(each)) / (2 * value**2))
        rd = iso8608(s["road_class"])
        pem = random_response(hnes, rd, speed=v, f=f, outputs=["body_acc_cg"])
        out.append(Check(
            f"random RMS chassis acceleration, {v:g} m/s", "m/s^2", value,
            f"time domain, {len(each)} harmonic-superposition realizations x "
            f"{s['pem_duration']:g} s from seed {ens['seed']}, after t = {settled_after(v):.2f} "
            "s (both wheels start on zero)",
            float(pem.rms["body_acc_cg"]), "PEM of the model linearized at its equilibrium",
            0.03,
            note=f"3 %: the realizations' RMS spread {min(each):.4g} … {max(each):.4g} m/s², "
                 f"so the ensemble's standard error is {100 * sem:.1f} %; the HNES is nearly "
                 "linear at these amplitudes",
        ))  # fmt: skip
        late = [r["chassis acceleration peak settled"] for r in rows]
        out.append(Check(
            f"random peak chassis acceleration A4, {v:g} m/s", "m/s^2",
            float(np.mean([r["chassis acceleration peak"] for r in rows])),
            "over the whole record (the Table 3 value)", float(np.mean(late)),
            f"over t >= {settled_after(v):.2f} s only (both wheels past the fade-in, 2 s to "
            "settle): the start-transient-free value", 0.10,
            note="equal within 10 %: the record starts without a transient",
        ))  # fmt: skip
    return tuple(out)
