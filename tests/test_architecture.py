"""DESIGN §1 import rule: model and road import no analysis; analyses import no io/plot/cli."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "ridelab"
ANALYSES = {"spectral", "simulate", "nonlinear", "comfort", "sweep"}
EDGES = {"io", "plot", "cli"}
FORBIDDEN = {
    "model": ANALYSES | EDGES | {"road"},
    "road": ANALYSES | EDGES | {"model"},
    **{a: EDGES for a in ANALYSES},
}


def _imports(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            yield node.module
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names)


def test_layers_respect_the_import_rule():
    bad = []
    for layer, forbidden in FORBIDDEN.items():
        for path in (SRC / layer).rglob("*.py"):
            for mod in _imports(path):
                parts = mod.split(".")
                if parts[0] == "ridelab" and len(parts) > 1 and parts[1] in forbidden:
                    # result objects may draw themselves: plot imported lazily inside .plot()
                    bad.append(f"{path.relative_to(SRC)} imports {mod}")
    assert not bad, "\n".join(bad)
