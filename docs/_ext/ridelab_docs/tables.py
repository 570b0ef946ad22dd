"""Reference tables rendered from the library's own constants (so they cannot drift):

- ``.. ridelab-road-classes::`` — ISO 8608 and two-slope class values
  (``ridelab.road.ISO8608_CLASSES``, ``ridelab.road.TWO_SLOPE_CLASSES``);
- ``.. ridelab-weightings::`` — the analog constants of every ISO 2631-1 weighting
  (``ridelab.comfort.weighting(name)`` for ``ridelab.comfort.WEIGHTING_NAMES``);
- ``.. ridelab-comfort-bands::`` — ISO 2631-1 Annex C ranges (``ridelab.comfort.COMFORT_BANDS``);
- ``.. ridelab-output-kinds::`` — the kinds of named outputs (``ridelab.model.OUTPUT_KINDS``).
"""

from __future__ import annotations

import dataclasses
import importlib
import math

from .rst import GeneratedRST, escape, list_table, literal


def _e6(value: float) -> str:
    """m³ value as a multiple of 1e-6 (how ISO 8608 prints the classes)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    return f"{value * 1e6:g}"


class RoadClasses(GeneratedRST):
    def lines(self) -> list[str]:
        road = importlib.import_module("ridelab.road")
        out = []
        for title, table, what in (
            ("ISO 8608", road.ISO8608_CLASSES, "``Gd(n0)``, n0 = 0.1 cycles/m"),
            (
                "two-slope (Dodds & Robson; Wong)",
                road.TWO_SLOPE_CLASSES,
                "``Sg(Ω0)``, Ω0 = 1/(2π) cycles/m",
            ),
        ):
            rows = [
                [literal(k), _e6(lo), _e6(mean), _e6(hi)] for k, (lo, mean, hi) in table.items()
            ]
            out += [f".. rubric:: {title} classes: {what}, in 10⁻⁶ m³", ""]
            out += list_table(["class", "lower bound", "geometric mean", "upper bound"], rows)
        return out

    def _titles(self) -> bool:
        return False


class Weightings(GeneratedRST):
    def lines(self) -> list[str]:
        comfort = importlib.import_module("ridelab.comfort")
        names = list(comfort.WEIGHTING_NAMES)
        fields = [
            f.name for f in dataclasses.fields(comfort.weighting(names[0])) if f.name != "name"
        ]
        rows = []
        for n in names:
            w = comfort.weighting(n)
            rows.append([literal(n), *[_const(getattr(w, f)) for f in fields]])
        header = ["weighting", *[_header(f) for f in fields]]
        return list_table(header, rows)

    def _titles(self) -> bool:
        return False


def _header(field: str) -> str:
    return f"{field} (Hz)" if field.startswith("f") else f"{field} (-)"


def _const(value) -> str:
    if value is None:
        return "—"
    if isinstance(value, float) and math.isinf(value):
        return "∞ (term removed)"
    return f"{value:g}"


class ComfortBands(GeneratedRST):
    def lines(self) -> list[str]:
        comfort = importlib.import_module("ridelab.comfort")
        rows = [
            [escape(label), f"{lo:g}", "∞" if math.isinf(hi) else f"{hi:g}"]
            for label, lo, hi in comfort.COMFORT_BANDS
        ]
        return list_table(["likely reaction", "from a_w (m/s²)", "to a_w (m/s²)"], rows)

    def _titles(self) -> bool:
        return False


class OutputKinds(GeneratedRST):
    def lines(self) -> list[str]:
        model = importlib.import_module("ridelab.model")
        rows = [[literal(k), escape(v)] for k, v in model.OUTPUT_KINDS.items()]
        return list_table(["output kind", "meaning"], rows, widths=[25, 75])

    def _titles(self) -> bool:
        return False
