"""
LQR active suspension of a quarter car: passive against active body acceleration
================================================================================

An ideal force actuator across the suspension of the Hyundai Elantra quarter car
(``elantra-quarter-car``, seed 004), an LQR gain that weighs the body acceleration, the
suspension stroke and the dynamic tyre load, and the closed loop analysed like any model:
its body-acceleration PSD by the pseudo-excitation method on an ISO 8608 class C road at
20 m/s, beside the passive car's.

The gain acts on road-invariant coordinates (the body and wheel heights above the road, and
the absolute velocities), so a hill leaves no persistent actuator force; see
:doc:`/control` for the equations.
"""

import matplotlib.pyplot as plt
import numpy as np

import ridelab as rl

passive = rl.preset("elantra-quarter-car")
car = passive.with_actuator("actuator", across="suspension")
ctrl = rl.control.lqr(
    car,
    speed=20.0,  # m/s
    weights={"body_acc": 1.0, "sws": 1e4, "dtl": 1e-5},  # 1/(m/s²)², 1/m², 1/N²
    force_weights={"actuator": 1e-7},  # 1/N²
)
print(ctrl.summary())
active = ctrl.apply(car)  # the closed loop: a VehicleModel like any other

road = rl.road.iso8608("C")
f = np.geomspace(0.1, 60.0, 1500)  # Hz
outputs = ["body_acc", "sws", "dtl"]
res_p = rl.random_response(passive, road, speed=20.0, f=f, outputs=outputs)
res_a = rl.random_response(active, road, speed=20.0, f=f, outputs=[*outputs, "actuator_force"])

print(f"{'output':10s} {'unit':7s} {'passive rms':>12s} {'active rms':>11s} {'ratio':>6s}")
for name in outputs:
    p, a = res_p.rms[name], res_a.rms[name]
    print(f"{name:10s} {res_p.units[name]:7s} {p:12.4g} {a:11.4g} {a / p:6.3f}")
print(f"actuator force rms: {res_a.rms['actuator_force']:.4g} N")

# %%
# The body-acceleration PSDs: the controller takes the body resonance (about 1.2 Hz) down
# and leaves the wheel hop (about 10 Hz) near the passive level, at the same stroke.
fig, ax = plt.subplots(figsize=(7, 4))
for res, label in ((res_p, "passive"), (res_a, "active (LQR)")):
    ax.loglog(f, res.psd["body_acc"], label=f"{label}: rms {res.rms['body_acc']:.3g} m/s²")
ax.set_xlabel("frequency f [Hz]")
ax.set_ylabel("body acceleration PSD [(m/s²)²/Hz]")
ax.set_title("Elantra quarter car, ISO 8608 class C road at 20 m/s", fontsize=10)
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
