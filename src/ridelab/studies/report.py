"""The shared report builder of the seed studies: ``report.html``, ``summary.json``, CSV, PNG.

A study builds a :class:`Report` from blocks — headings, paragraphs, bullet lists, tables,
figures, the claims table, the second-method checks and the "how this was computed" section —
and :meth:`Report.write` renders it into a folder:

- ``report.html``: one self-contained page (every figure embedded as a base64 PNG data URI), a
  table of contents of its headings, every table with its caption and a line explaining each
  column, ``–`` wherever a value is missing (never ``NaN``);
- ``summary.json``: every table, claim and check plus the study's own scalars, JSON-safe
  (missing values ``null``);
- ``<table>.csv`` for every table and ``<figure>.png`` for every figure.

Comparison tables are lists of :class:`Row` (a computed value beside the paper's, with the
difference, the spread over realizations where there is one, and a note); claims are
:class:`Claim` (its status computed from numbers by a rule of
:mod:`ridelab.studies.verdicts`: confirmed / partly / not reproduced / not checkable); checks are
:class:`Check` (a headline number recomputed by a second, independent method).
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import re
import warnings
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final, Literal, cast

from ridelab.io.files import jsonable
from ridelab.studies.verdicts import (
    CONFIRMED,
    NOT_CHECKABLE,
    NOT_REPRODUCED,
    PARTLY,
    STATUS_MEANINGS,
    STATUSES,
    Rule,
)

__all__ = [
    "CONFIRMED",
    "PARTLY",
    "NOT_REPRODUCED",
    "NOT_CHECKABLE",
    "NOT_CONFIRMED",
    "NOT_REPRODUCIBLE",
    "STATUSES",
    "Row",
    "Claim",
    "ClaimStatus",
    "Check",
    "Table",
    "Report",
    "fmt",
    "jsonable",
    "ROW_COLUMNS",
    "collect_warnings",
]

#: the former names, kept for callers: "not confirmed" is now "not reproduced" and
#: "not reproducible" is "not checkable" (one vocabulary across stdout, CSV, HTML and index)
NOT_CONFIRMED: Final = NOT_REPRODUCED
NOT_REPRODUCIBLE: Final = NOT_CHECKABLE
#: the type of :attr:`Claim.status`
ClaimStatus = Literal["confirmed", "partly", "not reproduced", "not checkable"]
DASH = "–"


def _pct(rel: float | None) -> str:
    """A relative difference in per cent: one decimal, or two significant digits below
    0.05 % (not "+0.0 %" for a difference of 3e-6)."""
    if rel is None:
        return DASH
    if rel != 0 and abs(100 * rel) < 0.05:
        return f"{100 * rel:+.2g} %"
    return f"{100 * rel:+.1f} %"


def _missing(x: Any) -> bool:
    return x is None or (isinstance(x, float) and not math.isfinite(x))


def _num(x: Any) -> float | None:
    """A finite float, or None."""
    if x is None or isinstance(x, bool):
        return None
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def fmt(x: Any, digits: int = 4) -> str:
    """Format a table cell: ``–`` for missing/NaN, 4 significant digits for floats.

    Examples
    --------
    >>> fmt(float("nan")), fmt(None), fmt(0.0001234), fmt(1234.5678), fmt(3), fmt("x")
    ('–', '–', '0.0001234', '1235', '3', 'x')
    """
    if x is None:
        return DASH
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float) or hasattr(x, "__float__") and not isinstance(x, str):
        try:
            v = float(x)
        except (TypeError, ValueError):
            return str(x)
        if not math.isfinite(v):
            return DASH
        if v == 0:
            return "0"
        if abs(v) >= 1e5 or abs(v) < 1e-4:
            return f"{v:.{digits - 1}e}"
        return f"{v:.{digits}g}"
    if isinstance(x, tuple | list) and len(x) == 2:
        return f"{fmt(x[0], digits)} … {fmt(x[1], digits)}"
    return str(x)


@contextmanager
def collect_warnings() -> Iterator[list[str]]:
    """Record the warnings raised inside the block (not shown): yields a list that receives
    each distinct message once, for the report's "how this was computed" section."""
    seen: list[str] = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            yield seen
        finally:
            for w in caught:
                text = " ".join(str(w.message).split())
                if text not in seen:
                    seen.append(text)


# ----------------------------------------------------------------------------- data classes
@dataclass(frozen=True)
class Row:
    """One computed quantity beside the paper's value.

    Parameters
    ----------
    quantity : str
        What is compared, e.g. ``"max body acceleration"``.
    unit : str
        Unit of ``ridelab``, ``paper`` and ``spread``.
    ridelab : float or None
        ridelab's value (the mean over realizations where there are several).
    paper : float or None
        The paper's printed value (None: the paper gives none).
    case : str
        The row group, e.g. ``"v = 20 m/s"`` or a variant name.
    spread : (float, float) or None
        Range of ridelab's value over realizations (min, max), same unit.
    note : str
        Why the values differ, or what the row means.
    digits : int
        Significant digits of the ridelab, paper and spread cells (default 4; more where the
        paper prints more, so that 4.0132 is not shown as 4.013 beside 4.013).
    """

    quantity: str
    unit: str
    ridelab: float | None
    paper: float | None = None
    case: str = ""
    spread: tuple[float, float] | None = None
    note: str = ""
    digits: int = 4

    @property
    def difference(self) -> float | None:
        """``ridelab − paper`` in ``unit`` (None when either is missing)."""
        a, b = _num(self.ridelab), _num(self.paper)
        return None if a is None or b is None else a - b

    @property
    def rel_difference(self) -> float | None:
        """``ridelab/paper − 1`` (-), None when either is missing or the paper's value is 0."""
        a, b = _num(self.ridelab), _num(self.paper)
        return None if a is None or b is None or b == 0 else a / b - 1.0

    @property
    def paper_in_spread(self) -> bool | None:
        """Whether the paper's value lies inside the spread over realizations."""
        b = _num(self.paper)
        if b is None or self.spread is None:
            return None
        lo, hi = self.spread
        return bool(min(lo, hi) <= b <= max(lo, hi))

    def record(self) -> dict:
        """The row as a flat dict (the CSV and JSON form)."""
        lo, hi = self.spread if self.spread is not None else (None, None)
        rel = self.rel_difference
        return {
            "case": self.case,
            "quantity": self.quantity,
            "unit": self.unit,
            "ridelab": _num(self.ridelab),
            "spread_min": _num(lo),
            "spread_max": _num(hi),
            "paper": _num(self.paper),
            "difference": self.difference,
            "rel_difference_pct": None if rel is None else 100.0 * rel,
            "paper_in_spread": self.paper_in_spread,
            "note": self.note,
        }


#: the columns of a comparison table and the line explaining each
ROW_COLUMNS = {
    "case": "the case (speed, variant, reading) the row belongs to",
    "quantity": "the quantity compared",
    "unit": "unit of the ridelab, spread, paper and difference columns",
    "ridelab": "ridelab's value (the mean over realizations where there are several)",
    "spread": "min … max of ridelab's value over the realizations (– for a single run)",
    "paper": "the value printed in the paper (– where it prints none)",
    "difference": "ridelab − paper, in the row's unit",
    "rel. difference": "ridelab / paper − 1, in per cent",
    "note": "what the row means or why the values differ",
}


@dataclass(frozen=True)
class Claim:
    """A claim of the paper and what ridelab finds.

    Parameters
    ----------
    claim : str
        The paper's claim, in its substance.
    status : {"confirmed", "partly", "not reproduced", "not checkable"} or None
        The verdict (see :data:`ridelab.studies.verdicts.STATUS_MEANINGS`). Leave it ``None``
        and give ``rule`` and ``numbers``: the status is then ``rule(numbers)``. A typed
        status without a rule is kept only for tests of the report builder.
    reason : str
        The evidence, with numbers (the rule is appended when there is one).
    rule : Rule, optional
        The verdict rule (:mod:`ridelab.studies.verdicts`).
    numbers : mapping, optional
        The numbers the rule decides from (computed values, the paper's values, booleans of
        computed numbers).
    """

    claim: str
    status: ClaimStatus | None
    reason: str
    rule: Rule | None = None
    numbers: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.rule is not None:
            decided = self.rule(self.numbers)
            if self.status is not None and self.status != decided:
                raise ValueError(f"Claim.status = {self.status!r} but its rule gives "
                                 f"{decided!r}: leave the status to the rule")
            object.__setattr__(self, "status", decided)
        if self.status not in STATUSES:
            raise ValueError(
                f"Claim.status = {self.status!r}: expected one of {', '.join(STATUSES)}"
            )

    @property
    def computed(self) -> bool:
        """Whether the status follows from numbers by a rule (True) or was typed."""
        return self.rule is not None

    def full_reason(self) -> str:
        """The reason with the rule appended."""
        if self.rule is None:
            return self.reason
        sep = "; " if self.reason else ""
        return f"{self.reason}{sep}{self.rule.describe()}"

    def record(self) -> dict:
        return {"claim": self.claim, "status": self.status, "reason": self.full_reason(),
                "rule": None if self.rule is None else self.rule.text,
                "numbers": dict(self.numbers)}


@dataclass(frozen=True)
class Check:
    """A headline number recomputed by a second, independent method.

    Parameters
    ----------
    quantity : str
        The headline number, e.g. ``"RMS body acceleration, front, 20 m/s"``.
    unit : str
        Its unit.
    value : float
        The headline value.
    method : str
        How it was computed.
    second : float
        The same quantity by the second method.
    second_method : str
        The second method.
    tolerance : float
        Accepted relative difference, -.
    interval : (float, float) or None
        Confidence interval of the second value (Monte Carlo); when given the check passes if
        the headline value lies inside it *or* within ``tolerance``.
    note : str
        Anything the reader should know (what the difference means).
    """

    quantity: str
    unit: str
    value: float
    method: str
    second: float
    second_method: str
    tolerance: float = 0.02
    interval: tuple[float, float] | None = None
    note: str = ""

    @property
    def rel_difference(self) -> float | None:
        a, b = _num(self.value), _num(self.second)
        if a is None or b is None:
            return None
        if b == 0:
            return 0.0 if a == 0 else None
        return a / b - 1.0

    @property
    def agrees(self) -> bool:
        rel = self.rel_difference
        inside = False
        if self.interval is not None and _num(self.value) is not None:
            lo, hi = self.interval
            inside = bool(min(lo, hi) <= float(self.value) <= max(lo, hi))
        return bool(inside or (rel is not None and abs(rel) <= self.tolerance))

    def record(self) -> dict:
        rel = self.rel_difference
        lo, hi = self.interval if self.interval is not None else (None, None)
        return {
            "quantity": self.quantity,
            "unit": self.unit,
            "value": _num(self.value),
            "method": self.method,
            "second": _num(self.second),
            "second_method": self.second_method,
            "interval_low": _num(lo),
            "interval_high": _num(hi),
            "rel_difference_pct": None if rel is None else 100.0 * rel,
            "tolerance_pct": 100.0 * self.tolerance,
            "agrees": self.agrees,
            "note": self.note,
        }


@dataclass(frozen=True)
class Table:
    """A table of a report: comparison :class:`Row` objects or plain records.

    Parameters
    ----------
    name : str
        File stem of its CSV (``name.csv``) and its key in ``summary.json``.
    caption : str
        Caption shown above it.
    rows : sequence of Row or of dict
        The rows; plain dicts need ``columns``.
    columns : mapping of str to str, optional
        For plain records: column key -> the line explaining it (the keys are the dict keys,
        in display order). Comparison tables use :data:`ROW_COLUMNS`.
    """

    name: str
    caption: str
    rows: Sequence[Row] | Sequence[Mapping[str, Any]]
    columns: Mapping[str, str] | None = None

    def __post_init__(self) -> None:
        if not re.fullmatch(r"[A-Za-z0-9_\-]+", self.name):
            raise ValueError(f"Table.name = {self.name!r}: use letters, digits, '_' and '-'")
        plain = [r for r in self.rows if not isinstance(r, Row)]
        if plain and self.columns is None:
            raise ValueError(f"table {self.name!r}: plain records need columns=")

    @property
    def comparison(self) -> bool:
        return self.columns is None

    def _row_objects(self) -> list[Row]:
        """The rows of a comparison table: all :class:`Row` (``__post_init__`` rejects plain
        records without ``columns``)."""
        return [r for r in self.rows if isinstance(r, Row)]

    def _plain(self) -> tuple[Mapping[str, str], Sequence[Mapping[str, Any]]]:
        """The columns and the records of a plain table (one with ``columns``: its rows are
        mappings, as the class documents)."""
        assert self.columns is not None
        return self.columns, cast("Sequence[Mapping[str, Any]]", self.rows)

    def records(self) -> list[dict]:
        if self.comparison:
            return [r.record() for r in self._row_objects()]
        columns, rows = self._plain()
        return [{k: jsonable(r.get(k)) for k in columns} for r in rows]

    def to_dataframe(self):
        import pandas as pd

        return pd.DataFrame(self.records())

    def html(self) -> str:
        if self.comparison:
            rows = self._row_objects()
            drop = set()
            if all(r.spread is None for r in rows):
                drop.add("spread")
            if all(not r.note for r in rows):
                drop.add("note")
            if all(not r.case for r in rows):
                drop.add("case")
            heads = [h for h in ROW_COLUMNS if h not in drop]
            body = []
            for r in rows:
                rel = r.rel_difference
                ok = r.paper_in_spread
                cls = " class='good'" if ok else ""
                cells = {
                    "case": r.case,
                    "quantity": r.quantity,
                    "unit": r.unit,
                    "ridelab": fmt(r.ridelab, r.digits),
                    "spread": DASH if r.spread is None else fmt(tuple(r.spread), r.digits),
                    "paper": fmt(r.paper, r.digits),
                    "difference": fmt(r.difference),
                    "rel. difference": _pct(rel),
                    "note": r.note,
                }
                body.append(
                    f"<tr{cls}>"
                    + "".join(f"<td>{html.escape(str(cells[h]))}</td>" for h in heads)
                    + "</tr>"
                )
            explain = {h: ROW_COLUMNS[h] for h in heads}
            if any(r.paper_in_spread for r in rows):
                explain["(green rows)"] = "the paper's value lies inside the spread"
        else:
            columns, records = self._plain()
            heads = list(columns)
            body = [
                "<tr>" + "".join(f"<td>{html.escape(fmt(r.get(k)))}</td>" for k in heads) + "</tr>"
                for r in records
            ]
            explain = dict(columns)
        head = "".join(f"<th>{html.escape(h)}</th>" for h in heads)
        legend = "".join(
            f"<li><b>{html.escape(k)}</b>: {html.escape(v)}</li>" for k, v in explain.items()
        )
        return (
            f"<table id='table-{self.name}'><caption>{html.escape(self.caption)}</caption>"
            f"<thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"
            f"<ul class='columns'>{legend}</ul>"
        )


# ------------------------------------------------------------------------------------ report
_CSS = """
body{font-family:system-ui,sans-serif;max-width:1150px;margin:1em auto;padding:0 1em;
line-height:1.4;color:#222}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;margin-top:1.6em}
table{border-collapse:collapse;font-size:13px;margin:.4em 0}
td,th{border:1px solid #bbb;padding:2px 6px;vertical-align:top}
td{text-align:right}td:first-child,td:nth-child(2),td:last-child{text-align:left}
caption{font-weight:bold;text-align:left;padding:.3em 0}
ul.columns{font-size:12px;color:#555;margin-top:0}
tr.good{background:#e8f6e8}
.confirmed{background:#e3f6e3}.not-reproduced{background:#fde2e2}
.partly{background:#fdf3d6}.not-checkable{background:#eee}
.fail{background:#fde2e2}.pass{background:#e3f6e3}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:13px;color:#333}
nav{background:#f6f6f6;padding:.5em 1em;border:1px solid #ddd}
nav ul{margin:.2em 0}
"""

_CLAIM_COLUMNS = {
    "claim": "what the paper claims",
    "status": "; ".join(f"{k}: {v}" for k, v in STATUS_MEANINGS.items()),
    "reason": "the evidence, with numbers",
}
_CHECK_COLUMNS = {
    "quantity": "the headline number checked",
    "unit": "its unit",
    "value": "the headline value (first method)",
    "method": "how the headline value was computed",
    "second": "the same quantity by an independent second method",
    "second method": "the second method",
    "interval": "confidence interval of the second value (Monte Carlo), – if none",
    "rel. difference": "value / second − 1, in per cent",
    "agrees": "yes when the difference is within the tolerance or the value lies in the interval",
    "note": "what the difference means",
}


def _slug(text: str, taken: set[str]) -> str:
    base = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"
    slug, i = base, 2
    while slug in taken:
        slug, i = f"{base}-{i}", i + 1
    taken.add(slug)
    return slug


def _png_bytes(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return buf.getvalue()


@dataclass
class Report:
    """A study report under construction (see the module docstring).

    Parameters
    ----------
    study : str
        Study name, e.g. ``"seed-004"``.
    title : str
        Page title.
    """

    study: str
    title: str
    blocks: list[tuple[str, Any]] = field(default_factory=list)
    tables: dict[str, Table] = field(default_factory=dict)
    figures: dict[str, tuple[bytes, str]] = field(default_factory=dict)
    claims_list: list[Claim] = field(default_factory=list)
    checks_list: list[Check] = field(default_factory=list)
    computed_items: list[tuple[str, str]] = field(default_factory=list)

    # --- blocks ----------------------------------------------------------------------------
    def heading(self, text: str, level: int = 2) -> Report:
        """A heading (level 2 or 3); it enters the table of contents."""
        if level not in (2, 3):
            raise ValueError(f"heading level = {level!r}: expected 2 or 3")
        self.blocks.append(("heading", (level, text)))
        return self

    def paragraph(self, text: str) -> Report:
        """A paragraph of plain text (escaped)."""
        self.blocks.append(("paragraph", text))
        return self

    def bullets(self, items: Sequence[str]) -> Report:
        """A bullet list of plain-text items."""
        self.blocks.append(("bullets", list(items)))
        return self

    def links(self, items: Sequence[tuple[str, str]]) -> Report:
        """A bullet list of links: (text, relative URL) pairs."""
        self.blocks.append(("links", list(items)))
        return self

    def table(self, table: Table) -> Report:
        """A table (its name must be new in this report)."""
        if table.name in self.tables:
            raise ValueError(f"table {table.name!r} added twice")
        self.tables[table.name] = table
        self.blocks.append(("table", table.name))
        return self

    def figure(self, name: str, fig, caption: str) -> Report:
        """A matplotlib figure (rendered to PNG now and closed) with its caption."""
        if not re.fullmatch(r"[A-Za-z0-9_\-]+", name) or name in self.figures:
            raise ValueError(f"figure name {name!r}: must be new and use letters, digits, _ -")
        if not caption.strip():
            raise ValueError(f"figure {name!r}: a caption is required")
        self.figures[name] = (_png_bytes(fig), caption)
        self.blocks.append(("figure", name))
        return self

    def claims(self, claims: Sequence[Claim], heading: str = "Claims of the paper") -> Report:
        """The claims table (once per report)."""
        self.claims_list.extend(claims)
        self.blocks.append(("claims", heading))
        return self

    def checks(
        self, checks: Sequence[Check], heading: str = "Second-method checks of the headline numbers"
    ) -> Report:
        """The second-method checks (once per report)."""
        self.checks_list.extend(checks)
        self.blocks.append(("checks", heading))
        return self

    def computed(
        self, items: Sequence[tuple[str, str]], heading: str = "How this was computed"
    ) -> Report:
        """The "how this was computed" section: (topic, text) pairs naming presets, inferred
        values, roads and solvers."""
        self.computed_items.extend(items)
        self.blocks.append(("computed", heading))
        return self

    # --- rendering -------------------------------------------------------------------------
    def html(self) -> str:
        """The self-contained page."""
        taken: set[str] = set()
        toc: list[tuple[int, str, str]] = []
        parts: list[str] = []

        def head(level: int, text: str) -> None:
            slug = _slug(text, taken)
            toc.append((level, text, slug))
            parts.append(f"<h{level} id='{slug}'>{html.escape(text)}</h{level}>")

        for kind, payload in self.blocks:
            if kind == "heading":
                head(*payload)
            elif kind == "paragraph":
                parts.append(f"<p>{html.escape(payload)}</p>")
            elif kind == "bullets":
                parts.append(
                    "<ul>" + "".join(f"<li>{html.escape(i)}</li>" for i in payload) + "</ul>"
                )
            elif kind == "links":
                parts.append(
                    "<ul>"
                    + "".join(
                        f"<li><a href='{html.escape(u)}'>{html.escape(t)}</a></li>"
                        for t, u in payload
                    )
                    + "</ul>"
                )
            elif kind == "table":
                parts.append(self.tables[payload].html())
            elif kind == "figure":
                png, caption = self.figures[payload]
                data = base64.b64encode(png).decode("ascii")
                parts.append(
                    f"<figure id='figure-{payload}'><img alt='{html.escape(caption)}' "
                    f"src='data:image/png;base64,{data}'><figcaption><b>{html.escape(payload)}"
                    f"</b> — {html.escape(caption)}</figcaption></figure>"
                )
            elif kind == "claims":
                head(2, payload)
                counts = {s: sum(c.status == s for c in self.claims_list) for s in STATUSES}
                parts.append(
                    "<p>" + html.escape(", ".join(f"{n} {s}" for s, n in counts.items())) + ".</p>"
                )
                parts.append(self._claims_html())
            elif kind == "checks":
                head(2, payload)
                parts.append(self._checks_html())
            elif kind == "computed":
                head(2, payload)
                parts.append(
                    "<dl>"
                    + "".join(
                        f"<dt><b>{html.escape(t)}</b></dt><dd>{html.escape(x)}</dd>"
                        for t, x in self.computed_items
                    )
                    + "</dl>"
                )
        nav = ["<nav><b>Contents</b><ul>"]
        for level, text, slug in toc:
            pad = " style='margin-left:1.5em'" if level == 3 else ""
            nav.append(f"<li{pad}><a href='#{slug}'>{html.escape(text)}</a></li>")
        nav.append("</ul></nav>")
        return (
            "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>{html.escape(self.title)}</title><style>{_CSS}</style></head><body>"
            f"<h1>{html.escape(self.title)}</h1>" + "".join(nav) + "".join(parts) + "</body></html>"
        )

    def _claims_html(self) -> str:
        rows = "".join(
            f"<tr class='{str(c.status).replace(' ', '-')}'><td>{html.escape(c.claim)}</td>"
            f"<td>{html.escape(str(c.status))}</td><td>{html.escape(c.full_reason())}</td></tr>"
            for c in self.claims_list
        )
        legend = "".join(
            f"<li><b>{k}</b>: {html.escape(v)}</li>" for k, v in _CLAIM_COLUMNS.items()
        )
        return (
            "<table id='claims'><caption>Each claim of the paper and ridelab's finding"
            "</caption><thead><tr><th>claim</th><th>status</th><th>reason</th></tr></thead>"
            f"<tbody>{rows}</tbody></table><ul class='columns'>{legend}</ul>"
        )

    def _checks_html(self) -> str:
        rows = []
        for c in self.checks_list:
            rel = c.rel_difference
            cells = [
                c.quantity,
                c.unit,
                fmt(c.value),
                c.method,
                fmt(c.second),
                c.second_method,
                DASH if c.interval is None else fmt(tuple(c.interval)),
                DASH if rel is None else f"{100 * rel:+.2f} %",
                "yes" if c.agrees else "no",
                c.note,
            ]
            cls = "pass" if c.agrees else "fail"
            rows.append(
                f"<tr class='{cls}'>"
                + "".join(f"<td>{html.escape(str(x))}</td>" for x in cells)
                + "</tr>"
            )
        head = "".join(f"<th>{html.escape(k)}</th>" for k in _CHECK_COLUMNS)
        legend = "".join(
            f"<li><b>{k}</b>: {html.escape(v)}</li>" for k, v in _CHECK_COLUMNS.items()
        )
        return (
            "<table id='checks'><caption>Every headline number by a second method</caption>"
            f"<thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"
            f"<ul class='columns'>{legend}</ul>"
        )

    def summary(self, extra: Mapping[str, Any] | None = None) -> dict:
        """The JSON summary: tables, claims, checks, the computed section and ``extra``."""
        out = {
            "study": self.study,
            "title": self.title,
            **dict(extra or {}),
            "claims": [c.record() for c in self.claims_list],
            "claims_count": {s: sum(c.status == s for c in self.claims_list) for s in STATUSES},
            "checks": [c.record() for c in self.checks_list],
            "checks_agree": all(c.agrees for c in self.checks_list),
            "tables": {n: t.records() for n, t in self.tables.items()},
            "how_computed": dict(self.computed_items),
            "figures": {n: cap for n, (_, cap) in self.figures.items()},
        }
        return jsonable(out)

    def write(self, outdir: str | Path, extra: Mapping[str, Any] | None = None) -> dict:
        """Write ``report.html``, ``summary.json``, ``<table>.csv`` and ``<figure>.png`` into
        ``outdir`` (created); returns ``{name: Path}`` with ``"report"`` and ``"summary"``."""
        from ridelab.io.files import atomic_path, write_text_atomic

        outdir = Path(outdir)
        outdir.mkdir(parents=True, exist_ok=True)
        paths: dict[str, Path] = {}
        for name, table in self.tables.items():
            p = outdir / f"{name}.csv"
            with atomic_path(p) as tmp:
                table.to_dataframe().to_csv(tmp, index=False)
            paths[name] = p
        for name, (png, _) in self.figures.items():
            p = outdir / f"{name}.png"
            with atomic_path(p) as tmp:
                tmp.write_bytes(png)
            paths[name] = p
        paths["summary"] = write_text_atomic(
            outdir / "summary.json", json.dumps(self.summary(extra), indent=2, allow_nan=False)
        )
        paths["report"] = write_text_atomic(outdir / "report.html", self.html())
        return paths
