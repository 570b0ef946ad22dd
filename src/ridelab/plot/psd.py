"""PSD figures of random responses and Monte Carlo ensembles."""

from __future__ import annotations

import numpy as np

from ridelab.plot._axes import panels


def plot_psd(res, outputs=None, ax=None):
    """Semilog-y PSDs of the chosen outputs of a random response; returns the figure.

    Parameters
    ----------
    res : RandomResponse
        Result with ``.f`` (Hz), ``.psd[name]`` (one-sided, unit²/Hz) and ``.units``.
    outputs : sequence of str, optional
        Outputs to show (default every output).
    ax : matplotlib axes, optional
        One axes per output.
    """
    outputs = list(outputs or res.outputs)
    fig, axes = panels(len(outputs), ax)
    for a, name in zip(axes, outputs, strict=False):
        unit = res.units.get(name, "")
        g = res.psd[name]
        keep = g > 0  # outside the road's band the PSD is 0: no vertical drop on a log axis
        a.semilogy(res.f[keep], g[keep])
        a.set_title(f"{name}: rms {res.rms[name]:.4g} {unit}", fontsize=9)
        a.set_xlabel("frequency f [Hz]")
        a.set_ylabel(f"PSD [({unit})²/Hz]")
        a.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"{res.model_name}: one-sided response PSDs at {res.speed:g} m/s", fontsize=10)
    return fig


def plot_ensemble_psd(res, outputs, ax=None):
    """Ensemble-mean Welch PSDs of a Monte Carlo result with their confidence band (log-log),
    titled with the model, speed and number of realizations; returns the figure."""
    fig, axes = panels(len(outputs), ax)
    sel = res.f > 0
    if res.band_hz is not None:  # the road's temporal band
        sel &= (res.f >= res.band_hz[0]) & (res.f <= res.band_hz[1])
    for a, name in zip(axes, outputs, strict=False):
        unit = res.units.get(name, "")
        lo, hi = res.psd_ci[name][sel, 0], res.psd_ci[name][sel, 1]
        a.fill_between(
            res.f[sel], np.maximum(lo, 1e-300), hi, alpha=0.3,
            label=f"{100 * res.confidence:g} % confidence band",
        )  # fmt: skip
        a.loglog(res.f[sel], res.psd[name][sel], lw=0.8, label="ensemble mean (Welch)")
        a.set_title(f"{name}: rms {res.rms[name]:.4g} {unit}", fontsize=9)
        a.set_xlabel("frequency f [Hz]")
        a.set_ylabel(f"PSD [({unit})²/Hz]")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(
        f"{res.model_name}: Monte Carlo PSDs at {res.speed:g} m/s, n = {res.n} realizations",
        fontsize=10,
    )
    return fig
