"""Figures 2–3 and the HTML report of the seed-000 study (:mod:`ridelab.spectral.studies`)."""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np

__all__ = ["figure_psds", "figure_convergence", "write_figures", "write_report"]

#: (row label, front output, rear output, scale, unit) of Figures 2–3
_PANELS = (
    ("body acceleration", "body_acc_front", "body_acc_rear", 1.0, "(m/s²)²/Hz"),
    ("suspension working space", "sws_front", "sws_rear", 1e6, "mm²/Hz"),
    ("dynamic tyre load", "dtl_front", "dtl_rear", 1e-6, "kN²/Hz"),
)


def _plt():
    import matplotlib.pyplot as plt

    return plt


def figure_psds(responses: dict, *, label: str, title: str, f_max: float = 20.0):
    """PSDs of body acceleration, SWS and DTL, front and rear (3 × 2 panels); returns the figure.

    Parameters
    ----------
    responses : dict of float to RandomResponse
        One curve per key (speed in m/s or α).
    label : str
        Legend format, e.g. ``"v = {} m/s"``.
    title : str
        Figure title.
    f_max : float
        Upper end of the frequency axis, Hz.
    """
    plt = _plt()
    fig, axes = plt.subplots(3, 2, figsize=(11, 9.5), sharex=True)
    for r, (name, front, rear, scale, unit) in enumerate(_PANELS):
        for c, (out, side) in enumerate(((front, "front"), (rear, "rear"))):
            ax = axes[r, c]
            for key, res in responses.items():
                keep = res.f <= f_max
                ax.plot(res.f[keep], scale * res.psd[out][keep], lw=1.1, label=label.format(key))
            ax.set_title(f"{side} {name}", fontsize=10)
            ax.set_ylabel(f"PSD [{unit}]")
            ax.grid(True, alpha=0.3)
            if r == 2:
                ax.set_xlabel("frequency f [Hz]")
            if r == 0 and c == 0:
                ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig


def figure_convergence(histories: dict):
    """Relative coefficient change per iteration for each α (log scale); returns the figure."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for a, df in histories.items():
        ax.semilogy(df.index, df["epsilon"], marker="o", ms=3, label=f"α = {a:g}")
    ax.set_xlabel("iteration [-]")
    ax.set_ylabel("relative coefficient change ε [-] (eq 26)")
    ax.set_title("equivalent linearization: convergence at v = 20 m/s", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def write_figures(study, outdir: Path) -> dict[str, Path]:
    """Write ``figure2.png`` (linear, per speed), ``figure3.png`` (per α, 20 m/s) and
    ``convergence.png``; returns their paths."""
    plt = _plt()
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    paths = {}
    fig = figure_psds(
        study.linear,
        label="v = {:g} m/s",
        title=f"Figure 2 — linear half car ({study.preset}), PSDs by speed",
    )
    paths["figure2"] = outdir / "figure2.png"
    fig.savefig(paths["figure2"], dpi=110)
    plt.close(fig)
    nl = {a: el.response for a, el in study.nonlinear.items()}
    fig = figure_psds(
        nl,
        label="α = {:g}",
        title=f"Figure 3 — Bouc–Wen half car ({study.preset}), equivalent linearization, 20 m/s",
    )
    paths["figure3"] = outdir / "figure3.png"
    fig.savefig(paths["figure3"], dpi=110)
    plt.close(fig)
    fig = figure_convergence(study.histories)
    paths["convergence"] = outdir / "convergence.png"
    fig.savefig(paths["convergence"], dpi=110)
    plt.close(fig)
    return paths


_CAPTIONS = {
    "table1": "Table 1 — PSD peak frequencies of the linear model at 20 m/s [Hz] (wheel columns: "
    "wheel-hop peaks of the body-acceleration PSDs)",
    "table2": "Table 2 — RMS of the linear model by speed",
    "table3": "Table 3 — peak frequencies versus α at 20 m/s [Hz]",
    "table4": "Table 4 — RMS of the nonlinear model at 20 m/s (equivalent linearization)",
    "table5": "Table 5 — weighted RMS a_w [m/s²] (asymptotic weighting, eq 29, 0.5–80 Hz) and "
    "its reduction from the linear model",
}


def write_report(study, outdir: Path, figures: dict[str, Path]) -> Path:
    """Write ``report.html``: notes, every table beside the paper's values, the figures."""
    outdir = Path(outdir)
    s = study.summary()
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        "<title>ridelab — seed 000 reproduced</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
        "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #bbb;"
        "padding:2px 6px;text-align:right}caption{font-weight:bold;text-align:left}"
        ".bad{background:#fde2e2}.good{background:#e3f6e3}</style></head><body>",
        "<h1>Seed 000 — random vibration of a half car with hysteretic suspension</h1>",
        f"<p>Vehicle preset <code>{html.escape(study.preset)}</code>; road "
        f"G<sub>q</sub>(n<sub>0</sub>) = {study.road_gd_n0:g} m³.</p>",
        "<h2>What the numbers mean</h2><ul>",
        *(f"<li>{html.escape(n)}</li>" for n in study.notes),
        "</ul>",
        "<h2>Largest |relative difference| from the paper</h2><ul>",
        *(f"<li>{k}: {100 * v:.2f} %</li>" for k, v in s["max_abs_rel_diff"].items()),
        "</ul>",
        "<h2>Why Tables 3–5 differ</h2><p>With the standard Bouc–Wen spring "
        "F = αkd + (1−α)kz, the equivalent hysteretic branch ż = −c<sub>e</sub>ḋ − "
        "k<sub>e</sub>z gives the frequency-dependent stiffness "
        "k[α + (1−α)·(−c<sub>e</sub>)·iω/(iω + k<sub>e</sub>)]: its static value is αk and its "
        "high-frequency value k[α + (1−α)(−c<sub>e</sub>)] ≤ k. The body mode therefore "
        "stays above √α times its linear frequency and softens only a little, the weighted "
        "RMS falls by a few per cent (the paper: 3–14 %) and the wheel-hop peaks move slightly "
        "<em>down</em> (the paper: up). The reference (§1.4) scanned A, β, γ and every "
        "first-order equivalent-linear spring and found no formulation that reproduces the "
        "paper's α = 0.7 and 0.5 rows; the likeliest explanation is an unconverged iteration "
        "or other vehicle data. Nothing here is tuned to the paper's numbers.</p>",
    ]
    for name, df in study.tables.items():
        shown = df.copy()
        shown["rel_diff [%]"] = 100 * shown.pop("rel_diff")
        table = shown.to_html(index=False, float_format=lambda x: f"{x:.4g}", border=0)
        i = table.index(">") + 1
        caption = f"<caption>{html.escape(_CAPTIONS[name])}</caption>"
        parts.append(table[:i] + caption + table[i:])
        parts.append("<br>")
    parts.append("<h2>Equivalent linearization</h2><ul>")
    for a, el in study.nonlinear.items():
        parts.append(
            f"<li>α = {a:g}: {'converged' if el.converged else 'NOT converged'} in "
            f"{el.iterations} iterations, ε = {el.epsilon:.3g}</li>"
        )
    parts.append("</ul>")
    for key, p in figures.items():
        parts.append(f"<h3>{html.escape(key)}</h3><img src='{p.name}' style='max-width:100%'>")
    parts.append("</body></html>")
    path = outdir / "report.html"
    path.write_text("\n".join(parts), encoding="utf-8")
    return path


del np
