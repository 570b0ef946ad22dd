"""``ridelab control``: an LQR design on a preset, and passive vs semi-active vs active.

The workflow (:func:`run_control`, shared by the command and the ``[control]`` table of
scenario files):

1. actuators across existing elements (:meth:`VehicleModel.with_actuator
   <ridelab.model.VehicleModel.with_actuator>`) and the LQR state feedback
   (:func:`ridelab.control.lqr`): ``control.json`` (gain, poles, cost, weights);
2. random response on a spectral road: the passive car and the active closed loop
   (:meth:`StateFeedback.apply <ridelab.control.StateFeedback.apply>`) by PEM, the semi-active
   clipped-optimal car (:meth:`StateFeedback.clipped <ridelab.control.StateFeedback.clipped>`,
   nonlinear) by Monte Carlo — not by the equivalent linearization, which sees the variable
   damper as its ``c_min`` damper;
3. the three over a (1-cos) bump (:func:`ridelab.simulate`);
4. ``rms.csv``, ``spectra_pem.csv``, ``semi_active_psd.csv``, ``bump.csv``, figures
   (``psd.png``, ``bump.png``, ``poles.png``), ``summary.json`` and ``report.html``
   (:class:`ridelab.studies.report.Report`).

Wire the command with ``register(app)``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any

import typer

from ridelab.cli._common import RidelabCommand, guarded, model_from_cli, output_folder
from ridelab.cli._force import Force, forcing
from ridelab.errors import ParameterError

__all__ = ["register", "control_cmd", "run_control", "parse_weights", "actuated"]

#: the cases compared, in display order
CASES = ("passive", "semi-active", "active")
#: one colour per case in every figure
COLOURS = {"passive": "tab:blue", "semi-active": "tab:orange", "active": "tab:green"}


# --- input ---------------------------------------------------------------------------------
def parse_weights(text: str, *, option: str = "--weights") -> dict[str, float]:
    """``"body_acc=1,sws=1e4"`` as ``{"body_acc": 1.0, "sws": 1e4}``.

    Parameters
    ----------
    text : str
        Comma-separated ``NAME=VALUE`` items (weights in 1/unit² of the named output).
    option : str
        The option named in the messages.

    Raises
    ------
    ParameterError
        An empty string, an item without ``=``, a name given twice, or a value that is not a
        finite number; the message names the option and the item.

    Examples
    --------
    >>> parse_weights("body_acc=1, sws=1e4")
    {'body_acc': 1.0, 'sws': 10000.0}
    """
    out: dict[str, float] = {}
    items = [item.strip() for item in str(text).split(",")]
    if not any(items):
        raise ParameterError(f"{option} {text!r}: expected NAME=VALUE,... e.g. body_acc=1,sws=1e4")
    for item in items:
        name, sep, value = item.partition("=")
        name, value = name.strip(), value.strip()
        if not sep or not name or not value:
            raise ParameterError(
                f"{option} {text!r}: item {item!r} is not NAME=VALUE (e.g. body_acc=1,sws=1e4)"
            )
        if name in out:
            raise ParameterError(f"{option} {text!r}: {name!r} is given twice; give each once")
        try:
            number = float(value)
        except ValueError:
            raise ParameterError(
                f"{option} {text!r}: {name}={value!r} is not a number (a weight, 1/unit^2)"
            ) from None
        if not math.isfinite(number):
            raise ParameterError(f"{option} {text!r}: {name}={value!r} must be finite")
        out[name] = number
    return out


def _names(values: Sequence[str] | str | None) -> list[str]:
    """``["a,b", "c"]`` (repeatable or comma-separated) as ``["a", "b", "c"]``."""
    if isinstance(values, str):
        values = [values]
    return [n.strip() for v in values or [] for n in v.split(",") if n.strip()]


def _road(spec: str):
    """``--road``: an ISO 8608 class letter, or Gd(n0) in m³; ``(road, label)``."""
    import ridelab as rl

    try:
        gd = float(spec)
    except ValueError:
        return rl.road.iso8608(spec), f"ISO 8608 class {spec}"
    return rl.road.iso8608(gd_n0=gd), f"ISO 8608 road, Gd(n0) = {gd:g} m^3"


def actuated(model, across: Sequence[str], **actuator: Any):
    """``model`` with one actuator across each element of ``across``: named ``actuator``
    when there is one (output ``actuator_force``), ``<element>_actuator`` otherwise.

    Parameters
    ----------
    model : VehicleModel
        The passive car.
    across : sequence of str
        Element names (e.g. ``["suspension"]``, ``["front_suspension", "rear_suspension"]``).
    **actuator
        ``bandwidth_hz`` (Hz), ``max_force`` (N), ``max_rate`` (N/s), each None or a number
        (:meth:`VehicleModel.with_actuator <ridelab.model.VehicleModel.with_actuator>`).
    """
    across = list(across)
    if not across:
        raise ParameterError("--actuator-across: give at least one element (e.g. suspension)")
    if len(set(across)) != len(across):
        raise ParameterError(f"--actuator-across {across}: each element once")
    names = ["actuator"] if len(across) == 1 else [f"{a}_actuator" for a in across]
    for name, element in zip(names, across, strict=True):
        model = model.with_actuator(name, across=element, **actuator)
    return model


def _variable_dampers(model, across: Sequence[str], given: Sequence[str] | None) -> list[str]:
    """The passive damping parameters the variable dampers replace (set to 0 in the
    semi-active car): ``given``, else ``<element>_damper.c1``, ``<element>_damper.c`` or
    ``<element>.c``, the first the model has."""
    params = model.parameters()
    if given:
        for path in given:
            model.get(path)  # UnknownParameterError naming the known paths
        return list(given)
    found = []
    for element in across:
        for path in (f"{element}_damper.c1", f"{element}_damper.c", f"{element}.c"):
            if path in params:
                found.append(path)
                break
    return found


# --- the steps -----------------------------------------------------------------------------
def _design_record(ctrl, model) -> dict:
    """``control.json``: the gain with its coordinates, poles, cost and weights."""
    import numpy as np

    import ridelab as rl

    open_loop = np.linalg.eigvals(ctrl.A)
    return {
        "model": model.name,
        "speed_m_s": ctrl.speed,
        "K": ctrl.K.tolist(),
        "K_unit": "N per state unit (m or m/s; N for an actuator force state)",
        "state_names": list(ctrl.state_names),
        "input_names": list(ctrl.input_names),
        "road_gain": ctrl.road_gain.tolist(),
        "road_names": list(ctrl.road_names),
        "poles_real": ctrl.poles.real.tolist(),
        "poles_imag": ctrl.poles.imag.tolist(),
        "open_loop_poles_real": np.sort_complex(open_loop).real.tolist(),
        "open_loop_poles_imag": np.sort_complex(open_loop).imag.tolist(),
        "poles_unit": "1/s",
        "cost": ctrl.cost,
        "cost_note": "J = tr(E^T S E): unit white road velocity on each road input",
        "weights": dict(ctrl.weights),
        "force_weights": dict(ctrl.force_weights),
        "ridelab_version": rl.__version__,
    }


def _models(model, opts: dict):
    """``(actuated, ctrl, {case: model}, notes)`` of the design settings ``opts``."""
    import ridelab as rl

    act = {k: opts[k] for k in ("bandwidth_hz", "max_force", "max_rate")}
    car = actuated(model, opts["across"], **act)
    ctrl = rl.control.lqr(car, speed=opts["speed"], weights=opts["weights"],
                          force_weights=opts["force_weights"])  # fmt: skip
    cases = {"passive": model, "active": ctrl.apply(car)}
    notes: list[str] = []
    if not opts["semi_active"]:
        notes.append("semi-active not run (switched off)")
    elif opts["bandwidth_hz"] is not None:
        notes.append("semi-active not run: the clipped-optimal damper realizes a design on "
                     "ideal actuators, and these have a lag (bandwidth_hz)")  # fmt: skip
    else:
        paths = _variable_dampers(model, opts["across"], opts["variable_dampers"])
        base = car.replace(dict.fromkeys(paths, 0.0)) if paths else car
        cases["semi-active"] = ctrl.clipped(base, c_min=opts["c_min"], c_max=opts["c_max"])
        opts["variable_dampers"] = paths
        zeroed = ", ".join(paths) if paths else "none (no passive damper found)"
        notes.append(f"semi-active: passive damping set to 0 where the variable damper "
                     f"replaces it: {zeroed}")  # fmt: skip
    if opts["max_force"] is not None or opts["max_rate"] is not None:
        notes.append(
            "the actuator limits (max_force, max_rate) act in the time domain (bump, Monte "
            "Carlo); PEM analyses the linear closed loop without them"
        )
    return car, ctrl, cases, notes


def _random(cases: dict, road, opts: dict) -> dict:
    """PEM of the passive and active cars, Monte Carlo of the semi-active one."""
    import ridelab as rl

    f = opts["f"]
    out: dict[str, Any] = {}
    for case in ("passive", "active"):
        out[case] = rl.random_response(cases[case], road, speed=opts["speed"], f=f)
    if "semi-active" in cases:
        mc = opts["monte_carlo"]
        out["semi-active"] = rl.monte_carlo(
            cases["semi-active"], road, speed=opts["speed"], n=mc["n"], duration=mc["duration"],
            dt=mc["dt"], seed=mc["seed"], outputs=list(out["active"].outputs),
        )  # fmt: skip
    return out


def _bumps(cases: dict, opts: dict) -> tuple[dict, Any]:
    """Each case over the (1-cos) bump (compiled RK4)."""
    import ridelab as rl

    b = opts["bump"]
    bump = rl.road.bump(b["height"], start=b["start"], duration=b["duration"])
    sims = {}
    for case, model in cases.items():
        sims[case] = rl.simulate(model, bump, speed=opts["speed"], duration=b["time"],
                                 dt=opts["monte_carlo"]["dt"])  # fmt: skip
    return sims, bump


def _rms_rows(random: dict) -> list[dict]:
    active = random["active"]
    rows = []
    for name in active.outputs:
        row: dict[str, Any] = {"output": name, "unit": active.units[name]}
        row["passive"] = random["passive"].rms.get(name, 0.0 if "_force" in name else None)
        if "semi-active" in random:
            mc = random["semi-active"]
            row["semi-active"] = mc.rms[name]
            row["semi-active low"], row["semi-active high"] = (float(v) for v in mc.rms_ci[name])
        row["active"] = active.rms[name]
        p = row["passive"]
        row["active / passive"] = active.rms[name] / p if p else None
        rows.append(row)
    return rows


# --- figures -------------------------------------------------------------------------------
def _psd_figure(random: dict, outputs: Sequence[str], title: str):
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(len(outputs), 1, figsize=(7.5, 2.6 * len(outputs)), squeeze=False)
    for ax, name in zip(axes[:, 0], outputs, strict=True):
        unit = random["active"].units[name]
        for case in CASES:
            res = random.get(case)
            if res is None or name not in res.psd:
                continue
            f, g = np.asarray(res.f), np.asarray(res.psd[name])
            keep = (f > 0) & (g > 0)
            if case == "semi-active" and res.band_hz is not None:
                keep &= (f >= res.band_hz[0]) & (f <= res.band_hz[1])
            how = "Monte Carlo" if case == "semi-active" else "PEM"
            ax.loglog(f[keep], g[keep], lw=1.0, color=COLOURS[case],
                      label=f"{case} ({how}): rms {res.rms[name]:.4g} {unit}")  # fmt: skip
        ax.set_xlabel("frequency f [Hz]")
        ax.set_ylabel(f"{name} PSD [({unit})²/Hz]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def _bump_figure(sims: dict, outputs: Sequence[str], title: str):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(outputs), 1, figsize=(7.5, 2.2 * len(outputs)), squeeze=False,
                             sharex=True)  # fmt: skip
    for ax, name in zip(axes[:, 0], outputs, strict=True):
        unit = next(s.units[name] for s in sims.values() if name in s.outputs)
        for case in CASES:
            if case in sims and name in sims[case].outputs:
                ax.plot(
                    sims[case].t, sims[case].outputs[name], lw=1.0, color=COLOURS[case], label=case
                )
        ax.set_ylabel(f"{name} [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1, 0].set_xlabel("time t [s]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def _poles_figure(ctrl):
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6.0, 4.5))
    ol = np.linalg.eigvals(ctrl.A)
    ax.plot(ol.real, ol.imag, "x", ms=8, label="open loop (passive)")
    ax.plot(ctrl.poles.real, ctrl.poles.imag, "o", mfc="none", ms=8, label="closed loop (LQR)")
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part [rad/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="center left")
    ax.set_title("poles of A and of A − Bw K", fontsize=10)
    fig.tight_layout()
    return fig


# --- checks and the report -----------------------------------------------------------------
def _checks(ctrl, cases: dict, speed: float) -> list:
    """The design recomputed by second methods: the assembled closed loop's poles against
    eig(A − Bw K); python-control's ``lqr`` on the same matrices (where installed)."""
    import numpy as np

    import ridelab as rl
    from ridelab.studies.report import Check

    A, _ = rl.assemble(cases["active"], speed=speed).linear().state_space()
    eig = np.linalg.eigvals(A)
    p = ctrl.poles[0]
    nearest = eig[np.argmin(np.abs(eig - p))]
    checks = [Check(
        quantity="fastest closed-loop pole, |p|", unit="1/s", value=float(abs(p)),
        method="eig(A − Bw K) of the design", second=float(abs(nearest)),
        second_method="eigenvalues of the assembled closed-loop model (ctrl.apply)",
        tolerance=1e-9, note="the feedback ports realize the designed gain",
    )]  # fmt: skip
    try:
        import control  # type: ignore[import-untyped]
    except ImportError:
        return checks
    sym = [(M + M.T) / 2 for M in (ctrl.Q, ctrl.R)]  # python-control wants them symmetric
    K, _, _ = control.lqr(ctrl.A, ctrl.Bw, *sym, ctrl.N)  # to the last bit
    i = np.unravel_index(np.argmax(np.abs(ctrl.K)), ctrl.K.shape)
    gap = float(np.abs(ctrl.K - K).max() / np.abs(K).max())
    checks.append(Check(
        quantity=f"largest gain K[{ctrl.input_names[i[0]]}, {ctrl.state_names[i[1]]}]",
        unit="N per state unit", value=float(ctrl.K[i]),
        method="scipy.linalg.solve_continuous_are with the cross term N",
        second=float(K[i]), second_method="python-control lqr(A, B, Q, R, N)", tolerance=1e-8,
        note=f"largest entry-wise difference over K: {gap:.2e} of max |K|",
    ))  # fmt: skip
    return checks


def _report(ctrl, opts, cases, random, sims, rows, notes, road_label):
    import numpy as np

    from ridelab.studies.report import Report, Table

    title = f"{opts['model_name']}: LQR control at {opts['speed']:g} m/s, passive vs " \
        "semi-active vs active"  # fmt: skip
    rep = Report("control", title)
    rep.paragraph(ctrl.summary())
    cols = {"output": "output name", "unit": "its unit",
            "passive": "passive car, PEM", "semi-active": "clipped-optimal damper, Monte Carlo",
            "semi-active low": "lower bound of its confidence interval",
            "semi-active high": "upper bound of its confidence interval",
            "active": "LQR closed loop, PEM", "active / passive": "RMS ratio, -"}  # fmt: skip
    if "semi-active" not in random:
        cols = {k: v for k, v in cols.items() if not k.startswith("semi")}
    rep.heading("RMS on the road")
    rep.table(Table("rms", f"RMS responses on {road_label} at {opts['speed']:g} m/s",
                    rows, columns=cols))  # fmt: skip
    shown = [o for o in ctrl.weights if o in random["active"].outputs][:3]
    forces = [f"{a}_force" for a in ctrl.input_names]
    rep.heading("Spectra")
    rep.figure("psd", _psd_figure(random, shown, f"one-sided PSDs on {road_label}"),
               "Response PSDs: passive and active by PEM, semi-active by Monte Carlo "
               "(ensemble-mean Welch PSD)")  # fmt: skip
    rep.heading("Over a bump")
    b = opts["bump"]
    rep.figure("bump", _bump_figure(sims, [*shown, *forces][:5],
                                    f"(1-cos) bump {b['height']:g} m, {b['duration']:g} s"),
               "Time histories over the bump (compiled RK4)")  # fmt: skip
    peaks = [{"case": c, **{o: float(np.abs(s.outputs[o]).max()) for o in shown}}
             for c, s in sims.items()]  # fmt: skip
    rep.table(Table("bump_peaks", "Peak |value| over the bump", peaks,
                    columns={"case": "design", **{o: f"peak |{o}|" for o in shown}}))  # fmt: skip
    rep.heading("Design")
    rep.figure("poles", _poles_figure(ctrl), "Open- and closed-loop poles")
    rep.checks(_checks(ctrl, cases, opts["speed"]))
    rep.computed([
        ("design", "rl.control.lqr on road-invariant coordinates ξ = [q + P r, q̇, z], "
                   "cost E[yᵀWy + wᵀR_w w] with the feedthrough cross term"),
        ("passive, active", "rl.random_response (PEM) on the frequency grid of summary.json"),
        ("semi-active", "rl.monte_carlo of ctrl.clipped(...): the clipped-optimal damper is "
                        "nonlinear; the equivalent linearization sees it as its c_min damper"),
        ("bump", "rl.simulate, compiled RK4"),
        *((f"note {i + 1}", n) for i, n in enumerate(notes)),
    ])  # fmt: skip
    return rep


# --- the workflow --------------------------------------------------------------------------
def _settings(model, speed, weights, force_weights, **kw) -> dict:
    """Every setting with its default (see :func:`run_control`)."""
    import numpy as np

    opts: dict[str, Any] = {
        "model_name": model.name, "speed": float(speed), "weights": dict(weights),
        "force_weights": force_weights, "across": list(kw.pop("across", None) or ["suspension"]),
        "bandwidth_hz": None, "max_force": None, "max_rate": None, "semi_active": True,
        "c_min": 100.0, "c_max": 4000.0, "variable_dampers": None,
        "f": None, "road_label": None,
        "monte_carlo": {"n": 16, "duration": 16.0, "dt": 1e-3, "seed": 1},
        "bump": {"height": 0.05, "start": 0.5, "duration": 0.25, "time": 3.0},
    }  # fmt: skip
    for key in ("monte_carlo", "bump"):
        opts[key].update(kw.pop(key, None) or {})
    unknown = set(kw) - set(opts)
    if unknown:
        raise ParameterError(f"run_control: unknown settings {sorted(unknown)}")
    opts.update(kw)
    if opts["f"] is None:
        opts["f"] = np.geomspace(0.05, 80.0, 2000)
    opts["f"] = np.asarray(opts["f"], dtype=float)
    return opts


def run_control(
    model,
    out: str | Path,
    *,
    speed: float,
    weights: Mapping[str, float],
    force_weights: Mapping[str, float] | float,
    road=None,
    progress=None,
    **settings: Any,
) -> dict:
    """Design the LQR on ``model`` and compare passive, semi-active and active into ``out``.

    Parameters
    ----------
    model : VehicleModel
        The passive car (without actuators).
    out : path
        Output folder (created).
    speed : float
        Vehicle speed of the design and the analyses, m/s.
    weights : mapping of str to float
        Output weights of the cost, 1/unit² (:func:`ridelab.control.lqr`).
    force_weights : mapping or float
        Actuator force weights, 1/N².
    road : SpectralRoad, optional
        The random road (default ISO 8608 class C).
    progress : None, bool or callable
        The protocol of :mod:`ridelab.progress` (one step per analysis).
    **settings
        ``across`` (element names, default ``["suspension"]``), ``bandwidth_hz`` (Hz),
        ``max_force`` (N), ``max_rate`` (N/s), ``semi_active`` (bool), ``c_min``, ``c_max``
        (N·s/m, default 100 and 4000), ``variable_dampers`` (parameter paths set to 0 in the
        semi-active car), ``f`` (PEM frequencies, Hz; default 2000 log-spaced 0.05-80 Hz),
        ``road_label``, ``monte_carlo`` (``n``, ``duration`` s, ``dt`` s, ``seed``; default
        16, 16 s, 1e-3 s, 1), ``bump`` (``height`` m, ``start`` s, ``duration`` s, ``time``
        s simulated; default 0.05, 0.5, 0.25, 3.0).

    Returns
    -------
    dict
        The summary written to ``out/summary.json`` (``"control"``: the design as in
        ``control.json``; ``"rms"``: ``{case: {output: value}}``; ``"semi_active"``: the Monte
        Carlo intervals; ``"frequency_grid_hz"``; ``"files"``).
    """
    import matplotlib

    import ridelab as rl
    from ridelab.io.export import save_csv
    from ridelab.io.files import write_json_atomic
    from ridelab.progress import reporter

    matplotlib.use("Agg", force=False)
    out = output_folder(Path(out))
    road = road if road is not None else rl.road.iso8608("C")
    opts = _settings(model, speed, weights, force_weights, **settings)
    label = opts["road_label"] or repr(road)
    with reporter(progress, "control", total=5, unit="steps") as report:
        car, ctrl, cases, notes = _models(model, opts)
        design = _design_record(ctrl, car)
        write_json_atomic(out / "control.json", design)
        report(1, label="LQR design")
        random = _random(cases, road, opts)
        report(2, label="random response (PEM, Monte Carlo)")
        sims, _ = _bumps(cases, opts)
        report(3, label="bump")
        rows = _rms_rows(random)
        rep = _report(ctrl, opts, cases, random, sims, rows, notes, label)
        files = _write_tables(out, random, sims, save_csv)
        report(4, label="tables")
        extra = _summary(opts, design, random, notes, label, files)
        rep.write(out, extra=extra)
        report(5, label="report")
    return json.loads((out / "summary.json").read_text(encoding="utf-8"))


def _write_tables(out: Path, random: dict, sims: dict, save_csv) -> list[str]:
    import numpy as np
    import pandas as pd

    from ridelab.io.export import ensemble_tables

    files = ["control.json"]
    cols: dict[str, Any] = {"f [Hz]": np.asarray(random["active"].f)}
    for case in ("passive", "active"):
        res = random[case]
        for name in res.outputs:
            cols[f"{case} {name} PSD [({res.units[name]})^2/Hz]"] = np.asarray(res.psd[name])
    files.append(save_csv(pd.DataFrame(cols), out / "spectra_pem.csv", index=False))
    if "semi-active" in random:
        _, psd = ensemble_tables(random["semi-active"])
        files.append(save_csv(psd, out / "semi_active_psd.csv", index=False))
    t = next(iter(sims.values())).t
    bump: dict[str, Any] = {"t [s]": t}
    for case, sim in sims.items():
        for name in sim.outputs:
            bump[f"{case} {name} [{sim.units[name]}]"] = sim.outputs[name]
    files.append(save_csv(pd.DataFrame(bump), out / "bump.csv", index=False))
    return files + ["rms.csv", "bump_peaks.csv", "psd.png", "bump.png", "poles.png",
                    "summary.json", "report.html"]  # fmt: skip


def _summary(opts, design, random, notes, label, files) -> dict:
    f = opts["f"]
    rms = {case: dict(random[case].rms) for case in CASES if case in random}
    extra: dict[str, Any] = {
        "control": design,
        "speed_m_s": opts["speed"],
        "road": label,
        "actuators_across": opts["across"],
        "actuator": {k: opts[k] for k in ("bandwidth_hz", "max_force", "max_rate")},
        "rms": rms,
        "units": dict(random["active"].units),
        "rms_methods": {"passive": "pem", "active": "pem", "semi-active": "monte_carlo"},
        "frequency_grid_hz": {"fmin": float(f[0]), "fmax": float(f[-1]), "n": int(f.size)},
        "bump": opts["bump"],
        "notes": notes,
        "files": files,
    }
    if "semi-active" in random:
        mc = random["semi-active"]
        extra["semi_active"] = {
            "c_min": opts["c_min"], "c_max": opts["c_max"],
            "variable_dampers": opts["variable_dampers"], **opts["monte_carlo"],
            "confidence": mc.confidence,
            "rms_ci": {k: [float(v) for v in mc.rms_ci[k]] for k in mc.rms},
        }  # fmt: skip
    return extra


# --- the command ---------------------------------------------------------------------------
def _check_options(**v: Any) -> None:
    """The command's numbers, checked before any work; the message names the option."""
    from ridelab.spectral.response import MIN_GRID_POINTS

    rules = [
        ("--n-runs", v["n"] >= 2, "must be >= 2 (Monte Carlo realizations)"),
        ("--duration", v["duration"] > 0, "must be > 0 (s)"),
        ("--dt", 0 < v["dt"] < v["duration"], f"must be > 0 and < --duration {v['duration']} s"),
        ("--bump", math.isfinite(v["bump"]), "must be a finite height (m)"),
        ("--bump-duration", v["bump_duration"] > 0, "must be > 0 (s)"),
        ("--c-min", 0 <= v["c_min"] < v["c_max"], f"must be >= 0 and < --c-max {v['c_max']} N s/m"),
        ("--n-f", v["n_f"] >= MIN_GRID_POINTS,
         f"must be >= {MIN_GRID_POINTS} (frequencies the RMS is integrated on)"),
        ("--f-max", v["fmax"] > 0.05, "must be > 0.05 Hz (the grid starts there)"),
        ("--speed", v["speed"] > 0, "must be > 0 (m/s): the road is driven over"),
    ]
    for option, ok, rule in rules:
        if not ok:  # a NaN fails every comparison
            key = {"n-runs": "n", "f-max": "fmax"}.get(option[2:], option[2:]).replace("-", "_")
            raise ParameterError(f"{option} {v[key]!r}: {rule}")


Opt = typer.Option


@guarded
def control_cmd(
    preset: Annotated[str, typer.Argument(help="Preset name (see `ridelab presets`).")],
    weights: Annotated[
        str,
        Opt(help="Output weights NAME=VALUE,... in 1/unit^2, e.g. body_acc=1,sws=1e4,dtl=1e-5."),
    ],  # fmt: skip
    force_weight: Annotated[float, Opt(help="Weight of each actuator force, 1/N^2.")] = 1e-7,
    out: Annotated[Path, Opt("-o", "--out", help="Output folder.")] = Path("out/control"),
    actuator_across: Annotated[
        list[str] | None,
        Opt(
            help="Element(s) the actuators act across (repeatable or comma-separated; default "
            "suspension)."
        ),
    ] = None,  # fmt: skip
    bandwidth_hz: Annotated[
        float | None, Opt(help="Actuator lag corner, Hz (ideal if not given).")
    ] = None,  # fmt: skip
    max_force: Annotated[float | None, Opt(help="Actuator force limit, N.")] = None,
    max_rate: Annotated[float | None, Opt(help="Actuator force-rate limit, N/s.")] = None,
    speed: Annotated[float, Opt(help="Vehicle speed, m/s (20 in every command).")] = 20.0,
    road: Annotated[str, Opt(help="ISO 8608 class A-H, or Gd(n0) in m^3.")] = "C",
    semi_active: Annotated[bool, Opt(help="Run the clipped-optimal semi-active car.")] = True,
    c_min: Annotated[float, Opt(help="Variable damper, least damping, N s/m.")] = 100.0,
    c_max: Annotated[float, Opt(help="Variable damper, most damping, N s/m.")] = 4000.0,
    variable_damper: Annotated[
        list[str] | None,
        Opt(
            help="Passive damping PATH the variable damper replaces (0 in the semi-active car); "
            "default <across>_damper.c1 or <across>.c."
        ),
    ] = None,  # fmt: skip
    n: Annotated[int, Opt("--n-runs", help="Monte Carlo realizations (semi-active).")] = 16,
    duration: Annotated[float, Opt(help="Monte Carlo record length, s.")] = 16.0,
    dt: Annotated[float, Opt(help="Time step, s.")] = 1e-3,
    seed: Annotated[int, Opt(help="Road seed (numpy SeedSequence).")] = 1,
    bump: Annotated[float, Opt(help="(1-cos) bump height, m.")] = 0.05,
    bump_duration: Annotated[float, Opt(help="Bump duration, s.")] = 0.25,
    fmax: Annotated[float, Opt("--f-max", help="Highest PEM frequency, Hz.")] = 80.0,
    n_f: Annotated[int, Opt(help="PEM frequencies (log-spaced from 0.05 Hz).")] = 2000,
    set_: Annotated[list[str] | None, Opt("--set", help="Override PATH=VALUE.")] = None,
    as_json: Annotated[bool, Opt("--json", help="Print summary.json.")] = False,
    force: Force = False,
) -> None:
    """Design an LQR active suspension and compare passive, semi-active and active.

    Writes control.json (gain, poles, cost), rms.csv, spectra_pem.csv, semi_active_psd.csv,
    bump.csv, psd.png, bump.png, poles.png, summary.json and report.html: passive and active
    by PEM, the clipped-optimal semi-active car by Monte Carlo, the three over a bump.
    """
    import numpy as np

    model = model_from_cli(preset, set_ or [])
    w = parse_weights(weights)
    _check_options(n=n, duration=duration, dt=dt, bump=bump, bump_duration=bump_duration,
                   c_min=c_min, c_max=c_max, n_f=n_f, fmax=fmax, speed=speed)  # fmt: skip
    rd, road_label = _road(road)
    with forcing(force):
        summary = run_control(
            model, out, speed=speed, weights=w, force_weights=force_weight, road=rd,
            progress=not as_json, across=_names(actuator_across) or ["suspension"],
            bandwidth_hz=bandwidth_hz, max_force=max_force, max_rate=max_rate,
            semi_active=semi_active, c_min=c_min, c_max=c_max,
            variable_dampers=_names(variable_damper) or None,
            f=np.geomspace(0.05, fmax, n_f), road_label=road_label,
            monte_carlo={"n": n, "duration": duration, "dt": dt, "seed": seed},
            bump={"height": bump, "start": 0.5, "duration": bump_duration,
                  "time": 0.5 + bump_duration + 2.5},
        )  # fmt: skip
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
        return
    design = summary["control"]
    poles = np.array(design["poles_real"]) + 1j * np.array(design["poles_imag"])
    typer.echo(
        f"{model.name}: LQR at {speed:g} m/s, cost J = {design['cost']:.6g}, "
        "closed-loop poles " + ", ".join(f"{p:.4g}" for p in poles) + " 1/s"
    )
    typer.echo(f"rms on {summary['road']}:")
    for case, values in summary["rms"].items():
        typer.echo(f"  {case:12s} " + ", ".join(f"{k} {v:.4g}" for k, v in values.items()
                                                 if k in w))  # fmt: skip
    typer.echo(f"wrote {Path(out) / 'report.html'}")


def register(app: typer.Typer) -> None:
    """Add the ``control`` command to a Typer app."""
    app.command("control", cls=RidelabCommand)(control_cmd)
