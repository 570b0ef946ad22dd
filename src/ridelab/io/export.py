"""Result export shared by ``ridelab run`` and the commands: CSV tables with a unit in every
column name and PNG figures, written atomically (:mod:`ridelab.io.files`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ridelab.io.files import atomic_path

__all__ = ["save_csv", "save_figure", "ensemble_tables", "write_frf"]


def save_csv(df, path: Path, **kw) -> str:
    """Write a DataFrame to ``path`` atomically (``DataFrame.to_csv`` keywords); returns the
    file name."""
    with atomic_path(path) as tmp:
        df.to_csv(tmp, **kw)
    return path.name


def save_figure(fig, path: Path) -> str:
    """Save a matplotlib Figure to ``path`` atomically (PNG at 110 dpi) and close it; returns
    the file name."""
    import matplotlib.pyplot as plt

    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=110)
    finally:
        plt.close(fig)
    return path.name


def write_frf(model, out: Path, *, fmin: float = 0.1, fmax: float = 50.0, n: int = 1000,
              speed: float = 0.0) -> Path:  # fmt: skip
    """Write ``frf.csv`` and ``frf.png`` of a model's FRFs into ``out``; returns the CSV path.

    Parameters
    ----------
    model : VehicleModel
        The vehicle.
    out : Path
        Output folder (created).
    fmin, fmax : float
        Frequency range, Hz (``0 < fmin < fmax``), geometric grid.
    n : int
        Number of frequencies (>= 2).
    speed : float
        Vehicle speed, m/s (the wheelbase delays).
    """
    import ridelab as rl
    from ridelab.errors import ParameterError

    if not 0 < fmin < fmax:
        raise ParameterError(f"fmin = {fmin!r}, fmax = {fmax!r}: need 0 < fmin < fmax (Hz)")
    if n < 2:
        raise ParameterError(f"n = {n!r}: need at least 2 frequencies")
    out.mkdir(parents=True, exist_ok=True)
    res = rl.frequency_response(model, np.geomspace(fmin, fmax, n), speed=speed)
    csv = out / "frf.csv"
    save_csv(res.to_dataframe(), csv, index=False)
    save_figure(res.plot(), out / "frf.png")
    return csv


def ensemble_tables(mc):
    """``(statistics, psd)``: one row per output (unit, mean, std, RMS with its confidence
    bounds, weighted RMS; :meth:`MonteCarloResult.statistics_dataframe`), and the ensemble PSDs
    with their bounds, every column with its unit."""
    import pandas as pd

    stats = mc.statistics_dataframe().reset_index()
    cols: dict[str, np.ndarray] = {"f [Hz]": np.asarray(mc.f)}
    for name, psd in mc.psd.items():
        unit = f"({mc.units.get(name, '')})^2/Hz"
        cols[f"{name} PSD [{unit}]"] = np.asarray(psd)
        cols[f"{name} PSD lower [{unit}]"] = np.asarray(mc.psd_ci[name])[:, 0]
        cols[f"{name} PSD upper [{unit}]"] = np.asarray(mc.psd_ci[name])[:, 1]
    return stats, pd.DataFrame(cols)
