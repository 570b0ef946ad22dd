"""A forward/backward time-domain frequency sweep with the compiled kernel (the oracle of the
harmonic-balance tests and the baseline of its benchmark).

For each frequency: ``transient`` periods then ``recorded`` periods of RK4 (``steps`` per
period, the forcing clock restarted every period, :meth:`ridelab.kernels.Kernel.periodic`),
the final state carried to the next frequency. It has the interface ``Branch.plot(overlay=)``
reads (``.forward`` / ``.backward`` with ``.values``, ``.equivalent_rms``, ``.harmonics``).
Harmonic amplitudes are the DFT bins at multiples of the forcing frequency over the recorded
window; ``spread`` is the largest peak-to-peak of the recorded Poincaré sections over each
state's amplitude (≈ 0 for a period-1 response).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ridelab.nonlinear.forcing import period_samples


@dataclass
class SweepDirection:
    values: np.ndarray
    equivalent_rms: dict
    harmonics: dict
    mean: dict
    sections: np.ndarray
    spread: np.ndarray
    final_states: np.ndarray


@dataclass
class KernelSweep:
    forward: SweepDirection | None
    backward: SweepDirection | None


def _one_direction(system, excitation, values, *, transient, recorded, steps, harmonics,
                   x0, outputs):  # fmt: skip
    kern = system.kernel
    names = list(system.state_names) + list(system.outputs(outputs))
    n_x = system.n_x
    x = np.array(x0, float)
    amp = {n: np.empty((values.size, harmonics + 1)) for n in names}
    secs = np.empty((values.size, recorded, n_x))
    finals = np.empty((values.size, n_x))
    spread = np.empty(values.size)
    for i, f in enumerate(values):
        R, RD, L = period_samples(system, excitation, f, steps)
        st, _, P, X, Y, _, x = kern.periodic(
            x, transient + recorded, steps, 1.0 / f, R, RD, L, record_from=transient,
            outputs=outputs,
        )  # fmt: skip
        assert st == 0, f"the sweep diverged at {f} Hz"
        sig = np.concatenate([X, Y.T], axis=1)
        F = np.fft.rfft(sig, axis=0) / sig.shape[0]
        bins = recorded * np.arange(harmonics + 1)
        A = 2 * np.abs(F[bins])
        A[0] = F[0].real
        for j, n in enumerate(names):
            amp[n][i] = A[:, j]
        secs[i] = P
        finals[i] = x
        osc = np.sqrt(np.sum(A[1:, :n_x] ** 2, axis=0))
        spread[i] = float(np.max(np.ptp(P, axis=0) / np.maximum(osc, 1e-12)))
    return SweepDirection(
        values=values,
        equivalent_rms={n: np.sqrt(np.sum(a[:, 1:] ** 2, axis=1)) for n, a in amp.items()},
        harmonics=amp,
        mean={n: a[:, 0] for n, a in amp.items()},
        sections=secs,
        spread=spread,
        final_states=finals,
    )


def kernel_sweep(system, excitation, values, *, direction="both", transient=300, recorded=100,
                 steps=200, harmonics=16, x0=None, outputs=None):  # fmt: skip
    """Forward (increasing) and backward sweeps over ``values`` (Hz)."""
    values = np.sort(np.asarray(values, float))
    x0 = system.x_static if x0 is None else x0
    kw = dict(transient=transient, recorded=recorded, steps=steps, harmonics=harmonics,
              outputs=outputs)  # fmt: skip
    fw = bw = None
    if direction in ("both", "forward"):
        fw = _one_direction(system, excitation, values, x0=x0, **kw)
    if direction in ("both", "backward"):
        bw = _one_direction(system, excitation, values[::-1], x0=x0, **kw)
    return KernelSweep(fw, bw)


def load():
    """This module, for test folders that do not have it on their path."""
    return kernel_sweep
