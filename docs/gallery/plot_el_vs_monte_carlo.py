"""
Equivalent linearization of a Bouc–Wen car against Monte Carlo
==============================================================

The seed-000 half car with hysteretic Bouc–Wen suspension springs (nonlinear level
:math:`\\alpha = 0.7`) on an ISO 8608 road at 20 m/s. Statistical linearization (seed 000's
iteration) gives the Gaussian equivalent-linear response in a fraction of a second; a small
Monte Carlo ensemble of the nonlinear model in the time domain (8 seeded road realizations of
60 s, compiled RK4) checks it, with 99 % confidence intervals.
"""

import warnings

import matplotlib.pyplot as plt
import numpy as np

import ridelab as rl
from ridelab.spectral.linearization import NON_GAUSSIAN_WARNING

car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
road = rl.road.iso8608(gd_n0=5.07e-4, n_min=0.01, n_max=2.0)  # m³; band in cycles/m
outputs = ["body_acc_front", "body_acc_rear", "pitch_acc", "sws_front", "sws_rear", "dtl_front"]

# %%
# ``equivalent_linearization`` measures how far each nonlinear element's law is from linear in
# its Gaussian inputs — the share of the variance of its force and internal-state rate that the
# best linear fit leaves unexplained (``el.nonlinearity``) — and warns above
# ``NON_GAUSSIAN_WARNING`` (10 %) that the Gaussian closure *may* be inaccurate. For the
# Bouc–Wen springs it is about 22 %: the hysteretic state rate
# :math:`\dot z = A\dot x - \beta|\dot x||z|^{n-1}z - \gamma\dot x|z|^n` is genuinely not
# linear. The index describes the element's law, not the error of the outputs' RMS; whether the
# closure is accurate for this car is what the Monte Carlo below decides, so the warning is
# recorded here and answered by the comparison rather than printed.
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always", RuntimeWarning)
    el = rl.equivalent_linearization(
        car, road, speed=20.0, f=np.linspace(0.0, 60.0, 3000), outputs=outputs
    )
print(f"equivalent linearization: converged={el.converged} after {el.iterations} iterations")
print(
    "non-linearity index (1 - R^2 of the linear fit to each law): "
    + ", ".join(f"{k} {v:.0%}" for k, v in el.nonlinearity.items())
    + f"; {len(caught)} warning(s) above {NON_GAUSSIAN_WARNING:.0%}, checked by the Monte Carlo"
)

mc = rl.monte_carlo(car, road, speed=20.0, n=8, duration=60.0, dt=1e-3, seed=2026, outputs=outputs)

print(
    f"{'output':15s} {'unit':6s} {'EL rms':>10s} {'MC rms':>10s} {'99 % CI':>22s} {'EL/MC-1':>8s}"
)
for name in outputs:
    lo, hi = mc.rms_ci[name]
    print(
        f"{name:15s} {mc.units[name]:6s} {el.rms[name]:10.4g} {mc.rms[name]:10.4g} "
        f"[{lo:9.4g}, {hi:9.4g}] {el.rms[name] / mc.rms[name] - 1:+8.2%}"
    )
inside = sum(mc.rms_ci[k][0] <= el.rms[k] <= mc.rms_ci[k][1] for k in outputs)
worst = max(abs(el.rms[k] / mc.rms[k] - 1) for k in outputs)
print(f"EL inside the Monte Carlo's 99 % interval for {inside} of {len(outputs)} outputs; "
      f"largest |EL/MC - 1| = {worst:.2%}: the Gaussian closure holds for this car")
assert inside == len(outputs) and worst < 0.01, "the text below no longer describes the result"

# %%
# The equivalent-linear RMS lies within half a percent of the nonlinear Monte Carlo and inside
# its 99 % confidence intervals: despite the 22 % index of the Bouc–Wen laws, the Gaussian
# closure is accurate here (the springs' linear part, :math:`\alpha = 0.7`, carries most of the
# force, and the response of the car is close to Gaussian).

# %%
# Body-acceleration PSD above the front axle: the equivalent linear system against the ensemble
# mean of the Welch estimates with its 99 % band.
name = "body_acc_front"
fig, ax = plt.subplots(figsize=(7, 4))
band = (mc.f > 0.2) & (mc.f < 30.0)
ax.fill_between(mc.f[band], *mc.psd_ci[name][band].T, color="C1", alpha=0.3, label="MC 99 % band")
ax.loglog(mc.f[band], mc.psd[name][band], color="C1", label="Monte Carlo (8 × 60 s, RK4)")
fel = el.response.f
keep = (fel > 0.2) & (fel < 30.0)
ax.loglog(fel[keep], el.response.psd[name][keep], color="C0", label="equivalent linearization")
ax.set_xlabel("frequency f [Hz]")
ax.set_ylabel("PSD body_acc_front [(m/s²)²/Hz]")
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()

# %%
# The iteration history: the relative change of the coefficients (seed 000 eq. 26) per step.
eps = [h["epsilon"] for h in el.history]
fig, ax = plt.subplots(figsize=(6, 3))
ax.semilogy(range(1, len(eps) + 1), eps, "o-")
ax.axhline(el.tol, color="0.5", ls="--", label=f"tol = {el.tol:g}")
ax.set_xlabel("iteration [-]")
ax.set_ylabel("coefficient change ε [-]")
ax.legend(fontsize=8)
ax.grid(True, which="both", alpha=0.3)
fig.tight_layout()
