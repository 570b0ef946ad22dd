"""Every ``report.html`` that ``ridelab reproduce all`` writes opens in headless Chromium with
every image loaded, and no table cell reads NaN (a screenshot of each page is checked too).

Slow: it runs every study in its quick mode (about a minute). Chromium is Debian's
``chromium``; the test installs it when it is missing and it runs as root with apt-get, and
skips otherwise.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

pytestmark = pytest.mark.slow

_PROBE = """<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var bad = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });
  var cells = Array.prototype.slice.call(document.querySelectorAll('td, th'));
  var nan = cells.filter(function (c) { return /^\\s*nan\\s*$/i.test(c.textContent); });
  document.body.setAttribute('data-probe', JSON.stringify({
    images: imgs.length, broken: bad.length, nan: nan.length}));
});
</script>"""


def _chromium() -> str:
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    if os.name == "posix" and os.geteuid() == 0 and shutil.which("apt-get"):
        try:
            subprocess.run(["apt-get", "install", "-y", "-q", "chromium"], check=False,
                           timeout=900, capture_output=True,
                           env={**os.environ, "DEBIAN_FRONTEND": "noninteractive"})  # fmt: skip
        except (OSError, subprocess.TimeoutExpired):
            pass
        path = shutil.which("chromium")
        if path:
            return path
    pytest.skip("headless Chromium is not installed and could not be installed "
                "(needs root and apt-get: apt-get install chromium)")  # fmt: skip


def _run(browser: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
         "--hide-scrollbars", "--virtual-time-budget=10000", *args],
        capture_output=True, text=True, timeout=180, check=False,
    )  # fmt: skip


#: the figures with a counterpart in the paper (each must draw the paper's values)
PAPER_FIGURES = {
    "seed-000": ("figure2", "figure3"),
    "seed-001": ("active_psd",),
    "seed-002": ("fig3_bifurcation", "fig4_5_initial_states", "fig6_frequency_response",
                 "fig7_amplitudes", "fig8_tyre_damping", "fig9_tyre_damping_A0_1",
                 "regime_map", "basins_4hz"),
    "seed-003": ("figure3", "figure5_1_1256", "figure5_20", "figure7_9_1_1256", "figure7_9_20",
                 "hnes_effect"),
    "seed-004": ("deviations",),
}  # fmt: skip
DRAWN: dict[str, dict[str, dict]] = {}


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    from typer.testing import CliRunner

    from ridelab.cli.main import app
    from ridelab.plot.studies import paper_values
    from ridelab.studies.report import Report

    figure = Report.figure

    def capture(self, name, fig, caption):  # what each Figure draws from the paper
        DRAWN.setdefault(self.study, {})[name] = paper_values(fig)
        return figure(self, name, fig, caption)

    out = tmp_path_factory.mktemp("reproduce-all")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(Report, "figure", capture)
        r = CliRunner().invoke(app, ["reproduce", "all", "--quick", "-o", str(out)])
    assert r.exit_code == 0, r.output
    return out


def test_every_paper_figure_draws_the_papers_values_and_is_in_its_report(written):
    import html as html_lib

    for study, names in PAPER_FIGURES.items():
        page = html_lib.unescape((written / study / "report.html").read_text(encoding="utf-8"))
        summary = json.loads((written / study / "summary.json").read_text())
        figures = summary["figures"]
        assert page.count("<img ") >= len(figures), study  # every figure embedded
        for name, caption in figures.items():
            assert caption in page, (study, name)
        for name in names:
            drawn = DRAWN[study][name]
            assert drawn and all(k.startswith("paper") for k in drawn), (study, name, drawn)
            assert all(np.all(np.isfinite(v)) and v.size for v in drawn.values()), (study, name)


def test_reproduce_all_writes_every_study(written):
    from ridelab.studies.index import available_studies

    summary = json.loads((written / "summary.json").read_text())
    for entry in available_studies():
        assert (written / entry.name / "report.html").is_file(), entry.name
        assert (written / entry.name / "summary.json").is_file(), entry.name
        assert entry.name in summary["studies"]
    page = (written / "index.html").read_text(encoding="utf-8")
    for entry in available_studies():
        assert f"href='{entry.name}/report.html'" in page


def test_every_report_renders_with_its_images(written, tmp_path):
    import matplotlib.image as mpimg

    browser = _chromium()
    pages = sorted(written.glob("*/report.html")) + [written / "index.html"]
    assert len(pages) >= 5
    for page in pages:
        html = page.read_text(encoding="utf-8")
        n_img = html.count("<img ")
        probe = page.with_name(".probe.html")
        probe.write_text(html.replace("</body>", _PROBE + "</body>"), encoding="utf-8")
        dom = _run(browser, "--dump-dom", probe.as_uri())
        probe.unlink()
        m = re.search(r"data-probe=\"([^\"]*)\"", dom.stdout)
        assert m, (page, dom.stderr[-2000:])
        res = json.loads(m.group(1).replace("&quot;", '"'))
        assert res == {"images": n_img, "broken": 0, "nan": 0}, (page, res)
        shot = tmp_path / f"{page.parent.name}.png"
        r = _run(browser, f"--screenshot={shot}", "--window-size=1200,1600", page.as_uri())
        assert shot.is_file() and shot.stat().st_size > 10_000, (page, r.stderr[-2000:])
        pixels = mpimg.imread(shot)
        assert pixels.std() > 0.01, page  # not a blank page
