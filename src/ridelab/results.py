"""Result objects shared by all analyses: frozen, labelled, exportable (DESIGN §5).

The sample axis (frequency, time) comes first in every matrix-valued array so that batched
``numpy.linalg`` works on it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ridelab.errors import ParameterError, UnknownOutputError

__all__ = ["ModesResult", "FrequencyResponse", "check_frequencies"]


def check_frequencies(f, *, name: str = "f", allow_zero: bool = True) -> np.ndarray:
    """Validate a frequency grid (Hz): 1-D, non-empty, finite, >= 0, strictly increasing."""
    arr = np.asarray(f, dtype=float)
    if arr.ndim != 1 or arr.size == 0:
        raise ParameterError(f"{name} has shape {arr.shape}: expected a non-empty 1-D array (Hz)")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} contains non-finite values: expected finite Hz")
    if arr[0] < 0 or (not allow_zero and arr[0] == 0):
        rule = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"{name}[0] = {arr[0]!r}: frequencies must be {rule} Hz")
    if arr.size > 1 and np.any(np.diff(arr) <= 0):
        i = int(np.argmax(np.diff(arr) <= 0))
        raise ParameterError(
            f"{name} is not strictly increasing ({name}[{i}] = {arr[i]!r}, "
            f"{name}[{i + 1}] = {arr[i + 1]!r}): sort it"
        )
    return arr


@dataclass(frozen=True)
class ModesResult:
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
    static_tyre_loads : dict of str to float
        Static contact force of each tyre at the equilibrium, N (empty about the origin).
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
    static_tyre_loads: dict[str, float] = field(default_factory=dict)

    def to_dataframe(self):
        """One row per undamped mode with its frequency and shape (pandas)."""
        import pandas as pd

        df = pd.DataFrame(self.shapes.T, columns=list(self.dof_names))
        df.insert(0, "frequency_hz", self.frequencies_hz)
        df.index.name = "mode"
        return df

    def summary(self) -> dict:
        """Machine-readable summary (JSON-friendly)."""
        return {
            "model": self.model_name,
            "about": self.about,
            "speed_m_s": self.speed,
            "undamped_frequencies_hz": self.frequencies_hz.tolist(),
            "natural_frequencies_hz": self.natural_frequencies_hz.tolist(),
            "damped_frequencies_hz": self.damped_frequencies_hz.tolist(),
            "damping_ratios": self.damping_ratios.tolist(),
            "real_eigenvalues_1_s": self.real_eigenvalues.tolist(),
            "static_tyre_loads_n": dict(self.static_tyre_loads),
            "dof_names": list(self.dof_names),
            "shapes": {d: self.shapes[i].tolist() for i, d in enumerate(self.dof_names)},
        }


@dataclass(frozen=True)
class FrequencyResponse:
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
    units : dict of str to str
        Unit of each output.
    """

    f: np.ndarray
    H: np.ndarray
    outputs: tuple[str, ...]
    inputs: tuple[str, ...]
    units: dict[str, str] = field(default_factory=dict)
    model_name: str = ""

    def __getitem__(self, output: str) -> np.ndarray:
        """FRF of one output, shape (n_f, n_in)."""
        if output not in self.outputs:
            raise UnknownOutputError(
                f"output {output!r} not in this result (outputs: {', '.join(self.outputs)})"
            )
        return self.H[:, self.outputs.index(output), :]

    def to_dataframe(self):
        """Magnitude and phase of every FRF, one row per frequency (pandas)."""
        import pandas as pd

        cols = {"f_hz": self.f}
        for i, o in enumerate(self.outputs):
            for j, r in enumerate(self.inputs):
                unit = self.units.get(o, "")
                cols[f"|H| {o}/{r} [{unit}/m]"] = np.abs(self.H[:, i, j])
                cols[f"phase {o}/{r} [deg]"] = np.degrees(np.angle(self.H[:, i, j]))
        return pd.DataFrame(cols)

    def to_xarray(self):
        """The FRFs as an ``xarray.DataArray`` with dims (f, output, input)."""
        import xarray as xr

        return xr.DataArray(
            self.H,
            dims=("f", "output", "input"),
            coords={"f": self.f, "output": list(self.outputs), "input": list(self.inputs)},
            attrs={"f_units": "Hz", "model": self.model_name},
            name="H",
        )

    def plot(self, outputs=None, ax=None):
        """Log-log plot of ``|H|`` per output and input (matplotlib); returns the figure."""
        from ridelab.plot.frf import plot_frf

        return plot_frf(self, outputs=outputs, ax=ax)
