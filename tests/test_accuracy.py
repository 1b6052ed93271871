"""The steady-state detector (drumlmp/analysis/steady.py) on synthetic series, and
drumlmp/accuracy.py against the committed runs/results files. No simulations."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from drumlmp import accuracy
from drumlmp.analysis import steady
from drumlmp.scene import load_scene

T = np.arange(0.0, 80.0 + 1e-9, 0.5)  # 80 tau sampled every 0.5 tau, as in the studies


def ar1(phi: float, n: int, seed: int, scale: float = 1.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    e = np.empty(n)
    e[0] = rng.normal(0, scale / math.sqrt(1 - phi**2))
    for i in range(1, n):
        e[i] = phi * e[i - 1] + rng.normal(0, scale)
    return e


@pytest.mark.parametrize("tau", [2.0, 5.0])
def test_relaxation_time_recovered(tau):
    rng = np.random.default_rng(7)
    y = 30.0 - 4.0 * np.exp(-T / tau) + rng.normal(0, 0.2, T.size)
    rel = steady.fit_relaxation(T, y)
    assert rel.significant
    assert rel.tau == pytest.approx(tau, rel=0.15)
    assert rel.plateau == pytest.approx(30.0, abs=0.1)
    res = steady.steady_time(T, y)
    assert res.steady
    # the transient (amplitude 20 sigma) is gone after a few relaxation times, not before 2;
    # the window means resolve the steady time to one window (8 samples = 4 tau)
    assert 2.0 * tau <= res.t_steady <= 5.0 * tau + 4.0
    assert res.mean_window == pytest.approx(30.0, abs=3 * res.se_window + 0.02)


def test_correlated_relaxation_recovered():
    y = 10.0 + 3.0 * np.exp(-T / 4.0) + ar1(0.8, T.size, seed=3, scale=0.1)
    res = steady.steady_time(T, y)
    assert res.relaxation.tau == pytest.approx(4.0, rel=0.25)
    assert 8.0 <= res.t_steady <= 24.0


def test_pure_noise_is_steady_from_the_start():
    """White and correlated (AR(1), g = 9) noise: steady from the first sample, but for the
    detector's documented false-alarm rate (0.5 % and 6 %); a false alarm only discards data."""
    for phi, allowed in ((0.0, 0.03), (0.8, 0.15)):
        starts = [steady.steady_time(T, 5.0 + ar1(phi, T.size, seed)) for seed in range(60)]
        assert all(r.steady for r in starts)
        late = [r for r in starts if r.t_steady > T[0]]
        assert len(late) <= allowed * len(starts)
        assert all(r.t_steady <= T[-1] / 2 for r in late)
    res = steady.steady_time(T, np.random.default_rng(0).normal(5.0, 1.0, T.size))
    assert res.t_steady == T[0] and not res.relaxation.significant


def test_overshoot_then_recovery_is_detected():
    """A tilted bed's first avalanche: the angle dips and recovers (not one exponential)."""
    dip = -3.0 * np.exp(-((T - 15.0) / 6.0) ** 2)
    y = 29.0 + dip + np.random.default_rng(5).normal(0, 0.4, T.size)
    res = steady.steady_time(T, y)
    assert 20.0 <= res.t_steady <= 32.0


def test_drift_is_not_steady_and_several_series_take_the_latest():
    rng = np.random.default_rng(11)
    drifting = 0.05 * T + rng.normal(0, 0.2, T.size)
    assert not steady.steady_time(T, drifting).steady
    fast = 1.0 + np.exp(-T / 1.0) + rng.normal(0, 0.05, T.size)
    slow = 1.0 + np.exp(-T / 4.0) + rng.normal(0, 0.05, T.size)
    both = steady.detect_steady({"fast": (T, fast), "slow": (T, slow)})
    assert both["limiting"] == "slow"
    assert both["t_steady"] == both["series"]["slow"]["t_steady"]
    assert both["series"]["fast"]["t_steady"] < both["t_steady"]


def test_inefficiency_of_ar1():
    g = np.median([steady.inefficiency(ar1(0.8, 4000, s)) for s in range(3)])
    assert g == pytest.approx(9.0, rel=0.2)
    assert steady.inefficiency(np.random.default_rng(0).normal(size=4000)) < 1.2


# ------------------------------------------------------------------------ accuracy.py


def csv_points():
    with open(accuracy.RESULTS / accuracy.CONTACT_CSV, newline="") as fh:
        return [(float(r["steps_per_collision"]), float(r["e_n_rel_error"]))
                for r in csv.DictReader(fh)]


def test_en_error_interpolation_hits_the_csv_points():
    points = csv_points()
    assert len(points) >= 4
    for n, err in points:
        assert accuracy.expected_en_error(n) == pytest.approx(err, rel=1e-12, abs=1e-15)
    for (n0, e0), (n1, e1) in zip(points[:-1], points[1:]):
        mid = accuracy.expected_en_error(math.sqrt(n0 * n1))  # log-midpoint
        assert mid == pytest.approx((e0 + e1) / 2, rel=1e-9, abs=1e-15)
    n_max, e_max = points[-1]
    assert accuracy.expected_en_error(2 * n_max) == pytest.approx(e_max / 2)
    assert math.isnan(accuracy.expected_en_error(points[0][0] / 2))


def test_en_error_of_the_paper_scene():
    scene = load_scene("mini")
    a = accuracy.scene_accuracy(scene)
    assert a["steps_per_collision"] == pytest.approx(49.71, abs=0.01)
    assert a["e_n"] == pytest.approx(0.8831, abs=1e-4)
    assert abs(a["e_n_rel_error_expected"]) < 1e-3  # 0.05 % at 49.7 steps (CSV: N = 50)
    assert a["cpu_s_per_tau"] > 0 and a["cpu_s_total"] > a["cpu_s_per_tau"]
    rows = dict(accuracy.info_rows(scene))
    assert "e_n error" in rows and "CPU cost" in rows


def test_missing_results_degrade_gracefully(tmp_path):
    scene = load_scene("mini")
    assert math.isnan(accuracy.expected_en_error(50, tmp_path))
    assert accuracy.scene_accuracy(scene, tmp_path)["e_n_rel_error_expected"] is None
    assert accuracy.menu(tmp_path) is None
    a = accuracy.scene_accuracy(scene, tmp_path)
    assert a["nearest_tested"] is None and a["cpu_s_per_tau"] > 0
    assert len(accuracy.info_rows(scene, tmp_path)) >= 2


def test_info_says_when_a_steady_stop_may_come(tmp_path):
    import json

    from drumlmp.accuracy import _steady_stop_text, info_rows
    from drumlmp.scene import load_scene

    scene = load_scene("mini", {"stages.stop_when_steady": True, "stages.equilibrate": 100.0})
    assert "not before 32 tau" in _steady_stop_text(scene, tmp_path)
    assert "stopped at" not in _steady_stop_text(scene, tmp_path)
    (tmp_path / "study_adaptive.json").write_text(json.dumps({"rows": [{"t_stop": 44.0},
                                                                       {"t_stop": 40.5}]}))
    assert "stopped at 40.5-44 tau" in _steady_stop_text(scene, tmp_path)
    assert any(k == "equilibration" for k, _ in info_rows(scene))
    assert not any(k == "equilibration" for k, _ in info_rows(load_scene("mini")))
