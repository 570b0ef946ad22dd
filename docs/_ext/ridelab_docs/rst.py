"""Small helpers to write reStructuredText from code and parse it inside a directive."""

from __future__ import annotations

import inspect
import math
from collections.abc import Iterable, Sequence

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles


def literal(text: object) -> str:
    """``text`` as an inline literal (safe for any content without backquotes)."""
    s = str(text)
    if not s:
        return ""
    if "`" in s:
        return escape(s)
    return f"``{s}``"


def escape(text: object) -> str:
    """Escape inline markup characters of plain text."""
    s = str(text)
    for ch in ("\\", "*", "`", "|", "_"):
        s = s.replace(ch, "\\" + ch)
    return s


def one_line(text: str) -> str:
    """Collapse whitespace (table cells must be one line)."""
    return " ".join(str(text).split())


def summary_line(obj: object) -> str:
    """First sentence-ish line of an object's docstring (its numpydoc summary)."""
    doc = inspect.getdoc(obj) or ""
    first = doc.strip().split("\n\n", 1)[0]
    return one_line(first)


def number(value: object) -> str:
    """A parameter value as shown in tables: floats with up to 6 significant digits."""
    if value is None:
        return "None"
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, float):
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        if value == int(value) and abs(value) < 1e7:
            return f"{value:.1f}"
        return f"{value:.6g}"
    return str(value)


def list_table(
    header: Sequence[str],
    rows: Iterable[Sequence[str]],
    *,
    widths: Sequence[int] | None = None,
    classes: str = "",
) -> list[str]:
    """A ``list-table`` directive; cells are RST inline text (one line each)."""
    out = [".. list-table::", "   :header-rows: 1"]
    if widths:
        out.append("   :widths: " + " ".join(str(w) for w in widths))
    if classes:
        out.append(f"   :class: {classes}")
    out.append("")
    for row in [list(header), *rows]:
        for i, cell in enumerate(row):
            lead = "   * - " if i == 0 else "     - "
            out.append(lead + (one_line(cell) or "\\ "))
    out.append("")
    return out


def indent(lines: Iterable[str], n: int = 3) -> list[str]:
    pad = " " * n
    return [pad + line if line.strip() else "" for line in lines]


class GeneratedRST(SphinxDirective):
    """Base class: subclasses return RST lines from :meth:`lines`; they are parsed in place."""

    def lines(self) -> list[str]:  # pragma: no cover - abstract
        raise NotImplementedError

    def run(self) -> list[nodes.Node]:
        text = self.lines()
        source = f"<{self.name} directive in {self.env.docname}>"
        content = StringList(text, source=source)
        node = nodes.section() if self._titles() else nodes.container()
        node.document = self.state.document
        nested_parse_with_titles(self.state, content, node)
        return list(node.children)

    def _titles(self) -> bool:
        return True
