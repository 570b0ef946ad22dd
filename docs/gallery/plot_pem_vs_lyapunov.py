"""
Random response of the seed-000 half car: PEM against Lyapunov
==============================================================

The calibrated half car of seed 000 (``seed000-calibrated-half-car``, linear springs) at
20 m/s. The rear wheel sees the front track delayed by the wheelbase over the speed.

- The **pseudo-excitation method** (PEM) integrates the output PSDs over a frequency grid; the
  wheelbase delay is an exact phase :math:`e^{-i\\omega\\tau}`.
- The **Lyapunov** path replaces the road by a first-order shaping filter driven by white noise
  and the delay by a Padé cascade, then solves for the stationary covariance.

On a road whose PSD is exactly the shaping filter's (``rl.spectral.filtered_iso8608``) the two
must agree to the accuracy of the frequency integral and of the Padé approximant.
"""

import matplotlib.pyplot as plt
import numpy as np

import ridelab as rl

car = rl.preset("seed000-calibrated-half-car")
road = rl.spectral.filtered_iso8608(5.07e-4, n_cut=0.01)  # Gd(n0) in m³, roll-off in cycles/m
outputs = ["body_acc_front", "body_acc_rear", "pitch_acc", "sws_front", "sws_rear"]
f = np.concatenate([[0.0], np.geomspace(1e-3, 1e4, 20000)])  # Hz, wide: PEM integrates over it

pem = rl.random_response(car, road, speed=20.0, f=f, outputs=outputs)
lyap = rl.random_response(car, road, speed=20.0, f=f, outputs=outputs, method="lyapunov")

print(f"{'output':16s} {'unit':7s} {'PEM rms':>12s} {'Lyapunov rms':>13s} {'rel. diff':>10s}")
for name in outputs:
    a, b = pem.rms[name], lyap.rms[name]
    print(f"{name:16s} {pem.units[name]:7s} {a:12.5g} {b:13.5g} {a / b - 1:10.2e}")
print("Padé sections of the wheelbase delay:", lyap.info["pade_sections"])

# %%
# The PSDs: PEM (exact delay) and the Lyapunov system (Padé delay) on the same grid.
band = (f > 0.1) & (f < 30.0)
fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
for ax, name in zip(axes, ["body_acc_front", "body_acc_rear"], strict=True):
    ax.loglog(f[band], pem.psd[name][band], label="PEM (exact delay)")
    ax.loglog(f[band], lyap.psd[name][band], "--", label="Lyapunov system (Padé delay)")
    ax.set_ylabel(f"PSD {name}\n[(m/s²)²/Hz]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
axes[-1].set_xlabel("frequency f [Hz]")
fig.tight_layout()

# %%
# On an ISO 8608 road (band-limited to 0.011–2.83 cycles/m) the Lyapunov filter is an
# approximation — first-order roll-off at ``n_min``, no upper band limit — and the two differ
# by a little more:
iso = rl.road.iso8608(gd_n0=5.07e-4)
f_iso = np.linspace(0.0, 120.0, 12000)
a = rl.random_response(car, iso, speed=20.0, f=f_iso, outputs=["body_acc_front"])
b = rl.random_response(car, iso, speed=20.0, f=f_iso, outputs=["body_acc_front"], method="lyapunov")
print(
    f"ISO road, body_acc_front rms: PEM {a.rms['body_acc_front']:.4f} m/s², "
    f"Lyapunov {b.rms['body_acc_front']:.4f} m/s² "
    f"({b.rms['body_acc_front'] / a.rms['body_acc_front'] - 1:+.2%})"
)
