"""FRF figures."""

from __future__ import annotations

import numpy as np

from ridelab.plot._axes import panels


def plot_frf(res, outputs=None, ax=None):
    """Log-log |H| of each output per road input; returns the matplotlib figure.

    Parameters
    ----------
    res : FrequencyResponse
        The result to plot.
    outputs : sequence of str, optional
        Outputs to show (default all).
    ax : matplotlib axes array, optional
        Axes to draw in, one per output.
    """
    outputs = list(outputs or res.outputs)
    fig, axes = panels(len(outputs), ax, height=2.8)
    for a, name in zip(axes, outputs, strict=False):
        H = res[name]
        for j, r in enumerate(res.inputs):
            a.loglog(res.f, np.abs(H[:, j]), label=f"from road '{r}'")
        unit = res.units.get(name, "")
        a.set_title(name, fontsize=9)
        a.set_xlabel("frequency f [Hz]")
        a.set_ylabel(f"|H| [{unit}/m]")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(f"{res.model_name}: frequency response (no wheelbase delay)", fontsize=10)
    return fig
