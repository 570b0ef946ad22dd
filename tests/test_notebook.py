"""A notebook executed in a real kernel shows every result class's table, with its key numbers,
and each figure once (issue 21, item 2).

Every subclass of :class:`ridelab.results.Result` is built once, cheaply, in the kernel; for
each, three cells: the result as the cell's value (its HTML table, no figure), ``res.plot()``
as the cell's value (one image) and ``fig = res.plot()`` (no image). A last cell prints, from
the objects' own attributes, the numbers each table must show (rounded to 4 significant
digits, as displayed)."""

from __future__ import annotations

import json
import re

import pytest

SETUP = """\
%matplotlib inline
import json, warnings
import numpy as np
import ridelab as rl
from ridelab.control import Passive
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
warnings.simplefilter("ignore")
QC = rl.preset("elantra-quarter-car")
NL = rl.preset("bifurcation-quarter-car")
ROAD = rl.road.iso8608("C")
F = np.linspace(0.5, 30.0, 120)
OPT = {"transient_periods": 20, "record_periods": 8}
D = "suspension_damper.c1"
DUFF = forced_oscillator("duffing", mass=1.0, k1=1.0, k3=0.1, c=0.05)
FORCE = rl.HarmonicForce(at("mass"), 0.18, np.pi / 2)
BAND = rl.road.iso8608("C", n_min=0.011, n_max=2.5)
"""

#: name -> (the class, how it is built, the numbers its table shows from its attributes ``r``)
CASES = {
    "modes": ("ModesResult", "rl.modes(QC)",
              "[*r.natural_frequencies_hz, *r.damped_frequencies_hz, *r.damping_ratios]"),
    "frf": ("FrequencyResponse", "rl.frequency_response(QC, F)",
            "[v for i in range(len(r.outputs)) for v in (np.abs(r.H[:, i, 0]).max(), "
            "r.f[np.argmax(np.abs(r.H[:, i, 0]))])]"),
    "random": ("RandomResponse", "rl.random_response(QC, ROAD, speed=20.0, f=F)",
               "[r.rms[o] for o in r.outputs] + [r.std[o] for o in r.outputs]"),
    "el": ("EquivalentLinearization",
           "rl.equivalent_linearization(rl.preset('seed000-calibrated-half-car', alpha=0.8), "
           "rl.road.iso8608('C', n_min=0.01, n_max=10.0), speed=20.0, f=np.linspace(0.1, 30, 120))",
           "[r.rms[o] for o in r.outputs] + [r.epsilon, r.iterations]"),
    "sim": ("SimulationResult",
            "rl.simulate(QC, rl.road.bump(0.05, start=0.1, duration=0.1), speed=20.0, "
            "duration=0.5, dt=1e-3)",
            "[np.sqrt(np.mean(r.output_values[i] ** 2)) for i in range(len(r.outputs))]"),
    "mc": ("MonteCarloResult",
           "rl.monte_carlo(QC, ROAD, speed=20.0, n=4, duration=3.0, dt=2e-3, seed=1, "
           "psd_outputs=['body_acc'])",
           "[r.rms[o] for o in r.outputs] + [r.weighted_rms[o] for o in r.weighted_rms] + [r.n]"
           " + [v for o in r.outputs for v in r.rms_ci[o]]"),
    "periodic": ("PeriodicResult", "rl.periodic_response(NL, 3.0, 0.2, options=OPT)",
                 "[r.frequency_hz, r.lle, r.period] + [r.mean[o] for o in r.outputs]"),
    "sweep": ("SweepResult",
              "rl.sweep_response(NL, 'excitation.frequency_hz', np.linspace(3.0, 5.0, 3), "
              "amplitude=0.2, options=OPT)",
              "[np.nanmax(r.forward.equivalent_rms[o]) for o in r.outputs]"
              " + [v for j in r.jumps for v in (j.value_before, j.value_after)]"),
    "basins": ("BasinsResult",
               "rl.basins(NL, 4.0, 0.2, grid={'body.z': np.linspace(-0.5, 0.5, 3), "
               "'body.z_dot': np.linspace(-2.0, 2.0, 3)}, options=OPT)",
               "[a.fraction for a in r.attractors] + [a.lle for a in r.attractors]"),
    "regime_map": ("RegimeMapResult",
                   "rl.nonlinear.regime_map(NL, {'excitation.frequency_hz': [2.5, 4.0], "
                   "'excitation.amplitude': [0.1, 0.2]}, options=OPT)",
                   "[np.max(r.lle[0][r.regime_code[0] == c]) for c in np.unique(r.regime_code)]"),
    "hb": ("PeriodicOrbit", "rl.harmonic_balance(NL, 3.0, amplitude=0.2, harmonics=8)",
           "[r.frequency_hz, r.residual, np.max(np.abs(r.floquet_multipliers))]"
           " + [r.mean[o] for o in r.outputs]"),
    "branch": ("Branch",
               "rl.continuation(DUFF, 'excitation.frequency_hz', 0.8 / (2 * np.pi), "
               "1.6 / (2 * np.pi), excitation=FORCE, harmonics=1, options={'hill': False})",
               "[r.values[0], r.values[-1], len(r.values), int(np.sum(r.stable))]"
               " + [b.value for b in r.bifurcations]"),
    "curve": ("BifurcationCurve",
              "rl.nonlinear.continue_bifurcation(next(b for b in r_branch.bifurcations "
              "if b.kind == 'fold'), 'excitation.amplitude', 0.18, 0.01)",
              "[len(r.values[r.parameters[0]])]"
              " + [v for p in r.special_points for v in p.values.values()]"),
    "backbone": ("Backbone", "rl.nonlinear.backbone(NL, mode=0, stop=0.05, harmonics=8)",
                 "[r.linear_frequency_hz, len(r.amplitude), r.n_harmonics]"),
    "qp": ("QuasiPeriodicOrbit", "rl.nonlinear.quasi_periodic(NL, 3.5, 0.01, harmonics=(4, 4))",
           "[r.frequencies_hz[0], r.frequencies_hz[1], r.residual, r.defect]"),
    "torus": ("TorusBranch", "rl.nonlinear.continue_torus(r_qp, 3.6)",
              "[r.second_frequency_hz[0], r.second_frequency_hz[-1], len(r.values)]"),
    "tradeoff": ("Tradeoff",
                 "rl.control.tradeoff(QC.with_actuator('actuator', across='suspension'), "
                 "speed=20.0, road=ROAD, f=np.linspace(0.05, 80, 400), "
                 "designs=[Passive(damping={D: [500.0, 1500.0, 4000.0]})])",
                 "[len(r.labels), int(np.sum(r.pareto_optimal)), *r.comfort, "
                 "*r.working_space, *r.dtl]"),
    "sensitivity": ("Sensitivity",
                    "rl.sensitivity(QC, ROAD, speed=20.0, outputs=['body_acc', 'sws'], "
                    "parameters=[D, 'suspension.k1'])",
                    "[r.rms[o] for o in r.outputs] + list(r.parameters.values())"),
    "optimum": ("Optimum",
                "rl.optimize(QC, BAND, speed=20.0, f=np.linspace(0.0, 60.0, 600), "
                "objective='body_acc', constraints={'sws': ('<=', 0.011)}, parameters=[D], "
                "bounds={D: (300.0, 5000.0)})",
                "[r.n_evaluations, r.objective, *r.parameters.values()]"),
    "pareto": ("ParetoFront",
               "rl.pareto(QC, BAND, speed=20.0, objectives=('body_acc', 'sws'), "
               "parameters=[D], bounds={D: (300.0, 5000.0)}, n=4)",
               "[len(r.points), r.n_evaluations] + [v for o in r.outputs for v in r.values[o]]"),
    "verify": ("Verification", "r_optimum.verify(n=4, duration=4.0, dt=2e-3, seed=1)",
               "[r.n, r.confidence, r.duration] + [r.predicted[o] for o in r.outputs]"
               " + [r.monte_carlo[o] for o in r.outputs]"),
}


def _cells() -> list[str]:
    cells = [SETUP]
    for name, (_, build, _) in CASES.items():
        cells += [f"r_{name} = {build}\nr_{name}", f"r_{name}.plot()", f"fig = r_{name}.plot()"]
    numbers = ", ".join(f"{name!r}: [float(x) for x in (lambda r: {keys})(r_{name})]"
                        for name, (_, _, keys) in CASES.items())  # fmt: skip
    types = ", ".join(f"{name!r}: type(r_{name}).__name__" for name in CASES)
    cells.append(f"print(json.dumps({{{numbers}}}))\nprint(json.dumps({{{types}}}))")
    # every result class with a plot() is here: the subclasses of Result the kernel knows
    cells.append(
        "import importlib, pkgutil\n"
        "for m in pkgutil.walk_packages(rl.__path__, 'ridelab.'):\n"
        "    if not m.name.startswith(('ridelab.cli', 'ridelab.studies')):\n"
        "        importlib.import_module(m.name)\n"
        "def walk(c):\n"
        "    for s in c.__subclasses__():\n"
        "        yield s\n"
        "        yield from walk(s)\n"
        "print(json.dumps(sorted({c.__name__ for c in walk(rl.results.Result)})))"
    )
    cells.append("print(repr(r_frf))")
    return cells


def _images(cell) -> int:
    return sum("image/png" in out.get("data", {}) for out in cell.get("outputs", []))


def _stdout(cell) -> str:
    return "".join(o.get("text", "") for o in cell.outputs if o.get("name") == "stdout")


@pytest.fixture(scope="module")
def notebook(tmp_path_factory):
    # imported here: an imported ipykernel must not change this process for other tests
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(src) for src in _cells()]
    path = tmp_path_factory.mktemp("notebook")
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(path)}}).execute()  # fmt: skip
    errors = [o for c in nb.cells for o in c.outputs if o.get("output_type") == "error"]
    assert not errors, errors
    return nb


@pytest.mark.slow
def test_every_result_class_is_in_the_notebook(notebook):
    numbers_types = _stdout(notebook.cells[-3]).splitlines()
    types = json.loads(numbers_types[1])
    assert types == {name: cls for name, (cls, _, _) in CASES.items()}
    known = set(json.loads(_stdout(notebook.cells[-2])))
    assert known == set(types.values()), known ^ set(types.values())


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_each_result_shows_its_table_and_each_figure_once(notebook, name):
    k = 1 + 3 * list(CASES).index(name)
    value, shown, assigned = notebook.cells[k : k + 3]
    html = "".join(o.get("data", {}).get("text/html", "") for o in value.outputs)
    cls = CASES[name][0]
    assert f"<strong>{cls}:" in html and "<table>" in html and "<td>" in html, html[:300]
    assert "nan" not in html.lower()
    # the key numbers, from the object's attributes, as the table rounds them
    numbers = json.loads(_stdout(notebook.cells[-3]).splitlines()[0])[name]
    assert numbers, name
    for x in numbers:
        text = f"{x:.4g}"
        # a cell, a "key: value" line, an interval "lo – hi" or a "name = value" list
        found = re.search(rf"(?:>|: |– |= ){re.escape(text)}(?:<| –|,)", html)
        assert found, f"{name}: {text} not in {html}"
    # the result itself draws nothing; a figure as the cell's value: once; assigned: none
    assert _images(value) == 0
    assert _images(shown) == 1, name
    assert _images(assigned) == 0, name


@pytest.mark.slow
def test_a_repr_is_one_line(notebook):
    text = _stdout(notebook.cells[-1])
    assert text.count("\n") == 1 and text.startswith("FrequencyResponse(")
