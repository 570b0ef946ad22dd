"""Helpers shared by the seed studies."""

from __future__ import annotations

import numpy as np

from ridelab.timedomain.sources import faded

__all__ = ["faded", "peak", "rms"]


def peak(y) -> float:
    """Largest absolute value."""
    return float(np.max(np.abs(y)))


def rms(y) -> float:
    """Root mean square."""
    return float(np.sqrt(np.mean(np.square(y))))


def run_with_settings(run, table: dict, *, quick: bool, progress, overrides: dict):
    """The common entry of the studies: pick the ``"quick"`` or ``"full"`` settings of
    ``table``, apply ``overrides`` (unknown keys raise, naming the known ones), call
    ``run(mode, settings, say)`` and attach the warnings it raised (``study.warnings``)."""
    import dataclasses

    from ridelab.errors import ParameterError
    from ridelab.studies.report import collect_warnings

    mode = "quick" if quick else "full"
    unknown = sorted(set(overrides) - set(table[mode]))
    if unknown:
        raise ParameterError(
            f"unknown study setting(s) {', '.join(unknown)}: expected some of "
            f"{', '.join(table[mode])}"
        )
    settings = {**table[mode], **overrides}
    say = progress or (lambda label: None)
    with collect_warnings() as caught:
        study = run(mode, settings, say)
    return dataclasses.replace(study, warnings=tuple(caught))
