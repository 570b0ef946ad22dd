"""ISO 2631-1 weightings against the analog definition, Table 3 and the asymptotic form."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from ridelab.comfort import WEIGHTING_NAMES, Weighting, asymptotic_wd, asymptotic_wk, weighting

INF = np.inf

# ISO 2631-1:1997 Tables A.2/A.3 constants, written out here independently of the package:
# (f1, f2, f3, f4, Q4, f5, Q5, f6, Q6)
CONSTANTS = {
    "Wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wd": (0.4, 100.0, 2.0, 2.0, 0.63, INF, None, INF, None),
    "Wc": (0.4, 100.0, 8.0, 8.0, 0.63, INF, None, INF, None),
    "We": (0.4, 100.0, 1.0, 1.0, 0.63, INF, None, INF, None),
    "Wf": (0.08, 0.63, INF, 0.25, 0.86, 0.0625, 0.80, 0.1, 0.80),
    "Wj": (0.4, 100.0, INF, INF, None, 3.75, 0.91, 5.32, 0.91),
}

F_GRID = np.geomspace(0.01, 1000.0, 1201)


def definition(name: str, f: np.ndarray) -> np.ndarray:
    """W = Hh·Hl·Ht·Hs written out directly from ISO 2631-1 Annex A (s = j2πf)."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = CONSTANTS[name]
    s = 1j * 2 * np.pi * f
    w1, w2 = 2 * np.pi * f1, 2 * np.pi * f2
    q1 = q2 = 1 / np.sqrt(2)
    hh = s**2 / (s**2 + w1 * s / q1 + w1**2)
    hl = w2**2 / (s**2 + w2 * s / q2 + w2**2)
    if np.isinf(f4):
        ht = np.ones_like(s)
    else:
        w3, w4 = 2 * np.pi * f3, 2 * np.pi * f4
        ht = (1 + s / w3) / (1 + s / (q4 * w4) + (s / w4) ** 2)  # s/inf -> 0 for Wf
    if np.isinf(f5):
        hs = np.ones_like(s)
    else:
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        hs = (1 + s / (q5 * w5) + (s / w5) ** 2) / (1 + s / (q6 * w6) + (s / w6) ** 2)
        hs = hs * (w5 / w6) ** 2
    return hh * hl * ht * hs


def test_names():
    assert set(WEIGHTING_NAMES) == set(CONSTANTS)
    assert weighting("wk") is weighting("Wk")
    w = weighting("Wd")
    assert weighting(w) is w


@pytest.mark.parametrize("name", sorted(CONSTANTS))
def test_response_equals_analog_definition(name):
    ref = definition(name, F_GRID)
    w = weighting(name)
    got = w.response(F_GRID)
    rel = np.max(np.abs(got - ref) / np.abs(ref))
    assert rel <= 1e-9, rel
    np.testing.assert_allclose(w.magnitude(F_GRID), np.abs(ref), rtol=1e-9, atol=0)


@pytest.mark.parametrize("name", sorted(CONSTANTS))
def test_analog_zpk_and_ba_equal_definition(name):
    ref = definition(name, F_GRID)
    w = weighting(name)
    z, p, k = w.analog_zpk()
    assert np.all(p.real < 0)  # stable
    _, h = signal.freqs_zpk(z, p, k, worN=2 * np.pi * F_GRID)
    assert np.max(np.abs(h - ref) / np.abs(ref)) <= 1e-9
    b, a = w.analog_ba()
    _, h = signal.freqs(b, a, worN=2 * np.pi * F_GRID)
    assert np.max(np.abs(h - ref) / np.abs(ref)) <= 1e-9


def test_upward_step_gains():
    """The reference's warning: Hs has DC gain (f5/f6)² and high-frequency gain 1."""
    wk = weighting("Wk")
    assert wk.magnitude(5.0) == pytest.approx(1.0388, abs=5e-5)  # Table 3: 1039, not doubled


# ISO 2631-1:1997 Table 3 as printed in the reference (§0.3), ×1000, nominal frequencies.
TABLE3_F = [0.5, 0.63, 0.8, 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3]
TABLE3_F += [8, 10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80]
TABLE3 = {
    "Wk": ["418", "459", "477", "482", "484", "494", "531", "631", "804", "967", "1039", "1054"]
    + ["1036", "988", "902", "768", "636", "513", "405", "314", "246", "186", "132"],
    "Wd": ["853", "944", "992", "1011", "1008", "968", "890", "776", "642", "512", "409", "323"]
    + ["253", "202", "161", "125", "100", "80.0", "63.2", "49.4", "38.8", "29.5", "21.1"],
}
WK_EXTRA = {0.1: "31.2", 0.125: "48.6", 0.16: "79.0", 0.2: "121", 0.25: "182", 0.315: "263"}
WK_EXTRA |= {0.4: "352", 100: "88.7"}


def _half_unit(printed: str) -> float:
    """Half a unit of the last printed digit."""
    return 0.5 * 10.0 ** (-len(printed.split(".")[1]) if "." in printed else 0)


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_table3_within_rounding(name):
    """Each value within half a unit of its last printed digit, or, for values printed with
    3 significant digits, within 0.6 % (the standard's own rounding at nominal frequencies:
    Wk at 1.25 Hz computes to 484.55 and at 16 Hz to 768.70 against printed 484 and 768)."""
    got = 1000 * weighting(name).magnitude(np.array(TABLE3_F))
    printed = TABLE3[name]
    pairs = list(zip(TABLE3_F, printed, strict=True))
    if name == "Wk":
        got = np.concatenate([got, 1000 * weighting("Wk").magnitude(np.array(list(WK_EXTRA)))])
        pairs += list(WK_EXTRA.items())
    outside_half_unit = []
    for g, (f, p) in zip(got, pairs, strict=True):
        rel = abs(g / float(p) - 1)
        if abs(g - float(p)) <= _half_unit(p) + 1e-9:
            continue
        outside_half_unit.append(f)
        assert len(p.replace(".", "").lstrip("0")) == 3 and rel <= 0.006, (name, f, p, g)
    assert len(outside_half_unit) <= 2, outside_half_unit


@pytest.mark.parametrize(
    ("name", "fs", "fmax", "tol"),
    [
        ("Wk", 4096.0, 80.0, 1e-3),
        ("Wk", 1000.0, 40.0, 5e-3),
        ("Wk", 1000.0, 80.0, 1.5e-2),
        ("Wk", 100.0, 10.0, 5e-3),
        ("Wd", 4096.0, 80.0, 1e-3),
        ("Wd", 1000.0, 40.0, 5e-3),
        ("Wd", 1000.0, 80.0, 1.5e-2),
        ("Wd", 100.0, 10.0, 3.5e-2),
    ],
)
def test_digital_matches_analog(name, fs, fmax, tol):
    """The documented accuracy of the prewarped bilinear SOS."""
    w = weighting(name)
    sos = w.digital(fs)
    assert sos.shape[1] == 6
    f = np.geomspace(0.5, fmax, 200)
    _, h = signal.sosfreqz(sos, worN=f, fs=fs)
    assert np.max(np.abs(np.abs(h) / w.magnitude(f) - 1)) <= tol


def test_digital_apply_is_sosfilt():
    w = weighting("Wk")
    x = np.random.default_rng(0).standard_normal((2000, 2))
    np.testing.assert_allclose(w.apply(x, 500.0), signal.sosfilt(w.digital(500.0), x, axis=0))


def test_custom_weighting_validates():
    from ridelab.errors import ParameterError

    with pytest.raises(ParameterError, match="f2"):
        Weighting("X", 0.4, -1.0, 2.0, 2.0, 0.63, INF, 0.0, INF, 0.0)
    with pytest.raises(ParameterError, match="q4"):
        Weighting("X", 0.4, 100.0, 2.0, 2.0, 0.0, INF, 0.0, INF, 0.0)


def test_asymptotic_wk_piecewise():
    f = np.array([0.1, 0.5, 1.0, 1.999, 2.0, 3.0, 4.0, 8.0, 12.5, 25.0, 80.0, 80.01, 200.0])
    want = [0, 0.5, 0.5, 0.5, 0.5, 0.75, 1.0, 1.0, 1.0, 0.5, 12.5 / 80, 0, 0]
    np.testing.assert_allclose(asymptotic_wk(f), want, rtol=0, atol=1e-3 * 0.5)
    assert asymptotic_wk(3.0) == pytest.approx(0.75)
    assert asymptotic_wk(1.999) == 0.5  # constant on [0.5, 2)


def test_asymptotic_wd_piecewise():
    f = np.array([0.4, 0.5, 1.0, 2.0, 4.0, 20.0, 80.0, 81.0])
    want = [0, 1, 1, 1, 0.5, 0.1, 2 / 80, 0]
    np.testing.assert_allclose(asymptotic_wd(f), want, rtol=1e-15)


def test_asymptotic_close_to_wk_on_plateaus():
    """The asymptotes track Wk within 10 % away from the corners (sanity, not a definition)."""
    f = np.array([0.8, 1.0, 6.3, 8.0, 40.0, 63.0])
    np.testing.assert_allclose(asymptotic_wk(f), weighting("Wk").magnitude(f), rtol=0.1)
