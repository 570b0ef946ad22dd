"""
Quarter-car modes and frequency responses
=========================================

The Hyundai Elantra 1992 quarter car of seed 004 (``elantra-quarter-car``): its two modes
(body bounce and wheel hop) and the frequency responses from the road elevation to the body
acceleration, the suspension working space and the dynamic tyre load, linearized about the
static equilibrium under gravity.
"""

import matplotlib.pyplot as plt
import numpy as np

import ridelab as rl

car = rl.preset("elantra-quarter-car")
m = rl.modes(car)
for fn, zeta in zip(m.natural_frequencies_hz, m.damping_ratios, strict=True):
    print(f"mode: natural frequency {fn:6.3f} Hz, damping ratio {zeta:5.3f}")

# %%
# Frequency responses per metre of road elevation, on a logarithmic grid (Hz).
f = np.geomspace(0.1, 50.0, 1500)
frf = rl.frequency_response(car, f, ["body_acc", "sws", "dtl"])

fig, axes = plt.subplots(3, 1, figsize=(7, 7.5), sharex=True)
labels = {
    "body_acc": "|H| body acceleration\n[(m/s²)/m]",
    "sws": "|H| suspension travel\n[m/m]",
    "dtl": "|H| dynamic tyre load\n[N/m]",
}
for ax, (name, label) in zip(axes, labels.items(), strict=True):
    ax.loglog(f, np.abs(frf[name][:, 0]))
    for fn in m.natural_frequencies_hz:
        ax.axvline(fn, color="0.6", lw=0.8, ls="--")
    ax.set_ylabel(label)
    ax.grid(True, which="both", alpha=0.3)
axes[-1].set_xlabel("frequency f [Hz]")
axes[0].set_title("elantra-quarter-car: FRFs from the road elevation (dashed: natural frequencies)")
fig.tight_layout()

# %%
# Headline numbers: the peak body-acceleration transmissibility and where it occurs.
h = np.abs(frf["body_acc"][:, 0])
print(f"peak |H_body_acc| = {h.max():.1f} (m/s²)/m at {f[h.argmax()]:.2f} Hz")
print(f"static tyre load: {m.static_tyre_loads['tyre']:.0f} N")
