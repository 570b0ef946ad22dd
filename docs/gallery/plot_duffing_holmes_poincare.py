"""
Period doubling to chaos: bifurcation diagram and Poincaré section
==================================================================

The Duffing–Holmes oscillator :math:`\\ddot x + 0.3\\,\\dot x - x + x^3 = \\gamma\\cos 1.2t`
(a 1 kg mass, x in m, t in s, :math:`\\gamma` in N) built from elements by
``ridelab.model.builders.forced_oscillator`` and driven by a harmonic force at the mass.

- :func:`ridelab.sweep_response` over the force amplitude :math:`\\gamma`, with the state carried
  from one amplitude to the next, gives the **bifurcation diagram**: the stroboscopic (Poincaré)
  points :math:`x(kT)` of each steady state, coloured by the regime found — period-k from the
  section, chaotic from a positive largest Lyapunov exponent.
- :func:`ridelab.periodic_response` at one amplitude gives the **Poincaré section** of the
  chaotic attractor and its largest Lyapunov exponent with a confidence interval.
"""

# %%
# Bifurcation diagram
# -------------------
import matplotlib.pyplot as plt
import numpy as np

import ridelab as rl
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.options import PeriodicOptions

osc = forced_oscillator("duffing-holmes", mass=1.0, k1=-1.0, k3=1.0, c=0.3)
f = 1.2 / (2 * np.pi)  # forcing frequency, Hz (ω = 1.2 rad/s)
force = rl.HarmonicForce(at("mass"), 0.2, np.pi / 2)  # γ cos ωt: a sine of phase π/2
gamma = np.linspace(0.20, 0.38, 73)  # N

sw = rl.sweep_response(osc, "excitation.amplitude", gamma, frequency_hz=f, excitation=force,
                       initial_state={"mass.z": 1.0}, outputs=["disp"],
                       options=PeriodicOptions(transient_periods=200,
                                               record_periods=48))  # fmt: skip
fw = sw.forward
for i, (g, r) in enumerate(zip(fw.values, fw.regime, strict=True)):
    if i == 0 or r != fw.regime[i - 1]:
        print(f"from γ = {g:.4f} N: {r}")

fig, ax = plt.subplots(figsize=(7.5, 3.8), layout="constrained")
sw.plot(["mass.z"], ax=[ax], kind="bifurcation")
ax.set_xlabel("force amplitude γ [N]")
ax.set_ylabel("x(kT) [m]")
ax.set_title("forward sweep in γ, ω = 1.2 rad/s", fontsize=9)

# %%
# Near the accumulation point of the period doublings (γ ≈ 0.29 N) the section no longer
# repeats within 16 periods while the Lyapunov exponent is still zero within its interval: the
# classification reports such values as quasi-periodic. Above it the exponent is positive
# (chaotic) except in periodic windows such as the period-5 window near γ = 0.35 N.
#
# Poincaré section of the chaotic attractor
# -----------------------------------------
pr = rl.periodic_response(osc, f, excitation=rl.HarmonicForce(at("mass"), 0.32, np.pi / 2),
                          initial_state={"mass.z": 1.0},
                          options=PeriodicOptions(transient_periods=100, record_periods=1500,
                                                  samples_per_period=40),
                          outputs=["disp"])  # fmt: skip
lo, hi = pr.lle_ci
print(f"γ = 0.32 N: {pr.regime}; largest Lyapunov exponent {pr.lle:.4f} 1/s "
      f"(95 % interval {lo:.4f} … {hi:.4f} 1/s), {pr.lle * pr.period_s:.3f} per period; "
      f"line fraction of the spectrum {pr.line_fraction:.2f}")  # fmt: skip

fig, (a0, a1) = plt.subplots(1, 2, figsize=(9.5, 3.8), layout="constrained")
n_last = 3 * 40  # the last three periods of the recorded trajectory
a0.plot(pr["mass.z"][-n_last:], pr["mass.z_dot"][-n_last:], lw=0.6, color="0.6",
        label="trajectory, last 3 periods")  # fmt: skip
a0.plot(pr.section("mass.z"), pr.section("mass.z_dot"), ".", ms=1.5, color="C3",
        label=f"Poincaré section ({pr.poincare.shape[0]} periods)")  # fmt: skip
a0.set_xlabel(f"x [{pr.units['mass.z']}]")
a0.set_ylabel(f"ẋ [{pr.units['mass.z_dot']}]")
a0.legend(fontsize=7, loc="upper left")
a0.grid(True, alpha=0.3)
fs, amp = pr.spectrum("mass.z", window="hann")
a1.semilogy(fs[1:], amp[1:], lw=0.7)
a1.axvline(f, color="0.6", ls="--", lw=0.7)
a1.set_xlim(0, 6 * f)
a1.set_ylim(1e-8, None)
a1.set_xlabel("frequency [Hz]")
a1.set_ylabel(f"amplitude of x [{pr.units['mass.z']}]")
a1.set_title("broadband spectrum (forcing frequency dashed)", fontsize=9)
a1.grid(True, alpha=0.3)
fig.suptitle(f"Duffing–Holmes at γ = 0.32 N: {pr.regime}, LLE = {pr.lle:.3f} 1/s", fontsize=9)
