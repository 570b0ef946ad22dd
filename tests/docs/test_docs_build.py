"""The documentation builds offline with warnings as errors, from a copy of ``docs/``.

Slow (about a minute: the gallery runs): ``pytest -m slow tests/docs``; ``make docs`` builds it in
``docs/_build/html`` with the validation matrix filled in.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
GENERATED = ("_build", "auto_gallery", "api/generated", "sg_execution_times.rst")


def _missing_docs_extra() -> str | None:
    for module in ("sphinx", "numpydoc", "sphinx_gallery", "pydata_sphinx_theme"):
        try:
            __import__(module)
        except ImportError:
            return module
    return None


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    missing = _missing_docs_extra()
    if missing:
        pytest.skip(
            f"{missing} is not installed: the docs extra (pip install -e '.[docs]') is needed"
        )
    tmp = tmp_path_factory.mktemp("docs")
    src = tmp / "docs"
    shutil.copytree(ROOT / "docs", src, ignore=shutil.ignore_patterns(*GENERATED))
    for name in GENERATED:
        shutil.rmtree(src / name, ignore_errors=True)
    out = tmp / "html"
    env = dict(os.environ)
    env.update(RIDELAB_REPO_ROOT=str(ROOT), RIDELAB_AGREEMENT_DIR=str(tmp / "no-records"))
    env.setdefault("MPLBACKEND", "Agg")
    cmd = [
        sys.executable,
        "-m",
        "sphinx",
        "-W",
        "--keep-going",
        "-q",
        "-b",
        "html",
        str(src),
        str(out),
    ]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=1200)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    return out


def _text(path: Path) -> str:
    return re.sub(r"<[^>]+>", " ", path.read_text(encoding="utf-8"))


def test_pages_exist(built):
    for page in (
        "index.html",
        "getting_started.html",
        "analyses/random_response.html",
        "analyses/equivalent_linearization.html",
        "analyses/assembled_system.html",
        "analyses/periodic.html",
        "analyses/harmonic_balance.html",
        "api/generated/ridelab.results.html",
        "architecture.html",
        "models/elements.html",
        "models/presets.html",
        "scenario.html",
        "validation.html",
        "api/generated/ridelab.road.html",
        "auto_gallery/index.html",
    ):
        assert (built / page).is_file(), page


def test_gallery_ran(built):
    examples = sorted(p.stem for p in (ROOT / "docs" / "gallery").glob("plot_*.py"))
    assert len(examples) >= 6
    for name in examples:
        page = built / "auto_gallery" / f"{name}.html"
        assert page.is_file(), name
        assert "sphx-glr-single-img" in page.read_text(encoding="utf-8"), f"{name}: no figure"


def test_catalogues_follow_the_code(built):
    import ridelab as rl
    from ridelab.model import ELEMENT_TYPES

    presets = _text(built / "models" / "presets.html")
    for name in rl.presets():
        assert name in presets, name
    elements = _text(built / "models" / "elements.html")
    for cls in ELEMENT_TYPES:
        assert cls.__name__ in elements, cls


def test_matrix_without_records_says_so(built):
    assert "No agreement records were found" in _text(built / "validation.html")


def test_no_pointer_to_internal_documents(built):
    bad = {}
    for page in built.rglob("*.html"):
        text = _text(page)
        m = re.search(r"DESIGN\.md|DESIGN §|reference §|§\s*\d|shared/reference", text)
        if m:
            bad[str(page.relative_to(built))] = text[max(0, m.start() - 60) : m.end() + 40]
    assert bad == {}


def test_offline_assets(built):
    """MathJax is served locally, so equations render without a network."""
    page = (built / "analyses" / "random_response.html").read_text(encoding="utf-8")
    assert "_static/mathjax/tex-chtml.js" in page
    assert (built / "_static" / "mathjax" / "tex-chtml.js").is_file()
