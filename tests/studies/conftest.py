"""Shared helpers of the study tests."""

from __future__ import annotations

import pytest


def _report_figures(build_report, study):
    """Build a study's report and return it with ``{figure name: paper_values(Figure)}``:
    what each matplotlib Figure draws from the paper, read from its artists before the report
    renders it to PNG (:func:`ridelab.plot.studies.paper_values`)."""
    from ridelab.plot.studies import paper_values
    from ridelab.studies import report as report_module

    drawn, original = [], report_module._png_bytes

    def capture(fig):
        drawn.append(paper_values(fig))
        return original(fig)

    report_module._png_bytes = capture
    try:
        rep = build_report(study)
    finally:
        report_module._png_bytes = original
    return rep, dict(zip(rep.figures, drawn, strict=True))


@pytest.fixture(scope="session")
def report_figures():
    """:func:`_report_figures` as a fixture."""
    return _report_figures
