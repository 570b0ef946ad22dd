"""The studies ``ridelab reproduce all`` runs, and its index page.

Every study module follows one protocol: ``run_<key>(quick=False, progress=None)`` returns the
study and ``write_<key>(study, outdir)`` writes its folder (``summary.json``, ``report.html``,
CSV, PNG) and returns ``{name: Path}``. Seed 002 joins when :mod:`ridelab.studies.seed002`
imports.
"""

from __future__ import annotations

import importlib
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["StudyEntry", "STUDIES", "available_studies", "run_study", "write_index"]


@dataclass(frozen=True)
class StudyEntry:
    """One seed study.

    Parameters
    ----------
    name : str
        Command name, e.g. ``"seed-004"``.
    key : str
        Module name in :mod:`ridelab.studies` (``"seed004"``): the study's functions are
        ``run_<key>`` and ``write_<key>``.
    title : str
        One line on the paper.
    """

    name: str
    key: str
    title: str

    @property
    def module(self):
        return importlib.import_module(f"ridelab.studies.{self.key}")


#: every seed study, in seed order
STUDIES = (
    StudyEntry("seed-000", "seed000", "Random vibration of a half car with Bouc–Wen "
               "hysteretic springs: PEM and equivalent linearization, ISO 2631 comfort"),
    StudyEntry("seed-001", "seed001", "Bounce–pitch half car with nonlinear spring, damper "
               "and mass on a two-slope road; passive against PID-active"),
    StudyEntry("seed-002", "seed002", "Bifurcation analysis of a nonlinear quarter car under "
               "harmonic road input"),
    StudyEntry("seed-003", "seed003", "9-DOF half vehicle with driver seat and hysteretic "
               "nonlinear energy sinks (retracted paper): bump and random roads"),
    StudyEntry("seed-004", "seed004", "Hyundai Elantra 1992 quarter car with six nonlinear "
               "variants on a random road"),
)  # fmt: skip


def available_studies() -> list[StudyEntry]:
    """The studies whose module imports (seed 002 only once it exists)."""
    out = []
    for entry in STUDIES:
        try:
            importlib.import_module(f"ridelab.studies.{entry.key}")
        except ImportError:
            continue
        out.append(entry)
    return out


def run_study(
    entry: StudyEntry,
    outdir: Path,
    *,
    quick: bool = False,
    progress: Callable[[str], None] | None = None,
) -> dict:
    """Run one study into ``outdir``; returns ``{"paths": …, "seconds": …}``."""
    mod = entry.module
    run = getattr(mod, f"run_{entry.key}")
    write = getattr(mod, f"write_{entry.key}")
    t0 = time.monotonic()
    kw: dict[str, Any] = {"quick": quick}
    if progress is not None:
        kw["progress"] = progress
    study = run(**kw)
    paths = write(study, Path(outdir))
    return {"paths": paths, "seconds": time.monotonic() - t0}


def _claim_counts(summary: dict) -> dict[str, int]:
    if "claims_count" in summary:
        return dict(summary["claims_count"])
    counts: dict[str, int] = {}
    for c in summary.get("claims", []) or []:
        if isinstance(c, dict):
            s = str(c.get("status", c.get("verdict", "?")))
            counts[s] = counts.get(s, 0) + 1
    return counts


def write_index(outdir: Path, done: dict[str, dict], *, quick: bool = False) -> dict:
    """``index.html`` (a link to every report, its claims and checks) and ``summary.json``
    (every study's summary) in ``outdir``; ``done`` maps study names to
    :func:`run_study` results (or ``{"error": message}``)."""
    from ridelab.studies.report import Report, Table

    outdir = Path(outdir)
    rows: list[dict[str, Any]] = []
    summaries: dict[str, Any] = {}
    titles = {e.name: e.title for e in STUDIES}
    for name, res in done.items():
        if "error" in res:
            rows.append(
                {
                    "study": name,
                    "paper": titles.get(name, ""),
                    "report": "–",
                    "claims": f"failed: {res['error']}",
                    "checks": "–",
                    "seconds": None,
                }
            )
            summaries[name] = {"error": res["error"]}
            continue
        summary = json.loads(Path(res["paths"]["summary"]).read_text(encoding="utf-8"))
        summaries[name] = summary
        counts = _claim_counts(summary)
        checks = summary.get("checks")
        ok = summary.get("checks_agree")
        rows.append({
            "study": name,
            "paper": titles.get(name, ""),
            "report": f"{name}/report.html",
            "claims": ", ".join(f"{v} {k}" for k, v in counts.items()) or "–",
            "checks": "–" if not checks else (
                f"{sum(bool(c.get('agrees')) for c in checks)} of {len(checks)} agree"
                + ("" if ok else " (see the report)")),
            "seconds": res.get("seconds"),
        })  # fmt: skip
    rep = Report("index", "ridelab — the seed papers reproduced")
    rep.paragraph(
        "Each seed paper's study recomputed by ridelab: its tables beside the paper's values, "
        "a claims table (confirmed / partly / not reproduced / not checkable, each status computed "
        "from the run's numbers by a stated rule, with the reason), every "
        "headline number checked by a second method, and how it was computed."
        + (" Quick run: shortened settings for a smoke test, not a reproduction." if quick
           else "")
    )  # fmt: skip
    rep.heading("Studies")
    rep.links([(f"{r['study']}: {r['paper']}", r["report"]) for r in rows if r["report"] != "–"])
    rep.table(Table("studies", "The studies, their claims and their second-method checks", rows,
                    columns={
                        "study": "the study (ridelab reproduce STUDY)",
                        "paper": "what the paper is about",
                        "report": "the study's report, relative to this page",
                        "claims": "how many of the paper's claims ridelab confirms, does not "
                                  "confirm, or cannot reproduce",
                        "checks": "headline numbers recomputed by a second method that agree",
                        "seconds": "time the study took, s",
                    }))  # fmt: skip
    paths = rep.write(outdir, extra={"quick": quick, "studies": summaries})
    index = outdir / "index.html"
    paths["report"].replace(index)
    paths["index"] = index
    del paths["report"]
    return paths
