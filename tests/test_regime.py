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
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from drumlmp import equilibration as eq
from drumlmp.analysis.regime import classify
from drumlmp.analysis.steady import detect_steady

pytestmark = pytest.mark.unit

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


@pytest.mark.parametrize("name, omega, expected", [
    ("R24_A0.0338_Fr1e-2_frames.csv", 0.020412, "continuous"),
    ("R24_A0.0338_Fr3.6e-3_frames.csv", 0.012162, "intermittent"),
    ("R24_A0.0338_Fr8.9e-4_frames.csv", 0.0060811, "stick-slip"),
])
def test_recorded_beds(name, omega, expected):
    t, ke = recorded(name)
    assert classify(t, ke, **dict(FLOW, omega=omega)).regime == expected


# --- the committed beds, each with its own drum (scene.toml), numbers asserted -------------

PAPER_RUNS = Path(__file__).resolve().parents[1] / "runs" / "results" / "paper_runs"


def committed_bed(run: str):
    """classify() of a committed run's production series with its own Omega and R."""
    d = PAPER_RUNS / run
    with open(d / "scene.toml", "rb") as fh:
        drum = tomllib.load(fh)["drum"]
    n_grains = json.loads((d / "summary.json").read_text())["n_grains"]
    with open(d / "frame_series.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    t = np.array([float(r["time"]) for r in rows])
    ke = np.array([float(r["kinetic_energy"]) for r in rows])
    return classify(t, ke, n_grains=n_grains, omega=float(drum["omega"]),
                    radius=float(drum["radius"]))


@pytest.mark.parametrize("run, regime, at_rest, swing, surge", [
    # A = 0.1 (A' = 0.0169) and A = 0.2 (A' = 0.0338) at Fr = 8.9e-4: stick-slip
    ("seed1-A0.016901-omega0.0060811-7da37965db", "stick-slip", 44, 1927.1521, math.inf),
    ("seed1-A0.033803-omega0.0060811-97f3c808ef", "stick-slip", 40, 3814.3595, math.inf),
    # Fr = 3.6e-3: intermittent
    ("seed1-A0.016901-omega0.012162-a183056261", "intermittent", 0, 5.2062432, 2.8190757),
    ("seed1-A0.033803-omega0.012162-f0dc5b586e", "intermittent", 0, 9.7652679, 4.6837636),
    # Fr = 1e-2 and 4e-2: continuous; the surging seed-2 bed uncertain (its surge swing)
    ("seed1-A0.033803-omega0.020412-f89597835f", "continuous", 0, 1.5462690, 1.4785028),
    ("seed2-A0.033803-omega0.020412-c2375d87ba", "uncertain", 0, 2.8871071, 2.4276564),
    ("seed1-A0-omega0.040825-e59b067c6c", "continuous", 0, 1.1137917, 1.1007330),
])
def test_committed_beds_rest_swing_and_verdict(run, regime, at_rest, swing, surge):
    """The numbers behind the verdict, not only the verdict: the rest fraction is a count of
    the 81 production samples (exact), the swings ratios of percentiles of the committed
    series. frame_series.csv keeps 6 significant digits, so the swings recomputed from it
    differ from the analysis' own (summary.json: 1927.15086 against 1927.15207 here) by
    ~1e-6; rel 1e-5 allows that and nothing else. Catches the rest threshold taken from the
    10th instead of the 90th percentile (the A = 0.1 bed then rests in 6 of 81 samples, and
    the verdict alone, stick-slip at > 5 %, did not notice), and each bed is judged with its
    own Omega (the rest floor goes as Omega^2). The stick-slip beds' detrended 5 tau means
    reach zero: their surge swing is infinite."""
    r = committed_bed(run)
    assert r.samples == 81
    assert r.rest_fraction == pytest.approx(at_rest / 81, abs=1e-12)
    assert r.swing == pytest.approx(swing, rel=1e-5)
    assert r.surge_swing == pytest.approx(surge, rel=1e-5)
    assert r.regime == regime, r.describe()


# --- the uncertain verdict ------------------------------------------------------------------

def calm_bed(t: np.ndarray, rng) -> np.ndarray:
    return 400.0 * (1.0 + 0.05 * rng.normal(size=t.size))


def test_a_bed_at_rest_in_a_few_samples_is_uncertain():
    """At rest in 1 of 80 samples: continuous; in 3 or 4 (under the 5 % threshold, the old
    rule's "continuous"): uncertain; in 6 (7.5 %, the old rule's stick-slip): uncertain; in 9
    (> 10 %): stick-slip."""
    rng = np.random.default_rng(11)
    t = np.arange(0.0, 40.0, 0.5)
    expected = {1: "continuous", 3: "uncertain", 4: "uncertain", 6: "uncertain",
                9: "stick-slip"}
    for k, regime in expected.items():
        ke = calm_bed(t, rng)
        ke[20:20 + k] = 0.01  # one rest episode of k samples
        r = classify(t, ke, **FLOW)
        assert r.rest_fraction == pytest.approx(k / 80)
        assert r.regime == regime, (k, r.describe())
    assert classify(t, np.where(np.arange(80) < 4, 0.01, calm_bed(t, rng)),
                    **FLOW).central == "continuous"


def two_level(t: np.ndarray, ratio: float) -> np.ndarray:
    """Fast flips between two levels (every 0.5 tau, random): K90/K10 = ratio, no surge."""
    rng = np.random.default_rng(5)
    return np.where(rng.random(t.size) < 0.5, 100.0, 100.0 * ratio)


@pytest.mark.parametrize("ratio, regime", [(3.0, "continuous"), (3.4, "uncertain"),
                                           (4.5, "uncertain"), (5.5, "intermittent")])
def test_swing_near_the_threshold_is_uncertain(ratio, regime):
    t = np.arange(0.0, 40.0, 0.5)
    r = classify(t, two_level(t, ratio), **FLOW)
    assert r.swing == pytest.approx(ratio)
    assert r.surge_swing < 2.0  # fast flips average out over 5 tau
    assert r.regime == regime, r.describe()


def test_a_slow_surge_with_a_continuous_swing_is_uncertain():
    """A 35 tau undamped cycle (the committed seed-2 bed at A' = 0.0338, Fr = 1e-2) of +-55 %:
    K90/K10 stays below 3.2, the detrended 5 tau means swing by more than 2.2; the same values
    in random order (fast noise) are continuous, and so is a steady drift of the same size
    (what is left of a relaxation: the detrending takes it off)."""
    rng = np.random.default_rng(2)
    t = np.arange(0.0, 40.0, 0.5)
    slow = 450.0 * (1.0 + 0.55 * np.sin(2.0 * np.pi * t / 35.0 + 1.0))
    slow += 20.0 * rng.normal(size=t.size)
    r = classify(t, slow, **FLOW)
    assert r.surge_swing > 2.2 and r.swing < 3.2, r.describe()
    assert r.central == "continuous" and r.regime == "uncertain"
    shuffled = classify(t, rng.permutation(slow), **FLOW)  # same values, no slow cycle
    assert shuffled.swing == pytest.approx(r.swing)
    assert shuffled.surge_swing < 1.5 and shuffled.regime == "continuous"
    drift = 700.0 - 12.0 * t + 20.0 * rng.normal(size=t.size)  # 700 -> 230 mgd, no cycle
    d = classify(t, drift, **FLOW)
    assert d.swing > 2.2 and d.surge_swing < 1.3 and d.regime == "continuous", d.describe()


def test_the_online_rule_never_calls_an_uncertain_bed_steady():
    rng = np.random.default_rng(3)
    t = np.arange(0.5, 80.5, 0.5)
    series = {"overall_angle": (t, 30.0 + 0.3 * rng.normal(size=t.size)),
              "flowing_layer_thickness": (t, 8.0 + 0.2 * rng.normal(size=t.size)),
              "kinetic_energy": (t, two_level(t, 4.5))}
    assert eq.steady_decision(series) is not None  # steady averages
    assert eq.steady_decision(series, FLOW) is None
    assert eq.last_regime(series, FLOW)["regime"] == "uncertain"


def test_the_online_regime_is_judged_on_the_steady_window_only():
    """A bed at rest for the first 12 tau (the start from a tilted bed), flowing steadily
    after: detect_steady ends the transient after the rest, and the regime of [t_steady, now]
    is continuous, so the run may stop. Judged on the whole series (15 % at rest) it would be
    stick-slip and the run would never stop: that mutant of steady_decision fails here."""
    rng = np.random.default_rng(4)
    t = np.arange(0.5, 80.5, 0.5)
    ke = np.where(t <= 12.0, 0.01, 400.0 * (1.0 + 0.05 * rng.normal(size=t.size)))
    series = {"overall_angle": (t, 30.0 + 0.3 * rng.normal(size=t.size)),
              "flowing_layer_thickness": (t, 8.0 + 0.2 * rng.normal(size=t.size)),
              "kinetic_energy": (t, ke)}
    assert classify(t, ke, **FLOW).regime == "stick-slip"  # the whole series
    verdict = eq.steady_decision(series, FLOW)
    assert verdict is not None
    assert verdict["t_steady"] > 12.0
    assert verdict["regime"]["regime_t_first"] == verdict["t_steady"]
    assert verdict["regime"]["regime"] == "continuous"


def test_the_validation_table_is_the_rule_on_the_committed_runs():
    """runs/results/regime_validation.csv (benchmarks/regime_validation.py): its paper_runs
    rows are what the rule gives on those runs today."""
    table = Path(__file__).resolve().parents[1] / "runs" / "results" / "regime_validation.csv"
    with open(table, newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["set"] == "paper_runs"]
    assert len(rows) == 36
    for row in rows:
        r = committed_bed(row["run"])
        assert (row["verdict"], row["central"]) == (r.regime, r.central), row["run"]
        assert float(row["swing"]) == pytest.approx(r.swing, rel=1e-4)
        assert float(row["rest_fraction"]) == pytest.approx(r.rest_fraction, abs=1e-4)


def test_what_the_summary_records():
    """summary.json's regime keys (as_dict) and ``avalanching``: None when uncertain (the bed
    may or may not avalanche), as when unknown."""
    t = np.arange(0.0, 40.0, 0.5)
    cases = {"continuous": two_level(t, 2.0), "uncertain": two_level(t, 4.5),
             "intermittent": two_level(t, 6.0)}
    expected = {"continuous": False, "uncertain": None, "intermittent": True}
    for regime, ke in cases.items():
        r = classify(t, ke, **FLOW)
        d = r.as_dict()
        assert d["regime"] == regime and r.avalanching is expected[regime]
        assert {"regime_central", "regime_surge_swing", "regime_swing",
                "regime_rest_fraction"} <= set(d)
    assert classify(t[:10], np.ones(10), **FLOW).avalanching is None
