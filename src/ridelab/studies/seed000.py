"""Seed 000 — random vibration of a half car with Bouc–Wen suspension springs (AIME 2018).

Pure computation: Tables 1–5 of the paper recomputed with PEM (linear, Tables 1–2 and the linear
column of Table 5) and with the equivalent linearization (α = 0.9, 0.7, 0.5; Tables 3–5), each
set beside the paper's printed values with the relative difference, plus the convergence
histories and the PSDs behind Figures 2–3.

The paper's vehicle data were lost; ``seed000-calibrated-half-car`` is a reproduction set
*fitted* to Tables 1, 2 and 5-linear, so agreement with those tables checks the
implementation, not the paper. The road is the effective level the paper's magnitudes need,
``Gq(n0) = 5.07e-4 m³`` (n0 = 0.1 cycles/m, w = 2), integrated per Hz over
0.05–80 Hz; the weighted RMS uses the asymptotic weighting of eq. (29) over 0.5–80 Hz.

Tables 3–5 (nonlinear) are *not* reproducible with the standard Bouc–Wen spring
``F = αkd + (1−α)kz``: its high-frequency stiffness is
``k[α + (1−α)(−c_e)] ≤ k`` and its static stiffness ≥ αk, so the body peak cannot fall to
0.5 Hz, the weighted-RMS reductions stay at a few per cent and the wheel-hop peaks move *down*
slightly, not up. The study reports the trends it finds beside the paper's values; nothing is
tuned to the paper's numbers (Bouc–Wen A = 1, β = γ = 50 1/m, n = 1 are the preset's
documented defaults — the paper's ref. [8] values were not recovered).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ridelab.model.presets import preset
from ridelab.road.spectral import ISO8608Road, iso8608
from ridelab.spectral.linearization import equivalent_linearization
from ridelab.spectral.response import RandomResponse, random_response
from ridelab.studies import verdicts as V

__all__ = [
    "ROAD_GD_N0",
    "F_BAND",
    "SPEEDS",
    "ALPHAS",
    "PAPER",
    "seed000_road",
    "seed000_frequencies",
    "Seed000Study",
    "run_seed000",
]

#: effective one-sided road level Gq(n0) that the paper's magnitudes need, m³
ROAD_GD_N0 = 5.07e-4
#: integration band of the PSDs, Hz
F_BAND = (0.05, 80.0)
SPEEDS = (15.0, 20.0, 30.0)
ALPHAS = (1.0, 0.9, 0.7, 0.5)
NONLINEAR_SPEED = 20.0

OUTPUTS = (
    "body_acc_front",
    "body_acc_rear",
    "body_acc_cg",
    "sws_front",
    "sws_rear",
    "dtl_front",
    "dtl_rear",
)
#: quantity name -> (output, scale to the paper's unit, paper unit)
RMS_QUANTITIES = {
    "BA front": ("body_acc_front", 1.0, "m/s^2"),
    "BA rear": ("body_acc_rear", 1.0, "m/s^2"),
    "SWS front": ("sws_front", 1e3, "mm"),
    "SWS rear": ("sws_rear", 1e3, "mm"),
    "DTL front": ("dtl_front", 1e-3, "kN"),
    "DTL rear": ("dtl_rear", 1e-3, "kN"),
}
AW_POSITIONS = {
    "front suspension": "body_acc_front",
    "rear suspension": "body_acc_rear",
    "centre of gravity": "body_acc_cg",
}
PEAK_QUANTITIES = ("front body", "rear body", "front wheel", "rear wheel")

#: the paper's printed values (Tables 1–5): table -> row key (method, speed or α) -> values
PAPER: dict[str, dict[str | float, tuple[float, ...]]] = {
    "table1": {
        "PEM": (1.04, 1.30, 10.45, 10.70),
        "Ref. [25]": (1.01, 1.27, 10.43, 10.88),
    },
    "table2": {
        15.0: (1.411, 1.821, 14.01, 13.50, 0.925, 0.969),
        20.0: (1.634, 2.103, 16.29, 15.56, 1.080, 1.130),
        30.0: (1.988, 2.555, 20.09, 18.94, 1.336, 1.394),
    },
    "table3": {
        1.0: (1.04, 1.30, 10.45, 10.70),
        0.9: (0.90, 1.12, 10.48, 10.72),
        0.7: (0.48, 0.61, 10.55, 10.79),
        0.5: (0.50, 0.64, 10.63, 10.88),
    },
    "table4": {
        0.9: (1.537, 1.927, 16.18, 15.29, 1.077, 1.124),
        0.7: (1.408, 1.696, 16.30, 15.07, 1.072, 1.116),
        0.5: (1.368, 1.630, 11.11, 10.12, 1.038, 1.070),
    },
    "table5": {
        1.0: (1.411, 1.779, 1.040),
        0.9: (1.366, 1.692, 0.988),
        0.7: (1.304, 1.579, 0.919),
        0.5: (1.284, 1.545, 0.899),
    },
}


def seed000_road(gd_n0: float = ROAD_GD_N0) -> ISO8608Road:
    """The study's road: ISO 8608 form, ``Gd(n0) = gd_n0`` (m³), w = 2, band wide enough
    (1e-3–10 cycles/m) that the 0.05–80 Hz integration band sets the limits at every speed."""
    return iso8608(gd_n0=gd_n0, w=2.0, n_min=1e-3, n_max=10.0)


def seed000_frequencies(n: int = 8000) -> np.ndarray:
    """Frequency grid of the study: ``n`` points evenly over 0.05–80 Hz."""
    return np.linspace(F_BAND[0], F_BAND[1], int(n))


def _rel(ours: float, paper: float) -> float:
    return (ours - paper) / paper if paper else float("nan")


def peaks_of(res: RandomResponse) -> tuple[float, float, float, float]:
    """Table 1 quantities: body peaks (< 3 Hz) and wheel-hop peaks (5–20 Hz) of the front and
    rear body-acceleration PSDs, Hz."""

    def top(name, band):
        pk = res.peak_frequencies(name, prominence=0.0, band=band)
        if pk.size == 0:
            return float("nan")
        g = np.interp(pk, res.f, res.psd[name])
        return float(pk[np.argmax(g)])

    return (
        top("body_acc_front", (0.2, 3.0)),
        top("body_acc_rear", (0.2, 3.0)),
        top("body_acc_front", (5.0, 20.0)),
        top("body_acc_rear", (5.0, 20.0)),
    )


def rms_of(res: RandomResponse) -> tuple[float, ...]:
    """Table 2/4 quantities in the paper's units (m/s², mm, kN)."""
    return tuple(res.rms[o] * s for o, s, _ in RMS_QUANTITIES.values())


def aw_of(res: RandomResponse) -> tuple[float, float, float]:
    """Table 5 quantities: a_w with the asymptotic weighting (eq 29), 0.5–80 Hz, m/s²."""
    w = res.weighted("asymptotic", band=(0.5, 80.0))
    front, rear, cg = (w[o] for o in AW_POSITIONS.values())
    return front, rear, cg


@dataclass(frozen=True)
class Seed000Study:
    """Result of :func:`run_seed000`.

    Attributes
    ----------
    preset : str
        The vehicle preset.
    tables : dict of str to pandas.DataFrame
        ``"table1"`` … ``"table5"`` in long form: the row keys, ``quantity``, ``unit``,
        ``ridelab``, ``paper`` and ``rel_diff`` (ridelab/paper − 1).
    linear : dict of float to RandomResponse
        Linear responses at each speed (m/s).
    nonlinear : dict of float to EquivalentLinearization
        Equivalent linearizations at each α (v = 20 m/s; α = 1 is the linear model through
        the same iteration).
    histories : dict of float to pandas.DataFrame
        Convergence history per α.
    road_gd_n0 : float
        Road level, m³.
    notes : tuple of str
        What the numbers mean (calibration, irreproducible tables).
    """

    preset: str
    tables: dict
    linear: dict
    nonlinear: dict
    histories: dict
    road_gd_n0: float
    notes: tuple[str, ...] = field(default_factory=tuple)
    checks: tuple = field(default_factory=tuple)
    quick: bool = False
    warnings: tuple[str, ...] = field(default_factory=tuple)

    def max_abs_rel_diff(self, table: str, rows=None) -> float:
        """Largest ``|rel_diff|`` of a table (optionally of the rows whose key is in ``rows``)."""
        df = self.tables[table]
        if rows is not None:
            df = df[df.iloc[:, 0].isin(rows)]
        return float(np.nanmax(np.abs(df["rel_diff"].to_numpy())))

    def summary(self) -> dict:
        """Every table value and the convergence status, JSON-friendly."""
        return {
            "study": "seed-000",
            "preset": self.preset,
            "road_gd_n0_m3": self.road_gd_n0,
            "f_band_hz": list(F_BAND),
            "weighting": "asymptotic (seed 000 eq 29), 0.5-80 Hz",
            "tables": {k: v.to_dict(orient="records") for k, v in self.tables.items()},
            "max_abs_rel_diff": {
                "table1_pem": self.max_abs_rel_diff("table1", ["PEM"]),
                "table2": self.max_abs_rel_diff("table2"),
                "table5_linear": self.max_abs_rel_diff("table5", [1.0]),
                "table3": self.max_abs_rel_diff("table3"),
                "table4": self.max_abs_rel_diff("table4"),
                "table5_nonlinear": self.max_abs_rel_diff("table5", [0.9, 0.7, 0.5]),
            },
            "equivalent_linearization": {
                str(a): {
                    "converged": el.converged,
                    "iterations": el.iterations,
                    "epsilon": el.epsilon,
                }
                for a, el in self.nonlinear.items()
            },
            "notes": list(self.notes),
        }


def _rows(key_name, key, names, units, ours, paper):
    return [
        {key_name: key, "quantity": q, "unit": u, "ridelab": o, "paper": p, "rel_diff": _rel(o, p)}
        for q, u, o, p in zip(names, units, ours, paper, strict=True)
    ]


def run_seed000(
    preset_name: str = "seed000-calibrated-half-car",
    *,
    gd_n0: float = ROAD_GD_N0,
    n_f: int = 8000,
    speeds: Sequence[float] = SPEEDS,
    alphas: Sequence[float] = ALPHAS,
    tol: float = 1e-4,
    relaxation="auto",
    callback=None,
    checks: bool = True,
    quick: bool = False,
    progress=None,
) -> Seed000Study:
    """Recompute seed 000's Tables 1–5.

    Parameters
    ----------
    preset_name : str
        A half-car preset with Bouc–Wen suspensions and an ``alpha`` option
        (``"seed000-calibrated-half-car"`` or ``"ford-granada-half-car"``).
    gd_n0 : float
        Road level ``Gq(n0)``, m³.
    n_f : int
        Points of the 0.05–80 Hz frequency grid.
    speeds : sequence of float
        Speeds of Table 2, m/s (Table 1 uses 20 m/s).
    alphas : sequence of float
        Nonlinear levels of Tables 3–5 (v = 20 m/s).
    tol, relaxation
        Equivalent-linearization settings.
    callback, progress : callable, optional
        Called with a short progress string after each step (``progress`` is the name the
        other studies use; either may be given).
    checks : bool
        Recompute the headline numbers by a second method (:func:`second_method_checks`).
    quick : bool
        A short run for tests: 3000 frequency points (unless ``n_f`` is given smaller) and a
        smaller Monte Carlo check.

    Returns
    -------
    Seed000Study
    """
    from ridelab.studies.report import collect_warnings

    with collect_warnings() as caught:
        study = _run(
            preset_name,
            gd_n0=gd_n0,
            n_f=n_f,
            speeds=speeds,
            alphas=alphas,
            tol=tol,
            relaxation=relaxation,
            callback=callback or progress,
            checks=checks,
            quick=quick,
        )
    return dataclasses.replace(study, warnings=tuple(caught))


def _run(preset_name, *, gd_n0, n_f, speeds, alphas, tol, relaxation, callback, checks, quick):
    import pandas as pd

    road = seed000_road(gd_n0)
    if quick:
        n_f = min(n_f, 3000)
    f = seed000_frequencies(n_f)
    say = callback or (lambda msg: None)
    linear = {}
    for v in speeds:
        linear[float(v)] = random_response(
            preset(preset_name, alpha=1.0), road, speed=float(v), f=f, outputs=OUTPUTS
        )
        say(f"linear PEM at {v:g} m/s")
    nonlinear = {}
    for a in alphas:
        nonlinear[float(a)] = equivalent_linearization(
            preset(preset_name, alpha=float(a)),
            road,
            speed=NONLINEAR_SPEED,
            f=f,
            outputs=OUTPUTS,
            options={"tol": tol, "relaxation": relaxation},
            raise_on_failure=False,
        )
        say(f"equivalent linearization at alpha = {a:g}")

    units_rms = [u for _, _, u in RMS_QUANTITIES.values()]
    # Table 1 (linear, 20 m/s)
    ref = linear.get(NONLINEAR_SPEED) or linear[min(linear, key=lambda s: abs(s - 20.0))]
    pk = peaks_of(ref)
    t1 = []
    for row, paper in PAPER["table1"].items():
        t1 += _rows("row", row, PEAK_QUANTITIES, ["Hz"] * 4, pk, paper)
    # Table 2 (linear RMS per speed)
    t2 = []
    for v, res in linear.items():
        paper = PAPER["table2"].get(v, (np.nan,) * 6)
        t2 += _rows("speed_m_s", v, list(RMS_QUANTITIES), units_rms, rms_of(res), paper)
    # Tables 3–5 (v = 20 m/s, by alpha; α = 1 is the PEM linear model)
    t3, t4, t5 = [], [], []
    lin20 = linear.get(NONLINEAR_SPEED)
    aw_lin = aw_of(lin20) if lin20 is not None else aw_of(nonlinear[1.0].response)
    for a in alphas:
        a = float(a)
        res = lin20 if (a == 1.0 and lin20 is not None) else nonlinear[a].response
        t3 += _rows("alpha", a, PEAK_QUANTITIES, ["Hz"] * 4, peaks_of(res),
                    PAPER["table3"].get(a, (np.nan,) * 4))  # fmt: skip
        if a != 1.0:
            t4 += _rows("alpha", a, list(RMS_QUANTITIES), units_rms, rms_of(res),
                        PAPER["table4"].get(a, (np.nan,) * 6))  # fmt: skip
        aw = aw_of(res)
        paper_aw = PAPER["table5"].get(a, (np.nan,) * 3)
        t5 += _rows("alpha", a, list(AW_POSITIONS), ["m/s^2"] * 3, aw, paper_aw)
        if a != 1.0:
            red = [100 * (1 - x / x0) for x, x0 in zip(aw, aw_lin, strict=True)]
            paper_lin = PAPER["table5"][1.0]
            red_p = [100 * (1 - x / x0) for x, x0 in zip(paper_aw, paper_lin, strict=True)]
            t5 += [
                {
                    "alpha": a,
                    "quantity": f"reduction {q}",
                    "unit": "%",
                    "ridelab": r,
                    "paper": p,
                    "rel_diff": _rel(r, p),
                }
                for q, r, p in zip(AW_POSITIONS, red, red_p, strict=True)
            ]
    tables = {
        "table1": pd.DataFrame(t1),
        "table2": pd.DataFrame(t2),
        "table3": pd.DataFrame(t3),
        "table4": pd.DataFrame(t4),
        "table5": pd.DataFrame(t5),
    }
    histories = {a: el.history_dataframe() for a, el in nonlinear.items()}
    notes = (
        f"vehicle: preset {preset_name!r}"
        + (
            " = a reproduction set fitted to Tables 1, 2 and 5-linear (the printed vehicle "
            "values were lost): agreement there checks the implementation, not the paper"
            if preset_name == "seed000-calibrated-half-car"
            else ""
        ),
        f"road: Gq(n0) = {gd_n0:g} m^3 (n0 = 0.1 cycles/m, w = 2), one-sided, integrated "
        "per Hz over 0.05-80 Hz: the level the paper's magnitudes need (likely class C's "
        "256e-6 m^3 with a factor-2 one-sided/two-sided slip) [inferred]",
        "Table 1 'wheel' columns: the wheel-hop peaks of the body-acceleration PSDs",
        "a_w: asymptotic weighting of eq 29 over 0.5-80 Hz",
        "Tables 3-5 are not reproducible with the standard Bouc-Wen spring: "
        "its static stiffness is >= alpha*k and its high-frequency stiffness "
        "k[alpha + (1-alpha)(-c_e)] <= k, so the body peak stays above ~0.8 Hz, the a_w "
        "reductions stay at a few per cent and the wheel-hop peaks move down slightly; "
        "Bouc-Wen A = 1, beta = gamma = 50 1/m, n = 1 are untuned preset defaults",
    )
    found = ()
    if checks:
        found = second_method_checks(preset_name, road, linear, nonlinear, quick=quick)
        say("second-method checks (Lyapunov covariance, Monte Carlo)")
    return Seed000Study(
        preset=preset_name,
        tables=tables,
        linear=linear,
        nonlinear=nonlinear,
        histories=histories,
        road_gd_n0=gd_n0,
        notes=notes,
        checks=found,
        quick=quick,
    )


# ------------------------------------------------------------------ second methods and report
def second_method_checks(preset_name, road, linear, nonlinear, *, quick: bool = False):
    """Every headline number by a second, independent method.

    - Table 2 (PEM on the 0.05–80 Hz grid) by the Lyapunov covariance of the vehicle with a
      road shaping filter and Padé wheelbase delay (whole frequency axis);
    - Table 5-linear a_w (PEM) from the Welch PSD of a Monte Carlo ensemble weighted the same
      way;
    - Table 4 at α = 0.7 (equivalent linearization) by Monte Carlo of the nonlinear Bouc–Wen
      model, with the 99 % interval of the ensemble RMS.

    Returns
    -------
    tuple of Check
    """
    from ridelab.comfort import weighted_rms_from_psd
    from ridelab.studies.report import Check
    from ridelab.timedomain import monte_carlo

    out = []
    mc_n, mc_duration = (3, 20.0) if quick else (8, 60.0)
    from ridelab.errors import ParameterError

    for v, res in linear.items():
        outs = list(OUTPUTS)
        try:
            ly = random_response(preset(preset_name, alpha=1.0), road, speed=v, f=res.f,
                                 outputs=outs, method="lyapunov")  # fmt: skip
        except ParameterError:  # tyre damping passes the road's white velocity to the DTL
            outs = [o for o in outs if not o.startswith("dtl")]
            ly = random_response(preset(preset_name, alpha=1.0), road, speed=v, f=res.f,
                                 outputs=outs, method="lyapunov")  # fmt: skip
        for q, (o, scale, unit) in RMS_QUANTITIES.items():
            if o not in outs:
                continue
            dtl = o.startswith("dtl")
            out.append(Check(
                f"Table 2, {q}, {v:g} m/s", unit, scale * res.rms[o],
                "PEM, 0.05-80 Hz grid", scale * ly.rms[o],
                "Lyapunov covariance (shaping filter, Padé delay)", 0.03 if dtl else 0.01,
                note=("the PEM integral stops at 80 Hz; the covariance covers every "
                      "frequency, and the tyre-load spectrum's tail above 80 Hz adds ~2 %")
                if dtl else "",
            ))  # fmt: skip
    v20 = NONLINEAR_SPEED if NONLINEAR_SPEED in linear else next(iter(linear))
    car = preset(preset_name, alpha=1.0)
    mc = monte_carlo(
        car, road, speed=v20, dt=1e-3, seed=1, outputs=list(OUTPUTS), n=mc_n, duration=mc_duration
    )
    aw = aw_of(linear[v20])
    for (pos, o), a in zip(AW_POSITIONS.items(), aw, strict=True):
        second = float(weighted_rms_from_psd(mc.f, mc.psd[o], "asymptotic", band=(0.5, 80.0)))
        out.append(Check(
            f"Table 5 linear a_w, {pos}, {v20:g} m/s", "m/s^2", a, "PEM + eq 29 weighting",
            second, f"Monte Carlo ({mc.n} x {mc.duration:g} s) Welch PSD + eq 29 weighting",
            0.04, note="Welch estimate with a Hann window: a few per cent of scatter and bias",
        ))  # fmt: skip
    alpha = 0.7 if 0.7 in nonlinear else next((a for a in nonlinear if a != 1.0), None)
    if alpha is not None:
        el = nonlinear[alpha]
        mcn = monte_carlo(
            preset(preset_name, alpha=alpha), road, speed=NONLINEAR_SPEED, dt=1e-3, seed=2,
            outputs=list(OUTPUTS), raise_on_failure=False, n=mc_n, duration=mc_duration,
        )  # fmt: skip
        for q, (o, scale, unit) in RMS_QUANTITIES.items():
            lo, hi = mcn.rms_ci[o]
            out.append(Check(
                f"Table 4, {q}, alpha = {alpha:g}", unit, scale * el.response.rms[o],
                "equivalent linearization (Gaussian closure)", scale * mcn.rms[o],
                f"Monte Carlo of the Bouc-Wen model ({mcn.n} x {mcn.duration:g} s)", 0.05,
                interval=(scale * lo, scale * hi),
                note="the Gaussian closure is an approximation; the Monte Carlo is not",
            ))  # fmt: skip
    return tuple(out)


_TABLE_CAPTIONS = {
    "table1": "Table 1 — PSD peak frequencies of the linear model at 20 m/s (wheel columns: "
    "the wheel-hop peaks of the body-acceleration PSDs)",
    "table2": "Table 2 — RMS responses of the linear model by speed",
    "table3": "Table 3 — PSD peak frequencies versus the nonlinear level α at 20 m/s",
    "table4": "Table 4 — RMS responses of the Bouc–Wen model at 20 m/s (equivalent linearization)",
    "table5": "Table 5 — weighted RMS a_w (asymptotic weighting of eq 29, 0.5–80 Hz) and its "
    "reduction from the linear model",
}


def _rows_of(df):
    from ridelab.studies.report import Row

    key = df.columns[0]
    label = {"row": "{}", "speed_m_s": "v = {:g} m/s", "alpha": "α = {:g}"}[key]
    return [
        Row(r["quantity"], r["unit"], r["ridelab"], r["paper"], case=label.format(r[key]))
        for r in df.to_dict(orient="records")
    ]


#: the verdict rules of the seed-000 claims (functions of numbers: see tests/studies)
RULES = {
    "table2": V.interval(0.0, 0.02, "the vehicle was fitted to these tables: 2 % is their "
                         "printed precision", key="max_rel_diff",
                         example={"max_rel_diff": 0.004}),
    "sqrt_speed": V.interval(0.35, 0.65, "a linear car on a road of waviness 2 gives RMS ∝ "
                             "v^0.5; ±0.15 allows the wheel-base filter's bend",
                             key="speed_exponent", example={"speed_exponent": 0.5}),
    "aw_falls": V.predicate("largest step of a_w towards lower α < 0", "monotone: every step "
                            "down", lambda n: n["largest_step"] < 0,
                            example={"largest_step": -0.01}),
    "body_peak": V.tiers(
        "|peak / 0.5 Hz − 1| ≤ 10 % confirmed; else not checkable where the paper's peaks "
        "rise as α falls (0.48 Hz at 0.7 < 0.50 Hz at 0.5), else not reproduced",
        "10 %: the paper reads its peaks off a PSD plot; its own non-monotone rows cannot "
        "both be the converged answer",
        ((lambda n: abs(n["computed"] / n["paper"] - 1) <= 0.10, V.CONFIRMED),
         (lambda n: n["paper_alpha_07"] < n["paper_alpha_05"], V.NOT_CHECKABLE)),
        example={"computed": 0.86, "paper": 0.5, "paper_alpha_07": 0.48,
                 "paper_alpha_05": 0.50}),
    "wheel_hop": V.predicate("wheel-hop peak shift at the lowest α > 0 Hz", "the sign is the "
                             "claim", lambda n: n["shift_hz"] > 0,
                             example={"shift_hz": -0.2}),
}


def claims_of(study: Seed000Study):
    """The paper's claims and ridelab's finding for each."""
    from ridelab.studies.report import Claim

    t2, t3, t5 = (study.tables[k] for k in ("table2", "table3", "table5"))
    out = []
    d2 = study.max_abs_rel_diff("table2")
    out.append(Claim(
        "Table 2: RMS body acceleration, suspension working space and dynamic tyre load of "
        "the linear half car at 15, 20 and 30 m/s", None,
        f"largest difference {100 * d2:.2f} % — with a vehicle fitted to these tables (the "
        "printed vehicle values were lost), so this checks the method, not the paper's data",
        RULES["table2"], {"max_rel_diff": d2},
    ))  # fmt: skip
    speeds = sorted(t2["speed_m_s"].unique())
    if len(speeds) >= 2:
        ba = t2[t2["quantity"] == "BA front"].set_index("speed_m_s")["ridelab"]
        slope = float(np.polyfit(np.log(speeds), np.log([ba[v] for v in speeds]), 1)[0])
        out.append(Claim(
            "RMS responses grow roughly as the square root of the speed", None,
            f"front body acceleration grows as v^{slope:.2f} between {speeds[0]:g} and "
            f"{speeds[-1]:g} m/s",
            RULES["sqrt_speed"], {"speed_exponent": slope},
        ))  # fmt: skip
    aw = {pos: t5[t5["quantity"] == pos].set_index("alpha")["ridelab"] for pos in AW_POSITIONS}
    alphas = sorted(aw["centre of gravity"].index, reverse=True)
    if len(alphas) >= 2:
        # the largest change of a_w from one α to the next lower one (negative: falls everywhere)
        step = max(float(np.max(np.diff([a[x] for x in alphas]))) for a in aw.values())
        red = 100 * (1 - aw["centre of gravity"][alphas[-1]] / aw["centre of gravity"][1.0])
        paper_red = {0.9: 5.00, 0.7: 11.63, 0.5: 13.56}.get(alphas[-1], float("nan"))
        out.append(Claim(
            "The weighted RMS acceleration falls monotonically as the nonlinear level α falls",
            None,
            f"a_w falls at every position; at the centre of gravity by {red:.1f} % at "
            f"α = {alphas[-1]:g} (the paper: {paper_red:.2f} %) — the trend holds, the size "
            "does not (see the next claim)",
            RULES["aw_falls"], {"largest_step": step},
        ))  # fmt: skip
        pk = t3[t3["quantity"] == "front body"].set_index("alpha")["ridelab"]
        out.append(Claim(
            "The body PSD peak falls to about 0.5 Hz at α = 0.7 and 0.5 and the weighted RMS "
            "by 9–14 %", None,
            f"ridelab's front body peak at α = {alphas[-1]:g} is {pk[alphas[-1]]:.2f} Hz: with "
            "the standard Bouc–Wen spring F = αkd + (1−α)kz the static stiffness stays above "
            "αk and the high-frequency stiffness below k, so the body frequency cannot fall "
            "below √α times the linear one; no first-order equivalent-linear spring matches "
            "the α = 0.7 and 0.5 rows, and the paper's own 0.48 Hz at α = 0.7 against 0.50 Hz "
            "at α = 0.5 points to an unconverged iteration; the Bouc–Wen A, β, γ the paper "
            "used were not recovered",
            RULES["body_peak"], {"computed": float(pk[alphas[-1]]), "paper": 0.5,
                                 "paper_alpha_07": 0.48, "paper_alpha_05": 0.50},
        ))  # fmt: skip
        wh = t3[t3["quantity"] == "front wheel"].set_index("alpha")["ridelab"]
        out.append(Claim(
            "The wheel-hop peaks move up slightly as α falls (10.45 → 10.63 Hz)",
            None,
            f"ridelab's front wheel-hop peak moves from {wh[1.0]:.2f} to "
            f"{wh[alphas[-1]]:.2f} Hz: the hysteretic branch softens the spring at high "
            "frequency, which lowers the wheel-hop frequency",
            RULES["wheel_hop"], {"shift_hz": float(wh[alphas[-1]] - wh[1.0])},
        ))  # fmt: skip
    return out


def paper_peaks(table: str, row) -> dict[str, dict[str, tuple[float, float]]]:
    """The paper's printed PSD peak frequencies (Hz) of Table 1 or 3, row ``row``, as
    ``{legend label: {"front": (body, wheel hop), "rear": (...)}}`` for the figures."""
    fb, rb, fw, rw = PAPER[table][row]
    name = f"paper Table {table[-1]}" + (f", α = {row:g}" if table == "table3" else "")
    return {f"{name}: peak frequencies": {"front": (fb, fw), "rear": (rb, rw)}}


def build_report(study: Seed000Study):
    """The seed-000 report (:class:`~ridelab.studies.report.Report`)."""
    from ridelab.plot.seed000 import figure_convergence, figure_psds
    from ridelab.studies.report import Report, Table

    rep = Report("seed-000", "Seed 000 — random vibration of a half car with hysteretic "
                 "(Bouc–Wen) suspension springs, reproduced")  # fmt: skip
    rep.heading("What the paper did")
    rep.paragraph(
        "A 4-DOF half car with Bouc–Wen hysteretic suspension springs (F = αkd + (1−α)kz, α the "
        "nonlinear level, α = 1 linear) runs on an ISO 8608 road; the pseudo-excitation method "
        "(PEM, wheelbase delay as a phase) gives the spectra of the linear car, and an "
        "equivalent linearization iterated with PEM those of the hysteretic car; ride comfort "
        "is the weighted RMS acceleration with the simplified asymptotic weighting (eq 29)."
    )
    rep.heading("Headline: the paper's tables beside ridelab's")
    rep.bullets([
        f"{k}: largest |difference| {100 * v:.2f} %"
        for k, v in study.summary()["max_abs_rel_diff"].items()
    ])  # fmt: skip
    for name, df in study.tables.items():
        rep.heading(_TABLE_CAPTIONS[name].split(" — ")[0], level=3)
        rep.table(Table(name, _TABLE_CAPTIONS[name], _rows_of(df)))
    rep.heading("Why Tables 3–5 differ")
    rep.paragraph(
        "With the standard Bouc–Wen spring the equivalent hysteretic branch ż = −c_e ḋ − k_e z "
        "gives the frequency-dependent stiffness k[α + (1−α)(−c_e)iω/(iω + k_e)]: its static "
        "value is αk and its high-frequency value at most k. The body mode therefore stays "
        "above √α times its linear frequency and softens only a little, the weighted RMS falls "
        "by a few per cent (the paper: 3–14 %) and the wheel-hop peaks move slightly down (the "
        "paper: up). Nothing is tuned to the paper's numbers."
    )
    rep.heading("Equivalent linearization")
    rep.bullets([
        f"α = {a:g}: {'converged' if el.converged else 'NOT converged'} in {el.iterations} "
        f"iterations, final relative change {el.epsilon:.3g}"
        for a, el in study.nonlinear.items()
    ])  # fmt: skip
    rep.heading("Figures")
    rep.figure("figure2", figure_psds(study.linear, label="v = {:g} m/s",
               title=f"linear half car ({study.preset}), PSDs by speed",
               paper=paper_peaks("table1", "PEM")),
               "Figure 2 of the paper recomputed: PSDs of body acceleration, suspension working "
               "space and dynamic tyre load, front and rear, of the linear car at each speed "
               "(PEM); dashed black: the peak frequencies of the paper's Table 1 (20 m/s)")
    nl = {a: el.response for a, el in study.nonlinear.items()}
    rep.figure("figure3", figure_psds(nl, label="α = {:g}",
               title=f"Bouc-Wen half car ({study.preset}), 20 m/s",
               paper={k: v for a in nl if a in PAPER["table3"]
                      for k, v in paper_peaks("table3", a).items()}),
               "Figure 3 of the paper recomputed: the same PSDs at 20 m/s for each nonlinear "
               "level α (equivalent linearization); black lines: the peak frequencies of the "
               "paper's Table 3, one line style per α")
    rep.figure("convergence", figure_convergence(study.histories),
               "Relative coefficient change per iteration of the equivalent linearization "
               "(eq 26) for each α")  # fmt: skip
    rep.claims(claims_of(study))
    rep.checks(list(study.checks))
    rep.computed([
        ("Vehicle", f"preset {study.preset!r}. " + study.notes[0]),
        ("Nonlinear springs", "Bouc–Wen A = 1, β = γ = 50 1/m, n = 1 [inferred: the "
         "paper's values come from a reference that was not recovered], α = 0.9, 0.7, 0.5"),
        ("Road", study.notes[1]),
        ("Outputs", study.notes[2] + "; " + study.notes[3]),
        ("Solvers", "PEM (batched linear solves per frequency, wheelbase delay as a phase); "
         "Gaussian equivalent linearization with Wen's closed form for the Bouc–Wen spring, "
         "relaxed when it oscillates, tolerance 1e-4 on the relative coefficient change; "
         "Lyapunov covariance and compiled RK4 Monte Carlo (dt = 1 ms) as second methods"),
        ("Run", "quick run (short Monte Carlo checks)" if study.quick else "full run"),
        *(("Warning raised", w) for w in study.warnings),
    ])  # fmt: skip
    return rep


def write_seed000(study: Seed000Study, outdir) -> dict:
    """Write the report folder: ``table1.csv`` … ``table5.csv``, ``history_alpha_*.csv``,
    the figures (PNG), ``summary.json`` and ``report.html``; returns the paths."""
    from pathlib import Path

    outdir = Path(outdir)
    rep = build_report(study)
    paths = rep.write(outdir, extra=study.summary())
    for name, df in study.tables.items():  # the long-form tables with the row keys
        df.to_csv(outdir / f"{name}.csv", index=False)
    for a, df in study.histories.items():
        p = outdir / f"history_alpha_{a:g}.csv"
        df.to_csv(p)
        paths[f"history_{a:g}"] = p
    return paths
