"""Sphinx extension of ridelab's documentation: pages generated from the code at build time.

- ``api``: API reference pages from the packages' ``__all__`` lists;
- ``.. ridelab-elements::`` / ``.. ridelab-presets::``: element and preset catalogues;
- ``.. ridelab-scenario-schema::``: the scenario schema from the pydantic models;
- ``.. ridelab-validation-matrix::``: the agreement the validation tests recorded;
- ``.. ridelab-road-classes::``, ``.. ridelab-weightings::``, ``.. ridelab-comfort-bands::``,
  ``.. ridelab-output-kinds::``:
  reference tables from the library's constants;
- ``sanitize``: pointers to project-internal notes are rewritten in every docstring shown.

Pages using these directives are re-read on every build (their content follows the code and the
test records, not their source file).
"""

from __future__ import annotations

from pathlib import Path

from . import api, sanitize
from .catalogue import ElementCatalogue, PresetCatalogue
from .matrix import ValidationMatrix
from .schema import ScenarioSchema
from .tables import ComfortBands, OutputKinds, RoadClasses, Weightings

DIRECTIVES = {
    "ridelab-elements": ElementCatalogue,
    "ridelab-presets": PresetCatalogue,
    "ridelab-scenario-schema": ScenarioSchema,
    "ridelab-validation-matrix": ValidationMatrix,
    "ridelab-road-classes": RoadClasses,
    "ridelab-weightings": Weightings,
    "ridelab-comfort-bands": ComfortBands,
    "ridelab-output-kinds": OutputKinds,
}


def _generated_pages(app, env, added, changed, removed):
    """``env-get-outdated``: every page that uses one of the directives above."""
    srcdir = Path(app.srcdir)
    out = []
    for docname in env.found_docs:
        path = srcdir / f"{docname}.rst"
        if path.exists() and any(
            f".. {d}::" in path.read_text(encoding="utf-8") for d in DIRECTIVES
        ):
            out.append(docname)
    return out


def setup(app):
    app.add_config_value("ridelab_api_roots", ["ridelab"], "env")
    app.add_config_value("ridelab_api_extra", [], "env")
    app.add_config_value("ridelab_repo_root", str(Path(app.srcdir).parent), "env")
    app.add_config_value("ridelab_agreement_dir", "", "env")
    for name, cls in DIRECTIVES.items():
        app.add_directive(name, cls)
    app.connect("builder-inited", api.write_pages)
    app.connect("autodoc-process-docstring", sanitize.process_docstring)
    app.connect("env-get-outdated", _generated_pages)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
