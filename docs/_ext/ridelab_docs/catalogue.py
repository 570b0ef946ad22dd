"""Element and preset catalogues generated from the code at build time.

``.. ridelab-elements::`` documents every type of ``ridelab.model.ELEMENT_TYPES``: the docstring's
summary and description (its equations), a table of its parameters from the dataclass field
metadata that :func:`ridelab.model.params.param` records (unit, rule, meaning) with their
defaults, and its other options.

``.. ridelab-presets::`` documents every preset of ``ridelab.presets()``: its documentation
(``ridelab.model.presets.preset_doc``), the values it flags as inferred, DOFs, road inputs,
elements and every parameter value with its unit, and its named outputs.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re

from numpydoc.docscrape import NumpyDocString

from .rst import GeneratedRST, escape, list_table, literal, number, one_line
from .sanitize import sanitize

_SKIP_FIELDS = {"name", "top", "bottom"}


def _rule_text(rule: str) -> str:
    """Human text of a validation rule (the library's own wording where it exposes one)."""
    params = importlib.import_module("ridelab.model.params")
    rules = getattr(params, "_RULES", {})
    entry = rules.get(rule)
    if isinstance(entry, tuple) and len(entry) == 2 and isinstance(entry[1], str):
        return entry[1]
    return rule


def _numpydoc(obj) -> NumpyDocString:
    return NumpyDocString(inspect.getdoc(obj) or "")


def _param_docs(doc: NumpyDocString) -> dict[str, str]:
    """Parameter name -> one-line description from a numpydoc Parameters section."""
    out: dict[str, str] = {}
    for p in doc["Parameters"]:
        text = one_line(" ".join(p.desc))
        for name in p.name.split(","):
            out[name.strip()] = text
    return out


def _public_home(cls: type) -> str | None:
    """The public dotted name of a class (first API namespace that exports it)."""
    for ns in ("ridelab.model", "ridelab.model.elements", "ridelab", "ridelab.road"):
        module = importlib.import_module(ns)
        if cls in [getattr(module, n, None) for n in getattr(module, "__all__", ())]:
            return f"{ns}.{cls.__name__}"
    return None


def _default(field: dataclasses.Field) -> str:
    if field.default is not dataclasses.MISSING:
        return literal(number(field.default))
    if field.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
        return literal(number(field.default_factory()))  # type: ignore[misc]
    return "*required*"


def element_section(cls: type) -> list[str]:
    params_mod = importlib.import_module("ridelab.model.params")
    doc = _numpydoc(cls)
    described = _param_docs(doc)
    title = cls.__name__
    lines = [f".. _element-{title}:", "", title, "-" * len(title), ""]
    facts = []
    home = _public_home(cls)
    if home:
        facts.append(f"API: :class:`~{home}`")
    for attr, label in (("type_code", "kernel type code"), ("n_states", "internal states")):
        value = getattr(cls, attr, None)
        if isinstance(value, int):
            facts.append(f"{label}: {value}")
    if facts:
        lines += [" · ".join(facts), ""]
    summary = sanitize(" ".join(doc["Summary"]))
    lines += [summary, ""]
    extended = sanitize("\n".join(doc["Extended Summary"])).strip("\n")
    if extended:
        lines += [*extended.split("\n"), ""]
    fields = params_mod.parameter_fields(cls)
    rows = []
    for name, f in fields.items():
        meta = f.metadata
        meaning = meta.get("doc") or described.get(name, "")
        rows.append(
            [
                literal(name),
                literal(meta.get("unit", "")),
                _default(f),
                escape(_rule_text(meta.get("rule", "any"))),
                sanitize(meaning),
            ]
        )
    if rows:
        lines += [".. rubric:: Parameters", ""]
        lines += list_table(
            ["name", "unit", "default", "rule", "meaning"], rows, widths=[14, 14, 14, 18, 40]
        )
    others = [
        f
        for f in dataclasses.fields(cls)
        if f.name not in fields and f.name not in _SKIP_FIELDS and f.init
    ]
    if others:
        rows = [[literal(f.name), _default(f), sanitize(described.get(f.name, ""))] for f in others]
        lines += [".. rubric:: Options", ""]
        lines += list_table(["name", "default", "meaning"], rows, widths=[20, 20, 60])
    return lines


class ElementCatalogue(GeneratedRST):
    """``.. ridelab-elements::`` — one section per element type."""

    def lines(self) -> list[str]:
        model = importlib.import_module("ridelab.model")
        self.env.note_dependency(importlib.import_module("ridelab.model.elements").__file__)
        types = list(model.ELEMENT_TYPES)
        out = list_table(
            ["element type", "summary"],
            [
                [f":ref:`{c.__name__} <element-{c.__name__}>`", sanitize(one_line(_summary(c)))]
                for c in types
            ],
            widths=[25, 75],
        )
        for cls in types:
            out += element_section(cls)
        return out


def _summary(obj) -> str:
    return " ".join(_numpydoc(obj)["Summary"])


# --- presets ---------------------------------------------------------------------------------
def _port(port) -> str:
    terms = getattr(port, "terms", None)
    if not terms:
        return str(port)
    parts = []
    for name, coef in terms:
        if coef == 1:
            parts.append(name)
        elif coef == -1:
            parts.append(f"−{name}")
        else:
            parts.append(f"{coef:g}·{name}")
    return " + ".join(parts).replace("+ −", "− ")


def _flag_inferred(text: str) -> str:
    return re.sub(r"\[inferred(?:[^\]]*)\]", lambda m: f"**{m.group(0)}**", text)


def preset_section(name: str) -> list[str]:
    rl = importlib.import_module("ridelab")
    presets = importlib.import_module("ridelab.model.presets")
    params_mod = importlib.import_module("ridelab.model.params")
    model = rl.preset(name)
    meta = dict(getattr(model, "metadata", {}) or {})
    lines = [f".. _preset-{name}:", "", name, "-" * len(name), ""]
    facts = [f"``rl.preset({name!r})``"]
    if meta.get("seed"):
        facts.append(f"seed {meta['seed']} (:doc:`/seed_papers`)")
    facts.append(f"{len(model.dof_names)} DOFs")
    n_states = sum(getattr(e, "n_states", 0) for e in model.elements)
    if n_states:
        facts.append(f"{n_states} internal element states")
    lines += [" · ".join(facts), ""]

    inferred = list(meta.get("inferred", []) or [])
    if meta.get("calibrated"):
        lines += [
            ".. warning::",
            "",
            "   The values of this preset were **fitted** to published results, not read from",
            "   the paper: agreement with those results checks the implementation, not the paper.",
            "",
        ]
    if inferred:
        lines += [".. admonition:: Inferred values", "   :class: attention", ""]
        lines += [
            "   Not printed by the source; reconstructed (the description below marks them",
            "   **[inferred]**):",
            "",
        ]
        lines += [f"   - {escape(sanitize(str(item)))}" for item in inferred]
        lines.append("")

    doc = _flag_inferred(sanitize(presets.preset_doc(name)))
    lines += [*inspect.cleandoc(doc).split("\n"), ""]

    lines += [".. rubric:: Degrees of freedom and road inputs", ""]
    lines += ["DOFs: " + ", ".join(literal(d) for d in model.dof_names) + ".", ""]
    road_rows = [
        [
            literal(r.name),
            escape(f"{r.body}:{r.location}" if r.body else "—"),
            literal(number(r.offset)),
            str(r.track),
        ]
        for r in model.road_inputs
    ]
    lines += list_table(["road input", "under", "offset (m)", "track"], road_rows)

    lines += [".. rubric:: Elements and parameters", ""]
    rows = []
    parts = [(p, False) for p in model.bodies] + [(e, True) for e in model.elements]
    for part, is_element in parts:
        kind = type(part).__name__
        if is_element:
            where = f"{escape(_port(part.top))} → {escape(_port(part.bottom))}"
            kind = f":ref:`{kind} <element-{kind}>`"
        else:
            where = "body"
        values = []
        for pname, f in params_mod.parameter_fields(part).items():
            value = getattr(part, pname)
            if value is None:
                continue
            unit = f.metadata.get("unit", "")
            values.append(
                f"{literal(pname)} = {number(value)} {escape(unit) if unit != '-' else ''}"
            )
        for f in dataclasses.fields(part):
            if f.type in ("bool", bool):
                values.append(f"{literal(f.name)} = {getattr(part, f.name)}")
        rows.append([literal(part.name), kind, where, "; ".join(v.strip() for v in values)])
    lines += list_table(["name", "type", "ports", "parameters (SI)"], rows, widths=[16, 16, 22, 46])

    lines += [".. rubric:: Outputs", ""]
    rows = [
        [literal(o.name), escape(o.kind), literal(o.unit), sanitize(escape(o.description))]
        for o in model.outputs
    ]
    lines += list_table(["output", "kind", "unit", "meaning"], rows, widths=[22, 14, 12, 52])
    return lines


class PresetCatalogue(GeneratedRST):
    """``.. ridelab-presets::`` — one section per preset."""

    def lines(self) -> list[str]:
        rl = importlib.import_module("ridelab")
        presets = importlib.import_module("ridelab.model.presets")
        self.env.note_dependency(presets.__file__)
        names = rl.presets()
        rows = []
        for n in names:
            model = rl.preset(n)
            seed = (getattr(model, "metadata", {}) or {}).get("seed") or "–"
            first = sanitize(one_line(presets.preset_doc(n).split("\n\n", 1)[0]))
            states = sum(getattr(e, "n_states", 0) for e in model.elements)
            size = f"{len(model.dof_names)} + {states}" if states else str(len(model.dof_names))
            rows.append([f":ref:`{n} <preset-{n}>`", escape(seed), size, first])
        out = list_table(
            ["preset", "seed", "DOFs (+ element states)", "summary"], rows, widths=[28, 8, 10, 54]
        )
        for n in names:
            out += preset_section(n)
        return out
