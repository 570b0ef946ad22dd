"""Source generation: one specialized numba module per model *structure*.

The structure of an assembled system is what its compiled code depends on: the element types
and their order, which DOFs and road inputs each element (and sensor) reads, with which
coefficients are 0 or ±1, and which bodies have a displacement-dependent mass. Parameter values
— element parameter rows, the other port coefficients (lever arms), masses, gravity, the
equilibrium — are read from arrays when a primitive starts, so ``model.replace(...)`` and
sweeps over values reuse the compiled code. The key of the generated module hashes the
structure, the source of the element laws and the ridelab and numba versions.

The generated right-hand side is plain readable Python (``ridelab kernel PRESET --show``
prints it): each element's deflection and rate as sums of the state variables, its law
(:mod:`ridelab.model.elements.registry`) called on scalars, the generalized forces and the
accelerations written out per DOF; and ``outputs_all``, every output of the model's complete
output map as a sum of its non-zero terms (the output map's sparsity pattern is part of the
structure, its values are read from the parameter vector). The primitives of
:mod:`ridelab.kernels.primitives` (their bodies follow it in the module) call them. The key
also hashes this file and :mod:`ridelab.kernels.records`, so a change of the generator gives
new modules instead of stale compiled code.
"""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ridelab.model.elements.registry import ELEMENT_KINDS

__all__ = ["Structure", "structure_of", "generate_source", "parameter_vector", "N_PAR"]

#: width of the parameter rows of the kernels' parameter matrix (rows are zero-padded)
N_PAR = max(k.n_params for k in ELEMENT_KINDS)

_KIND_BY_CODE = {k.code: k for k in ELEMENT_KINDS}


def _pattern(row: np.ndarray) -> tuple[tuple[int, str], ...]:
    """Sparsity of a coefficient row: (index, "+"/"-"/"g") for each non-zero."""
    out = []
    for j in np.flatnonzero(row):
        c = float(row[j])
        out.append((int(j), "+" if c == 1.0 else "-" if c == -1.0 else "g"))
    return tuple(out)


@dataclass(frozen=True)
class Structure:
    """What the compiled code of an assembled system depends on (hashable).

    Attributes
    ----------
    n_dof, n_road : int
        Numbers of DOFs and road inputs.
    codes : tuple of int
        Element type codes, in element order.
    g, h, gs, hs, gsv, hsv : tuple
        Per element, the sparsity patterns of its port, sensor and velocity-sensor
        coefficients on the DOFs and road inputs (``(index, "+" | "-" | "g")``).
    variable_mass : tuple of int
        DOFs with a displacement-dependent inertia.
    out : tuple
        Per output of the model's complete output map (in the model's order), the sparsity
        pattern of its row of ``S`` on the signal vector and whether its constant ``y0`` is
        non-zero: ``(pattern, has_y0)``. The generated ``outputs_all`` evaluates exactly these
        terms as straight-line code.
    """

    n_dof: int
    n_road: int
    codes: tuple[int, ...]
    g: tuple
    h: tuple
    gs: tuple
    hs: tuple
    gsv: tuple
    hsv: tuple
    variable_mass: tuple[int, ...]
    out: tuple = ()

    @property
    def n_el(self) -> int:
        return len(self.codes)

    @property
    def n_states(self) -> tuple[int, ...]:
        return tuple(_KIND_BY_CODE[c].n_states for c in self.codes)

    @property
    def n_x(self) -> int:
        return 2 * self.n_dof + sum(self.n_states)

    @property
    def n_out(self) -> int:
        return len(self.out)

    @property
    def n_sig(self) -> int:
        return 3 * self.n_dof + self.n_el + 2 * self.n_road

    def general_coefficients(self) -> list[tuple[str, int, int]]:
        """The coefficients read from arrays (neither 0 nor ±1): (matrix, row, column)."""
        out: list[tuple[str, int, int]] = []
        pairs = (("G", self.g), ("H", self.h), ("GS", self.gs), ("HS", self.hs),
                 ("GSv", self.gsv), ("HSv", self.hsv))  # fmt: skip
        for name, rows in pairs:
            for e, row in enumerate(rows):
                out.extend((name, e, j) for j, kind in row if kind == "g")
        return out

    def output_coefficients(self) -> list[tuple[int, int]]:
        """The entries of the output map read from the parameter vector (neither 0 nor ±1):
        (output row, signal index)."""
        return [(i, j) for i, (row, _) in enumerate(self.out) for j, kind in row if kind == "g"]

    def key(self) -> str:
        """Hash of the structure, the element laws' source, the generator's and primitives'
        source and the library versions."""
        import numba

        import ridelab

        laws = "".join(_KIND_BY_CODE[c].source for c in sorted(set(self.codes)))
        text = repr(self) + laws + "".join(_primitive_files() + _key_files())
        text += _GENERATOR_VERSION
        text += ridelab.__version__ + numba.__version__
        return hashlib.sha256(text.encode()).hexdigest()[:20]


#: bump when the generated code changes shape (part of the cache key)
_GENERATOR_VERSION = "6"  # 2: nogil (threads run kernels side by side); 3: primitives.py;
# 4: velocity sensors of their own; 5: numba's cache replaced by the verified one (trust.py);
# 6: the complete output map as straight-line code (outputs_all), its pattern in the key


def structure_of(system) -> Structure:
    """The :class:`Structure` of an :class:`~ridelab.model.system.AssembledSystem`."""
    return Structure(
        n_dof=system.n_dof,
        n_road=system.n_road,
        codes=tuple(int(c) for c in system.type_codes),
        g=tuple(_pattern(r) for r in system.G),
        h=tuple(_pattern(r) for r in system.H),
        gs=tuple(_pattern(r) for r in system.GS),
        hs=tuple(_pattern(r) for r in system.HS),
        gsv=tuple(_pattern(r) for r in system.GSv),
        hsv=tuple(_pattern(r) for r in system.HSv),
        variable_mass=tuple(int(j) for j in np.flatnonzero(np.any(system.mass_poly != 0, 1))),
        out=_output_patterns(system.output_map()),
    )


def _output_patterns(om) -> tuple:
    """``(pattern, has_y0)`` of each row of an output map (:attr:`Structure.out`)."""
    return tuple((_pattern(row), bool(c != 0.0)) for row, c in zip(om.S, om.y0, strict=True))


def parameter_vector(system, structure: Structure) -> np.ndarray:
    """The values the generated code reads at entry, in the order of
    :func:`generate_source`'s ``unpack``: parameter rows (padded to ``N_PAR``), general port
    coefficients, masses, mass polynomials, gravity forces, ``q_s``, sensor equilibria, static
    element forces ``f_s``, then the complete output map's general entries and constants."""
    P = np.zeros((structure.n_el, N_PAR))
    for e, row in enumerate(system.params):
        P[e, : row.size] = row
    mats = {"G": system.G, "H": system.H, "GS": system.GS, "HS": system.HS,
            "GSv": system.GSv, "HSv": system.HSv}  # fmt: skip
    gv = [mats[m][e, j] for m, e, j in structure.general_coefficients()]
    om = system.output_map()
    sv = [om.S[i, j] for i, j in structure.output_coefficients()]
    return np.concatenate(
        [
            P.ravel(),
            np.asarray(gv, float),
            system.mass,
            system.mass_poly.ravel(),
            system.gravity_force,
            system.equilibrium.q,
            system.sensor_static,
            system.static_force,
            np.asarray(sv, float),
            om.y0,
        ]
    ).astype(float)


def _sum(terms: list[str]) -> str:
    """``0.0 + t1 + t2 …`` written as the interpreter summed (same rounding)."""
    if not terms:
        return "0.0"
    out = terms[0][2:] if terms[0].startswith("+ ") else f"-{terms[0][2:]}"
    for t in terms[1:]:
        out += f" {t}"
    return out


def _combination(pattern, var, coef_name) -> list[str]:
    terms = []
    for j, kind in pattern:
        if kind == "+":
            terms.append(f"+ {var}{j}")
        elif kind == "-":
            terms.append(f"- {var}{j}")
        else:
            terms.append(f"+ {coef_name(j)} * {var}{j}")
    return terms


def generate_source(structure: Structure) -> str:
    """Python source of the structure's module: the head (constants, ``unpack`` — parameter
    vector → tuple — and ``rhs``), then the bodies of :mod:`ridelab.kernels.primitives` and
    :mod:`ridelab.kernels.primitives_periodic`."""
    lines: list[str] = []
    names = _parameter_names(structure)
    _emit_head(structure, lines.append)
    _emit_unpack(names, _used_parameters(structure), lines.append)
    _emit_rhs(structure, names, lines.append)
    _emit_outputs(structure, names, lines.append)
    lines.append(primitives_body())
    return "\n".join(lines) + "\n"


def _emit_head(s: Structure, emit) -> None:
    """Module docstring, imports, the compiled element laws and the structure's sizes."""
    codes = sorted(set(s.codes))
    emit(f'"""Generated by ridelab: kernel of structure {s.key()}.')
    emit("")
    emit(f"{s.n_dof} DOFs, {s.n_road} road inputs, elements (type codes) {list(s.codes)}.")
    emit("State x = [q (n_dof), q̇ (n_dof), internal states]. Do not edit: regenerated on change.")
    emit("The primitives below the head are the bodies of ridelab/kernels/primitives*.py.")
    emit('"""')
    emit("import numpy as np")
    emit("from numba import njit, prange")
    emit(f"from ridelab.kernels.records import {', '.join(_STATUS_NAMES)}")
    for c in codes:
        k = _KIND_BY_CODE[c]
        emit(f"from {k.law.__module__} import {k.law.__name__} as _law_{c}")
    emit("")
    # numba's own disk cache unpickles what it finds: ridelab.kernels.trust attaches a
    # verified one to every function after the module is executed
    emit('_JIT = dict(cache=False, error_model="numpy", nogil=True)  # cache: see trust.py')
    for c in codes:
        emit(f'law_{c} = njit(inline="always", **_JIT)(_law_{c})')
    emit("")
    emit(f"N_DOF, N_ROAD, N_EL, N_X = {s.n_dof}, {s.n_road}, {s.n_el}, {s.n_x}")
    emit(f"N_OUT = {s.n_out}  # outputs of the complete output map (outputs_all)")
    emit("N_SIG = 3 * N_DOF + N_EL + 2 * N_ROAD  # signal vector [q - q_s, q̇, q̈, f - f_s, r, ṙ]")
    emit("")


def _parameter_names(s: Structure) -> list[str]:
    """Names of the parameter vector's entries, in the order of :func:`parameter_vector`."""
    n = s.n_dof
    names: list[str] = []
    for e in range(s.n_el):
        names += [f"p{e}_{k}" for k in range(N_PAR)]
    names += [_general_name(m, e, j) for m, e, j in s.general_coefficients()]
    names += [f"m{j}" for j in range(n)]
    names += [f"m{j}_{k}" for j in range(n) for k in (1, 2)]
    names += [f"w{j}" for j in range(n)]
    names += [f"qs{j}" for j in range(n)]
    names += [f"ys{e}" for e in range(s.n_el)]
    names += [f"fs{e}" for e in range(s.n_el)]
    names += [f"s{i}_{j}" for i, j in s.output_coefficients()]
    names += [f"y0_{i}" for i in range(s.n_out)]
    return names


def _general_name(m: str, e: int, j: int) -> str:
    """The scalar name of a general coefficient (matrix ``m``, element ``e``, column ``j``)."""
    return f"{m.lower()}{e}_{j}"


def _emit_unpack(names: list[str], used: set[str], emit) -> None:
    emit("")
    emit('@njit(inline="always", **_JIT)')
    emit("def unpack(pv):")
    emit('    """The parameter vector (``parameter_vector``) as a tuple of scalars."""')
    emit("    return (")
    for i, nm in enumerate(names):
        if nm in used:
            emit(f"        pv[{i}],  # {nm}")
    emit("    )")
    emit("")
    emit("")


def _emit_rhs(s: Structure, names: list[str], emit) -> None:
    """``rhs``: deflections and rates, the element laws, generalized forces, accelerations."""
    n, used = s.n_dof, _used_parameters(s)
    emit('@njit(inline="always", **_JIT)')
    emit("def rhs(x, xo, r, rd, load, pars, xd, o, f):")
    emit('    """ẋ at x[xo:xo+N_X] with road r, ṙ and generalized load into xd[o:o+N_X];')
    emit('    element forces into f. Returns False when a body mass became non-positive."""')
    emit("    (" + ", ".join(nm for nm in names if nm in used) + ",) = pars")
    for j in range(n):
        emit(f"    q{j} = x[xo + {j}]")
    for j in range(n):
        emit(f"    u{j} = x[xo + {n + j}]")
    for j in range(s.n_road):
        emit(f"    r{j} = r[{j}]")
        emit(f"    rd{j} = rd[{j}]")
    _emit_elements(s, emit)
    for e in range(s.n_el):
        emit(f"    f[{e}] = f{e}")
    ok_terms = _emit_accelerations(s, emit)
    for j in range(n):
        emit(f"    xd[o + {j}] = u{j}")
    for j in range(n):
        emit(f"    xd[o + {n + j}] = a{j}")
    emit(f"    return {' and '.join(ok_terms) if ok_terms else 'True'}")
    emit("")


def _signal(s: Structure, j: int) -> tuple[str, str]:
    """Name and defining expression of entry ``j`` of the signal vector
    ``[q − q_s, q̇, q̈, f − f_s, r, ṙ]`` in ``outputs_all``."""
    n, ne, nr = s.n_dof, s.n_el, s.n_road
    if j < n:
        return f"dq{j}", f"x[{j}] - qs{j}"
    if j < 2 * n:
        return f"qd{j - n}", f"x[{j}]"
    if j < 3 * n:
        return f"qdd{j - 2 * n}", f"xd[o + {j - n}]"
    if j < 3 * n + ne:
        e = j - 3 * n
        return f"df{e}", f"f[{e}] - fs{e}"
    if j < 3 * n + ne + nr:
        return f"r{j - 3 * n - ne}", f"r[{j - 3 * n - ne}]"
    return f"rd{j - 3 * n - ne - nr}", f"rd[{j - 3 * n - ne - nr}]"


def _emit_outputs(s: Structure, names: list[str], emit) -> None:
    """``outputs_all``: every output of the complete output map, its non-zero terms written
    out in the order of the compressed rows (ascending signal index, after ``y0``), so each
    output is bitwise the sum of the sparse loop of ``outputs_at``."""
    at = {nm: i for i, nm in enumerate(names)}
    emit('@njit(inline="always", **_JIT)')
    emit("def outputs_all(x, xd, o, f, r, rd, pv, Y, row):")
    emit('    """Every output of the model (``N_OUT``, in the model\'s order) at the state x with')
    emit('    derivative xd[o:], forces f and road r, ṙ into Y[:, row]; the coefficients and')
    emit("    equilibria read from the parameter vector pv here (measured: unpacked with the")
    emit('    right-hand side\'s scalars, they slowed the whole loop by register pressure)."""')
    for nm in names:
        if nm in _used_by_outputs(s):
            emit(f"    {nm} = pv[{at[nm]}]")
    for j in sorted({j for row, _ in s.out for j, _ in row}):
        name, expr = _signal(s, j)
        emit(f"    {name} = {expr}")
    for i, (row, has_y0) in enumerate(s.out):
        terms = []
        for j, kind in row:
            sig = _signal(s, j)[0]
            sign = "-" if kind == "-" else "+"
            terms.append(f"{sign} s{i}_{j} * {sig}" if kind == "g" else f"{sign} {sig}")
        expr = " ".join([f"y0_{i}", *terms]) if has_y0 else _sum(terms)
        emit(f"    Y[{i}, row] = {expr}")
    emit("")


def _emit_elements(s: Structure, emit) -> None:
    """Per element: deflection, rate (and sensor signals), the law call, state derivatives."""
    zi = 2 * s.n_dof
    for e, c in enumerate(s.codes):
        k = _KIND_BY_CODE[c]
        emit(f"    # element {e}: {k.name}")

        def gname(m, e=e):
            return lambda j: _general_name(m, e, j)

        d_terms = _combination(s.g[e], "q", gname("G")) + _combination(s.h[e], "r", gname("H"))
        v_terms = _combination(s.g[e], "u", gname("G")) + _combination(s.h[e], "rd", gname("H"))
        emit(f"    d{e} = {_sum(d_terms)}")
        emit(f"    v{e} = {_sum(v_terms)}")
        if k.control:
            ys_terms = [f"- ys{e}"] + _combination(s.gs[e], "q", gname("GS"))
            ys_terms += _combination(s.hs[e], "r", gname("HS"))
            vs_terms = _combination(s.gsv[e], "u", gname("GSv"))
            vs_terms += _combination(s.hsv[e], "rd", gname("HSv"))
            emit(f"    ys_{e} = {_sum(ys_terms)}")
            emit(f"    vs_{e} = {_sum(vs_terms)}")
            sens = f"ys_{e}, vs_{e}"
        else:
            sens = "0.0, 0.0"
        states = [f"x[xo + {zi + i}]" for i in range(k.n_states)]
        args = [f"p{e}_{i}" for i in range(k.n_params)] + [f"d{e}", f"v{e}", sens] + states
        outs = [f"f{e}"] + [f"zd{e}_{i}" for i in range(k.n_states)]
        emit(f"    ({', '.join(outs)},) = law_{c}({', '.join(args)})")
        for i in range(k.n_states):
            emit(f"    xd[o + {zi + i}] = zd{e}_{i}")
        zi += k.n_states


def _emit_accelerations(s: Structure, emit) -> list[str]:
    """``a_j = (w_j + load_j − Σ G f) / m_j`` (scaled by a displacement-dependent mass);
    returns the mass-positivity conditions."""
    ok_terms = []
    for j in range(s.n_dof):
        terms = [f"w{j}", f"load[{j}]"]
        for e in range(s.n_el):
            for jj, kind in s.g[e]:
                if jj != j:
                    continue
                if kind == "+":
                    terms.append(f"- f{e}")
                elif kind == "-":
                    terms.append(f"+ f{e}")
                else:
                    terms.append(f"- {_general_name('G', e, j)} * f{e}")
        emit(f"    a{j} = ({' + '.join(terms[:2])} {' '.join(terms[2:])}) / m{j}")
        if j in s.variable_mass:
            emit(f"    dq{j} = q{j} - qs{j}")
            emit(f"    mm{j} = m{j} + dq{j} * (m{j}_1 + dq{j} * m{j}_2)")
            emit(f"    a{j} *= m{j} / mm{j}")
            ok_terms.append(f"mm{j} > 0.0")
    return ok_terms


#: the files whose bodies (below _BODY_MARKER) follow the generated head, in this order
_BODY_FILES = ("primitives.py", "primitives_periodic.py")
#: the files the key hashes whole besides them: the generator itself (so a change of the
#: generated text changes the key) and the argument records (the compiled signatures)
_KEY_FILES = ("codegen.py", "records.py")
_BODY_MARKER = "# ---- BODY: from here on copied into every generated kernel module"

_STATUS_NAMES = ("OK", "NONFINITE", "EXPLODED", "BAD_MASS", "MAX_STEPS", "UNDERFLOW",
                 "NEWTON_FAILED")  # fmt: skip


@functools.cache
def _primitive_files() -> tuple[str, ...]:
    here = Path(__file__).parent
    return tuple((here / name).read_text(encoding="utf-8") for name in _BODY_FILES)


@functools.cache
def _key_files() -> tuple[str, ...]:
    here = Path(__file__).parent
    return tuple((here / name).read_text(encoding="utf-8") for name in _KEY_FILES)


def primitives_body() -> str:
    """The primitives' source as the generated modules hold it: the body of each file of
    :data:`_BODY_FILES` (what follows its ``BODY`` marker line)."""
    parts = []
    for name, text in zip(_BODY_FILES, _primitive_files(), strict=True):
        _, marker, body = text.partition(_BODY_MARKER)
        if not marker:
            raise ImportError(f"ridelab.kernels: {name} has no BODY marker line")
        parts.append(body.split("\n", 1)[1])
    return "\n".join(parts)


def _used_parameters(s: Structure) -> set[str]:
    used: set[str] = set()
    for e, c in enumerate(s.codes):
        used |= {f"p{e}_{i}" for i in range(_KIND_BY_CODE[c].n_params)}
        if _KIND_BY_CODE[c].control:
            used.add(f"ys{e}")
    for m, e, j in s.general_coefficients():
        used.add(f"{m.lower()}{e}_{j}")
    for j in range(s.n_dof):
        used |= {f"m{j}", f"w{j}"}
        if j in s.variable_mass:
            used |= {f"m{j}_1", f"m{j}_2", f"qs{j}"}
    return used


@functools.cache
def _used_by_outputs(s: Structure) -> frozenset[str]:
    """The parameters ``outputs_all`` reads."""
    used: set[str] = set()
    for i, (row, has_y0) in enumerate(s.out):
        for j, kind in row:
            if kind == "g":
                used.add(f"s{i}_{j}")
            if j < s.n_dof:
                used.add(f"qs{j}")
            elif 3 * s.n_dof <= j < 3 * s.n_dof + s.n_el:
                used.add(f"fs{j - 3 * s.n_dof}")
        if has_y0:
            used.add(f"y0_{i}")
    return frozenset(used)
