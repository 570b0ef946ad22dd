"""The README's quick start runs as printed (slow: it runs a 200-realization Monte Carlo, a
141-point sweep in both directions and a basin map)."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib
import pytest

README = Path(__file__).resolve().parents[2] / "README.md"


@pytest.mark.slow
def test_readme_quick_start_runs():
    matplotlib.use("Agg")
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert blocks, "the README has no python block"
    namespace: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)  # noqa: S102 - our own README
    br = namespace["br"]
    kinds = sorted(b.kind for b in br.bifurcations)
    assert kinds == ["fold", "fold", "neimark-sacker", "neimark-sacker"]
    ns = max(b.value for b in br.bifurcations if b.kind == "neimark-sacker")
    assert ns == pytest.approx(2.7488, abs=1e-3)  # the value the README prints
