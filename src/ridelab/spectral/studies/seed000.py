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

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ridelab.model.presets import preset
from ridelab.road.spectral import ISO8608Road, iso8608
from ridelab.spectral.linearization import equivalent_linearization
from ridelab.spectral.response import RandomResponse, random_response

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

#: the paper's printed values (Tables 1–5)
PAPER = {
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
    return tuple(w[o] for o in AW_POSITIONS.values())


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
    callback : callable, optional
        Called with a short progress string after each step.

    Returns
    -------
    Seed000Study
    """
    import pandas as pd

    road = seed000_road(gd_n0)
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
            tol=tol,
            relaxation=relaxation,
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
        t3 += _rows(
            "alpha",
            a,
            PEAK_QUANTITIES,
            ["Hz"] * 4,
            peaks_of(res),
            PAPER["table3"].get(a, (np.nan,) * 4),
        )
        if a != 1.0:
            t4 += _rows(
                "alpha",
                a,
                list(RMS_QUANTITIES),
                units_rms,
                rms_of(res),
                PAPER["table4"].get(a, (np.nan,) * 6),
            )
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
            " = reference set F, fitted to Tables 1, 2 and 5-linear: agreement there checks "
            "the implementation, not the paper"
            if preset_name == "seed000-calibrated-half-car"
            else ""
        ),
        f"road: Gq(n0) = {gd_n0:g} m^3 (n0 = 0.1 cycles/m, w = 2), one-sided, integrated "
        "per Hz over 0.05-80 Hz (reference §1.2: class C 256e-6 with a factor-2 slip)",
        "Table 1 'wheel' columns: the wheel-hop peaks of the body-acceleration PSDs",
        "a_w: asymptotic weighting of eq 29 over 0.5-80 Hz",
        "Tables 3-5 are not reproducible with the standard Bouc-Wen spring (reference §1.4): "
        "its static stiffness is >= alpha*k and its high-frequency stiffness "
        "k[alpha + (1-alpha)(-c_e)] <= k, so the body peak stays above ~0.8 Hz, the a_w "
        "reductions stay at a few per cent and the wheel-hop peaks move down slightly; "
        "Bouc-Wen A = 1, beta = gamma = 50 1/m, n = 1 are untuned preset defaults",
    )
    return Seed000Study(
        preset=preset_name,
        tables=tables,
        linear=linear,
        nonlinear=nonlinear,
        histories=histories,
        road_gd_n0=gd_n0,
        notes=notes,
    )
