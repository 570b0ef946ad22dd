"""``make docs-fast``'s validation matrix: ``docs/record_validation.py`` records a validation
run, the matrix built from the record names the run (date, commit), and the committed record
holds every check the validation tests record, all passed."""

from __future__ import annotations

import json
import runpy
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

pytest.importorskip("sphinx", reason="the docs extra (pip install -e '.[docs]') is not installed")

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))

from ridelab_docs import matrix  # noqa: E402

TEST = "tests/validation/test_method_cross_checks.py::test_wk_weighting_equals_annex_a"


def _app(srcdir: Path, agreement: Path):
    config = SimpleNamespace(ridelab_agreement_dir=str(agreement), ridelab_repo_root=str(ROOT))
    return SimpleNamespace(config=config, srcdir=str(srcdir))


def test_a_recorded_run_is_named_on_the_matrix_page(tmp_path):
    source = tmp_path / "agreement"
    source.mkdir()
    rec = {"kind": "agreement", "check": "Wk analog", "achieved": 1e-15, "tolerance": 1e-9,
           "reference": "Annex A", "metric": "rel.", "test": TEST, "time": 1.8e9, "group": None}
    outcome = {"kind": "outcome", "test": TEST, "outcome": "passed", "duration": 0.1}
    (source / "agreement-1.jsonl").write_text(json.dumps(rec) + "\n" + json.dumps(outcome))
    record = runpy.run_path(str(ROOT / "docs" / "record_validation.py"))["record"]
    target = record(source, tmp_path / "record")
    run = json.loads((target / "run.json").read_text())
    assert run["recorded_utc"] == "2027-01-15T08:00:00+00:00"  # time 1.8e9 s, UTC
    assert run["records"] == 2
    text = "\n".join(matrix.matrix_lines(_app(tmp_path, target), "validation"))
    assert "recorded on 2027-01-15T08:00:00+00:00" in text and run["commit"] in text
    assert "Wk analog" in text and "✔ passed" in text
    # a build's own test run (no run.json) says so instead
    own = "\n".join(matrix.matrix_lines(_app(tmp_path, source), "validation"))
    assert "ran for this build" in own and "recorded on" not in own


def test_the_committed_record_is_complete_and_passed():
    directory = ROOT / "docs" / "validation_record"
    records, outcomes, _ = matrix.load_records(directory)
    run = json.loads((directory / "run.json").read_text())
    assert run["records"] == len((directory / "agreement.jsonl").read_text().splitlines())
    assert len(records) > 50
    assert all(r["achieved"] <= r["tolerance"] for r in records)
    assert all(outcomes[r["test"]]["outcome"] == "passed" for r in records)
