"""Figures 2–3 and the convergence plot of the seed-000 study (drawn from its results)."""

from __future__ import annotations

__all__ = ["figure_psds", "figure_convergence"]

#: (row label, front output, rear output, scale, unit) of Figures 2–3
_PANELS = (
    ("body acceleration", "body_acc_front", "body_acc_rear", 1.0, "(m/s²)²/Hz"),
    ("suspension working space", "sws_front", "sws_rear", 1e6, "mm²/Hz"),
    ("dynamic tyre load", "dtl_front", "dtl_rear", 1e-6, "kN²/Hz"),
)


def _plt():
    import matplotlib.pyplot as plt

    return plt


def figure_psds(responses: dict, *, label: str, title: str, f_max: float = 20.0,
                paper: dict | None = None):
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
    paper : dict, optional
        The paper's printed peak frequencies of the body-acceleration PSDs, Hz: legend label →
        ``{"front": (body, wheel hop), "rear": (...)}``, drawn as dashed black vertical lines
        (one line style per label) on the body-acceleration panels.
    """
    from ridelab.plot.studies import paper_levels

    plt = _plt()
    fig, axes = plt.subplots(3, 2, figsize=(11, 9.5), sharex=True)
    for r, (name, front, rear, scale, unit) in enumerate(_PANELS):
        for c, (out, side) in enumerate(((front, "front"), (rear, "rear"))):
            ax = axes[r, c]
            for key, res in responses.items():
                keep = res.f <= f_max
                ax.plot(res.f[keep], scale * res.psd[out][keep], lw=1.1,
                        label="ridelab, " + label.format(key))
            if r == 0:
                for (name_p, sides), ls in zip((paper or {}).items(),
                                               ("--", ":", "-.", (0, (5, 1, 1, 1, 1, 1))),
                                               strict=False):  # fmt: skip
                    for line in paper_levels(ax, sides[side], label=name_p, axis="x"):
                        line.set_linestyle(ls)
            ax.set_title(f"{side} {name}", fontsize=10)
            ax.set_ylabel(f"{name} PSD [{unit}]", fontsize=8)
            ax.grid(True, alpha=0.3)
            if r == 2:
                ax.set_xlabel("frequency f [Hz]")
            if r == 0:
                ax.legend(fontsize=7)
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
