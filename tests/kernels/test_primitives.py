"""The primitives are real modules compiled against the generated head: the generated source
holds their bodies verbatim, the head defines every name the bodies take from it, the modules
below the package import no package ``__init__`` (no import circle), and the primitives take
grouped records instead of long positional lists."""

from __future__ import annotations

import ast
import importlib
import inspect
from pathlib import Path

import pytest

import ridelab as rl
from ridelab.kernels import codegen, records
from ridelab.model.builders import forced_oscillator

KERNELS = Path(codegen.__file__).parent


def _kernel():
    return rl.assemble(forced_oscillator(k1=1e4, c=50.0)).kernel


def _source():
    return _kernel().source


@pytest.mark.parametrize("name", ["primitives", "primitives_periodic"])
def test_each_primitive_file_is_an_importable_module_whose_body_the_kernel_holds(name):
    module = importlib.import_module(f"ridelab.kernels.{name}")
    text = inspect.getsource(module)
    body = text.partition(codegen._BODY_MARKER)[2].split("\n", 1)[1]
    assert body.strip() and body in _source()
    assert body in codegen.primitives_body()


def test_the_head_defines_what_the_bodies_take_from_it():
    stub = ast.parse((KERNELS / "_generated.pyi").read_text(encoding="utf-8"))
    declared = {n.target.id for n in stub.body if isinstance(n, ast.AnnAssign)}
    declared |= {n.name for n in stub.body if isinstance(n, ast.FunctionDef)}
    assert declared == {"N_DOF", "N_ROAD", "N_EL", "N_X", "N_SIG", "N_OUT", "unpack", "rhs",
                        "outputs_all"}
    namespace = vars(_kernel().module)
    assert declared <= namespace.keys()
    for code in records.STATUS:
        assert code in namespace.values()
    for prim in ("rk4", "rk4_profile", "ensemble", "signals", "dopri5", "newmark", "periodic",
                 "periodic_lyapunov", "periodic_batch", "monodromy", "evaluate",
                 "jacobian"):  # fmt: skip
        assert prim in namespace


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
    return out


def test_no_module_below_the_package_imports_the_package():
    for path in KERNELS.glob("*.py"):
        if path.name != "__init__.py":
            assert "ridelab.kernels" not in _imports(path), path.name


def test_the_primitives_take_records_not_long_argument_lists():
    namespace = vars(_kernel().module)
    for name in ("rk4", "rk4_profile", "ensemble", "signals", "periodic", "monodromy"):
        n_args = len(inspect.signature(namespace[name].py_func).parameters)
        assert n_args <= 13, (name, n_args)
    assert "OutputRows" in records.__all__
