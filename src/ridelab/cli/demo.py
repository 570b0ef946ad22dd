"""``ridelab demo``: the built-in study a newcomer runs first (``make demo``)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path


def run_demo(out: Path, echo: Callable[[str], None] = print) -> dict:
    """Modes and FRFs of every preset into ``out/<preset>/``, and ``out/summary.json``.

    Returns
    -------
    dict
        The summary written to ``summary.json``.
    """
    import ridelab as rl
    from ridelab.cli.main import write_frf

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    summary: dict = {"presets": {}}
    for name in rl.presets():
        model = rl.preset(name)
        m = rl.modes(model, speed=20.0)
        write_frf(model, out / name, speed=20.0)
        (out / name / "modes.json").write_text(json.dumps(m.summary(), indent=2))
        summary["presets"][name] = {
            "undamped_frequencies_hz": [round(x, 4) for x in m.frequencies_hz],
            "damping_ratios": [round(x, 4) for x in m.damping_ratios],
            "about": m.about,
            "speed_m_s": 20.0,
            "figures": [f"{name}/frf.png"],
        }
        echo(f"{name:40s} f_n = " + ", ".join(f"{x:.3f}" for x in m.frequencies_hz) + " Hz")
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary
