"""``ridelab demo``: the built-in study a newcomer runs first (``make demo``)."""

from __future__ import annotations

import html
import json
import re
from collections.abc import Callable
from pathlib import Path

#: one-line descriptions of the files the demo writes, by path pattern (relative to ``out``)
DESCRIPTIONS: list[tuple[str, str]] = [
    (r"summary\.json", "every scalar result of the demo (JSON)"),
    (r"seed-000/report\.html", "seed 000 reproduced: Tables 1-5 beside the paper's values, "
     "the figures and the settings (start here)"),
    (r"seed-000/summary\.json", "seed 000: the scalar results and the largest differences to "
     "the paper (JSON)"),
    (r"seed-000/(table\d+\w*)\.csv", "seed 000: {0} beside the paper's values (CSV)"),
    (r"seed-000/history_alpha_(.+)\.csv", "seed 000: the equivalent-linearization iterations "
     "at Bouc-Wen alpha = {0} (CSV)"),
    (r"seed-000/(.+)\.png", "seed 000: figure {0}"),
    (r"seed-000/(.+)\.csv", "seed 000: table {0} (CSV)"),
    (r"presets/([^/]+)/frf\.csv", "preset {0}: frequency responses at 20 m/s (CSV)"),
    (r"presets/([^/]+)/frf\.png", "preset {0}: frequency responses at 20 m/s (figure)"),
    (r"presets/([^/]+)/modes\.json", "preset {0}: undamped natural frequencies and damping "
     "ratios at 20 m/s (JSON)"),
]  # fmt: skip


def describe_file(relative: str) -> str:
    """The one-line description of a demo file (its path relative to the demo folder)."""
    for pattern, text in DESCRIPTIONS:
        m = re.fullmatch(pattern, relative)
        if m:
            return text.format(*m.groups())
    return f"{Path(relative).suffix.lstrip('.').upper() or 'a'} file"


def write_demo_index(out: Path) -> Path:
    """Write ``out/index.html`` (atomically): a link to every file under ``out`` with a
    one-line description each (:func:`describe_file`); returns its path."""
    from ridelab.io.files import write_text_atomic

    out = Path(out)
    files = sorted(
        p.relative_to(out).as_posix()
        for p in out.rglob("*")
        if p.is_file() and p.name != "index.html" and not p.name.startswith(".")
    )
    items = [
        f"<li><a href='{html.escape(f)}'>{html.escape(f)}</a>: {html.escape(describe_file(f))}"
        "</li>"
        for f in files
    ]
    page = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>ridelab demo</title></head>",
        "<body><h1>ridelab demo</h1>",
        f"<p>{len(files)} files written by <code>ridelab demo</code>.</p><ul>",
        *items,
        "</ul></body></html>",
    ]
    return write_text_atomic(out / "index.html", "\n".join(page) + "\n")


def run_demo(
    out: Path, echo: Callable[[str], None] = print, presets: list[str] | None = None
) -> dict:
    """The built-in study into ``out``:

    1. seed 000 reproduced (``out/seed-000/``): PEM and equivalent linearization of the
       Bouc–Wen half car, Tables 1–5 beside the paper's values, Figures 2–3, report.html;
    2. modes and FRFs of every preset (``out/presets/<preset>/``);
    3. ``out/summary.json`` with every scalar result;
    4. ``out/index.html`` linking every file written, with a one-line description each
       (:func:`write_demo_index`).

    Parameters
    ----------
    out : Path
        The output folder.
    echo : callable
        Prints one progress line.
    presets : list of str, optional
        The presets of step 2 (default every preset, ``rl.presets()``).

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
    for name in rl.presets() if presets is None else presets:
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
    summary["index"] = "index.html"
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    echo(f"index of every file: {write_demo_index(out)}")
    return summary
