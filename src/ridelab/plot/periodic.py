"""Figures of the periodic-forcing analyses: phase portraits with Poincaré sections, spectra,
bifurcation diagrams, amplitude curves, regime maps and basins. The caller's backend is never
switched."""

from __future__ import annotations

import numpy as np

from ridelab.plot._axes import panels
from ridelab.results.regimes import REGIME_COLORS, regime_name

__all__ = ["plot_periodic", "plot_sweep", "plot_regime_map", "plot_basins", "regime_color",
           "draw_portrait", "draw_spectrum"]  # fmt: skip


def _forcing(res) -> str:
    """The forcing of a sweep for a title: its description where the swept parameter does
    not change it (frequency, model paths), else only its kind (the amplitude or phase
    varies along the sweep)."""
    swept = res.parameter.removeprefix("excitation.")
    if res.parameter.startswith("excitation.") and swept != "frequency_hz":
        return " ".join(res.excitation.split()[:2]) + f", {swept} swept"
    return res.excitation


def regime_color(regime: str) -> str:
    """The colour of a regime in every figure."""
    if regime.startswith("period-"):
        cyc = REGIME_COLORS["period"]
        return cyc[(int(regime.split("-")[1]) - 1) % len(cyc)]
    color = REGIME_COLORS.get(regime, "k")
    return color if isinstance(color, str) else color[0]  # bare "period": its first colour


def _pair(res, name):
    """The quantity drawn against ``name`` in a phase portrait: its rate for a DOF, else
    itself against time."""
    if name in res.state_names and f"{name}_dot" in res.state_names:
        return f"{name}_dot"
    return None


def draw_portrait(a, res, name, *, label=None, color="C0") -> None:
    """Phase portrait of ``name`` (against its rate) with the Poincaré points in red."""
    other = _pair(res, name)
    x = res[name]
    if other is None:
        a.plot(res.t, x, lw=0.6, color=color, label=label)
        a.set_xlabel("t [s]")
        a.set_ylabel(f"{name} [{res.units.get(name, '')}]")
        return
    y = res[other]
    a.plot(x, y, lw=0.5, color=color, alpha=0.8, label=label)
    a.plot(res.section(name), res.section(other), "o", ms=3, color="red",
           label=None if label is None else f"{label}: Poincaré")  # fmt: skip
    a.set_xlabel(f"{name} [{res.units.get(name, '')}]")
    a.set_ylabel(f"{other} [{res.units.get(other, '')}]")


def draw_spectrum(a, res, name, *, color="C0", label=None, f_max=None) -> None:
    """Amplitude spectrum (log scale) of ``name``'s record, the forcing frequency marked."""
    f, amp = res.spectrum(name, window="hann")
    keep = f > 0
    a.semilogy(f[keep], np.maximum(amp[keep], 1e-12), lw=0.7, color=color, label=label)
    a.axvline(res.frequency_hz, color="0.6", lw=0.6, ls="--")
    a.set_xlim(0, f_max if f_max is not None else min(f[-1], 8 * res.frequency_hz))
    a.set_xlabel("f [Hz]")
    a.set_ylabel(f"|{name}| [{res.units.get(name, '')}]")


def plot_periodic(res, names, ax=None):
    """Phase portrait with its Poincaré section and the amplitude spectrum of each name."""
    fig, axes = panels(2 * len(names), ax, ncol=2, width=5.0, height=3.6)
    for i, n in enumerate(names):
        draw_portrait(axes[2 * i], res, n)
        draw_spectrum(axes[2 * i + 1], res, n)
        for a in axes[2 * i : 2 * i + 2]:
            a.grid(True, alpha=0.3)
    fig.suptitle(
        f"{res.model_name}: f = {res.frequency_hz:g} Hz, {res.regime}, "
        f"LLE = {res.lle:.3g} 1/s", fontsize=9,
    )  # fmt: skip
    return fig


def _bifurcation(a, branch, name, unit) -> None:
    P = branch.section(name)
    n_rec = P.shape[1]
    for r in sorted(set(branch.regime)):
        sel = np.array([x == r for x in branch.regime])
        if r == "diverged" or not np.any(sel):
            continue
        xs = np.repeat(branch.values[sel], n_rec)
        a.plot(xs, P[sel].ravel(), ",", color=regime_color(r), alpha=0.7)
        a.plot([], [], "s", color=regime_color(r), label=r)
    div = branch.diverged
    if np.any(div):
        y = np.nanmin(P) if np.any(np.isfinite(P)) else 0.0
        a.plot(branch.values[div], np.full(div.sum(), y), "x", color=regime_color("diverged"),
               label="diverged")  # fmt: skip
    a.set_ylabel(f"{name} at t = kT [{unit}]")
    a.set_title(f"{branch.direction}", fontsize=9)


def plot_sweep(res, names, *, kind: str, ax=None):
    """Bifurcation diagrams (sections over the values, one column per branch) or amplitude
    curves (equivalent RMS and mean, both directions in one panel, jumps marked)."""
    xlabel = f"{res.parameter} [{res.parameter_unit}]"
    if kind == "bifurcation":
        br = res.branches
        fig, axes = panels(len(names) * len(br), ax, ncol=len(br), width=5.5, height=3.2)
        for i, n in enumerate(names):
            for j, b in enumerate(br):
                a = axes[i * len(br) + j]
                _bifurcation(a, b, n, res.units.get(n, ""))
                a.set_xlabel(xlabel)
                a.grid(True, alpha=0.3)
                a.legend(fontsize=7, markerscale=1.5, loc="best")
        fig.suptitle(f"{res.model_name}: bifurcation diagram ({_forcing(res)})", fontsize=9)
        return fig
    fig, axes = panels(2 * len(names), ax, ncol=2, width=5.5, height=3.2)
    style = {"forward": ("C0", "-", "o"), "backward": ("C3", "--", "s")}
    for i, n in enumerate(names):
        for j, m in enumerate(("equivalent_rms", "mean")):
            a = axes[2 * i + j]
            for b in res.branches:
                c, ls, mk = style[b.direction]
                a.plot(b.values, getattr(b, m)[n], ls=ls, color=c, marker=mk, ms=2.5, lw=1,
                       label=b.direction[0].upper() if len(res.branches) > 1 else None)  # fmt: skip
            for jp in res.jumps:
                if jp.quantity == n and jp.measure == m:
                    c = style[jp.direction][0]
                    a.annotate("", xy=(jp.value_after, jp.after),
                               xytext=(jp.value_before, jp.before),
                               arrowprops={"arrowstyle": "->", "color": c, "lw": 1.2})  # fmt: skip
            for lo, hi in res.hysteresis:
                a.axvspan(lo, hi, color="0.85", zorder=0)
            a.set_xlabel(xlabel)
            a.set_ylabel(f"{m} {n} [{res.units.get(n, '')}]")
            a.grid(True, alpha=0.3)
            if len(res.branches) > 1:
                a.legend(fontsize=7)
    fig.suptitle(f"{res.model_name}: response over {res.parameter} ({_forcing(res)})",
                 fontsize=9)
    return fig


def plot_regime_map(res, quantity=None, ax=None):
    """Regime (or the equivalent RMS of ``quantity``) over the grid, one panel per direction."""
    from matplotlib.colors import ListedColormap

    nd = len(res.directions)
    fig, axes = panels(nd, ax, ncol=nd, width=5.5, height=4.0)
    xe, ye = _edges(res.x), _edges(res.y)
    for d, name in enumerate(res.directions):
        a = axes[d]
        if quantity is None:
            codes = np.unique(res.regime_code)
            lut = {c: i for i, c in enumerate(codes)}
            img = np.vectorize(lut.get)(res.regime_code[d])
            cmap = ListedColormap([regime_color(regime_name(c)) for c in codes])
            a.pcolormesh(xe, ye, img, cmap=cmap, vmin=-0.5, vmax=len(codes) - 0.5)
            for c in codes:
                a.plot([], [], "s", color=regime_color(regime_name(c)), label=regime_name(c))
            a.legend(fontsize=7, loc="upper right")
        else:
            im = a.pcolormesh(xe, ye, res.equivalent_rms[quantity][d])
            fig.colorbar(im, ax=a, label=f"equivalent rms {quantity} "
                                         f"[{res.units.get(quantity, '')}]")  # fmt: skip
        a.set_xlabel(f"{res.x_parameter} [{res.x_unit}]")
        a.set_ylabel(f"{res.y_parameter} [{res.y_unit}]")
        a.set_title(name, fontsize=9)
    fig.suptitle(f"{res.model_name}: regimes ({res.excitation})", fontsize=9)
    return fig


def _edges(v) -> np.ndarray:
    """Cell edges around grid values (midpoints, the ends extended by half a cell)."""
    v = np.asarray(v, float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def plot_basins(res, ax=None):
    """Basins of attraction with the attractors' section points."""
    from matplotlib.colors import ListedColormap

    fig, axes = panels(1, ax, ncol=1, width=6.0, height=5.0)
    a = axes[0]
    g0, g1 = res.grid
    colors = ["#bbbbbb"] + [f"C{i % 10}" for i in range(len(res.attractors))]
    a.pcolormesh(_edges(g0), _edges(g1), res.labels.T + 1, cmap=ListedColormap(colors),
                 vmin=-0.5, vmax=len(colors) - 0.5)
    i0, i1 = res.state_names.index(res.names[0]), res.state_names.index(res.names[1])
    a.plot([], [], "s", color=colors[0], label=f"diverged ({res.diverged_fraction:.0%})")
    for t in res.attractors:
        c = colors[t.label + 1]
        a.plot(t.points[:, i0], t.points[:, i1], "o", ms=4, mec="k", color=c,
               label=f"{t.label}: {t.regime} ({t.fraction:.0%})")  # fmt: skip
    a.set_xlabel(f"{res.names[0]} [{res.units.get(res.names[0], '')}]")
    a.set_ylabel(f"{res.names[1]} [{res.units.get(res.names[1], '')}]")
    a.legend(fontsize=7, loc="upper right")
    a.set_title(f"{res.model_name}: basins at f = {res.frequency_hz:g} Hz ({res.excitation})",
                fontsize=9)
    return fig
