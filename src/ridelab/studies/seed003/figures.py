"""The seed-003 figures, each with the paper's printed values drawn on it (black: the paper;
coloured: ridelab)."""

from __future__ import annotations

import numpy as np

from ridelab.model import assemble
from ridelab.model.presets import preset
from ridelab.studies.seed003.study import M2_DEFAULT, PAPER, Seed003Study

__all__ = ["figure_bump", "figure_random", "figure_sdof"]


def figure_sdof(study: Seed003Study):
    """Fig 3: x1 and x2 after the impulse v0, with the paper's printed maxima (text of
    section 3.1) as dashed levels."""
    from ridelab.plot.studies import figure_histories, paper_levels

    panels = {f"v0 = {v0:g} m/s": {"ridelab x1 (primary mass)": study.sdof[(M2_DEFAULT, v0)]["x1"],
                                   "ridelab x2 (HNES mass)": study.sdof[(M2_DEFAULT, v0)]["x2"]}
              for v0 in (0.35, 2.0)}  # fmt: skip
    fig = figure_histories(study.sdof[(M2_DEFAULT, 0.35)]["t"], panels,
                           ylabels={k: "displacement [m]" for k in panels},
                           title=f"primary system with HNES, m2 = {M2_DEFAULT:g} kg (inferred)")
    for ax, v0 in zip(fig.axes, (0.35, 2.0), strict=True):
        paper_levels(ax, PAPER["sdof"][v0], label="paper: max x1, x2 (text, Fig 3)")
        ax.legend(fontsize=7, loc="upper right")
    return fig


def figure_bump(study: Seed003Study, v: float):
    """Figs 5–6 at speed ``v`` (m/s): displacements, velocities and accelerations of driver,
    chassis and pitch over the bump, with the paper's Fig 5–6 readings as diamonds placed at
    the times of ridelab's extremes."""
    from ridelab.plot.studies import figure_histories, paper_points

    sim = study.bump_sims[v]
    model = preset("hnes-half-vehicle")
    q0 = dict(zip(model.dof_names, assemble(model, speed=v).equilibrium.q, strict=True))
    keep = sim.t <= study.settings["bump_duration"] + 1e-12
    t = sim.t[keep]
    series = {
        "driver": (sim.state("driver.z") - q0["driver.z"])[keep],
        "chassis": sim["body_disp_cg"][keep], "pitch": sim["pitch"][keep],
        "chassis velocity": sim.state("body.z_dot")[keep],
    }  # fmt: skip
    fig = figure_histories(t, {
        "displacements": {"ridelab driver U5 [m]": series["driver"],
                          "ridelab chassis U4 [m]": series["chassis"],
                          "ridelab pitch U3 [rad]": series["pitch"]},
        "velocities": {"ridelab driver V5 [m/s]": sim.state("driver.z_dot")[keep],
                       "ridelab chassis V4 [m/s]": series["chassis velocity"],
                       "ridelab pitch V3 [rad/s]": sim.state("body.theta_dot")[keep]},
        "accelerations": {"ridelab driver A5 [m/s²]": sim["body_acc_seat"][keep],
                          "ridelab chassis A4 [m/s²]": sim["body_acc_cg"][keep],
                          "ridelab pitch A3 [rad/s²]": sim["pitch_acc"][keep]}},
        ylabels={"displacements": "displacement [m], pitch [rad]",
                 "velocities": "velocity [m/s], pitch rate [rad/s]",
                 "accelerations": "acceleration [m/s², rad/s²]"},
        title=f"HNES vehicle over the bump at {v:g} m/s")  # fmt: skip
    printed = PAPER["bump"][v]
    for ax, in_panel in ((fig.axes[0], lambda q: "velocity" not in q),
                         (fig.axes[1], lambda q: "velocity" in q)):  # fmt: skip
        xs, ys = [], []
        for q, value in printed.items():
            if not in_panel(q):
                continue
            name, kind = q.rsplit(" ", 1)  # "chassis max" -> ("chassis", "max")
            y = series[name]
            xs.append(t[int(np.argmax(y)) if kind == "max" else int(np.argmin(y))])
            ys.append(value)
        paper_points(ax, xs, ys, label="paper: Figs 5–6 extremes (at ridelab's times)")
        ax.legend(fontsize=7, loc="upper right")
    return fig


def figure_random(study: Seed003Study, v: float):
    """Figs 7–9 at speed ``v`` (m/s), first realization: chassis displacement and pitch,
    chassis acceleration and the road under each wheel; the paper's Table 3 peaks (1.1256
    m/s) or its 0.51 m chassis maximum (20 m/s) as dashed ± levels."""
    from ridelab.plot.studies import figure_histories, paper_levels

    sim = study.random_sims[v]
    fig = figure_histories(sim.t, {
        "chassis U4 and pitch U3": {"ridelab U4 [m]": sim["body_disp_cg"],
                                    "ridelab U3 [rad]": sim["pitch"]},
        "chassis acceleration A4": {"ridelab A4 [m/s²]": sim["body_acc_cg"]},
        "road under each wheel": {"front q1 [m]": sim.road[:, 0], "rear q2 [m]": sim.road[:, 1]}},
        ylabels={"chassis U4 and pitch U3": "displacement [m], pitch [rad]",
                 "chassis acceleration A4": "acceleration [m/s²]",
                 "road under each wheel": "elevation [m]"},
        title=f"HNES vehicle on the random road at {v:g} m/s")  # fmt: skip
    t3 = PAPER["table3"]["HNES random"]
    if v == 1.1256:
        paper_levels(fig.axes[0], [t3["U4"], -t3["U4"]], label="paper: Table 3 peak U4 (±)")
        paper_levels(fig.axes[1], [t3["A4"], -t3["A4"]], label="paper: Table 3 peak A4 (±)")
    else:
        paper_levels(fig.axes[0], [PAPER["random max chassis 20 m/s"]],
                     label="paper: chassis maximum at 20 m/s (text)")
    for ax in fig.axes[:2]:
        ax.legend(fontsize=7, loc="upper right")
    return fig
