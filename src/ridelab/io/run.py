"""Run a scenario: every (analysis, speed) task writes its result as it finishes, so an
interrupted run resumes where it stopped."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ridelab.io.scenario import Scenario

__all__ = ["run_scenario"]


def _fingerprint(sc: Scenario) -> str:
    return hashlib.sha256(sc.model_dump_json().encode()).hexdigest()[:16]


def _grid(spec) -> np.ndarray:
    return np.geomspace(spec.fmin, spec.fmax, spec.n)


def _modes(sc, model, speed, out: Path) -> dict:
    import ridelab as rl

    m = rl.modes(model, speed=speed, about=sc.modes.about)
    m.to_dataframe().to_csv(out / "modes.csv")
    return m.summary()


def _frf(sc, model, speed, out: Path) -> dict:
    import matplotlib.pyplot as plt

    import ridelab as rl

    res = rl.frequency_response(model, _grid(sc.frf), speed=speed)
    res.to_dataframe().to_csv(out / "frf.csv", index=False)
    fig = res.plot()
    fig.savefig(out / "frf.png", dpi=110)
    plt.close(fig)
    return {"csv": "frf.csv", "figure": "frf.png", "outputs": list(res.outputs)}


def _random_summary(res) -> dict:
    return {
        "rms": {k: float(v) for k, v in res.rms.items()},
        "weighted_rms_m_s2": {k: float(v) for k, v in res.weighted_rms.items()},
        "peak_frequency_hz": {k: float(v) for k, v in res.peak_frequency.items()},
        "dtl_to_static_ratio": {k: float(v) for k, v in res.dtl_ratio.items()},
        "liftoff_probability": {k: float(v) for k, v in res.liftoff_probability.items()},
        "units": dict(res.units),
    }


def _write_random(res, out: Path, stem: str) -> None:
    import matplotlib.pyplot as plt

    from ridelab.plot.psd import plot_psd

    res.to_dataframe().to_csv(out / f"{stem}.csv", index=False)
    fig = plot_psd(res)
    fig.savefig(out / f"{stem}.png", dpi=110)
    plt.close(fig)


def _random(sc, model, speed, out: Path) -> dict:
    import ridelab as rl

    spec = sc.random
    res = rl.random_response(
        model, sc.road.build(), speed=speed, f=_grid(spec), outputs=spec.outputs, method=spec.method
    )
    _write_random(res, out, "random")
    return {"method": spec.method, **_random_summary(res)}


def _equivalent_linearization(sc, model, speed, out: Path) -> dict:
    import ridelab as rl

    spec = sc.equivalent_linearization
    el = rl.equivalent_linearization(
        model,
        sc.road.build(),
        speed=speed,
        f=_grid(spec),
        tol=spec.tol,
        relaxation=spec.relaxation,
        max_iter=spec.max_iter,
    )
    _write_random(el.response, out, "equivalent_linearization")
    return {
        "converged": bool(el.converged),
        "iterations": int(el.iterations),
        **_random_summary(el.response),
    }


TASKS: dict[str, Callable] = {
    "modes": _modes,
    "frf": _frf,
    "random": _random,
    "equivalent_linearization": _equivalent_linearization,
}


def run_scenario(
    sc: Scenario,
    out: str | Path,
    *,
    progress: Callable[[str, int, int], None] | None = None,
) -> dict:
    """Run every analysis of a scenario at every speed into ``out``.

    Each task writes ``out/<analysis>/v<speed>/result.json`` when it finishes; a task whose
    result exists for the same scenario fingerprint is not run again (resume).

    Parameters
    ----------
    sc : Scenario
        The validated scenario.
    out : path
        Output directory; ``summary.json`` collects every scalar result.
    progress : callable, optional
        ``progress(task_label, done, total)`` after each task (the CLI draws a bar with it).

    Returns
    -------
    dict
        The summary written to ``out/summary.json``.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fp = _fingerprint(sc)
    model = sc.vehicle.build()
    names = [n for n in TASKS if getattr(sc, n) is not None]
    tasks = [(n, v) for n in names for v in sc.speeds]
    summary: dict = {"scenario": sc.model_dump(mode="json"), "fingerprint": fp, "results": {}}
    for i, (name, speed) in enumerate(tasks, start=1):
        task_dir = out / name / f"v{speed:g}"
        done = task_dir / "result.json"
        if done.exists():
            stored = json.loads(done.read_text())
            if stored.get("fingerprint") == fp:
                summary["results"].setdefault(name, {})[f"{speed:g}"] = stored["result"]
                if progress:
                    progress(f"{name} @ {speed:g} m/s (cached)", i, len(tasks))
                continue
        task_dir.mkdir(parents=True, exist_ok=True)
        result = TASKS[name](sc, model, speed, task_dir)
        done.write_text(json.dumps({"fingerprint": fp, "result": result}, indent=2))
        summary["results"].setdefault(name, {})[f"{speed:g}"] = result
        if progress:
            progress(f"{name} @ {speed:g} m/s", i, len(tasks))
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary
