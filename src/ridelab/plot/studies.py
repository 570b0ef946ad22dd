"""Figures of the seed studies (``ridelab reproduce``), drawn from plain arrays.

Each function returns a new matplotlib Figure and never selects a backend; the studies embed
them in their reports.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = ["figure_bars", "figure_histories", "figure_curves", "figure_psd_pairs",
           "paper_points", "paper_levels", "paper_band", "paper_values", "PAPER_COLOR",
           "period_colors", "figure_regime_map", "relabel"]

#: the colour of everything drawn from the paper (ridelab's curves keep the default cycle)
PAPER_COLOR = "k"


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
        One value per group for each series (NaN: no bar); a series whose name starts with
        ``"paper"`` is the paper's (grey, read back by :func:`paper_values`).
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
        bars = ax.bar(pos, np.nan_to_num(vals), width, label=name,
                      **({"color": "0.35"} if name.startswith("paper") else {}))
        if name.startswith("paper"):  # the paper's values, readable by paper_values
            for rect in bars:
                rect.set_gid("paper:bar")
                rect.set_label(f"_{name}")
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
    times: Mapping[str, np.ndarray] | None = None,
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
    times : mapping of str to ndarray, optional
        Panel title → its own time axis (a zoom window); the panels then do not share x.
    """
    plt = _plt()
    n = len(panels)
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.5 * ncols + 1, 2.3 * nrows + 0.8),
                             squeeze=False, sharex=not times)  # fmt: skip
    for ax, (name, curves) in zip(axes.flat, panels.items(), strict=False):
        tp = (times or {}).get(name, t)
        for label, y in curves.items():
            ax.plot(tp[: len(y)], y, lw=0.9, label=label)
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
    band: tuple[float, float, str] | None = None,
):
    """One-sided PSDs on log axes, one panel per key (each a mapping label → (f in Hz, PSD))
    up to ``f_max`` (Hz); ``band = (lo, hi, label)`` shades a frequency range the paper
    prints (:func:`paper_band`); returns the Figure."""
    plt = _plt()
    n = len(panels)
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.2 * ncols + 1, 2.8 * nrows + 0.6),
                             squeeze=False)  # fmt: skip
    for ax, (name, curves) in zip(axes.flat, panels.items(), strict=False):
        for label, (f, g) in curves.items():
            keep = (f > 0) & (f <= f_max)
            ax.loglog(f[keep], g[keep], lw=1.0, label=label)
        if band is not None:
            paper_band(ax, band[0], band[1], label=band[2])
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


# ------------------------------------------------------------------- the paper on the figures
def _label(label: str) -> str:
    return label if label.startswith("paper") else f"paper: {label}"


def paper_points(ax, x, y, *, label: str):
    """The paper's printed values as open black diamonds at ``(x, y)`` (data units);
    returns the Line2D (gid ``"paper:y"``: its y data are the paper's values).

    Parameters
    ----------
    ax : matplotlib Axes
    x, y : array_like
        Positions and the paper's values (same length).
    label : str
        Legend entry (prefixed ``"paper: "`` unless it starts with ``"paper"``).
    """
    (line,) = ax.plot(np.atleast_1d(x), np.atleast_1d(y), ls="none", marker="D", ms=6,
                      mfc="none", mec=PAPER_COLOR, mew=1.4, label=_label(label), zorder=5)
    line.set_gid("paper:y")
    return line


def paper_levels(ax, levels, *, label: str, axis: str = "y", ls="--"):
    """The paper's printed values as dashed black lines: horizontal at each of ``levels``
    (``axis="y"``) or vertical (``axis="x"``, e.g. printed frequencies); one legend entry;
    returns the lines (gid ``"paper:y"`` or ``"paper:x"``)."""
    if axis not in ("x", "y"):
        from ridelab.errors import parameter_error

        raise parameter_error("axis", axis, "must be 'x' or 'y'")
    draw = ax.axhline if axis == "y" else ax.axvline
    lines = []
    for i, v in enumerate(np.atleast_1d(np.asarray(levels, float))):
        line = draw(float(v), color=PAPER_COLOR, ls=ls, lw=1.0, alpha=0.8,
                    label=_label(label) if i == 0 else f"_{_label(label)}")
        line.set_gid(f"paper:{axis}")
        lines.append(line)
    return lines


def paper_band(ax, lo: float, hi: float, *, label: str, axis: str = "x", over: bool = False):
    """A range the paper prints (a band, an interval between two edges) as a grey shaded
    span over ``lo``–``hi`` on the x (``axis="x"``) or y axis, or (``over=True``, on top of
    an image) a black hatched outline; returns the patch (gid ``"paper:band-x"``/
    ``"paper:band-y"``)."""
    if axis not in ("x", "y"):
        from ridelab.errors import parameter_error

        raise parameter_error("axis", axis, "must be 'x' or 'y'")
    span = ax.axvspan if axis == "x" else ax.axhspan
    style = ({"fill": False, "hatch": "//", "edgecolor": PAPER_COLOR, "lw": 1.0, "zorder": 4}
             if over else {"color": "0.5", "alpha": 0.18, "zorder": 0})
    patch = span(float(lo), float(hi), label=_label(label), **style)
    patch.set_gid(f"paper:band-{axis}")
    return patch


def paper_values(fig) -> dict[str, np.ndarray]:
    """What a figure draws from the paper: legend label → the values (the y data of
    :func:`paper_points`, the levels of :func:`paper_levels`, ``(lo, hi)`` of each
    :func:`paper_band`), read back from the artists; for tests and reviewers."""
    out: dict[str, list[float]] = {}
    for ax in fig.axes:
        for art in (*ax.lines, *ax.patches):
            gid = art.get_gid() or ""
            if not gid.startswith("paper:"):
                continue
            label = art.get_label().lstrip("_")
            kind = gid.split(":", 1)[1]
            if kind == "y":
                vals = np.unique(np.asarray(art.get_ydata(), float))
            elif kind == "x":
                vals = np.unique(np.asarray(art.get_xdata(), float))
            elif kind == "bar":
                vals = np.array([art.get_height()])
            elif hasattr(art, "get_width"):  # a Rectangle (matplotlib >= 3.9)
                lo = art.get_x() if kind == "band-x" else art.get_y()
                size = art.get_width() if kind == "band-x" else art.get_height()
                vals = np.array([lo, lo + size])
            else:  # a Polygon
                xy = np.asarray(art.get_xy(), float)
                col = 0 if kind == "band-x" else 1
                vals = np.array([xy[:, col].min(), xy[:, col].max()])
            out.setdefault(label, []).extend(vals.tolist())
    return {k: np.asarray(v) for k, v in out.items()}


# ----------------------------------------------------------------------------- regime maps
def period_colors(max_period: int) -> dict[str, str]:
    """A distinct colour for every regime up to ``period-<max_period>``: the library's colours
    for the non-periodic regimes and periods 1–10, then tab20b's 20 and evenly spaced hues, so
    that no two periods share a colour (period 4 and period 14 do in the library's cycle)."""
    from matplotlib import colormaps
    from matplotlib.colors import to_hex

    from ridelab.results.regimes import REGIME_COLORS

    base = [to_hex(c) for c in REGIME_COLORS["period"]]
    extra = [to_hex(colormaps["tab20b"](i)) for i in range(20)]
    others = {k: to_hex(str(v)) for k, v in REGIME_COLORS.items() if k != "period"}
    pool = [c for c in dict.fromkeys(base + extra) if c not in others.values()]
    n_more = max(int(max_period) - len(pool), 0)
    pool += [to_hex(colormaps["hsv"]((i + 0.5) / n_more)) for i in range(n_more)]
    return {**others, **{f"period-{k}": pool[k - 1] for k in range(1, int(max_period) + 1)}}


def figure_regime_map(res, *, xlabel: str, ylabel: str, title: str):
    """Regimes over a RegimeMap's grid, one panel per direction, every period its own colour
    (:func:`period_colors`); returns the Figure.

    Parameters
    ----------
    res : RegimeMap
        ``rl.regime_map`` result (``x``, ``y``, ``regime_code`` per direction).
    xlabel, ylabel : str
        Axis labels in words, with units.
    title : str
        Figure title.
    """
    from matplotlib.colors import ListedColormap

    from ridelab.results.regimes import regime_name

    plt = _plt()
    codes = np.unique(res.regime_code)
    names = [regime_name(c) for c in codes]
    top = max([int(c) for c in codes if c > 0], default=1)
    colors = period_colors(top)
    lut = {c: i for i, c in enumerate(codes)}
    nd = len(res.directions)
    fig, axes = plt.subplots(1, nd, figsize=(5.5 * nd, 4.3), squeeze=False)

    def edges(v):
        v = np.asarray(v, float)
        if v.size == 1:
            return np.array([v[0] - 0.5, v[0] + 0.5])
        mid = 0.5 * (v[1:] + v[:-1])
        return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])

    for d, (ax, name) in enumerate(zip(axes[0], res.directions, strict=True)):
        img = np.vectorize(lut.get)(res.regime_code[d])
        ax.pcolormesh(edges(res.x), edges(res.y), img,
                      cmap=ListedColormap([colors[n] for n in names]), vmin=-0.5,
                      vmax=len(codes) - 0.5)  # fmt: skip
        for n in names:
            ax.plot([], [], "s", color=colors[n], label=f"ridelab {n}")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(f"{name} sweep", fontsize=9)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def relabel(fig, words: Mapping[str, str]):
    """Replace parameter paths in a figure's axis labels and titles by words (each key of
    ``words`` by its value, e.g. ``"excitation.frequency_hz"`` → ``"excitation frequency
    f"``); returns the Figure."""
    def sub(text: str) -> str:
        for k in sorted(words, key=len, reverse=True):
            text = text.replace(k, words[k])
        return text

    for ax in fig.axes:
        ax.set_xlabel(sub(ax.get_xlabel()))
        ax.set_ylabel(sub(ax.get_ylabel()))
        ax.set_title(sub(ax.get_title()))
    if getattr(fig, "_suptitle", None) is not None:
        fig._suptitle.set_text(sub(fig._suptitle.get_text()))
    return fig
