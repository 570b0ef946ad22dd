"""
ISO 2631-1 comfort of a time history
====================================

The seed-000 half car (linear springs) on a synthesized ISO 8608 class C road at 20 m/s for
60 s: the vertical body acceleration above the front axle is weighted with ISO 2631-1 Wk and
reduced to a_w, VDV, MTVV, crest factor and the Annex C comfort category. The frequency-domain
a_w of the same car (PEM, exact analog weighting) is the check.
"""

import matplotlib.pyplot as plt
import numpy as np

import ridelab as rl
from ridelab import comfort

car = rl.preset("seed000-calibrated-half-car")
road = rl.road.iso8608("C")
prof = rl.road.synthesize(road, length=1300.0, dx=0.05, seed=4)  # m
sim = rl.simulate(car, prof, speed=20.0, duration=60.0, dt=1e-3)

fs = 1.0 / sim.dt  # Hz
keep = sim.t >= 5.0  # discard the start transient, s
acc = sim.outputs["body_acc_front"][keep]  # m/s²
weighted = comfort.apply_weighting(acc, fs, "Wk")

a_w = comfort.weighted_rms(acc, fs)
print(f"unweighted RMS        {comfort.rms(acc):.3f} m/s²")
print(f"a_w (Wk)              {a_w:.3f} m/s²  -> {comfort.comfort_category(a_w)}")
print(f"VDV (Wk)              {comfort.vdv(acc, fs):.3f} m/s^1.75")
print(f"MTVV (Wk, 1 s)        {comfort.mtvv(acc, fs):.3f} m/s²")
print(f"crest factor (Wk)     {comfort.crest_factor(acc, fs):.2f}")

pem = rl.random_response(car, road, speed=20.0, f=np.geomspace(0.05, 80.0, 3000))
print(f"a_w from the PSD (PEM) {pem.weighted_rms['body_acc_front']:.3f} m/s²")

# %%
# The weighting and a few seconds of the signal before and after it.
f = np.geomspace(0.1, 100.0, 500)
fig, axes = plt.subplots(2, 1, figsize=(7, 6))
axes[0].semilogx(f, comfort.weighting("Wk").magnitude(f), label="Wk (ISO 2631-1 Annex A)")
axes[0].semilogx(f, comfort.asymptotic_wk(f), "--", label="asymptotic form (seed 000 eq. 29)")
axes[0].set_xlabel("frequency f [Hz]")
axes[0].set_ylabel("|W| [-]")
axes[0].legend(fontsize=8)
t = sim.t[keep] - sim.t[keep][0]
window = t < 5.0
axes[1].plot(t[window], acc[window], lw=0.7, label="body_acc_front")
axes[1].plot(t[window], weighted[window], lw=0.9, label="Wk-weighted")
axes[1].set_xlabel("time t [s]")
axes[1].set_ylabel("acceleration [m/s²]")
axes[1].legend(fontsize=8)
for ax in axes:
    ax.grid(True, which="both", alpha=0.3)
fig.tight_layout()
