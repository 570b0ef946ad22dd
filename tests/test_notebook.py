"""A notebook executed in a real kernel shows each result's table and each figure once
(issue 21, item 2)."""

from __future__ import annotations

import pytest

CELLS = [
    "%matplotlib inline\nimport numpy as np\nimport ridelab as rl\n"
    "car = rl.preset('elantra-quarter-car')",
    "modes = rl.modes(car)\nmodes",
    "modes.plot()",
    "frf = rl.frequency_response(car, np.linspace(0.5, 30.0, 200))\nfrf.plot()",
    "fig = frf.plot()",
    "print(repr(frf))",
]


def _images(cell) -> int:
    return sum("image/png" in out.get("data", {}) for out in cell.get("outputs", []))


@pytest.mark.slow
def test_a_notebook_shows_each_figure_once(tmp_path):
    # imported here: an imported ipykernel must not change this process for other tests
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(src) for src in CELLS]
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    errors = [o for c in nb.cells for o in c.outputs if o.get("output_type") == "error"]
    assert not errors, errors
    html = "".join(o.get("data", {}).get("text/html", "") for o in nb.cells[1].outputs)
    modes_freq = "natural frequency"
    assert modes_freq in html and "<table>" in html
    # a figure as a cell's value: once; assigned and not displayed: none
    assert _images(nb.cells[2]) == 1
    assert _images(nb.cells[3]) == 1
    assert _images(nb.cells[4]) == 0
    text = "".join(o.get("text", "") for o in nb.cells[5].outputs)
    assert text.count("\n") == 1 and text.startswith("FrequencyResponse(")
