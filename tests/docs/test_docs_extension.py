"""The documentation's Sphinx extension (``docs/_ext/ridelab_docs``) without a full build."""

from __future__ import annotations

import ast
import json
import re
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

pytest.importorskip("sphinx", reason="the docs extra (pip install -e '.[docs]') is not installed")
pytest.importorskip("numpydoc", reason="the docs extra (pip install -e '.[docs]') is not installed")

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))

from ridelab_docs import api, matrix, schema  # noqa: E402
from ridelab_docs.sanitize import sanitize  # noqa: E402

INTERNAL = re.compile(r"DESIGN|§|shared/|seeds-reference")


def _docstrings():
    for path in sorted((ROOT / "src" / "ridelab").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef):
                doc = ast.get_docstring(node)
                if doc:
                    yield f"{path.name}:{getattr(node, 'name', '<module>')}", doc


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Output names (DESIGN §5); default", "Output names (see :doc:`/conventions`); default"),
        ("descriptions (DESIGN §3).", "descriptions (see :doc:`/analyses/roads`)."),
        ("Presets (DESIGN §7).", "Presets."),
        ("ridelab.io — see DESIGN.md §1.", "ridelab.io."),
        ("Seed 003 eq. (36) (reference §4.4); the", "Seed 003 eq. (36); the"),
        ("(ISO 8608 Table 1, reference §0.1).", "(ISO 8608 Table 1)."),
        ("(Wong; reference §0.2).", "(Wong)."),
        ("the car (reference set F) and", "the car and"),
        ("runs of it (../shared/reference/nonlinear-references.md).", "runs of it."),
        ("the table (``../shared/reference/nonlinear-references.md``): x", "the table: x"),
        (
            "closed forms and reference values of ``../shared/reference/nonlinear-references.md``.",
            "closed forms and independently computed reference values.",
        ),
    ],
)
def test_sanitize_rewrites_internal_pointers(text, expected):
    assert sanitize(text) == expected


def test_no_docstring_keeps_an_internal_pointer_after_sanitize():
    left = {
        where: m.group(0) for where, doc in _docstrings() if (m := INTERNAL.search(sanitize(doc)))
    }
    assert left == {}


def test_api_pages_cover_every_public_name():
    pages = api.namespaces(["ridelab"], ["ridelab.io.scenario"])
    for ns in ("ridelab", "ridelab.model", "ridelab.road", "ridelab.comfort", "ridelab.errors"):
        assert ns in pages
    registry = api.Registry(pages)
    import importlib

    for ns in pages:
        text = api.page(ns, registry)
        for name in api.public_names(importlib.import_module(ns)):
            assert f"{ns}.{name}" in text or f"<{ns}.{name}>" in text or f"`{name} <" in text, (
                ns,
                name,
            )


def test_api_pages_document_the_nonlinear_layer():
    """The assembled system, the kernels, the option objects and the periodic and
    harmonic-balance analyses with their results (conf.py's ``ridelab_api_extra``)."""
    pages = api.namespaces(["ridelab"], ["ridelab.io.scenario"])
    for ns in ("ridelab.nonlinear", "ridelab.kernels", "ridelab.results", "ridelab.options"):
        assert ns in pages, ns
    registry = api.Registry(pages)
    top = api.page("ridelab", registry)
    for name in ("assemble", "periodic_response", "sweep_response", "basins",
                 "harmonic_balance", "continuation"):  # fmt: skip
        assert f".. autofunction:: ridelab.{name}" in top, name
    for name in ("AssembledSystem", "PeriodicOrbit", "Branch"):
        assert f".. autoclass:: ridelab.{name}" in top, name
    results = api.page("ridelab.results", registry)
    for name in ("PeriodicResult", "SweepResult", "SweepBranch", "Jump", "RegimeMapResult",
                 "BasinsResult", "Attractor"):  # fmt: skip
        assert f".. autoclass:: ridelab.results.{name}" in results, name
    # documented once: the top page links the periodic results instead of repeating them
    assert ".. autoclass:: ridelab.results.PeriodicResult" not in top
    nonlinear = api.page("ridelab.nonlinear", registry)
    for name in ("regime_map", "lyapunov_spectrum", "shooting", "switch_branch",
                 "harmonic_convergence"):  # fmt: skip
        assert f".. autofunction:: ridelab.nonlinear.{name}" in nonlinear, name


def test_scenario_schema_has_a_table_per_toml_table():
    from ridelab.io.scenario import Scenario

    text = "\n".join(schema.schema_lines(Scenario.model_json_schema()))
    for table in ("[vehicle]", "[road]", "[modes]", "[frf]", "[random]", "[simulate]", "[sweep]"):
        assert f"``{table}``" in text, table
    assert "``preset``" in text and "*required*" in text


def _app(tmp_path, records_dir):
    config = SimpleNamespace(ridelab_agreement_dir=str(records_dir), ridelab_repo_root=str(ROOT))
    return SimpleNamespace(config=config, srcdir=str(tmp_path))


def test_matrix_says_so_when_there_are_no_records(tmp_path):
    text = "\n".join(matrix.matrix_lines(_app(tmp_path, tmp_path / "none"), "validation"))
    assert "No agreement records were found" in text


def test_matrix_renders_records_with_their_outcome(tmp_path):
    test = "tests/validation/test_method_cross_checks.py::test_wk_weighting_equals_annex_a"
    lines = [
        {
            "kind": "agreement",
            "check": "Wk analog",
            "achieved": 1e-15,
            "tolerance": 1e-9,
            "reference": "Annex A",
            "metric": "rel.",
            "test": test,
            "time": 1.0e9,
            "group": None,
        },
        {"kind": "outcome", "test": test, "outcome": "passed", "duration": 0.1},
    ]
    (tmp_path / "r.jsonl").write_text("\n".join(json.dumps(x) for x in lines))
    text = "\n".join(matrix.matrix_lines(_app(tmp_path, tmp_path), "validation"))
    assert "Wk analog" in text and "✔ passed" in text and "``1e-15``" in text
    assert "Independent methods against each other" in text  # the test module's docstring


def test_matrix_status_flags_failures():
    rec = {"achieved": 2.0, "tolerance": 1.0}
    assert matrix._status(rec, {"outcome": "passed"}) == ("✘ above tolerance", False)
    assert matrix._status({"achieved": 0.5, "tolerance": 1.0}, {"outcome": "failed"})[1] is False
    assert matrix._status({"achieved": 0.5, "tolerance": 1.0}, {"outcome": "passed"})[1] is True
