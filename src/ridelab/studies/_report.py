"""A small HTML report builder for the studies (a shared report builder will replace it)."""

from __future__ import annotations

import html
from pathlib import Path

__all__ = ["Report", "jsonable"]

_STYLE = (
    "body{font-family:sans-serif;max-width:1150px;margin:auto;line-height:1.35}"
    "table{border-collapse:collapse;font-size:13px;margin:6px 0}"
    "td,th{border:1px solid #bbb;padding:3px 6px;vertical-align:top;text-align:left}"
    ".confirmed{background:#e3f6e3}.partly{background:#fff6d6}"
    ".not-reproduced{background:#fde2e2}.caveat{background:#e8eefc}"
    ".agrees{background:#e3f6e3}.disagrees{background:#fde2e2}"
    "img{max-width:100%;border:1px solid #ddd;margin:6px 0}"
)


class Report:
    """Sections of headings, paragraphs, tables and figures, written as one HTML page."""

    def __init__(self, title: str) -> None:
        self.title = title
        self.parts: list[str] = [f"<h1>{html.escape(title)}</h1>"]

    def heading(self, text: str) -> None:
        self.parts.append(f"<h2>{html.escape(text)}</h2>")

    def paragraph(self, text: str) -> None:
        self.parts.append(f"<p>{html.escape(text)}</p>")

    def bullets(self, items) -> None:
        self.parts.append("<ul>" + "".join(f"<li>{html.escape(str(i))}</li>" for i in items)
                          + "</ul>")  # fmt: skip

    def table(self, rows: list[dict], *, row_class: str | None = None) -> None:
        """A table of dictionaries (keys = columns); ``row_class`` names the key whose value
        (spaces as dashes) is each row's CSS class."""
        if not rows:
            return
        cols = list(rows[0])
        head = "".join(f"<th>{html.escape(str(c))}</th>" for c in cols)
        body = []
        for r in rows:
            cls = f" class='{str(r[row_class]).replace(' ', '-')}'" if row_class else ""
            cells = "".join(f"<td>{html.escape(_fmt(r[c]))}</td>" for c in cols)
            body.append(f"<tr{cls}>{cells}</tr>")
        self.parts.append(f"<table><tr>{head}</tr>{''.join(body)}</table>")

    def figure(self, path: Path, caption: str) -> None:
        self.parts.append(f"<figure><img src='{html.escape(Path(path).name)}'>"
                          f"<figcaption>{html.escape(caption)}</figcaption></figure>")  # fmt: skip

    def write(self, path: Path) -> Path:
        path = Path(path)
        path.write_text(
            "<!DOCTYPE html><html><head><meta charset='utf-8'>"
            f"<title>{html.escape(self.title)}</title><style>{_STYLE}</style></head><body>"
            + "\n".join(self.parts) + "</body></html>",
            encoding="utf-8",
        )
        return path


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.5g}"
    return str(v)


def jsonable(x):
    """``x`` with numpy scalars as Python numbers and non-finite floats as None (JSON)."""
    import math

    import numpy as np

    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x
