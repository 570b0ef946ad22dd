"""The result protocol every analysis result follows.

A result is a frozen, labelled value:

``outputs``
    the output names, a tuple of str (empty for results without outputs, e.g. modes);
``units``
    the SI unit of every output (and of other named quantities);
``to_xarray()``
    the canonical form: an :class:`xarray.Dataset` of the result's arrays, one variable per
    output where that applies, units in each variable's ``attrs["units"]``;
``to_dataframe()``
    derived from it (``to_xarray().to_dataframe()``, the coordinates as the first columns,
    every column named ``"name [unit]"``);
``summary()``
    every scalar result, JSON-friendly, in one key vocabulary (:data:`SUMMARY_KEYS`), the
    dictionary the CLI and the scenario runner write;
``plot(outputs=None, ax=None)``
    a :class:`matplotlib.figure.Figure` drawn by :mod:`ridelab.plot` (the caller's backend is
    never switched);
``to_mat(path)``
    the arrays and the summary in a MATLAB file (:func:`scipy.io.savemat`);
``_repr_html_()``
    a compact table of the headline numbers with units (notebooks).
"""

from __future__ import annotations

import html
from abc import ABC, abstractmethod
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from ridelab.errors import UnknownOutputError

__all__ = ["Result", "SUMMARY_KEYS", "frozen_array", "frozen_map", "check_output_names"]

#: the summary vocabulary: key -> meaning (per-output dictionaries map output -> value)
SUMMARY_KEYS = {
    "analysis": "which analysis produced the result",
    "model": "model name",
    "speed_m_s": "vehicle speed, m/s",
    "outputs": "output names",
    "units": "unit of each output",
    "method": "method or integrator used",
    "mean": "per output (and state, for the periodic analyses): mean, output unit",
    "std": "per output: standard deviation, output unit",
    "rms": "per output: root mean square, output unit",
    "rms_ci": "per output: confidence interval of the RMS, output unit",
    "weighted_rms_m_s2": "per acceleration output: ISO 2631-1 Wk-weighted RMS a_w, m/s^2",
    "peak_frequency_hz": "per output: frequency of the PSD maximum, Hz",
    "dtl_ratio": "per dynamic-tyre-load output: RMS over static load, -",
    "liftoff_probability": "per dynamic-tyre-load output: Gaussian P(load < 0), -",
    "min": "per output: minimum, output unit",
    "max": "per output: maximum, output unit",
    "peak_to_peak": "per output: max - min, output unit",
    "equivalent_rms": "per output and state: sqrt(2 var) of a periodic motion (seed 002, "
    "eq. 10), output unit",
    "regime": "periodic analyses: period-k, quasi-periodic, chaotic (or diverged)",
    "frequency_hz": "forcing frequency, Hz",
    "lle_1_s": "largest Lyapunov exponent, 1/s",
    "bifurcations": "continuation: located folds, period doublings, Neimark-Sacker points",
}

#: keys whose values are per-output mappings (shown as table columns by _repr_html_)
_PER_OUTPUT = ("mean", "std", "rms", "weighted_rms_m_s2", "peak_frequency_hz", "dtl_ratio")


def _matlab_safe(value):
    """A summary as nested structs: keys made valid field names, None as an empty array."""
    import re

    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            key = re.sub(r"\W", "_", str(k))
            out[key if key[:1].isalpha() else f"f_{key}"] = _matlab_safe(v)
        return out
    if value is None:
        return np.zeros(0)
    if isinstance(value, list | tuple):
        return [_matlab_safe(v) for v in value]
    return value


def frozen_array(a, dtype=float) -> np.ndarray:
    """Read-only array: arrays that own their data are frozen in place (the analyses hand
    over fresh arrays), views and foreign data are copied first."""
    a = np.asarray(a, dtype=dtype)
    if a.base is not None or not a.flags.owndata:
        a = a.copy()
    a.flags.writeable = False
    return a


def frozen_map(m: Mapping) -> Mapping:
    """Read-only mapping whose array values are read-only."""
    from types import MappingProxyType

    return MappingProxyType(
        {k: frozen_array(v, v.dtype) if isinstance(v, np.ndarray) else v for k, v in m.items()}
    )


def check_output_names(result, names) -> list[str]:
    """``names`` (default all outputs of ``result``) after checking each is an output."""
    if names is None:
        return list(result.outputs)
    if isinstance(names, str):
        names = [names]
    names = list(names)
    for n in names:
        if n not in result.outputs:
            raise UnknownOutputError(
                f"output {n!r} not in this result (outputs: {', '.join(result.outputs)})"
            )
    return names


class Result(ABC):
    """Abstract result (module docstring). Concrete results are frozen dataclasses with
    ``outputs`` and ``units`` fields."""

    #: the ``analysis`` value of :meth:`summary`
    analysis: ClassVar[str]
    outputs: tuple[str, ...]
    units: Mapping[str, str]

    @abstractmethod
    def to_xarray(self):
        """The canonical labelled form (an :class:`xarray.Dataset`)."""

    def to_dataframe(self):
        """:meth:`to_xarray` as a pandas DataFrame: the coordinates first, then the
        variables, every column named ``"name [unit]"``."""
        ds = self.to_xarray()
        df = ds.to_dataframe().reset_index()
        cols = {}
        for c in df.columns:
            unit = ds[c].attrs.get("units", "") if c in ds.variables else ""
            cols[c] = f"{c} [{unit}]" if unit else c
        return df.rename(columns=cols)

    def to_mat(self, path) -> Path:
        """Write the result for MATLAB: every variable and coordinate of :meth:`to_xarray`
        (names made MATLAB-safe: ``.`` → ``_``; units in ``units``) and :meth:`summary` as a
        struct.

        Parameters
        ----------
        path : str or pathlib.Path
            The ``.mat`` file to write (overwritten).

        Returns
        -------
        pathlib.Path
        """
        import re

        from scipy.io import savemat

        def safe(name: str) -> str:
            name = re.sub(r"\W", "_", str(name))
            return name if name[:1].isalpha() else f"v_{name}"

        ds = self.to_xarray()
        data: dict[str, Any] = {}
        units: dict[str, str] = {}
        for name, var in {**ds.coords, **ds.data_vars}.items():
            key = safe(name)
            data[key] = np.asarray(var.values) if var.dtype.kind != "U" else list(var.values)
            units[key] = var.attrs.get("units", "")
        data["units"] = units
        data["summary"] = _matlab_safe(self.summary())
        path = Path(path)
        savemat(path, data, long_field_names=True)
        return path

    @abstractmethod
    def summary(self) -> dict[str, Any]:
        """Every scalar result, JSON-friendly, keys from :data:`SUMMARY_KEYS` (and
        analysis-specific ones)."""

    @abstractmethod
    def plot(self, outputs=None, ax=None):
        """Draw the result; returns the :class:`matplotlib.figure.Figure`."""

    def _repr_html_(self) -> str:
        s = self.summary()
        title = f"{type(self).__name__}: {s.get('model', '')}"
        if s.get("speed_m_s") is not None:
            title += f" at {s['speed_m_s']:g} m/s"
        cols = [k for k in _PER_OUTPUT if isinstance(s.get(k), Mapping) and s[k]]
        rows = []
        for o in self.outputs:
            cells = [html.escape(o), html.escape(self.units.get(o, ""))]
            for k in cols:
                v = s[k].get(o)
                cells.append("–" if v is None or not np.isfinite(v) else f"{v:.4g}")
            rows.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
        head = "".join(f"<th>{h}</th>" for h in ["output", "unit", *cols])
        extra = "".join(
            f"<div>{html.escape(k)}: {html.escape(str(v))}</div>"
            for k, v in s.items()
            if isinstance(v, str | int | float | bool) and k not in ("model", "speed_m_s")
        )
        return (
            f"<div><strong>{html.escape(title)}</strong>{extra}"
            f"<table><tr>{head}</tr>{''.join(rows)}</table></div>"
        )
