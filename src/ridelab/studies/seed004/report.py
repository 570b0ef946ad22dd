"""Seed 004, the report: the tables beside the paper's, the claims and their computed status,
the figures (``report.html``, ``summary.json``, CSV, PNG)."""

from __future__ import annotations

import numpy as np

from ridelab.model.presets import preset
from ridelab.studies import verdicts as V
from ridelab.studies.seed004.study import (
    LABELS,
    PAPER_RANGES,
    SKYHOOK_GAIN,
    VARIANTS,
    Seed004Study,
    _tyre,
    paper_deviation,
    ranking,
)

__all__ = ["claims_of", "build_report", "write_seed004"]


def write_seed004(study: Seed004Study, outdir) -> dict:
    """Write ``report.html``, ``summary.json``, the tables (CSV) and figures (PNG)."""
    return build_report(study).write(outdir, extra=study.summary())


# ----------------------------------------------------------------------------------- report
def _dev_rows(results: dict, paper: dict | None = None) -> list:
    from ridelab.studies.report import Row

    rows = []
    for k, v in results.items():
        pu, pl = paper.get(k, (None, None)) if paper else (None, None)
        for side, vals, pv in (("upper", v.upper, pu), ("lower", v.lower, pl)):
            rows.append(Row(f"{side} deviation", "%", float(np.mean(vals)), pv, case=v.label,
                            spread=(float(np.min(vals)), float(np.max(vals))),
                            note=v.description if side == "upper" else ""))  # fmt: skip
    return rows


def _paper_order(results: dict, target: tuple[float, float]) -> str:
    """Which reading comes nearest the paper's (upper, lower) deviation."""
    dist = {k: float(np.hypot(np.mean(v.upper) - target[0], np.mean(v.lower) - target[1]))
            for k, v in results.items()}  # fmt: skip
    return min(dist, key=lambda k: dist[k])


def _range_rule(n, up: str, lo: str, pu: str, pl: str, rel: float) -> bool:
    """Both deviations within ``rel`` of the paper's (relative)."""
    return (abs(n[up] - n[pu]) <= rel * abs(n[pu])) and (abs(n[lo] - n[pl]) <= rel * abs(n[pl]))


def _same_signs(n, up: str, lo: str, pu: str, pl: str) -> bool:
    return n[up] * n[pu] > 0 and n[lo] * n[pl] > 0


def _within_factor(n, factor: float) -> bool:
    """The same signs and each deviation within ``factor`` of the paper's (either way)."""
    return _same_signs(n, "upper", "lower", "paper_upper", "paper_lower") and all(
        1 / factor <= n[a] / n[b] <= factor for a, b in (("upper", "paper_upper"),
                                                        ("lower", "paper_lower")))


def _deviation_rule(example: dict) -> V.Rule:
    """Confirmed within a factor 1.5 of the paper's deviations (same signs), partly within a
    factor 10, else not reproduced."""
    return V.tiers(
        "the same signs and each deviation within a factor 1.5 of the paper's: confirmed; "
        "within a factor 10: partly", "a factor 1.5: the paper's single realization against "
        "ridelab's mean over realizations of a road with the same spectrum; within an order "
        "of magnitude the effect is the same in kind, its size is not",
        ((lambda n: _within_factor(n, 1.5), V.CONFIRMED),
         (lambda n: _within_factor(n, 10.0), V.PARTLY)), example=example)


#: the verdict rules of the seed-004 claims (functions of numbers: see tests/studies)
RULES = {
    "linear_range": V.tiers(
        "not checkable where the road level was fitted to this range; else both extremes "
        "within 5 % of −5.00 / 4.49 m/s²", "a fitted quantity checks the calibration only",
        ((lambda n: bool(n["road_level_fitted_to_it"]), V.NOT_CHECKABLE),
         (lambda n: abs(n["upper"] / 4.49 - 1) <= 0.05 and abs(n["lower"] / -5.00 - 1) <= 0.05,
          V.CONFIRMED)),
        example={"road_level_fitted_to_it": True, "upper": 4.49, "lower": -5.0}),
    "mass": V.predicate(
        "the paper's deviation inside ridelab's spread over the realizations, or both "
        "within 0.5 percentage points", "0.5 pp: the paper prints two decimals of a few-per-"
        "cent effect of one realization",
        lambda n: bool(n["paper_in_spread"]) or n["largest_deviation_pp"] < 0.5,
        example={"paper_in_spread": False, "largest_deviation_pp": 0.3}),
    "tyre_spring": V.tiers(
        "not checkable where the speed was chosen to match it; else both within 0.5 pp",
        "a fitted quantity checks the calibration only",
        ((lambda n: bool(n["speed_fitted_to_it"]), V.NOT_CHECKABLE),
         (lambda n: n["largest_deviation_pp"] < 0.5, V.CONFIRMED)),
        example={"speed_fitted_to_it": True, "largest_deviation_pp": 0.1}),
    "spring": _deviation_rule(example={"upper": 2.0, "lower": 1.0, "paper_upper": 44.0,
                                       "paper_lower": 63.0}),
    "damper": _deviation_rule(example={"upper": 4.0, "lower": -11.5, "paper_upper": 2.0,
                                       "paper_lower": -2.2}),
    "tyre_damper": V.tiers(
        "a reading within 25 % of the paper's narrowing: confirmed; a reading that narrows "
        "(both deviations < 0): partly", "25 %: one realization against ridelab's mean",
        ((lambda n: any(_range_rule(n, f"{r}_upper", f"{r}_lower", "paper_upper",
                                    "paper_lower", 0.25) for r in ("printed", "scaled")),
          V.CONFIRMED),
         (lambda n: any(n[f"{r}_upper"] < 0 and n[f"{r}_lower"] < 0
                        for r in ("printed", "scaled")), V.PARTLY)),
        example={"printed_upper": 30.0, "printed_lower": 25.0, "scaled_upper": 0.1,
                 "scaled_lower": 0.2, "paper_upper": -12.9, "paper_lower": -10.8}),
    "ranking": V.predicate(
        "ridelab ranks the spring first, as the paper does", "the ordering is the claim",
        lambda n: n["spring_rank"] == 1 and bool(n["paper_top_is_spring"]),
        example={"spring_rank": 4, "paper_top_is_spring": True}),
    "semi_active": V.predicate(
        "skyhook RMS body acceleration < the passive car's", "the sign is the claim",
        lambda n: n["skyhook_rms"] < n["passive_rms"],
        example={"skyhook_rms": 1.5, "passive_rms": 1.9}),
}


def claims_of(study: Seed004Study) -> list:
    """The paper's claims and ridelab's finding for each."""
    from ridelab.studies.report import Claim

    v = study.variants
    out = []

    def mean2(r):
        return float(np.mean(r.upper)), float(np.mean(r.lower))

    def within(r, key):
        pu, pl = paper_deviation(key)
        return (min(r.upper) <= pu <= max(r.upper)) and (min(r.lower) <= pl <= max(r.lower))

    lin = study.linear.minmax
    out.append(Claim(
        "The linear passive car's sprung-mass acceleration spans −5.00 … 4.49 m/s² on the "
        "paper's random road", None,
        f"the road is not given: its level was fitted to this range (mean over the "
        f"realizations {lin[:, 0].mean():.2f} … {lin[:, 1].mean():.2f} m/s²), so this is "
        "the calibration, not a check",
        RULES["linear_range"], {"road_level_fitted_to_it": True,
                                "upper": float(lin[:, 1].mean()), "lower": float(lin[:, 0].mean())},
    ))  # fmt: skip
    for key in ("nl-sprung-mass", "nl-unsprung-mass"):
        r = v[key]
        u, low = mean2(r)
        pu, pl = paper_deviation(key)
        out.append(Claim(
            f"The nonlinear {LABELS[key]} changes the range by {pu:+.2f} % (upper) and "
            f"{pl:+.2f} % (lower)",
            None,
            f"ridelab: {u:+.2f} % / {low:+.2f} % (over the realizations {min(r.upper):+.2f} … "
            f"{max(r.upper):+.2f} % and {min(r.lower):+.2f} … {max(r.lower):+.2f} %); the "
            "mass polynomial's variable is read as the displacement from equilibrium "
            "[inferred], so the mass is its constant term",
            RULES["mass"], {"paper_in_spread": bool(within(r, key)),
                            "largest_deviation_pp": max(abs(u - pu), abs(low - pl))},
        ))  # fmt: skip
    r = v["nl-tyre-spring"]
    u, low = mean2(r)
    out.append(Claim(
        "The speed-dependent tyre stiffness changes the range by −3.78 % / −2.40 %", None,
        f"ridelab {u:+.2f} % / {low:+.2f} % — by construction: the speed "
        f"({study.speed:.1f} m/s, where the printed k(V) gives "
        f"{_tyre(preset('elantra-quarter-car-nl-tyre-spring')).stiffness_at(study.speed):.0f}"
        " N/m) was chosen to match this variant, since the paper gives no speed and k(V) falls "
        "steeply with it (see the speed scan)",
        RULES["tyre_spring"], {"speed_fitted_to_it": True,
                               "largest_deviation_pp": max(abs(u + 3.78), abs(low + 2.40))},
    ))  # fmt: skip
    sp = study.readings["spring"]
    cu, cl = mean2(sp["consistent"])
    near = _paper_order(sp, paper_deviation("nl-spring"))
    nu, nl_ = mean2(sp[near])
    out.append(Claim(
        "The nonlinear spring widens the range by +44 % (upper) and +63 % (lower)", None,
        f"a spring consistent with the static equilibrium changes it by {cu:+.1f} % / "
        f"{cl:+.1f} %; the paper's order is reached only by an unbalanced reading — nearest "
        f"is '{near.replace('-', ' ')}' ({nu:+.0f} % / {nl_:+.0f} %), in which the spring "
        "works far from the point its polynomial was fitted about",
        RULES["spring"], {"upper": cu, "lower": cl, "paper_upper": 44.0, "paper_lower": 63.0},
    ))  # fmt: skip
    dm = study.readings["damper"]
    du, dl = mean2(dm["bump-stiffer"])
    pu, pl = paper_deviation("nl-damper")
    out.append(Claim(
        "The asymmetric damper (bump force above rebound) raises the upper extreme "
        f"({pu:+.2f} %) and lowers the lower one ({pl:+.2f} %)",
        None,
        f"ridelab: {du:+.1f} % / {dl:+.1f} % — "
        + ("the same signs (a larger force in bump pushes the body up)" if du * pu > 0
           and dl * pl > 0 else "other signs")
        + f", {du / pu:.1f}× the paper's upper and {dl / pl:.1f}× its lower deviation; the "
        "opposite reading (rebound stiffer) flips "
        f"the signs ({np.mean(dm['rebound-stiffer'].upper):+.1f} % / "
        f"{np.mean(dm['rebound-stiffer'].lower):+.1f} %)",
        RULES["damper"], {"upper": du, "lower": dl, "paper_upper": pu, "paper_lower": pl},
    ))  # fmt: skip
    td = study.readings["tyre damper"]
    tu, tl = mean2(td["as-printed"])
    su, sl = mean2(td["scaled-to-table-1"])
    out.append(Claim(
        "The speed-dependent tyre damping narrows the range by 12.9 % / 10.8 %", None,
        f"as printed (~{td['as-printed'].info['tyre_damping_N_s_per_m'] / 138.54:.0f}× Table "
        f"1's ct) it widens it by {tu:+.0f} % / {tl:+.0f} % — stiff damping ties the wheel "
        f"to the road's velocity; scaled to Table 1's ct it changes it by {su:+.2f} % / "
        f"{sl:+.2f} %; no reading narrows it by 11–13 %",
        RULES["tyre_damper"], {"printed_upper": tu, "printed_lower": tl, "scaled_upper": su,
                               "scaled_lower": sl, "paper_upper": -12.9, "paper_lower": -10.8},
    ))  # fmt: skip
    rank = ranking(study)
    top_p = min(rank, key=lambda x: x["paper_rank"])["variant"]
    top_o = min(rank, key=lambda x: x["ridelab_rank"])["variant"]
    spring_rank = next(x["ridelab_rank"] for x in rank if x["variant"] == "suspension spring")
    out.append(Claim(
        "The spring nonlinearity is by far the most significant; mass and damper matter less",
        None,
        f"with the variants as printed ridelab ranks the {top_o} first and the spring "
        f"{spring_rank}th of 6; the spring dominates only in a reading that is out of "
        "equilibrium",
        RULES["ranking"], {"spring_rank": spring_rank,
                           "paper_top_is_spring": top_p == "suspension spring"},
    ))  # fmt: skip
    sa = study.readings["semi-active"]
    lin_rms = float(np.mean(study.linear.rms[:, 0]))
    sky = float(np.mean(sa["skyhook"].runs.rms[:, 0]))
    out.append(Claim(
        "A semi-active suspension (css = 35441 N·s/m) improves on the passive one",
        None,
        f"the paper shows no semi-active result; with css as the ceiling of a continuous "
        f"skyhook damper (gain {SKYHOOK_GAIN:g} N·s/m, chosen) the RMS body acceleration falls "
        f"from {lin_rms:.2f} to {sky:.2f} m/s², at the cost of suspension travel and tyre "
        "load (table above); css "
        "as a passive coefficient instead locks the suspension "
        f"({float(np.mean(sa['css-passive'].runs.rms[:, 0])):.2f} m/s²)",
        RULES["semi_active"], {"skyhook_rms": sky, "passive_rms": lin_rms},
    ))  # fmt: skip
    return out


def build_report(study: Seed004Study):
    """The seed-004 report (:class:`~ridelab.studies.report.Report`)."""
    from ridelab.plot.studies import figure_bars, figure_curves, figure_histories
    from ridelab.studies.report import Report, Row, Table

    s = study.settings
    rep = Report("seed-004", "Seed 004 — the Hyundai Elantra 1992 quarter car with nonlinear "
                 "mass, spring, damper and tyre, reproduced")  # fmt: skip
    rep.heading("What the paper did")
    rep.paragraph(
        "A 2-DOF quarter car (Table 1: 214.65 / 21.46 kg, 12394 N/m, 1385.4 N·s/m, tyre "
        "123940 N/m and 138.54 N·s/m) runs on an unspecified 'actual random road' in "
        "Simulink; one nonlinearity at a time replaces the linear law (sprung and unsprung "
        "mass polynomials, a cubic spring with preload fitted to measured data, a quadratic "
        "asymmetric damper, speed-dependent tyre stiffness and damping with lift-off) and the "
        "range of the sprung-mass acceleration is compared with the linear model's."
    )
    rep.heading("The road, reconstructed")
    lin = study.linear.minmax
    rep.paragraph(
        f"For an ISO 8608 road with waviness w = 2 the linear response depends on Gd(n0)·v "
        f"only. Fitting the mean range over {s['n']} realizations of {s['duration']:g} s to "
        f"the paper's −5.00 … 4.49 m/s² gives Gd(n0)·v = {study.gd_v:.4g} m⁴/s. The speed "
        f"then only matters to the two tyre variants; it was chosen so that the tyre-spring "
        f"variant's mean deviation equals the paper's: v = {study.speed:.2f} m/s, hence "
        f"Gd(n0) = {study.gd_n0 * 1e6:.0f}e-6 m³ — ISO class {study.road_class}. This uses one "
        "of the paper's numbers, so the tyre-spring agreement below is a fit; every other "
        "variant is a prediction."
    )
    rep.table(Table("road_fit", "The linear model on the reconstructed road", [
        Row("min body acceleration", "m/s^2", float(lin[:, 0].mean()), -5.00,
            spread=(float(lin[:, 0].min()), float(lin[:, 0].max())), case="fitted road"),
        Row("max body acceleration", "m/s^2", float(lin[:, 1].mean()), 4.49,
            spread=(float(lin[:, 1].min()), float(lin[:, 1].max())), case="fitted road"),
        *[Row("min / max body acceleration", "m/s^2", x["mean_min"], None,
              case=f"v = {x['speed_m_s']:.1f} m/s, same Gd·v",
              note=f"max {x['mean_max']:.2f} m/s²: the range depends on Gd·v only")
          for x in study.invariance],
    ]))  # fmt: skip
    scan = study.speed_scan
    sv = np.array([x["speed_m_s"] for x in scan])
    rep.figure("speed_fit", figure_curves(
        sv, {"upper": np.array([x["upper_pct"] for x in scan]),
             "lower": np.array([x["lower_pct"] for x in scan]),
             "mean": np.array([x["mean_deviation_pct"] for x in scan])},
        xlabel="speed v [m/s] (Gd(n0) = fitted Gd·v / v)",
        ylabel="tyre-spring deviation [%]", title="choosing the speed",
        hlines={"paper's mean deviation": float(np.mean(paper_deviation("nl-tyre-spring")))},
        vlines={f"chosen {study.speed:.2f} m/s": study.speed}),
        "The tyre-spring variant's deviation from the linear model against speed, with the "
        "road level adjusted so that Gd(n0)·v stays fitted: the printed k(V) falls from "
        "170 kN/m at 15 m/s to 89 kN/m at 25 m/s, so the deviation changes sign near 22 m/s; "
        "the chosen speed is where the mean meets the paper's")  # fmt: skip
    rep.heading("The six variants beside the paper")
    paper = {k: paper_deviation(k) for k in VARIANTS}
    rep.table(Table("variants", "Deviation of the sprung-mass acceleration extremes from the "
                    "linear model (upper: max/max_lin − 1; lower: |min|/|min_lin| − 1; the "
                    "paper's values from its printed ranges)",
                    _dev_rows(study.variants, paper)))  # fmt: skip
    rep.table(Table("ranges", "Sprung-mass acceleration ranges, mean over the realizations", [
        Row(q, "m/s^2", float(np.mean(r.runs.minmax[:, i])), PAPER_RANGES[k][i], case=r.label,
            spread=(float(np.min(r.runs.minmax[:, i])), float(np.max(r.runs.minmax[:, i]))))
        for k, r in study.variants.items() for i, q in ((0, "min"), (1, "max"))
    ]))  # fmt: skip
    names = [LABELS[k] for k in VARIANTS]
    vals = {k: study.variants[k] for k in VARIANTS}
    rep.figure("deviations", figure_bars(
        [f"{n} {side}" for n in names for side in ("upper", "lower")],
        {"paper": [paper[k][i] for k in VARIANTS for i in (0, 1)],
         "ridelab (mean)": [float(np.mean(getattr(vals[k], side))) for k in VARIANTS
                            for side in ("upper", "lower")]},
        spreads={"ridelab (mean)": [(float(np.min(getattr(vals[k], side))),
                                     float(np.max(getattr(vals[k], side))))
                                    for k in VARIANTS for side in ("upper", "lower")]},
        ylabel="deviation from the linear model [%]", log=True,
        title="deviation of the acceleration extremes, paper vs ridelab"),
        "Each variant's deviation of the upper and lower acceleration extreme from the linear "
        "model: the paper against ridelab's mean, with the min–max over the realizations as "
        "whiskers (symmetric-log axis)")  # fmt: skip
    rep.heading("Ranking of the effects")
    rep.table(Table("ranking", "The variants ordered by the paper's mean |deviation|",
                    ranking(study), columns={
                        "variant": "the nonlinearity",
                        "paper_rank": "its rank in the paper (1 = largest effect)",
                        "paper_mean_abs_deviation_pct": "the paper's mean |deviation|, %",
                        "ridelab_rank": "its rank in ridelab (variants as printed)",
                        "ridelab_mean_abs_deviation_pct": "ridelab's mean |deviation|, %",
                    }))  # fmt: skip
    for group, title, key, explain in (
        ("spring", "The spring, read five ways", "nl-spring",
         "The printed spring carries a preload k0 = −2316.4 N, close to the body weight "
         "(2106 N): how the preload and gravity enter decides where on the cubic the spring "
         "works. Both consistent readings keep the spring near the point its polynomial was "
         "fitted about and change the range by a few per cent; leaving out gravity or the "
         "preload moves the operating point 8 cm along the cubic, where the spring is five "
         "times stiffer, and starting out of equilibrium adds a start transient — these give "
         "the paper's order of magnitude."),
        ("damper", "The damper, read three ways", "nl-damper",
         "The quadratic term keeps its sign, so the damper is asymmetric; which direction is "
         "stiffer depends on the sign convention of ẋ. The paper states that bump force "
         "exceeds rebound force."),
        ("tyre damper", "The tyre damper, read three ways", "nl-tyre-damper",
         "The printed polynomial starts at c0 = 15863 N·s/m, about 115 times Table 1's tyre "
         "damping (138.54 N·s/m) and several times the wheel's critical damping."),
    ):  # fmt: skip
        rep.heading(title, level=3)
        rep.paragraph(explain)
        rows = _dev_rows(
            study.readings[group], {k: paper_deviation(key) for k in study.readings[group]}
        )
        rep.table(
            Table(
                f"readings_{group.replace(' ', '_')}",
                f"The {group} readings beside the paper's deviation",
                rows,
            )
        )
        if group == "spring":
            rep.table(
                Table(
                    "spring_statics",
                    "Where each spring reading works",
                    [
                        {
                            "reading": k,
                            "static_deflection_m": r.info["static_deflection_m"],
                            "tangent_stiffness_N_per_m": r.info["tangent_stiffness_N_per_m"],
                            "unbalanced_start_force_N": r.info.get("unbalanced_start_force_N"),
                        }
                        for k, r in study.readings["spring"].items()
                    ],
                    columns={
                        "reading": "how the printed law is read",
                        "static_deflection_m": "spring extension at the static equilibrium "
                        "(from zero deflection), m",
                        "tangent_stiffness_N_per_m": "the spring's stiffness there, N/m "
                        "(linear model: 12394)",
                        "unbalanced_start_force_N": "net force on the body at the start "
                        "(– when started in equilibrium), N",
                    },
                )
            )
    sp = study.readings["spring"]
    lin_t, lin_first = study.linear.t, study.linear.first
    assert lin_t is not None and lin_first is not None  # study.linear ran all n >= 1 profiles
    rep.figure("spring_readings", figure_histories(lin_t, {
        "linear vs consistent spring": {"linear": lin_first,
                                        "consistent": sp["consistent"].runs.first},
        "linear vs unbalanced readings": {
            "linear": lin_first,
            "preload without gravity": sp["preload-without-gravity"].runs.first,
            "from rest out of equilibrium": sp["from-rest-out-of-equilibrium"].runs.first}},
        ylabels={k: "body acc. [m/s²]" for k in ("linear vs consistent spring",
                                                 "linear vs unbalanced readings")},
        title=f"first realization, v = {study.speed:.1f} m/s"),
        "Sprung-mass acceleration of the first realization: the linear model against the "
        "spring consistent with the static equilibrium (nearly the same) and against two "
        "unbalanced readings (the paper's order of deviation)")  # fmt: skip
    rep.heading("The semi-active damper (css)")
    sa = study.readings["semi-active"]
    rep.paragraph(
        "Table 1 gives a semi-active damping coefficient css = 35441 N·s/m that no table uses. "
        "As a passive coefficient it nearly locks the suspension; as the ceiling of a skyhook "
        f"damper (floor 138.54 N·s/m, skyhook gain {SKYHOOK_GAIN:g} N·s/m — chosen, the paper "
        "gives no control law) the continuous law isolates the body, while the on–off law's "
        "hard switching to css jolts it."
    )
    lin_rms = study.linear.rms.mean(axis=0)
    rep.table(Table("semi_active", "RMS responses with the semi-active damper (means over the "
                    "realizations)", [
        {"case": "passive (Table 1)", "body_acc_rms": lin_rms[0], "sws_rms_mm": 1e3 * lin_rms[1],
         "dtl_rms_N": lin_rms[2], "min": float(lin[:, 0].mean()), "max": float(lin[:, 1].mean())},
        *[{"case": r.label, "body_acc_rms": float(r.runs.rms[:, 0].mean()),
           "sws_rms_mm": 1e3 * float(r.runs.rms[:, 1].mean()),
           "dtl_rms_N": float(r.runs.rms[:, 2].mean()),
           "min": float(r.runs.minmax[:, 0].mean()), "max": float(r.runs.minmax[:, 1].mean())}
          for r in sa.values()]],
        columns={"case": "the damper", "body_acc_rms": "RMS sprung-mass acceleration, m/s²",
                 "sws_rms_mm": "RMS suspension working space, mm",
                 "dtl_rms_N": "RMS dynamic tyre load, N",
                 "min": "mean min sprung-mass acceleration, m/s²",
                 "max": "mean max sprung-mass acceleration, m/s²"}))  # fmt: skip
    rep.figure("variants_history", figure_histories(lin_t, {
        LABELS[k]: {"linear": lin_first, LABELS[k]: study.variants[k].runs.first}
        for k in VARIANTS}, ylabels={LABELS[k]: "body acc. [m/s²]" for k in VARIANTS},
        title=f"first realization, v = {study.speed:.1f} m/s", ncols=2),
        "Figures 3, 5, 7, 9, 11 and 13 of the paper recomputed: the sprung-mass acceleration of "
        "each variant against the linear model on the first realization")  # fmt: skip
    rep.claims(claims_of(study))
    rep.checks(list(study.checks))
    rep.computed([
        ("Vehicle", "preset 'elantra-quarter-car' (Table 1) and its variants "
         "'elantra-quarter-car-nl-sprung-mass', '-nl-unsprung-mass', '-nl-spring', "
         "'-nl-tyre-spring', '-nl-damper', '-nl-tyre-damper'; the linear tyre is bilateral, the "
         "tyre variants lift off as printed"),
        ("Inferred values", "the mass polynomials' variable is the displacement from "
         "equilibrium; the damper's ẋ is the compression velocity (bump stiffer, as stated); "
         "V in the tyre polynomials is the speed in m/s; the run length, the fade-in and the "
         "road (below) are not in the paper"),
        ("Road", f"ISO 8608, w = 2, 0.011–2.83 cycles/m, Gd(n0) = {study.gd_n0:.4g} m³ (class "
         f"{study.road_class}) at v = {study.speed:.2f} m/s — Gd(n0)·v fitted to the linear "
         "range, v chosen by the tyre-spring variant; IFFT synthesis, dx = 1 cm, each "
         f"profile faded in over its first {s['fade']:g} s; {s['n']} realizations from seed "
         f"{s['seed']} (the same ones for every variant)"),
        ("Runs", f"{s['duration']:g} s from rest in the static equilibrium (except the "
         "reading started out of equilibrium), statistics over the whole run"),
        ("Solvers", f"compiled fixed-step RK4, dt = {s['dt'] * 1e3:g} ms; adaptive "
         "Dormand-Prince and PEM as second methods"),
        ("Run", f"{study.mode} run"),
        *(("Warning raised", w) for w in study.warnings),
    ])  # fmt: skip
    return rep
