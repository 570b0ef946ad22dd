"""Meta-tests (STYLE 8, 15): every public function and class documents every parameter in a
numpydoc Parameters section, and every real-valued physical parameter states its unit."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re

import pytest

numpydoc = pytest.importorskip("numpydoc.docscrape")

MODULES = [
    "ridelab",
    "ridelab.model",
    "ridelab.road",
    "ridelab.comfort",
    "ridelab.timedomain",
    "ridelab.spectral",
    "ridelab.results",
    "ridelab.kernels",
    "ridelab.validation",
    "ridelab.nonlinear",
]

#: a unit in a parameter's type or description: SI symbols, "-" for dimensionless, "Hz" …
_UNIT = re.compile(
    r"(\b(m|s|Hz|N|kg|rad|V|W|J|Pa)\b|m/s|m\^|m³|m²|N\*|N·|kg·|1/s|1/m|cycles/m|"
    r"output unit|state unit|dimensionless|per cent|%|\(-\)|, -(\s|$|,|\.)|\[-\]|\s-\.|\s-$)"
)
#: real parameters that are not physical quantities (tolerances, levels, counts …)
_NOT_PHYSICAL = {"tol", "rtol", "atol", "confidence", "relaxation", "prominence", "coherence",
                 "alpha", "eps", "limit", "divergence_limit", "order", "rtol_cond"}  # fmt: skip


def _public():
    seen = set()
    for m in MODULES:
        mod = importlib.import_module(m)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name, None)
            if obj is None or inspect.ismodule(obj) or id(obj) in seen:
                continue
            if inspect.isfunction(obj) or (inspect.isclass(obj) and dataclasses.is_dataclass(obj)):
                seen.add(id(obj))
                yield f"{m}.{name}", obj


PUBLIC = dict(_public())


def _params(obj):
    if inspect.isclass(obj):
        fields = [f for f in dataclasses.fields(obj) if f.init and not f.name.startswith("_")]
        return [(f.name, f.type) for f in fields]
    sig = inspect.signature(obj)
    return [
        (p.name, p.annotation)
        for p in sig.parameters.values()
        if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD) and p.name != "self"
    ]


def _documented(obj):
    if inspect.isclass(obj):
        doc = numpydoc.ClassDoc(obj, config={"show_class_members": False})
        entries = list(doc["Parameters"]) + list(doc["Attributes"])
    else:
        entries = list(numpydoc.FunctionDoc(obj)["Parameters"])
    out = {}
    for e in entries:
        for n in e.name.split(","):
            out[n.strip().lstrip("*")] = (e.type + " " + " ".join(e.desc)).strip()
    return out


@pytest.mark.parametrize("name", sorted(PUBLIC))
def test_every_parameter_is_documented(name):
    obj = PUBLIC[name]
    documented = _documented(obj)
    missing = [p for p, _ in _params(obj) if p not in documented]
    assert not missing, f"{name}: undocumented parameters {missing}"


@pytest.mark.parametrize("name", sorted(PUBLIC))
def test_real_physical_parameters_state_their_unit(name):
    obj = PUBLIC[name]
    documented = _documented(obj)
    bad = []
    for p, ann in _params(obj):
        text = documented.get(p, "")
        is_real = str(ann) in ("float", "float | None", "<class 'float'>")
        if is_real and p not in _NOT_PHYSICAL and not _UNIT.search(text):
            bad.append(p)
    assert not bad, f"{name}: no unit given for {bad}"
