"""
Bump response of the 9-DOF half vehicle with HNES
=================================================

Seed 003's half vehicle with driver seat and hysteretic nonlinear energy sinks
(``hnes-half-vehicle``: 7 DOFs plus the two Bouc–Wen states) drives at 20 m/s over a (1 − cos)
bump 0.11 m high and 5 m long; the rear axle meets it a wheelbase later. Compiled RK4, 1 ms.
"""

import matplotlib.pyplot as plt

import ridelab as rl

car = rl.preset("hnes-half-vehicle")
bump = rl.road.bump(0.11, start=5.0, length=5.0)  # m: height, start and length along the road
sim = rl.simulate(car, bump, speed=20.0, duration=4.0, dt=1e-3)

names = ["body_acc_seat", "body_acc_cg", "pitch_acc", "sws_front", "dtl_front"]
for name in names:
    y = sim.outputs[name]
    print(f"{name:14s} peak |y| = {abs(y).max():8.4g} {sim.units[name]}")

# %%
# Time histories, with the road under each wheel on top.
fig, axes = plt.subplots(len(names) + 1, 1, figsize=(7, 9), sharex=True)
for j, road_name in enumerate(sim.road_names):
    axes[0].plot(sim.t, sim.road[:, j], label=f"road under {road_name} wheel")
axes[0].set_ylabel("road\n[m]")
axes[0].legend(fontsize=7)
for ax, name in zip(axes[1:], names, strict=True):
    ax.plot(sim.t, sim.outputs[name], lw=0.9)
    ax.set_ylabel(f"{name}\n[{sim.units[name]}]", fontsize=8)
for ax in axes:
    ax.grid(True, alpha=0.3)
axes[-1].set_xlabel("time t [s]")
fig.tight_layout()

# %%
# The same run's metrics: RMS, ranges, ISO 2631-1 weighted values and seed 003's indices.
metrics = sim.metrics()
seat = metrics["body_acc_seat"]
print(
    f"seat: a_w(Wk) = {seat['weighted_rms_wk']:.3f} m/s², VDV = {seat['vdv_wk']:.3f} m/s^1.75, "
    f"ride-comfort index = {seat['ride_comfort_index']:.4f}"
)
print(f"front dynamic-load ratio = {metrics['dtl_front']['dynamic_load_ratio']:.4f}")
