"""Figures of periodic orbits and continuation branches (with a time-domain sweep drawn over
the branch)."""

from __future__ import annotations

import numpy as np

from ridelab.plot._axes import panels
from ridelab.plot.backbone import draw_backbone
from ridelab.results.backbone import Backbone

__all__ = ["plot_branch", "plot_orbit", "branch_quantity"]

_KIND_MARKERS = {"fold": "o", "period-doubling": "s", "neimark-sacker": "D", "branch-point": "*"}


def _quantity(source, name, quantity):
    """``quantity`` of ``name`` from a branch or a sweep direction (None if absent)."""
    if quantity == "equivalent_rms":
        m = getattr(source, "equivalent_rms", None)
        return None if m is None or name not in m else np.asarray(m[name], float)
    if quantity == "mean":
        m = getattr(source, "mean", None)
        if m is not None and name in m:
            return np.asarray(m[name], float)
        quantity = "harmonic:0"
    if quantity.startswith("harmonic:"):
        h = int(quantity.split(":", 1)[1])
        m = getattr(source, "harmonics", None)
        if m is None or name not in m:
            return None
        a = np.asarray(m[name], float)
        return a[:, h] if a.ndim == 2 and h < a.shape[1] else None
    from ridelab.errors import ParameterError

    raise ParameterError(
        f"quantity = {quantity!r}: must be 'equivalent_rms', 'mean' or 'harmonic:<h>'"
    )


def branch_quantity(branch, name: str, quantity: str = "equivalent_rms") -> np.ndarray:
    """The plotted quantity of a state or output along a branch (n_points,)."""
    return _quantity(branch, name, quantity)


def plot_branch(branch, names, ax=None, *, overlay=None, quantity="equivalent_rms"):
    """One panel per name: the branch's ``quantity`` over the parameter, stable solid and
    unstable dashed, bifurcations marked, ``overlay``'s forward and backward sweeps as
    markers (or, for a :class:`~ridelab.results.backbone.Backbone` over a frequency branch,
    its same ``quantity`` over its orbit frequency, dash-dotted); returns the figure."""
    fig, axes = panels(len(names), ax, ncol=1, width=7.0, height=3.0)
    x = branch.values
    stable = branch.stable
    for a, name in zip(axes, names, strict=False):
        y = _quantity(branch, name, quantity)
        color = "C0"
        # runs of equal stability, each drawn from its first to one past its last point
        edges = np.flatnonzero(np.diff(stable.astype(int))) + 1
        starts = np.concatenate([[0], edges])
        ends = np.concatenate([edges, [x.size]])
        labelled = set()
        for s0, s1 in zip(starts, ends, strict=True):
            st = bool(stable[s0])
            sl = slice(s0, min(s1 + 1, x.size))
            lab = ("stable" if st else "unstable") + f" ({branch.method})"
            a.plot(x[sl], y[sl], "-" if st else "--", color=color, lw=1.4 if st else 1.0,
                   label=None if lab in labelled else lab)  # fmt: skip
            labelled.add(lab)
        for b in branch.bifurcations:
            yb = np.interp(b.arclength, branch.arclength, y)
            mark_label = b.kind if b.kind not in labelled else None
            labelled.add(b.kind)
            a.plot([b.value], [yb], _KIND_MARKERS.get(b.kind, "x"), color="k", ms=6,
                   mfc="none", label=mark_label)  # fmt: skip
        if isinstance(overlay, Backbone):
            if branch.parameter_unit != "Hz":
                from ridelab.errors import ParameterError

                raise ParameterError(
                    "overlay (a Backbone): a backbone is drawn over a frequency-response "
                    f"branch, not one in {branch.parameter!r} [{branch.parameter_unit}]"
                )
            yb = _quantity(overlay, name, quantity)
            if yb is not None:
                draw_backbone(a, overlay, yb)
        elif overlay is not None:
            for attr, mk, col in (("forward", "^", "C1"), ("backward", "v", "C2")):
                d = getattr(overlay, attr, None)
                if d is None:
                    continue
                ys = _quantity(d, name, quantity)
                if ys is None:
                    continue
                a.plot(np.asarray(d.values, float), ys, mk, color=col, ms=3.5, alpha=0.8,
                       label=f"{attr} sweep (time domain)")  # fmt: skip
        q = quantity.replace("_", " ")
        a.set_ylabel(f"{name} {q}\n[{branch.unit_of(name)}]", fontsize=8)
        a.set_xlabel(f"{branch.parameter} [{branch.parameter_unit}]")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, loc="best")
    fig.suptitle(
        f"{branch.model_name}: {branch.method} branch, H = {branch.n_harmonics}"
        + (f", period {branch.subharmonic}" if branch.subharmonic > 1 else ""),
        fontsize=9,
    )
    return fig


def plot_orbit(orbit, names, ax=None):
    """Per name: one period of the orbit (left) and its harmonic amplitudes (right)."""
    fig, axes = panels(2 * len(names), ax, ncol=2, width=4.5, height=2.4)
    t = np.linspace(0.0, orbit.period, 400)
    for i, name in enumerate(names):
        a_t, a_h = axes[2 * i], axes[2 * i + 1]
        unit = orbit.unit_of(name)
        a_t.plot(t, orbit.evaluate(t, [name])[:, 0], lw=1.0)
        a_t.set_xlabel("time t [s]")
        a_t.set_ylabel(f"{name}\n[{unit}]", fontsize=8)
        a_t.grid(True, alpha=0.3)
        amp = orbit.harmonics[name]
        a_h.bar(np.arange(1, amp.size), np.where(amp[1:] > 0, amp[1:], np.nan), width=0.7)
        a_h.set_yscale("log")
        a_h.set_xlabel(f"harmonic of f/{orbit.subharmonic}")
        a_h.set_ylabel(f"amplitude [{unit}]", fontsize=8)
        a_h.grid(True, alpha=0.3)
    fig.suptitle(
        f"{orbit.model_name}: {orbit.method} orbit at {orbit.frequency_hz:g} Hz "
        f"({'stable' if orbit.stable else 'unstable'})",
        fontsize=9,
    )
    return fig
