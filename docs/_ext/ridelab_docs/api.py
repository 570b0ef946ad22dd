"""API reference pages generated from the packages' ``__all__`` lists at build time.

Nothing here names a module path by hand: starting from ``ridelab.__all__`` (config value
``ridelab_api_roots``), every public name that is a subpackage gets its own page, documented from
its own ``__all__``; ``ridelab_api_extra`` adds namespaces that are public but not re-exported at
the top (the scenario schema). Each page lists the names with their one-line summaries and then
documents them with autodoc under the *public* dotted name (``ridelab.road.iso8608``), so a
module rename inside the package changes nothing here. The result classes returned by the
top-level functions (from their return annotations) get a section of their own on the top page.

Pages are written to ``<srcdir>/api/generated/`` (ignored by git) and only rewritten when their
content changes, so incremental builds stay incremental.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import typing
from pathlib import Path
from types import ModuleType

from .rst import summary_line
from .sanitize import sanitize

GENERATED = Path("api") / "generated"

#: members inherited from these classes are not documented (framework and builtin methods)
_INHERITED_SKIP = "BaseModel, Exception, ValueError, TypeError, RuntimeError, dict, tuple, object"


def _is_subpackage(namespace: str, name: str) -> bool:
    """Whether ``namespace.name`` is a public subpackage (not a function that shares the name of
    the module defining it, like ``ridelab.road.measured``)."""
    try:
        if importlib.util.find_spec(f"{namespace}.{name}") is None:
            return False
    except (ImportError, ValueError):
        return False
    importlib.import_module(f"{namespace}.{name}")
    return inspect.ismodule(getattr(importlib.import_module(namespace), name, None))


def public_names(module: ModuleType) -> list[str]:
    """``module.__all__`` (or its public module-level definitions when it has none)."""
    names = getattr(module, "__all__", None)
    if names is None:
        names = [
            n
            for n, obj in vars(module).items()
            if not n.startswith("_") and getattr(obj, "__module__", None) == module.__name__
        ]
    return [n for n in dict.fromkeys(names) if not n.startswith("__")]


def namespaces(roots: list[str], extra: list[str]) -> list[str]:
    """Roots, the subpackages their ``__all__`` exports, and the extra namespaces, in order."""
    out: list[str] = []
    for root in roots:
        module = importlib.import_module(root)
        out.append(root)
        for name in public_names(module):
            if _is_subpackage(root, name):
                out.append(f"{root}.{name}")
    for ns in extra:
        if ns not in out:
            out.append(ns)
    return [ns for ns in out if public_names(importlib.import_module(ns)) or ns in roots]


def _kind(namespace: str, name: str, obj: object) -> str:
    if inspect.ismodule(obj):
        return "module"
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if callable(obj):
        return "function"
    return "data"


def _callable_module_function(module: ModuleType, name: str):
    """A subpackage that is also callable (``ridelab.simulate``) forwards to its namesake."""
    fn = getattr(module, name, None)
    return fn if callable(fn) and not inspect.ismodule(fn) else None


def _result_classes(namespace: str, names: list[str]) -> list[type]:
    """Classes returned by the namespace's functions (return annotations), defined elsewhere."""
    module = importlib.import_module(namespace)
    found: list[type] = []
    for name in names:
        obj = getattr(module, name)
        if inspect.ismodule(obj):
            obj = _callable_module_function(obj, name)
        if obj is None or inspect.isclass(obj) or not callable(obj):
            continue
        try:
            ret = typing.get_type_hints(obj).get("return")
        except Exception:  # noqa: BLE001 - unresolvable annotations: nothing to add
            continue
        if inspect.isclass(ret) and ret.__module__.startswith("ridelab") and ret not in found:
            found.append(ret)
    return found


def _title(text: str, char: str = "=") -> list[str]:
    return [text, char * max(len(text), 3), ""]


class Registry:
    """What every page documents: public names (first namespace that exports an object) and
    the result classes documented once under their defining module."""

    def __init__(self, pages: list[str]):
        self.pages = pages
        self.public: dict[int, str] = {}
        for ns in pages:
            module = importlib.import_module(ns)
            for name in public_names(module):
                obj = getattr(module, name)
                if not inspect.ismodule(obj):
                    self.public.setdefault(id(obj), f"{ns}.{name}")
        self.documented_results: set[type] = set()


def page(namespace: str, registry: Registry) -> str:
    """RST source of the API page of ``namespace``."""
    module = importlib.import_module(namespace)
    names = public_names(module)
    groups: dict[str, list[tuple[str, object]]] = {
        k: [] for k in ("module", "function", "class", "exception", "data")
    }
    for name in names:
        obj = getattr(module, name)
        groups[_kind(namespace, name, obj)].append((name, obj))

    lines = [
        ".. This page is generated at build time from __all__ (docs/_ext/ridelab_docs/api.py).",
        "",
    ]
    lines += _title(f"``{namespace}``")
    lines += [f".. automodule:: {namespace}", "   :no-members:", ""]
    lines += [f".. currentmodule:: {namespace}", ""]

    headings = {
        "module": "Subpackages",
        "function": "Functions",
        "class": "Classes",
        "exception": "Exceptions",
        "data": "Constants",
    }
    # summary table
    lines += [".. list-table::", "   :widths: 30 70", "   :class: ridelab-api-summary", ""]
    for kind in ("function", "class", "exception", "data", "module"):
        for name, obj in groups[kind]:
            target = _link(namespace, name, obj, kind, registry)
            if kind == "data":
                text = f"constant ({type(obj).__name__})"
            else:
                text = _summary(obj) or "\\ "
            lines += [f"   * - {target}", f"     - {text}"]
    lines.append("")

    for kind in ("function", "class", "exception", "data"):
        here = [(n, o) for n, o in groups[kind] if _home(registry, namespace, n, o) is None]
        if not here:
            continue
        lines += _title(headings[kind], "-")
        for name, obj in here:
            lines += _autodoc(namespace, name, obj, kind)
    if groups["module"]:
        lines += _title(headings["module"], "-")
        for name, _obj in groups["module"]:
            sub = f"{namespace}.{name}"
            fn = _callable_module_function(importlib.import_module(sub), name)
            note = f" Callable: ``{namespace}.{name}(...)`` is :func:`{sub}.{name}`." if fn else ""
            summary = _summary(importlib.import_module(sub)) or "(no public names yet)"
            link = f":doc:`{sub}`" if sub in registry.pages else f"``{sub}``"
            lines += [f"- {link} — {summary}{note}", ""]
    results = _result_classes(namespace, names)
    if results:
        lines += _title("Result objects", "-")
        lines += [
            "The classes returned by the functions above (from their return annotations):",
            "",
        ]
        new = []
        for cls in results:
            public = registry.public.get(id(cls))
            if public is None and cls not in registry.documented_results:
                registry.documented_results.add(cls)
                new.append(cls)
                target = f"{cls.__module__}.{cls.__qualname__}"
            else:
                target = public or f"{cls.__module__}.{cls.__qualname__}"
            lines.append(f"- :class:`~{target}` — {sanitize(summary_line(cls))}")
        lines.append("")
        for cls in new:
            lines += _autodoc(cls.__module__, cls.__qualname__, cls, "class")
    return "\n".join(lines) + "\n"


def _summary(obj: object) -> str:
    """Sanitized one-line summary; a module's leading ``"ridelab.x — "`` is dropped."""
    text = sanitize(summary_line(obj))
    if inspect.ismodule(obj):
        head = f"{obj.__name__} — "
        text = text[len(head) :] if text.startswith(head) else text
        text = "" if text.rstrip(".") == obj.__name__ else text
    return text[:1].upper() + text[1:]


def _home(registry: Registry, namespace: str, name: str, obj: object) -> str | None:
    """The public name under which ``obj`` is documented, when that is another namespace
    (every object is documented once: objects exported by several namespaces would otherwise
    be duplicate descriptions of the same canonical object)."""
    if inspect.ismodule(obj) or _kind(namespace, name, obj) == "data":
        return None
    home = registry.public.get(id(obj))
    return None if home in (None, f"{namespace}.{name}") else home


def _link(namespace: str, name: str, obj: object, kind: str, registry: Registry) -> str:
    if kind == "module":
        sub = f"{namespace}.{name}"
        return f":doc:`{name} <{sub}>`" if sub in registry.pages else f"``{name}``"
    role = {"function": "func", "class": "class", "exception": "exc", "data": "data"}[kind]
    home = _home(registry, namespace, name, obj)
    if home:
        return f":{role}:`{name} <{home}>`"
    return f":{role}:`~{namespace}.{name}`"


def _autodoc(namespace: str, name: str, obj: object, kind: str) -> list[str]:
    full = f"{namespace}.{name}"
    if kind == "function":
        return [f".. autofunction:: {full}", ""]
    if kind == "exception":
        return [f".. autoexception:: {full}", "   :show-inheritance:", ""]
    if kind == "class":
        return [
            f".. autoclass:: {full}",
            "   :members:",
            f"   :inherited-members: {_INHERITED_SKIP}",
            "   :show-inheritance:",
            "",
        ]
    value = repr(obj)
    out = [f".. autodata:: {full}"]
    if len(value) > 80 or "\n" in value:
        out.append("   :no-value:")
    return [*out, ""]


def write_pages(app) -> None:
    """``builder-inited``: (re)write the API pages and drop stale ones."""
    outdir = Path(app.srcdir) / GENERATED
    outdir.mkdir(parents=True, exist_ok=True)
    pages = namespaces(list(app.config.ridelab_api_roots), list(app.config.ridelab_api_extra))
    registry = Registry(pages)
    wanted = {f"{ns}.rst": page(ns, registry) for ns in pages}
    for stale in outdir.glob("*.rst"):
        if stale.name not in wanted:
            stale.unlink()
    for fname, text in wanted.items():
        path = outdir / fname
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")
