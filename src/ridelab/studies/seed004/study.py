"""Seed 004, the study: the Hyundai Elantra 1992 quarter car and its six nonlinear variants on
a random road (Sawant & Tamboli, IJMET 2012), reproduced (``ridelab reproduce seed-004``; the
report is :mod:`ridelab.studies.seed004.report`).

The paper prints each variant's sprung-mass acceleration range (min … max over its run) beside
the linear model's −5.00 … 4.49 m/s², and ranks the nonlinearities by the deviation. It does
not state its road, speed or run length, so the study reconstructs them:

1. the run length is 10 s and each run starts at rest in the static equilibrium on a profile
   that fades in over its first second [inferred];
2. for an ISO 8608 road with w = 2 the linear response depends on ``Gd(n0)·v`` only (the road
   velocity is white), so the linear range −5.00 … 4.49 m/s² fixes that product: the mean range
   over the realizations is fitted;
3. the speed is then the only free road parameter and only the two tyre variants depend on
   it: it is chosen so that the tyre-spring variant's mean deviation equals the paper's. That
   variant's agreement is therefore a fit, not a confirmation; the other five are predictions.

Every variant runs on the same realizations (common random numbers); the tables give the mean
deviation and its range over the realizations beside the paper's. The spring, damper and tyre
damper are each shown in several readings of the printed laws, so the reader sees which
reading gives the paper's order of magnitude and why the paper's ranking (spring ≫ others) does
not hold for a model consistent with its own static equilibrium.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from ridelab.intervals import rms_interval
from ridelab.model import Tyre, VehicleModel
from ridelab.model.presets import preset
from ridelab.road import Profile, iso8608, synthesize
from ridelab.studies.common import faded, run_with_settings
from ridelab.timedomain import RK4, Dopri5, Integrator, simulate

__all__ = [
    "PAPER_RANGES",
    "PAPER_PRINTED_DEVIATIONS",
    "SETTINGS",
    "Seed004Study",
    "VariantResult",
    "run_seed004",
]

#: the paper's sprung-mass acceleration ranges (Tables 2–7), m/s²
PAPER_RANGES = {
    "linear": (-5.00, 4.49),
    "nl-sprung-mass": (-4.87, 4.39),
    "nl-unsprung-mass": (-4.99, 4.48),
    "nl-spring": (-8.16, 6.46),
    "nl-tyre-spring": (-4.88, 4.32),
    "nl-damper": (-4.89, 4.70),
    "nl-tyre-damper": (-4.46, 3.91),
}
#: the deviations the paper prints (upper, lower), %, unsigned
PAPER_PRINTED_DEVIATIONS = {
    "nl-sprung-mass": (2.22, 2.6),
    "nl-unsprung-mass": (0.22, 0.20),
    "nl-spring": (44.09, 63.20),
    "nl-tyre-spring": (3.78, 2.4),
    "nl-damper": (4.67, 2.2),
    "nl-tyre-damper": (12.91, 10.8),
}
VARIANTS = tuple(PAPER_PRINTED_DEVIATIONS)
LABELS = {
    "nl-sprung-mass": "sprung mass",
    "nl-unsprung-mass": "unsprung mass",
    "nl-spring": "suspension spring",
    "nl-tyre-spring": "tyre spring",
    "nl-damper": "suspension damper",
    "nl-tyre-damper": "tyre damper",
}
#: what each variant's preset does
DESCRIPTIONS = {
    "nl-sprung-mass": "m(r) = 10.11 r² − 13.71 r + 220.2 kg, r the body displacement from "
    "equilibrium [inferred]",
    "nl-unsprung-mass": "m(r) = 1.123 r² − 1.523 r + 22.09 kg",
    "nl-spring": "f = k0 + k1 x + k2 x² + k3 x³ as printed, with gravity, from the static "
    "equilibrium",
    "nl-tyre-spring": "k(V) = 199987.71 − 5501.6 V + 520.36 V² − 19.12 V³ N/m, lift-off",
    "nl-damper": "f = c1 ẋ + c2 ẋ², bump stiffer (ẋ the compression velocity [inferred])",
    "nl-tyre-damper": "c(V) = 15863 − 30.11 V + 0.896 V² + 0.011 V³ N·s/m as printed, lift-off",
}
#: semi-active damping coefficient of Table 1, N·s/m
CSS = 35441.0
#: skyhook gain of the semi-active damper, N·s/m [chosen: about twice cs; the paper gives none]
SKYHOOK_GAIN = 3000.0
MS, MU, G = 214.65, 21.46, 9.81

#: study settings (quick: a smoke run for tests, not a reproduction)
SETTINGS = {
    "full": {"n": 20, "duration": 10.0, "dt": 5e-4, "fade": 1.0, "seed": 2012,
             "speeds": tuple(np.arange(18.0, 26.01, 0.5)), "check_runs": 3},
    "quick": {"n": 3, "duration": 10.0, "dt": 5e-4, "fade": 1.0, "seed": 2012,
              "speeds": (20.0, 22.0, 24.0), "check_runs": 1},
}  # fmt: skip


def paper_deviation(variant: str) -> tuple[float, float]:
    """The paper's signed deviations (upper, lower) in %, from its printed ranges:
    ``max/max_lin − 1`` and ``|min|/|min_lin| − 1``."""
    lo0, hi0 = PAPER_RANGES["linear"]
    lo, hi = PAPER_RANGES[variant]
    return 100 * (hi / hi0 - 1), 100 * (abs(lo) / abs(lo0) - 1)


# ------------------------------------------------------------------------------- simulation
def profiles(gd_n0: float, speed: float, settings: dict) -> list[Profile]:
    """The study's road realizations: ISO 8608 ``Gd(n0)`` (m³, w = 2, 0.011–2.83 cycles/m) at
    ``speed`` (m/s), each long enough for the run and faded in over its first ``fade`` s."""
    road = iso8608(gd_n0=gd_n0)
    length = speed * settings["duration"] + 20.0
    seeds = np.random.SeedSequence(settings["seed"]).spawn(settings["n"])
    fade = settings["fade"] * speed
    return [faded(synthesize(road, length=max(length, 100.0), dx=0.01, seed=s), fade)
            for s in seeds]  # fmt: skip


@dataclass(frozen=True)
class Runs:
    """Sprung-mass acceleration extremes and RMS over the realizations.

    Attributes
    ----------
    minmax : ndarray, shape (n, 2)
        (min, max) of the body acceleration per realization, m/s².
    rms : ndarray, shape (n, 3)
        RMS of body acceleration (m/s²), suspension working space (m) and dynamic tyre load
        (N) per realization.
    t, first : ndarray or None
        Time (s) and body acceleration (m/s²) of the first realization (figures); None when
        no profile was run (``limit=0``).
    """

    minmax: np.ndarray
    rms: np.ndarray
    t: np.ndarray | None
    first: np.ndarray | None

    @property
    def mean_range(self) -> float:
        """Mean of max − min, m/s²."""
        return float(np.mean(self.minmax[:, 1] - self.minmax[:, 0]))


def run_all(model, profs, speed: float, settings: dict, *, initial_state=None,
            integrator: Integrator | None = None, limit: int | None = None) -> Runs:  # fmt: skip
    """Simulate ``model`` on each profile (body acceleration, SWS, DTL)."""
    mm: list[tuple[float, float]] = []
    rms: list[list[float]] = []
    first: np.ndarray | None = None
    t: np.ndarray | None = None
    for prof in profs[:limit]:
        sim = simulate(model, prof, speed=speed, duration=settings["duration"],
                       dt=settings["dt"], integrator=integrator or RK4(),
                       outputs=["body_acc", "sws", "dtl"],
                       initial_state=initial_state)  # fmt: skip
        a = sim["body_acc"]
        mm.append((a.min(), a.max()))
        rms.append([float(np.sqrt(np.mean(sim[o] ** 2))) for o in ("body_acc", "sws", "dtl")])
        if first is None:
            t, first = sim.t, a.copy()
    return Runs(np.array(mm), np.array(rms), t, first)


def deviations(nl: Runs, lin: Runs) -> tuple[np.ndarray, np.ndarray]:
    """Per realization (upper, lower) deviation in %: ``max/max_lin − 1``,
    ``|min|/|min_lin| − 1``."""
    n = min(len(nl.minmax), len(lin.minmax))
    a, b = nl.minmax[:n], lin.minmax[:n]
    return 100 * (a[:, 1] / b[:, 1] - 1), 100 * (np.abs(a[:, 0]) / np.abs(b[:, 0]) - 1)


@dataclass(frozen=True)
class VariantResult:
    """One variant or reading on the study's realizations.

    Attributes
    ----------
    name, label, description : str
        Key, short label and what the model is.
    runs : Runs
        The simulations.
    upper, lower : ndarray
        Deviations from the linear model per realization, % (see :func:`deviations`).
    info : dict
        Static facts of the reading: equilibrium deflection (m), tangent stiffness there
        (N/m), unbalanced force at the start (N) …
    """

    name: str
    label: str
    description: str
    runs: Runs
    upper: np.ndarray
    lower: np.ndarray
    info: dict = field(default_factory=dict)

    def stats(self) -> dict:
        return {
            "upper_mean_pct": float(np.mean(self.upper)),
            "upper_range_pct": [float(np.min(self.upper)), float(np.max(self.upper))],
            "lower_mean_pct": float(np.mean(self.lower)),
            "lower_range_pct": [float(np.min(self.lower)), float(np.max(self.lower))],
            "min_mean": float(np.mean(self.runs.minmax[:, 0])),
            "max_mean": float(np.mean(self.runs.minmax[:, 1])),
            "body_acc_rms_mean": float(np.mean(self.runs.rms[:, 0])),
            **self.info,
        }


def _variant(name, label, description, model, profs, speed, settings, lin, *,
             initial_state=None, info=None) -> VariantResult:  # fmt: skip
    runs = run_all(model, profs, speed, settings, initial_state=initial_state)
    up, lo = deviations(runs, lin)
    return VariantResult(name, label, description, runs, up, lo, dict(info or {}))


def _static_info(model, speed: float, element: str = "suspension") -> dict:
    from ridelab.model import assemble

    sys = assemble(model, speed=speed)
    eq = sys.equilibrium
    el = model.element(element)
    d = eq.deflections[element]
    return {
        "static_deflection_m": float(d),
        "tangent_stiffness_N_per_m": float(el.static_stiffness(d, speed=speed)),
        "static_force_N": float(eq.forces[element]),
    }


def _zero_start(model, speed: float) -> tuple[dict, float]:
    """The state at the zero-deflection reference at rest, and the unbalanced body force
    there (N, positive up)."""
    from ridelab.model import assemble

    sys = assemble(model, speed=speed)
    state = {n: 0.0 for n in sys.state_names}
    f0 = -float(model.element("suspension").static_force(0.0, speed=speed)) - MS * model.gravity
    return state, f0


# --------------------------------------------------------------------------------- readings
def spring_readings(profs, speed, settings, lin) -> dict[str, VariantResult]:
    """The printed spring f = k0 + k1 x + k2 x² + k3 x³ in five readings."""
    nl = preset("elantra-quarter-car-nl-spring")
    zero_state, f0 = _zero_start(nl, speed)
    defs = {
        "consistent": (nl, None, "printed k0 … k3 with gravity; starts in the static "
                       "equilibrium (root finding: the preload and the weight leave ~210 N, "
                       "balanced 17 mm away)"),
        "about-equilibrium": (nl.replace({"suspension.k0": -MS * G}), None,
                              "k1 … k3 about the static equilibrium: the preload k0 set to "
                              "−ms·g so that it carries the weight exactly"),
        "preload-without-gravity": (nl.replace(gravity=0.0), None,
                                    "printed k0 without gravity: nothing balances the 2316 N "
                                    "preload until the spring has stretched {defl_mm:.1f} mm, "
                                    "where the cubic term makes it {stiff:.1f}× stiffer"),
        "gravity-without-preload": (nl.replace({"suspension.k0": 0.0}), None,
                                    "gravity without the preload: the weight compresses the "
                                    "spring {defl_mm:.1f} mm, where it is {stiff:.1f}× "
                                    "stiffer"),
        "from-rest-out-of-equilibrium": (nl, zero_state,
                                         "printed k0 and gravity, started at rest from zero "
                                         "deflection of spring and tyre (integrators started "
                                         "at zero): a start transient"),
    }  # fmt: skip
    out = {}
    # the stiffness about the static equilibrium: the reference of the "× stiffer" in the texts
    k_ref = _static_info(defs["about-equilibrium"][0], speed)["tangent_stiffness_N_per_m"]
    for key, (model, init, desc) in defs.items():
        info = _static_info(model, speed)
        desc = desc.format(defl_mm=1e3 * abs(info["static_deflection_m"]),
                           stiff=info["tangent_stiffness_N_per_m"] / k_ref)
        if init is not None:
            info["unbalanced_start_force_N"] = f0
        out[key] = _variant(key, key.replace("-", " "), desc, model, profs, speed, settings,
                            lin, initial_state=init, info=info)  # fmt: skip
    return out


def damper_readings(profs, speed, settings, lin) -> dict[str, VariantResult]:
    """The printed damper f = c1 ẋ + c2 ẋ² in three readings."""
    base = preset("elantra-quarter-car-nl-damper")
    defs = {
        "bump-stiffer": (base, "c2 ẋ² with ẋ the compression velocity: bump force above "
                         "rebound, as the paper states (the preset)"),
        "rebound-stiffer": (base.replace({"suspension_damper.c2": 524.28}),
                            "c2 ẋ² with ẋ the extension velocity: rebound force above bump"),
        "symmetric": (base.replace({"suspension_damper.c2": 524.28,
                                    "suspension_damper.c2_bump": -524.28}),
                      "c2 ẋ|ẋ|: the quadratic term opposes the motion both ways"),
    }  # fmt: skip
    return {
        k: _variant(k, k.replace("-", " "), d, m, profs, speed, settings, lin)
        for k, (m, d) in defs.items()
    }


def _tyre(model: VehicleModel) -> Tyre:
    """The model's ``tyre`` element (a :class:`~ridelab.model.Tyre` in every Elantra preset)."""
    tyre = model.element("tyre")
    assert isinstance(tyre, Tyre)
    return tyre


def tyre_damper_readings(profs, speed, settings, lin) -> dict[str, VariantResult]:
    """The printed tyre damping polynomial c(V) in three readings."""
    base = preset("elantra-quarter-car-nl-tyre-damper")
    c0 = 15863.0
    scale = 138.54 / c0
    printed = _tyre(base).damping_at(speed)
    defs = {
        "as-printed": (base, f"c(V) as printed: {printed:.0f} N·s/m at {speed:g} m/s, "
                       f"{printed / 138.54:.0f}× Table 1's ct = 138.54 N·s/m"),
        "scaled-to-table-1": (base.replace({"tyre.c": 138.54, "tyre.c_v1": -30.11 * scale,
                                            "tyre.c_v2": 0.896 * scale,
                                            "tyre.c_v3": 0.011 * scale}),
                              "the printed shape scaled so that c(0) = Table 1's ct"),
        "printed-over-100": (base.replace({"tyre.c": c0 / 100, "tyre.c_v1": -0.3011,
                                           "tyre.c_v2": 0.00896, "tyre.c_v3": 0.00011}),
                             "c(V)/100 (a units slip of a factor 100)"),
    }  # fmt: skip
    return {
        k: _variant(k, k.replace("-", " "), d, m, profs, speed, settings, lin,
                    info={"tyre_damping_N_s_per_m": _tyre(m).damping_at(speed)})
        for k, (m, d) in defs.items()
    }  # fmt: skip


def semi_active(profs, speed, settings, lin) -> dict[str, VariantResult]:
    """Table 1's semi-active damping css = 35441 N·s/m: as a passive coefficient, and as the
    ceiling of a skyhook damper (continuous and on–off)."""
    from ridelab.model import SemiActiveDamper

    base = preset("elantra-quarter-car")

    def with_damper(damper):
        els = tuple(damper if e.name == "suspension_damper" else e for e in base.elements)
        return dataclasses.replace(base, elements=els, name="elantra-quarter-car-semi-active")

    d0 = base.element("suspension_damper")
    sky = partial(SemiActiveDamper, name="suspension_damper", top=d0.top, bottom=d0.bottom,
                  c_min=138.54, c_max=CSS, c_sky=SKYHOOK_GAIN)  # fmt: skip
    defs = {
        "css-passive": (base.replace({"suspension_damper.c1": CSS}),
                        "css as a passive damping coefficient (the suspension nearly locks)"),
        "skyhook": (with_damper(sky()),
                    "continuous skyhook damper, c between 138.54 and css N·s/m, skyhook gain "
                    f"{SKYHOOK_GAIN:g} N·s/m [chosen: the paper gives css only]"),
        "skyhook-on-off": (with_damper(sky(on_off=True)),
                           "on–off skyhook damper switching between 138.54 N·s/m and css "
                           "(same gain)"),
    }  # fmt: skip
    return {
        k: _variant(k, k.replace("-", " "), d, m, profs, speed, settings, lin)
        for k, (m, d) in defs.items()
    }


# ------------------------------------------------------------------------------------ study
@dataclass(frozen=True)
class Seed004Study:
    """Result of :func:`run_seed004` (see the module docstring).

    Attributes
    ----------
    mode : str
        ``"full"`` or ``"quick"``.
    settings : dict
        The run settings (realizations, duration s, step s, fade-in s, seed, speed grid m/s).
    gd_v : float
        The fitted ``Gd(n0)·v``, m⁴/s.
    speed : float
        The chosen speed, m/s.
    gd_n0 : float
        The road level at that speed, m³.
    road_class : str
        The ISO 8608 class whose bounds hold ``gd_n0``.
    speed_scan : list of dict
        The tyre-spring deviation per speed of the grid (the speed fit).
    linear : Runs
        The linear model.
    variants : dict of str to VariantResult
        The six variants as the presets define them.
    readings : dict of str to dict of str to VariantResult
        ``"spring"``, ``"damper"``, ``"tyre damper"``, ``"semi-active"``.
    invariance : list of dict
        The linear range at other speeds with the same ``Gd(n0)·v``.
    checks : tuple of Check
        Second-method checks.
    warnings : tuple of str
        Warnings raised during the run.
    """

    mode: str
    settings: dict
    gd_v: float
    speed: float
    gd_n0: float
    road_class: str
    speed_scan: list
    linear: Runs
    variants: dict
    readings: dict
    invariance: list
    checks: tuple = ()
    warnings: tuple = ()

    def summary(self) -> dict:
        """Every scalar of the study, JSON-friendly."""
        lin = self.linear.minmax
        return {
            "mode": self.mode,
            "settings": {k: list(v) if isinstance(v, tuple) else v
                         for k, v in self.settings.items()},
            "road": {"gd_n0_m3": self.gd_n0, "class": self.road_class, "speed_m_s": self.speed,
                     "gd_n0_times_speed_m4_s": self.gd_v, "w": 2.0},
            "linear": {"min_mean": float(lin[:, 0].mean()), "max_mean": float(lin[:, 1].mean()),
                       "min_range": [float(lin[:, 0].min()), float(lin[:, 0].max())],
                       "max_range": [float(lin[:, 1].min()), float(lin[:, 1].max())],
                       "paper": list(PAPER_RANGES["linear"])},
            "variants": {k: {**v.stats(), "paper_upper_pct": paper_deviation(k)[0],
                             "paper_lower_pct": paper_deviation(k)[1]}
                         for k, v in self.variants.items()},
            "readings": {g: {k: v.stats() for k, v in r.items()}
                         for g, r in self.readings.items()},
            "ranking": ranking(self),
            "speed_scan": self.speed_scan,
        }  # fmt: skip


def iso_class(gd_n0: float) -> str:
    """The ISO 8608 class whose bounds (half and double the geometric mean) hold ``gd_n0``."""
    means = {c: 16e-6 * 4**i for i, c in enumerate("ABCDEFGH")}
    for c, m in means.items():
        if m / 2 <= gd_n0 < 2 * m:
            return c
    return "A" if gd_n0 < 8e-6 else "H"


def run_seed004(*, quick: bool = False, progress: Callable[[str], None] | None = None,
                **overrides) -> Seed004Study:  # fmt: skip
    """Run the seed-004 study.

    Parameters
    ----------
    quick : bool
        Three realizations and a three-point speed scan (a smoke test, not a reproduction).
    progress : callable, optional
        Called with a short label after each step.
    **overrides
        Settings to change (keys of :data:`SETTINGS`: ``n``, ``duration`` s, ``dt`` s,
        ``fade`` s, ``seed``, ``speeds`` m/s, ``check_runs``).

    Returns
    -------
    Seed004Study
    """
    return run_with_settings(_run, SETTINGS, quick=quick, progress=progress, overrides=overrides)


def _run(mode, settings, say) -> Seed004Study:
    lin_model = preset("elantra-quarter-car")
    lo0, hi0 = PAPER_RANGES["linear"]
    target = hi0 - lo0
    # 1. Gd(n0)·v from the linear range (the response scales with sqrt(Gd·v))
    v_ref, gd_ref = 20.0, 256e-6
    gd_v = gd_ref * v_ref
    for _ in range(2):
        lin = run_all(lin_model, profiles(gd_v / v_ref, v_ref, settings), v_ref, settings)
        gd_v *= (target / lin.mean_range) ** 2
    say(f"road level fitted: Gd(n0)*v = {gd_v:.4g} m^4/s")
    # 2. speed from the tyre-spring variant
    tyre = preset("elantra-quarter-car-nl-tyre-spring")
    goal = float(np.mean(paper_deviation("nl-tyre-spring")))
    scan = []
    for v in settings["speeds"]:
        profs = profiles(gd_v / v, v, settings)
        lin_v = run_all(lin_model, profs, v, settings)
        up, lo = deviations(run_all(tyre, profs, v, settings), lin_v)
        scan.append(
            {
                "speed_m_s": float(v),
                "mean_deviation_pct": float(np.mean([up, lo])),
                "upper_pct": float(up.mean()),
                "lower_pct": float(lo.mean()),
                "tyre_stiffness_N_per_m": _tyre(tyre).stiffness_at(v),
            }
        )
    say("speed scan of the tyre-spring variant")
    speed = _crossing([s["speed_m_s"] for s in scan],
                      [s["mean_deviation_pct"] - goal for s in scan])  # fmt: skip
    gd = gd_v / speed
    profs = profiles(gd, speed, settings)
    lin = run_all(lin_model, profs, speed, settings)
    # 3. the six variants
    variants = {}
    for k in VARIANTS:
        model = preset(f"elantra-quarter-car-{k}")
        variants[k] = _variant(k, LABELS[k], DESCRIPTIONS[k], model, profs, speed, settings, lin)
    say("the six variants")
    readings = {
        "spring": spring_readings(profs, speed, settings, lin),
        "damper": damper_readings(profs, speed, settings, lin),
        "tyre damper": tyre_damper_readings(profs, speed, settings, lin),
        "semi-active": semi_active(profs, speed, settings, lin),
    }
    say("readings of the spring, damper and tyre damper; semi-active damper")
    invariance = []
    for f in (0.75, 1.25):
        v = speed * f
        r = run_all(lin_model, profiles(gd_v / v, v, settings), v, settings)
        invariance.append({"speed_m_s": v, "gd_n0_m3": gd_v / v, "mean_min": float(
            r.minmax[:, 0].mean()), "mean_max": float(r.minmax[:, 1].mean())})  # fmt: skip
    study = Seed004Study(mode, settings, gd_v, speed, gd, iso_class(gd), scan, lin, variants,
                         readings, invariance)  # fmt: skip
    checks = second_method_checks(study, profs)
    say("second-method checks")
    return dataclasses.replace(study, checks=checks)


def _crossing(x, y) -> float:
    """Where the piecewise-linear y(x) first crosses zero (the closest point if never)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    for i in range(len(x) - 1):
        if y[i] == 0:
            return float(x[i])
        if y[i] * y[i + 1] < 0:
            return float(x[i] - y[i] * (x[i + 1] - x[i]) / (y[i + 1] - y[i]))
    return float(x[np.argmin(np.abs(y))])


def ranking(study: Seed004Study) -> list[dict]:
    """The variants ordered by mean |deviation|, the paper's and ridelab's."""
    paper = {k: float(np.mean(np.abs(paper_deviation(k)))) for k in VARIANTS}
    ours = {k: float(np.mean(np.abs(np.r_[v.upper, v.lower]))) for k, v in
            study.variants.items()}  # fmt: skip
    order_p = sorted(paper, key=lambda k: paper[k], reverse=True)
    order_o = sorted(ours, key=lambda k: ours[k], reverse=True)
    return [{"variant": LABELS[k], "paper_rank": order_p.index(k) + 1,
             "paper_mean_abs_deviation_pct": paper[k], "ridelab_rank": order_o.index(k) + 1,
             "ridelab_mean_abs_deviation_pct": ours[k]} for k in order_p]  # fmt: skip


def second_method_checks(study: Seed004Study, profs) -> tuple:
    """The headline numbers by a second method: the linear RMS body acceleration of the
    realizations against PEM on the same road; every variant's deviation on the first
    realizations with the adaptive Dormand–Prince integrator instead of RK4."""
    from ridelab.spectral import random_response
    from ridelab.studies.report import Check

    s = study.settings
    lin_model = preset("elantra-quarter-car")
    v = study.speed
    road = iso8608(gd_n0=study.gd_n0)
    f = np.linspace(0.05, 2.83 * v * 1.05, 6000)
    pem = random_response(lin_model, road, speed=v, f=f, outputs=["body_acc", "sws", "dtl"])
    out = []
    r = study.linear.rms
    n = len(r)
    for i, (o, unit) in enumerate((("body_acc", "m/s^2"), ("sws", "m"), ("dtl", "N"))):
        value, (ci_lo, ci_hi) = rms_interval(np.square(r[:, i]))
        out.append(Check(
            f"linear RMS {o}", unit, value,
            f"time domain, {n} realizations x {s['duration']:g} s (RK4)", float(pem.rms[o]),
            "PEM on the same ISO 8608 road", 0.1, interval=(ci_lo, ci_hi),
            note="checks the road synthesis and the fitted level; the faded-in first second "
                 "lowers the time-domain RMS by a few per cent",
        ))  # fmt: skip
    k = s["check_runs"]
    lin_d = run_all(lin_model, profs, v, s, integrator=Dopri5(), limit=k)
    for name, var in study.variants.items():
        model = preset(f"elantra-quarter-car-{name}")
        up, lo = deviations(run_all(model, profs, v, s, integrator=Dopri5(), limit=k), lin_d)
        for side, ours, second in (("upper", var.upper[:k], up), ("lower", var.lower[:k], lo)):
            a, b = float(np.mean(ours)), float(np.mean(second))
            out.append(Check(
                f"{LABELS[name]}: {side} deviation (first {k} realization(s))", "%", a,
                "RK4, dt = 0.5 ms", b, "adaptive Dormand-Prince 5(4), rtol 1e-8", 0.02,
                note="relative tolerance on the deviation itself; an absolute difference "
                     f"of {abs(a - b):.3f} percentage points",
            ) if abs(b) > 0.5 else Check(
                f"{LABELS[name]}: {side} deviation (first {k} realization(s))", "%", a,
                "RK4, dt = 0.5 ms", b, "adaptive Dormand-Prince 5(4), rtol 1e-8", 0.2,
                interval=(b - 0.05, b + 0.05),
                note="a deviation under 0.5 %: checked to 0.05 percentage points",
            ))  # fmt: skip
    return tuple(out)
