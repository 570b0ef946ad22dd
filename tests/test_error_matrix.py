"""The error matrix: the same bad values fed to every public function give the same exception
class and the same message shape — the argument's name, its value and the rule.

A wrong type is a ``ParameterTypeError``, a wrong value a ``ParameterError`` (``RoadError`` for
road descriptions), an unknown output an ``UnknownOutputError``.
"""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import (
    ParameterError,
    ParameterTypeError,
    RidelabError,
    RoadError,
    UnknownOutputError,
)

QC = rl.preset("elantra-quarter-car")
ROAD = rl.road.iso8608("C")
BUMP = rl.road.bump(0.02, start=0.1, duration=0.1)
F = np.linspace(0.5, 20.0, 50)

#: public functions and their good keyword arguments
CALLS = {
    "assemble": (rl.assemble, (QC,), {"speed": 10.0}),
    "modes": (rl.modes, (QC,), {"speed": 10.0}),
    "frequency_response": (rl.frequency_response, (QC, F), {"speed": 10.0}),
    "random_response": (rl.random_response, (QC, ROAD), {"speed": 10.0, "f": F}),
    "equivalent_linearization": (
        rl.equivalent_linearization,
        (QC, ROAD),
        {"speed": 10.0, "f": F, "options": {"max_iter": 20}},
    ),
    "simulate": (rl.simulate, (QC, BUMP), {"speed": 10.0, "duration": 0.2, "dt": 1e-3}),
    "monte_carlo": (
        rl.monte_carlo,
        (QC, ROAD),
        {"speed": 10.0, "n": 2, "duration": 1.0, "dt": 2e-3, "seed": 1},
    ),
    "synthesize": (rl.road.synthesize, (ROAD,), {"length": 100.0, "dx": 0.05, "seed": 1}),
}

#: (function, argument, bad value, expected class); every positive real argument gets "20",
#: nan, inf and -1; those that must be > 0 also 0
POSITIVE = {
    "random_response": ["speed"],
    "equivalent_linearization": ["speed", "options.tol"],
    "simulate": ["duration", "dt", "rtol", "divergence_limit"],
    "monte_carlo": ["speed", "duration", "dt"],
    "synthesize": ["length", "dx"],
}
NONNEGATIVE = {"assemble": ["speed"], "modes": ["speed"], "frequency_response": ["speed"],
               "simulate": ["speed"]}  # fmt: skip
CASES = []
for fn, args in {**POSITIVE, **NONNEGATIVE}.items():
    for arg in args:
        CASES.append((fn, arg, "20", ParameterTypeError))
        CASES.append((fn, arg, None, ParameterTypeError))
        for bad in (np.nan, np.inf, -1.0):
            CASES.append((fn, arg, bad, ParameterError))
        if fn in POSITIVE and arg in POSITIVE[fn]:
            CASES.append((fn, arg, 0.0, ParameterError))
for fn in ("random_response", "equivalent_linearization"):
    CASES.append((fn, "f", [5.0], ParameterError))  # one point: an RMS of 0 otherwise
    CASES.append((fn, "f", [5.0, 1.0], ParameterError))
    CASES.append((fn, "f", "abc", ParameterTypeError))
CASES.append(("frequency_response", "f", [], ParameterError))
for fn in ("monte_carlo", "synthesize"):
    CASES.append((fn, "seed", -1, ParameterError))
    CASES.append((fn, "seed", "x", ParameterTypeError))
    CASES.append((fn, "seed", 1.5, ParameterTypeError))
for fn in ("monte_carlo",):
    CASES.append((fn, "n", 1, ParameterError))
    CASES.append((fn, "n", 2.5, ParameterTypeError))
for fn in ("random_response", "equivalent_linearization", "simulate", "monte_carlo",
           "frequency_response"):  # fmt: skip
    CASES.append((fn, "outputs", ["no_such_output"], UnknownOutputError))


def _call(fn, arg, value):
    func, args, kw = CALLS[fn]
    args = list(args)
    if arg == "f" and fn == "frequency_response":
        args[1] = value
    elif arg.startswith("options."):  # a field of the option object
        kw = {**kw, "options": {**kw["options"], arg.removeprefix("options."): value}}
    else:
        kw = {**kw, arg: value}
    return func(*args, **kw)


@pytest.mark.parametrize(("fn", "arg", "value", "error"), CASES,
                         ids=[f"{c[0]}-{c[1]}-{c[2]!r}" for c in CASES])  # fmt: skip
def test_bad_value_gives_the_class_and_names_argument_value_rule(fn, arg, value, error):
    with pytest.raises(error) as info:
        _call(fn, arg, value)
    exc = info.value
    assert isinstance(exc, RidelabError)
    msg = str(exc)
    if error is UnknownOutputError:
        assert "no_such_output" in msg and "available" in msg
        return
    assert arg.removeprefix("options.") in msg, msg
    shown = "nan" if isinstance(value, float) and np.isnan(value) else repr(value)
    if not isinstance(value, list):
        assert shown in msg or str(value) in msg, msg
    assert any(w in msg for w in ("must", "expected")), msg


@pytest.mark.parametrize("fn", ["random_response", "equivalent_linearization", "monte_carlo"])
def test_a_non_road_is_a_type_error(fn):
    func, args, kw = CALLS[fn]
    with pytest.raises(ParameterTypeError, match=r"road = .*expected a spectral road"):
        func(args[0], BUMP, **kw)


@pytest.mark.parametrize("fn", ["simulate"])
def test_a_spectral_road_is_not_an_excitation(fn):
    func, args, kw = CALLS[fn]
    with pytest.raises(ParameterTypeError, match=r"excitation = .*expected a road input"):
        func(args[0], ROAD, **kw)


@pytest.mark.parametrize("fn", list(CALLS))
def test_a_non_model_is_a_type_error(fn):
    if fn == "synthesize":
        pytest.skip("takes a road")
    func, args, kw = CALLS[fn]
    with pytest.raises(ParameterTypeError, match=r"model = .*expected a ridelab VehicleModel"):
        func("seed000", *args[1:], **kw)


def test_road_descriptions_raise_road_errors():
    with pytest.raises(RoadError):
        rl.road.iso8608("Z")
    with pytest.raises(RoadError):
        rl.road.iso8608(gd_n0=-1.0)
