"""FRF figures."""

from __future__ import annotations

import numpy as np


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
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    outputs = list(outputs or res.outputs)
    if ax is None:
        ncol = 2 if len(outputs) > 1 else 1
        nrow = int(np.ceil(len(outputs) / ncol))
        fig, axes = plt.subplots(nrow, ncol, figsize=(6 * ncol, 2.8 * nrow), squeeze=False)
        axes = axes.ravel()
    else:
        axes = np.atleast_1d(ax).ravel()
        fig = axes[0].figure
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
    for a in axes[len(outputs) :]:
        a.set_visible(False)
    fig.suptitle(f"{res.model_name}: frequency response (no wheelbase delay)", fontsize=10)
    fig.tight_layout()
    return fig
