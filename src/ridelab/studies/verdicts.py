"""Verdict rules of the seed studies: a claim's status computed from numbers, never typed.

A :class:`Rule` maps the numbers of a claim (ridelab's computed values, the paper's values, and
booleans of computed numbers) to one status of the single vocabulary :data:`STATUSES`:

- ``confirmed``: ridelab's result supports the claim within the rule's tolerance;
- ``partly``: part of the claim is supported, part is not;
- ``not reproduced``: ridelab's result contradicts the claim;
- ``not checkable``: the run cannot test it (the paper's data are missing, fitted here, or
  contradict each other by more than the rule allows).

The rules are plain functions of numbers, so a test can call them with synthetic numbers
(``tests/studies/test_claims_computed.py`` perturbs every number of every rule and checks that
the status follows).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Final

__all__ = [
    "CONFIRMED",
    "PARTLY",
    "NOT_REPRODUCED",
    "NOT_CHECKABLE",
    "STATUSES",
    "STATUS_MEANINGS",
    "Rule",
    "relative",
    "interval",
    "predicate",
    "tiers",
    "flips",
]

CONFIRMED: Final = "confirmed"
PARTLY: Final = "partly"
NOT_REPRODUCED: Final = "not reproduced"
NOT_CHECKABLE: Final = "not checkable"
#: the one vocabulary of claim statuses (stdout, CSV, HTML, summary.json, index)
STATUSES: Final = (CONFIRMED, PARTLY, NOT_REPRODUCED, NOT_CHECKABLE)
#: what each status means (the legend of every claims table)
STATUS_MEANINGS: Final = {
    CONFIRMED: "ridelab's result supports the claim within the rule's tolerance",
    PARTLY: "part of the claim is supported by ridelab's result, part is not",
    NOT_REPRODUCED: "ridelab's result contradicts the claim",
    NOT_CHECKABLE: "the run cannot test it (the paper's data are missing, fitted here, or "
    "contradict each other)",
}


def _number(numbers: Mapping[str, Any], key: str) -> float:
    from ridelab.errors import ParameterError

    if key not in numbers:
        raise ParameterError(f"numbers[{key!r}] missing: the rule needs {key!r}")
    x = numbers[key]
    return float("nan") if x is None else float(x)


@dataclass(frozen=True)
class Rule:
    """A verdict rule: the comparison, its tolerance's justification, and the function that
    decides the status from the claim's numbers.

    Parameters
    ----------
    text : str
        The comparison in one line, e.g. ``"|ridelab / paper − 1| ≤ 5 %"``.
    justification : str
        Why this tolerance (one line).
    decide : callable
        ``decide(numbers) -> status`` with ``numbers`` a mapping of names to floats or bools;
        a missing value (``None``, NaN) must give ``not reproduced`` or ``not checkable``.
    example : mapping
        Representative numbers (e.g. the full run's), for tests that perturb them.
    """

    text: str
    justification: str
    decide: Callable[[Mapping[str, Any]], str]
    example: Mapping[str, Any] = field(default_factory=dict)

    def __call__(self, numbers: Mapping[str, Any]) -> str:
        status = self.decide(numbers)
        if status not in STATUSES:
            raise ValueError(f"Rule {self.text!r} gave status {status!r}: expected one of "
                             f"{', '.join(STATUSES)}")
        return status

    def describe(self) -> str:
        """``"rule: <text> (<justification>)"``, for a claim's reason."""
        return f"rule: {self.text} ({self.justification})"


def relative(tol: float, justification: str, *, computed: str = "computed",
             paper: str = "paper", example: Mapping[str, Any] | None = None) -> Rule:
    """Confirmed where ``|computed / paper − 1| <= tol`` (tol a fraction, e.g. 0.05 for 5 %),
    not reproduced otherwise or where a value is missing."""

    def decide(n: Mapping[str, Any]) -> str:
        c, p = _number(n, computed), _number(n, paper)
        if not (math.isfinite(c) and math.isfinite(p)) or p == 0:
            return NOT_REPRODUCED
        return CONFIRMED if abs(c / p - 1) <= tol else NOT_REPRODUCED

    return Rule(f"|{computed} / {paper} − 1| ≤ {100 * tol:g} %", justification, decide,
                example or {computed: 1.0, paper: 1.0})


def interval(lo: float, hi: float, justification: str, *, key: str = "computed",
             example: Mapping[str, Any] | None = None) -> Rule:
    """Confirmed where ``lo <= numbers[key] <= hi``, not reproduced otherwise (or missing)."""

    def decide(n: Mapping[str, Any]) -> str:
        x = _number(n, key)
        return CONFIRMED if math.isfinite(x) and lo <= x <= hi else NOT_REPRODUCED

    return Rule(f"{lo:g} ≤ {key} ≤ {hi:g}", justification, decide,
                example or {key: 0.5 * (lo + hi)})


def predicate(text: str, justification: str, test: Callable[[Mapping[str, Any]], bool], *,
              example: Mapping[str, Any], otherwise: str = NOT_REPRODUCED,
              then: str = CONFIRMED) -> Rule:
    """``then`` where ``test(numbers)`` holds, ``otherwise`` where it does not: a sign,
    ordering or boolean rule of computed numbers (a NaN compares false)."""

    def decide(n: Mapping[str, Any]) -> str:
        return then if bool(test(n)) else otherwise

    return Rule(text, justification, decide, example)


def tiers(text: str, justification: str,
          steps: tuple[tuple[Callable[[Mapping[str, Any]], bool], str], ...], *,
          example: Mapping[str, Any], otherwise: str = NOT_REPRODUCED) -> Rule:
    """The status of the first ``(test, status)`` step whose test holds, else ``otherwise``."""

    def decide(n: Mapping[str, Any]) -> str:
        for test, status in steps:
            if bool(test(n)):
                return status
        return otherwise

    return Rule(text, justification, decide, example)


def _perturbations(x: Any) -> list[Any]:
    """Values near and far from ``x``: a flipped bool, shifted counts, scaled and shifted
    floats (a missing value: a few finite ones)."""
    if isinstance(x, bool):
        return [not x]
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return [0.0, 0.1, 0.2, 0.3, 1.0]
    if isinstance(x, int):
        return [x + 1, x - 1, 0, 1, 2 * x + 2, -x - 1]
    x = float(x)
    scaled = [x * (1 + d) for d in (-3.0, -2.0, -1.0, -0.5, -0.2, -0.05, -0.01, 0.01, 0.05, 0.2,
                                    0.5, 1.0, 9.0, 99.0)]
    shifted = [x + d for d in (-10.0, -1.0, -0.1, -1e-3, -1e-5, 1e-5, 1e-3, 0.1, 1.0, 10.0)]
    return scaled + shifted + [x / 10, x / 100, 0.0, 1.0, -1.0]


def flips(rule: Rule, numbers: Mapping[str, Any]) -> dict[str, Any]:
    """Perturbed numbers that change ``rule(numbers)``: for each number whose perturbation
    alone changes the status, the first such value; where no single number can (a rule that
    needs two conditions at once), the first pair that does. Empty: no number can change the
    status — a typed verdict."""
    base = rule(numbers)
    # besides near and far values, each number moved onto each other number (the computed
    # value onto the paper's, and back)
    others = [v for v in numbers.values() if isinstance(v, (int, float))
              and not isinstance(v, bool)]
    cand = {k: [*_perturbations(x), *([] if isinstance(x, bool) else others)]
            for k, x in numbers.items()}

    def changed(trial: Mapping[str, Any]) -> bool:
        try:
            return rule({**numbers, **trial}) != base
        except (ArithmeticError, ValueError, TypeError):
            return False

    out: dict[str, Any] = {}
    for key, values in cand.items():
        for y in values:
            if changed({key: y}):
                out[key] = y
                break
    if out:
        return out
    keys = list(cand)
    for i, a in enumerate(keys):
        for b in keys[i + 1:]:
            for ya in cand[a]:
                for yb in cand[b]:
                    if changed({a: ya, b: yb}):
                        return {a: ya, b: yb}
    return out
