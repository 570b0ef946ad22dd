"""Fuzzing the two text boundaries: scenario mappings through ``parse_scenario`` and
``--set`` strings through the CLI parser.

The property: success, or an exception from ``ridelab.errors`` whose message names the thing
(a key path, a parameter path, the ``--set`` item) — never another exception type. Each test
runs a bounded number of examples (a few seconds) and reports its counts with ``-s``.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections import Counter

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli._common import model_from_cli
from ridelab.cli.main import app
from ridelab.errors import RidelabError, ScenarioError
from ridelab.io.scenario import Scenario, parse_scenario

PRESETS = rl.presets()
QC = "elantra-quarter-car"
HC = "seed000-calibrated-half-car"
PATHS = sorted({p for name in (QC, HC) for p in rl.preset(name).parameters()})
OUTPUTS = sorted({o for name in (QC, HC) for o in rl.preset(name).output_names})
FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow], database=None)

# --- TOML-ish values -----------------------------------------------------------------------
words = st.text(st.characters(codec="utf-8", exclude_categories=["Cs"]), max_size=12)
numbers = st.one_of(
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -1.0, 1e-9, 2.0, 20.0, 1e300, math.nan, math.inf]),
)
scalars = st.one_of(numbers, st.booleans(), words, st.sampled_from(["C", "B", "pem", "lyapunov"]))
values = st.recursive(
    scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(words, inner, max_size=3)),
    max_leaves=8,
)


def _table(keys: dict[str, st.SearchStrategy]) -> st.SearchStrategy:
    """A table with a random subset of its real keys (values mostly sensible), sometimes an
    unknown key, sometimes not a table at all."""
    known = st.fixed_dictionaries({}, optional={k: st.one_of(s, values) for k, s in keys.items()})
    extra = st.dictionaries(words, values, max_size=1)
    return st.one_of(st.builds(lambda a, b: {**b, **a}, known, extra), known, known, values)


positive = st.floats(1e-3, 1e3)
speeds = st.one_of(st.lists(st.one_of(positive, numbers), min_size=0, max_size=4), values)
paths = st.one_of(st.sampled_from(PATHS), words)
param_values = st.one_of(positive, numbers, st.booleans(), words)
output_lists = st.lists(st.one_of(st.sampled_from(OUTPUTS), words), max_size=3)
freq = {"fmin": positive, "fmax": positive, "n": st.integers(-5, 300)}

SECTIONS = {
    "name": words,
    "speeds": speeds,
    "vehicle": _table(
        {
            "preset": st.one_of(st.sampled_from(PRESETS), words),
            "options": st.dictionaries(
                st.sampled_from(["alpha", "tyre_damping", "printed_stiffness", "variant", "x"]),
                param_values,
                max_size=2,
            ),
            "set": st.dictionaries(paths, param_values, max_size=3),
        }
    ),
    "road": _table(
        {
            "iso8608": st.sampled_from(["A", "C", "H", "Q", ""]),
            "gd_n0": st.one_of(positive, numbers),
            "w": st.sampled_from([2.0, 2.5, 0.0, -1.0]),
            "two_slope": st.sampled_from(["B", "C", "Z"]),
            "bound": st.sampled_from(["mean", "lower", "upper", "middle"]),
        }
    ),
    "modes": _table({"about": st.sampled_from(["equilibrium", "origin", "moon"])}),
    "frf": _table(freq),
    "random": _table(
        {**freq, "method": st.sampled_from(["pem", "lyapunov", "ouija"]), "outputs": output_lists}
    ),
    "equivalent_linearization": _table(
        {**freq, "tol": positive, "relaxation": st.floats(-1, 2), "max_iter": st.integers(-1, 9)}
    ),
    "simulate": _table(
        {
            "n": st.integers(-1, 3),
            "duration": positive,
            "dt": positive,
            "seed": st.integers(-2, 10),
            "outputs": output_lists,
            "discard": positive,
            "bump": _table(
                {
                    "height": st.one_of(positive, numbers),
                    "method": st.sampled_from(["rk4", "rk5", "scipy-Radau"]),
                }
            ),
        }
    ),
    "sweep": _table(
        {
            "parameters": st.dictionaries(paths, st.lists(param_values, max_size=3), max_size=2),
            "workers": st.integers(-1, 4),
        }
    ),
}
SAFE_SET = {  # parameter paths and value ranges each preset accepts
    QC: {"body.mass": (100.0, 400.0), "tyre.c": (0.0, 500.0), "tyre.lift_off": None},
    HC: {"body.mass": (500.0, 1500.0), "front_suspension.alpha": (0.5, 1.0)},
}
VALID_TABLES = {
    "road": st.sampled_from([{"iso8608": "C"}, {"gd_n0": 1e-4, "w": 2.0}, {"two_slope": "B"}]),
    "modes": st.sampled_from([{}, {"about": "origin"}]),
    "frf": st.builds(lambda n: {"n": n, "fmax": 30.0}, st.integers(2, 50)),
    "random": st.builds(lambda n: {"n": n}, st.integers(2, 50)),
    "simulate": st.builds(
        lambda n, d: {"n": n, "duration": d, "dt": 1e-3}, st.integers(1, 3), st.floats(2, 5)
    ),
}


@st.composite
def valid_scenarios(draw) -> dict:
    """A valid scenario, then (usually) one mutation: a value replaced, a key dropped or an
    unknown key added, somewhere in the tree."""
    preset = draw(st.sampled_from([QC, HC]))
    changes = {}
    for path in sorted(draw(st.sets(st.sampled_from(sorted(SAFE_SET[preset]))))):
        bounds = SAFE_SET[preset][path]
        changes[path] = draw(st.booleans() if bounds is None else st.floats(*bounds))
    data: dict = {
        "speeds": draw(st.lists(st.floats(1.0, 40.0), min_size=1, max_size=3, unique=True)),
        "vehicle": {"preset": preset, "set": changes},
        "road": draw(VALID_TABLES["road"]),
    }
    for name in draw(st.sets(st.sampled_from(["modes", "frf", "random", "simulate"]))):
        data[name] = draw(VALID_TABLES[name])
    if draw(st.booleans()):
        data["sweep"] = {
            "parameters": {
                "body.mass": draw(
                    st.lists(
                        st.floats(*SAFE_SET[preset]["body.mass"]),
                        min_size=1,
                        max_size=3,
                        unique=True,
                    )
                )
            }
        }
    return draw(st.one_of(st.just(data), _mutated(data)))


def _mutated(data: dict) -> st.SearchStrategy:
    def leaves(tree, prefix=()):
        for key, value in tree.items():
            yield (*prefix, key)
            if isinstance(value, dict):
                yield from leaves(value, (*prefix, key))

    def apply(path, how, new):
        out = __import__("copy").deepcopy(data)
        node = out
        for key in path[:-1]:
            node = node[key]
        if how == "drop":
            node.pop(path[-1])
        elif how == "extra":
            node[f"{path[-1]}_typo"] = new
        else:
            node[path[-1]] = new
        return out

    return st.builds(
        apply,
        st.sampled_from(list(leaves(data))),
        st.sampled_from(["drop", "extra", "set"]),
        values,
    )


scenarios = st.one_of(
    valid_scenarios(),
    valid_scenarios(),
    st.fixed_dictionaries(
        {"speeds": speeds, "vehicle": SECTIONS["vehicle"]},
        optional={k: v for k, v in SECTIONS.items() if k not in ("speeds", "vehicle")},
    ),
    st.dictionaries(st.one_of(st.sampled_from(list(SECTIONS)), words), values, max_size=4),
    values,
)

FIRST_KEY = re.compile(r'"(?:[^"\\]|\\.)*"|[A-Za-z0-9_-]+|\(top level\)')


def _names_its_key_paths(message: str, data) -> bool:
    """Every problem line is ``  <key path>: <message>`` with a path into the scenario; past
    the first 20 one summary line ``  … and N more`` counts the rest (issue 24, item 13)."""
    head, *lines = message.splitlines()
    count = re.fullmatch(r"fuzz: (\d+) problem\(s\)", head)
    more = re.fullmatch(r"  … and ([\d,]+) more", lines[-1]) if lines else None
    if more is not None:
        lines = lines[:-1]
    hidden = int(more.group(1).replace(",", "")) if more else 0
    if not count or int(count.group(1)) != len(lines) + hidden:
        return False
    roots = set(Scenario.model_fields) | {"(top level)"}
    if isinstance(data, dict):
        roots |= {str(k) for k in data}
    for line in lines:
        first = FIRST_KEY.match(line[2:]) if line.startswith("  ") else None
        if first is None:
            return False
        key = first.group(0)
        if (tomllib.loads(f"k = {key}")["k"] if key.startswith('"') else key) not in roots:
            return False
    return True


def test_fuzz_scenarios_give_a_scenario_or_a_scenario_error():
    counts: Counter = Counter()

    @settings(FAST, max_examples=800)
    @given(scenarios)
    def check(data):
        counts["cases"] += 1
        try:
            sc = parse_scenario(data, source="fuzz")
        except ScenarioError as exc:
            counts["clean errors"] += 1
            assert _names_its_key_paths(str(exc), data), str(exc)
            return
        counts["successes"] += 1
        assert isinstance(sc, Scenario)

    check()
    print(f"\nscenario fuzz: {dict(counts)}")
    assert counts["clean errors"] > 0 and counts["successes"] > 0


def _valid_text(path: str) -> st.SearchStrategy[str]:
    bounds = SAFE_SET[QC][path]
    if bounds is None:
        return st.sampled_from(["true", "0", "on", "no", "FALSE"])
    return st.floats(*bounds).map(repr)


likely_valid_items = st.sampled_from(sorted(SAFE_SET[QC])).flatmap(
    lambda p: _valid_text(p).map(lambda v: f"{p}={v}")
)
set_items = st.one_of(
    likely_valid_items,
    st.builds(
        lambda p, sep, v: f"{p}{sep}{v}",
        paths,
        st.sampled_from(["=", "=", " = ", "", "=="]),
        st.one_of(
            st.sampled_from(["true", "False", "1", "0", "yes", "nan", "-inf", "1e400", "", "="]),
            numbers.map(str),
            words,
        ),
    ),
    words,
)


def _names_the_item(message: str, items: list[str]) -> bool:
    """The message quotes the item or its path, whole or as an excerpt (a long or escaped
    value is cut to 80 characters, issue 24 item 13)."""
    from ridelab.errors import excerpt

    for item in items:
        path = item.partition("=")[0].strip()
        quoted = (path, repr(path), repr(item), item.strip(), excerpt(item), excerpt(path))
        if any(t and t in message for t in quoted):
            return True
    return False


def test_fuzz_set_strings_give_a_model_or_a_ridelab_error():
    counts: Counter = Counter()

    @settings(FAST, max_examples=1000)
    @given(
        st.sampled_from([QC]),
        st.lists(st.one_of(likely_valid_items, set_items), min_size=1, max_size=3),
    )
    def check(preset, items):
        counts["cases"] += 1
        try:
            model = model_from_cli(preset, items)
        except RidelabError as exc:
            counts["clean errors"] += 1
            assert _names_the_item(str(exc), items), (items, str(exc))
            return
        counts["successes"] += 1
        assert model.name == preset

    check()
    print(f"\n--set parser fuzz: {dict(counts)}")
    assert counts["clean errors"] > 0 and counts["successes"] > 0


def test_fuzz_set_strings_through_the_command_line():
    counts: Counter = Counter()
    runner = CliRunner()

    @settings(FAST, max_examples=120)
    @given(set_items)
    def check(item):
        counts["cases"] += 1
        # `presets PRESET --parameters` parses --set and builds the model, and solves nothing
        # (an analysis of an extreme but valid model may take long or fail to converge)
        res = runner.invoke(app, ["presets", QC, "--parameters", "--json", "--set", item])
        assert isinstance(res.exception, SystemExit | None), repr(res.exception)
        assert "Traceback" not in res.output
        if res.exit_code == 0:
            counts["successes"] += 1
            return
        counts["clean errors"] += 1
        assert res.exit_code == 2 and _names_the_item(res.output, [item]), res.output

    check()
    print(f"\n--set command-line fuzz: {dict(counts)}")
    assert counts["clean errors"] > 0


# --- issue 24: the shapes that found tracebacks (nesting, sizes, magnitudes, booleans) -----
EXTREMES = ["1e300", "-1e300", "1e-300", "5e-324", "1e308", "-0.0", "true", "false",
            "9223372036854775807", "0", "-1"]  # fmt: skip


def test_fuzz_extreme_set_values_through_a_command_that_computes():
    """``modes --set PATH=<extreme>``: a result or one ``error:`` line (exit 2), never a
    traceback (frf --set rear_tyre.c=1e300 was an OverflowError, front_hnes.n=1e308 a
    ZeroDivisionError)."""
    counts: Counter = Counter()
    runner = CliRunner()
    hnes_paths = sorted(rl.preset("hnes-half-vehicle").parameters())

    @settings(FAST, max_examples=80)
    @given(st.one_of(st.tuples(st.just(QC), st.sampled_from(sorted(SAFE_SET[QC]))),
                     st.tuples(st.just("hnes-half-vehicle"), st.sampled_from(hnes_paths))),
           st.sampled_from(EXTREMES))  # fmt: skip
    def check(preset_path, value):
        preset, path = preset_path
        res = runner.invoke(app, ["modes", preset, "--json", "--set", f"{path}={value}"])
        assert isinstance(res.exception, SystemExit | None), (path, value, repr(res.exception))
        assert "Traceback" not in res.output
        counts["successes" if res.exit_code == 0 else "clean errors"] += 1
        if res.exit_code:
            errors = [ln for ln in res.output.splitlines() if ln.startswith("error:")]
            assert res.exit_code == 2 and len(errors) == 1, res.output

    check()
    print(f"\nextreme --set fuzz: {dict(counts)}")
    assert counts["clean errors"] > 0 and counts["successes"] > 0


def _nested(kind: str, depth: int) -> str:
    if kind == "array":
        return "x = " + "[" * depth + "1" + "]" * depth
    if kind == "inline":
        return "x = " + "{a = " * depth + "1" + "}" * depth
    return ".".join(["k"] * depth) + " = 1"


def test_fuzz_scenario_shapes_end_in_a_scenario_or_a_short_error(tmp_path):
    """Nesting of any depth, long keys, extreme magnitudes and booleans where numbers go,
    appended to a valid scenario: ``validate`` exits 0 or 2 with at most a few KB, never a
    traceback (a 1,000-deep TOML was a RecursionError, a 50 MB key 52.8 MB on stderr)."""
    runner = CliRunner()
    counts: Counter = Counter()
    base = f'speeds = [20.0]\n[vehicle]\npreset = "{QC}"\n'
    path = tmp_path / "shape.toml"

    @settings(FAST, max_examples=60)
    @given(st.one_of(
        st.builds(_nested, st.sampled_from(["array", "inline", "dotted"]),
                  st.integers(1, 3000)).map(lambda t: f"[extra]\n{t}\n"),
        st.builds(lambda n, v: f'[vehicle.set]\n"{"k" * n}" = {v}\n',
                  st.integers(1, 300_000), st.sampled_from(EXTREMES)),
        st.builds(lambda p, v: f'[vehicle.set]\n"{p}" = {v}\n',
                  st.sampled_from(PATHS), st.sampled_from(EXTREMES)),
        st.builds(lambda v, n: f"[modes]\n[simulate]\nn = {v}\nduration = {n}\n",
                  st.sampled_from(EXTREMES), st.sampled_from(EXTREMES)),
        st.builds(lambda v, k: "speeds2 = 1\n" if k else f"[frf]\nn = {v}\nfmax = {v}\n",
                  st.sampled_from(EXTREMES), st.booleans()),
    ))  # fmt: skip
    def check(extra):
        path.write_text(base + extra)
        res = runner.invoke(app, ["validate", str(path)])
        assert isinstance(res.exception, SystemExit | None), repr(res.exception)
        assert "Traceback" not in res.output and len(res.output) < 20_000
        assert res.exit_code in (0, 2), res.output
        counts["valid" if res.exit_code == 0 else "clean errors"] += 1

    check()
    print(f"\nscenario shape fuzz: {dict(counts)}")
    assert counts["clean errors"] > 0
