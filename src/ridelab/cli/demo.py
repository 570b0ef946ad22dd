"""``ridelab demo``: the built-in study a newcomer runs first (``make demo``)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path


def run_demo(out: Path, echo: Callable[[str], None] = print) -> dict:
    """The built-in study into ``out``:

    1. seed 000 reproduced (``out/seed-000/``): PEM and equivalent linearization of the
       Bouc–Wen half car, Tables 1–5 beside the paper's values, Figures 2–3, report.html;
    2. modes and FRFs of every preset (``out/presets/<preset>/``);
    3. ``out/summary.json`` with every scalar result.

    Returns
    -------
    dict
        The summary written to ``summary.json``.
    """
    import ridelab as rl
    from ridelab.cli.reproduce import write_seed000
    from ridelab.io.export import write_frf
    from ridelab.studies.seed000 import run_seed000

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    echo("seed 000: random response of the Bouc-Wen half car (PEM + equivalent linearization)")
    study = run_seed000(callback=lambda msg: echo(f"  {msg}"))
    paths = write_seed000(study, out / "seed-000")
    seed000 = study.summary()
    summary: dict = {
        "seed-000": {
            "report": str(paths["report"].relative_to(out)),
            "max_abs_rel_diff": seed000["max_abs_rel_diff"],
            "equivalent_linearization": seed000["equivalent_linearization"],
        },
        "presets": {},
    }
    for key, value in seed000["max_abs_rel_diff"].items():
        note = (
            ""
            if key in ("table1_pem", "table2", "table5_linear")
            else (
                "  (nonlinear: not reproducible with the standard Bouc-Wen spring, see report.html)"
            )
        )
        echo(f"  largest |relative difference| to the paper, {key}: {value:.2%}{note}")
    echo("modes and FRFs of every preset at 20 m/s")
    for name in rl.presets():
        model = rl.preset(name)
        m = rl.modes(model, speed=20.0)
        write_frf(model, out / "presets" / name, speed=20.0)
        (out / "presets" / name / "modes.json").write_text(json.dumps(m.summary(), indent=2))
        summary["presets"][name] = {
            "undamped_frequencies_hz": [round(x, 4) for x in m.frequencies_hz],
            "damping_ratios": [round(x, 4) for x in m.damping_ratios],
            "about": m.about,
            "speed_m_s": 20.0,
            "figures": [f"presets/{name}/frf.png"],
        }
        echo(f"  {name:40s} f_n = " + ", ".join(f"{x:.3f}" for x in m.frequencies_hz) + " Hz")
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary
