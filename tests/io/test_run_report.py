"""A run's report: ``report.html`` holds every task's headline number (checked against
``summary.json``), its figures are embedded PNGs, ``sweep.nc`` carries units on every swept
coordinate (checked against the CLI's independent parameter table) and the run's attributes,
and the demo's index links files that exist."""

from __future__ import annotations

import base64
import datetime as dt
import json
import re
from html.parser import HTMLParser

import pytest

import ridelab as rl
from ridelab.io.run import run_scenario
from ridelab.io.scenario import parse_scenario

SCENARIO = {
    "name": "report test",
    "speeds": [15.0, 25.0],
    "vehicle": {"preset": "seed000-calibrated-half-car", "set": {"front_suspension.alpha": 1.0}},
    "road": {"iso8608": "C"},
    "modes": {},
    "random": {"n": 16, "outputs": ["body_acc_front", "sws_front"]},
    "sweep": {"parameters": {"front_suspension.c": [1000.0, 2000.0]}},
}


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.hrefs: list[str] = []
        self.images: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "a" and a.get("href"):
            self.hrefs.append(a["href"])
        if tag == "img":
            self.images.append(a["src"])


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    sc = parse_scenario(SCENARIO)
    summary = run_scenario(sc, out)
    return sc, out, summary


def _parse(path):
    p = _Links()
    p.feed(path.read_text(encoding="utf-8"))
    return p


def test_report_has_every_headline_number_of_the_summary(run):
    sc, out, _ = run
    text = (out / "report.html").read_text(encoding="utf-8")
    stored = json.loads((out / "summary.json").read_text())["results"]["random"]
    cells = re.findall(r"<td class='num'>([^<]+)</td>", text)
    n = 0
    for by_point in stored.values():
        for result in by_point.values():
            for metric in ("rms", "weighted_rms_m_s2", "dtl_ratio"):
                for value in result.get(metric, {}).values():
                    assert f"{value:.4g}" in cells, (metric, value)
                    n += 1
    assert n >= 2 * 2 * 2  # 2 speeds x 2 points x 2 outputs' RMS at least
    for words in ("seed000-calibrated-half-car", "front_suspension.alpha = 1.0", "iso8608 = C",
                  "15, 25 m/s", "ridelab version"):  # fmt: skip
        assert words in text, words


def test_report_figures_are_embedded_pngs_and_links_exist(run):
    _, out, _ = run
    page = _parse(out / "report.html")
    assert page.images, "no figure"
    for src in page.images:
        head, _, data = src.partition(",")
        assert head == "data:image/png;base64"
        assert base64.b64decode(data)[:8] == b"\x89PNG\r\n\x1a\n"
    # one panel per (analysis, metric, unit): RMS in m/s^2, RMS in m, the weighted RMS
    assert len(page.images) >= 2
    for href in page.hrefs:
        assert (out / href).exists(), href
    assert any(h.endswith("random.png") for h in page.hrefs)


def test_sweep_nc_coordinates_have_units_and_the_run_attributes(run):
    import xarray as xr

    import ridelab as rl
    from ridelab.cli._common import parameter_table

    sc, out, summary = run
    with xr.open_dataset(out / "sweep.nc", engine="scipy") as ds:
        ds.load()
    table = {r["path"]: r["unit"] for r in parameter_table(rl.preset(sc.vehicle.preset))}
    assert ds["front_suspension.c"].attrs["units"] == table["front_suspension.c"] == "N*s/m"
    assert ds["speed"].attrs["units"] == "m/s"
    for name in ds.data_vars:
        assert ds[name].attrs["units"] not in ("", "-"), name
    assert ds.attrs["Conventions"].startswith("CF-")
    assert ds.attrs["preset"] == "seed000-calibrated-half-car"
    assert json.loads(ds.attrs["overrides"]) == {"front_suspension.alpha": 1.0}
    assert ds.attrs["scenario"] == "report test"
    assert ds.attrs["road"] == "iso8608 = C, w = 2.0, bound = mean"
    assert ds.attrs["ridelab_version"] == rl.__version__
    assert ds.attrs["model"] == sc.vehicle.build().name
    created = dt.datetime.fromisoformat(ds.attrs["created"])
    assert abs((dt.datetime.now(dt.UTC) - created).total_seconds()) < 600
    # the numbers are the summary's
    value = summary["results"]["random"]["25.0"]["front_suspension.c=2000.0"]["rms"]["sws_front"]
    got = float(ds["random.rms.sws_front"].sel(speed=25.0, **{"front_suspension.c": 2000.0}))
    assert got == value


def test_a_resumed_run_rewrites_the_report(run, tmp_path):
    sc, out, _ = run
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    (copy / "report.html").write_text("stale")
    first = next((copy / "random").rglob("result.json"))
    first.unlink()  # one task to do again
    run_scenario(sc, copy)
    text = (copy / "report.html").read_text()
    assert "stale" not in text
    assert "8 of 8 tasks done" in text  # modes + random, 2 speeds x 2 points


def test_demo_index_links_every_file_with_a_description(tmp_path):
    from ridelab.cli.demo import describe_file, write_demo_index

    (tmp_path / "presets" / "p").mkdir(parents=True)
    for name in ("summary.json", "presets/p/frf.csv", "presets/p/modes.json"):
        (tmp_path / name).write_text("{}")
    page = _parse(write_demo_index(tmp_path))
    assert sorted(page.hrefs) == ["presets/p/frf.csv", "presets/p/modes.json", "summary.json"]
    assert all((tmp_path / h).is_file() for h in page.hrefs)
    assert describe_file("presets/p/modes.json").startswith("preset p: undamped natural")


@pytest.mark.slow
def test_the_demo_writes_an_index_of_existing_files(tmp_path):
    from ridelab.cli.demo import run_demo

    run_demo(tmp_path, echo=lambda _: None, presets=["elantra-quarter-car"])
    page = _parse(tmp_path / "index.html")
    written = {p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*") if p.is_file()}
    assert set(page.hrefs) == written - {"index.html"}
    assert "seed-000/report.html" in page.hrefs


# --- issue 21: the report is written as the run goes ---------------------------------------
PARTIAL = {
    "name": "partial",
    "speeds": [10.0, 20.0, 30.0],
    "vehicle": {"preset": "elantra-quarter-car"},
    "road": {"iso8608": "C"},
    "random": {"n": 16, "outputs": ["sws"]},
}


def _state(text: str) -> str:
    return re.search(r"<meta name='ridelab-run-state' content='([^']+)'>", text).group(1)


def _done_tasks(text: str) -> list[str]:
    return re.findall(r"<li class='done'>([^:<]+):", text)


def _table_tasks(text: str) -> list[str]:
    return re.findall(r"<tr><td><a href='([^']+)/'>", text)


def test_an_interrupted_run_leaves_a_partial_report_of_the_finished_task(tmp_path):
    sc = parse_scenario(PARTIAL)
    seen = {}

    def stop_after_one(label, done, total):
        if done == 1:
            seen["during"] = (tmp_path / "report.html").read_text(encoding="utf-8")
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt, match="interrupted: 1 of 3 tasks done"):
        run_scenario(sc, tmp_path, progress=stop_after_one)
    during = seen["during"]  # written when the first task finished, before the interrupt
    assert _state(during) == "in progress" and "1 of 3 tasks done, run in progress" in during
    assert _done_tasks(during) == ["random @ 10 m/s"]
    text = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert _state(text) == "interrupted" and "(partial)</title>" in text
    assert "Partial report:</b> 1 of 3 tasks done, run interrupted" in text
    assert _done_tasks(text) == ["random @ 10 m/s"]
    assert _table_tasks(text) == ["random/000_v10.0"]  # the finished task's numbers only
    stored = json.loads((tmp_path / "random" / "000_v10.0" / "result.json").read_text())
    assert f"<td class='num'>{stored['result']['rms']['sws']:.4g}</td>" in text
    assert "<img" not in text  # a partial report draws no figure
    summary = run_scenario(sc, tmp_path)
    text = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert summary["complete"] and _state(text) == "complete"
    assert "Run complete: 3 of 3 tasks done." in text and "Partial" not in text
    assert _done_tasks(text) == [f"random @ {v:g} m/s" for v in (10, 20, 30)]
    assert "<img" in text


def test_the_report_is_refreshed_at_most_every_interval(tmp_path):
    from ridelab.io import run as run_module
    from ridelab.io.run_report import ReportWriter

    sc = parse_scenario(PARTIAL)
    fp, points = run_module._fingerprint(sc), [{}]
    tasks = run_module._tasks(sc, points)
    folders = [t.folder(tmp_path, 3, 1) for t in tasks]
    now = [0.0]
    rw = ReportWriter(sc, tmp_path, fp, tasks, folders, interval=5.0, clock=lambda: now[0])
    assert rw.refresh({}) and rw.writes == 1  # the page exists from the start
    assert rw.refresh({0: {}})  # the first finished task is shown at once
    now[0] = 4.9
    assert not rw.refresh({0: {}, 1: {}}) and rw.writes == 2  # within the interval: skipped
    now[0] = 10.0
    assert rw.refresh({0: {}, 1: {}}) and rw.writes == 3
    text = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert "2 of 3 tasks done, run in progress" in text
    rw.write({0: {}, 1: {}, 2: {}}, "complete")
    assert rw.writes == 4
    with pytest.raises(rl.errors.ParameterError, match="state"):
        rw.write({}, "half done")


def test_a_run_stopped_by_an_error_leaves_a_partial_report(tmp_path, monkeypatch):
    from ridelab.io import run as run_module

    data = {k: v for k, v in PARTIAL.items() if k != "random"}
    sc = parse_scenario({**data, "modes": {}})
    real = run_module.TASKS["modes"]

    def fails_at_20(sc, model, speed, out):
        if speed == 20.0:
            raise RuntimeError("a task's own failure")
        return real(sc, model, speed, out)

    monkeypatch.setitem(run_module.TASKS, "modes", fails_at_20)
    with pytest.raises(RuntimeError, match="a task's own failure"):
        run_scenario(sc, tmp_path)
    text = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert _state(text) == "stopped by an error"
    assert "1 of 3 tasks done, run stopped by an error" in text
    assert _done_tasks(text) == ["modes @ 10 m/s"]
