"""The scenario-file schema rendered from the pydantic models, with the shipped examples.

``.. ridelab-scenario-schema::`` reads ``ridelab.io.scenario.Scenario.model_json_schema()`` and
writes one table per TOML table (``[vehicle]``, ``[road]``, ``[random]``, …): key, type, default,
constraint, meaning. Then every ``examples/*.toml`` of the repository is shown and validated with
``ridelab.io.scenario.parse_scenario`` — an example that no longer validates is a build warning
(an error under ``-W``).
"""

from __future__ import annotations

import importlib
import tomllib
from pathlib import Path

from sphinx.util import logging

from .rst import GeneratedRST, escape, list_table, literal, one_line
from .sanitize import sanitize

logger = logging.getLogger(__name__)

_CONSTRAINTS = (
    ("exclusiveMinimum", "> {}"),
    ("minimum", "≥ {}"),
    ("exclusiveMaximum", "< {}"),
    ("maximum", "≤ {}"),
    ("minLength", "at least {} characters"),
    ("minItems", "at least {} item(s)"),
    ("maxItems", "at most {} items"),
    ("minProperties", "at least {} entry(ies)"),
)


def _deref(node: dict, defs: dict) -> dict:
    ref = node.get("$ref")
    if ref:
        return defs[ref.rsplit("/", 1)[-1]]
    return node


def _object_ref(node: dict, defs: dict) -> dict | None:
    """The object schema a property holds (directly, by $ref, or as ``X | None``)."""
    for cand in [node, *node.get("anyOf", [])]:
        target = _deref(cand, defs)
        if target.get("type") == "object" and "properties" in target:
            return target
    return None


def _type(node: dict, defs: dict) -> str:
    node = _deref(node, defs)
    if "enum" in node:
        return "one of " + ", ".join(literal(_toml(v)) for v in node["enum"])
    if "const" in node:
        return literal(_toml(node["const"]))
    if "anyOf" in node:
        kinds = [_type(a, defs) for a in node["anyOf"] if a.get("type") != "null"]
        return " or ".join(dict.fromkeys(kinds))
    t = node.get("type")
    if t == "array":
        return f"array of {_type(node.get('items', {}), defs)}"
    if t == "object":
        extra = node.get("additionalProperties")
        if isinstance(extra, dict):
            return f"table of string → {_type(extra, defs)}"
        return "table"
    return {
        "number": "float",
        "integer": "integer",
        "string": "string",
        "boolean": "boolean",
        None: "any",
    }.get(t, str(t))


def _constraint(node: dict, defs: dict) -> str:
    parts = []
    for cand in [node, *node.get("anyOf", [])]:
        cand = _deref(cand, defs)
        for key, fmt in _CONSTRAINTS:
            if key in cand:
                parts.append(fmt.format(_toml(cand[key])))
        if cand.get("type") == "array":
            items = _constraint(cand.get("items", {}), defs)
            parts += [f"each {items}" if items else ""]
    return "; ".join(p for p in dict.fromkeys(parts) if p)


def _toml(value) -> str:
    if value is None:
        return "(none)"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, dict):
        return "{}" if not value else str(value)
    return str(value)


def _inherited_description(model: type | None, key: str) -> str:
    """A field's description from the pydantic model or the first base class that has one (a
    subclass that only changes a default keeps its parent's meaning)."""
    for cls in getattr(model, "__mro__", ()):
        field = getattr(cls, "model_fields", {}).get(key)
        if field is not None and field.description:
            return field.description
    return ""


def _rows(
    props: dict, required: set[str], defs: dict, model: type | None = None
) -> list[list[str]]:
    rows = []
    for key, node in props.items():
        description = node.get("description") or _inherited_description(model, key)
        if key in required:
            default = "*required*"
        elif "default" in node:
            default = literal(_toml(node["default"]))
        else:
            default = "—"
        rows.append(
            [
                literal(key),
                _type(node, defs),
                default,
                escape(_constraint(node, defs)),
                sanitize(one_line(description)),
            ]
        )
    return rows


def schema_lines(schema: dict, models: dict[str, type] | None = None) -> list[str]:
    """RST tables of a JSON schema; ``models`` maps schema titles to the pydantic classes (for
    descriptions a subclass does not repeat)."""
    defs = schema.get("$defs", {})
    models = models or {}
    lines: list[str] = []

    def table(path: str, obj: dict, doc: str) -> None:
        props = obj.get("properties", {})
        required = set(obj.get("required", []))
        scalars = {k: v for k, v in props.items() if _object_ref(v, defs) is None}
        tables = {k: v for k, v in props.items() if _object_ref(v, defs) is not None}
        title = f"``[{path}]``" if path else "Top level"
        lines.extend([title, "-" * len(title), ""])
        if doc:
            lines.extend([sanitize(doc), ""])
        if path:
            need = "required" if path.rsplit(".", 1)[-1] in parent_required.get(path, set()) else ""
            lines.extend([f"Table ``[{path}]`` ({need or 'optional'}).", ""])
        if scalars:
            lines.extend(
                list_table(
                    ["key", "type", "default", "constraint", "meaning"],
                    _rows(scalars, required, defs, models.get(obj.get("title", ""))),
                    widths=[16, 24, 14, 16, 30],
                )
            )
        for key, node in tables.items():
            sub = _object_ref(node, defs)
            child = f"{path}.{key}" if path else key
            parent_required[child] = required
            table(child, sub, one_line(sub.get("description", "")))

    parent_required: dict[str, set[str]] = {}
    table("", schema, "")
    return lines


def _repo_root(app) -> Path:
    return Path(app.config.ridelab_repo_root)


class ScenarioSchema(GeneratedRST):
    """``.. ridelab-scenario-schema::`` — tables per TOML table, then the shipped examples."""

    def lines(self) -> list[str]:
        scenario = importlib.import_module("ridelab.io.scenario")
        self.env.note_dependency(scenario.__file__)
        models = {
            name: obj
            for name, obj in vars(scenario).items()
            if isinstance(obj, type) and hasattr(obj, "model_fields")
        }
        out = schema_lines(scenario.Scenario.model_json_schema(), models)
        examples = sorted((_repo_root(self.env.app) / "examples").glob("*.toml"))
        out += ["Examples", "--------", ""]
        if not examples:
            out += ["No example scenario was found in the repository's ``examples/`` folder.", ""]
        for path in examples:
            self.env.note_dependency(str(path))
            text = path.read_text(encoding="utf-8")
            try:
                scenario.parse_scenario(tomllib.loads(text), source=path.name)
                status = "validates with ``ridelab validate`` (checked when these pages were built)"
            except Exception as exc:  # noqa: BLE001 - report any failure as a build warning
                logger.warning("example scenario %s does not validate: %s", path, exc)
                status = "**does not validate**"
            out += [
                f"``examples/{path.name}`` — {status}:",
                "",
                ".. code-block:: toml",
                "",
                *["   " + line if line else "" for line in text.splitlines()],
                "",
            ]
        return out
