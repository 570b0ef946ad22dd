"""The validation matrix: what is checked against what, with the agreement the tests achieved.

The values come from the tests themselves: validation tests call
``record_agreement(check, achieved, tolerance, reference)`` (``tests/_agreement.py``), which,
when ``RIDELAB_AGREEMENT_DIR`` is set, appends JSON lines to that directory; ``tests/conftest.py``
adds each test's outcome. ``make docs`` runs the validation tests with the variable set before it
builds. ``.. ridelab-validation-matrix::`` renders those records, one table per test module
(titled by the module's docstring). Without records the page says so; a check whose test failed
is shown as failed and is a build warning (an error under ``-W``).
"""

from __future__ import annotations

import ast
import datetime as dt
import importlib
import json
import os
from pathlib import Path

from sphinx.util import logging

from .rst import GeneratedRST, escape, list_table, literal, one_line
from .sanitize import sanitize

logger = logging.getLogger(__name__)

ENV_VAR = "RIDELAB_AGREEMENT_DIR"


def agreement_dir(app) -> Path:
    """Where the records are read: config ``ridelab_agreement_dir``, the environment variable,
    or ``<srcdir>/_build/agreement`` (where ``make docs`` writes them)."""
    value = app.config.ridelab_agreement_dir or os.environ.get(ENV_VAR, "")
    return Path(value) if value else Path(app.srcdir) / "_build" / "agreement"


def load_records(directory: Path) -> tuple[list[dict], dict[str, dict], list[Path]]:
    """(agreement records, latest outcome per test, files read); malformed lines are skipped."""
    agreements: dict[tuple[str, str], dict] = {}
    outcomes: dict[str, dict] = {}
    files = sorted(directory.glob("*.jsonl")) if directory.is_dir() else []
    rank = {"passed": 0, "skipped": 1, "failed": 2}
    for path in files:
        for line in path.read_text(encoding="utf-8").splitlines():
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                logger.warning("skipping a malformed agreement record in %s", path)
                continue
            if rec.get("kind") == "agreement":
                key = (rec.get("test", ""), rec.get("check", ""))
                if key not in agreements or rec.get("time", 0) >= agreements[key].get("time", 0):
                    agreements[key] = rec
            elif rec.get("kind") == "outcome":
                test = rec.get("test", "")
                old = outcomes.get(test)
                if old is None or rank.get(rec["outcome"], 3) >= rank.get(old["outcome"], 3):
                    outcomes[test] = rec
    return list(agreements.values()), outcomes, files


def run_note(directory: Path) -> list[str]:
    """Where the records come from: a recorded run (``run.json``, written by
    ``docs/record_validation.py`` after ``make docs`` ran the tests, read by ``make docs-fast``)
    or this build's own test run."""
    path = directory / "run.json"
    if not path.is_file():
        return ["The validation tests ran for this build.", ""]
    try:
        run = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        logger.warning("unreadable validation run record %s", path)
        return []
    commit = str(run.get("commit", "unknown"))
    return [
        ".. note::",
        "",
        f"   This matrix comes from the validation run recorded on {run.get('recorded_utc', '?')}",
        f"   at commit ``{commit}`` (ridelab {run.get('ridelab_version', '?')}); this build did",
        "   not run the validation tests (``make docs-fast``). ``make docs`` runs them and",
        "   records the run anew.",
        "",
    ]


def _fmt(x: float) -> str:
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e3:
        return f"{x:.3g}"
    mantissa, exp = f"{x:.2e}".split("e")
    return f"{float(mantissa):.3g}e{int(exp)}"


def _module_title(root: Path, test_file: str) -> str:
    """First sentence of a test module's docstring, else its file name."""
    path = root / test_file
    try:
        doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    except (OSError, SyntaxError):
        doc = ""
    first = sanitize(one_line(doc.split("\n\n", 1)[0])).rstrip(".")
    if len(first) > 90 and ":" in first:  # a long title: its head, the rest is in the module
        first = first.split(":", 1)[0]
    return first or test_file


def _status(rec: dict, outcome: dict | None) -> tuple[str, bool]:
    """(cell text, ok)."""
    within = rec["achieved"] <= rec["tolerance"]
    if outcome is None:
        return ("recorded, no outcome" if within else "above tolerance"), within
    if outcome["outcome"] == "passed" and within:
        return "✔ passed", True
    if outcome["outcome"] == "passed":
        return "✘ above tolerance", False
    return f"✘ {outcome['outcome']}", False


def matrix_lines(app, docname: str) -> list[str]:
    directory = agreement_dir(app)
    records, outcomes, files = load_records(directory)
    root = Path(app.config.ridelab_repo_root)
    if not records:
        where = directory if directory.is_absolute() else directory.resolve()
        return [
            ".. warning::",
            "",
            "   **No agreement records were found** (looked in ``" + str(where) + "``), so this",
            "   build cannot show the achieved agreement. ``make docs`` runs the validation tests",
            "   with ``RIDELAB_AGREEMENT_DIR`` set and then builds these pages; to fill the matrix",
            "   by hand, run ``RIDELAB_AGREEMENT_DIR=docs/_build/agreement python -m pytest",
            "   tests/validation`` before ``sphinx-build``.",
            "",
        ]
    rl = importlib.import_module("ridelab")
    when = max(r.get("time", 0) for r in records)
    stamp = dt.datetime.fromtimestamp(when, dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    tests = {r["test"] for r in records}
    failed = []
    lines = [
        f"{len(records)} checks recorded by {len(tests)} tests on {stamp} "
        f"(ridelab {getattr(rl, '__version__', '?')}), read from {len(files)} record "
        "file(s) the test run wrote.",
        "",
        *run_note(directory),
    ]
    by_file: dict[str, list[dict]] = {}
    for rec in records:
        by_file.setdefault(rec["test"].split("::", 1)[0], []).append(rec)
    for test_file in sorted(by_file):
        title = _module_title(root, test_file)
        lines += [title, "-" * len(title), "", f"``{test_file}``", ""]
        rows = []
        for rec in sorted(by_file[test_file], key=lambda r: (r.get("group") or "", r["test"])):
            status, ok = _status(rec, outcomes.get(rec["test"]))
            if not ok:
                failed.append(rec)
            test_name = rec["test"].split("::", 1)[-1]
            rows.append(
                [
                    escape(rec["check"]),
                    escape(rec["reference"]),
                    escape(rec.get("metric", "")),
                    literal(_fmt(rec["achieved"])),
                    literal(_fmt(rec["tolerance"])),
                    status,
                    literal(test_name),
                ]
            )
        lines += list_table(
            ["check", "against", "metric", "achieved", "tolerance", "status", "test"],
            rows,
            widths=[26, 18, 16, 9, 9, 9, 13],
            classes="ridelab-matrix",
        )
    others = sorted(t for t, o in outcomes.items() if t not in tests)
    if others:
        counts: dict[str, int] = {}
        for t in others:
            counts[outcomes[t]["outcome"]] = counts.get(outcomes[t]["outcome"], 0) + 1
        summary = ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))
        lines += [
            "Other tests of the same run",
            "---------------------------",
            "",
            f"These ran in the same session without recording a value ({summary}):",
            "",
            *[f"- ``{t}`` — {outcomes[t]['outcome']}" for t in others],
            "",
        ]
        for t in others:
            if outcomes[t]["outcome"] == "failed":
                logger.warning("validation test %s failed (see the validation matrix)", t)
    for rec in failed:
        logger.warning(
            "validation check %r (%s) did not pass: achieved %s, tolerance %s",
            rec["check"],
            rec["test"],
            _fmt(rec["achieved"]),
            _fmt(rec["tolerance"]),
            location=docname,
        )
    return lines


class ValidationMatrix(GeneratedRST):
    """``.. ridelab-validation-matrix::``."""

    def lines(self) -> list[str]:
        directory = agreement_dir(self.env.app)
        if directory.is_dir():
            for path in directory.glob("*.jsonl"):
                self.env.note_dependency(str(path.resolve()))
        return matrix_lines(self.env.app, self.env.docname)
