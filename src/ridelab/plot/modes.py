"""Mode-shape figures."""

from __future__ import annotations

import numpy as np

from ridelab.plot._axes import panels


def plot_modes(res, ax=None):
    """Undamped mode shapes of a :class:`~ridelab.results.ModesResult`, one bar panel per mode
    (components scaled to unit largest); returns the figure."""
    n = len(res.frequencies_hz)
    fig, axes = panels(n, ax, ncol=min(n, 4), width=3.2, height=2.6)
    x = np.arange(len(res.dof_names))
    for i, a in enumerate(axes[:n]):
        a.bar(x, res.shapes[:, i])
        a.set_xticks(x, res.dof_names, rotation=60, fontsize=7)
        a.set_title(f"mode {i + 1}: {res.frequencies_hz[i]:.3f} Hz", fontsize=9)
        a.set_ylabel("shape [-]")
        a.axhline(0.0, color="k", lw=0.5)
    fig.suptitle(f"{res.model_name}: undamped modes about the {res.about}", fontsize=10)
    return fig
