"""
Seed 002: frequency sweep over the harmonic-balance branch
==========================================================

Seed 002's quarter car (``bifurcation-quarter-car``: cubic spring, a damper with a negative
linear and a positive cubic part, cubic tyre) on a 0.2 m harmonic road from 2 to 16 Hz,
computed two independent ways:

- **time domain** — :func:`ridelab.sweep_response` integrates the steady state at each
  frequency from the final state of the previous one, upwards (forward) and downwards
  (backward), and classifies each motion from its Poincaré section and Lyapunov exponent;
- **harmonic balance** — :func:`ridelab.continuation` follows the periodic orbit (16
  harmonics) by pseudo-arclength continuation, with its Floquet stability and the
  bifurcations located on the branch.

Drawn together (``br.plot(..., overlay=sw)``) they explain each other: below the
Neimark–Sacker point the periodic orbit is unstable and the sweep is quasi-periodic, and the
jump of the sweep near 3.1 Hz is where the branch folds back and forward again.
"""

# %%
# The harmonic-balance branch
# ---------------------------
import matplotlib.pyplot as plt
import numpy as np

import ridelab as rl

car = rl.preset("bifurcation-quarter-car")
br = rl.continuation(car, "excitation.frequency_hz", 2.0, 16.0, amplitude=0.2, harmonics=16)
print(f"{len(br)} orbits, {br.stable.sum()} stable; termination: {br.termination}")
for b in br.bifurcations:
    print(f"{b.kind:15s} at {b.value:.4f} Hz, critical multiplier {b.critical:.3f}")

# %%
# The time-domain sweep, both directions
# --------------------------------------
# 141 frequencies 0.1 Hz apart; the state is carried from one frequency to the next.
sw = rl.sweep_response(car, "excitation.frequency_hz", np.linspace(2.0, 16.0, 141),
                       amplitude=0.2, direction="both", outputs=["body_disp"])  # fmt: skip
for b in sw.branches:
    qp = b.values[[r == "quasi-periodic" for r in b.regime]]
    p1 = b.values[[r == "period-1" for r in b.regime]]
    print(f"{b.direction}: quasi-periodic {qp.min():.1f}–{qp.max():.1f} Hz, "
          f"period-1 {p1.min():.1f}–{p1.max():.1f} Hz")  # fmt: skip
for j in sw.jumps:
    if j.quantity == "body.z":
        print(
            f"{j.direction} sweep: the {j.measure} of body.z jumps from {j.before:.4f} m to "
            f"{j.after:.4f} m between {j.value_before:.1f} and {j.value_after:.1f} Hz"
        )
print("hysteresis intervals (Hz):", sw.hysteresis)
folds = sorted(br.folds())
print(f"the folds enclose a hysteresis loop {1e3 * (folds[1] - folds[0]):.1f} mHz wide, "
      "inside one 0.1 Hz step")  # fmt: skip

# %%
# Branch and sweeps in one figure
# -------------------------------
# Solid: stable orbits; dashed: unstable; open markers: the bifurcations; triangles: the
# sweeps' steady states. The mean of the body displacement (from the zero-deflection
# reference, gravity included) shows the jump, its equivalent rms (seed 002 eq. 10) the size
# of the motion.
fig, axes = plt.subplots(2, 1, figsize=(7.5, 6.4), layout="constrained")
br.plot(["body.z"], ax=[axes[0]], overlay=sw, quantity="mean")
br.plot(["body.z"], ax=[axes[1]], overlay=sw)
axes[0].set_ylabel("mean of body.z [m]")
axes[1].set_ylabel("equivalent rms of body.z [m]")
for ax in axes:
    ax.set_xlabel("forcing frequency f [Hz]")

# %%
# Zoom on the quasi-periodic edge and the folds
# ---------------------------------------------
fig, ax = plt.subplots(figsize=(7.5, 3.4), layout="constrained")
br.plot(["body.z"], ax=[ax], overlay=sw, quantity="mean")
ax.set_xlim(2.4, 3.6)
ax.set_xlabel("forcing frequency f [Hz]")
ax.set_ylabel("mean of body.z [m]")
for b in br.bifurcations:
    ax.axvline(b.value, color="0.7", lw=0.6, zorder=0)
