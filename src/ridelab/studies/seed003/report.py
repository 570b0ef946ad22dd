"""The seed-003 report: the claims with their verdict rules, the tables and the figures
(the study runs in :mod:`ridelab.studies.seed003.study`)."""

from __future__ import annotations

import numpy as np

from ridelab.studies import verdicts as V
from ridelab.studies.seed003.study import KAPPA, M2_DEFAULT, PAPER, SPEEDS, G, Seed003Study

__all__ = ["RULES", "build_report", "claims_of", "write_seed003"]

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


def _sdof_ok(n, v0: float) -> bool:
    """Both maxima of the impulse ``v0`` within 10 % of the paper's (Fig 3, text)."""
    return all(abs(n[f"x{i + 1} v0={v0:g}"] / p - 1) <= 0.10
               for i, p in enumerate(PAPER["sdof"][v0]))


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
    "sdof": V.tiers(
        "the four maxima of Fig 3 (x1, x2 at v0 = 0.35 and 2 m/s) within 10 %: confirmed; the "
        "pair of one impulse within 10 %: partly",
        "10 %: the maxima are printed at two digits and m2, κ are inferred (not given)",
        ((lambda n: all(_sdof_ok(n, v0) for v0 in (0.35, 2.0)), V.CONFIRMED),
         (lambda n: any(_sdof_ok(n, v0) for v0 in (0.35, 2.0)), V.PARTLY)),
        example={"x1 v0=0.35": 0.34, "x2 v0=0.35": 0.46, "x1 v0=2": 1.94, "x2 v0=2": 2.52}),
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
    sd = {f"x{i + 1} v0={v0:g}": study.sdof[(M2_DEFAULT, v0)][f"x{i + 1} max"]
          for v0 in (0.35, 2.0) for i in range(2)}  # fmt: skip
    out.append(Claim(
        "Fig 3: after an impulse the primary mass and the HNES reach X1 = 0.12 m, X3 = 0.01 m "
        "(v0 = 0.35 m/s) and X1 = 2.1 m, X2 = 2.3 m (v0 = 2 m/s)", None,
        f"ridelab (Newmark h = 0.01 s, m2 = {M2_DEFAULT:g} kg, κ = {KAPPA:g} N/m inferred): "
        f"{sd['x1 v0=0.35']:.3f} / {sd['x2 v0=0.35']:.3f} m at 0.35 m/s and "
        f"{sd['x1 v0=2']:.3f} / {sd['x2 v0=2']:.3f} m at 2 m/s. A primary system of 1 kg on "
        "1 N/m swings by about v0/ω = v0 × 1 s, so 0.12 m at 0.35 m/s would need a sink that "
        "takes most of the energy in the first swing, which the printed HNES (KNL = 1 N/m³, "
        "C2 = 0.01 N·s/m) cannot",
        RULES["sdof"], sd,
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
    from ridelab.plot.studies import figure_bars
    from ridelab.studies.report import Report, Row, Table
    from ridelab.studies.seed003.figures import figure_bump, figure_random, figure_sdof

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
    rep.figure("figure3", figure_sdof(study),
               "Figure 3 of the paper recomputed: displacements of the primary mass x1 and the "
               "HNES mass x2 after an impulse v0; dashed black: the maxima the paper prints")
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
    for v in SPEEDS:
        rep.figure(f"figure5_{v:g}".replace(".", "_"), figure_bump(study, v),
                   f"Figures 5 and 6 of the paper recomputed at {v:g} m/s: displacements, "
                   "velocities and accelerations of driver, chassis and pitch (corrected "
                   "stiffness); black diamonds: the paper's readings of Figs 5–6, placed at the "
                   "times of ridelab's extremes")  # fmt: skip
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
    rh = study.random[("HNES", 1.1256)]
    rep.paragraph(
        "Every profile is zero over its first wheelbase (2.814 m) and fades in over the next "
        "second of travel, so both wheels start on zero elevation and slope with the vehicle at "
        "rest in its static equilibrium (a fade over speed × 1 s alone, 1.13 m at 1.1256 m/s, "
        "would leave the front wheel, which starts a wheelbase into the profile, on a step of "
        "millimetres and put a start transient into the peaks). The peak chassis acceleration "
        f"over the whole record is {_mean_rows(rh, 'chassis acceleration peak')[0]:.3g} m/s² "
        "and over the settled record (both wheels past the fade, 2 s more) "
        f"{_mean_rows(rh, 'chassis acceleration peak settled')[0]:.3g} m/s² (see the checks)."
    )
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
        rep.figure(f"figure7_9_{v:g}".replace(".", "_"), figure_random(study, v),
                   f"Figures 7–9 of the paper recomputed at {v:g} m/s (first realization): "
                   "chassis displacement and pitch, chassis acceleration and the road under each "
                   "wheel (both start on zero); dashed black: the paper's printed peaks")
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
    groups = ["pitch U3, bump [rad]", "chassis U4, bump [m]", "RMS A4, random [m/s²]"]
    vals = {f"ridelab {veh}": [study.bump[(veh, 1.1256)]["pitch max"],
                               study.bump[(veh, 1.1256)]["chassis max"],
                               _mean_rows(study.random[(veh, 1.1256)],
                                          "chassis acceleration rms")[0]]
            for veh in ("HNES", "passive (no HNES)", "MR")}  # fmt: skip
    t3 = PAPER["table3"]
    vals["paper Table 3, HNES"] = [t3["HNES bump"]["U3"], t3["HNES bump"]["U4"], np.nan]
    rep.figure("hnes_effect", figure_bars(groups, vals, ylabel="pitch [rad], chassis [m], "
               "acceleration [m/s²]", title="HNES, no HNES and MR vehicles at 1.1256 m/s"),
               "What the energy sinks add: the HNES vehicle against the same vehicle without "
               "them (indistinguishable) and against the MR stand-in; grey: the paper's Table 3 "
               "bump peaks of the HNES vehicle (it prints no RMS; its MR column is another "
               "paper's model)")  # fmt: skip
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
         f"{s['n_harmonics']} midpoint bins over 0.011–2.83 cycles/m, zero over the first "
         "wheelbase (2.814 m) and faded in (half-cosine) over the next second of travel, so both "
         f"wheels start on zero (the paper's profiles start at zero); {s['n_random']} "
         f"realizations from seed {s['seed']}"),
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
