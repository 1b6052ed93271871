"""The flow regime (drumlmp.analysis.regime) and its part in the steady-state decision.

Known answers: synthetic kinetic-energy series built to be continuous (fluctuations of 10 %),
intermittent (surges between 30 and 400 mgd) and stick-slip (the bed at rest between
slips); and two recorded beds of the R = 24 d drum at the paper's A = 0.2 equivalent
(tests/data/, production dump frames every 0.5 tau): continuous at Fr = 1e-2, intermittent at
Fr = 3.6e-3 and stick-slip at Fr = 8.9e-4 (the last two called steady by the detector before
the regime check).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from drumlmp import equilibration as eq
from drumlmp.analysis.regime import classify
from drumlmp.analysis.steady import detect_steady

DATA = Path(__file__).parent / "data"
FLOW = {"n_grains": 4009, "omega": 0.0122, "radius": 24.0}  # the recorded beds' drum


def test_the_recorded_beds_were_called_steady_without_the_regime_check():
    """The two avalanching beds passed the old rule: their equilibration series (every 0.5 tau
    of rotation, tests/data/*_equilibrate.csv) satisfy detect_steady at the recorded stop; with
    the flow regime the decision refuses them."""
    for name, omega in (("R24_A0.0338_Fr3.6e-3", 0.012162), ("R24_A0.0338_Fr8.9e-4", 0.0060811)):
        with open(DATA / f"{name}_equilibrate.csv", newline="") as fh:
            rows = list(csv.DictReader(fh))
        t = np.array([float(r["time"]) for r in rows])
        series = {k: (t, np.array([float(r[k]) for r in rows])) for k in eq.SERIES}
        flow = dict(FLOW, omega=omega)
        assert eq.steady_decision(series) is not None, name
        assert eq.steady_decision(series, flow) is None, name


def ar1(n: int, rho: float, rng) -> np.ndarray:
    x = np.zeros(n)
    for i in range(1, n):
        x[i] = rho * x[i - 1] + np.sqrt(1 - rho**2) * rng.normal()
    return x


def continuous(t, rng):
    return 400.0 * (1.0 + 0.1 * ar1(t.size, 0.8, rng))


def intermittent(t, rng):
    """Surges: every 2 tau the bed either flows hard (400) or nearly dies down (30)."""
    level = np.where(rng.random(t.size // 4 + 1) < 0.5, 30.0, 400.0)
    return np.repeat(level, 4)[: t.size] * (1.0 + 0.05 * rng.normal(size=t.size))


def stick_slip(t, rng):
    """At rest (creep only) for 12 tau, then a 3 tau slip."""
    phase = np.mod(t, 15.0)
    return np.where(phase < 12.0, 0.02, 300.0 * np.sin(np.pi * (phase - 12.0) / 3.0) ** 2)


@pytest.mark.parametrize("make, expected", [(continuous, "continuous"),
                                            (intermittent, "intermittent"),
                                            (stick_slip, "stick-slip")])
def test_synthetic_regimes(make, expected):
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 40.0, 0.5)
    r = classify(t, make(t, rng), **FLOW)
    assert r.regime == expected, r.describe()


def test_too_short_is_unknown():
    t = np.arange(10.0)
    assert classify(t, np.ones(10), **FLOW).regime == "unknown"


def test_a_bed_that_never_moves_is_stick_slip_not_continuous():
    # no swing at all, but every sample below the rest floor (5 % of the wall speed)
    t = np.arange(0.0, 40.0, 0.5)
    r = classify(t, np.full(t.size, 1e-3), **FLOW)
    assert r.regime == "stick-slip" and r.rest_fraction == 1.0


def test_the_online_decision_never_calls_an_intermittent_bed_steady():
    """Stationary surges have steady window means: detect_steady alone calls the series
    steady, the decision with the flow regime does not (the run goes on to the cap)."""
    rng = np.random.default_rng(3)
    t = np.arange(0.5, 80.5, 0.5)
    series = {"overall_angle": (t, 30.0 + 0.3 * rng.normal(size=t.size)),
              "flowing_layer_thickness": (t, 8.0 + 0.2 * rng.normal(size=t.size)),
              "kinetic_energy": (t, intermittent(t, rng))}
    assert detect_steady(series)["steady"]
    assert eq.steady_decision(series) is not None  # without the regime: steady
    assert eq.steady_decision(series, FLOW) is None
    calm = dict(series, kinetic_energy=(t, continuous(t, rng)))
    verdict = eq.steady_decision(calm, FLOW)
    assert verdict is not None and verdict["regime"]["regime"] == "continuous"
    assert eq.last_regime(series, FLOW)["regime"] == "intermittent"


def recorded(name: str) -> tuple[np.ndarray, np.ndarray]:
    with open(DATA / name, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return (np.array([float(r["time"]) for r in rows]),
            np.array([float(r["kinetic_energy"]) for r in rows]))


@pytest.mark.parametrize("name, expected", [
    ("R24_A0.0338_Fr1e-2_frames.csv", "continuous"),
    ("R24_A0.0338_Fr3.6e-3_frames.csv", "intermittent"),
    ("R24_A0.0338_Fr8.9e-4_frames.csv", "stick-slip"),
])
def test_recorded_beds(name, expected):
    t, ke = recorded(name)
    assert classify(t, ke, **FLOW).regime == expected
