"""Bifurcation curves over a regime map (:meth:`ridelab.results.RegimeMapResult.plot` with
``curves=``): each :class:`~ridelab.nonlinear.curve_results.BifurcationCurve` drawn in the map's
two parameter axes (its two parameters matched to them in either order), its codimension-2
points marked. The caller's backend is never switched."""

from __future__ import annotations

import numpy as np

__all__ = ["draw_curves"]

#: the line colour and style of each curve kind, the marker of each special point's kind
_CURVE_STYLE = {"fold": ("k", "-"), "period-doubling": ("tab:purple", "--"),
                "neimark-sacker": ("tab:brown", "-.")}  # fmt: skip
#: the colours of the second and later curves (none a regime's colour)
_MORE_COLORS = ("tab:red", "gold", "magenta", "white", "tab:cyan")
_POINT_STYLE = {
    "cusp": ("*", 12), "extremum": ("v", 8), "fold-neimark-sacker": ("D", 8),
    "fold-flip": ("s", 8), "flip-neimark-sacker": ("P", 9),
    "double-neimark-sacker": ("X", 9), "resonance-1:1": ("o", 8), "resonance-1:2": ("h", 9),
}


def draw_curves(a, curves, paths) -> None:
    """Draw each curve (its line labelled by its kind) and its special points (one marker per
    kind, labelled once) on the axes ``a`` of a regime map, then one legend beside it;
    ``paths[i]`` are the parameters of ``curves[i]`` drawn on x and y."""
    seen: set[str] = set()
    for i, (c, (px, py)) in enumerate(zip(curves, paths, strict=True)):
        color, ls = _CURVE_STYLE.get(c.kind, ("k", "-"))
        if i and len(curves) > 1:  # the second and later curves: colours off the regimes'
            color = _MORE_COLORS[(i - 1) % len(_MORE_COLORS)]
        x, y = np.asarray(c.values[px]), np.asarray(c.values[py])
        label = f"{c.kind} curve" + (f" {i + 1}" if len(curves) > 1 else "")
        a.plot(x, y, ls=ls, color=color, lw=1.6, label=label, zorder=3)
        for s in c.special_points:
            marker, ms = _POINT_STYLE.get(s.kind, ("o", 8))
            a.plot([s.values[px]], [s.values[py]], marker, ms=ms, color="w", mec="k", mew=1.2,
                   ls="none", zorder=4, label=None if s.kind in seen else s.kind)  # fmt: skip
            seen.add(s.kind)
    # one legend: the regimes, the curves and the kinds of their points, beside the map
    a.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)

