"""Cost estimates: arithmetic from a given rate, calibration cached per machine, campaigns."""

from __future__ import annotations

import json

import pytest

from drumlmp import estimate as est
from drumlmp import physics
from drumlmp.scene import load_scene


def test_scene_cost_arithmetic():
    scene = load_scene("paper-periodic")
    cost = est.scene_cost(scene, rate=5e6, np=64)
    nums = physics.scene_numbers(scene)
    assert cost["atom_steps"] == (nums.grains + nums.wall_particles) * nums.total_steps
    assert cost["core_hours"] == pytest.approx(cost["atom_steps"] / 5e6 / 3600)
    assert cost["wall_hours"] == pytest.approx(cost["core_hours"] / 64)
    assert 300 < cost["core_hours"] < 1500  # "hundreds of core-hours" per state point
    frames = int(200 / 10) + 1  # production 200 tau, a dump every 10 tau
    assert cost["disk"]["dumps"] == frames * nums.grains * est.DUMP_BYTES_PER_GRAIN
    assert not cost["upper_bound"]
    # equilibration that ends when steady: the same arithmetic, flagged as an upper bound
    adaptive = est.scene_cost(load_scene("paper-periodic", {"stages.stop_when_steady": True}),
                              rate=5e6, np=64)
    assert adaptive["upper_bound"] and adaptive["core_hours"] == cost["core_hours"]


def test_calibration_is_measured_once_and_reused(tmp_path, monkeypatch):
    monkeypatch.setenv("DRUMLMP_CACHE_DIR", str(tmp_path))
    calls = []
    real_run = est._loop_rate

    def counting(log):
        calls.append(log)
        return real_run(log)

    monkeypatch.setattr(est, "_loop_rate", counting)
    monkeypatch.setattr(est, "CALIBRATION_TAU", 0.05)
    first = est.calibrate(cohesive=False)
    again = est.calibrate(cohesive=False)
    assert first == again and len(calls) == 1
    assert 1e5 < first["atom_steps_per_core_second"] < 1e9
    stored = json.loads((tmp_path / "calibration.json").read_text())
    assert list(stored.values())[0] == first


def test_campaign_estimate_sums_its_state_points(tmp_path):
    campaign = tmp_path / "omega.toml"
    campaign.write_text('name = "omega"\nbase = "mini"\n[sweep]\n"drum.omega" = [0.01, 0.02]\n')
    result = est.estimate(str(campaign), rate=4e6)
    assert [r["label"] for r in result["runs"]] == ["omega0.01", "omega0.02"]
    assert result["total"]["core_hours"] == pytest.approx(
        sum(r["core_hours"] for r in result["runs"]))
    single = est.estimate("mini", {"drum.omega": 0.01}, rate=4e6)
    assert single["runs"][0]["core_hours"] == pytest.approx(result["runs"][0]["core_hours"])
