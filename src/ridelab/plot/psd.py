"""PSD figures of random responses."""

from __future__ import annotations


def plot_psd(res, outputs=None):
    """Semilog-y PSDs of the chosen outputs of a random response; returns the figure.

    Parameters
    ----------
    res : RandomResponse
        Result with ``.f`` (Hz), ``.psd[name]`` (one-sided, unit²/Hz) and ``.units``.
    outputs : sequence of str, optional
        Outputs to show (default every output).
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    import numpy as np

    outputs = list(outputs or res.outputs)
    ncol = 2 if len(outputs) > 1 else 1
    nrow = int(np.ceil(len(outputs) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(6 * ncol, 2.6 * nrow), squeeze=False)
    axes = axes.ravel()
    for ax, name in zip(axes, outputs, strict=False):
        unit = res.units.get(name, "")
        ax.semilogy(res.f, res.psd[name])
        ax.set_title(f"{name}: rms {res.rms[name]:.4g} {unit}", fontsize=9)
        ax.set_xlabel("frequency f [Hz]")
        ax.set_ylabel(f"PSD [({unit})²/Hz]")
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes[len(outputs) :]:
        ax.set_visible(False)
    fig.suptitle(f"{res.model_name}: one-sided response PSDs at {res.speed:g} m/s", fontsize=10)
    fig.tight_layout()
    return fig
