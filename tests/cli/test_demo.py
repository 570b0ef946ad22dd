"""``make demo``'s study runs end to end and reproduces seed 000's linear tables."""

from __future__ import annotations

import json

from ridelab.cli.demo import run_demo


def test_demo_writes_the_seed000_study_and_every_preset(tmp_path):
    lines: list[str] = []
    summary = run_demo(tmp_path, echo=lines.append)
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert on_disk == json.loads(json.dumps(summary))
    diffs = summary["seed-000"]["max_abs_rel_diff"]
    # set F was fitted to these tables (reference §1.2): the implementation must hit them
    assert diffs["table1_pem"] < 0.02 and diffs["table2"] < 0.02 and diffs["table5_linear"] < 0.02
    assert (tmp_path / summary["seed-000"]["report"]).exists()
    assert all(v["converged"] for v in summary["seed-000"]["equivalent_linearization"].values())
    import ridelab as rl

    assert set(summary["presets"]) == set(rl.presets())
    assert (tmp_path / "presets" / "granada-full-car" / "frf.png").exists()
