"""ISO 2631-1:1997 frequency weightings from their analog definitions.

A weighting ``W(s) = Hh(s)·Hl(s)·Ht(s)·Hs(s)`` is the product of four factors (ISO 2631-1:1997
Annex A, eqs. A.1–A.5), with ``s = j·2πf`` and ``ωi = 2π·fi``:

- band limiting high pass ``Hh = s² / (s² + ω1 s/Q1 + ω1²)``, ``Q1 = 1/√2``;
- band limiting low pass ``Hl = ω2² / (s² + ω2 s/Q2 + ω2²)``, ``Q2 = 1/√2``;
- acceleration–velocity transition ``Ht = (1 + s/ω3) / (1 + s/(Q4 ω4) + (s/ω4)²)``;
- upward step ``Hs = (1 + s/(Q5 ω5) + (s/ω5)²) / (1 + s/(Q6 ω6) + (s/ω6)²) · (ω5/ω6)²``
  (DC gain ``(f5/f6)²``, high-frequency gain 1).

A corner frequency of ``inf`` removes its term (``Wd`` has no upward step, ``Wj`` no transition).

Also the simplified asymptotic weightings of seed 000 eq. (29) (:func:`asymptotic_wk`,
:func:`asymptotic_wd`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from ridelab.comfort._validate import positive_scalar, real_array, signal_array
from ridelab.errors import ParameterTypeError, parameter_error

__all__ = [
    "Weighting",
    "WEIGHTING_NAMES",
    "weighting",
    "apply_weighting",
    "asymptotic_wk",
    "asymptotic_wd",
]

_Q_BAND = 1.0 / math.sqrt(2.0)
_INF = math.inf
#: Fraction of the sampling rate above which a section's prewarping frequency is capped.
_PREWARP_CAP = 0.4


def _zpk_quadratic(w: float, q: float) -> np.ndarray:
    """Roots of ``s² + (w/q) s + w²`` (complex array of 2)."""
    return np.roots([1.0, w / q, w * w]).astype(complex)


@dataclass(frozen=True)
class Weighting:
    """An ISO 2631-1 frequency weighting defined by its analog filter constants.

    Obtain instances with :func:`weighting`; constructing one directly with other constants is
    allowed (e.g. a modified standard).

    Parameters
    ----------
    name : str
        Weighting name, e.g. ``"Wk"``.
    f1, f2 : float
        Band-limiting high-pass and low-pass corner frequencies (Hz), ``Q1 = Q2 = 1/√2``.
    f3, f4 : float
        Acceleration–velocity transition frequencies (Hz); ``inf`` removes the term.
    q4 : float
        Quality factor of the transition denominator (-).
    f5, f6 : float
        Upward-step frequencies (Hz); ``inf`` removes the step.
    q5, q6 : float
        Quality factors of the upward step (-).

    Notes
    -----
    ISO 2631-1:1997 Annex A, eqs. (A.1)–(A.5) and Tables A.1–A.2; the constants of the named
    weightings are those of the standard (confirmed against E. Zechmann's
    ``whole_body_filter.m``).
    """

    name: str
    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float
    q5: float
    f6: float
    q6: float

    def __post_init__(self) -> None:
        for key in ("f1", "f2", "f3", "f4", "f5", "f6"):
            v = getattr(self, key)
            if not isinstance(v, (int, float)) or math.isnan(v) or v <= 0.0:
                raise parameter_error(f"{self.name}.{key}", v, "must be > 0 Hz (inf: no term)")
        active = {"q4": math.isfinite(self.f4), "q5": math.isfinite(self.f5)}
        active["q6"] = active["q5"]
        for key, used in active.items():
            v = getattr(self, key)
            if used and (not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0.0):
                raise parameter_error(f"{self.name}.{key}", v, "must be finite and > 0")
        if math.isfinite(self.f5) != math.isfinite(self.f6):
            raise parameter_error(
                f"{self.name}.f6", self.f6, "f5 and f6 must both be finite or both inf"
            )
        if math.isfinite(self.f3) and not math.isfinite(self.f4):
            raise parameter_error(f"{self.name}.f4", self.f4, "must be finite when f3 is finite")

    # ------------------------------------------------------------------ analog
    def response(self, f: Any) -> np.ndarray:
        """Complex frequency response ``W(j2πf)``.

        Parameters
        ----------
        f : array_like
            Frequencies (Hz), any shape, finite.

        Returns
        -------
        numpy.ndarray
            Complex response (-), same shape as `f`.
        """
        f = real_array("f", f)
        s = 2j * np.pi * f
        w1, w2 = 2 * np.pi * self.f1, 2 * np.pi * self.f2
        h = s**2 / (s**2 + w1 * s / _Q_BAND + w1**2)
        h = h * (w2**2 / (s**2 + w2 * s / _Q_BAND + w2**2))
        if math.isfinite(self.f4):
            w4 = 2 * np.pi * self.f4
            num = 1.0 + s / (2 * np.pi * self.f3) if math.isfinite(self.f3) else 1.0
            h = h * num / (1.0 + s / (self.q4 * w4) + (s / w4) ** 2)
        if math.isfinite(self.f5) and math.isfinite(self.f6):
            w5, w6 = 2 * np.pi * self.f5, 2 * np.pi * self.f6
            h = h * (s**2 + w5 * s / self.q5 + w5**2) / (s**2 + w6 * s / self.q6 + w6**2)
        return h

    def magnitude(self, f: Any) -> np.ndarray:
        """Modulus ``|W(j2πf)|`` (-) at frequencies `f` (Hz)."""
        return np.abs(self.response(f))

    def _sections(self) -> list[tuple[np.ndarray, np.ndarray, float, float]]:
        """Analog factors as ``(z, p, k, f_char)``; ``f_char`` (Hz) is the prewarp frequency."""
        w1, w2 = 2 * np.pi * self.f1, 2 * np.pi * self.f2
        out = [
            (np.zeros(2, complex), _zpk_quadratic(w1, _Q_BAND), 1.0, self.f1),
            (np.zeros(0, complex), _zpk_quadratic(w2, _Q_BAND), w2**2, self.f2),
        ]
        if math.isfinite(self.f4):
            w4 = 2 * np.pi * self.f4
            if math.isfinite(self.f3):
                w3 = 2 * np.pi * self.f3
                z, k = np.array([-w3], complex), w4**2 / w3
            else:
                z, k = np.zeros(0, complex), w4**2
            out.append((z, _zpk_quadratic(w4, self.q4), k, self.f4))
        if math.isfinite(self.f5) and math.isfinite(self.f6):
            w5, w6 = 2 * np.pi * self.f5, 2 * np.pi * self.f6
            out.append(
                (
                    _zpk_quadratic(w5, self.q5),
                    _zpk_quadratic(w6, self.q6),
                    1.0,
                    math.sqrt(self.f5 * self.f6),
                )
            )
        return out

    def analog_zpk(self) -> tuple[np.ndarray, np.ndarray, float]:
        """Zeros, poles (rad/s) and gain of the analog transfer function ``W(s)``.

        Returns
        -------
        z, p : numpy.ndarray
            Complex zeros and poles (rad/s).
        k : float
            Gain, such that ``W(s) = k·Π(s − z)/Π(s − p)``.
        """
        secs = self._sections()
        z = np.concatenate([s[0] for s in secs])
        p = np.concatenate([s[1] for s in secs])
        k = float(np.prod([s[2] for s in secs]))
        return z, p, k

    def analog_ba(self) -> tuple[np.ndarray, np.ndarray]:
        """Numerator and denominator polynomial coefficients of ``W(s)`` (descending powers)."""
        z, p, k = self.analog_zpk()
        from scipy import signal as _sig

        b, a = _sig.zpk2tf(z, p, k)
        return np.real(b), np.real(a)

    # ----------------------------------------------------------------- digital
    def digital(self, fs: float) -> np.ndarray:
        """Second-order-section discretization for sampling rate `fs`.

        Parameters
        ----------
        fs : float
            Sampling rate (Hz), > 0.

        Returns
        -------
        numpy.ndarray
            SOS array of shape ``(n_sections, 6)`` for :func:`scipy.signal.sosfilt`.

        Notes
        -----
        Each analog factor (high pass, low pass, transition, upward step) is discretized on its
        own by the bilinear transform, prewarped at the factor's characteristic frequency
        (``f1``, ``f2``, ``f4`` and ``√(f5·f6)``), so that every corner lands where the standard
        puts it. A characteristic frequency above ``0.4·fs`` (e.g. the 100 Hz low pass when
        ``fs ≤ 250 Hz``) is prewarped at ``0.4·fs`` instead: the digital factor then equals the
        analog one at ``0.4·fs``. The bilinear transform compresses the whole analog axis into
        [0, fs/2], so the magnitude error grows towards the Nyquist frequency. Measured for Wk:
        ``fs = 4096 Hz``: ≤ 0.1 % on 0.5–80 Hz; ``fs = 1000 Hz``: ≤ 0.1 % below 16 Hz, 0.4 % at
        40 Hz, 1.4 % at 80 Hz; ``fs = 500 Hz``: 0.3 % at 20 Hz, 5.7 % at 80 Hz; ``fs = 100 Hz``:
        0.4 % at 10 Hz, 8 % at 20 Hz. Wd is alike at ``fs ≥ 1 kHz`` but reaches 3.2 % at 10 Hz
        for ``fs = 100 Hz`` (its 1/f slope above 2 Hz feels the frequency warping). Sample at
        ≥ 10× the highest frequency that carries energy, or use
        :func:`~ridelab.comfort.weighted_rms_from_psd` (exact analog weighting).
        """
        fs = positive_scalar("fs", fs, "Hz")
        rows = []
        for z, p, k, fc in self._sections():
            fw = min(fc, _PREWARP_CAP * fs)
            ww = 2 * np.pi * fw
            fs_eff = ww / (2.0 * math.tan(ww / (2.0 * fs)))  # s = 2·fs_eff·(z−1)/(z+1)
            from scipy import signal as _sig

            zd, pd, kd = _sig.bilinear_zpk(z, p, k, fs_eff)
            rows.append(_sig.zpk2sos(zd, pd, kd))
        return np.vstack(rows)

    def apply(self, signal: Any, fs: float) -> np.ndarray:
        """Filter a time history with the digital weighting (causal, zero initial state).

        Parameters
        ----------
        signal : array_like
            Acceleration history (m/s² or rad/s²), time along axis 0, sampled at `fs`.
        fs : float
            Sampling rate (Hz), > 0.

        Returns
        -------
        numpy.ndarray
            Frequency-weighted history, same shape and unit as `signal`.

        Notes
        -----
        The filter starts at rest; its transient (a few seconds, set by the 0.4 Hz high pass of
        most weightings) is part of the output, as in a measuring instrument (ISO 8041).
        """
        x = signal_array("signal", signal)
        sos = self.digital(fs)
        from scipy import signal as _sig

        return _sig.sosfilt(sos, x, axis=0)


_TABLE = {
    "wk": Weighting("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "wd": Weighting("Wd", 0.4, 100.0, 2.0, 2.0, 0.63, _INF, 0.0, _INF, 0.0),
    "wc": Weighting("Wc", 0.4, 100.0, 8.0, 8.0, 0.63, _INF, 0.0, _INF, 0.0),
    "we": Weighting("We", 0.4, 100.0, 1.0, 1.0, 0.63, _INF, 0.0, _INF, 0.0),
    "wf": Weighting("Wf", 0.08, 0.63, _INF, 0.25, 0.86, 0.0625, 0.80, 0.1, 0.80),
    "wj": Weighting("Wj", 0.4, 100.0, _INF, _INF, 0.0, 3.75, 0.91, 5.32, 0.91),
}
_WEIGHTINGS = MappingProxyType(_TABLE)

#: Names accepted by :func:`weighting` (case-insensitive).
WEIGHTING_NAMES: tuple[str, ...] = tuple(w.name for w in _TABLE.values())


def weighting(name: str | Weighting) -> Weighting:
    """The ISO 2631-1 weighting called `name`.

    Parameters
    ----------
    name : str or Weighting
        One of ``"Wk"`` (vertical, z-axis seat), ``"Wd"`` (horizontal x/y), ``"Wc"`` (seat-back
        x), ``"We"`` (rotational), ``"Wf"`` (motion sickness), ``"Wj"`` (recumbent, head);
        case-insensitive. A :class:`Weighting` is returned unchanged.

    Returns
    -------
    Weighting

    Raises
    ------
    ParameterError
        If the name is not one of the above (a ``ValueError``).
    ParameterTypeError
        If `name` is neither a str nor a :class:`Weighting`.

    Notes
    -----
    ISO 2631-1:1997 Table A.2 (principal weightings Wk, Wd, Wf) and Table A.3 (additional
    weightings Wc, We, Wj); clause 6.4 and Tables 1–2 say which applies where.

    Examples
    --------
    >>> from ridelab.comfort import weighting
    >>> round(float(weighting("Wk").magnitude(5.0)), 4)
    1.0388
    """
    if isinstance(name, Weighting):
        return name
    if not isinstance(name, str):
        raise ParameterTypeError(f"weighting = {name!r}: must be a str, one of {WEIGHTING_NAMES}")
    try:
        return _WEIGHTINGS[name.casefold()]
    except KeyError:
        raise parameter_error(
            "weighting", name, f"unknown weighting; must be one of {WEIGHTING_NAMES}"
        ) from None


def apply_weighting(signal: Any, fs: float, weighting_name: str | Weighting = "Wk") -> np.ndarray:
    """Filter `signal` (time along axis 0, sampled at `fs` Hz) with an ISO 2631-1 weighting.

    Equivalent to ``weighting(weighting_name).apply(signal, fs)``; see :meth:`Weighting.apply`.

    Parameters
    ----------
    signal : array_like
        Acceleration history (m/s² or rad/s²), time along axis 0, sampled at `fs`.
    fs : float
        Sampling rate (Hz), > 0.
    weighting_name : str or Weighting, default "Wk"
        ISO 2631-1 weighting, by name (see :func:`~ridelab.comfort.weighting`) or as a
        :class:`Weighting`.

    Returns
    -------
    numpy.ndarray
        Frequency-weighted history, same shape and unit as `signal`.
    """
    return weighting(weighting_name).apply(signal, fs)


def asymptotic_wk(f: Any) -> np.ndarray:
    """Simplified (asymptotic) vertical weighting of seed 000 eq. (29).

    Parameters
    ----------
    f : array_like
        Frequencies (Hz).

    Returns
    -------
    numpy.ndarray
        ``wk(f)`` (-): 0.5 on [0.5, 2), ``f/4`` on [2, 4), 1 on [4, 12.5), ``12.5/f`` on
        [12.5, 80], and 0 outside [0.5, 80] Hz (the form is only defined on that band).

    Notes
    -----
    The straight-line asymptotes of the ISO 2631-1:1997 Wk weighting used in Chinese
    ride-comfort practice (GB/T 4970; Yu Zhisheng, *Automobile Theory*) and by seed 000,
    eqs. (28)–(29).
    """
    f = real_array("f", f)
    return np.select(
        [(f >= 0.5) & (f < 2.0), (f >= 2.0) & (f < 4.0), (f >= 4.0) & (f < 12.5)],
        [0.5, f / 4.0, 1.0],
        default=np.where((f >= 12.5) & (f <= 80.0), 12.5 / np.where(f > 0, f, 1.0), 0.0),
    )


def asymptotic_wd(f: Any) -> np.ndarray:
    """Simplified (asymptotic) horizontal weighting, companion of seed 000 eq. (29).

    Parameters
    ----------
    f : array_like
        Frequencies (Hz).

    Returns
    -------
    numpy.ndarray
        ``wd(f)`` (-): 1 on [0.5, 2), ``2/f`` on [2, 80], 0 outside [0.5, 80] Hz.

    Notes
    -----
    Straight-line asymptotes of ISO 2631-1:1997 Wd (GB/T 4970 practice).
    """
    f = real_array("f", f)
    return np.select(
        [(f >= 0.5) & (f < 2.0), (f >= 2.0) & (f <= 80.0)],
        [1.0, 2.0 / np.where(f > 0, f, 1.0)],
        default=0.0,
    )
