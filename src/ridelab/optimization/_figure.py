"""Panels of the optimize layer's figures (private; a design layer draws with matplotlib itself,
it does not import the plot edge)."""

from __future__ import annotations

import numpy as np

from ridelab.errors import ParameterError


def panels(n: int, ax=None, *, ncol: int = 2, width: float = 6.0, height: float = 2.8):
    """A figure with ``n`` panels in up to ``ncol`` columns, or the given axes; returns
    ``(fig, axes)`` with ``axes`` a flat array of at least ``n`` axes (unused panels of a new
    figure hidden). The caller's matplotlib backend is never switched."""
    if ax is not None:
        axes = np.atleast_1d(ax).ravel()
        if axes.size < n:
            raise ParameterError(f"ax: {axes.size} axes given for {n} panels")
        return axes[0].figure, axes
    import matplotlib.pyplot as plt

    ncol = min(ncol, max(n, 1))
    nrow = int(np.ceil(max(n, 1) / ncol))
    fig, axes = plt.subplots(
        nrow, ncol, figsize=(width * ncol, height * nrow), squeeze=False, layout="constrained"
    )
    axes = axes.ravel()
    for a in axes[n:]:
        a.set_visible(False)
    return fig, axes
