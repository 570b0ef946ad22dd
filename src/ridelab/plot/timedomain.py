"""Time-history figures of simulations."""

from __future__ import annotations

from ridelab.plot._axes import panels


def plot_histories(res, outputs, ax=None):
    """One labelled panel per output of a :class:`~ridelab.results.SimulationResult`, time in
    s on the x axis; returns the figure."""
    fig, axes = panels(len(outputs), ax, ncol=1, width=8.0, height=1.7)
    for a, name in zip(axes, outputs, strict=False):
        a.plot(res.t, res[name], lw=0.8)
        a.set_ylabel(f"{name}\n[{res.units.get(name, '')}]", fontsize=8)
        a.grid(True, alpha=0.3)
        a.set_xlabel("time t [s]")
    fig.suptitle(f"{res.model_name}: {res.method}, v = {res.speed:g} m/s", fontsize=9)
    return fig
