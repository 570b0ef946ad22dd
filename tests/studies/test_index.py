"""``reproduce all``: the study list (seed 002 only when its module imports) and the index."""

from __future__ import annotations

import builtins
import json

from ridelab.studies import index


def test_seed002_listed_only_when_it_imports(monkeypatch):
    real = builtins.__import__

    def fake(name, *args, **kw):
        if name == "ridelab.studies.seed002":
            raise ImportError("not built yet")
        return real(name, *args, **kw)

    real_import_module = index.importlib.import_module

    def fake_import_module(name, package=None):  # the one function: keep its signature
        if name == "ridelab.studies.seed002":
            raise ImportError("not built yet")
        return real_import_module(name, package)

    monkeypatch.setattr(builtins, "__import__", fake)
    monkeypatch.setattr(index.importlib, "import_module", fake_import_module)
    names = [e.name for e in index.available_studies()]
    assert names == ["seed-000", "seed-001", "seed-003", "seed-004"]


def test_every_study_follows_the_protocol():
    for entry in index.available_studies():
        mod = entry.module
        assert callable(getattr(mod, f"run_{entry.key}"))
        assert callable(getattr(mod, f"write_{entry.key}"))


def test_index_page_links_every_study_and_reports_failures(tmp_path):
    (tmp_path / "seed-004").mkdir()
    (tmp_path / "seed-004" / "summary.json").write_text(json.dumps({
        "claims_count": {"confirmed": 2}, "checks": [{"agrees": True}, {"agrees": False}],
        "checks_agree": False}))  # fmt: skip
    done = {"seed-004": {"paths": {"summary": tmp_path / "seed-004" / "summary.json"},
                         "seconds": 1.0}, "seed-001": {"error": "boom"}}  # fmt: skip
    paths = index.write_index(tmp_path, done)
    page = paths["index"].read_text(encoding="utf-8")
    assert "href='seed-004/report.html'" in page and "failed: boom" in page
    assert "1 of 2 agree (see the report)" in page
    s = json.loads(paths["summary"].read_text())
    assert s["studies"]["seed-001"] == {"error": "boom"}
