"""The agreement records behind the documentation's validation matrix (``tests/_agreement.py``)."""

from __future__ import annotations

import json

import pytest

from _agreement import ENV_VAR, record_agreement, record_outcome


def _records(directory):
    lines = []
    for path in sorted(directory.glob("*.jsonl")):
        lines += [json.loads(line) for line in path.read_text().splitlines()]
    return lines


def test_no_directory_means_no_record(monkeypatch, tmp_path):
    monkeypatch.delenv(ENV_VAR, raising=False)
    monkeypatch.chdir(tmp_path)
    record_agreement("a check", 1e-9, 1e-6, "a reference")
    assert list(tmp_path.iterdir()) == []


def test_record_fields_and_current_test(monkeypatch, tmp_path):
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "records"))
    record_agreement("PEM vs Lyapunov", 2e-8, 1e-6, "Lyapunov covariance", metric="rel.")
    record_outcome("tests/x.py::test_y", "passed", 0.5)
    agreement, outcome = _records(tmp_path / "records")
    assert agreement["kind"] == "agreement" and outcome["kind"] == "outcome"
    assert agreement["check"] == "PEM vs Lyapunov"
    assert agreement["achieved"] == 2e-8 and agreement["tolerance"] == 1e-6
    assert agreement["reference"] == "Lyapunov covariance" and agreement["metric"] == "rel."
    assert agreement["test"].endswith("test_record_fields_and_current_test")
    assert agreement["group"] is None
    assert outcome == {
        "kind": "outcome",
        "test": "tests/x.py::test_y",
        "outcome": "passed",
        "duration": 0.5,
    }


def test_fixture_binds_the_node_id(agreement, monkeypatch, tmp_path):
    monkeypatch.setenv(ENV_VAR, str(tmp_path))
    agreement("a check", 0.0, 1.0, "a reference", group="Roads")
    (rec,) = _records(tmp_path)
    assert rec["test"].endswith("test_fixture_binds_the_node_id") and rec["group"] == "Roads"


@pytest.mark.parametrize(
    ("achieved", "tolerance", "match"),
    [(float("nan"), 1.0, "achieved"), (-1.0, 1.0, "achieved"), (0.1, 0.0, "tolerance")],
)
def test_bad_values_are_rejected(monkeypatch, tmp_path, achieved, tolerance, match):
    monkeypatch.setenv(ENV_VAR, str(tmp_path))
    with pytest.raises(ValueError, match=match):
        record_agreement("a check", achieved, tolerance, "a reference")
    assert _records(tmp_path) == []
