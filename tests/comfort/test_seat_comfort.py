"""ISO 2631-1 seat comfort over its axes: the rotational weighting We against the printed
table, the seat comfort of a random response against an independent integration, the time route
against a closed form, and its errors."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, signal

import ridelab as rl
from _agreement import record_agreement
from ridelab.comfort import (
    SEAT_AXES,
    seat_comfort,
    time_metrics,
    vibration_total_value,
    weighted_rms,
    weighting,
)
from ridelab.errors import ParameterError, ParameterTypeError

# ISO 8041-1:2017 Annex B, Table B.4: the design-goal We weighting factor of each one-third
# octave band n (true centre 10^(n/10) Hz), printed to 4 significant figures (transcribed in
# jmrplens/phonometry, tests/reference_data/vibration.py, ISO8041_1_ANNEX_B_FACTORS["We"]).
WE_TABLE_B4 = {
    -10: 0.06252, -9: 0.09893, -8: 0.156, -7: 0.2435, -6: 0.3715, -5: 0.5394, -4: 0.7198,
    -3: 0.8635, -2: 0.9389, -1: 0.9423, 0: 0.8798, 1: 0.7683, 2: 0.6372, 3: 0.5127,
    4: 0.407, 5: 0.3218, 6: 0.2543, 7: 0.2012, 8: 0.1594, 9: 0.1263, 10: 0.1002,
    11: 0.07954, 12: 0.06314, 13: 0.05011, 14: 0.03975, 15: 0.03147, 16: 0.02481,
    17: 0.01935, 18: 0.01473, 19: 0.01065, 20: 0.007071, 21: 0.004239, 22: 0.002334,
    23: 0.001221, 24: 0.0006232, 25: 0.0003147, 26: 0.0001582,
}  # fmt: skip
# ISO 8041-1:2017 Table 4 (We: ft1..ft4 = 10^-0.6, 10^-0.2, 10^1.8, 10^2.2 Hz) and Table 5:
# the magnitude tolerance +12 % / −11 % on [ft2, ft3], +26 % / −21 % between ft1 and ft4.
FT = (10**-0.6, 10**-0.2, 10**1.8, 10**2.2)


def test_we_matches_the_printed_table_b4():
    n = np.array(list(WE_TABLE_B4))
    printed = np.array(list(WE_TABLE_B4.values()))
    f = 10.0 ** (n / 10.0)
    got = weighting("We").magnitude(f)
    half_unit = 0.5 * 10.0 ** (np.floor(np.log10(printed)) - 3)  # of the 4th significant digit
    in_units = float(np.max(np.abs(got - printed) / half_unit))
    record_agreement(
        "ISO 2631-1 We weighting vs ISO 8041-1 Table B.4 (37 bands, 0.1-400 Hz)",
        float(np.max(np.abs(got / printed - 1))),
        4e-4,
        "ISO 8041-1:2017 Table B.4 (4 significant figures)",
    )
    assert in_units <= 1.0, in_units  # every value rounds to the printed one
    # and the instrument tolerance of the standard, which the print rounding sits well inside
    rel = got / printed - 1
    mid = (f >= FT[1]) & (f <= FT[2])
    outer = ((f > FT[0]) & (f < FT[1])) | ((f > FT[2]) & (f < FT[3]))
    assert np.all((rel[mid] <= 0.12) & (rel[mid] >= -0.11))
    assert np.all((rel[outer] <= 0.26) & (rel[outer] >= -0.21))


def test_seat_factors_are_the_iso_comfort_values():
    """ISO 2631-1:1997 clause 8.2.2.1, seat surface (the values the brief and the standard's
    common quotations give): z Wk k = 1, roll We 0.63 m/rad, pitch We 0.4 m/rad, yaw 0.2."""
    got = {a: (ax.weighting, ax.factor) for a, ax in SEAT_AXES.items()}
    assert got == {"x": ("Wd", 1.0), "y": ("Wd", 1.0), "z": ("Wk", 1.0),
                   "rx": ("We", 0.63), "ry": ("We", 0.4), "rz": ("We", 0.2)}  # fmt: skip
    # a_v by hand: sqrt(0.3² + (0.63·0.4)² + (0.4·0.5)²) = sqrt(0.09 + 0.063504 + 0.04)
    assert vibration_total_value({"z": 0.3, "rx": 0.4, "ry": 0.5}) == pytest.approx(
        np.sqrt(0.193504), rel=1e-15
    )


def _we_reference(f: np.ndarray) -> np.ndarray:
    """|We| from the ISO 2631-1 Annex A constants (f1 0.4, f2 100, f3 = f4 = 1 Hz, Q4 0.63)
    as polynomials in s, evaluated by scipy.signal.freqs."""
    w1, w2, w3, w4 = (2 * np.pi * x for x in (0.4, 100.0, 1.0, 1.0))
    q = 1 / np.sqrt(2)
    num = np.polymul([1.0, 0.0, 0.0], [w2**2])  # s² · ω2²
    num = np.polymul(num, [1 / w3, 1.0])  # (1 + s/ω3)
    den = np.polymul([1.0, w1 / q, w1**2], [1.0, w2 / q, w2**2])
    den = np.polymul(den, [1 / w4**2, 1 / (0.63 * w4), 1.0])
    return np.abs(signal.freqs(num, den, worN=2 * np.pi * f)[1])


def _wk_reference(f: np.ndarray) -> np.ndarray:
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * x for x in (0.4, 100.0, 12.5, 12.5, 2.37, 3.35))
    q = 1 / np.sqrt(2)
    num = np.polymul(np.polymul([1.0, 0.0, 0.0], [w2**2]), [1 / w3, 1.0])
    num = np.polymul(num, np.array([1 / w5**2, 1 / (0.91 * w5), 1.0]) * (w5 / w6) ** 2)
    den = np.polymul([1.0, w1 / q, w1**2], [1.0, w2 / q, w2**2])
    den = np.polymul(den, [1 / w4**2, 1 / (0.63 * w4), 1.0])
    den = np.polymul(den, [1 / w6**2, 1 / (0.91 * w6), 1.0])
    return np.abs(signal.freqs(num, den, worN=2 * np.pi * f)[1])


def test_seat_comfort_of_a_random_response_equals_an_independent_integration():
    car = rl.preset("granada-full-car-seat")
    f = np.geomspace(0.5, 80.0, 1601)  # the band's edges are grid points
    outs = ["body_acc_seat", "roll_acc", "pitch_acc"]
    res = rl.random_response(car, rl.road.iso8608("C"), speed=20.0, f=f, outputs=outs)
    sc = seat_comfort(res)
    assert dict(sc.outputs) == {"z": "body_acc_seat", "rx": "roll_acc", "ry": "pitch_acc"}
    ref = {
        "z": integrate.trapezoid(_wk_reference(f) ** 2 * res.psd["body_acc_seat"], f),
        "rx": integrate.trapezoid(_we_reference(f) ** 2 * res.psd["roll_acc"], f),
        "ry": integrate.trapezoid(_we_reference(f) ** 2 * res.psd["pitch_acc"], f),
    }
    ref = {k: float(np.sqrt(v)) for k, v in ref.items()}
    total = np.sqrt(ref["z"] ** 2 + (0.63 * ref["rx"]) ** 2 + (0.4 * ref["ry"]) ** 2)
    rel = max(abs(sc.weighted_rms[k] / ref[k] - 1) for k in ref)
    rel = max(rel, abs(sc.total / total - 1))
    record_agreement(
        "seat comfort a_w (z, r_x, r_y) and a_v of the 8-DOF car", rel, 1e-9,
        "scipy.signal.freqs weighting + scipy trapezoid",
    )  # fmt: skip
    assert rel <= 1e-9
    # the vertical axis is the random response's own Wk a_w; roll matters on this car
    assert sc.weighted_rms["z"] == pytest.approx(res.weighted_rms["body_acc_seat"], rel=1e-12)
    assert sc.contributions["rx"] > 0.3 * sc.contributions["z"]
    assert sc.category == rl.comfort.comfort_category(sc.total)
    # the response's own rotational a_w and seat comfort are the same integrals
    rot = res.weighted_rms_rotational
    assert set(rot) == {"roll_acc", "pitch_acc"}
    assert rot["roll_acc"] == pytest.approx(ref["rx"], rel=1e-9)
    assert rot["pitch_acc"] == pytest.approx(ref["ry"], rel=1e-9)
    assert res.seat_comfort().total == pytest.approx(total, rel=1e-9)


class _Outputs(tuple):
    """Output names that also index the histories by name (as a simulation's)."""

    def __new__(cls, data):
        obj = super().__new__(cls, data)
        obj._data = data
        return obj

    def __getitem__(self, key):
        return self._data[key] if isinstance(key, str) else tuple.__getitem__(self, key)


class _History:
    """A minimal time-history result (t, fs, outputs, units)."""

    def __init__(self, t, outputs, units):
        self.t, self.fs = t, 1.0 / (t[1] - t[0])
        self.outputs, self.units = _Outputs(outputs), units


def test_time_route_on_sines_equals_the_weighting_modulus():
    """A sine of amplitude A at f0 has a_w = |W(f0)|·A/√2 once the filter has settled."""
    fs, dur = 1000.0, 40.0
    t = np.arange(0.0, dur, 1 / fs)
    data = {"body_acc_seat": 1.5 * np.sin(2 * np.pi * 5.0 * t),
            "roll_acc": 0.8 * np.sin(2 * np.pi * 2.0 * t)}  # fmt: skip
    h = _History(t, data, {"body_acc_seat": "m/s^2", "roll_acc": "rad/s^2"})
    sc = seat_comfort(h, discard=20.0)
    want = {"z": _wk_reference(np.array([5.0]))[0] * 1.5 / np.sqrt(2),
            "rx": _we_reference(np.array([2.0]))[0] * 0.8 / np.sqrt(2)}  # fmt: skip
    rel = max(abs(sc.weighted_rms[k] / want[k] - 1) for k in want)
    # achieved 1.4e-3 (Wk, 5 Hz) and 1.9e-3 (We, 2 Hz): the bilinear filters at fs = 1 kHz
    assert sc.method == "time" and rel <= 1e-2, rel


def test_time_metrics_weights_angular_accelerations_with_we():
    car = rl.preset("granada-full-car-seat")
    sim = rl.simulate(car, rl.road.bump(0.05, start=0.05, duration=0.1), speed=10.0,
                      duration=1.0, dt=1e-3, integrator=rl.ScipyIVP("RK45", rtol=1e-8))  # fmt: skip
    m = time_metrics(sim)
    for name in ("roll_acc", "pitch_acc"):
        assert m[name]["weighted_rms_we"] == pytest.approx(
            float(weighted_rms(sim.outputs[name], sim.fs, "We")), rel=1e-12
        )
        assert "weighted_rms_wk" not in m[name]
    assert "weighted_rms_wk" in m["body_acc_seat"] and "weighted_rms_we" not in m["roll_rate"]
    # the bump is on both tracks, the driver sits left of centre: roll is excited
    assert m["roll_acc"]["weighted_rms_we"] > 0
    assert seat_comfort(sim).total > 0


def test_seat_comfort_errors():
    car = rl.preset("granada-full-car-seat")
    res = rl.random_response(car, rl.road.iso8608("C"), speed=20.0, f=np.geomspace(0.5, 80, 50),
                             outputs=["body_acc_seat", "roll_acc", "pitch_acc"])  # fmt: skip
    with pytest.raises(ParameterError, match=r"axis = 'roll'.*one of"):
        seat_comfort(res, {"roll": "roll_acc"})
    with pytest.raises(ParameterError, match=r"axes\['z'\] = 'seat_acc'.*not an output"):
        seat_comfort(res, {"z": "seat_acc"})
    with pytest.raises(ParameterError, match=r"axes\['rx'\] = 'body_acc_seat'.*rad/s\^2"):
        seat_comfort(res, {"rx": "body_acc_seat"})
    with pytest.raises(ParameterTypeError, match="must have PSDs"):
        seat_comfort(type("R", (), {"outputs": ("roll_acc",), "units": {}})(), {"rx": "roll_acc"})
    qc = rl.random_response(rl.preset("elantra-quarter-car"), rl.road.iso8608("C"), speed=20.0,
                            f=np.geomspace(0.5, 80, 50), outputs=["body_acc"])  # fmt: skip
    with pytest.raises(ParameterError, match="none of the default seat outputs"):
        seat_comfort(qc)
    with pytest.raises(ParameterError, match=r"weighted\['z'\] = -0.1"):
        vibration_total_value({"z": -0.1})
