"""Results of the linear analyses: modes and frequency responses.

The sample axis (frequency) comes first in every matrix-valued array so that batched
``numpy.linalg`` works on it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import ClassVar

import numpy as np

from ridelab.errors import UnknownOutputError
from ridelab.results.base import Result, _rounded, check_output_names, frozen_array

__all__ = ["ModesResult", "FrequencyResponse"]


@dataclass(frozen=True, eq=False)
class ModesResult(Result):
    """Natural frequencies, damping ratios and mode shapes of a linearized model.

    Attributes
    ----------
    frequencies_hz : ndarray, shape (n_dof,)
        Undamped natural frequencies from ``K φ = ω² M φ``, Hz, ascending.
    shapes : ndarray, shape (n_dof, n_dof)
        Undamped mode shapes as columns, scaled to unit largest component.
    natural_frequencies_hz : ndarray, shape (n_osc,)
        ``|λ|/2π`` of the oscillatory (complex) eigenvalues of the damped system, Hz, ascending.
    damped_frequencies_hz : ndarray, shape (n_osc,)
        ``Im λ / 2π`` of the same modes, Hz.
    damping_ratios : ndarray, shape (n_osc,)
        ``−Re λ / |λ|`` (negative for a self-exciting mode), -.
    damped_shapes : ndarray, shape (n_dof, n_osc)
        Complex DOF parts of the damped eigenvectors, unit largest magnitude.
    real_eigenvalues : ndarray
        Non-oscillatory eigenvalues (overdamped modes, internal states), 1/s.
    dof_names : tuple of str
        Row labels of the shapes.
    about : str
        ``"equilibrium"`` (tangent about the static equilibrium under gravity) or ``"origin"``
        (linear part about zero deflection, no gravity — how papers usually quote them).
    speed : float
        Vehicle speed, m/s.
    model_name : str
    static_tyre_loads : mapping of str to float
        Static contact force of each tyre at the equilibrium, N (empty about the origin).
    outputs : tuple of str
        Empty: modes have no outputs.
    units : mapping of str to str
        Units of the named quantities.
    """

    frequencies_hz: np.ndarray
    shapes: np.ndarray
    natural_frequencies_hz: np.ndarray
    damped_frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    damped_shapes: np.ndarray
    real_eigenvalues: np.ndarray
    dof_names: tuple[str, ...]
    about: str
    speed: float
    model_name: str = ""
    static_tyre_loads: Mapping[str, float] = field(default_factory=dict)
    outputs: tuple[str, ...] = ()
    units: Mapping[str, str] = field(
        default_factory=lambda: {
            "frequency_hz": "Hz",
            "natural_frequency_hz": "Hz",
            "damped_frequency_hz": "Hz",
            "damping_ratio": "-",
            "real_eigenvalue": "1/s",
        }
    )
    analysis: ClassVar[str] = "modes"

    def __post_init__(self) -> None:
        for name in ("frequencies_hz", "shapes", "natural_frequencies_hz",
                     "damped_frequencies_hz", "damping_ratios", "real_eigenvalues"):  # fmt: skip
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "damped_shapes", frozen_array(self.damped_shapes, complex))
        loads = MappingProxyType(dict(self.static_tyre_loads))
        object.__setattr__(self, "static_tyre_loads", loads)
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))

    def to_xarray(self):
        """Undamped modes (dims ``mode``, ``dof``) and damped oscillatory modes (``osc``)."""
        import xarray as xr

        return xr.Dataset(
            {
                "frequency_hz": ("mode", self.frequencies_hz, {"units": "Hz"}),
                "shape": (("dof", "mode"), self.shapes, {"units": "-"}),
                "natural_frequency_hz": ("osc", self.natural_frequencies_hz, {"units": "Hz"}),
                "damped_frequency_hz": ("osc", self.damped_frequencies_hz, {"units": "Hz"}),
                "damping_ratio": ("osc", self.damping_ratios, {"units": "-"}),
            },
            coords={"dof": list(self.dof_names)},
            attrs={"model": self.model_name, "about": self.about, "speed_m_s": self.speed},
        )

    def to_dataframe(self):
        """One row per undamped mode with its frequency and shape (pandas)."""
        import pandas as pd

        df = pd.DataFrame(self.shapes.T, columns=list(self.dof_names))
        df.insert(0, "frequency [Hz]", self.frequencies_hz)
        df.index.name = "mode"
        return df

    def _repr_items(self) -> list[str]:
        f = ", ".join(_rounded(v) for v in self.natural_frequencies_hz[:4])
        more = ", ..." if self.natural_frequencies_hz.size > 4 else ""
        return [repr(self.model_name), f"{self.speed:g} m/s", f"about {self.about}",
                f"natural frequencies [{f}{more}] Hz"]

    _html_skip = ("shapes",)  # the table is per mode; the shapes are in to_dataframe()

    def _html_table(self) -> tuple[list[str], list[list[str]]]:
        rows = [[str(k + 1), _rounded(fn), _rounded(fd), _rounded(z)]
                for k, (fn, fd, z) in enumerate(zip(self.natural_frequencies_hz,
                                                    self.damped_frequencies_hz,
                                                    self.damping_ratios, strict=True))]
        rows += [["overdamped", "–", "–", f"λ = {_rounded(lam)} 1/s"]
                 for lam in self.real_eigenvalues]
        return ["mode", "natural frequency [Hz]", "damped frequency [Hz]",
                "damping ratio [1]"], rows

    def summary(self) -> dict:
        """Machine-readable summary (JSON-friendly)."""
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "about": self.about,
            "speed_m_s": self.speed,
            "outputs": [],
            "units": dict(self.units),
            "undamped_frequencies_hz": self.frequencies_hz.tolist(),
            "natural_frequencies_hz": self.natural_frequencies_hz.tolist(),
            "damped_frequencies_hz": self.damped_frequencies_hz.tolist(),
            "damping_ratios": self.damping_ratios.tolist(),
            "real_eigenvalues_1_s": self.real_eigenvalues.tolist(),
            "static_tyre_loads_n": dict(self.static_tyre_loads),
            "dof_names": list(self.dof_names),
            "shapes": {d: self.shapes[i].tolist() for i, d in enumerate(self.dof_names)},
        }

    def plot(self, outputs=None, ax=None):
        """Undamped mode shapes, one bar panel per mode; returns the Figure (``outputs`` is
        accepted for the protocol and must be None)."""
        from ridelab.plot.modes import plot_modes

        check_output_names(self, outputs)
        return plot_modes(self, ax=ax)


@dataclass(frozen=True, eq=False)
class FrequencyResponse(Result):
    """Complex frequency-response functions from each road input to named outputs.

    Attributes
    ----------
    f : ndarray, shape (n_f,)
        Frequencies, Hz.
    H : ndarray, shape (n_f, n_out, n_in)
        FRFs, output unit per metre of road elevation.
    outputs : tuple of str
        Output names.
    inputs : tuple of str
        Road-input names (the road under each wheel, no delay applied).
    units : mapping of str to str
        Unit of each output.
    model_name : str
    """

    f: np.ndarray
    H: np.ndarray
    outputs: tuple[str, ...]
    inputs: tuple[str, ...]
    units: Mapping[str, str] = field(default_factory=dict)
    model_name: str = ""
    analysis: ClassVar[str] = "frequency_response"

    def __post_init__(self) -> None:
        object.__setattr__(self, "f", frozen_array(self.f))
        object.__setattr__(self, "H", frozen_array(self.H, complex))
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))

    def __getitem__(self, output: str) -> np.ndarray:
        """FRF of one output, shape (n_f, n_in)."""
        if output not in self.outputs:
            raise UnknownOutputError(
                f"output {output!r} not in this result (outputs: {', '.join(self.outputs)})"
            )
        return self.H[:, self.outputs.index(output), :]

    def to_xarray(self):
        """One complex variable per output over (``f``, ``input``), units ``<unit>/m``."""
        import xarray as xr

        return xr.Dataset(
            {
                o: (("f", "input"), self.H[:, i, :], {"units": f"{self.units.get(o, '')}/m"})
                for i, o in enumerate(self.outputs)
            },
            coords={"f": ("f", self.f, {"units": "Hz"}), "input": list(self.inputs)},
            attrs={"model": self.model_name},
        )

    def to_dataframe(self):
        """Magnitude and phase of every FRF, one row per frequency (from :meth:`to_xarray`)."""
        import pandas as pd

        ds = self.to_xarray()
        cols = {"f [Hz]": self.f}
        for o in self.outputs:
            unit = ds[o].attrs["units"]
            for r in self.inputs:
                h = ds[o].sel(input=r).values
                cols[f"|H| {o}/{r} [{unit}]"] = np.abs(h)
                cols[f"phase {o}/{r} [deg]"] = np.degrees(np.angle(h))
        return pd.DataFrame(cols)

    def _repr_items(self) -> list[str]:
        return [repr(self.model_name), f"{len(self.outputs)} outputs × {len(self.inputs)} inputs",
                f"{self.f.size} frequencies {_rounded(self.f[0])}–{_rounded(self.f[-1])} Hz"]

    def _html_table(self) -> tuple[list[str], list[list[str]]]:
        mag = np.abs(self.H)
        rows = []
        for i, o in enumerate(self.outputs):
            for j, r in enumerate(self.inputs):
                k = int(np.argmax(mag[:, i, j]))
                rows.append([o, r, f"{self.units.get(o, '')}/m", _rounded(mag[k, i, j]),
                             _rounded(self.f[k])])
        return ["output", "input", "unit", "peak |H|", "at [Hz]"], rows

    def summary(self) -> dict:
        """Peak magnitude and its frequency per output and input."""
        mag = np.abs(self.H)
        peak = {}
        for i, o in enumerate(self.outputs):
            peak[o] = {
                r: {"magnitude": float(mag[:, i, j].max()),
                    "frequency_hz": float(self.f[int(np.argmax(mag[:, i, j]))])}  # fmt: skip
                for j, r in enumerate(self.inputs)
            }
        return {
            "analysis": self.analysis,
            "model": self.model_name,
            "outputs": list(self.outputs),
            "units": {o: f"{u}/m" for o, u in self.units.items()},
            "inputs": list(self.inputs),
            "f_range_hz": [float(self.f[0]), float(self.f[-1])],
            "peak": peak,
        }

    def plot(self, outputs=None, ax=None):
        """Log-log plot of ``|H|`` per output and input; returns the figure."""
        from ridelab.plot.frf import plot_frf

        return plot_frf(self, outputs=check_output_names(self, outputs), ax=ax)
