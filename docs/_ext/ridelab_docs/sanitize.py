"""Rewrite mentions of project-internal documents in docstrings shown on the site.

Some of ridelab's docstrings point to its design notes (``DESIGN §5``) or to the developers'
reconstruction of the seed papers (``reference §1.2``), which a reader of the documentation does
not have. Everything generated from the code goes through :func:`sanitize`:

- a design-note pointer about conventions or output names becomes a link to the conventions page,
  one about roads a link to the roads page, any other is dropped;
- a pointer to a section of the reconstruction is dropped when it is a parenthetical aside, and
  otherwise reads "the developers' reconstruction of the seed papers", which the seed-papers page
  explains.
- a pointer to the table of nonlinear reference values (computed independently, each by two
  methods; the validation page describes them) is dropped when it is an aside and otherwise
  reads "the independently computed reference values".

``tests/docs`` checks that no such pointer survives in the built HTML.
"""

from __future__ import annotations

import re

_SEC = r"§\s*\d+(?:\.\d+)*(?:\s*[–-]\s*\d+(?:\.\d+)*)?"
_SECS = rf"{_SEC}(?:\s*,\s*{_SEC})*"
_DESIGN = r"DESIGN(?:\.md)?"
_NONLINEAR_REF = r"(?:\.\./)?shared/reference/nonlinear-references\.md"

#: design-note section -> page that covers it for a reader of the docs
DESIGN_PAGES = {
    "2": "/conventions",
    "3": "/analyses/roads",
    "5": "/conventions",
    "6": "/conventions",
}

RECONSTRUCTION = "the developers' reconstruction of the seed papers"


def _design_link(match: re.Match) -> str:
    first = re.search(r"\d+", match.group("secs"))
    page = DESIGN_PAGES.get(first.group(0) if first else "")
    return f" (see :doc:`{page}`)" if page else ""


_RULES: list[tuple[re.Pattern, object]] = [
    # "See DESIGN.md §4 (comfort) and the reference §0.3–0.4, §4.4." on a line of its own
    (re.compile(rf"^[ \t]*See {_DESIGN}\s+§[^\n]*\n?", re.M), ""),
    # "ridelab.cli — see DESIGN.md §1."
    (re.compile(rf"\s+—\s+see {_DESIGN}\s+{_SECS}"), ""),
    # "(DESIGN §7 writes ``rl.simulate(...)``)"
    (re.compile(rf"\({_DESIGN}\s+{_SECS}\s+writes\s+"), "(the public API writes "),
    # "(DESIGN §5)", "(DESIGN §3, §6)"
    (re.compile(rf"\s*\((?:see\s+)?{_DESIGN}\s+(?P<secs>{_SECS})\)"), _design_link),
    # "(DESIGN §2: front ..." -> "(front ..."
    (re.compile(rf"\({_DESIGN}\s+{_SECS}:\s*"), "("),
    # "as in DESIGN §5" and any other bare mention
    (re.compile(rf"\s*\b(?:as\s+in\s+)?{_DESIGN}\s+(?P<secs>{_SECS})"), _design_link),
    # the nonlinear reference values (a table of values computed independently, each by two
    # methods; :doc:`/validation` says so): "(``../shared/reference/nonlinear-references.md``)"
    # and "(../shared/reference/nonlinear-references.md)" as asides are dropped, "the reference
    # values of ``…``" reads "the independently computed reference values"
    (re.compile(rf"\s*\((?:see\s+)?(?:``)?{_NONLINEAR_REF}(?:``)?\)"), ""),
    (
        re.compile(rf"\breference values of\s+(?:``)?{_NONLINEAR_REF}(?:``)?"),
        "independently computed reference values",
    ),
    (re.compile(rf"(?:``)?{_NONLINEAR_REF}(?:``)?"), "the independently computed reference values"),
    # "``shared/reference/seeds-reference.md``"
    (
        re.compile(r"``(?:\.\./)?shared/reference/[\w.-]+``"),
        "the seed papers (see :doc:`/seed_papers`)",
    ),
    # "(reference set F)": a parameter set of the reconstruction, named by its letter
    (re.compile(r"\s*\((?:the\s+)?reference\s+set\s+[A-Z]\)"), ""),
    (
        re.compile(r"\b(?:the\s+)?reference\s+set\s+([A-Z])\b"),
        r"set \1 of " + "the developers' reconstruction of the seed papers",
    ),
    # "(reference §4.4)", "(the reference §1.2)"
    (re.compile(rf"\s*\((?:the\s+)?reference\s+{_SECS}\)"), ""),
    # "(ISO 8608 Table 1, reference §0.1)", "(Wong; reference §0.2)"
    (re.compile(rf"\s*[;,]\s*(?:the\s+)?reference\s+{_SECS}(?=\))"), ""),
    # "The reference (§1.4) scanned" at the start of a sentence
    (
        re.compile(rf"\bThe\s+reference\s*(?:\(\s*{_SECS}\s*\)|{_SECS})"),
        RECONSTRUCTION.capitalize(),
    ),
    # "the reference (§1.4)", "the reference §1.2", "reference §1.2"
    (re.compile(rf"\b(?:[Tt]he\s+)?reference\s*(?:\(\s*{_SECS}\s*\)|{_SECS})"), RECONSTRUCTION),
    # anything left: a bare section sign with a number
    (re.compile(rf"\s*\(\s*{_SECS}\s*\)"), ""),
]


def sanitize(text: str) -> str:
    """``text`` with pointers to internal documents rewritten (see the module docstring)."""
    for pattern, repl in _RULES:
        text = pattern.sub(repl, text)
    return text


def sanitize_lines(lines: list[str]) -> None:
    """In-place :func:`sanitize` of a docstring given as lines (autodoc's event signature)."""
    new = sanitize("\n".join(lines)).split("\n")
    lines[:] = new


def process_docstring(app, what, name, obj, options, lines) -> None:
    """``autodoc-process-docstring`` handler."""
    sanitize_lines(lines)
