"""The regimes of a forced steady state, shared by the analyses that classify them
(:mod:`ridelab.nonlinear.classify`), the results that store them and the figures that colour
them: the names ``"period-k"``, ``"quasi-periodic"``, ``"chaotic"``, ``"diverged"`` and
``"undecided"`` (the Lyapunov exponent's interval still straddles an edge of the zero band
after the longest record allowed: neither quasi-periodic nor chaotic can be claimed), their
integer codes (maps, NetCDF) and their figure colours. Imports nothing of ridelab's.
"""

from __future__ import annotations

__all__ = ["REGIME_CODES", "REGIME_COLORS", "regime_code", "regime_name"]

#: integer codes of the regimes (maps, NetCDF): period-k is k, the others are negative
REGIME_CODES = {"quasi-periodic": -1, "chaotic": -2, "diverged": -3, "undecided": -4}


def regime_code(regime: str) -> int:
    """Integer code of a regime: ``k`` for ``"period-k"``, negative for the others."""
    if regime.startswith("period-"):
        return int(regime.split("-", 1)[1])
    return REGIME_CODES[regime]


def regime_name(code: int) -> str:
    """Inverse of :func:`regime_code`."""
    code = int(code)
    if code > 0:
        return f"period-{code}"
    for name, c in REGIME_CODES.items():
        if c == code:
            return name
    raise ValueError(f"regime code {code}: unknown")

#: figure colours of the regimes (period-k cycles through the first entries)
REGIME_COLORS = {"period": ("#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#17becf", "#bcbd22",
                            "#e377c2", "#393b79", "#637939", "#8c6d31"),
                 "quasi-periodic": "#ff7f0e", "chaotic": "#d62728",
                 "diverged": "#7f7f7f", "undecided": "#000000"}  # fmt: skip
