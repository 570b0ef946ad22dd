"""Figures of the seed studies (``ridelab reproduce``), drawn from plain arrays.

Each function returns a new matplotlib Figure and never selects a backend; the studies embed
them in their reports.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = ["figure_bars", "figure_histories", "figure_curves", "figure_psd_pairs"]


def _plt():
    import matplotlib.pyplot as plt

    return plt


def figure_bars(
    groups: Sequence[str],
    series: Mapping[str, Sequence[float]],
    *,
    spreads: Mapping[str, Sequence[tuple[float, float]]] | None = None,
    ylabel: str,
    title: str,
    log: bool = False,
):
    """Grouped bars, one bar per series in each group (e.g. paper vs computed), with optional
    min–max spread whiskers; returns the Figure.

    Parameters
    ----------
    groups : sequence of str
        Group labels (x axis).
    series : mapping of str to sequence of float
        One value per group for each series (NaN: no bar).
    spreads : mapping of str to sequence of (float, float), optional
        Min–max whiskers of a series.
    ylabel, title : str
        Axis label (with its unit) and title.
    log : bool
        Symmetric-log y axis (for values spanning decades).
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(max(6.5, 1.1 * len(groups) + 2), 4.2))
    x = np.arange(len(groups))
    width = 0.8 / max(len(series), 1)
    for i, (name, values) in enumerate(series.items()):
        vals = np.asarray(values, float)
        pos = x - 0.4 + width * (i + 0.5)
        ax.bar(pos, np.nan_to_num(vals), width, label=name)
        if spreads and name in spreads:
            lo, hi = np.asarray(spreads[name], float).T
            ax.errorbar(pos, vals, yerr=[vals - lo, hi - vals], fmt="none", ecolor="k",
                        capsize=3, lw=0.8)  # fmt: skip
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xticks(x, groups, rotation=20, ha="right", fontsize=8)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    if log:
        ax.set_yscale("symlog", linthresh=1.0)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def figure_histories(
    t: np.ndarray,
    panels: Mapping[str, Mapping[str, np.ndarray]],
    *,
    ylabels: Mapping[str, str],
    title: str,
    xlabel: str = "time t [s]",
    ncols: int = 1,
):
    """Time histories, one panel per key of ``panels`` (each a mapping label → values on
    ``t``); returns the Figure.

    Parameters
    ----------
    t : ndarray
        Time, s (or the quantity named by ``xlabel``).
    panels : mapping of str to mapping of str to ndarray
        Panel title → curves.
    ylabels : mapping of str to str
        Panel title → y-axis label with its unit.
    title : str
        Figure title.
    xlabel : str
        x-axis label.
    ncols : int
        Columns of panels.
    """
    plt = _plt()
    n = len(panels)
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.5 * ncols + 1, 2.3 * nrows + 0.8),
                             squeeze=False, sharex=True)  # fmt: skip
    for ax, (name, curves) in zip(axes.flat, panels.items(), strict=False):
        for label, y in curves.items():
            ax.plot(t[: len(y)], y, lw=0.9, label=label)
        ax.set_title(name, fontsize=9)
        ax.set_ylabel(ylabels.get(name, ""), fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel(xlabel)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def figure_curves(
    x: np.ndarray,
    curves: Mapping[str, np.ndarray],
    *,
    xlabel: str,
    ylabel: str,
    title: str,
    hlines: Mapping[str, float] | None = None,
    vlines: Mapping[str, float] | None = None,
    bands: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None,
):
    """Curves over one x axis with labelled reference lines and min–max bands; returns the
    Figure."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.8, 4.2))
    for label, y in curves.items():
        (line,) = ax.plot(x, y, marker="o", ms=3, label=label)
        if bands and label in bands:
            lo, hi = bands[label]
            ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2)
    for label, level in (hlines or {}).items():
        ax.axhline(level, ls="--", color="k", lw=0.9)
        ax.annotate(label, (x[0], level), fontsize=8, va="bottom")
    for label, v in (vlines or {}).items():
        ax.axvline(v, ls=":", color="C3", lw=1.0)
        ax.annotate(label, (v, ax.get_ylim()[0]), fontsize=8, rotation=90, va="bottom")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def figure_psd_pairs(
    panels: Mapping[str, Mapping[str, tuple[np.ndarray, np.ndarray]]],
    *,
    ylabels: Mapping[str, str],
    title: str,
    f_max: float = 30.0,
    ncols: int = 2,
):
    """One-sided PSDs on log axes, one panel per key (each a mapping label → (f in Hz, PSD));
    returns the Figure."""
    plt = _plt()
    n = len(panels)
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.2 * ncols + 1, 2.8 * nrows + 0.6),
                             squeeze=False)  # fmt: skip
    for ax, (name, curves) in zip(axes.flat, panels.items(), strict=False):
        for label, (f, g) in curves.items():
            keep = (f > 0) & (f <= f_max)
            ax.loglog(f[keep], g[keep], lw=1.0, label=label)
        ax.set_title(name, fontsize=9)
        ax.set_ylabel(ylabels.get(name, ""), fontsize=8)
        ax.set_xlabel("frequency f [Hz]", fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig
