"""The import rule of the layers, enforced on the source tree.

- ``model`` and ``road`` import no analysis (the model's compiled backend, ``kernels``, is
  reached lazily through ``AssembledSystem.kernel``);
- ``kernels`` imports only ``model`` (and the shared ``errors``/``validation``);
- ``results`` imports no analysis (it may draw itself through ``plot`` and compute comfort
  metrics, lazily);
- analyses import no edge (``io``, ``plot``, ``cli``, ``studies``);
- nothing imports ``studies`` but ``cli``.
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "ridelab"
ANALYSES = {"spectral", "timedomain", "nonlinear", "comfort", "sweep"}
EDGES = {"io", "plot", "cli", "studies"}
FORBIDDEN = {
    "model": ANALYSES | EDGES | {"road", "results"},
    "road": ANALYSES | EDGES | {"model", "kernels", "results"},
    "kernels": ANALYSES | EDGES | {"road", "results"},
    "results": (ANALYSES - {"comfort"}) | (EDGES - {"plot"}),
    **{a: EDGES for a in ANALYSES},
    "io": {"studies"},
    "plot": {"studies"},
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
                    bad.append(f"{path.relative_to(SRC)} imports {mod}")
    assert not bad, "\n".join(bad)


def test_no_element_class_tests_or_code_thresholds_outside_the_registry():
    """Element roles come from the contract and the registry, not from class tests."""
    bad = []
    for path in SRC.rglob("*.py"):
        if path.name == "registry.py":
            continue
        text = path.read_text()
        for needle in ("isinstance(e, BoucWenSpring", "isinstance(e, Tyre", "type_code >=",
                       "isinstance(el, BoucWenSpring", "isinstance(el, Tyre"):  # fmt: skip
            if needle in text:
                bad.append(f"{path.relative_to(SRC)}: {needle}")
    assert not bad, "\n".join(bad)
