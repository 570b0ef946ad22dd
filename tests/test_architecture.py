"""The import rule of the layers, enforced on the source tree.

- ``model`` and ``road`` import no analysis (the model's compiled backend, ``kernels``, is
  reached lazily through ``AssembledSystem.kernel``);
- ``kernels`` imports only ``model`` (and the shared ``errors``/``validation``);
- ``integrators`` (the integrator strategies every time-domain analysis takes) imports only
  the seam (``model``, ``road``, ``kernels``) and the neutral modules;
- ``results`` imports no analysis (it may draw itself through ``plot`` and compute comfort
  metrics, lazily);
- analyses (``spectral``, ``timedomain``, ``nonlinear``, ``comfort``) import no other
  analysis, no design layer and no edge (``io``, ``plot``, ``cli``, ``studies``): they meet
  only in the seam (``model.assemble``) and in the neutral modules below them (``errors``,
  ``validation``, ``options``, ``progress``, ``threads``, and ``sweep``, the executor runner),
  which import nothing of ridelab's above them;
- the design layers (``crosscheck``, ``control``, ``optimization``) may compose analyses; no
  analysis imports them;
- nothing imports ``studies`` but ``cli``.

``comfort`` is the one analysis the others may use: it is a library of metrics (ISO 2631
weightings, a_w, VDV) on PSDs and time histories, not a solver.
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "ridelab"
ANALYSES = {"spectral", "timedomain", "nonlinear", "comfort"}
DESIGN = {"crosscheck", "control", "optimization"}
EDGES = {"io", "plot", "cli", "studies"}
NEUTRAL = {"errors", "validation", "options", "progress", "threads", "sweep", "intervals",
           "guards"}
FORBIDDEN = {
    "model": ANALYSES | DESIGN | EDGES | {"road", "results"},
    "road": ANALYSES | DESIGN | EDGES | {"model", "kernels", "results"},
    "kernels": ANALYSES | DESIGN | EDGES | {"road", "results"},
    "results": (ANALYSES - {"comfort"}) | DESIGN | (EDGES - {"plot"}),
    "integrators": ANALYSES | DESIGN | EDGES | {"results"},  # strategies below the analyses
    **{a: (ANALYSES - {a, "comfort"}) | DESIGN | EDGES for a in ANALYSES},
    **{d: EDGES for d in DESIGN},
    **{n: ANALYSES | DESIGN | EDGES | {"model", "road", "kernels", "results"} for n in NEUTRAL},
    "io": {"studies"},
    "plot": {"studies"},
}


def _sources(layer: str):
    folder = SRC / layer
    if folder.is_dir():
        return sorted(folder.rglob("*.py"))
    module = SRC / f"{layer}.py"
    return [module] if module.exists() else []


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
        for path in _sources(layer):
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


def test_every_layer_is_known():
    """A new top-level module or package must be given a place in the rule above."""
    known = ANALYSES | DESIGN | EDGES | NEUTRAL | {"model", "road", "kernels", "results",
                                                    "integrators"}
    found = {p.stem for p in SRC.glob("*.py") if p.stem != "__init__"}
    found |= {p.name for p in SRC.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert found <= known, f"layers without a rule: {sorted(found - known)}"


def _module_graph():
    """Module -> the ridelab modules it imports (at any depth: a function-level import is an
    edge too). A package ``__init__`` that re-exports is left out: it is where circles may
    close."""
    mods = {}
    for path in SRC.rglob("*.py"):
        parts = path.relative_to(SRC.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            continue
        mods[".".join(parts)] = path
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for name, path in mods.items():
        for node in ast.walk(ast.parse(path.read_text())):
            targets = []
            if isinstance(node, ast.ImportFrom) and node.module:
                targets = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            graph[name].update(t for t in targets if t in mods and t != name)
    return graph


def test_no_import_circles_outside_package_inits():
    graph = _module_graph()
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    circles = []

    def visit(v: str) -> None:  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                circles.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    assert not circles, "import circles:\n" + "\n".join(" <-> ".join(c) for c in circles)


#: the seed studies' report layouts (a page of tables, claims and figures), exempt from the
#: function length rule
REPORT_LAYOUTS = {"build_report", "_claims", "claims_of"}


def test_no_long_files_or_functions_outside_the_study_reports():
    """Files stay under 800 lines and functions under 120 (the seed studies' report layouts
    excepted)."""
    bad = []
    for path in SRC.rglob("*.py"):
        text = path.read_text()
        rel = path.relative_to(SRC)
        if len(text.splitlines()) > 800:
            bad.append(f"{rel}: {len(text.splitlines())} lines")
        for node in ast.walk(ast.parse(text)):
            if rel.parts[0] == "studies" and getattr(node, "name", "") in REPORT_LAYOUTS:
                continue
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                n = node.end_lineno - node.lineno + 1
                if n > 120:
                    bad.append(f"{rel}:{node.lineno} {node.name}: {n} lines")
    assert not bad, "\n".join(bad)
