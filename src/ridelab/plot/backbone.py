"""Figures of nonlinear-mode backbones: orbit frequency against amplitude."""

from __future__ import annotations

import numpy as np

from ridelab.plot._axes import panels

__all__ = ["plot_backbone", "draw_backbone"]


def plot_backbone(bb, names, ax=None):
    """One panel: the orbit frequency (Hz) of the backbone ``bb`` against the leading DOF's
    amplitude (``names`` empty) or against the peak of each named state or output; the
    linear natural frequency dashed. Returns the figure."""
    fig, axes = panels(1, ax, ncol=1, width=6.0, height=4.0)
    a = axes[0]
    f = bb.frequency_hz
    if not names:
        a.plot(f, bb.amplitude, "-", color="C0", lw=1.4, label=f"{bb.leading_dof} at t = 0")
        a.set_ylabel(f"amplitude of {bb.leading_dof} [{bb.leading_unit}]")
    else:
        units = {bb.unit_of(n) for n in names}
        for i, n in enumerate(names):
            a.plot(f, bb.peak[n], "-", color=f"C{i}", lw=1.4, label=f"peak |{n}|")
        a.set_ylabel(f"peak deviation [{', '.join(sorted(units))}]")
    a.axvline(bb.linear_frequency_hz, ls="--", color="0.5", lw=1.0,
              label=f"linear mode {bb.mode}: {bb.linear_frequency_hz:.4g} Hz")  # fmt: skip
    bad = ~bb.converged
    if bad.any():
        a.plot(f[bad], bb.amplitude[bad] if not names else bb.peak[names[0]][bad], "x",
               color="r", label="not converged")  # fmt: skip
    a.set_xlabel("orbit frequency [Hz]")
    a.grid(True, alpha=0.3)
    a.legend(fontsize=7, loc="best")
    fig.suptitle(f"{bb.model_name}: backbone of mode {bb.mode}, H = {bb.n_harmonics}",
                 fontsize=9)  # fmt: skip
    return fig


def draw_backbone(a, bb, y, label=None) -> None:
    """Draw a backbone's values ``y`` (n_points,) over its frequency (Hz) on the axes ``a``
    (the overlay of :func:`ridelab.plot.branch.plot_branch`)."""
    a.plot(np.asarray(bb.frequency_hz, float), y, "-.", color="C3", lw=1.2,
           label=label or f"backbone, mode {bb.mode} (undamped)")  # fmt: skip
