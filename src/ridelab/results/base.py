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

import functools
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
    #: summary keys the notebook view leaves out (shown by the class's own table)
    _html_skip: ClassVar[tuple[str, ...]] = ()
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

    def __init_subclass__(cls, **kwargs) -> None:
        # installed on the class before @dataclass runs, which then keeps them: a one-line
        # repr instead of every array; CF units in to_xarray; a plot that a notebook shows once
        super().__init_subclass__(**kwargs)
        if "__repr__" not in cls.__dict__:
            cls.__repr__ = Result._one_line_repr  # type: ignore[method-assign, assignment]
        to_xarray = cls.__dict__.get("to_xarray")
        if to_xarray is not None and not getattr(to_xarray, "__isabstractmethod__", False):
            cls.to_xarray = _with_cf_units(to_xarray)  # type: ignore[method-assign]
        plot = cls.__dict__.get("plot")
        if plot is not None and not getattr(plot, "__isabstractmethod__", False):
            cls.plot = _shown_once(plot)  # type: ignore[method-assign]

    def _repr_items(self) -> list[str]:
        """The ``key=value`` parts of the one-line repr (subclasses add their headline)."""
        s = self.summary()
        items = []
        if s.get("model"):
            items.append(repr(s["model"]))
        if isinstance(s.get("speed_m_s"), int | float):
            items.append(f"{s['speed_m_s']:g} m/s")
        for key in ("regime", "method", "frequency_hz"):
            if isinstance(s.get(key), str | int | float) and not isinstance(s.get(key), bool):
                items.append(f"{key}={_rounded(s[key])}")
        if self.outputs:
            items.append(f"{len(self.outputs)} outputs")
            rms = s.get("rms")
            if isinstance(rms, Mapping) and rms:
                first = next(iter(rms))
                unit = self.units.get(first, "")
                items.append(f"rms {first}={_rounded(rms[first])} {unit}".rstrip())
        return items

    def _one_line_repr(self) -> str:
        text = f"{type(self).__name__}({', '.join(self._repr_items())})"
        return text if len(text) <= 200 else text[:197] + "..."

    def _html_table(self) -> tuple[list[str], list[list[str]]]:
        """Header and rows of the notebook table: by default one row per output with the
        per-output summary values; results without outputs give their own."""
        s = self.summary()
        outputs = set(self.outputs)
        cols = [k for k in _PER_OUTPUT if isinstance(s.get(k), Mapping) and s[k]]
        # any other per-output mapping of numbers (an optimum's objective, a verification's
        # predicted and Monte Carlo values) after the shared ones
        cols += [k for k, v in s.items() if k not in cols and k not in _HTML_NOISE
                 and (_per_output(v, outputs) or _intervals(k, v, outputs))]  # fmt: skip
        rows = []
        for o in self.outputs:
            cells = [o, self.units.get(o, "")]
            cells += [_interval(s[k].get(o)) if _intervals(k, s[k], outputs)
                      else _rounded(s[k].get(o)) for k in cols]  # fmt: skip
            rows.append(cells)
        return ["output", "unit", *cols], rows

    def _repr_html_(self) -> str:
        s = self.summary()
        title = f"{type(self).__name__}: {s.get('model', '')}"
        if isinstance(s.get("speed_m_s"), int | float):
            title += f" at {s['speed_m_s']:g} m/s"
        head, rows = self._html_table()
        body = "".join(
            "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>"
            for r in rows
        )
        extra = "".join(
            f"<div>{html.escape(k)}: {html.escape(_rounded(v))}</div>"
            for k, v in s.items()
            if isinstance(v, str | int | float | bool) and k not in ("model", "speed_m_s")
        )
        extra += "".join(
            f"<div>{html.escape(k)}: "
            + html.escape(", ".join(f"{a} = {_rounded(x)}" for a, x in v.items()))
            + "</div>"
            for k, v in s.items()
            if k not in _HTML_NOISE and k not in self._html_skip and _flat(v)
            and not _per_output(v, set(self.outputs))
        )  # fmt: skip
        heading = "".join(f"<th>{html.escape(h)}</th>" for h in head)
        tables = "".join(
            _table(h, r, caption=k) for k, h, r in _records(s, self._html_skip)
        )
        return (
            f"<div><strong>{html.escape(title)}</strong>{extra}"
            f"<table><tr>{heading}</tr>{body}</table>{tables}</div>"
        )


#: summary entries that are settings or timings, not results: left out of the notebook view
_HTML_NOISE = frozenset({"units", "options", "stats", "info", "fixed"})
#: rows of a summary list shown in a notebook
_HTML_MAX_ROWS = 20


def _number(v) -> bool:
    return v is None or isinstance(v, int | float | bool | np.integer | np.floating)


def _flat(v) -> bool:
    """A non-empty mapping of names to numbers."""
    return isinstance(v, Mapping) and bool(v) and all(_number(x) for x in v.values())


def _per_output(v, outputs: set) -> bool:
    """A mapping of (some) output names to numbers: a column of the output table."""
    return _flat(v) and bool(set(v) & outputs)


def _intervals(key: str, v, outputs: set) -> bool:
    """A mapping of output names to confidence intervals ``[lo, hi]`` (``rms_ci``)."""
    return (key.endswith("_ci") and isinstance(v, Mapping) and bool(set(v) & outputs)
            and all(isinstance(x, list | tuple) and len(x) == 2 and all(map(_number, x))
                    for x in v.values()))  # fmt: skip


def _interval(x) -> str:
    return "–" if x is None else f"{_rounded(x[0])} – {_rounded(x[1])}"


def _records(s: Mapping, skip: tuple[str, ...]) -> list[tuple[str, list[str], list[list[str]]]]:
    """The summary's lists of records (bifurcations, special points, designs, jumps…) and
    its mappings of names to equal-length series (a front's values), each as
    ``(name, header, rows)``: the columns are the fields that hold a number or a short
    string in every record."""
    out = []
    for key, v in s.items():
        if key in _HTML_NOISE or key in skip or not v or key.endswith("_ci"):
            continue
        if isinstance(v, list) and all(isinstance(r, Mapping) for r in v):
            cols = [c for c in dict.fromkeys(c for r in v for c in r)
                    if all(_number(r.get(c)) or (isinstance(r.get(c), str)
                                                and len(r[c]) <= 80) for r in v)]  # fmt: skip
            if cols:
                rows = [[_rounded(r.get(c)) for c in cols] for r in v[:_HTML_MAX_ROWS]]
                out.append((key, [str(c) for c in cols], rows))
        elif (isinstance(v, Mapping) and all(isinstance(x, list) for x in v.values())
              and len({len(x) for x in v.values()}) == 1
              and all(_number(y) for x in v.values() for y in x)):  # fmt: skip
            cols = [str(c) for c in v]
            rows = [[_rounded(y) for y in ys] for ys in zip(*v.values(), strict=True)]
            out.append((key, cols, rows[:_HTML_MAX_ROWS]))
    return out


def _table(head: list[str], rows: list[list[str]], *, caption: str) -> str:
    heading = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in rows
    )
    return (f"<table><caption>{html.escape(caption)}</caption><tr>{heading}</tr>{body}"
            "</table>")  # fmt: skip


def _rounded(value) -> str:
    """A value as a notebook or repr shows it: floats to 4 significant digits, "–" for
    missing or non-finite numbers."""
    if value is None:
        return "–"
    if isinstance(value, bool | str):
        return str(value)
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        return f"{float(value):.4g}" if np.isfinite(value) else "–"
    return str(value)


#: dimensionless in the CF conventions (and for pint): "1", not ridelab's "-"
_CF_UNITS = {"-": "1", "": "1"}


def _with_cf_units(to_xarray):
    """Wrap a ``to_xarray`` so that every variable's and coordinate's ``units`` follow CF
    (``"-"`` → ``"1"``), which pint-xarray and CF readers parse. A variable that stacks
    quantities of several units (the states of a periodic orbit) has no single unit: its
    ``units`` description moves to ``units_description`` (CF has no unit for it, and pint
    leaves a variable without ``units`` as it is)."""
    if getattr(to_xarray, "_cf_units", False):
        return to_xarray

    @functools.wraps(to_xarray)
    def wrapped(self, *args, **kwargs):
        ds = to_xarray(self, *args, **kwargs)
        for var in (*ds.coords.values(), *ds.data_vars.values()):
            unit = var.attrs.get("units")
            if isinstance(unit, str) and unit in _CF_UNITS:
                var.attrs["units"] = _CF_UNITS[unit]
            elif isinstance(unit, str) and (unit.startswith("per ") or " (" in unit):
                var.attrs["units_description"] = var.attrs.pop("units")
        return ds

    wrapped._cf_units = True  # type: ignore[attr-defined]
    return wrapped


def _inline_backend() -> bool:
    import matplotlib

    return "inline" in matplotlib.get_backend().lower()


def _shown_once(plot):
    """Wrap a ``plot`` so that under a notebook's inline backend the figure is handed back
    without staying registered with pyplot: the notebook then shows it once, as the cell's
    value, instead of once for pyplot's open figure and once for the returned object."""
    if getattr(plot, "_shown_once", False):
        return plot

    @functools.wraps(plot)
    def wrapped(self, *args, **kwargs):
        fig = plot(self, *args, **kwargs)
        if kwargs.get("ax") is None and _inline_backend():
            import matplotlib.pyplot as plt

            plt.close(fig)
        return fig

    wrapped._shown_once = True  # type: ignore[attr-defined]
    return wrapped
