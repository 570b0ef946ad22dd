"""The shared report builder: cells, comparison rows, claims, checks, the page and the files."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from ridelab.studies.report import (
    CONFIRMED,
    NOT_REPRODUCIBLE,
    Check,
    Claim,
    Report,
    Row,
    Table,
    collect_warnings,
    fmt,
    jsonable,
)


def _figure():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    return fig


def test_cells_never_read_nan():
    assert fmt(float("nan")) == "–" and fmt(None) == "–" and fmt(np.float64("inf")) == "–"
    assert fmt(np.float32(1.5)) == "1.5" and fmt((1.0, float("nan"))) == "1 … –"
    assert jsonable({"a": float("nan"), "b": np.arange(2), "c": (np.float64(2.0),)}) == {
        "a": None, "b": [0, 1], "c": [2.0]}  # fmt: skip


def test_row_differences_and_spread():
    r = Row("max", "m/s^2", 4.6, 4.49, spread=(4.2, 5.1))
    assert r.difference == pytest.approx(0.11) and r.rel_difference == pytest.approx(0.11 / 4.49)
    assert r.paper_in_spread is True
    assert Row("x", "-", 1.0).rel_difference is None and Row("x", "-", 1.0, 0.0).record()[
        "rel_difference_pct"] is None  # fmt: skip
    rec = Row("x", "-", float("nan"), 2.0).record()
    assert rec["ridelab"] is None and rec["difference"] is None


def test_claim_status_is_validated():
    with pytest.raises(ValueError, match="status"):
        Claim("c", "maybe", "r")


def test_check_agrees_by_tolerance_or_interval():
    assert Check("q", "m", 1.0, "a", 1.01, "b", 0.02).agrees
    assert not Check("q", "m", 1.0, "a", 1.5, "b", 0.02).agrees
    assert Check("q", "m", 1.0, "a", 1.5, "b", 0.02, interval=(0.9, 1.6)).agrees


def test_table_needs_columns_for_records():
    with pytest.raises(ValueError, match="columns"):
        Table("t", "c", [{"a": 1}])
    with pytest.raises(ValueError, match="name"):
        Table("bad name", "c", [])


def test_report_page_and_files(tmp_path):
    rep = Report("seed-x", "A study")
    rep.heading("Tables")
    rep.paragraph("Text with <markup> & ampersand")
    rep.table(
        Table(
            "cmp",
            "Comparison",
            [Row("a", "m", 1.0, 2.0, case="c1", note="n"), Row("b", "m", float("nan"), None)],
        )
    )
    rep.table(Table("plain", "Plain", [{"k": "x", "v": float("nan")}],
                    columns={"k": "a key", "v": "a value"}))  # fmt: skip
    rep.figure("fig1", _figure(), "A caption")
    rep.claims([Claim("c1", CONFIRMED, "r1"), Claim("c2", NOT_REPRODUCIBLE, "r2")])
    rep.checks([Check("q", "m", 1.0, "a", 1.0, "b")])
    rep.computed([("Road", "ISO C")])
    with pytest.raises(ValueError, match="caption"):
        rep.figure("fig2", _figure(), " ")
    paths = rep.write(tmp_path, extra={"x": float("nan")})
    page = paths["report"].read_text(encoding="utf-8")
    assert page.count("data:image/png;base64,") == 1 and "fig1.png" not in page
    assert "&lt;markup&gt;" in page and "<nav>" in page and "href='#how-this-was-computed'" in page
    assert not [c for c in re.findall(r"<td>([^<]*)</td>", page) if c.lower() == "nan"]
    assert "<b>unit</b>" in page  # every column is explained
    s = json.loads(paths["summary"].read_text())
    assert s["x"] is None and s["claims_count"] == {
        "confirmed": 1, "partly": 0, "not reproduced": 0, "not checkable": 1}  # fmt: skip
    assert s["checks_agree"] is True and s["tables"]["cmp"][0]["rel_difference_pct"] == -50.0
    assert (tmp_path / "fig1.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "cmp.csv").read_text().startswith("case,quantity")


def test_collect_warnings_records_each_message_once():
    import warnings

    with collect_warnings() as caught:
        for _ in range(3):
            warnings.warn("grid too short", RuntimeWarning, stacklevel=1)
    assert caught == ["grid too short"]
    assert not math.isnan(1.0)
