"""``ridelab optimize SCENARIO``: the ``[optimize]`` table of a scenario
(:mod:`ridelab.io.scenario_optimize`) — a constrained optimum (:func:`ridelab.optimize`) or a
Pareto front (:func:`ridelab.pareto`) — with its Monte Carlo check and a report.

Writes to ``-o`` (default ``out/optimize``):

- ``optimum.json``: the design, objective, constraints, status, history (``kind =
  "pareto"``: the front), the evaluations computed and replayed, the verification;
- ``history.csv`` (``front.csv`` for a front) and ``optimize.png`` (each metric over the
  evaluations; the front);
- ``verify.png`` and ``report.html``: the Monte Carlo intervals beside the predictions;
- ``journal.json`` (``journal/`` for a front): every design evaluation as it is computed.

Resumable: a rerun of the same scenario replays the journal (the optimizer is deterministic,
so it retraces its path) and computes only the evaluations that are missing. The journal
carries a fingerprint of the problem (vehicle, roads, speeds, the ``[optimize]`` table less its
``verify`` and ``workers``); another problem's journal is refused with a message naming it.
"""

from __future__ import annotations

import hashlib
import html
import json
from pathlib import Path
from typing import Any

import typer

from ridelab.cli._common import fail, guarded, output_folder

__all__ = ["run_optimize", "fingerprint", "register"]


def fingerprint(sc) -> str:
    """SHA-256 (16 hex digits) of what defines the problem of a scenario's ``[optimize]``."""
    import ridelab

    spec = sc.optimize.model_dump(mode="json", exclude={"verify", "workers"})
    data = {
        "ridelab": ridelab.__version__,
        "vehicle": sc.vehicle.model_dump(mode="json"),
        "road": None if sc.road is None else sc.road.model_dump(mode="json"),
        "speeds": list(sc.speeds),
        "optimize": spec,
    }
    text = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _cases(sc) -> list[tuple[Any, float, float]]:
    spec = sc.optimize
    if spec.cases is not None:
        from ridelab.io.scenario import RoadSpec

        return [(c.road_spec(RoadSpec).build(), c.speed, c.weight) for c in spec.cases]
    road = sc.road.build()
    return [(road, float(v), 1.0 / len(sc.speeds)) for v in sc.speeds]


def _common(sc) -> dict[str, Any]:
    spec = sc.optimize
    return {
        "cases": _cases(sc),
        "analysis": None if spec.analysis == "auto" else spec.analysis,
        "f": None if spec.frequency is None else spec.frequency.values(),
        "maxiter": spec.maxiter,
        "tol": spec.tol,
    }


def _bounds(spec) -> tuple[list[str], dict, dict]:
    pars = list(spec.parameters)
    bounds = {p: (b.lo, b.hi) for p, b in spec.parameters.items()}
    start = {p: b.start for p, b in spec.parameters.items() if b.start is not None}
    return pars, bounds, start


def run_optimize(sc, out: Path, *, workers: int | None = None, echo=None) -> dict[str, Any]:
    """Run a scenario's ``[optimize]`` table into ``out`` (module docstring); returns the
    content of ``optimum.json``.

    Parameters
    ----------
    sc : Scenario
        A validated scenario with an ``[optimize]`` table.
    out : Path
        Output folder (created).
    workers : int, optional
        Local processes for the points of a front (overrides ``optimize.workers``).
    echo : callable, optional
        Progress lines.
    """
    from ridelab.errors import ScenarioError

    if sc.optimize is None:
        raise ScenarioError("the scenario has no [optimize] table (see `ridelab schema`)")
    out = output_folder(Path(out))
    echo = echo or (lambda _m: None)
    fp = fingerprint(sc)
    model = sc.vehicle.build()
    spec = sc.optimize
    if spec.kind == "optimize":
        summary = _run_optimum(sc, model, out, fp, echo)
    else:
        summary = _run_front(sc, model, out, fp, workers or spec.workers, echo)
    summary["fingerprint"] = fp
    _write_json(out / "optimum.json", summary)
    _report(out, summary)
    return summary


def _run_optimum(sc, model, out: Path, fp: str, echo) -> dict[str, Any]:
    from ridelab.optimization.journal import Journal
    from ridelab.optimization.optimum import problem, solve

    spec = sc.optimize
    pars, bounds, start = _bounds(spec)
    prob = problem(model, objective=spec.objective, constraints=dict(spec.constraints),
                   parameters=pars, bounds=bounds, start=start or None, method=spec.method,
                   **_common(sc))  # fmt: skip
    journal = Journal(out / "journal.json", fp)
    if len(journal):
        echo(f"replaying {len(journal)} journaled evaluations from {journal.path}")
    opt = solve(prob, journal=journal)
    echo(f"{opt.status} after {opt.n_evaluations} evaluations ({journal.computed} computed, "
         f"{journal.replayed} replayed): {dict(opt.parameters)}")  # fmt: skip
    _atomic_csv(opt.to_dataframe(), out / "history.csv")
    _figure(opt.plot(), out / "optimize.png")
    summary = opt.summary()
    summary["kind"] = "optimize"
    summary["history"] = [dict(h) for h in opt.history]
    summary["evaluations"] = {"computed": journal.computed, "replayed": journal.replayed,
                              "journal": str(journal.path)}  # fmt: skip
    summary["verification"] = _verify_all(opt, spec.verify, out, echo)
    return summary


def _run_front(sc, model, out: Path, fp: str, workers, echo) -> dict[str, Any]:
    from ridelab.optimization.journal import JournalFolder
    from ridelab.optimization.pareto import pareto

    spec = sc.optimize
    pars, bounds, start = _bounds(spec)
    folder = JournalFolder(out / "journal", fp)
    kw = _common(sc)
    if spec.method == "nsga2":
        front = pareto(model, objectives=spec.objectives, parameters=pars, bounds=bounds or None,
                       method="nsga2", choices=spec.choices or None, pop_size=spec.pop_size,
                       n_gen=spec.n_gen, seed=spec.seed, **kw)  # fmt: skip
    else:
        front = pareto(model, objectives=spec.objectives, parameters=pars, bounds=bounds,
                       n=spec.n, method=spec.method, start=start or None, workers=workers,
                       journal=folder, **kw)  # fmt: skip
    echo(f"front of {len(front)} points, {front.n_evaluations} evaluations "
         f"({front.computed} computed)")  # fmt: skip
    _atomic_csv(front.to_dataframe(), out / "front.csv")
    _figure(front.plot(), out / "optimize.png")
    summary = front.summary()
    summary["kind"] = "pareto"
    summary["evaluations"] = {"computed": front.computed,
                              "replayed": front.n_evaluations - front.computed}  # fmt: skip
    picked = _picked(front)
    summary["verification"] = [{"point": i, **v} for i in picked
                               for v in _verify_all(front.optima[i], spec.verify, out, echo,
                                                    tag=f"point {i}", figure=False)]  # fmt: skip
    return summary


def _picked(front) -> list[int]:
    """The points of a front verified by Monte Carlo: its two ends and its middle (NSGA-II
    fronts have no optimization behind their points: none)."""
    if not front.optima:
        return []
    return sorted({0, len(front) // 2, len(front) - 1})


def _verify_all(opt, vspec, out: Path, echo, *, tag: str = "optimum",
                figure: bool = True) -> list[dict[str, Any]]:  # fmt: skip
    """The Monte Carlo check of ``opt`` in each of its cases (skipped, with the reason, for a
    road without a band or ``n = 0``)."""
    if vspec.n == 0:
        return []
    rows = []
    for k, case in enumerate(opt.cases):
        if not float(getattr(case.road, "n_min", 0.0)) > 0.0:
            rows.append({"case": k, "skipped": f"road {case.road!r} has no band to realize"})
            continue
        v = opt.verify(n=vspec.n, duration=vspec.duration, dt=vspec.dt, seed=vspec.seed,
                       confidence=vspec.confidence, case=k)  # fmt: skip
        echo(f"Monte Carlo of the {tag}, case {k}: "
             + ", ".join(f"{m} {v.predicted[m]:.5g} in {_interval(v.interval[m])}"
                         for m in v.outputs))  # fmt: skip
        if figure:
            _figure(v.plot(), out / f"verify_{k}.png")
        rows.append({"case": k, "speed_m_s": case.speed, "road": repr(case.road),
                     **v.summary()})  # fmt: skip
    return rows


def _interval(iv) -> str:
    return "—" if iv is None else f"[{iv[0]:.5g}, {iv[1]:.5g}]"


# --- files ---------------------------------------------------------------------------------
def _write_json(path: Path, data: Any) -> None:
    from ridelab.io.files import write_json_atomic

    write_json_atomic(path, data)


def _atomic_csv(df, path: Path) -> None:
    from ridelab.io.files import atomic_path

    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False)


def _figure(fig, path: Path) -> None:
    import matplotlib.pyplot as plt

    from ridelab.io.files import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)


def _report(out: Path, summary: dict[str, Any]) -> None:
    """``report.html``: the design, the metrics, the Monte Carlo intervals beside the
    predictions, the figures."""
    from ridelab.io.files import write_text_atomic

    e = html.escape
    rows = []
    for v in summary.get("verification", []):
        if "skipped" in v:
            rows.append(f"<tr><td>{e(str(v.get('point', '')))}</td><td>{v['case']}</td>"
                        f"<td colspan=4>skipped: {e(v['skipped'])}</td></tr>")  # fmt: skip
            continue
        for m in v["outputs"]:
            iv = v["rms_ci"][m]
            ok = v["contains"][m]
            rows.append(
                f"<tr><td>{e(str(v.get('point', '')))}</td><td>{v['case']}</td><td>{e(m)} "
                f"[{e(v['units'][m])}]</td><td>{v['predicted'][m]:.6g}</td>"
                f"<td>{v['monte_carlo'][m]:.6g}</td><td>{_interval(iv)}</td>"
                f"<td>{'' if ok is None else ('yes' if ok else '<b>no</b>')}</td></tr>"
            )
    kind = summary["kind"]
    head = (f"<p>Status: <b>{e(summary.get('status', ''))}</b> — {e(summary.get('message', ''))}"
            f"</p><p>Design: {e(json.dumps(summary.get('parameters')))}</p>"
            f"<p>Objective: {e(json.dumps(summary.get('objective')))}; constraints: "
            f"{e(json.dumps(summary.get('constraints')))}</p>") if kind == "optimize" else (
        f"<p>{summary['n_points']} points, statuses {e(', '.join(set(summary['statuses'])))}"
        f"</p>")  # fmt: skip
    figs = "".join(f'<img src="{p.name}" style="max-width:48%">'
                   for p in sorted(out.glob("*.png")))  # fmt: skip
    text = f"""<!doctype html><html><head><meta charset="utf-8">
<title>ridelab optimize: {e(summary.get('model', ''))}</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:auto}}td,th{{padding:2px 8px}}
table{{border-collapse:collapse}}tr:nth-child(even){{background:#eee}}</style></head><body>
<h1>ridelab optimize — {e(summary.get('model', ''))} ({e(kind)})</h1>
<p>Method {e(summary.get('method', ''))}, route {e(summary.get('route', ''))};
evaluations: {e(json.dumps(summary.get('evaluations')))}; fingerprint
{e(summary.get('fingerprint', ''))}.</p>{head}
<h2>Monte Carlo verification</h2>
<table><tr><th>point</th><th>case</th><th>metric</th><th>predicted</th><th>Monte Carlo</th>
<th>confidence interval</th><th>contains</th></tr>{''.join(rows)}</table>
<h2>Figures</h2>{figs}</body></html>
"""
    write_text_atomic(out / "report.html", text)


# --- the command ---------------------------------------------------------------------------
@guarded
def optimize_cmd(
    scenario: Path = typer.Argument(..., help="Scenario TOML file with an [optimize] table."),
    out: Path = typer.Option(Path("out/optimize"), "-o", "--out", help="Output folder."),
    workers: int = typer.Option(None, help="Local processes for the points of a front."),
    as_json: bool = typer.Option(False, "--json", help="Print optimum.json on stdout."),
) -> None:
    """Optimize a design (or trace a Pareto front) from a scenario's [optimize] table.

    Writes optimum.json, history.csv (front.csv), optimize.png, the Monte Carlo check of the
    optimum (verify_*.png) and report.html. Resumable: every design evaluation is journaled
    (journal.json) as it is computed, and a rerun of the same scenario replays it.
    """
    from ridelab.errors import ScenarioError
    from ridelab.io.scenario import load_scenario

    try:
        sc = load_scenario(scenario)
    except ScenarioError as exc:
        lines = [ln.strip() for ln in str(exc).splitlines()]
        fail(f"{scenario}: " + "; ".join(lines[1:]) if len(lines) > 1 else str(exc))
    if sc.optimize is None:
        fail(f"{scenario}: no [optimize] table (see `ridelab schema`)")
    summary = run_optimize(sc, out, workers=workers,
                           echo=None if as_json else typer.echo)  # fmt: skip
    if as_json:
        typer.echo(json.dumps(summary, indent=2, default=float))
    else:
        typer.echo(f"wrote {out / 'optimum.json'} and {out / 'report.html'}")


def register(app: typer.Typer) -> None:
    """Add the ``optimize`` command to a Typer app."""
    app.command("optimize")(optimize_cmd)
