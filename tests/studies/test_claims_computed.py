"""Every claim verdict of every seed study is computed from numbers by a rule, never typed.

The meta-test: each study's verdict rules (``RULES`` of seed000, seed001, seed002_claims,
seed003, seed004.report) are called with numbers and with those numbers perturbed; a rule
whose status no perturbation can change is a typed verdict and fails. The rules are plain
functions of numbers, so this runs without the studies; the quick run of seed 000 (the
cheapest study) checks that the claims its builder makes all carry a rule, and that each
rule's status follows its numbers there too.
"""

from __future__ import annotations

import math

import pytest

from ridelab.studies import seed000, seed001, seed002_claims, seed003
from ridelab.studies import verdicts as V
from ridelab.studies.report import Claim
from ridelab.studies.seed004 import report as seed004_report

STUDIES = {"seed-000": seed000.RULES, "seed-001": seed001.RULES,
           "seed-002": seed002_claims.RULES, "seed-003": seed003.RULES,
           "seed-004": seed004_report.RULES}  # fmt: skip
ALL_RULES = [(study, key, rule) for study, rules in STUDIES.items()
             for key, rule in rules.items()]  # fmt: skip


@pytest.mark.parametrize(("study", "key", "rule"), ALL_RULES,
                         ids=[f"{s}:{k}" for s, k, _ in ALL_RULES])
def test_every_rule_changes_with_its_numbers(study, key, rule):
    status = rule(rule.example)
    assert status in V.STATUSES
    moved = V.flips(rule, rule.example)
    assert moved, f"{study} {key}: no perturbed number changes the verdict {status!r}"
    if len(moved) == 2 and len(rule.example) > 1 and all(
            rule({**rule.example, k: v}) == status for k, v in moved.items()):
        assert rule({**rule.example, **moved}) != status  # two conditions at once
    else:
        for name, value in moved.items():  # each flip is real: re-evaluated by hand
            assert rule({**rule.example, name: value}) != status
    assert rule.text.strip() and rule.justification.strip()


def test_the_claims_count_of_the_issue_are_all_rules():
    # the ~13 typed claims of issue 19 (seed 000: 1, 001: 2, 003: 6, 004: 4) are rules now
    assert len(seed000.RULES) == 5 and len(seed001.RULES) == 4
    assert len(seed003.RULES) == 9 and len(seed004_report.RULES) == 8
    assert len(seed002_claims.RULES) == 16


def test_relative_interval_predicate_rules_against_hand_values():
    r = V.relative(0.05, "j")
    assert r({"computed": 1.049, "paper": 1.0}) == V.CONFIRMED
    assert r({"computed": 1.051, "paper": 1.0}) == V.NOT_REPRODUCED
    assert r({"computed": math.nan, "paper": 1.0}) == V.NOT_REPRODUCED
    i = V.interval(0.032, 0.05, "j")
    assert i({"computed": 0.032}) == V.CONFIRMED and i({"computed": 0.0319}) == V.NOT_REPRODUCED
    assert i({"computed": None}) == V.NOT_REPRODUCED
    t = V.tiers("t", "j", ((lambda n: n["x"] > 2, V.CONFIRMED), (lambda n: n["x"] > 1, V.PARTLY)),
                example={"x": 0})
    assert [t({"x": x}) for x in (3, 1.5, 0.5)] == [V.CONFIRMED, V.PARTLY, V.NOT_REPRODUCED]


def test_claim_status_follows_its_rule_and_a_typed_contradiction_raises():
    rule = seed003.RULES["bump_pitch"]
    c = Claim("pitch", None, "r", rule=rule, numbers={"computed": 0.0221, "paper": 0.022})
    assert c.status == V.CONFIRMED and c.computed and "rule: " in c.record()["reason"]
    moved = Claim("pitch", None, "r", rule=rule, numbers={"computed": 0.0240, "paper": 0.022})
    assert moved.status == V.NOT_REPRODUCED
    with pytest.raises(ValueError, match="rule gives"):
        Claim("pitch", V.CONFIRMED, "r", rule=rule, numbers={"computed": 0.03, "paper": 0.022})


def test_seed002_jump_and_amplitude_rules_on_the_issue_numbers():
    R = seed002_claims.RULES
    # C9: no fold at 0.1 m and the directions equal to 4 digits: confirmed; a fold pair
    # with the directions apart: not reproduced
    assert R["C9"]({"n_folds": 0, "fb_difference": 1e-4}) == V.CONFIRMED
    assert R["C9"]({"n_folds": 2, "fb_difference": 0.05}) == V.NOT_REPRODUCED
    # C10: 2.5× growth for 1.5× amplitude, no escape: partly; proportional growth: no
    assert R["C10"]({"n_unstable": 0, "peak_growth": 2.5, "amplitude_ratio": 1.5}) == V.PARTLY
    assert R["C10"]({"n_unstable": 0, "peak_growth": 1.5, "amplitude_ratio": 1.5}) \
        == V.NOT_REPRODUCED
    # C11: the cusp at 0.1697 m rounds to 0.2 m
    assert R["C11"]({"cusp_amplitude_m": 0.1697}) == V.CONFIRMED
    assert R["C11"]({"cusp_amplitude_m": 0.1497}) == V.NOT_REPRODUCED


def test_seed004_damper_is_partly_by_the_magnitudes():
    rule = seed004_report.RULES["damper"]
    n = {"upper": 4.0, "lower": -11.5, "paper_upper": 2.0, "paper_lower": -2.2}
    assert rule(n) == V.PARTLY  # same signs, the lower side 5.2× the paper's
    assert rule({**n, "upper": 2.5, "lower": -2.5}) == V.CONFIRMED
    assert rule({**n, "lower": 11.5}) == V.NOT_REPRODUCED


@pytest.fixture(scope="module")
def seed000_claims():
    return seed000.claims_of(seed000.run_seed000())


def test_seed000_run_claims_all_computed_and_sensitive(seed000_claims):
    assert len(seed000_claims) == len(seed000.RULES)
    for c in seed000_claims:
        assert c.rule is not None and c.rule in seed000.RULES.values(), c.claim
        assert c.status == c.rule(c.numbers)
        assert V.flips(c.rule, c.numbers), f"{c.claim}: typed ({c.status})"


def test_no_study_builds_a_claim_with_a_typed_status():
    """Every ``Claim(...)`` a study module builds leaves the status ``None`` and passes a rule
    and its numbers (read from the source: no study needs to run)."""
    import ast
    from pathlib import Path

    import ridelab.studies as pkg

    root = Path(pkg.__file__).parent
    calls = 0
    for path in sorted(root.rglob("*.py")):
        if path.name in ("report.py", "verdicts.py") and path.parent == root:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "Claim":
                calls += 1
                where = f"{path.relative_to(root)}:{node.lineno}"
                status = node.args[1] if len(node.args) > 1 else next(
                    (k.value for k in node.keywords if k.arg == "status"), None)
                assert isinstance(status, ast.Constant) and status.value is None, where
                n_rule = len(node.args) >= 4 or any(k.arg == "rule" for k in node.keywords)
                assert n_rule, f"{where}: a claim without a rule"
    assert calls >= 20  # seeds 000, 001, 003, 004 and seed 002's report table
