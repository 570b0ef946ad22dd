"""
ISO 8608 road synthesis and its Welch PSD
=========================================

A class C road (:math:`G_d(n_0) = 256 \\cdot 10^{-6}` m³ at :math:`n_0 = 0.1` cycles/m,
waviness 2, band 0.011–2.83 cycles/m) synthesized by the seeded inverse FFT, and its PSD
estimated with ``scipy.signal.welch`` against the target.
"""

import matplotlib.pyplot as plt
import numpy as np
from scipy.signal import welch

import ridelab as rl

road = rl.road.iso8608("C")
prof = rl.road.synthesize(road, length=4096.0, dx=0.05, seed=1)  # m, m
z = prof.z[:-1]  # one period (the profile is periodic)
print(f"profile: {z.size} samples, dx = {prof.x[1] - prof.x[0]:g} m, length {prof.x[-1]:g} m")
print(f"variance: synthesized {np.var(z):.6e} m², target ∫Gd dn = {road.variance():.6e} m²")
print(f"RMS elevation: {np.std(z) * 1e3:.2f} mm")

# %%
# Welch estimate (Hann, 512 m segments) against the target PSD.
n, gd = welch(z, fs=1.0 / 0.05, nperseg=int(512.0 / 0.05))
band = (n >= road.n_min) & (n <= road.n_max)
fig, axes = plt.subplots(2, 1, figsize=(7, 6.5))
axes[0].plot(prof.x[: int(200 / 0.05)], 1e3 * z[: int(200 / 0.05)], lw=0.7)
axes[0].set_xlabel("distance x [m]")
axes[0].set_ylabel("elevation z [mm]")
axes[0].set_title("first 200 m of the profile")
axes[1].loglog(n[band], gd[band], lw=0.8, label="Welch estimate of the profile")
axes[1].loglog(n[band], road.psd(n[band]), "k--", label="target Gd(n), ISO 8608 class C")
axes[1].set_xlabel("spatial frequency n [cycles/m]")
axes[1].set_ylabel("PSD Gd [m³]")
axes[1].legend(fontsize=8)
for ax in axes:
    ax.grid(True, which="both", alpha=0.3)
fig.tight_layout()

# %%
# The estimate scatters around the target; averaged over octave bands it is within a few
# per cent (the variance of one period is exact by construction).
edges = road.n_min * 2.0 ** np.arange(0, 8)
dn = n[1] - n[0]
for lo, hi in zip(edges[:-1], edges[1:], strict=True):
    sel = (n >= lo) & (n < hi)
    ratio = np.sum(gd[sel]) * dn / road.integral(lo, hi)
    print(f"octave {lo:6.3f}-{hi:6.3f} cycles/m: estimate / target = {ratio:.3f}")
