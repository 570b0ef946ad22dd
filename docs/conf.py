"""Sphinx configuration of ridelab's documentation (built offline by ``make docs``)."""

from __future__ import annotations

import os
import sys
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # the gallery runs headless

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import ridelab  # noqa: E402

project = "ridelab"
author = "the ridelab developers"
copyright = "the ridelab developers, BSD-3-Clause"  # noqa: A001 - Sphinx's name
release = version = ridelab.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "sphinx-mathjax-offline",  # MathJax served from _static: pages render without a network
    "ridelab_docs",
]

exclude_patterns = ["_build", "gallery"]
templates_path: list[str] = []
html_static_path = ["_static"]
html_css_files = ["ridelab.css"]

# --- ridelab_docs (docs/_ext/ridelab_docs) ----------------------------------------------------
ridelab_api_roots = ["ridelab"]
# public but not re-exported at the top: the scenario schema, and the results of the periodic
# analyses with the parts they hold (SweepBranch, Jump, Attractor), which no return annotation
# reaches
ridelab_api_extra = ["ridelab.io.scenario"]
# the repository (for examples/*.toml and the test modules' titles); overridable so that the
# docs can be built from a copy of docs/ (tests/docs/test_docs_build.py does)
ridelab_repo_root = os.environ.get("RIDELAB_REPO_ROOT", str(HERE.parent))
ridelab_agreement_dir = os.environ.get("RIDELAB_AGREEMENT_DIR", str(HERE / "_build" / "agreement"))

# --- autodoc / numpydoc -----------------------------------------------------------------------
autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "none"  # numpydoc sections carry the types and units
autodoc_inherit_docstrings = True
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

# --- sphinx-gallery: the examples run on every build, so the gallery is also a test ----------
sphinx_gallery_conf = {
    "examples_dirs": "gallery",
    "gallery_dirs": "auto_gallery",
    "filename_pattern": r"/plot_",
    "ignore_pattern": r"__init__\.py",
    "abort_on_example_error": True,
    "run_stale_examples": True,  # run every example on every build, not only changed ones
    "download_all_examples": False,
    "remove_config_comments": True,
    "min_reported_time": 1,
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "within_subsection_order": "FileNameSortKey",
    "show_memory": False,
    "write_computation_times": False,  # its page loads sorting scripts from a CDN
    "capture_repr": ("__repr__",),
    "first_notebook_cell": None,
}

# --- HTML ---------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"ridelab {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "header_links_before_dropdown": 7,
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
    "secondary_sidebar_items": ["page-toc"],
}
# the section navigation only where a section has pages; elsewhere the tables get the width
html_sidebars = {
    page: []
    for page in (
        "index",
        "getting_started",
        "conventions",
        "scenario",
        "validation",
        "seed_papers",
        "models/*",
    )
}
html_show_sourcelink = False
html_copy_source = False

# numba's first-call compile and matplotlib's font cache print nothing we want as warnings
warnings.filterwarnings("ignore", message="Matplotlib is currently using agg")
