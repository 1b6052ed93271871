"""The steady-state detector (drumlmp/analysis/steady.py) on synthetic series, and
drumlmp/accuracy.py against the committed runs/results files. No simulations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drumlmp import accuracy, physics
from drumlmp.analysis import steady
from drumlmp.scene import load_scene

pytestmark = pytest.mark.unit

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


def write_table(folder, rows) -> None:
    """A contact_resolution.csv with columns (N, median, min, max)."""
    lines = ["steps_per_collision,e_n_rel_error,e_n_rel_error_min,e_n_rel_error_max"]
    lines += [",".join(repr(float(x)) for x in row) for row in rows]
    (folder / accuracy.CONTACT_CSV).write_text("\n".join(lines) + "\n")


def test_en_error_interpolation_against_known_functions(tmp_path):
    """A table sampled from functions linear in log N is reproduced at any N inside it; above
    it the error falls off as 1/N, below it is unknown."""
    def median(n):
        return 1e-3 - 4e-4 * math.log(n)

    def lo(n):
        return -2e-3 + 3e-4 * math.log(n)

    def hi(n):
        return 5e-2 - 9e-3 * math.log(n)

    ns = (5.0, 10.0, 49.7, 200.0)
    write_table(tmp_path, [(n, median(n), lo(n), hi(n)) for n in reversed(ns)])  # any order
    for n in (5.0, 7.3, 10.0, 33.0, 49.7, 50.0, 123.0, 200.0):
        assert accuracy.expected_en_error(n, tmp_path) == pytest.approx(median(n), abs=1e-15)
        assert accuracy.expected_en_error_range(n, tmp_path) == pytest.approx(
            (lo(n), hi(n)), abs=1e-15)
    assert accuracy.expected_en_error(800.0, tmp_path) == pytest.approx(median(200.0) / 4)
    assert accuracy.expected_en_error_range(400.0, tmp_path) == pytest.approx(
        (lo(200.0) / 2, hi(200.0) / 2))
    assert math.isnan(accuracy.expected_en_error(4.0, tmp_path))
    assert all(math.isnan(x) for x in accuracy.expected_en_error_range(4.0, tmp_path))
    # an older table without the phase columns: the range collapses onto the error
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / accuracy.CONTACT_CSV).write_text(
        "steps_per_collision,e_n_rel_error\n10,-0.01\n20,-0.002\n")
    assert accuracy.expected_en_error_range(10, tmp_path / "old") == (-0.01, -0.01)


def verlet_head_on_en(steps_per_collision: float, phase: float, kn=2e5, gamma_n=50.0) -> float:
    """e_n of two unit grains meeting head-on at relative speed 1, integrated here with the
    velocity-Verlet steps of LAMMPS's nve/sphere and the gran/hooke/history normal force
    (damping on the half-step velocity), independently of LAMMPS and the benchmark."""
    dt = physics.collision_time(kn, gamma_n) / steps_per_collision
    x1, x2 = -0.5 - (0.005 + 0.5 * phase * dt), 0.5 + (0.005 + 0.5 * phase * dt)
    v1, v2, f2 = 0.5, -0.5, 0.0
    touched = False
    while True:
        v1 -= 0.5 * dt * f2
        v2 += 0.5 * dt * f2
        x1 += dt * v1
        x2 += dt * v2
        r = x2 - x1
        f2 = kn * (1.0 - r) - 0.5 * gamma_n * (v2 - v1) if r < 1.0 else 0.0
        touched |= r < 1.0
        v1 -= 0.5 * dt * f2
        v2 += 0.5 * dt * f2
        if touched and r > 1.0:
            return (v2 - v1) / physics.restitution(kn, gamma_n)


def test_en_error_range_of_the_paper_dt_matches_an_independent_integration():
    """The committed e_n error range at the paper's dt (49.7 steps per collision) is what a
    velocity-Verlet collision written here gives over 16 impact phases: -0.24 % ... +0.35 %."""
    scene = load_scene("mini")
    a = accuracy.scene_accuracy(scene)
    assert a["steps_per_collision"] == pytest.approx(49.71, abs=0.01)
    assert a["e_n"] == pytest.approx(0.8831, abs=1e-4)
    errors = [verlet_head_on_en(a["steps_per_collision"], k / 16) - 1 for k in range(16)]
    # round-off only: the same operations in another order
    assert a["e_n_rel_error_min"] == pytest.approx(min(errors), abs=1e-9)
    assert a["e_n_rel_error_max"] == pytest.approx(max(errors), abs=1e-9)
    assert min(errors) == pytest.approx(-0.0024, abs=1e-4)
    assert max(errors) == pytest.approx(0.0035, abs=1e-4)
    # test_contact's head-on collision (gap closing in whole steps: phase 0) measures +0.355 %
    assert verlet_head_on_en(a["steps_per_collision"], 0.0) - 1 == pytest.approx(0.00355,
                                                                                  abs=5e-5)
    rows = dict(accuracy.info_rows(scene))
    assert "-0.24% to +0.35% over impact phases" in rows["e_n error"]
    assert "CPU cost" not in rows  # the cost is drumlmp.estimate's (info's cost line)


def test_missing_results_degrade_gracefully(tmp_path):
    scene = load_scene("mini")
    assert math.isnan(accuracy.expected_en_error(50, tmp_path))
    assert accuracy.scene_accuracy(scene, tmp_path)["e_n_rel_error_expected"] is None
    assert accuracy.scene_accuracy(scene, tmp_path)["e_n_rel_error_max"] is None
    assert accuracy.menu(tmp_path) is None
    a = accuracy.scene_accuracy(scene, tmp_path)
    assert a["nearest_tested"] is None
    assert len(accuracy.info_rows(scene, tmp_path)) >= 1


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


def test_the_packaged_tables_are_the_committed_results():
    """drumlmp/data/ ships copies of runs/results' tables (an installed wheel has no runs/):
    a benchmark that rewrote one needs its copy refreshed, cp runs/results/NAME drumlmp/data/."""
    from pathlib import Path

    results = Path(__file__).resolve().parents[1] / "runs" / "results"
    assert accuracy.RESULTS == Path(accuracy.__file__).parent / "data"
    for name in accuracy.TABLES:
        assert (accuracy.RESULTS / name).read_bytes() == (results / name).read_bytes(), (
            f"drumlmp/data/{name} differs from runs/results/{name}: copy it again")


def test_cohesive_softening_names_the_nearest_row_and_warns_past_the_softest_validated(
        tmp_path, capsys):
    import json

    from drumlmp.cli import main

    rows = [{"kn": 6e4, "validated": True, "max_abs_z": 1.5, "comparisons": 22,
             "cpu_ratio": 0.5},
            {"kn": 2e4, "validated": False, "max_abs_z": 3.9, "comparisons": 22,
             "cpu_ratio": 0.27}]
    (tmp_path / accuracy.COHESIVE_JSON).write_text(json.dumps({"rows": rows}))

    def scene(kn, A=0.02):
        return load_scene("mini", {"contact.kn": kn, "cohesion.A": A})

    text, warning = accuracy.cohesive_softening(scene(6e4), tmp_path)
    assert "k_n = 60000 (validated" in text and warning is None
    text, warning = accuracy.cohesive_softening(scene(2.2e4), tmp_path)
    assert "k_n = 20000 (not validated" in text
    assert "softest validated one is k_n = 60000" in warning
    assert accuracy.cohesive_softening(scene(2e5), tmp_path)[1] is None  # the paper's own
    assert accuracy.cohesive_softening(scene(2e4, A=0.0), tmp_path) == (None, None)
    # no table at all: a softened cohesive scene is warned about, the paper's is not
    empty = tmp_path / "none"
    empty.mkdir()
    assert "no softened row is validated yet" in accuracy.cohesive_softening(scene(6e4),
                                                                              empty)[1]
    # through drumlmp info with the packaged table: 1e3 is softer than any row studied
    assert main(["info", "mini", "--set", "cohesion.A=0.02", "--set", "contact.kn=1e3",
                 "--set", "numerics.dt=0.002"]) == 0
    out = capsys.readouterr().out
    assert "warning: contact.kn = 1000 with cohesion is softer than any validated" in out
